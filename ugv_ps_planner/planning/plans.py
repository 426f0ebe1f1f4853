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

from dataclasses import dataclass, field
import math
from typing import Callable, Dict, Optional, Tuple

import numpy as np

from .verification import UGVSolution
from ..core.datatypes import FloatArray, Goal
from ..obstacles.circle import CircleObstacle

#: A fallback manoeuvre is checked against the predicted obstacles this far ahead, s.
FALLBACK_LOOKAHEAD = 3.0


#: Speeds of the evasive fallback candidates, as fractions of ``v_max``.
EVADE_SPEEDS = (1.0, 0.5, -0.5)


#: How long an evasive candidate holds its speed and yaw rate before braking, s.
EVADE_HOLD = 1.5


@dataclass
class TimedPlan:
    """
    A trajectory that starts at absolute time ``t0``.

    ``kind`` is ``optimal`` (a verified solution; ``mode`` ``goal`` or ``horizon``), ``brake``
    (a straight stop) or ``evade`` (an evasive manoeuvre). ``clearance`` is the predicted
    minimum clearance of a fallback over its look-ahead (nan for optimal plans).
    """

    t0: float
    kind: str
    duration: float
    evaluate_fn: Callable[[FloatArray], FloatArray]
    solution: Optional[UGVSolution] = None
    mode: str = ""
    clearance: float = math.nan

    @property
    def is_fallback(self) -> bool:
        """Return True for a stop or an evasion."""
        return self.kind in ("brake", "evade")

    @property
    def t_end(self) -> float:
        """Absolute end time."""
        return self.t0 + self.duration

    def states(self, times: FloatArray) -> FloatArray:
        """States ``(len, 5)`` at absolute ``times`` (held at the ends)."""
        rel = np.clip(np.asarray(times, dtype=float) - self.t0, 0.0, self.duration)
        return self.evaluate_fn(rel)

    def state(self, t: float) -> FloatArray:
        """State at absolute time ``t``."""
        return self.states(np.array([t]))[0]

    def samples(self, t_from: float, count: int = 40) -> Tuple[FloatArray, FloatArray]:
        """``count`` absolute times from ``max(t_from, t0)`` to the end, and the states there."""
        start = min(max(t_from, self.t0), self.t_end)
        times = np.linspace(start, self.t_end, max(count, 2))
        return times, self.states(times)


def optimal_plan(solution: UGVSolution, t0: float, mode: str) -> TimedPlan:
    """Wrap a verified solution as a plan starting at ``t0``."""
    return TimedPlan(t0, "optimal", solution.tf, lambda rel: solution.state(rel), solution, mode)


@dataclass(frozen=True)
class PlannerSnapshot:
    """
    What the planner knows after an update, frozen, for readers in other threads.

    The planning thread owns the planner; the ROS node's executor callbacks (goal checks,
    diagnostics, markers) read only the latest snapshot, which is replaced as a whole.

    Attributes
    ----------
    t : float
        Clock time of the update.
    goal : Goal, optional
        The goal.
    reached : bool
        Goal reached (within the tolerances, at rest).
    plan : TimedPlan, optional
        The plan in use (or about to take over), None when standing still.
    obstacles : tuple of CircleObstacle
        Every track predicted at ``t`` (inflated).
    min_predicted_clearance : float
        Smallest predicted clearance of ``plan`` from ``t`` on (nan without plan or tracks).
    tracker : dict
        The tracker's counters (clamped, dropped, duplicate, over-capacity observations).
    rejected_states : dict
        State estimates ignored, by cause (non-finite, stale, implausible, backwards).
    stats : dict
        :meth:`PlannerStats.metrics` plus the last solve (``solve_ms_last``,
        ``iterations``, ``solver_status``, ``last_usable``).
    tracks : int
        Number of tracks.

    """

    t: float = -math.inf
    goal: Optional[Goal] = None
    reached: bool = False
    plan: Optional[TimedPlan] = None
    obstacles: Tuple[CircleObstacle, ...] = ()
    min_predicted_clearance: float = math.nan
    tracker: Dict[str, int] = field(default_factory=dict)
    rejected_states: Dict[str, int] = field(default_factory=dict)
    stats: Dict[str, object] = field(default_factory=dict)
    tracks: int = 0

    @property
    def static_obstacles(self) -> Tuple[CircleObstacle, ...]:
        """Return the obstacles that do not move."""
        return tuple(o for o in self.obstacles if not o.moving)
