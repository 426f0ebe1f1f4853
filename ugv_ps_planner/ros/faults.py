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
The fault catalogue: every input and timing fault the node must survive, with its safe outcome.

Each :class:`~ugv_ps_planner.ros.fault_injection.Fault` here tampers with the simulated world's
messages (future or lagging stamps, duplicate identities, floods, impossible speeds, backwards
stamps) or abuses the node (clocks, parameters, goal floods), and checks its own expected
outcome beside the common ones (no contact, no callback exception). :data:`CATALOGUE` lists
them in the order of the issue that reported them.
"""

from __future__ import annotations

import math
from typing import Any, Callable, List, Optional, Tuple

from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.serialization import serialize_message
from visualization_msgs.msg import MarkerArray

from . import conversions as conv
from .fault_injection import Fault, Outcome, POST_ON_PATH, stamp_shifted, world
from .sim_node import SimNode


class FutureStamp(Fault):
    """The walker's first marker is stamped 60 s ahead; later ones are right."""

    name = "future_stamp"
    what = "first marker of a walker stamped 60 s in the future"
    expected = "stamp clamped and counted; walker tracked; no contact"
    scenario = world(
        "{name: walker, radius: 0.5, waypoints: [[0, 8.0, 2.5], [1.5, 8.0, 0.0], [60, 8.0, 0.0]]}"
    )

    def markers(self, msg: MarkerArray, t: float) -> List[Any]:
        if not self.seen.get("sent") and msg.markers:
            for m in msg.markers:
                m.header.stamp = stamp_shifted(m.header.stamp, 60.0)
            self.seen["sent"] = True
        return [msg]

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        clamped = int(outcome.diagnostics.get("stamps_clamped", "0"))
        return clamped >= 1, f"stamps_clamped {clamped}"


class LaggingStamps(Fault):
    """Every marker is stamped 1.5 s late (a sensor with a constant lag)."""

    name = "lagging_stamps"
    what = "every marker stamped 1.5 s old (> tracker.timeout)"
    expected = "observations predicted forward, post kept; no contact"

    def markers(self, msg: MarkerArray, t: float) -> List[Any]:
        for m in msg.markers:
            m.header.stamp = stamp_shifted(m.header.stamp, -1.5)
        return [msg]

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        tracked = outcome.observed.get("max_tracked", 0)
        return tracked >= 1, f"tracked {tracked}"


class DuplicateIdentity(Fault):
    """Two posts 4 m apart are sent with the same ``(ns, id)``."""

    name = "duplicate_identity"
    what = "two posts 4 m apart sent with one (ns, id)"
    expected = "kept as two tracks, counted; no contact"
    scenario = world(POST_ON_PATH + ", {name: twin, x: 8.0, y: 4.0, radius: 0.5}")

    def markers(self, msg: MarkerArray, t: float) -> List[Any]:
        for m in msg.markers:
            m.id = 0
        return [msg]

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        duplicates = int(outcome.diagnostics.get("duplicate_identities", "0"))
        return duplicates >= 1, f"duplicate_identities {duplicates}"


def decoy_array(count: int, ns: str, stamp: Time, first_id: int = 0) -> MarkerArray:
    """``count`` small circles far from the path (x 22-28, y -12..12), fresh ids from first_id."""
    rng = np.random.default_rng(first_id)
    xs = rng.uniform(22.0, 28.0, count)
    ys = rng.uniform(-12.0, 12.0, count)
    return MarkerArray(
        markers=[
            conv.obstacle_marker(ns, first_id + i, float(x), float(y), 0.1, "odom", stamp, 1.0)
            for i, (x, y) in enumerate(zip(xs, ys))
        ]
    )


class MarkerFlood(Fault):
    """5,000-marker arrays at 7 Hz for 6 s, beside the real obstacle array."""

    timed = True
    name = "marker_flood_5000"
    what = "5,000-marker arrays at 7 Hz for 6 s"
    expected = "refused undecoded; vehicle stops while flooded, then goes on; cmd p99 <= 1.5x"
    duration = 18.0

    def __init__(self) -> None:
        super().__init__()
        self._blob: Optional[bytes] = None
        self._last = -math.inf

    def tick(self, node: SimNode, t: float) -> None:
        if t > 6.0 or t - self._last < 1.0 / 7.0:
            return
        self._last = t
        if self._blob is None:
            self._blob = serialize_message(decoy_array(5000, "flood", node.stamp()))
        node._obs_pub.publish(self._blob)

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        refused = int(outcome.diagnostics.get("refused_arrays", "0"))
        still = outcome.observed.get("max_speed_flooded", math.inf)
        ok = refused >= 20 and still < 0.3
        return ok, f"refused {refused}, top speed while flooded {still:.2f} m/s"


class MarkerOverCap(Fault):
    """The real post arrives inside 350-marker arrays (above max_markers, under the refusal)."""

    timed = True
    name = "markers_over_cap"
    what = "the post sent inside 350-marker arrays at 10 Hz"
    expected = "nearest 200 kept, rest counted; post avoided; cmd p99 <= 1.5x"

    def __init__(self) -> None:
        super().__init__()
        self._pad: Optional[MarkerArray] = None

    def markers(self, msg: MarkerArray, t: float) -> List[Any]:
        stamp = msg.markers[0].header.stamp if msg.markers else Time()
        if self._pad is None:
            self._pad = decoy_array(350 - len(msg.markers), "pad", stamp)
        for m in self._pad.markers:
            m.header.stamp = stamp
        return [MarkerArray(markers=self._pad.markers + list(msg.markers))]

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        ok = outcome.drops >= 150
        return ok, f"markers dropped {outcome.drops}"


class IdentityChurn(Fault):
    """300 fresh identities per array at 10 Hz plus a goal change every 0.1 s."""

    timed = True
    name = "identity_churn"
    what = "300 fresh-identity markers at 10 Hz plus goals at 10 Hz"
    expected = "no exception (no shared-state race); no contact"
    duration = 16.0

    def __init__(self) -> None:
        super().__init__()
        self._next_id = 0
        self._last = -math.inf
        self._churn: Optional[MarkerArray] = None

    def markers(self, msg: MarkerArray, t: float) -> List[Any]:
        stamp = msg.markers[0].header.stamp if msg.markers else Time()
        if self._churn is None:
            self._churn = decoy_array(300, "fresh", stamp)
        for m in self._churn.markers:  # the same places under fresh identities
            m.id = self._next_id
            m.header.stamp = stamp
            self._next_id += 1
        return [msg, self._churn]

    def tick(self, node: SimNode, t: float) -> None:
        if t > 8.0 or t - self._last < 0.1:
            return
        self._last = t
        y = 0.5 if int(t * 10) % 2 else -0.5
        node.publish_goal_pose(16.0, y, 0.0)

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        replans = int(outcome.diagnostics.get("replans", "0"))
        return replans > 20, f"replans {replans}"


class ParkedTarget(Fault):
    """The vehicle waits at its goal; a runner heads for it at 5 m/s, 3 s from sensing."""

    name = "parked_target"
    what = "a runner at 5 m/s heading for the parked vehicle (3 s warning)"
    expected = "evades; no contact"
    scenario = world(
        "{name: runner, radius: 0.5, waypoints: [[0, 2.0, 25.0], [6, 2.0, 25.0],"
        " [11.0, 2.0, 0.0], [14.0, 2.0, -15.0]]}",
        goal=(2.0, 0.0),
    )
    duration = 16.0
    must_reach = False

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        evasions = int(outcome.diagnostics.get("evasions", "0"))
        return evasions >= 1, f"evasions {evasions}"


class FlyThrough(Fault):
    """
    A fast vehicle (10 m/s, 1 rad/s) with 0.3 s of actuation delay the node is not told about.

    It lags its plan and runs through the goal tolerance at speed.
    """

    name = "fly_through"
    what = "fast vehicle (10 m/s, 1 rad/s, 0.3 s unknown delay) through the goal tolerance"
    expected = "reached only at rest, inside the tolerance"
    scenario = world(
        goal=(24.0, 2.0),
        extra="vehicle: {radius: 0.42, v_max: 10.0, omega_max: 1.0, accel_max: 5.0, "
        "alpha_max: 2.0}\nlatency: 0.3",
    )
    duration = 20.0

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        return outcome.final_error < 0.35, f"final error {outcome.final_error:.2f} m"


class ImpossibleSpeed(Fault):
    """Odometry reports 50 m/s for 2 s while the vehicle drives."""

    name = "impossible_speed"
    what = "odometry reports v = 50 m/s from t = 2 to 4 s"
    expected = "odometry dropped as a fault; command never grows; no contact"

    def odometry(self, msg: Odometry, t: float) -> Optional[Odometry]:
        if 2.0 <= t <= 4.0:
            msg.twist.twist.linear.x = 50.0
        return msg

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        before = outcome.observed.get("cmd_before_fault", 0.0)
        during = outcome.observed.get("max_cmd_during_fault", math.inf)
        drops = int(outcome.diagnostics.get("dropped_messages", "0"))
        ok = during <= before + 1e-6 and drops >= 20
        return ok, f"|v_cmd| {before:.2f} before, at most {during:.2f} during"


class BackwardsStamps(Fault):
    """Every fourth odometry message is stamped 0.3 s before the previous one."""

    name = "backwards_stamps"
    what = "every 4th odometry message stamped 0.3 s back"
    expected = "dropped and counted; no contact"

    def __init__(self) -> None:
        super().__init__()
        self._count = 0

    def odometry(self, msg: Odometry, t: float) -> Optional[Odometry]:
        self._count += 1
        if self._count % 4 == 0:
            msg.header.stamp = stamp_shifted(msg.header.stamp, -0.3)
        return msg

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        drops = int(outcome.diagnostics.get("dropped_messages", "0"))
        return drops >= 50, f"dropped {drops}"


class SimTimeSwitch(Fault):
    """``use_sim_time`` is switched on at runtime while nothing publishes /clock."""

    timed = True
    name = "sim_time_switch"
    what = "use_sim_time set true at runtime, no /clock"
    expected = "refused (read-only); cmd_vel keeps its period"

    def tick(self, node: SimNode, t: float) -> None:
        if t >= 1.0 and "result" not in self.seen:
            self.seen["result"] = self.run.set_parameters({"use_sim_time": True})

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        result = self.run.result_of(self.seen.get("result"))
        refused = result is not None and not result[0].successful
        ok = refused
        return ok, "refused: " + (result[0].reason[:60] if result else "no answer")


class NoClock(Fault):
    """The node starts with ``use_sim_time`` and no /clock ever comes."""

    name = "sim_time_no_clock"
    what = "node started with use_sim_time, no /clock"
    expected = "zero cmd_vel at the control rate (watchdog)"
    planner_parameters = {"use_sim_time": True}
    must_reach = False
    duration = 6.0

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        zero = outcome.observed.get("all_commands_zero", False)
        ok = zero and outcome.commands >= 0.7 * 20.0 * (self.duration - 2.0)
        return ok, f"{outcome.commands} commands, all zero: {zero}"


class CostlySettings(Fault):
    """Settings that would exhaust the node, then a legal rebuild while a walker crosses."""

    timed = True
    name = "costly_settings"
    what = "route_resolution 0.02; N 100 x 64 slots x 20 checks; then N 30 rebuilt live"
    expected = "first two refused with the reason; rebuild in background; no contact"
    scenario = world(
        "{name: walker, radius: 0.5, waypoints: [[0, 9.0, 6.0], [2.0, 9.0, 6.0],"
        " [6.0, 9.0, -6.0]]}"
    )

    def tick(self, node: SimNode, t: float) -> None:
        if t >= 0.5 and "fine_grid" not in self.seen:
            self.seen["fine_grid"] = self.run.set_parameters({"route_resolution": 0.02})
            self.seen["huge_nlp"] = self.run.set_parameters(
                {"nodes": 100, "slots": 64, "check_points": 20}
            )
        if t >= 1.0 and "rebuild" not in self.seen:
            self.seen["rebuild"] = self.run.set_parameters({"nodes": 30})

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        fine = self.run.result_of(self.seen.get("fine_grid"))
        huge = self.run.result_of(self.seen.get("huge_nlp"))
        rebuild = self.run.result_of(self.seen.get("rebuild"))
        refused = bool(fine and huge and not fine[0].successful and not huge[0].successful)
        accepted = bool(rebuild and all(r.successful for r in rebuild))
        ok = refused and accepted
        reasons = "; ".join(r[0].reason[:40] for r in (fine, huge) if r)
        return ok, f"refused: {reasons}; rebuild accepted: {accepted}"


class RuntimeChange(Fault):
    """``diagnostics_period`` is changed at runtime; it must take effect."""

    name = "runtime_change"
    what = "diagnostics_period 1.0 -> 0.25 s at runtime"
    expected = "applied: /diagnostics at 4 Hz afterwards"

    def tick(self, node: SimNode, t: float) -> None:
        if t >= 1.0 and "result" not in self.seen:
            self.seen["result"] = self.run.set_parameters({"diagnostics_period": 0.25})

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        times = [t for t in self.run.diagnostic_times if t > self.run.started + 3.0]
        period = float(np.median(np.diff(times))) if len(times) > 3 else math.inf
        return abs(period - 0.25) < 0.06, f"diagnostics period {period:.2f} s"


class GoalFlood(Fault):
    """200 goals per second for 8 s, alternating between two poses."""

    timed = True
    name = "goal_flood"
    what = "200 goals/s for 8 s"
    expected = "log lines throttled; cmd p99 <= 1.5x; no contact"

    def tick(self, node: SimNode, t: float) -> None:
        if t <= 8.0:
            node.publish_goal_pose(16.0, 0.5 if int(t * 200) % 2 else -0.5, 0.0)

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        lines = outcome.observed.get("info_lines", 0)
        ok = lines <= 20
        return ok, f"{lines} INFO lines"


class GoalOutside(Fault):
    """Goals outside the workspace bounds, every 0.5 s, after the real one."""

    name = "goal_outside_bounds"
    what = "goals at (80, 0), outside the bounds, every 0.5 s"
    expected = "rejected and counted in dropped_messages; real goal kept"

    def tick(self, node: SimNode, t: float) -> None:
        slot = int(t / 0.5)
        if 1.0 <= t <= 6.0 and slot != self.seen.get("slot"):
            self.seen["slot"] = slot
            node.publish_goal_pose(80.0, 0.0, 0.0)

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        drops = int(outcome.diagnostics.get("dropped_messages", "0"))
        return drops >= 8, f"dropped {drops}"


#: Every fault, in the order of the issue that reported them.
CATALOGUE: Tuple[Callable[[], Fault], ...] = (
    FutureStamp,
    LaggingStamps,
    DuplicateIdentity,
    MarkerFlood,
    MarkerOverCap,
    IdentityChurn,
    ParkedTarget,
    FlyThrough,
    ImpossibleSpeed,
    BackwardsStamps,
    SimTimeSwitch,
    NoClock,
    CostlySettings,
    RuntimeChange,
    GoalFlood,
    GoalOutside,
)


def fault_by_name(name: str) -> Fault:
    """Return a fresh fault of the catalogue by name."""
    for make in CATALOGUE:
        fault = make()
        if fault.name == name:
            return fault
    raise ValueError(f"unknown fault {name!r}")
