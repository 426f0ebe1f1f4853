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
The planner node's ``/diagnostics``: one status with its level, message and values.

:func:`planner_status` turns what the node knows (the planner's frozen snapshot, the input
faults, the node's own counters, the command period) into the level (OK, WARN while braking or
evading, ERROR while inputs are faulted), a one-line message and the key-value list the README
documents. Pure: no rclpy here beyond the status levels.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math
from typing import Any, Deque, Dict, List, Tuple

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np

from ..planning.plans import PlanKind, PlannerSnapshot


@dataclass(frozen=True)
class NodeCounts:
    """What the node itself counted: input faults and command health."""

    stale: bool
    blind: bool
    odom_age: float
    dropped_messages: int
    refused_arrays: int
    watchdog_zeros: int
    nonfinite_commands: int
    callback_exceptions: int


class CommandPeriods:
    """Wall-clock intervals between published commands over the last ``window`` commands."""

    def __init__(self, window: int = 400) -> None:
        self._stamps: Deque[float] = deque(maxlen=window)

    def add(self, stamp: float) -> None:
        """Record one published command (monotonic seconds)."""
        self._stamps.append(stamp)

    def milliseconds(self) -> Dict[str, float]:
        """Return the median, p99 and max interval, ms (nan with fewer than 3 commands)."""
        stamps = np.array(self._stamps)
        if stamps.size < 3:
            return {"median": math.nan, "p99": math.nan, "max": math.nan}
        gaps = np.diff(stamps) * 1e3
        return {
            "median": float(np.median(gaps)),
            "p99": float(np.percentile(gaps, 99)),
            "max": float(gaps.max()),
        }


def level_and_message(snap: PlannerSnapshot, counts: NodeCounts) -> Tuple[bytes, str]:
    """Return the status level and a one-line message: input faults first, then the plan."""
    stats = snap.stats
    if counts.stale:
        return DiagnosticStatus.ERROR, "odometry stale: vehicle stopped"
    if counts.blind:
        return DiagnosticStatus.ERROR, "obstacle input refused (array too large): vehicle stopped"
    if snap.plan_kind == PlanKind.EVADE:
        return DiagnosticStatus.WARN, "evading (fallback)"
    if snap.plan_kind == PlanKind.BRAKE:
        return DiagnosticStatus.WARN, "braking (fallback)"
    if snap.goal is None:
        return DiagnosticStatus.OK, "idle: no goal"
    if snap.reached:
        return DiagnosticStatus.OK, "goal reached"
    if not stats.get("last_usable", True):
        return DiagnosticStatus.WARN, f"last solve failed: {stats.get('solver_status')}"
    return DiagnosticStatus.OK, "planning"


def _box_text(box: Any) -> str:
    """Return a workspace as ``x [lo, hi] y [lo, hi]`` (``none`` without one)."""
    if box is None:
        return "none"
    return f"x [{box.x_min:.1f}, {box.x_max:.1f}] y [{box.y_min:.1f}, {box.y_max:.1f}]"


def planner_status(
    snap: PlannerSnapshot, counts: NodeCounts, periods: Dict[str, float]
) -> Tuple[bytes, str, List[Tuple[str, Any]]]:
    """Return ``(level, message, values)`` of the planner's diagnostic status."""
    stats = snap.stats
    solve = stats.get("solve_ms", {}) or {}
    tracker = snap.tracker

    def number(value: Any) -> float:
        return math.nan if value is None else float(value)

    values = [
        ("solve_ms_last", number(stats.get("solve_ms_last"))),
        ("solve_ms_median", number(solve.get("median"))),
        ("solve_ms_p95", number(solve.get("p95"))),
        ("iterations", stats.get("iterations", 0)),
        ("solver_status", stats.get("solver_status", "none")),
        ("min_predicted_clearance", snap.min_predicted_clearance),
        ("replans", stats.get("replans", 0)),
        ("solver_failures", stats.get("solver_failures", 0)),
        ("fallbacks", stats.get("fallbacks", 0)),
        ("brakes", stats.get("brakes", 0)),
        ("evasions", stats.get("evasions", 0)),
        ("kept_plans", stats.get("kept_plans", 0)),
        ("late_off_course", stats.get("late_off_course", 0)),
        ("safe_stops", stats.get("safe_stops", 0)),
        ("standing_slowdowns", stats.get("standing_slowdowns", 0)),
        ("monitor_slowdowns", stats.get("monitor_slowdowns", 0)),
        ("monitor_stops", stats.get("monitor_stops", 0)),
        ("monitor_sight_limits", stats.get("monitor_sight_limits", 0)),
        ("monitor_late_stops", stats.get("monitor_late_stops", 0)),
        ("workspace_moves", stats.get("workspace_moves", 0)),
        ("cmd_period_ms_median", periods["median"]),
        ("cmd_period_ms_p99", periods["p99"]),
        ("cmd_period_ms_max", periods["max"]),
        ("tracked_obstacles", snap.tracks),
        ("odom_age_s", counts.odom_age),
        ("plan_kind", snap.plan_kind.value),
        ("plan_mode", snap.plan_mode.value or "none"),
        ("path_progress_m", snap.path_progress),
        ("path_deviation_m", snap.path_deviation),
        ("path_length_m", snap.path_length),
        ("workspace_mode", snap.workspace_mode or "none"),
        ("workspace", _box_text(snap.workspace)),
        ("dropped_messages", counts.dropped_messages),
        ("refused_arrays", counts.refused_arrays),
        ("stamps_clamped", tracker.get("future_clamped", 0)),
        ("observations_too_old", tracker.get("too_old", 0)),
        ("maneuvers", tracker.get("maneuvers", 0)),
        ("tracks_released", tracker.get("released", 0)),
        ("duplicate_identities", tracker.get("duplicates", 0)),
        ("tracks_over_capacity", tracker.get("over_capacity", 0)),
        ("rejected_states", sum(snap.rejected_states.values())),
        ("watchdog_zeros", counts.watchdog_zeros),
        ("nonfinite_commands", counts.nonfinite_commands),
        ("callback_exceptions", counts.callback_exceptions),
    ]
    level, message = level_and_message(snap, counts)
    return level, message, values
