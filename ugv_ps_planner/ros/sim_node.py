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
Simulated base and obstacles as a ROS 2 node, driven by a scenario file.

It integrates ``cmd_vel`` (Twist, or TwistStamped with ``cmd_vel_stamped``) through the same base
model as the ROS-free simulator (:class:`~ugv_ps_planner.sim.world.DiffDriveBase`, acceleration
limits, latency), publishes ``odom`` (nav_msgs/Odometry of base_link in ``odom``), the scenario's
obstacles within the sensing range as ``obstacles`` (MarkerArray, noisy positions) -- or, under
``perception: scan``, ray-cast laser scans on ``scan`` instead -- the scenario's map on ``map``
(latched), and the goal
(and its scheduled changes) on ``goal_pose``. With ``publish_clock`` it owns time: it advances
``dt`` per step and publishes ``/clock``, so nodes with ``use_sim_time`` follow it. With
``planner_node`` this closes the loop over DDS. It records the run with the same
:class:`~ugv_ps_planner.sim.simulate.RunRecorder` as the ROS-free simulator, so its metrics have
the same schema.

    ros2 run ugv_ps_planner sim_node --ros-args -p scenario:=<file.yaml> [-p publish_clock:=true]
"""

from __future__ import annotations

import collections
import math
import time
from typing import Any, Deque, List, Optional, Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg, Odometry, Path
import numpy as np
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan as LaserScanMsg
from visualization_msgs.msg import MarkerArray

from . import conversions as conv
from .runtime import run_node, warn_unknown_overrides
from ..core.angles import reference_to_axle
from ..core.datatypes import Goal, ObstacleObservation
from ..sim.scenario import load_scenario, Scenario
from ..sim.simulate import RunRecorder, SimResult
from ..sim.world import DiffDriveBase, observe, odometry, World


class WorldHooks:
    """
    Where a test or a fault injector can change what the simulated world sends.

    The default passes everything through unchanged. ``odometry`` may return None to send
    nothing; ``markers`` returns the messages (or serialized bytes) to publish instead of one
    array; ``scans`` likewise for a laser scan; ``tick`` runs every simulation step (extra
    traffic, parameter changes).
    """

    def odometry(self, msg: Odometry, t: float) -> Optional[Odometry]:
        """Return the odometry message to publish at simulated time ``t`` (or None)."""
        return msg

    def markers(self, msg: MarkerArray, t: float) -> List[Any]:
        """Return the obstacle messages to publish at ``t`` instead of ``msg``."""
        return [msg]

    def scans(self, msg: LaserScanMsg, t: float) -> List[Any]:
        """Return the scan messages to publish instead of ``msg`` (default: ``msg`` itself)."""
        return [msg]

    def tick(self, node: "SimNode", t: float) -> None:
        """Run once per simulation step."""


class SimNode(Node):
    """The simulated world of one scenario (see the module docstring)."""

    def __init__(
        self,
        scenario: Optional[Scenario] = None,
        hooks: Optional[WorldHooks] = None,
        **kwargs: Any,
    ) -> None:
        super().__init__("ugv_sim", **kwargs)
        self.hooks = hooks or WorldHooks()
        #: Wall (monotonic) arrival times of the commands, for the command period statistics.
        self.cmd_times: Deque[float] = collections.deque(maxlen=20000)
        self.declare_parameter("scenario", "")
        self.declare_parameter("publish_clock", False)
        self.declare_parameter("cmd_vel_stamped", False)
        self.declare_parameter("odom_frame", "odom")
        self.declare_parameter("base_frame", "base_link")
        self.declare_parameter("goal_repeat_period", 1.0)
        self.declare_parameter("goal_tolerance", 0.6)
        self.declare_parameter("result_file", "")
        self.declare_parameter("exit_when_done", False)
        self.declare_parameter("wait_for_subscribers", False)
        warn_unknown_overrides(self, list(self._parameters))
        if scenario is None:
            path = self.get_parameter("scenario").value or None
            scenario = load_scenario(path)
        self.scenario = scenario
        self.publish_clock = bool(self.get_parameter("publish_clock").value)
        self.frame = str(self.get_parameter("odom_frame").value)
        self.child = str(self.get_parameter("base_frame").value)
        self.goal_repeat = float(self.get_parameter("goal_repeat_period").value)
        self.goal_tolerance = float(self.get_parameter("goal_tolerance").value)
        self.result_file = str(self.get_parameter("result_file").value)
        self.exit_when_done = bool(self.get_parameter("exit_when_done").value)
        self._waiting = bool(self.get_parameter("wait_for_subscribers").value)
        self.rng = np.random.default_rng(scenario.seed)
        self.base = DiffDriveBase(scenario.start, scenario.vehicle, scenario.latency)
        self.world = World(scenario.obstacles, scenario.map_grid)
        self.scanning = scenario.perception == "scan"
        self.recorder = RunRecorder(scenario, self.world, 0.5 * self.goal_tolerance)
        self.goal: Goal = scenario.goal
        self._goal_queue = list(scenario.goal_changes)
        self.t = 0.0
        self._t0: Optional[float] = None
        self._steps = 0
        self._last_goal_pub = -math.inf
        self._cmd = (0.0, 0.0)
        self.commands_received = 0
        self.max_abs_command = 0.0
        self.done = False
        spec = scenario.sim
        self.dt = spec.dt
        self._odom_every = max(int(round(1.0 / (spec.control_rate * 2.5) / spec.dt)), 1)
        self._sense_every = max(int(round(1.0 / spec.sensing_rate / spec.dt)), 1)
        self._record_every = max(int(round(1.0 / spec.control_rate / spec.dt)), 1)
        stamped = bool(self.get_parameter("cmd_vel_stamped").value)
        self.create_subscription(TwistStamped if stamped else Twist, "cmd_vel", self._on_cmd, 10)
        self._odom_pub = self.create_publisher(Odometry, "odom", qos_profile_sensor_data)
        #: The true state (``odom`` is the noisy estimate the planner is given).
        self._truth_pub = self.create_publisher(
            Odometry, "ground_truth/odom", qos_profile_sensor_data
        )
        self._obs_pub = self.create_publisher(MarkerArray, "obstacles", 10)
        self._goal_pub = self.create_publisher(PoseStamped, "goal_pose", 10)
        self._path_pub = self.create_publisher(Path, "global_plan", 2)
        self._scan_pub = self.create_publisher(LaserScanMsg, "scan", qos_profile_sensor_data)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._map_pub = self.create_publisher(OccupancyGridMsg, "map", latched)
        if scenario.map_grid is not None:
            self.publish_map(scenario.map_grid)
        self._clock_pub = (
            self.create_publisher(Clock, "/clock", 10) if self.publish_clock else None
        )
        self.create_timer(self.dt, self._on_step)

    # ------------------------------------------------------------------ callbacks
    def _on_cmd(self, msg: Any) -> None:
        twist = msg.twist if isinstance(msg, TwistStamped) else msg
        v, w = float(twist.linear.x), float(twist.angular.z)
        if not (math.isfinite(v) and math.isfinite(w)):
            self.get_logger().error("non-finite cmd_vel received: ignored")
            return
        self._cmd = (v, w)
        self.commands_received += 1
        self.max_abs_command = max(self.max_abs_command, abs(v), abs(w))
        self.cmd_times.append(time.monotonic())
        self.base.send(v, w, self.t)

    def _sim_time(self) -> float:
        """Seconds since the first step: our own clock, or the node clock's."""
        if self.publish_clock:
            return self._steps * self.dt
        now = self.get_clock().now().nanoseconds * 1e-9
        if self._t0 is None:
            self._t0 = now
        return now - self._t0

    def stamp(self) -> Any:
        """Return the message stamp of the current simulated instant."""
        if self.publish_clock:
            return conv.seconds_to_stamp(self.t)
        return self.get_clock().now().to_msg()

    def _subscribed(self) -> bool:
        """Whether odometry, obstacles and goals all have a subscriber (discovery is done)."""
        pubs = (self._odom_pub, self._obs_pub, self._goal_pub)
        return all(p.get_subscription_count() > 0 for p in pubs)

    def _on_step(self) -> None:
        if self._waiting:
            if not self._subscribed():
                return  # the world starts once the planner listens (``wait_for_subscribers``)
            self._waiting = False
        if self.publish_clock:
            self._advance()
            return
        # Follow the node clock in fixed steps (a timer may fire late); at most 10 at once.
        target = self._sim_time()
        for _ in range(10):
            if self.t + self.dt > target + 1e-9:
                break
            self._advance()

    def _advance(self) -> None:
        k = self._steps
        t = self.t
        while self._goal_queue and t >= self._goal_queue[0][0] - 1e-9:
            _, self.goal = self._goal_queue.pop(0)
            self.recorder.goal_changed(t, self.goal)
            self._last_goal_pub = -math.inf
        self.recorder.physics(t, self.base.x)
        if self._clock_pub is not None:
            self._clock_pub.publish(Clock(clock=conv.seconds_to_stamp(t)))
        if k % self._odom_every == 0:
            est = odometry(self.base.x, t, self.scenario.noise, self.rng)
            msg = self.hooks.odometry(
                conv.odometry_message(
                    est.vector(),
                    self.scenario.vehicle.offset_d,
                    self.frame,
                    self.child,
                    self.stamp(),
                ),
                t,
            )
            if msg is not None:
                self._odom_pub.publish(msg)
            self._truth_pub.publish(conv.odometry_message(
                self.base.x, self.scenario.vehicle.offset_d, self.frame, self.child, self.stamp()
            ))
        if k % self._sense_every == 0:
            if self.scanning:
                self._publish_scan(t)
            else:
                self._publish_obstacles(t)
        if t - self._last_goal_pub >= self.goal_repeat:
            self._publish_goal()
            self._last_goal_pub = t
        if k % self._record_every == 0:
            self.recorder.control(t, self.base.x, self._cmd)
            self.done = self._check_reached()
            if self.exit_when_done and (self.done or t >= self.scenario.time_limit):
                self._finish()
                return
        self.hooks.tick(self, t)
        self.base.step(t, self.dt)
        self._steps += 1
        self.t = self._steps * self.dt

    def _publish_obstacles(self, t: float) -> None:
        seen = observe(
            self.world,
            self.base.x,
            t,
            self.scenario.sensing_range,
            self.scenario.noise.obstacle_pos,
            self.rng,
        )
        msg = sighting_markers(seen, self.world.names, self.frame, self.stamp())
        for out in self.hooks.markers(msg, t):
            self._obs_pub.publish(out)

    def _publish_scan(self, t: float) -> None:
        """Ray-cast the scan of this instant and publish it (through the ``scans`` hook)."""
        scan = self.world.scan(self.scenario.scan, self.base.x, t, self.rng)
        msg = conv.laser_scan_message(scan, self.stamp())
        for out in self.hooks.scans(msg, t):
            self._scan_pub.publish(out)

    def publish_map(self, grid: Any) -> None:
        """Publish a map (latched: late subscribers get it too)."""
        self._map_pub.publish(conv.occupancy_grid_message(grid, self.frame, self.stamp()))

    def _publish_goal(self) -> None:
        if self.scenario.route is not None and self.goal is self.scenario.goal:
            self.publish_global_plan(self.scenario.route, self.goal)
            return
        self.publish_goal_pose(self.goal.x, self.goal.y, self.goal.yaw)

    def publish_global_plan(self, points: Any, goal: Any) -> None:
        """Publish the scenario's route as a global path ending at the goal (base_link poses)."""
        msg = Path()
        msg.header.frame_id = self.frame
        msg.header.stamp = self.stamp()
        pts = [tuple(p) for p in points]
        if math.hypot(pts[-1][0] - goal.x, pts[-1][1] - goal.y) > 1e-3:
            pts.append((goal.x, goal.y))
        for k, (x, y) in enumerate(pts):
            yaw = goal.yaw if k == len(pts) - 1 else math.atan2(
                pts[k + 1][1] - y, pts[k + 1][0] - x)
            pose = PoseStamped()
            pose.header = msg.header
            ax, ay = reference_to_axle(x, y, yaw, self.scenario.vehicle.offset_d)
            pose.pose.position.x, pose.pose.position.y = ax, ay
            pose.pose.orientation = conv.quaternion_from_yaw(yaw)
            msg.poses.append(pose)
        self._path_pub.publish(msg)

    def publish_goal_pose(self, x: float, y: float, yaw: float) -> None:
        """Publish a goal for the reference point (as the base_link pose that puts it there)."""
        ax, ay = reference_to_axle(x, y, yaw, self.scenario.vehicle.offset_d)
        msg = PoseStamped()
        msg.header.frame_id = self.frame
        msg.header.stamp = self.stamp()
        msg.pose.position.x, msg.pose.position.y = ax, ay
        msg.pose.orientation = conv.quaternion_from_yaw(yaw)
        self._goal_pub.publish(msg)

    def _finish(self) -> None:
        """Save the run and end the process's spin (``exit_when_done``): no signal race."""
        save_result(self)
        self.exit_when_done = False
        self.context.try_shutdown()

    # ------------------------------------------------------------------ results
    def _check_reached(self) -> bool:
        """Within ``goal_tolerance`` of the final goal and stopped (the recorder's rule)."""
        x = self.base.x
        close = (
            not self._goal_queue
            and math.hypot(x[0] - self.goal.x, x[1] - self.goal.y) <= self.goal_tolerance
        )
        return self.recorder.finished(self.t, x, close)

    def result(self, planner_name: str, stats: Any) -> SimResult:
        """
        Return the metrics and traces in the ROS-free simulator's schema.

        ``reached`` uses half of ``goal_tolerance`` as the planner's tolerance.
        """
        return self.recorder.result(planner_name, stats, 0.5 * self.goal_tolerance)


def sighting_markers(
    seen: Sequence[ObstacleObservation], names: Sequence[str], frame: str, stamp: Time
) -> MarkerArray:
    """
    Return the sightings as the ``obstacles`` MarkerArray (namespace ``sim``, id = world index).

    A circle is a CYLINDER; a static shape is its closed outline (LINE_STRIP), as a map-based
    detector would publish it. Markers live 1 s, so an obstacle that leaves the sensing range
    disappears from the planner's view.
    """
    msg = MarkerArray()
    for ob in seen:
        index = list(names).index(ob.ident)
        if ob.shape is not None:
            marker = conv.outline_marker(ob.shape, "sim", index, frame, stamp, lifetime=1.0)
        else:
            marker = conv.obstacle_marker(
                "sim", index, ob.x, ob.y, ob.radius, frame, stamp, lifetime=1.0
            )
        msg.markers.append(marker)
    return msg


def save_result(node: SimNode) -> None:
    """Write the run's metrics to ``result_file`` (when set) before the node goes."""
    if node.result_file:
        from ..planning.protocol import PlannerStats

        node.result("ps (ROS 2)", PlannerStats()).save(node.result_file)


def main(args: Optional[List[str]] = None) -> None:
    """Console entry point."""
    run_node(SimNode, SingleThreadedExecutor, args, save_result)


if __name__ == "__main__":
    main()
