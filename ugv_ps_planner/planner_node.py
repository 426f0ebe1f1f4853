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
The ROS 2 planning node: a thin rclpy wrapper around :class:`RecedingHorizonPlanner`.

Run it with ``ros2 run ugv_ps_planner planner_node --ros-args --params-file
<share>/config/planner.yaml``.

Topics (relative names, so they follow the node's namespace):

* subscribes ``odom`` (nav_msgs/Odometry, sensor-data QoS; its frame is the planning frame),
  ``goal_pose`` (geometry_msgs/PoseStamped, as RViz's 2D Goal Pose publishes) and ``obstacles``
  (visualization_msgs/MarkerArray: each CYLINDER or SPHERE marker is a circle of radius
  ``scale.x / 2``, ``(ns, id)`` is its identity, DELETE / DELETEALL / lifetime are honoured);
* publishes ``plan`` (nav_msgs/Path, each pose stamped with its time along the trajectory),
  ``cmd_vel`` (geometry_msgs/Twist, or TwistStamped with ``cmd_vel_stamped: true``),
  ``~/predicted_obstacles`` (MarkerArray) and ``/diagnostics`` (diagnostic_msgs/DiagnosticArray).

Threads: solves (up to ``solve_budget`` in IPOPT, mostly with the GIL released) run in a
planning thread of the node's own, woken by each accepted odometry message (so a plan starts
from the freshest estimate) and by a planning timer in its own callback group; the executor's
callbacks (subscriptions, the ``cmd_vel`` timer, diagnostics) never block, so commands keep
flowing at ``control_rate`` during a solve under any executor. ``planner_node`` spins a
SingleThreadedExecutor: rclpy 7.1's MultiThreadedExecutor busy-waits on queued callbacks
(rclpy issue #1452) and made the ``cmd_vel`` period irregular (p99 2.7x nominal against 1.07x).
Only the planning thread changes the planner; the other callbacks only read its current plan.
All times come from the node clock (``use_sim_time`` works).

Safety: stale odometry (older than ``odom_timeout``) gives a zero command and a diagnostic;
messages with NaN/inf, zero quaternions or a foreign frame are dropped with a throttled warning
and counted; a goal outside the bounds or inside an obstacle is rejected; solver failures fall
back as the planner does; a reached goal gives a zero command and an empty path; shutdown
(Ctrl-C, SIGTERM) publishes a zero command before exiting. No callback lets an exception out.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass, replace
import math
import signal
import sys
import threading
import time
from typing import Any, Callable, Deque, Dict, List, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry, Path
import numpy as np
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from visualization_msgs.msg import MarkerArray

from . import conversions as conv
from .interfaces import ObstacleObservation, StateEstimate
from .model import VehicleParams
from .obstacles import surface_clearance, TrackerConfig
from .planner import PlannerConfig, RecedingHorizonPlanner
from .ros_params import descriptor, ParamSpec, specs_for, to_field
from .ugv_problem import Goal, Workspace
from .validation import check_integer, check_number


@dataclass
class NodeConfig:
    """
    Node-level settings.

    Attributes
    ----------
    control_rate : float
        Rate of ``cmd_vel`` and of the planning loop, Hz.
    odom_timeout : float
        Odometry older than this stops the vehicle, s.
    cmd_vel_stamped : bool
        Publish geometry_msgs/TwistStamped instead of Twist.
    base_frame : str
        frame_id of TwistStamped commands.
    plan_points : int
        Poses in each published Path.
    diagnostics_period : float
        Period of /diagnostics, s.
    prediction_display : float
        How far ahead ~/predicted_obstacles shows each obstacle's predicted motion, s.
    warn_period : float
        Shortest interval between two warnings of the same kind, s.
    planning_frame : str
        Frame of odometry, goals and obstacles; empty: the first odometry message's frame.
        Odometry in any other frame is dropped.

    """

    control_rate: float = 20.0
    odom_timeout: float = 0.5
    cmd_vel_stamped: bool = False
    base_frame: str = "base_link"
    plan_points: int = 60
    diagnostics_period: float = 1.0
    prediction_display: float = 3.0
    warn_period: float = 2.0
    planning_frame: str = ""

    def __post_init__(self) -> None:
        for name in (
            "control_rate",
            "odom_timeout",
            "diagnostics_period",
            "prediction_display",
            "warn_period",
        ):
            check_number(name, getattr(self, name), 0.0, strict=True)
        check_integer("plan_points", self.plan_points, 2)


#: Parameters that only take effect at start-up.
READ_ONLY_NODE = ("control_rate", "cmd_vel_stamped", "base_frame", "planning_frame")


def parameter_specs() -> List[ParamSpec]:
    """Every parameter of the node, in declaration order."""
    specs = specs_for(NodeConfig, "node")
    specs = [replace(s, read_only=s.name in READ_ONLY_NODE) for s in specs]
    specs += specs_for(PlannerConfig, "planner", skip=("tracker",))
    specs += specs_for(TrackerConfig, "tracker", prefix="tracker.")
    vehicle = VehicleParams()
    vspecs = specs_for(VehicleParams, "vehicle", prefix="vehicle.", read_only=True)
    specs += [replace(s, default=-vehicle.v_max) if s.field == "v_min" else s for s in vspecs]
    specs += specs_for(Workspace, "bounds", prefix="bounds.", read_only=True)
    return specs


PARAMETER_FILE_HEADER = """\
# Parameters of ugv_ps_planner's planner_node (every declared parameter, with its default).
# Load with:
#   ros2 run ugv_ps_planner planner_node --ros-args --params-file <share>/config/planner.yaml
# Read-only parameters (vehicle.*, bounds.*, control_rate, cmd_vel_stamped, base_frame,
# planning_frame) take effect at start-up; the others can also be changed at runtime (invalid
# values are rejected).
# Generated by `python -m ugv_ps_planner.planner_node --write-params config/planner.yaml`.
"""

#: Section titles of the parameter file, by parameter group.
GROUP_TITLES = {
    "node": "node",
    "planner": "receding-horizon planner",
    "tracker": "obstacle tracker",
    "vehicle": "vehicle (read-only)",
    "bounds": "workspace bounds of the reference point (read-only)",
}


def parameter_file() -> str:
    """Render every declared parameter with its default and description as a params file."""
    lines = [PARAMETER_FILE_HEADER.rstrip("\n"), "/**:", "  ros__parameters:"]
    group = None
    specs = parameter_specs()
    # The planning frame first: it is the one a user most often has to set.
    specs.sort(key=lambda s: s.name != "planning_frame")
    for spec in specs:
        if spec.group != group:
            group = spec.group
            lines.append(f"    # --- {GROUP_TITLES[group]}")
        value = spec.default
        if isinstance(value, bool):
            text = "true" if value else "false"
        elif isinstance(value, str):
            text = f'"{value}"'
        elif isinstance(value, float) and math.isinf(value):
            text = ".inf" if value > 0 else "-.inf"
        else:
            text = repr(value)
        comment = spec.description
        if len(comment) > 70:
            comment = comment[:67] + "..."
        lines.append(f"    {spec.name}: {text}  # {comment}")
    return "\n".join(lines) + "\n"


def build_configs(
    values: Dict[str, Any], specs: Sequence[ParamSpec]
) -> Tuple[NodeConfig, PlannerConfig, VehicleParams, Workspace]:
    """Build the settings objects from parameter values; raise ValueError naming a bad one."""
    groups: Dict[str, Dict[str, Any]] = {
        "node": {},
        "planner": {},
        "tracker": {},
        "vehicle": {},
        "bounds": {},
    }
    for spec in specs:
        groups[spec.group][spec.field] = to_field(spec, values[spec.name])
    try:
        node = NodeConfig(**groups["node"])
        tracker = TrackerConfig(**groups["tracker"])
        planner = PlannerConfig(**groups["planner"], tracker=tracker)
        vehicle = VehicleParams(**groups["vehicle"])
        bounds = Workspace(**groups["bounds"])
    except (TypeError, ValueError) as exc:
        raise ValueError(str(exc)) from None
    if not (bounds.x_min < bounds.x_max and bounds.y_min < bounds.y_max):
        raise ValueError("bounds: x_min < x_max and y_min < y_max are required")
    return node, planner, vehicle, bounds


class Throttle:
    """At most one message per key every ``period`` seconds (wall clock); counts the rest."""

    def __init__(self, period: float) -> None:
        self.period = period
        self._last: Dict[str, float] = {}
        self.counts: Dict[str, int] = {}

    def ready(self, key: str) -> bool:
        """Count an event of ``key``; True when it may be logged now."""
        self.counts[key] = self.counts.get(key, 0) + 1
        now = time.monotonic()
        if now - self._last.get(key, -math.inf) >= self.period:
            self._last[key] = now
            return True
        return False


#: Python thread switch interval in the node's process, s. CasADi takes the GIL back briefly at
#: every IPOPT iteration (to check for Ctrl-C), and with the default 5 ms interval each of those
#: can wait behind the executor's threads; measured on the seed demo, the solver's median time
#: in the node dropped from 37 ms to 27 ms with 0.5 ms (15-20 ms without ROS threads at all).
SWITCH_INTERVAL = 5e-4


class PlannerNode(Node):
    """ROS 2 node around the receding-horizon PS planner (see the module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("ugv_ps_planner", **kwargs)
        sys.setswitchinterval(min(sys.getswitchinterval(), SWITCH_INTERVAL))
        self._specs = parameter_specs()
        for spec in self._specs:
            self.declare_parameter(spec.name, spec.default, descriptor(spec))
        values = {s.name: self.get_parameter(s.name).value for s in self._specs}
        warn_unknown_overrides(self, [s.name for s in self._specs])
        try:
            self.node_config, planner_config, self.vehicle, self.bounds = build_configs(
                values, self._specs
            )
        except ValueError as exc:
            self.get_logger().fatal(f"invalid parameters: {exc}")
            raise
        self.planner = RecedingHorizonPlanner(self.vehicle, planner_config, self.bounds)
        self._lock = threading.Lock()
        self._throttle = Throttle(self.node_config.warn_period)
        self._state: Optional[StateEstimate] = None
        self._odom_rx = -math.inf
        self._frame = ""
        self._observations: List[ObstacleObservation] = []
        self._expiry: Dict[str, float] = {}
        self._deletes: List[str] = []
        self._delete_all = False
        self._goal_request: Optional[Goal] = None
        self._goal: Optional[Goal] = None
        self._pending_config: Optional[PlannerConfig] = None
        self._published_plan: Any = None
        self._stale = True
        self._zero_sent = False
        self._last_markers = 0.0
        self.commands_sent = 0
        self.nonfinite_commands = 0
        #: Wall times of the last published commands (for the jitter diagnostics).
        self._cmd_times: Deque[float] = collections.deque(maxlen=400)
        self._closing = False

        control = MutuallyExclusiveCallbackGroup()
        planning = MutuallyExclusiveCallbackGroup()
        cfg = self.node_config
        self.create_subscription(
            Odometry, "odom", self._on_odom, qos_profile_sensor_data, callback_group=control
        )
        self.create_subscription(
            PoseStamped, "goal_pose", self._on_goal, 10, callback_group=control
        )
        self.create_subscription(
            MarkerArray, "obstacles", self._on_obstacles, 10, callback_group=control
        )
        self._cmd_pub = self.create_publisher(
            TwistStamped if cfg.cmd_vel_stamped else Twist, "cmd_vel", 10
        )
        self._path_pub = self.create_publisher(Path, "plan", 10)
        self._marker_pub = self.create_publisher(MarkerArray, "~/predicted_obstacles", 10)
        self._diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        period = 1.0 / cfg.control_rate
        self.create_timer(period, self._on_control, callback_group=control)
        self.create_timer(period, self._on_plan, callback_group=planning)
        self._diag_timer = self.create_timer(
            cfg.diagnostics_period, self._on_diagnostics, callback_group=control
        )
        self.add_on_set_parameters_callback(self._on_parameters)
        self._plan_event = threading.Event()
        self._plan_thread = threading.Thread(
            target=self._planning_loop, name="ugv_ps_planner.planning", daemon=True
        )
        self._plan_thread.start()
        self.get_logger().info(
            f"ready: N={planner_config.nodes}, slots={planner_config.slots}, control "
            f"{cfg.control_rate:g} Hz, "
            f"cmd_vel {'TwistStamped' if cfg.cmd_vel_stamped else 'Twist'}"
        )

    # ------------------------------------------------------------------ helpers
    def now(self) -> float:
        """Node-clock time in seconds."""
        return self.get_clock().now().nanoseconds * 1e-9

    def _warn(self, key: str, text: str) -> None:
        """Log a throttled warning (every occurrence is counted)."""
        if self._throttle.ready(key):
            self.get_logger().warning(f"{text} [{self._throttle.counts[key]} so far]")

    def _guard(self, name: str, fn: Any, *args: Any) -> None:
        """Run a callback body; log and count any exception instead of letting it out."""
        try:
            fn(*args)
        except Exception as exc:  # noqa: BLE001 - the node must keep running
            if self._closing:
                return  # a callback that outlived destroy_node(): its handles are gone
            if self._throttle.ready(f"exception:{name}"):
                self.get_logger().error(f"{name} failed: {type(exc).__name__}: {exc}")

    # ------------------------------------------------------------------ subscriptions
    def _on_odom(self, msg: Odometry) -> None:
        self._guard("odom", self._handle_odom, msg)

    def _handle_odom(self, msg: Odometry) -> None:
        now = self.now()
        try:
            state = conv.odometry_to_state(msg, self.vehicle.offset_d, now)
        except conv.MessageError as exc:
            self._warn("bad_odom", f"dropped odometry: {exc}")
            return
        age = now - state.t
        if abs(age) > self.node_config.odom_timeout:
            self._warn("bad_odom_stamp", f"dropped odometry stamped {age:+.3g} s from the node "
                       "clock (stale, or a clock mismatch: check use_sim_time)")
            return
        frame = msg.header.frame_id
        with self._lock:
            planning = self._frame or self.node_config.planning_frame
            if planning and frame and frame != planning:
                self._warn("bad_odom_frame", f"dropped odometry in frame '{frame[:40]}': the "
                           f"planning frame is '{planning}'")
                return
            self._frame = planning or frame or "odom"
            self._state = state
            self._odom_rx = now
        self._plan_event.set()  # plan from the freshest estimate: latency starts here

    def _on_goal(self, msg: PoseStamped) -> None:
        self._guard("goal", self._handle_goal, msg)

    def _handle_goal(self, msg: PoseStamped) -> None:
        with self._lock:
            frame = self._frame
        if not frame:
            self._warn("goal_no_odom", "goal ignored: no odometry yet, so no planning frame")
            return
        try:
            goal = conv.pose_to_goal(msg, frame, self.vehicle.offset_d)
        except conv.MessageError as exc:
            self._warn("bad_goal", f"goal rejected: {exc}")
            return
        reason = self._goal_problem(goal)
        if reason:
            if self._throttle.ready("goal_rejected"):
                self.get_logger().error(
                    f"goal rejected: {reason} [{self._throttle.counts['goal_rejected']} so far]"
                )
            return
        with self._lock:
            if self._goal is not None and _same_goal(goal, self._goal):
                return
            self._goal = goal
            self._goal_request = goal
        self.get_logger().info(f"new goal ({goal.x:.2f}, {goal.y:.2f}, yaw {goal.yaw:.2f})")

    def _goal_problem(self, goal: Goal) -> str:
        """Why a goal cannot be accepted, or an empty string."""
        if not self.bounds.contains(goal.x, goal.y):
            b = self.bounds
            return (
                f"({goal.x:.4g}, {goal.y:.4g}) is outside the bounds x [{b.x_min}, {b.x_max}], "
                f"y [{b.y_min}, {b.y_max}]"
            )
        for ob in self.planner.tracker.predict(self.now(), inflate=False):
            if (
                not ob.moving
                and math.hypot(goal.x - ob.x, goal.y - ob.y) < ob.radius + self.vehicle.radius
            ):
                return f"inside obstacle {ob.ident}"
        return ""

    def _on_obstacles(self, msg: MarkerArray) -> None:
        self._guard("obstacles", self._handle_obstacles, msg)

    def _handle_obstacles(self, msg: MarkerArray) -> None:
        with self._lock:
            frame = self._frame
        now = self.now()
        observations, deleted, delete_all, rejected = conv.markers_to_observations(msg, frame, now)
        for reason in rejected:
            self._warn("bad_marker", f"dropped obstacle marker: {reason}")
        with self._lock:
            if delete_all:
                self._observations.clear()
                self._expiry.clear()
                self._delete_all = True
            self._deletes.extend(deleted)
            for ident in deleted:
                self._expiry.pop(ident, None)
            for ob, lifetime in observations:
                self._observations.append(ob)
                if lifetime > 0:
                    self._expiry[ob.ident] = now + lifetime
                else:
                    self._expiry.pop(ob.ident, None)

    # ------------------------------------------------------------------ parameters
    def _on_parameters(self, params: List[Parameter]) -> SetParametersResult:
        values = {s.name: self.get_parameter(s.name).value for s in self._specs}
        for p in params:
            if p.name in values:
                values[p.name] = p.value
        try:
            node, planner, vehicle, bounds = build_configs(values, self._specs)
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        with self._lock:
            self.node_config = replace(
                self.node_config,
                odom_timeout=node.odom_timeout,
                plan_points=node.plan_points,
                prediction_display=node.prediction_display,
                warn_period=node.warn_period,
                diagnostics_period=node.diagnostics_period,
            )
            self._throttle.period = node.warn_period
            self._pending_config = planner
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------------ timers
    def _odom_fresh(self, now: float) -> bool:
        """Odometry received within ``odom_timeout`` (by the node clock)."""
        return now - self._odom_rx <= self.node_config.odom_timeout

    def _on_plan(self) -> None:
        """Planning timer (its own callback group): wake the planning thread, never block."""
        self._plan_event.set()

    def _planning_loop(self) -> None:
        """Run the planning thread: one planning step per wake-up (odometry, or the timer)."""
        while not self._closing:
            if not self._plan_event.wait(0.1):
                continue
            self._plan_event.clear()
            if self._closing:
                return
            self._guard("planning", self._plan_step)

    def _plan_step(self) -> None:
        now = self.now()
        with self._lock:
            state = self._state
            fresh = self._odom_fresh(now)
            observations, self._observations = self._observations, []
            deletes, self._deletes = self._deletes, []
            delete_all, self._delete_all = self._delete_all, False
            expired = [k for k, t in self._expiry.items() if t < now]
            for key in expired:
                del self._expiry[key]
            goal, self._goal_request = self._goal_request, None
            config, self._pending_config = self._pending_config, None
        planner = self.planner
        if config is not None:
            planner.reconfigure(config)
            self.get_logger().info("planner reconfigured")
        if delete_all:
            planner.tracker.reset()
        for ident in deletes + expired:
            planner.tracker.remove(ident)
        if goal is not None:
            planner.set_goal(goal, now)
        if state is None or not fresh:
            if observations:
                planner.tracker.update(observations, now)
            return
        planner.update(state, observations, now)
        self._publish_plan(now)
        if now - self._last_markers > 0.2:
            self._last_markers = now
            stamp = self.get_clock().now().to_msg()
            self._marker_pub.publish(
                conv.obstacle_markers(
                    planner.tracker.predict(now),
                    self._frame,
                    stamp,
                    self.node_config.prediction_display,
                )
            )

    def _publish_plan(self, now: float) -> None:
        """
        Publish the Path when the plan object changed (empty when cleared).

        The header stamp is the stamp of the odometry the plan was computed from, so a
        subscriber can measure the latency from odometry to plan; each pose is stamped with its
        time along the trajectory.
        """
        planner = self.planner
        current = planner.pending or planner.plan
        if planner.goal_reached or planner.goal is None:
            current = None
        if current is self._published_plan:
            return
        self._published_plan = current
        samples = None
        stamp = self.get_clock().now().to_msg()
        if current is not None:
            times, states = current.samples(now, self.node_config.plan_points)
            samples = np.column_stack([times, states])
            if planner.state is not None:
                stamp = conv.seconds_to_stamp(planner.state.t)
        self._path_pub.publish(
            conv.path_message(samples, self._frame, self.vehicle.offset_d, stamp)
        )

    def _on_control(self) -> None:
        self._guard("control", self._control_step)

    def _control_step(self) -> None:
        now = self.now()
        with self._lock:
            state = self._state
            fresh = self._odom_fresh(now)
        if state is None or not fresh:
            if not self._stale and state is not None:
                self.get_logger().warning("odometry is stale: stopping")
            self._stale = True
            self.publish_command(0.0, 0.0)
            return
        if self._stale and state is not None:
            self.get_logger().info("odometry received: control running")
        self._stale = False
        v, w = self.planner.command(state, now)
        self.publish_command(v, w)

    def publish_command(self, v: float, w: float) -> None:
        """Publish a command; a non-finite one is replaced by zero and counted."""
        if not (math.isfinite(v) and math.isfinite(w)):
            self.nonfinite_commands += 1
            v, w = 0.0, 0.0
        msg = conv.twist_message(
            v,
            w,
            self.node_config.cmd_vel_stamped,
            self.node_config.base_frame,
            self.get_clock().now().to_msg(),
        )
        self._cmd_pub.publish(msg)
        self.commands_sent += 1
        self._cmd_times.append(time.monotonic())

    def command_periods_ms(self) -> Dict[str, float]:
        """Median, p99 and max of the recent intervals between published commands (wall ms)."""
        stamps = np.array(self._cmd_times)
        if stamps.size < 3:
            return {"median": math.nan, "p99": math.nan, "max": math.nan}
        gaps = np.diff(stamps) * 1e3
        return {
            "median": float(np.median(gaps)),
            "p99": float(np.percentile(gaps, 99)),
            "max": float(gaps.max()),
        }

    def _on_diagnostics(self) -> None:
        self._guard("diagnostics", self._diagnostics_step)

    def _diagnostics_step(self) -> None:
        now = self.now()
        planner = self.planner
        stats = planner.stats
        last = planner.last_result
        solve = stats.solve_ms()
        periods = self.command_periods_ms()
        clearance = math.nan
        current = planner.plan
        if current is not None and current.kind == "optimal" and planner.tracker.tracks:
            times, states = current.samples(now, 50)
            obs = planner.tracker.predict(now)
            clearance = float(
                surface_clearance(states, times - now, obs, self.vehicle.radius).min()
            )
        with self._lock:
            stale = not self._odom_fresh(now)
            odom_age = now - self._odom_rx
        level, message = DiagnosticStatus.OK, "planning"
        if stale:
            level, message = DiagnosticStatus.ERROR, "odometry stale: vehicle stopped"
        elif planner.goal is None:
            message = "idle: no goal"
        elif planner.goal_reached:
            message = "goal reached"
        elif current is not None and current.kind == "brake":
            level, message = DiagnosticStatus.WARN, (
                "evading (fallback)" if current.mode == "evade" else "braking (fallback)"
            )
        elif last is not None and not last.usable:
            level, message = DiagnosticStatus.WARN, f"last solve failed: {last.status}"
        values = [
            ("solve_ms_last", (stats.solve_times[-1] * 1e3) if stats.solve_times else math.nan),
            ("solve_ms_median", solve["median"] if solve["median"] is not None else math.nan),
            ("solve_ms_p95", solve["p95"] if solve["p95"] is not None else math.nan),
            ("iterations", last.iterations if last is not None else 0),
            ("solver_status", last.status if last is not None else "none"),
            ("min_predicted_clearance", clearance),
            ("replans", stats.replans),
            ("solver_failures", stats.solver_failures),
            ("fallbacks", stats.fallbacks),
            ("brakes", stats.brakes),
            ("evasions", stats.evasions),
            ("kept_plans", stats.kept_plans),
            ("cmd_period_ms_median", periods["median"]),
            ("cmd_period_ms_p99", periods["p99"]),
            ("cmd_period_ms_max", periods["max"]),
            ("tracked_obstacles", len(planner.tracker.tracks)),
            ("odom_age_s", odom_age),
            ("plan_kind", current.kind if current is not None else "none"),
            ("plan_mode", current.mode if current is not None else "none"),
            (
                "dropped_messages",
                sum(v for k, v in self._throttle.counts.items() if k.startswith("bad_")),
            ),
            (
                "callback_exceptions",
                sum(v for k, v in self._throttle.counts.items() if k.startswith("exception:")),
            ),
        ]
        self._diag_pub.publish(
            conv.diagnostics_message(
                "ugv_ps_planner: planner",
                level,
                message,
                values,
                self.get_clock().now().to_msg(),
                self.get_name(),
            )
        )

    def destroy_node(self) -> None:
        """Destroy the node; callbacks still running (a solve in progress) then end quietly."""
        self._closing = True
        event = getattr(self, "_plan_event", None)
        thread = getattr(self, "_plan_thread", None)
        if event is not None:
            event.set()
        if thread is not None and thread.is_alive() and threading.current_thread() is not thread:
            thread.join(timeout=5.0)
        super().destroy_node()

    def stop(self) -> None:
        """Publish zero commands (a few, for lossy links) before shutting down."""
        for _ in range(3):
            try:
                self.publish_command(0.0, 0.0)
            except Exception:  # noqa: BLE001 - context may already be gone
                return


def _same_goal(a: Goal, b: Goal) -> bool:
    """Goals within 1 mm and 1 mrad are the same (re-sent goals do not restart the plan)."""
    return (
        math.hypot(a.x - b.x, a.y - b.y) < 1e-3
        and abs(math.remainder(a.yaw - b.yaw, 2 * math.pi)) < 1e-3
    )


def raise_interrupt(signum: int, frame: Any) -> None:
    """SIGTERM handler: unwind like Ctrl-C so the zero command still goes out."""
    raise KeyboardInterrupt


def warn_unknown_overrides(node: Node, declared: Sequence[str]) -> None:
    """
    Warn about parameters given on the command line or in a file that the node does not have.

    ROS ignores them silently, so a typo in a parameter file would otherwise go unnoticed.
    """
    overrides = getattr(node, "_parameter_overrides", {}) or {}
    known = set(declared) | {"use_sim_time", "qos_overrides", "start_type_description_service"}
    unknown = sorted(
        name for name in overrides if name not in known and not name.startswith("qos_overrides.")
    )
    if unknown:
        node.get_logger().warning(f"unknown parameters ignored: {', '.join(unknown)}")


def run_node(
    make_node: Callable[[], Node],
    make_executor: Callable[[], Executor],
    args: Optional[List[str]] = None,
    on_exit: Optional[Callable[[Any], None]] = None,
) -> None:
    """
    Initialise rclpy, spin one node until Ctrl-C or SIGTERM, then clean up.

    Bad command-line arguments, an unreadable parameter file, rejected parameter values and
    invalid scenario files end the process with a one-line message and exit code 2 (no
    traceback). ``on_exit`` runs before the node is destroyed (e.g. to send a zero command).
    """
    try:
        rclpy.init(args=args, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    except Exception as exc:  # noqa: B902 - rcl reports bad arguments as RCLError
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    signal.signal(signal.SIGTERM, raise_interrupt)
    node = None
    code = 0
    try:
        node = make_node()
        executor = make_executor()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, ParameterException) as exc:
        print(f"error: {exc}", file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            if on_exit is not None:
                on_exit(node)
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    if code:
        sys.exit(code)


def main(args: Optional[List[str]] = None) -> None:
    """
    Console entry point: spin the node (single-threaded executor); zero command on exit.

    ``planner_node --write-params FILE`` writes the parameter file with every default instead.
    """
    argv = sys.argv[1:] if args is None else list(args)
    if argv[:1] == ["--write-params"]:
        if len(argv) != 2:
            print("usage: planner_node --write-params FILE", file=sys.stderr)
            sys.exit(2)
        with open(argv[1], "w", encoding="utf-8") as out:
            out.write(parameter_file())
        return
    run_node(PlannerNode, SingleThreadedExecutor, args, PlannerNode.stop)


if __name__ == "__main__":
    main()
