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
Plans: timed trajectories the planner follows, their kinds and modes, and its snapshots.

A :class:`TimedPlan` starts at an absolute time and can be evaluated at any time: a verified
optimal solution (kind :attr:`PlanKind.OPTIMAL`, mode :attr:`PlanMode.GOAL` or
:attr:`PlanMode.HORIZON`), a straight stop (:attr:`PlanKind.BRAKE`) or an evasive manoeuvre
(:attr:`PlanKind.EVADE`). :class:`PlannerSnapshot` is the frozen picture of a planner that other
threads read. The constants here are the fallback manoeuvres' look-ahead and candidates.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
import math
from typing import Callable, Dict, Optional, Tuple

import numpy as np

from .verification import UGVSolution
from ..core.datatypes import FloatArray, Goal, Workspace
from ..obstacles.base import Obstacle

#: A fallback manoeuvre is checked against the predicted obstacles this far ahead, s.
FALLBACK_LOOKAHEAD = 3.0


#: Speeds of the evasive fallback candidates: fractions of ``v_max`` forwards and, negative, of
#: the reverse limit (``-speed_min``).
EVADE_SPEEDS = (1.0, 0.5, -0.5)
#: Speeds (same convention) tried only when no candidate of ``EVADE_SPEEDS`` keeps the margin:
#: a walker faster than half the reverse speed can only be outrun at full reverse, but backing
#: up fast is the manoeuvre a vehicle sees least of, so it is the last resort of the held moves.
LAST_RESORT_SPEEDS = (-1.0,)


#: How long an evasive candidate holds its speed and yaw rate before braking, s.
EVADE_HOLD = 1.5
#: The vehicle "moves" above this speed (m/s) or yaw rate (rad/s): the fallback ranking and the
#: simulator's contacts-while-moving count use the same threshold.
MOVING_SPEED = 0.05


class PlanKind(str, Enum):
    """What a plan is (a ``str`` enum: it compares equal to its value)."""

    OPTIMAL = "optimal"
    KEPT = "kept"
    BRAKE = "brake"
    EVADE = "evade"
    TURN = "turn"
    NONE = "none"


class PlanMode(str, Enum):
    """How an optimal plan ends: at the goal (free final time) or at a bounded horizon."""

    GOAL = "goal"
    HORIZON = "horizon"
    NONE = ""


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

    def __post_init__(self) -> None:
        self.kind = PlanKind(self.kind)
        self.mode = PlanMode(self.mode)

    @property
    def is_fallback(self) -> bool:
        """Return True for a stop, an evasion or a recovery turn."""
        return self.kind in (PlanKind.BRAKE, PlanKind.EVADE, PlanKind.TURN)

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
    return TimedPlan(
        t0, PlanKind.OPTIMAL, solution.tf, lambda rel: solution.state(rel), solution,
        PlanMode(mode),
    )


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
    state_t : float
        Stamp of the state estimate the plan was computed from.
    kept : bool
        The last replan failed and the optimal plan in use was kept (still safe).
    path_progress, path_deviation, path_length : float
        Along the global path being followed: how far the vehicle got (only forward), its
        distance from the path now, the path's length (m; nan without a path).
    workspace : Workspace, optional
        The workspace plans stay in now (:mod:`~ugv_ps_planner.planning.workspace`).
    workspace_mode : str
        How it is chosen: ``fixed``, ``map`` or ``window`` (empty before the first update).

    """

    t: float = -math.inf
    goal: Optional[Goal] = None
    reached: bool = False
    plan: Optional[TimedPlan] = None
    obstacles: Tuple[Obstacle, ...] = ()
    min_predicted_clearance: float = math.nan
    tracker: Dict[str, int] = field(default_factory=dict)
    rejected_states: Dict[str, int] = field(default_factory=dict)
    stats: Dict[str, object] = field(default_factory=dict)
    tracks: int = 0
    state_t: float = math.nan
    kept: bool = False
    path_progress: float = math.nan
    path_deviation: float = math.nan
    path_length: float = math.nan
    workspace: Optional[Workspace] = None
    workspace_mode: str = ""

    @property
    def plan_kind(self) -> PlanKind:
        """
        Return what the vehicle follows.

        Optimal, kept (an optimal plan kept after a failed solve), brake, evade, or none
        (standing still).
        """
        if self.plan is None:
            return PlanKind.NONE
        if self.kept and self.plan.kind == PlanKind.OPTIMAL:
            return PlanKind.KEPT
        return PlanKind(self.plan.kind)

    @property
    def plan_mode(self) -> PlanMode:
        """How the optimal plan in use ends (goal or horizon), or none."""
        return PlanMode.NONE if self.plan is None else PlanMode(self.plan.mode)

    @property
    def static_obstacles(self) -> Tuple[Obstacle, ...]:
        """Return the obstacles that do not move."""
        return tuple(o for o in self.obstacles if not o.moving)
