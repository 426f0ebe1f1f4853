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
Launch-free integration tests of planner_node (and sim_node) with rclpy executors.

Each test has its own Context and ROS domain (``ros_helpers.RosHarness``), on loopback only.
"""

import math
from pathlib import Path
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry, Path as PathMsg
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from ros_helpers import MatchedPublisher, RosHarness, wait_for
from ugv_ps_planner.ros import conversions as conv
from ugv_ps_planner.ros.parameters import parameter_values
from ugv_ps_planner.ros.planner_node import PlannerNode
from ugv_ps_planner.ros.sim_node import SimNode
from ugv_ps_planner.sim.scenario import load_scenario, parse_scenario
from visualization_msgs.msg import Marker, MarkerArray
import yaml

ROOT = Path(__file__).resolve().parents[1]


class Probe(Node):
    """A test peer: publishes odometry, goals and markers; records cmd_vel, plans, diagnostics."""

    def __init__(self, context, stamped: bool = False) -> None:
        super().__init__("probe", context=context)
        self.odom_pub = self.create_publisher(Odometry, "odom", qos_profile_sensor_data)
        self.goal_pub = MatchedPublisher(self.create_publisher(PoseStamped, "goal_pose", 10))
        self.obs_pub = MatchedPublisher(self.create_publisher(MarkerArray, "obstacles", 10))
        self.cmds = []
        self.paths = []
        self.diags = []
        self.lock = threading.Lock()
        cmd_type = TwistStamped if stamped else Twist
        self.create_subscription(cmd_type, "cmd_vel", self._on_cmd, 10)
        self.create_subscription(PathMsg, "plan", self.paths.append, 10)
        self.create_subscription(DiagnosticArray, "/diagnostics", self.diags.append, 10)
        self.pose = [0.0, 0.0, 0.0, 0.0, 0.0]
        self.publishing = True
        self.create_timer(0.05, self._tick)

    def _on_cmd(self, msg) -> None:
        with self.lock:
            self.cmds.append((time.monotonic(), msg))

    def _tick(self) -> None:
        if self.publishing:
            self.odom_pub.publish(self.odometry(*self.pose))

    def odometry(self, x, y, yaw, v=0.0, w=0.0, frame="odom") -> Odometry:
        return conv.odometry_message([x, y, yaw, v, w], 0.0, frame, "base_link",
                                     self.get_clock().now().to_msg())

    def goal(self, x, y, yaw, frame="odom") -> PoseStamped:
        msg = PoseStamped()
        msg.header.frame_id = frame
        msg.pose.position.x, msg.pose.position.y = float(x), float(y)
        msg.pose.orientation = conv.quaternion_from_yaw(yaw)
        return msg

    def commands(self):
        with self.lock:
            return list(self.cmds)


def twist_of(msg):
    return msg.twist if isinstance(msg, TwistStamped) else msg


def moving(probe) -> bool:
    """Whether the node has commanded a forward speed."""
    return any(twist_of(m).linear.x > 0.05 for _, m in probe.commands())


def run_closed_loop(scenario, wall_limit: float, sim_time: bool = False, probe=None,
                    parameters=None):
    """
    planner_node + sim_node in one process; return the sim's result and the planner node.

    With ``sim_time`` the sim node publishes /clock and the planner runs on it
    (``use_sim_time``). ``probe(planner_node)`` is called while the loop runs; ``parameters``
    (name: value) are given to the planner node.
    """
    overrides = [Parameter(k, value=v) for k, v in (parameters or {}).items()
                 if k not in ("sensing_range", "use_sim_time")]
    with RosHarness() as ros:
        planner = ros.add(PlannerNode(context=ros.context, parameter_overrides=overrides + [
            Parameter("sensing_range", value=float(scenario.sensing_range)),
            Parameter("use_sim_time", value=sim_time)]))
        sim = ros.add(SimNode(scenario, context=ros.context, parameter_overrides=[
            Parameter("publish_clock", value=sim_time)]))
        ros.start()
        while not wait_for(lambda: sim.done, 1.0, period=0.1) and wall_limit > 0:
            wall_limit -= 1.0
            if probe is not None:
                probe(planner)
        return sim.result("ps (ROS 2)", planner.planner.stats), planner


def run_with_scenario_settings(scenario, wall_limit: float):
    """run_closed_loop with the scenario's planner settings, vehicle and bounds on the node."""
    values = parameter_values(scenario.planner_config(), scenario.vehicle, scenario.box)
    return run_closed_loop(scenario, wall_limit=wall_limit, parameters=values)


def test_closed_loop_reaches_goal_around_a_moving_obstacle():
    scenario = load_scenario(str(ROOT / "scenarios" / "closed_loop" / "thesis_moving_case3.yaml"))
    result, node = run_closed_loop(scenario, wall_limit=60.0)
    m = result.metrics
    assert m["reached"], m["final_position_error"]
    assert m["collisions"] == 0 and m["min_clearance"] > 0.0
    assert m["replans"] > 10
    assert node.nonfinite_commands == 0


def test_closed_loop_on_simulated_time():
    # The sim node owns time (/clock, starting at 0); the planner's clock must follow it.
    scenario = load_scenario(str(ROOT / "scenarios" / "closed_loop" / "thesis_moving_case1.yaml"))
    clocks = []
    result, node = run_closed_loop(
        scenario, wall_limit=60.0, sim_time=True,
        probe=lambda planner: clocks.append(planner.now()))
    m = result.metrics
    assert m["reached"] and m["collisions"] == 0, m
    assert clocks and max(clocks) < m["sim_time"] + 1.0, (clocks, m["sim_time"])
    assert node.planner.stats.replans > 10 and node.nonfinite_commands == 0


GOAL_CHANGE = """
name: ros_goal_change
bounds: {x: [-5, 20], y: [-10, 15]}
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 12.0, y: 0.0, yaw: 0.0}
obstacles:
  - {x: 6.0, y: 3.5, radius: 0.8}
goal_changes:
  - {t: 3.0, x: 4.0, y: 8.0, yaw: 1.5707963268}
sensing_range: 15.0
time_limit: 30.0
"""


def test_goal_change_mid_run_is_followed_over_dds():
    scenario = parse_scenario(yaml.safe_load(GOAL_CHANGE), "goal_change")
    result, _ = run_closed_loop(scenario, wall_limit=40.0)
    m = result.metrics
    final = result.states[-1]
    assert m["reached"] and m["collisions"] == 0
    assert math.hypot(final[0] - 4.0, final[1] - 8.0) < 0.6
    # It had set off toward the first goal before turning to the second.
    early = result.states[result.times < 3.0]
    assert early[-1, 0] > 1.0


def test_stale_odometry_stops_the_robot_within_two_timeouts():
    with RosHarness() as ros:
        node = ros.add(PlannerNode(context=ros.context, parameter_overrides=[
            Parameter("odom_timeout", value=0.4)]))
        probe = ros.add(Probe(ros.context))
        ros.start()
        assert wait_for(lambda: node._frame == "odom", 5.0)
        probe.goal_pub.publish(probe.goal(6.0, 0.0, 0.0))
        assert wait_for(lambda: moving(probe), 10.0)
        probe.publishing = False
        stopped_at = time.monotonic()
        time.sleep(1.5)
        late = [(t, twist_of(m)) for t, m in probe.commands() if t > stopped_at + 2 * 0.4]
        assert late, "cmd_vel must keep flowing while odometry is stale"
        assert all(tw.linear.x == 0.0 and tw.angular.z == 0.0 for _, tw in late)
        assert wait_for(lambda: any(
            s.message.startswith("odometry stale") for d in probe.diags for s in d.status), 3.0)


def test_malformed_messages_neither_crash_nor_move_the_robot():
    with RosHarness() as ros:
        # A given box (the default one, set explicitly): the goal at 80 m is outside it.
        node = ros.add(PlannerNode(context=ros.context, parameter_overrides=[
            Parameter("bounds.x_max", value=50.0)]))
        probe = ros.add(Probe(ros.context))
        ros.start()
        assert wait_for(lambda: node._frame == "odom", 5.0)
        bad_odom = probe.odometry(float("nan"), 0.0, 0.0)
        zero_quat = probe.odometry(0.0, 0.0, 0.0)
        zero_quat.pose.pose.orientation.w = 0.0
        for msg in (bad_odom, zero_quat):
            probe.odom_pub.publish(msg)
        goals = [probe.goal(5.0, 0.0, 0.0, frame="map"), probe.goal(float("inf"), 0.0, 0.0),
                 probe.goal(80.0, 0.0, 0.0)]
        zq = probe.goal(5.0, 1.0, 0.0)
        zq.pose.orientation.w = 0.0
        goals.append(zq)
        for msg in goals:
            probe.goal_pub.publish(msg)
        markers = [MarkerArray()]
        delete_all = MarkerArray()
        delete_all.markers.append(Marker(action=Marker.DELETEALL))
        markers.append(delete_all)
        stamp = node.get_clock().now().to_msg()
        nan_marker = conv.obstacle_marker("x", 1, float("nan"), 0.0, 0.5, "odom", stamp)
        flat = conv.obstacle_marker("x", 2, 3.0, 0.0, 0.5, "odom", stamp)
        flat.scale.x = 0.0
        cube = conv.obstacle_marker("x", 3, 3.0, 0.0, 0.5, "odom", stamp)
        cube.type = Marker.ARROW  # not an obstacle shape (a CUBE is a rectangle now)
        foreign = conv.obstacle_marker("x", 4, 3.0, 0.0, 0.5, "map", stamp)
        markers.append(MarkerArray(markers=[nan_marker, flat, cube, foreign]))
        for msg in markers:
            probe.obs_pub.publish(msg)
        start = len(probe.commands())
        time.sleep(1.5)
        cmds = probe.commands()
        assert len(cmds) - start >= 15, "the node stopped publishing"
        assert all(math.isfinite(twist_of(m).linear.x) and math.isfinite(twist_of(m).angular.z)
                   for _, m in cmds)
        assert all(twist_of(m).linear.x == 0.0 for _, m in cmds), "a bad goal moved the robot"
        assert node.planner.goal is None and not node.planner.tracker.tracks
        drops = node._throttle.counts
        assert drops.get("drop:bad_odom", 0) >= 2 and drops.get("drop:bad_goal", 0) >= 2
        assert drops.get("drop:bad_marker", 0) >= 4
        assert node.dropped_messages >= 2 + 2 + 4
        assert not any(k.startswith("exception:") for k in drops)
        # Still alive and useful: a good goal now moves the robot.
        probe.goal_pub.publish(probe.goal(5.0, 0.0, 0.0))
        assert wait_for(lambda: moving(probe), 10.0)


def test_parameters_from_yaml_and_runtime_rejection(tmp_path):
    params = yaml.safe_load((ROOT / "config" / "planner.yaml").read_text())
    section = params["/**"]["ros__parameters"]
    section.update({"nodes": 16, "margin": 0.2, "tracker.timeout": 2.0})
    path = tmp_path / "planner.yaml"
    path.write_text(yaml.safe_dump(params))
    with RosHarness() as ros:
        node = ros.add(PlannerNode(context=ros.context,
                                   cli_args=["--ros-args", "--params-file", str(path)]))
        probe = ros.add(Probe(ros.context))
        ros.start()
        assert node.get_parameter("nodes").value == 16
        config = node.planner.effective_config()
        assert config.problem.nodes == 16 and node.planner.optimizer.config.nodes == 16
        assert config.problem.margin == 0.2 and config.tracker.timeout == 2.0
        descriptor = node.describe_parameter("nodes")
        assert descriptor.integer_range[0].from_value == 2 and "degree" in descriptor.description
        for name, value, reason in [("nodes", 1, "range"), ("replan_period", -1.0, "range"),
                                    ("vehicle.radius", 1.0, "read-only"),
                                    ("tracker.max_inflation", 0.0, "max_inflation"),
                                    ("objective", "fastest", "objective")]:
            result = node.set_parameters([Parameter(name, value=value)])[0]
            assert not result.successful, name
            assert reason in result.reason, (name, result.reason)
        assert node.get_parameter("nodes").value == 16
        # A structural change rebuilds the NLP in the planning thread; cmd_vel keeps flowing.
        before = len(probe.commands())
        assert node.set_parameters([Parameter("nodes", value=12)])[0].successful
        assert wait_for(lambda: node.planner.optimizer.config.nodes == 12, 60.0)
        time.sleep(0.3)
        assert len(probe.commands()) - before >= 6


def test_twist_stamped_mode():
    with RosHarness() as ros:
        ros.add(PlannerNode(context=ros.context, parameter_overrides=[
            Parameter("cmd_vel_stamped", value=True)]))
        probe = ros.add(Probe(ros.context, stamped=True))
        ros.start()
        assert wait_for(lambda: len(probe.commands()) > 5, 5.0)
        _, msg = probe.commands()[-1]
        assert isinstance(msg, TwistStamped) and msg.header.frame_id == "base_link"


def test_diagnostics_and_plan_are_published():
    with RosHarness() as ros:
        ros.add(PlannerNode(context=ros.context, parameter_overrides=[
            Parameter("diagnostics_period", value=0.3)]))
        probe = ros.add(Probe(ros.context))
        ros.start()
        time.sleep(0.5)
        probe.goal_pub.publish(probe.goal(8.0, 2.0, 0.0))
        stamp = probe.get_clock().now().to_msg()
        marker = conv.obstacle_marker("o", 1, 4.0, 1.0, 0.5, "odom", stamp)
        probe.obs_pub.publish(MarkerArray(markers=[marker]))
        assert wait_for(lambda: len(probe.paths) > 0 and len(probe.paths[-1].poses) > 10, 10.0)
        path = probe.paths[-1]
        times = [conv.stamp_to_seconds(p.header.stamp) for p in path.poses]
        assert all(b > a for a, b in zip(times, times[1:]))
        assert path.header.frame_id == "odom"
        assert wait_for(lambda: any(
            kv.key == "tracked_obstacles" and kv.value == "1"
            for d in probe.diags for s in d.status for kv in s.values), 5.0)
        status = probe.diags[-1].status[0]
        keys = {kv.key for kv in status.values}
        for key in ("solve_ms_last", "iterations", "solver_status", "min_predicted_clearance",
                    "fallbacks", "tracked_obstacles", "solver_failures"):
            assert key in keys
        assert status.name == "ugv_ps_planner: planner"


def test_goal_inside_an_obstacle_is_rejected_and_the_next_good_goal_taken():
    with RosHarness() as ros:
        node = ros.add(PlannerNode(context=ros.context))
        probe = ros.add(Probe(ros.context))
        ros.start()
        assert wait_for(lambda: node._frame == "odom", 5.0)
        stamp = probe.get_clock().now().to_msg()
        post = conv.obstacle_marker("posts", 7, 5.0, 0.0, 1.0, "odom", stamp)
        probe.obs_pub.publish(MarkerArray(markers=[post]))
        assert wait_for(lambda: len(node.planner.tracker.tracks) == 1, 5.0)
        probe.goal_pub.publish(probe.goal(5.3, 0.2, 0.0))
        assert wait_for(lambda: node._throttle.counts.get("drop:goal_rejected", 0) >= 1, 5.0)
        time.sleep(0.5)
        assert node.planner.goal is None and not moving(probe)
        probe.goal_pub.publish(probe.goal(5.0, 4.0, 0.0))
        assert wait_for(lambda: moving(probe), 10.0)


def _diagnostic(probe, key):
    """Return the latest value of a planner diagnostic key (None before one arrived)."""
    for d in reversed(probe.diags):
        for status in d.status:
            for kv in status.values:
                if kv.key == key:
                    return kv.value
    return None


def test_default_workspace_moves_with_the_goal_and_a_given_box_refuses_goals_outside_it():
    # No bounds.* given: a goal 80 m away (outside the old +-50 m box) is taken and the
    # workspace window holds it; diagnostics say so.
    with RosHarness() as ros:
        node = ros.add(PlannerNode(context=ros.context, parameter_overrides=[
            Parameter("diagnostics_period", value=0.3)]))
        probe = ros.add(Probe(ros.context))
        ros.start()
        assert wait_for(lambda: node._frame == "odom", 5.0)
        probe.goal_pub.publish(probe.goal(80.0, 5.0, 0.0))
        assert wait_for(lambda: moving(probe), 10.0)
        assert wait_for(lambda: _diagnostic(probe, "workspace_mode") == "window", 5.0)
        assert node.planner.workspace.x_max >= 100.0
        assert "x [" in _diagnostic(probe, "workspace")
    # A given box is fixed: the same goal is refused, naming the bounds.
    with RosHarness() as ros:
        node = ros.add(PlannerNode(context=ros.context, parameter_overrides=[
            Parameter("bounds.x_max", value=60.0)]))
        probe = ros.add(Probe(ros.context))
        ros.start()
        assert wait_for(lambda: node._frame == "odom", 5.0)
        assert node.planner.workspace_policy.mode == "fixed"
        probe.goal_pub.publish(probe.goal(80.0, 5.0, 0.0))
        assert wait_for(lambda: node._throttle.counts.get("drop:goal_rejected", 0) >= 1, 5.0)
        assert node.planner.goal is None


@pytest.mark.parametrize("bad", [{"nodes": 1}, {"vehicle.radius": -1.0}])
def test_invalid_startup_parameters_are_refused(bad):
    with RosHarness() as ros:
        with pytest.raises(Exception):
            PlannerNode(context=ros.context,
                        parameter_overrides=[Parameter(k, value=v) for k, v in bad.items()])
