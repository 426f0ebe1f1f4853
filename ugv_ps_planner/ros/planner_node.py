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

Lifecycle: a managed node (``rclpy.lifecycle``). ``configure`` validates the parameters,
builds the NLP and creates the inputs and outputs; ``activate`` starts publishing commands and
plans; ``deactivate`` publishes one zero ``cmd_vel`` and stops (inputs are still taken, no plan
is made; a goal received while not active is not kept, and a warning says so); ``cleanup``
releases everything (back to unconfigured); ``shutdown`` stops the vehicle if active and
releases everything. While not active, no command is published except that zero.
With ``autostart: true`` (the default, for ``ros2 run`` users) the node configures and
activates itself at start-up; with ``false`` it waits for a lifecycle manager (services
``~/change_state``, ``~/get_state``, ...). ``/diagnostics`` carries the state (``lifecycle``).

Topics (relative names, so they follow the node's namespace):

* subscribes ``odom`` (nav_msgs/Odometry, sensor-data QoS; its frame is the planning frame),
  ``goal_pose`` (geometry_msgs/PoseStamped, as RViz's 2D Goal Pose publishes),
  ``global_plan`` (nav_msgs/Path from any global planner, reliable + volatile: its last pose is
  the goal, the path guides the route; an empty path clears it and keeps the goal; the newest
  of ``goal_pose`` and ``global_plan`` wins, a ``goal_pose`` clears the path) and ``obstacles``
  (visualization_msgs/MarkerArray: a CYLINDER or SPHERE marker is a circle of radius
  ``scale.x / 2``, a CUBE a rotated rectangle, a closed LINE_STRIP a convex polygon; ``(ns,
  id)`` is its identity, DELETE / DELETEALL / lifetime are honoured; see
  :mod:`~ugv_ps_planner.ros.conversions`);
* publishes ``plan`` (nav_msgs/Path, each pose stamped with its time along the trajectory),
  ``cmd_vel`` (geometry_msgs/Twist, or TwistStamped with ``cmd_vel_stamped: true``),
  ``~/predicted_obstacles`` (MarkerArray) and ``/diagnostics`` (diagnostic_msgs/DiagnosticArray).

Threads: the planner belongs to a planning thread of the node's own, woken by each accepted
odometry message and by a planning timer. The executor's callbacks never touch planner state:
they put inputs into the obstacle inbox or under the node's lock, ask the planner for the
command (which only reads the current plan, under its lock), and read the planner's latest
frozen :class:`~ugv_ps_planner.planning.plans.PlannerSnapshot` for goal checks, markers and
diagnostics. A parameter change that needs a new NLP is built in a builder thread while the
current planner keeps planning, and adopted when ready. ``planner_node`` spins a
SingleThreadedExecutor: rclpy 7.1's MultiThreadedExecutor busy-waits on queued callbacks
(rclpy issue #1452) and made the ``cmd_vel`` period irregular.

Time: all times come from the node clock (``use_sim_time`` works; it is read-only after
start-up). A watchdog on the steady clock publishes zero commands whenever the node clock stops
driving the control timer (simulated time without a ``/clock``), so the base is never left
with its last command.

Size: about 650 lines, one responsibility (wiring ROS inputs and outputs to the planner and
its planning thread). Everything that is not wiring lives elsewhere: parameters
(:mod:`~ugv_ps_planner.ros.parameters`), process runtime (:mod:`~ugv_ps_planner.ros.runtime`),
the obstacle inbox (:mod:`~ugv_ps_planner.ros.inbox`), diagnostics
(:mod:`~ugv_ps_planner.ros.diagnostics`) and reconfiguration
(:mod:`~ugv_ps_planner.ros.reconfiguration`).

Safety: every input fault (stale, future, backwards or physically impossible odometry; an
obstacle array too large to decode; NaN/inf, zero quaternions or a foreign frame) is dropped,
counted in ``dropped_messages`` and warned about (throttled); the inputs it leaves the planner
without stop the vehicle. No callback lets an exception out.
"""

from __future__ import annotations

from dataclasses import replace
import math
import sys
import threading
import time
from typing import Any, Dict, List, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg, Odometry, Path
import numpy as np
from rcl_interfaces.msg import ParameterDescriptor, ParameterType, SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.executors import SingleThreadedExecutor
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import LaserScan as LaserScanMsg
from visualization_msgs.msg import MarkerArray

from . import conversions as conv
from .diagnostics import CommandPeriods, NodeCounts, planner_status
from .inbox import decode_message, ObstacleInbox, OCCUPANCY_GRID
from .parameters import (
    build_configs,
    descriptor,
    NodeConfig,
    parameter_file,
    parameter_specs,
    to_ros_value,
)
from .reconfiguration import Reconfigurator, settle_memory
from .runtime import run_node, Throttle, warn_unknown_overrides
from ..core.datatypes import Goal, StateEstimate
from ..core.settings import get_setting, settings_paths
from ..obstacles.base import Obstacle
from ..perception.occupancy import MAX_MAP_CELLS
from ..perception.pose_history import mounted, PoseHistory
from ..perception.scan import MAX_BEAMS
from ..perception.world_model import WorldModel
from ..planning.config import PlannerConfig
from ..planning.plans import PlannerSnapshot
from ..planning.protocol import ReconfigurablePlanner
from ..planning.receding_horizon import RecedingHorizonPlanner

#: Python thread switch interval in the node's process, s. CasADi takes the GIL back briefly at
#: every IPOPT iteration (to check for Ctrl-C), and with the default 5 ms interval each of those
#: can wait behind the executor's threads; measured on the seed demo, the solver's median time
#: in the node dropped from 37 ms to 27 ms with 0.5 ms (15-20 ms without ROS threads at all).
SWITCH_INTERVAL = 5e-4


#: A route request that clears the global path.
CLEAR_PATH = object()

#: The watchdog commands zero when the control timer has not run for this many periods.
WATCHDOG_PERIODS = 3.0


class PlannerNode(LifecycleNode):
    """ROS 2 managed node around the receding-horizon PS planner (see the module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("ugv_ps_planner", **kwargs)
        sys.setswitchinterval(min(sys.getswitchinterval(), SWITCH_INTERVAL))
        self._specs = parameter_specs()
        for spec in self._specs:
            self.declare_parameter(spec.name, spec.default, descriptor(spec))
        self._lock_use_sim_time()
        warn_unknown_overrides(self, [s.name for s in self._specs])
        self._active = False
        self._configured = False
        self._closing = False
        self._entities: List[Any] = []
        self._param_callback: Any = None
        self.commands_sent = 0
        self.nonfinite_commands = 0
        self.watchdog_zeros = 0
        #: Wall times of the last published commands (for the jitter diagnostics).
        self.periods = CommandPeriods()
        self._cmd_pub: Any = None
        if self.get_parameter("autostart").value:
            # Unmanaged start (ros2 run): invalid parameters end the process (exit code 2).
            self._configs()
            if self.trigger_configure() != TransitionCallbackReturn.SUCCESS:
                raise RuntimeError("configure failed (see the log)")
            self.trigger_activate()

    def _configs(self) -> Tuple[NodeConfig, PlannerConfig, Any, Any]:
        """Validate the parameters into the settings; ValueError names the field."""
        values = {s.name: self.get_parameter(s.name).value for s in self._specs}
        # A bounds.* given at start-up (command line, params file, overrides) is a box, even
        # one equal to the default.
        given = any(name.startswith("bounds.") for name in self._parameter_overrides)
        try:
            return build_configs(values, self._specs, given or None)
        except ValueError as exc:
            self.get_logger().fatal(f"invalid parameters: {exc}")
            raise

    # ------------------------------------------------------------------ lifecycle
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Validate the parameters, build the NLP, create the inputs and outputs."""
        try:
            configs = self._configs()
        except ValueError:
            return TransitionCallbackReturn.FAILURE
        self._setup(*configs)
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Start publishing commands and plans."""
        self._active = True
        self.get_logger().info("active: publishing cmd_vel and plan")
        self._plan_event.set()
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Publish one zero command and stop publishing."""
        self._active = False
        self.publish_command(0.0, 0.0, force=True)
        self._plan_event.set()  # the planning thread replaces the plan by a stop
        self.get_logger().info("inactive: one zero cmd_vel sent, no more commands")
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Destroy the planner, its thread and every input and output (back to unconfigured)."""
        self._teardown()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the vehicle (when active) and release everything."""
        if self._active:
            self._active = False
            self.publish_command(0.0, 0.0, force=True)
        self._teardown()
        return TransitionCallbackReturn.SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Release everything after a failed transition (back to unconfigured)."""
        self._active = False
        self._teardown()
        return TransitionCallbackReturn.SUCCESS

    @property
    def lifecycle_state(self) -> str:
        """Label of the current lifecycle state (``unconfigured``, ``inactive``, ``active``...)."""
        return str(self._state_machine.current_state[1])

    def _setup(
        self, node_config: NodeConfig, planner_config: PlannerConfig, vehicle: Any, bounds: Any
    ) -> None:
        """Build the planner and create the subscriptions, publishers, timers and thread."""
        self.node_config, self.vehicle, self.bounds = node_config, vehicle, bounds
        self.planner: ReconfigurablePlanner = RecedingHorizonPlanner(
            self.vehicle, planner_config, self.bounds
        )
        self.reconfigurator = Reconfigurator(self.planner, planner_config, self._log)
        self.snapshot: PlannerSnapshot = self.planner.snapshot
        self._lock = threading.Lock()
        cfg = self.node_config
        self._throttle = Throttle(cfg.warn_period)
        self.inbox = ObstacleInbox(
            self._drop, cfg.max_markers, cfg.max_array_markers, planner_config.tracker.timeout
        )
        self.world = WorldModel(planner_config.world)
        self.poses = PoseHistory(cfg.scan.history, cfg.scan.extrapolation)
        self._world_lock = threading.Lock()
        self._map_received = False
        self._state: Optional[StateEstimate] = None
        self._odom_rx = -math.inf
        self._frame = ""
        self._goal_request: Optional[Goal] = None
        self._goal: Optional[Goal] = None
        #: A new global path for the planning thread: points, CLEAR_PATH, or None (no change).
        self._route_request: Any = None
        self._pending_config: Optional[PlannerConfig] = None
        self._published_plan: Any = None
        self._stale = True
        self._held = False
        self._last_markers = -math.inf
        self._tracker_seen: Dict[str, int] = {}
        self._last_control_wall = time.monotonic()

        if not self._entities:  # configured before: the inputs, outputs and timers were kept
            self._create_entities(cfg)
        self._param_callback = self.add_on_set_parameters_callback(self._on_parameters)
        self._stop_planning = False
        self._plan_event = threading.Event()
        self._plan_thread = threading.Thread(
            target=self._planning_loop, name="ugv_ps_planner.planning", daemon=True
        )
        self._plan_thread.start()
        self._configured = True
        settle_memory()
        self.get_logger().info(
            f"ready: N={planner_config.problem.nodes}, slots={planner_config.problem.slots}, "
            "control "
            f"{cfg.control_rate:g} Hz, "
            f"cmd_vel {'TwistStamped' if cfg.cmd_vel_stamped else 'Twist'}, "
            f"{self._workspace_text()}"
        )

    def _workspace_text(self) -> str:
        """Say how the workspace is chosen (the start-up log line)."""
        policy = self.planner.workspace_policy
        b = policy.current
        if policy.mode == "fixed":
            return (f"workspace: fixed box x [{b.x_min:g}, {b.x_max:g}], y [{b.y_min:g}, "
                    f"{b.y_max:g}] (bounds.*)")
        if policy.settings.mode == "map":
            return ("workspace: the map's extent once a map arrives, until then a window "
                    f"moving with the vehicle and the goal ({policy.settings.margin:g} m margin)")
        return ("workspace: a window moving with the vehicle, the goal and the global path "
                f"({policy.settings.margin:g} m margin; the map's extent when a map arrives "
                "in auto mode; workspace.mode)")

    def _create_entities(self, cfg: NodeConfig) -> None:
        """Create the subscriptions, publishers and timers (once: cleanup keeps them)."""
        control = MutuallyExclusiveCallbackGroup()
        planning = MutuallyExclusiveCallbackGroup()
        perception = MutuallyExclusiveCallbackGroup()
        latched = QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
        self._entities = [
            self.create_subscription(
                Odometry, "odom", self._on_odom, qos_profile_sensor_data, callback_group=control
            ),
            self.create_subscription(
                PoseStamped, "goal_pose", self._on_goal, 10, callback_group=control
            ),
            self.create_subscription(
                Path, "global_plan", self._on_global_plan,
                QoSProfile(depth=2, reliability=ReliabilityPolicy.RELIABLE),
                callback_group=control,
            ),
            self.create_subscription(
                MarkerArray, "obstacles", self._on_obstacles, 10, callback_group=control,
                raw=True,
            ),
            self.create_subscription(
                LaserScanMsg, "scan", self._on_scan, qos_profile_sensor_data,
                callback_group=perception,
            ),
            self.create_subscription(
                OccupancyGridMsg, "map", self._on_map, latched, callback_group=perception,
                raw=True,
            ),
        ]
        self._cmd_pub = self.create_publisher(
            TwistStamped if cfg.cmd_vel_stamped else Twist, "cmd_vel", 10
        )
        self._path_pub = self.create_publisher(Path, "plan", 10)
        self._marker_pub = self.create_publisher(MarkerArray, "~/predicted_obstacles", 10)
        self._diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._entities += [self._cmd_pub, self._path_pub, self._marker_pub, self._diag_pub]
        self._period = 1.0 / cfg.control_rate
        self._entities += [
            self.create_timer(self._period, self._on_control, callback_group=control),
            self.create_timer(self._period, self._on_plan, callback_group=planning),
            self.create_timer(
                self._period,
                self._on_watchdog,
                callback_group=control,
                clock=Clock(clock_type=ClockType.STEADY_TIME),
            ),
        ]
        self._diag_group = control
        self._diag_timer = self.create_timer(
            cfg.diagnostics_period, self._on_diagnostics, callback_group=control
        )

    def _teardown(self) -> None:
        """
        Undo :meth:`_setup`: stop the planning thread and release the planner (the NLP).

        The subscriptions, publishers and timers are kept, and their callbacks do nothing while
        unconfigured, rather than destroyed or cancelled: a transition runs inside the
        executor's service callback, and destroying (or cancelling) an entity that the same
        wait already reported ready ends the executor's spin in rclpy 7.1 ("cannot use
        Destroyable because destruction was requested", "timer is canceled"). The next
        configure uses them again.
        """
        if not self._configured:
            return
        self._configured = False
        self._stop_planning = True
        self._plan_event.set()
        thread = self._plan_thread
        if thread.is_alive() and threading.current_thread() is not thread:
            thread.join(timeout=5.0)
        if self._param_callback is not None:
            self.remove_on_set_parameters_callback(self._param_callback)
            self._param_callback = None
        self.planner = None  # type: ignore[assignment] - the NLP is released

    def _lock_use_sim_time(self) -> None:
        """
        Make ``use_sim_time`` read-only after start-up.

        Switching the clock at runtime would move every time the planner holds into another
        time base (and, without a /clock, stop the node clock); set it at start-up instead.
        """
        self.set_descriptor(
            "use_sim_time",
            ParameterDescriptor(
                description="Use /clock (set at start-up only).",
                read_only=True,
                type=ParameterType.PARAMETER_BOOL,
            ),
        )

    # ------------------------------------------------------------------ helpers
    def now(self) -> float:
        """Node-clock time in seconds."""
        return self.get_clock().now().nanoseconds * 1e-9

    def _warn(self, key: str, text: str, count: int = 1) -> None:
        """Log a throttled warning (every occurrence is counted)."""
        if self._throttle.ready(key, count):
            self.get_logger().warning(f"{text} [{self._throttle.counts[key]} so far]")

    def _log(self, level: str, text: str) -> None:
        """Log at ``level`` (``info``, ``warning``, ``error``)."""
        getattr(self.get_logger(), level)(text)

    def _drop(self, kind: str, text: str, count: int = 1) -> None:
        """Count a dropped input (``dropped_messages``) and warn, throttled."""
        self._warn(f"drop:{kind}", text, count)

    def _guard(self, name: str, fn: Any, *args: Any) -> None:
        """Run a callback body; log and count any exception instead of letting it out."""
        if not self._configured:
            return  # unconfigured (after cleanup): inputs and timers are ignored
        try:
            fn(*args)
        except Exception as exc:  # noqa: BLE001 - the node must keep running
            if self._closing:
                return  # a callback that outlived destroy_node(): its handles are gone
            if self._throttle.ready(f"exception:{name}"):
                self.get_logger().error(f"{name} failed: {type(exc).__name__}: {exc}")

    @property
    def dropped_messages(self) -> int:
        """Every input dropped so far: by the node, the tracker and the planner."""
        snap = self.snapshot
        tracker = snap.tracker
        return (
            self._throttle.total("drop:")
            + tracker.get("too_old", 0)
            + tracker.get("over_capacity", 0)
            + sum(snap.rejected_states.values())
        )

    @property
    def callback_exceptions(self) -> int:
        """Exceptions caught in callbacks so far."""
        return self._throttle.total("exception:")

    # ------------------------------------------------------------------ subscriptions
    def _on_odom(self, msg: Odometry) -> None:
        self._guard("odom", self._handle_odom, msg)

    def _handle_odom(self, msg: Odometry) -> None:
        now = self.now()
        try:
            state = conv.odometry_to_state(msg, self.vehicle.offset_d, now)
        except conv.MessageError as exc:
            self._drop("bad_odom", f"dropped odometry: {exc}")
            return
        age = now - state.t
        if abs(age) > self.node_config.odom_timeout:
            self._drop("odom_stamp", f"dropped odometry stamped {age:+.3g} s from the node "
                       "clock (stale, or a clock mismatch: check use_sim_time)")
            return
        limit = self.reconfigurator.applied.state_limit_factor
        if not self.vehicle.plausible(state.v, state.omega, limit):
            with self._lock:
                self._odom_rx = -math.inf  # a faulty source, not a late one: stale at once
            self._drop("odom_implausible", f"dropped odometry with v {state.v:.3g} m/s, omega "
                       f"{state.omega:.3g} rad/s: beyond {limit:g}x the vehicle's limits (a "
                       "sensor fault); the vehicle stops until odometry is good again")
            self._plan_event.set()
            return
        frame = msg.header.frame_id
        with self._lock:
            last = self._state
            if last is not None and state.t <= last.t:
                backwards = True
            else:
                backwards = False
                planning = self._frame or self.node_config.planning_frame
                if planning and frame and frame != planning:
                    self._drop("odom_frame", f"dropped odometry in frame '{frame[:40]}': the "
                               f"planning frame is '{planning}'")
                    return
                self._frame = planning or frame or "odom"
                self._state = state
                self._odom_rx = now
                self.poses.add(state)
        if backwards:
            self._drop("odom_backwards", f"dropped odometry stamped {last.t - state.t:.3g} s "
                       "before the previous one")
            return
        self._plan_event.set()  # plan from the freshest estimate: latency starts here

    def _on_goal(self, msg: PoseStamped) -> None:
        self._guard("goal", self._handle_goal, msg)

    def _goal_frame(self, kind: str) -> str:
        """
        Return the planning frame for a goal input (``goal``, ``global_plan``).

        Empty, with the input dropped and counted (``<kind>_inactive``, ``<kind>_no_odom``),
        while the node is not active or has no odometry yet.
        """
        if not self._active:
            self._drop(f"{kind}_inactive", f"{kind} ignored: the node is not active (lifecycle "
                       f"state '{self.lifecycle_state}'); send it again after activation")
            return ""
        with self._lock:
            frame = self._frame
        if not frame:
            self._drop(f"{kind}_no_odom", f"{kind} ignored: no odometry yet, so no planning frame")
        return frame

    def _handle_goal(self, msg: PoseStamped) -> None:
        frame = self._goal_frame("goal")
        if not frame:
            return
        try:
            goal = conv.pose_to_goal(msg, frame, self.vehicle.offset_d)
        except conv.MessageError as exc:
            self._drop("bad_goal", f"goal rejected: {exc}")
            return
        self._accept_goal(goal, CLEAR_PATH, "goal", f"new goal ({goal.x:.2f}, {goal.y:.2f}, "
                          f"yaw {goal.yaw:.2f})")

    def _accept_goal(self, goal: Goal, route: Any, kind: str, text: str) -> None:
        """
        Check a goal (bounds, obstacles) and hand it and its route request to the planner.

        ``route`` is the global path's points, or ``CLEAR_PATH`` for a ``goal_pose`` (which
        clears the path). The same goal sent again changes nothing else (a planner server
        republishing its path does not restart the plan; the planner keeps a path it already
        has). ``kind`` names the
        counters (``<kind>_rejected``) and ``text`` the log line.
        """
        reason = self._goal_problem(goal)
        if reason:
            self._drop(f"{kind}_rejected", f"{kind} rejected: {reason}")
            return
        with self._lock:
            self._route_request = route
            if self._goal is not None and _same_goal(goal, self._goal):
                return  # the same goal again (a path re-sent): no cold restart
            self._goal = goal
            self._goal_request = goal
        self._warn_near_bounds(goal)
        if self._throttle.ready(f"{kind}_accepted"):
            count = self._throttle.counts[f"{kind}_accepted"]
            self.get_logger().info(f"{text} [{count} so far]")

    def _on_global_plan(self, msg: Path) -> None:
        self._guard("global_plan", self._handle_global_plan, msg)

    def _handle_global_plan(self, msg: Path) -> None:
        """
        Take a global path: its last pose is the goal, the path guides the route.

        An empty path clears the path and keeps the goal. The newest of ``goal_pose`` and
        ``global_plan`` wins.
        """
        frame = self._goal_frame("global_plan")
        if not frame:
            return
        if not msg.poses:
            with self._lock:
                self._route_request = CLEAR_PATH
            return
        try:
            points, goal = conv.path_to_route(msg, frame, self.vehicle.offset_d)
        except conv.MessageError as exc:
            self._drop("bad_global_plan", f"global_plan rejected: {exc}")
            return
        self._accept_goal(goal, points, "global_plan", f"new global path: {len(points)} poses "
                          f"to ({goal.x:.2f}, {goal.y:.2f})")

    def _warn_near_bounds(self, goal: Goal) -> None:
        """Warn (once per goal) when the goal is near or beyond the workspace, with numbers."""
        with self._lock:
            state = self._state
        where = (state.x, state.y) if state is not None else None
        text = self.planner.workspace_policy.goal_warning((goal.x, goal.y), where)
        if text:
            self.get_logger().warning(text)

    def _goal_problem(self, goal: Goal) -> str:
        """Why a goal cannot be accepted, or an empty string (reads the planner's snapshot)."""
        b = self.planner.workspace_policy.limit
        if b is not None and not b.contains(goal.x, goal.y):
            return (
                f"({goal.x:.4g}, {goal.y:.4g}) is outside the bounds x [{b.x_min}, {b.x_max}], "
                f"y [{b.y_min}, {b.y_max}]"
            )
        for ob in self.snapshot.static_obstacles:
            if ob.contains(goal.x, goal.y, self.vehicle.radius):
                return f"inside obstacle {ob.ident}"
        return ""

    def _on_scan(self, msg: LaserScanMsg) -> None:
        self._guard("scan", self._handle_scan, msg)

    def _handle_scan(self, msg: LaserScanMsg) -> None:
        """Place a scan with the odometry at its stamp and give it to the world model."""
        now = self.now()
        cfg = self.node_config.scan
        frame = str(msg.header.frame_id)
        if cfg.frame_id and frame != cfg.frame_id:
            self._drop("scan_frame", f"dropped a scan in frame '{frame[:40]}': scan.frame_id "
                       f"is '{cfg.frame_id}'")
            return
        scan = conv.laser_scan_from_message(msg)
        with self._lock:
            base = self.poses.at(scan.stamp)
        if base is None:
            self._drop("scan_no_pose", f"dropped a scan stamped {now - scan.stamp:+.3g} s before "
                       "the clock: no odometry at its stamp (older than scan.history, ahead by "
                       "more than scan.extrapolation, or no odometry yet)")
            return
        pose = mounted(base, (cfg.mount_x, cfg.mount_y, cfg.mount_yaw))
        with self._world_lock:
            before = dict(self.world.counters)
            accepted = self.world.add_scan(scan, pose, now)
            reason = self.world.last_reason
            if accepted:
                self.planner.set_sensed_space(self.world.fans)
            thinned = self.world.counters.get("beams_thinned", 0) - before.get("beams_thinned", 0)
            # The world model's cause: refused (inconsistent), stale or future against the clock.
            cause = next((k for k in ("scan_stale", "scan_future")
                          if self.world.counters.get(k, 0) > before.get(k, 0)), "scan_refused")
        if not accepted:
            self._drop(cause, f"dropped a scan: {reason}")
        elif thinned:
            self._drop("scan_thinned", f"a scan of {len(scan.ranges)} beams was thinned to "
                       f"at most {MAX_BEAMS} ({thinned} beams dropped)", 1)

    def _on_map(self, data: bytes) -> None:
        self._guard("map", self._handle_map, data)

    def _handle_map(self, data: bytes) -> None:
        """Decode a map (bounded), check it, and replace the world model's map."""
        msg = decode_message(data, OCCUPANCY_GRID)
        resolution, width, height = conv.grid_header(msg)
        if width * height > MAX_MAP_CELLS:
            self._drop("map_refused", f"map refused: {width} x {height} cells is over the bound "
                       f"of {MAX_MAP_CELLS} cells; the previous map is kept")
            return
        grid = conv.occupancy_grid_from_message(msg)
        offset = self.node_config.map
        with self._world_lock:
            accepted = self.world.set_map(grid, (offset.offset_x, offset.offset_y,
                                                 offset.offset_yaw))
            reason = self.world.last_reason
        if not accepted:
            self._drop("map_refused", f"map refused: {reason}; the previous map is kept")
            return
        self.planner.set_map_extent(self.world.map_extent)
        replaced = self._map_received
        self._map_received = True
        self.get_logger().info(
            f"{'replaced the' if replaced else 'received a'} map: {width} x {height} cells of "
            f"{resolution:g} m"
        )

    def _on_obstacles(self, data: bytes) -> None:
        self._guard("obstacles", self._handle_obstacles, data)

    def _handle_obstacles(self, data: bytes) -> None:
        with self._lock:
            frame = self._frame
        self.inbox.offer(data, frame, self.now())

    # ------------------------------------------------------------------ parameters
    def _on_parameters(self, params: List[Parameter]) -> SetParametersResult:
        values = {s.name: self.get_parameter(s.name).value for s in self._specs}
        for p in params:
            if p.name in values:
                values[p.name] = p.value
        try:
            node, planner, _, _ = build_configs(values, self._specs)
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        with self._lock:
            period_changed = node.diagnostics_period != self.node_config.diagnostics_period
            self.node_config = replace(
                self.node_config,
                **{
                    name: getattr(node, name)
                    for name in (
                        "odom_timeout",
                        "plan_points",
                        "prediction_display",
                        "warn_period",
                        "diagnostics_period",
                        "display_tracks",
                        "max_markers",
                        "max_array_markers",
                    )
                },
            )
            self._throttle.period = node.warn_period
            self.inbox.max_markers = node.max_markers
            self.inbox.max_array_markers = node.max_array_markers
            self.inbox.blind_time = planner.tracker.timeout
            self._pending_config = planner
        if period_changed:
            self.destroy_timer(self._diag_timer)
            self._diag_timer = self.create_timer(
                node.diagnostics_period, self._on_diagnostics, callback_group=self._diag_group
            )
        return SetParametersResult(successful=True)

    def effective_settings(self) -> Dict[str, Any]:
        """
        Read every runtime parameter back from the objects that use it (for checks and tests).

        The planner's settings come from :meth:`effective_config` (the NLP's from the optimizer,
        the tracker's from the tracker), the diagnostics period from its timer, the marker caps
        from the inbox. Two are derived: ``solve_budget`` is the wall-time cap the solver runs
        with, and ``solver.max_wall_time`` the extra cap configured beside it (the solver uses
        the smaller).
        """
        config = self.planner.effective_config()
        paths = settings_paths(type(config))
        out: Dict[str, Any] = {}
        for spec in self._specs:
            if spec.read_only:
                continue
            if spec.group == "node":
                value = getattr(self.node_config, spec.field)
            else:
                value = to_ros_value(spec, get_setting(config, paths[spec.field]))
            out[spec.name] = value
        out["solve_budget"] = config.problem.solver.max_wall_time
        out["solver.max_wall_time"] = self.reconfigurator.applied.problem.solver.max_wall_time
        out["diagnostics_period"] = self._diag_timer.timer_period_ns * 1e-9
        out["max_markers"] = self.inbox.max_markers
        out["max_array_markers"] = self.inbox.max_array_markers
        return out

    # ------------------------------------------------------------------ planning thread
    def _odom_fresh(self, now: float) -> bool:
        """Odometry received within ``odom_timeout`` (by the node clock)."""
        return now - self._odom_rx <= self.node_config.odom_timeout

    def _on_plan(self) -> None:
        """Planning timer (its own callback group): wake the planning thread, never block."""
        self._plan_event.set()

    def _planning_loop(self) -> None:
        """Run the planning thread: one planning step per wake-up (odometry, or the timer)."""
        while not (self._closing or self._stop_planning):
            if not self._plan_event.wait(0.1):
                continue
            self._plan_event.clear()
            if self._closing or self._stop_planning:
                return
            self._guard("planning", self._plan_step)

    def _plan_step(self) -> None:
        now = self.now()
        with self._lock:
            state = self._state
            fresh = self._odom_fresh(now)
            goal, self._goal_request = self._goal_request, None
            route, self._route_request = self._route_request, None
            config, self._pending_config = self._pending_config, None
        batch = self.inbox.drain(now, (state.x, state.y) if state is not None else None)
        with self._world_lock:
            perceived = self.world.observations(now)
        batch.observations.extend(perceived)
        planner = self.planner
        self.reconfigurator.step(config)
        if batch.delete_all:
            planner.forget_all()
        for ident in batch.deleted + batch.expired:
            planner.forget(ident)
        if goal is not None:
            planner.set_goal(goal, now)
        if route is not None and planner.goal is not None:
            try:
                planner.set_route(None if route is CLEAR_PATH else route)
            except ValueError as exc:
                self._drop("bad_global_plan", f"global_plan rejected: {exc}")
        if not self._active:
            # Configured, not active: inputs are taken (tracks, the world model), no plan is
            # made; a plan from before deactivation is replaced by its stop, once.
            planner.observe(batch.observations, now)
            if not self._held:
                self._held = True
                planner.hold(now, "inactive")
            self.snapshot = planner.snapshot
            self._report_tracker()
            return
        self._held = False
        if state is None or not fresh or self.inbox.blind(now):
            planner.observe(batch.observations, now)
            planner.hold(now, "blind" if self.inbox.blind(now) else "stale_odometry")
            self.snapshot = planner.snapshot
            self._report_tracker()
            self._publish_plan(now)
            return
        # The clock again: draining a large obstacle backlog takes time, and a plan timed from
        # the step's first reading would start in the past (and be adopted late, off course).
        # The rest of the step (the published path, the markers' throttle) uses the same time.
        now = self.now()
        planner.update(state, batch.observations, now)
        self.snapshot = planner.snapshot
        self._report_tracker()
        self._publish_plan(now)
        if now - self._last_markers > 0.2:
            self._last_markers = now
            self._publish_predictions(state)

    def _publish_predictions(self, state: StateEstimate) -> None:
        """Show the ``display_tracks`` nearest tracks and their predictions (bounded work)."""
        def distance(ob: Obstacle) -> float:
            c = ob.bounding_circle()
            return math.hypot(c.x - state.x, c.y - state.y) - c.radius

        shown = sorted(self.snapshot.obstacles, key=distance)[: self.node_config.display_tracks]
        self._marker_pub.publish(
            conv.obstacle_markers(
                shown,
                self._frame,
                self.get_clock().now().to_msg(),
                self.node_config.prediction_display,
            )
        )

    def _report_tracker(self) -> None:
        """Warn (throttled) about what the tracker clamped, dropped or split since last time."""
        texts = {
            "future_clamped": "obstacle observations stamped ahead of the clock: clamped to it",
            "too_old": "obstacle observations older than tracker.max_lag: dropped",
            "duplicates": "one obstacle identity seen at several places at once: tracked "
            "separately",
            "over_capacity": "more tracks than tracker.max_tracks: the farthest dropped",
        }
        counters = self.snapshot.tracker
        for key, text in texts.items():
            new = counters.get(key, 0) - self._tracker_seen.get(key, 0)
            if new > 0:
                self._warn(f"tracker:{key}", text, new)
        self._tracker_seen = dict(counters)

    def _publish_plan(self, now: float) -> None:
        """
        Publish the Path when the plan object changed (empty when cleared).

        The header stamp is the stamp of the odometry the plan was computed from, so a
        subscriber can measure the latency from odometry to plan; each pose is stamped with its
        time along the trajectory.
        """
        snap = self.snapshot
        current = snap.plan
        if current is self._published_plan or not self._active:
            return
        self._published_plan = current
        samples = None
        stamp = self.get_clock().now().to_msg()
        if current is not None:
            times, states = current.samples(now, self.node_config.plan_points)
            samples = np.column_stack([times, states])
            if math.isfinite(snap.state_t):
                stamp = conv.seconds_to_stamp(snap.state_t)
        self._path_pub.publish(
            conv.path_message(samples, self._frame, self.vehicle.offset_d, stamp)
        )

    # ------------------------------------------------------------------ control
    def _on_control(self) -> None:
        self._guard("control", self._control_step)

    def _control_step(self) -> None:
        now = self.now()
        self._last_control_wall = time.monotonic()
        if not self._active:
            return  # not active: no command (deactivation sent its one zero)
        with self._lock:
            state = self._state
            fresh = self._odom_fresh(now)
        blind = self.inbox.blind(now)
        if state is None or not fresh or blind:
            if not self._stale and state is not None:
                why = "obstacle input refused" if blind else "odometry is stale"
                self.get_logger().warning(f"{why}: stopping along the planner's verified stop")
            self._stale = True
            # The planning thread replaces the plan by a verified stop (planner.hold); until it
            # does, and after, the command is that plan's feed-forward, ending at zero.
            v, w = self.planner.command(None, now) if state is not None else (0.0, 0.0)
            self.publish_command(v, w)
            return
        if self._stale and state is not None:
            self.get_logger().info("inputs good: control running")
        self._stale = False
        v, w = self.planner.command(state, now)
        self.publish_command(v, w)

    def _on_watchdog(self) -> None:
        self._guard("watchdog", self._watchdog_step)

    def _watchdog_step(self) -> None:
        """Steady clock: command zero while the node clock does not drive the control timer."""
        if not self._active:
            return
        if time.monotonic() - self._last_control_wall < WATCHDOG_PERIODS * self._period:
            return
        self.watchdog_zeros += 1
        if self._throttle.ready("watchdog"):
            self.get_logger().warning(
                "the node clock is not advancing (use_sim_time without /clock?): commanding "
                f"zero [{self._throttle.counts['watchdog']} so far]"
            )
        self.publish_command(0.0, 0.0)

    def publish_command(self, v: float, w: float, force: bool = False) -> None:
        """
        Publish a command; a non-finite one is replaced by zero and counted.

        Only while active, unless ``force`` (the zero of deactivation and shutdown).
        """
        if self._cmd_pub is None or not (self._active or force):
            return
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
        self.periods.add(time.monotonic())

    def command_periods_ms(self) -> Dict[str, float]:
        """Median, p99 and max of the recent intervals between published commands (wall ms)."""
        return self.periods.milliseconds()

    # ------------------------------------------------------------------ diagnostics
    def _on_diagnostics(self) -> None:
        self._guard("diagnostics", self._diagnostics_step)

    def _diagnostics_step(self) -> None:
        now = self.now()
        with self._lock:
            stale = not self._odom_fresh(now)
            odom_age = now - self._odom_rx
        counts = NodeCounts(
            stale=stale,
            blind=self.inbox.blind(now),
            odom_age=odom_age,
            dropped_messages=self.dropped_messages,
            refused_arrays=self.inbox.refused_arrays,
            watchdog_zeros=self.watchdog_zeros,
            nonfinite_commands=self.nonfinite_commands,
            callback_exceptions=self.callback_exceptions,
        )
        level, message, values = planner_status(
            self.snapshot, counts, self.periods.milliseconds()
        )
        values.append(("lifecycle", self.lifecycle_state))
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

    # ------------------------------------------------------------------ shutdown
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
                self.publish_command(0.0, 0.0, force=True)
            except Exception:  # noqa: BLE001 - context may already be gone
                return


def _same_goal(a: Goal, b: Goal) -> bool:
    """Goals within 1 mm and 1 mrad are the same (re-sent goals do not restart the plan)."""
    return (
        math.hypot(a.x - b.x, a.y - b.y) < 1e-3
        and abs(math.remainder(a.yaw - b.yaw, 2 * math.pi)) < 1e-3
    )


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
    run_node(PlannerNode, SingleThreadedExecutor, argv, PlannerNode.stop)


if __name__ == "__main__":
    main()
