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
Receding-horizon planner: repeated, warm-started PS solves with tracking, fallbacks and safety.

:class:`RecedingHorizonPlanner` is the one planner object that the ROS 2 node, the ROS-free
simulator and the benchmarks all drive through the :class:`~ugv_ps_planner.interfaces.LocalPlanner`
protocol. It imports no ROS.

Inputs: time-stamped state estimates of the planning reference point, a goal, and raw obstacle
observations (identity, centre, radius, stamp). An
:class:`~ugv_ps_planner.obstacles.ObstacleTracker` estimates obstacle velocities; predictions
are constant-velocity circles whose radius grows with prediction time by a multiple of the
velocity uncertainty.

Outputs: the current plan (a timed trajectory, evaluable at any time) and the command ``(v,
omega)`` for any time: the plan's feed-forward plus a trajectory-tracking feedback term.

**Replanning.** Every ``replan_period``, and at once on events: a new goal, a new obstacle track,
a prediction under which the current plan would collide, a tracking deviation beyond
``deviation_threshold``, or the end of the plan. Each solve plans from the state *predicted at
the moment the plan will be applied* (``now + solve_budget + command_latency``: latency
compensation), obtained by propagating the latest estimate through the commands the current
plan will issue until then; obstacles are predicted to the same instant. Each solve is
warm-started from the previous one shifted in time (primal and dual).

**Horizon policy.** A route to the goal around the static obstacles is kept on a grid
(:mod:`ugv_ps_planner.route`). When the estimated time to go along it, ``L / v_max + v_max /
a_max``, is at most ``max_free_time``, the NLP has a free final time and the goal as its terminal
state: a true minimum-time plan to the goal. Beyond that, the NLP has a fixed horizon of
``horizon`` seconds, a free terminal state, and a time-to-go cost toward a target point on the
route ``v_max * horizon`` ahead, so the solve size never grows with the distance. The switch
between the two modes (either way) is a cold solve.

**Time budget and fallback.** IPOPT runs with a wall-time cap of ``solve_budget``. When a solve
fails or is rejected by the dense check, the previous plan is kept if it is still collision-free
under the new prediction; otherwise the vehicle brakes at its deceleration limit, turning (among
a few candidate yaw rates) the way that keeps the most clearance. Every failure and fallback is
counted in :class:`~ugv_ps_planner.interfaces.PlannerStats`.

**Goal reached.** Within ``goal_tolerance`` (m) and ``yaw_tolerance`` (rad): the plan is cleared
and the command is zero until a new goal arrives.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
import math
from typing import List, Optional, Tuple

from .problem import OBJECTIVES, UGVProblemConfig
from ..core.settings import setting, spec_of, validate_settings
from ..obstacles.tracking import TrackerConfig
from ..ocp.solver import SolverOptions


@dataclass
class PlannerConfig:
    """
    Settings of the receding-horizon planner (units: m, s, rad; see the field metadata).

    ``check_points`` 1: the dense check and the margin still guarantee the clearance, and on 40
    random scenarios it halved the median replan time against 3 with the same success.
    ``w_effort`` 0.1 keeps plans near minimum time: on 37 random scenarios the executed time to
    goal was 1.06x the minimum-time optimum (1.24x with 1, 1.02x with 0.02 or with ``objective:
    time``, at 25-80 % more solve time).
    """

    nodes: int = setting(
        20, "Polynomial degree N of each solve.", low=2, high=100, rebuild=True
    )
    slots: int = setting(
        8, "Obstacle slots of the NLP (the most relevant tracks fill them).", low=0, high=64,
        rebuild=True,
    )
    check_points: Optional[int] = setting(
        1,
        "Clearance check points per node interval (-1: the optimiser's automatic choice).",
        kind="int",
        low=0,
        high=20,
        optional=True,
        none_as=-1,
        rebuild=True,
    )
    objective: str = setting(
        "time_effort", "Objective of each solve.", choices=OBJECTIVES, rebuild=True
    )
    w_effort: float = setting(
        0.1, "Weight of the control effort in the time_effort objectives.", low=0.0, high=100.0
    )
    w_clearance: float = setting(
        1.0, "Weight of the clearance term of time_effort_clearance.", low=0.0, high=100.0
    )
    margin: float = setting(
        0.15, "Clearance the plans keep from the predicted circles, m.", low=0.0, high=2.0
    )
    replan_period: float = setting(0.2, "Period of the periodic replans, s.", low=0.02, high=5.0)
    solve_budget: float = setting(
        0.1,
        "Wall-time cap of one solve, and the look-ahead of the latency compensation, s.",
        low=0.005,
        high=2.0,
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
    w_terminal: float = setting(
        2.0, "Weight of the time-to-go cost in bounded-horizon mode.", low=0.0, high=100.0
    )
    goal_tolerance: float = setting(
        0.3, "Goal reached within this distance, m.", low=0.01, high=5.0
    )
    yaw_tolerance: float = setting(
        0.35, "Goal reached within this heading error, rad.", low=0.01, high=math.pi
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
    feedforward_lead: float = setting(
        0.025,
        "Further lead of the command's reference, s (half a control period: a command holds "
        "for a whole period).",
        low=0.0,
        high=1.0,
    )
    sensing_range: float = setting(
        math.inf,
        "Observations whose circle is farther than this are ignored, m (inf: no limit).",
        low=0.0,
        strict=True,
        finite=False,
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
    limits_between_nodes: bool = setting(
        True,
        "Enforce the acceleration limits at the check points too, so plans stay trackable.",
        rebuild=True,
    )
    verify_integration: bool = setting(
        False, "Also re-integrate each plan with CVODES (adds a few ms per solve)."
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

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first invalid field."""
        validate_settings(self)

    @classmethod
    def field_names(cls) -> List[str]:
        """List the configurable scalar fields (``tracker`` excluded)."""
        return [f.name for f in fields(cls) if f.name != "tracker"]

    @classmethod
    def rebuild_fields(cls) -> List[str]:
        """Fields whose change needs the NLP rebuilt."""
        return [f.name for f in fields(cls) if spec_of(f) is not None and spec_of(f).rebuild]

    def rebuild_key(self) -> Tuple[object, ...]:
        """Return the values of the fields that shape the NLP (equal keys share one NLP)."""
        return tuple(getattr(self, name) for name in self.rebuild_fields())

    def problem_config(self) -> UGVProblemConfig:
        """Return the optimiser settings these planner settings imply."""
        return UGVProblemConfig(
            nodes=self.nodes,
            objective=self.objective,
            w_effort=self.w_effort,
            w_clearance=self.w_clearance,
            slots=self.slots,
            check_points=self.check_points,
            margin=self.margin,
            limits_between_nodes=self.limits_between_nodes,
            verify_integration=self.verify_integration,
            solver=SolverOptions(max_wall_time=self.solve_budget),
        )
