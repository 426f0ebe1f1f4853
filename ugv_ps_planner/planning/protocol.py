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
What every local planner offers: the protocol the simulator, the benchmarks and the node use.

Every local planner (the PS receding-horizon planner and the baselines) implements
:class:`LocalPlanner`: it receives time-stamped state estimates, a goal and raw obstacle
observations (identity, position, shape, time stamp: never velocities), and returns a
``(v, omega)`` command for any time. What it is doing (the plan, its kind and mode, the tracked
obstacles, the statistics) is read from its frozen :class:`~ugv_ps_planner.planning.plans.
PlannerSnapshot`, so a reader in another thread never touches its internals.
:class:`PlannerStats` are the counters every planner keeps.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Any, Deque, Dict, Optional, Protocol, Sequence, Tuple

import numpy as np

from .plans import PlannerSnapshot
from ..core.datatypes import FloatArray, Goal, ObstacleObservation, StateEstimate

#: Replan timings kept for the statistics (the most recent ones).
SOLVE_WINDOW = 4096


@dataclass
class PlannerStats:
    """
    Counters every planner keeps (the simulator and the node report them).

    Attributes
    ----------
    replans : int
        Trajectory computations attempted.
    solve_times : collections.deque of float
        Wall-clock seconds of the last ``SOLVE_WINDOW`` computations (the whole replan:
        prediction, selection, solve, verification); a bounded window, so a node that runs for
        days does not grow.
    solver_times : collections.deque of float
        Of those, the seconds spent inside the NLP solver.
    solver_failures : int
        Computations that did not produce a usable (verified) plan.
    fallbacks : int
        Times the planner fell back (kept a still-safe old plan, or braked).
    brakes : int
        Fallbacks that replaced the plan by an emergency manoeuvre (a stop or an evasion).
    evasions : int
        Of those, evasive moves (a stop would have been run into).
    kept_plans : int
        Periodic replans not taken because they arrived much later than the safe plan in use.
    late_off_course : int
        Plans not taken because their solve outlasted the budget and, when ready, they would
        have taken over more than ``problem.margin`` from where the vehicle is (also counted
        as solver failures, status ``late_off_course``).
    safe_stops : int
        Plans (new, or kept after a failed solve) cut at their last point from which a straight
        stop keeps the margin, and stopped there: their end was not a safe stop.
    standing_slowdowns : int
        Commands slowed because a person standing (a track seen walking before) could set
        off and reach the vehicle before a stop begun at the next update would end
        (:meth:`~ugv_ps_planner.obstacles.tracking.ObstacleTracker.standing_movers`).
    recovery_turns : int
        Turns in place to face the route, after solves kept failing at rest (kind ``turn``).
    workspace_moves : int
        Times the workspace changed (a window that moved, a map's extent taken).
    monitor_slowdowns, monitor_stops : int
        Commands the collision monitor slowed down or stopped
        (:mod:`~ugv_ps_planner.planning.collision_monitor`).
    monitor_sight_limits : int
        Commands it slowed so that their stop stays in the space the scans saw free.
    monitor_late_stops : int
        Stops it sent whose own braking came within its margin (something appeared inside the
        stopping distance, or the vehicle was already there): the stop it had kept in reserve
        was lost. Zero while everything it sees was seen in time.
    reasons : dict
        Replans by trigger (``periodic``, ``goal``, ``new_obstacle``, ``predicted_collision``,
        ...).
    failure_statuses : dict
        Failed computations by solver status.

    """

    replans: int = 0
    solve_times: Deque[float] = field(default_factory=lambda: deque(maxlen=SOLVE_WINDOW))
    solver_times: Deque[float] = field(default_factory=lambda: deque(maxlen=SOLVE_WINDOW))
    solver_failures: int = 0
    fallbacks: int = 0
    brakes: int = 0
    evasions: int = 0
    kept_plans: int = 0
    late_off_course: int = 0
    safe_stops: int = 0
    standing_slowdowns: int = 0
    recovery_turns: int = 0
    workspace_moves: int = 0
    monitor_slowdowns: int = 0
    monitor_stops: int = 0
    monitor_sight_limits: int = 0
    monitor_late_stops: int = 0
    reasons: Dict[str, int] = field(default_factory=dict)
    failure_statuses: Dict[str, int] = field(default_factory=dict)

    def count_failure(self, status: str) -> None:
        """Count a failed computation and its status."""
        self.solver_failures += 1
        self.failure_statuses[status] = self.failure_statuses.get(status, 0) + 1

    def count_reason(self, reason: str) -> None:
        """Increment the counter of a replan trigger."""
        self.reasons[reason] = self.reasons.get(reason, 0) + 1

    def metrics(self) -> Dict[str, object]:
        """Return the counters under the run-metrics JSON keys (simulator and ROS demo)."""
        return {
            "replans": int(self.replans),
            "solve_ms": self.solve_ms(),
            "solver_failures": int(self.solver_failures),
            "fallbacks": int(self.fallbacks),
            "brakes": int(self.brakes),
            "evasions": int(self.evasions),
            "kept_plans": int(self.kept_plans),
            "late_off_course": int(self.late_off_course),
            "safe_stops": int(self.safe_stops),
            "standing_slowdowns": int(self.standing_slowdowns),
            "recovery_turns": int(self.recovery_turns),
            "workspace_moves": int(self.workspace_moves),
            "monitor_slowdowns": int(self.monitor_slowdowns),
            "monitor_stops": int(self.monitor_stops),
            "monitor_sight_limits": int(self.monitor_sight_limits),
            "monitor_late_stops": int(self.monitor_late_stops),
            "replan_reasons": dict(self.reasons),
            "failure_statuses": dict(self.failure_statuses),
        }

    def solve_ms(self) -> Dict[str, Optional[float]]:
        """Median, 95th percentile and maximum solve time in milliseconds (None if no solves)."""
        if not self.solve_times:
            return {"median": None, "p95": None, "max": None}
        ms = np.asarray(self.solve_times) * 1e3
        return {
            "median": float(np.median(ms)),
            "p95": float(np.percentile(ms, 95)),
            "max": float(ms.max()),
        }


class LocalPlanner(Protocol):
    """What the simulator, the benchmarks and the ROS node need from a planner."""

    name: str
    stats: PlannerStats

    @property
    def snapshot(self) -> PlannerSnapshot:
        """Return the frozen picture of the last update (plan, kind, mode, obstacles, stats)."""

    def set_goal(self, goal: Goal, now: float) -> None:
        """Set (or change) the goal."""

    def clear_goal(self) -> None:
        """Forget the goal: the vehicle stops."""

    def update(
        self, state: StateEstimate, observations: Sequence[ObstacleObservation], now: float
    ) -> None:
        """Ingest a state estimate and the observations since the last call; replan if due."""

    def observe(self, observations: Sequence[ObstacleObservation], now: float) -> Any:
        """Ingest observations without a state estimate (e.g. while odometry is stale)."""

    def forget(self, ident: str) -> None:
        """Forget one obstacle (a DELETE marker)."""

    def forget_all(self) -> None:
        """Forget every obstacle (a DELETEALL marker)."""

    def hold(self, now: float, reason: str) -> None:
        """Stop safely because an input is faulted (stale odometry, refused obstacles)."""

    def command(self, state: Optional[StateEstimate], now: float) -> Tuple[float, float]:
        """Return the ``(v, omega)`` command at ``now`` (always finite; no state: feed-forward)."""

    @property
    def goal_reached(self) -> bool:
        """Return True once the goal is reached (within the tolerances, at rest)."""

    def plan_samples(self, now: float, count: int = 40) -> Optional[FloatArray]:
        """Return the plan from ``now`` on, as rows ``(t, x, y, yaw, v, omega)``, or None."""


class ReconfigurablePlanner(LocalPlanner, Protocol):
    """A planner whose settings change at runtime, with its NLP prepared off its thread."""

    def needs_rebuild(self, config: Any) -> bool:
        """Whether applying ``config`` needs :meth:`prepare` first (a new NLP)."""

    def prepare(self, config: Any) -> Any:
        """Build what ``config`` needs (pure: safe in another thread while this one plans)."""

    def reconfigure(self, config: Any, prepared: Any = None) -> None:
        """Apply ``config`` (with what :meth:`prepare` built, if it needed it)."""

    def effective_config(self) -> Any:
        """Return the settings in use, read from the parts that use them."""
