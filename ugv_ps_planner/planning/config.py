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
Settings of the receding-horizon planner, composed of the NLP's and the tracker's.

:class:`PlannerConfig` holds the policy's own knobs (replanning, horizon, goal tolerances,
tracking gains, latency, sensing, routing, fault limits) and composes the NLP settings
(:class:`~ugv_ps_planner.planning.problem_config.UGVProblemConfig`, the planner's profile of
them in :func:`planner_problem`) and the tracker's. Every knob has one default, in its field
metadata.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from typing import Any, List, Mapping, Optional, Tuple

from .collision_monitor import MonitorConfig
from .problem_config import UGVProblemConfig
from .workspace import WorkspaceSettings
from ..core.settings import (
    get_setting,
    iter_settings,
    setting,
    settings_from_mapping,
    settings_paths,
    updated,
    validate_settings,
)
from ..obstacles.tracking import TrackerConfig
from ..perception.world_model import WorldModelConfig


def planner_problem() -> UGVProblemConfig:
    """
    Return the NLP settings of the receding-horizon planner: its defaults, stated once.

    ``w_effort`` 0.1 keeps plans near minimum time: on 37 random scenarios the executed time to
    goal was 1.06x the minimum-time optimum (1.24x with 1, 1.02x with 0.02 or with ``objective:
    time``, at 25-80 % more solve time). One check point per interval: the dense check and the
    margin still guarantee the clearance, and on 40 random scenarios it halved the median
    replan time against 3 with the same success. The margin absorbs tracking error and
    prediction noise; the acceleration limits hold between the nodes too, so plans stay
    trackable; re-integrating each plan is left off (a few ms per solve). Static structure the
    slots cannot hold goes into a corridor of 8-plane regions (corridor on demand).
    """
    return UGVProblemConfig(
        w_effort=0.1,
        margin=0.15,
        check_points=1,
        limits_between_nodes=True,
        verify_integration=False,
        corridor_planes=8,
    )


@dataclass
class PlannerConfig:
    """
    Settings of the receding-horizon planner (units: m, s, rad; see the field metadata).

    ``problem`` is the NLP's own settings (:class:`UGVProblemConfig`, with the planner's
    defaults from :func:`planner_problem`); its fields keep their own names (``nodes``,
    ``margin``, ...) in scenario files and ROS parameters. ``tracker`` is the obstacle
    tracker's. Build one from flat names with :meth:`from_mapping`, change one with
    :meth:`updated`.
    """

    problem: UGVProblemConfig = setting(
        description="The NLP's settings (its fields keep their own names).",
        factory=planner_problem,
        flatten=True,
    )

    replan_period: float = setting(0.2, "Period of the periodic replans, s.", low=0.02, high=5.0)
    solve_budget: float = setting(
        0.1,
        "Wall-time cap of one solve, and the look-ahead of the latency compensation, s.",
        low=0.005,
        high=2.0,
        rebuild=True,
    )
    timing: str = setting(
        "wall",
        "How a solve is bounded: wall (IPOPT wall-time cap budget / slowdown; the node's "
        "default) or iterations (reproducible on any machine: a cap of budget / "
        "(iteration_cost x slowdown) iterations, and replans timed as iterations x "
        "iteration_cost x slowdown); budget is solve_budget, stretched by "
        "min_solve_iterations.",
        choices=("wall", "iterations"),
        rebuild=True,
    )
    iteration_cost: float = setting(
        0.003,
        "Modelled cost of one IPOPT iteration with timing: iterations, s (about this machine's "
        "at N = 20: 2.5-3.5 ms).",
        low=1e-5,
        high=1.0,
        rebuild=True,
    )
    slowdown: float = setting(
        1.0,
        "Emulate a computer this many times slower: each iteration costs this many times more "
        "(the budget is then stretched by min_solve_iterations).",
        low=1.0,
        high=100.0,
        rebuild=True,
    )
    min_solve_iterations: int = setting(
        30,
        "A slower computer plans further ahead instead of solving less: the solve budget "
        "grows to hold this many IPOPT iterations at iteration_cost x slowdown each (0 keeps "
        "solve_budget as it is).",
        low=0,
        high=1000,
        rebuild=True,
    )
    horizon: float = setting(
        8.0, "Length of the bounded horizon used when the goal is far, s.", low=1.0, high=60.0
    )
    max_free_time: float = setting(
        20.0,
        "Largest estimated time to go for which the goal is planned with a free final time, s.",
        low=1.0,
        high=120.0,
    )
    path_tolerance: float = setting(
        0.5,
        "With a global path: how far the straight line from the vehicle to the horizon's target"
        " may leave the path, m (the target is the farthest point along it that keeps this).",
        low=0.05,
        high=100.0,
    )
    w_terminal: float = setting(
        2.0, "Weight of the time-to-go cost in bounded-horizon mode.", low=0.0, high=100.0
    )
    goal_tolerance: float = setting(
        0.3, "Goal reached within this distance, m.", low=0.01, high=5.0
    )
    yaw_tolerance: float = setting(
        0.35,
        "Goal reached within this heading error, rad; inf: a position-only goal (the NLP "
        "leaves the final heading free).",
        low=0.01,
        high=math.inf,
        finite=False,
    )
    rest_speed: float = setting(
        0.1,
        "Goal reached only when slower than this: at rest, not flying through, m/s.",
        low=0.001,
        high=5.0,
    )
    rest_yaw_rate: float = setting(
        0.3,
        "Goal reached only when turning slower than this, rad/s.",
        low=0.001,
        high=10.0,
    )
    deviation_threshold: float = setting(
        0.6, "Position error from the plan that triggers a replan, m.", low=0.05, high=10.0
    )
    final_approach: float = setting(
        0.8,
        "Remaining plan time below which periodic replans stop (events still replan), s.",
        low=0.0,
        high=10.0,
    )
    k_along: float = setting(1.0, "Along-track feedback gain, 1/s.", low=0.0, high=10.0)
    track_gain: float = setting(
        1.0,
        "Cross-track natural frequency per unit speed, rad/m (capped by track_bandwidth).",
        low=0.0,
        high=20.0,
    )
    track_bandwidth: float = setting(
        1.5, "Cap on the cross-track natural frequency, rad/s.", low=0.0, high=20.0
    )
    track_damping: float = setting(
        0.8, "Damping ratio of the cross-track error dynamics.", low=0.0, high=5.0
    )
    command_latency: float = setting(
        0.0,
        "Known delay between a command and its effect: added to the look-ahead, and the "
        "command leads the plan by it, s.",
        low=0.0,
        high=1.0,
    )
    feedforward_lead: Optional[float] = setting(
        None,
        "Further lead of the command's reference, s (-1: automatic, half the measured interval "
        "between commands, as a command holds for a whole period; 0.025 s until measured).",
        kind="float", low=0.0, high=1.0, optional=True, none_as=-1.0,
    )
    sensing_range: float = setting(
        math.inf,
        "Observations whose circle is farther than this are ignored, m (inf: no limit).",
        low=0.0,
        strict=True,
        finite=False,
    )
    corridor_box: float = setting(
        1.5,
        "Half-width of the box of each convex free region around a route piece, and its reach "
        "beyond the piece's ends, m (with corridor_planes > 0).",
        low=0.2,
        high=20.0,
    )
    corridor_piece: float = setting(
        1.5,
        "Longest route piece one free region is built around, m (pieces are split further in "
        "clutter).",
        low=0.5,
        high=20.0,
    )
    route_resolution: float = setting(
        0.5,
        "Cell size of the route grid, m (the grid is bounded: see MAX_ROUTE_CELLS).",
        low=0.05,
        high=10.0,
    )
    control_authority: float = setting(
        0.9,
        "Fraction of the base's acceleration limits the plans may use (the rest is left to "
        "the feedback).",
        low=0.1,
        high=1.0,
        rebuild=True,
    )
    state_limit_factor: float = setting(
        1.5,
        "A state estimate faster than this multiple of the vehicle's speed or yaw-rate limit "
        "(plus 0.1) is a fault and ignored, like stale odometry.",
        low=1.0,
        high=10.0,
    )
    tracker: TrackerConfig = setting(
        description="Obstacle tracker settings.", factory=TrackerConfig
    )
    monitor: MonitorConfig = setting(
        description="Collision monitor on every command (independent of the optimiser).",
        factory=MonitorConfig,
    )
    world: WorldModelConfig = setting(
        description="World model settings (scans and maps in, static structure and movers out).",
        factory=WorldModelConfig,
    )
    workspace: WorkspaceSettings = setting(
        description="How the workspace is chosen: the bounds.* box, the map's extent or a "
        "window that moves with the vehicle and the goal.",
        factory=WorkspaceSettings,
    )

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first invalid field."""
        validate_settings(self)

    @classmethod
    def setting_names(cls) -> List[str]:
        """Return the public names of every setting (problem fields flattened)."""
        return list(settings_paths(cls))

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], where: str = "") -> "PlannerConfig":
        """Build settings from flat names (``nodes``, ``margin``, ``tracker: {...}``, ...)."""
        return settings_from_mapping(cls, data, where)

    def updated(self, **changes: Any) -> "PlannerConfig":
        """Return a copy with some settings changed, by their public names."""
        return updated(self, **changes)

    @classmethod
    def rebuild_names(cls) -> List[str]:
        """Return the public names of the settings whose change needs the NLP rebuilt."""
        return [name for name, _, spec, _ in iter_settings(cls) if spec.rebuild]

    def rebuild_key(self) -> Tuple[object, ...]:
        """Return the values of the settings that shape the NLP (equal keys share one NLP)."""
        paths = settings_paths(type(self))
        key = []
        for name in self.rebuild_names():
            value = get_setting(self, paths[name])
            key.append(tuple(sorted(value.items())) if isinstance(value, dict) else value)
        return tuple(key)

    def budget(self) -> float:
        """
        Return the effective solve budget, s: the look-ahead of every plan and its solve's cap.

        It is ``solve_budget``, stretched on a slow computer to hold ``min_solve_iterations``
        iterations of ``iteration_cost x slowdown`` each: a cold solve needs 20-35 iterations
        (a warm one 3-10), and a cap below that makes every cold solve fail, so the vehicle
        would stand on fallbacks. A longer budget plans from a state predicted further ahead;
        meanwhile the vehicle follows its verified continuation (measured in the README's
        slow-computer section).
        """
        return max(self.solve_budget,
                   self.min_solve_iterations * self.iteration_cost * self.slowdown)

    def problem_config(self) -> UGVProblemConfig:
        """
        Return the NLP settings: ``problem`` with the solver capped by :meth:`budget`.

        ``timing: wall`` caps IPOPT's wall time at ``budget / slowdown``; ``timing:
        iterations`` caps its iterations at ``budget / (iteration_cost x slowdown)`` and
        lifts the wall-time cap, so the same inputs give the same plans on any machine.
        """
        solver = self.problem.solver
        budget = self.budget()
        if self.timing == "iterations":
            cap = max(int(budget / (self.iteration_cost * self.slowdown) + 1e-9), 1)
            solver = replace(solver, max_wall_time=math.inf, max_iter=min(solver.max_iter, cap),
                             warm_max_iter=min(solver.warm_max_iter, cap))
        else:
            wall = min(solver.max_wall_time, budget / self.slowdown)
            solver = replace(solver, max_wall_time=wall)
        return replace(self.problem, solver=solver)

    def compute_time(self, wall: float, iterations: int) -> float:
        """Return a replan's time: measured (``wall``) or modelled from its iterations."""
        if self.timing == "iterations":
            return iterations * self.iteration_cost * self.slowdown
        return wall * self.slowdown
