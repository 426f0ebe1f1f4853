# Copyright 2026 ugv_ps_planner developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Settings of the UGV trajectory NLP, and the bounds on its size.

:class:`UGVProblemConfig` holds every knob of one NLP (degree, objective and weights, obstacle
slots per shape, check points, margins, verification, IPOPT options); its defaults are the
seed's single-solve setup, and the receding-horizon planner composes its own profile of it
(:func:`~ugv_ps_planner.planning.config.planner_problem`). :func:`nlp_size` counts the NLP's
variables and constraints without building it, and :func:`check_nlp_size` refuses a
configuration beyond the stated build-cost bound.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
import math
from typing import List, Optional, Tuple

from ..core.settings import setting, validate_settings
from ..models.vehicle import N_CONTROL, N_STATE
from ..obstacles.base import SlotFamily
from ..obstacles.circle import CIRCLE_SLOTS
from ..obstacles.polygon import POLYGON_SLOTS
from ..ocp.solver import SolverOptions

OBJECTIVES = ("time", "time_effort", "time_effort_clearance")
#: Bounds on the NLP size. Measured on this project's 2-core machine, an NLP at the bound takes
#: about 10-15 s and 250 MB to build; beyond it the build cost grows quadratically.
MAX_NLP_VARIABLES = 800
MAX_NLP_CONSTRAINTS = 6000
#: The obstacle shapes the NLP has slots for, each with the setting that counts its slots
#: (circles first). A new shape adds its family here and its count field below.
SLOT_FAMILIES: Tuple[Tuple[SlotFamily, str], ...] = (
    (CIRCLE_SLOTS, "slots"),
    (POLYGON_SLOTS, "polygon_slots"),
)


@dataclass
class UGVProblemConfig:
    """Settings of the UGV trajectory NLP (see the field metadata; ``rebuild`` ones rebuild it)."""

    nodes: int = setting(20, "Polynomial degree N of each solve (N + 1 CGL nodes).", low=2,
                         high=100, rebuild=True)
    objective: str = setting("time_effort", "Objective of each solve.", choices=OBJECTIVES,
                             rebuild=True)
    w_effort: float = setting(1.0, "Weight of the control effort |U|^2 (time_effort objectives).",
                              low=0.0, high=100.0)
    w_clearance: float = setting(1.0, "Weight of the 1/(d - r) clearance term "
                                 "(time_effort_clearance).", low=0.0, high=100.0)
    slots: int = setting(8, "Circle slots of the NLP (the most relevant tracks fill them).",
                         low=0, high=64, rebuild=True)
    slot_ladder: bool = setting(
        True, "Solve with the smallest of 1, 4, 16, ... circle slots (up to slots) that holds "
        "the circles: fewer constraint rows, faster iterations (with timing: wall every size is "
        "built with the planner, otherwise at its first use).", rebuild=True,
    )
    polygon_slots: int = setting(0, "Convex-polygon slots of the NLP (static structure).",
                                 low=0, high=16, rebuild=True)
    corridor_planes: int = setting(
        0, "Half-planes of each convex free region of static structure, the region's box "
        "included (>= 4; the planner's default is 8). A replan puts the static structure in a "
        "corridor of such regions when the slots cannot hold it (scan returns and map cells, "
        "or more obstacles than slots); otherwise every obstacle takes a slot. 0: never "
        "(static obstacles always compete for the slots; an open-loop solve's default).",
        low=0, high=16, rebuild=True,
    )
    check_points: Optional[int] = setting(
        None,
        "Clearance check points inside each node interval (-1: automatic, max(3, ceil(64/N) - "
        "1), so a coarse grid cannot jump over an obstacle).",
        kind="int", low=0, high=20, optional=True, none_as=-1, rebuild=True,
    )
    margin: float = setting(0.05, "Clearance kept at every node and check point, m.", low=0.0,
                            high=2.0)
    verified_clearance: float = setting(
        0.0, "Clearance the dense check guarantees everywhere (against the inflated "
        "predictions), m.", low=0.0, high=1.0,
    )
    lateral_accel_limit: bool = setting(False, "Enforce |v omega| <= vehicle.a_lat.",
                                        rebuild=True)
    limits_between_nodes: bool = setting(
        False, "Enforce the acceleration limits at the check points too (plans stay "
        "trackable; about 1 % slower at N = 20).", rebuild=True,
    )
    terminal_controls: Optional[Tuple[float, float]] = setting(
        None, "Fixed terminal controls U(tf) (the seed's proposed formulation), or null.",
        kind="vector", optional=True,
    )
    tf_min: float = setting(0.1, "Smallest final time, s.", low=0.0, high=100.0, strict=True)
    tf_max: float = setting(100.0, "Largest final time, s.", low=0.1, high=10000.0)
    verify_samples: int = setting(25, "Dense verification samples per node interval.", low=2,
                                  high=1000)
    verify_integration: bool = setting(True, "Re-integrate the controls with CVODES and report "
                                       "the position error (when the solution's "
                                       "integration_error is first read).")
    tighten_attempts: int = setting(3, "Re-solves allowed when the dense check finds a cut "
                                    "corner (none once solver.max_wall_time is spent).",
                                    low=0, high=10)
    tighten_limit: float = setting(
        0.5, "Deepest dense-check deficit fixed by raising the margin (deeper: a jump over an "
        "obstacle, and the solve fails), m.", low=0.0, high=5.0,
    )
    solver: SolverOptions = setting(description="IPOPT settings.", factory=SolverOptions)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first invalid field."""
        validate_settings(self)
        if 0 < self.corridor_planes < 4:
            raise ValueError(
                f"corridor_planes: must be 0 or at least 4 (the region's box), got "
                f"{self.corridor_planes}"
            )
        if not self.tf_min < self.tf_max:
            raise ValueError(
                f"tf_min, tf_max: need tf_min < tf_max, got {self.tf_min}, {self.tf_max}"
            )
        if self.terminal_controls is not None:
            tc = tuple(self.terminal_controls)
            if len(tc) != 2 or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in tc
            ):
                raise ValueError(
                    "terminal_controls: must be two finite numbers or null, got "
                    f"{self.terminal_controls!r}"
                )
            self.terminal_controls = (float(tc[0]), float(tc[1]))

    @property
    def effective_check_points(self) -> int:
        """Return the check-point density actually used (resolves the automatic default)."""
        if self.check_points is not None:
            return int(self.check_points)
        return max(3, math.ceil(64 / self.nodes) - 1)

    @property
    def corridor_points(self) -> int:
        """Return how many NLP points carry corridor constraints (nodes and check points)."""
        if not self.corridor_planes:
            return 0
        return self.nodes + 1 + self.nodes * self.effective_check_points

    @classmethod
    def field_names(cls) -> List[str]:
        """Names of the configurable fields."""
        return [f.name for f in fields(cls)]


def slot_counts(config: "UGVProblemConfig") -> Tuple[Tuple[SlotFamily, int], ...]:
    """Return each obstacle slot family of the NLP with its slot count (circles first)."""
    return tuple((family, int(getattr(config, name))) for family, name in SLOT_FAMILIES)


def nlp_size(config: UGVProblemConfig) -> Tuple[int, int]:
    """
    Return ``(variables, constraints)`` of the NLP that ``config`` builds, without building it.

    Node states and controls, the lifted check-point values (positions when there are obstacle
    slots, plus the controls with ``limits_between_nodes``, plus speeds with
    ``lateral_accel_limit``) and ``tf``; defects, lifting equalities, one clearance row per
    slot at every node and check point, and ``2 corridor_planes`` rows per point with a
    corridor.
    """
    n1 = config.nodes + 1
    lateral = 1 if config.lateral_accel_limit else 0
    shape_slots = sum(count for _, count in slot_counts(config))
    n_path = shape_slots + lateral
    lifted = (2 if shape_slots or config.corridor_planes else 0) + 2 * lateral
    lifted += N_CONTROL if config.limits_between_nodes else 0
    n_check = config.nodes * config.effective_check_points if lifted else 0
    variables = n1 * (N_STATE + N_CONTROL) + n_check * lifted + 1
    constraints = n1 * N_STATE + n_check * lifted + ((n1 + n_check) * n_path if n_path else 0)
    if config.corridor_planes:
        constraints += (n1 + n_check) * 2 * config.corridor_planes
    return variables, constraints


def check_nlp_size(config: UGVProblemConfig) -> None:
    """Raise ``ValueError`` when the NLP of ``config`` is beyond the stated size bounds."""
    variables, constraints = nlp_size(config)
    if variables > MAX_NLP_VARIABLES or constraints > MAX_NLP_CONSTRAINTS:
        raise ValueError(
            f"nodes, slots, check_points: N = {config.nodes}, {config.slots} circle and "
            f"{config.polygon_slots} polygon slots and {config.effective_check_points} check "
            f"points give an NLP of {variables} variables and {constraints} constraints, beyond "
            f"the bounds of {MAX_NLP_VARIABLES} and {MAX_NLP_CONSTRAINTS} (about 10-15 s and "
            "250 MB to build); lower one of them"
        )
