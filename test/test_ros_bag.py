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
"""Recording over DDS (ros/bag_recorder.py) and ``ugv_ps_demo --bag``: the bag round trip."""

import os
import subprocess
import sys
import time

from ros_helpers import next_domain, RosHarness, wait_for
from test_ros_node import moving, Probe, twist_of
from ugv_ps_planner.ros.bag_recorder import BagRecorder
from ugv_ps_planner.ros.planner_node import PlannerNode
from ugv_ps_planner.sim.bag import read_bag

DEMO_TOPICS = {"/odom", "/ground_truth/odom", "/goal_pose", "/obstacles", "/plan", "/cmd_vel",
               "/diagnostics", "/ugv_ps_planner/predicted_obstacles"}


def test_the_recorder_writes_what_was_on_the_wire(tmp_path):
    path = tmp_path / "live.mcap"
    with RosHarness() as ros:
        ros.add(PlannerNode(context=ros.context))
        probe = ros.add(Probe(ros.context))
        recorder = ros.add(BagRecorder(str(path), context=ros.context))
        probe.pose = [1.5, -0.5, 0.3, 0.0, 0.0]
        ros.start()
        time.sleep(1.0)  # discovery
        probe.goal_pub.publish(probe.goal(5.0, 1.0, 0.0))
        assert wait_for(lambda: moving(probe), 20.0)
        time.sleep(1.0)
        probe.publishing = False
        time.sleep(0.5)
        recorder.close()
        received = [twist_of(m) for _, m in probe.commands()]
    contents = read_bag(path)
    assert {"/odom", "/goal_pose", "/plan", "/cmd_vel", "/diagnostics"} <= set(contents.types)
    assert contents.types["/odom"] == "nav_msgs/msg/Odometry"
    assert contents.types["/cmd_vel"] == "geometry_msgs/msg/Twist"
    odom = contents.messages["/odom"][-1][1]
    assert (odom.pose.pose.position.x, odom.pose.pose.position.y) == (1.5, -0.5)
    goal = contents.messages["/goal_pose"][0][1].pose.position
    assert (goal.x, goal.y) == (5.0, 1.0)
    # The recorded commands are the commands the probe received (the same samples).
    recorded = [(m.linear.x, m.angular.z) for _, m in contents.messages["/cmd_vel"]]
    seen = {(c.linear.x, c.angular.z) for c in received}
    assert len(recorded) >= 0.9 * len(received)
    assert sum(1 for r in recorded if r in seen) >= 0.9 * len(recorded)
    plans = [m for _, m in contents.messages["/plan"] if m.poses]
    assert plans and plans[-1].header.frame_id == "odom"
    times = [t for t, _ in contents.messages["/cmd_vel"]]
    assert times == sorted(times) and times[-1] - times[0] > 0.5e9


def test_the_demo_records_its_run_with_one_flag(tmp_path):
    path = tmp_path / "demo.mcap"
    env = dict(os.environ, ROS_DOMAIN_ID=str(next_domain()),
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    done = subprocess.run(
        [sys.executable, "-m", "ugv_ps_planner.ros.demo", "--bag", str(path),
         "--json", str(tmp_path / "demo.json"), "--plot", ""],
        env=env, capture_output=True, text=True, timeout=240,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert "bag: " in done.stdout
    contents = read_bag(path)
    assert contents.profile == "ros2"
    assert DEMO_TOPICS <= set(contents.types), set(contents.types)
    counts = contents.counts()
    assert counts["/cmd_vel"] > 100 and counts["/odom"] > 100
    last = contents.messages["/ground_truth/odom"][-1][1].pose.pose.position
    goal = contents.messages["/goal_pose"][-1][1].pose.position
    assert abs(last.x - goal.x) < 1.0 and abs(last.y - goal.y) < 1.0
