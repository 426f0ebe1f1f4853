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
"""``global_plan`` on planner_node: following over DDS, precedence, and bad paths."""

import math
import time

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_helpers import MatchedPublisher, RosHarness, wait_for
from test_guide import ROUTE_WORLD
from test_ros_node import Probe, run_with_scenario_settings
from ugv_ps_planner.ros import conversions as conv
from ugv_ps_planner.ros.planner_node import PlannerNode
from ugv_ps_planner.sim.scenario import parse_scenario


def path_message(points, frame="odom"):
    msg = Path()
    msg.header.frame_id = frame
    for x, y in points:
        pose = PoseStamped()
        pose.header.frame_id = frame
        pose.pose.position.x, pose.pose.position.y = float(x), float(y)
        pose.pose.orientation = conv.quaternion_from_yaw(0.0)
        msg.poses.append(pose)
    return msg


def test_a_global_path_is_followed_over_dds():
    scenario = parse_scenario(ROUTE_WORLD, "<route world>")
    result, node = run_with_scenario_settings(scenario, wall_limit=90.0)
    m = result.metrics
    assert m["collisions"] == 0 and m["min_clearance"] > 0.0
    assert m["reached"], m["final_position_error"]
    guide = node.planner.guide
    assert guide is not None and guide.progress > guide.length - 1.0
    assert max(m["trajectory"]["y"]) > 2.5  # along the path (up to y = 4), not straight


def test_precedence_empty_paths_and_bad_paths():
    with RosHarness() as ros:
        # A given box (the default one, set explicitly): a path to x = 500 leaves it.
        node = ros.add(PlannerNode(context=ros.context, parameter_overrides=[
            Parameter("bounds.x_max", value=50.0)]))
        probe = ros.add(Probe(ros.context))
        pub = MatchedPublisher(probe.create_publisher(
            Path, "global_plan", QoSProfile(depth=2, reliability=ReliabilityPolicy.RELIABLE)))
        ros.start()
        assert wait_for(lambda: node._frame == "odom", 5.0)
        planner = node.planner
        # The path alone sets the goal: its last pose.
        pub.publish(path_message([(0, 0), (5, 2), (10, 0)]))
        assert wait_for(lambda: planner.guide is not None, 5.0)
        assert (planner.goal.x, planner.goal.y) == (10.0, 0.0)
        # An empty path clears the path and keeps the goal.
        pub.publish(Path(header=path_message([]).header))
        assert wait_for(lambda: planner.guide is None, 5.0)
        assert (planner.goal.x, planner.goal.y) == (10.0, 0.0)
        # A path again, then a goal_pose: the newest wins, and the goal_pose clears the path.
        pub.publish(path_message([(0, 0), (4, 4), (8, 8)]))
        assert wait_for(lambda: planner.guide is not None and planner.goal.x == 8.0, 5.0)
        probe.goal_pub.publish(probe.goal(3.0, -2.0, 0.0))
        assert wait_for(lambda: planner.guide is None and planner.goal.x == 3.0, 5.0)
        # Bad paths are dropped, counted, and change nothing.
        before = node.dropped_messages
        nan = path_message([(0, 0), (5, 5)])
        nan.poses[0].pose.position.x = math.nan
        for bad in (path_message([(0, 0), (5, 5)], frame="map"), nan,
                    path_message([(0, 0), (500, 0)])):
            pub.publish(bad)
            time.sleep(0.2)  # (a depth-2 queue: one at a time)
        assert wait_for(lambda: node.dropped_messages >= before + 3, 5.0)
        assert planner.guide is None and planner.goal.x == 3.0
        counts = node._throttle.counts
        assert counts.get("drop:bad_global_plan", 0) >= 2
        assert counts.get("drop:global_plan_rejected", 0) >= 1
