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
"""MCAP bags (sim/bag.py): the file format, the simulator's recording, the round trip."""

import math

from mcap.reader import make_reader
import numpy as np
import pytest
from ugv_ps_planner.cli.sim import run as sim_run
from ugv_ps_planner.sim.bag import BagWriter, odometry, read_bag, serialize, twist
from ugv_ps_planner.sim.scenario import load_scenario

REQUIRED = {"/odom", "/goal_pose", "/obstacles", "/plan", "/cmd_vel", "/diagnostics",
            "/ugv_ps_planner/predicted_obstacles", "/clock", "/ground_truth/odom"}


def test_a_bag_is_one_mcap_file_of_the_ros2_profile_and_reads_back(tmp_path):
    path = tmp_path / "b.mcap"
    with BagWriter(path) as bag:
        for k in range(5):
            t = 0.1 * k
            bag.write("/odom", "nav_msgs/Odometry",
                      serialize(odometry(t, [k, -k, 0.1 * k, 0.5, 0.0], "odom", "base_link"),
                                "nav_msgs/msg/Odometry"), int(t * 1e9))
        bag.write("/cmd_vel", "geometry_msgs/msg/Twist",
                  serialize(twist(1.25, -0.5), "geometry_msgs/msg/Twist"), 10**9)
        with pytest.raises(ValueError, match="registered as"):
            bag.write("/cmd_vel", "nav_msgs/msg/Odometry", b"", 0)
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        encodings = {s.encoding for s in summary.schemas.values()}
        assert encodings == {"ros2msg"}
        assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
        # The schema carries the dependencies, as rosbag2 writes it.
        odom = next(s for s in summary.schemas.values() if s.name == "nav_msgs/msg/Odometry")
        assert b"MSG: geometry_msgs/PoseWithCovariance" in odom.data
    contents = read_bag(path)
    assert contents.counts() == {"/odom": 5, "/cmd_vel": 1}
    assert contents.types["/cmd_vel"] == "geometry_msgs/msg/Twist"
    t3, third = contents.messages["/odom"][3]
    assert t3 == int(0.3 * 1e9)
    assert third.pose.pose.position.x == 3.0 and third.pose.pose.position.y == -3.0
    assert math.isclose(2 * math.atan2(third.pose.pose.orientation.z,
                                       third.pose.pose.orientation.w), 0.3)
    assert contents.messages["/cmd_vel"][0][1].linear.x == 1.25
    with pytest.raises(ValueError, match="closed"):
        bag.write("/odom", "nav_msgs/msg/Odometry", b"", 0)


def test_the_simulator_records_its_run_and_the_bag_matches_the_result(tmp_path):
    path = tmp_path / "run.mcap"
    out = tmp_path / "run.json"
    assert sim_run(["--bag", str(path), "--json", str(out), "--quiet"]) == 0
    import json

    metrics = json.loads(out.read_text())
    traj = metrics["trajectory"]
    contents = read_bag(path)
    assert REQUIRED <= set(contents.types)
    assert contents.profile == "ros2"
    counts = contents.counts()
    # One command, odometry and clock per control step of the run.
    steps = len(traj["t"])
    assert counts["/cmd_vel"] == counts["/odom"] == counts["/clock"] == steps
    cmds = np.array([[m.linear.x, m.angular.z] for _, m in contents.messages["/cmd_vel"]])
    np.testing.assert_allclose(cmds[:, 0], traj["v_cmd"], atol=1e-5)  # (the JSON rounds)
    np.testing.assert_allclose(cmds[:, 1], traj["omega_cmd"], atol=1e-5)
    truth = np.array([[m.pose.pose.position.x, m.pose.pose.position.y]
                      for _, m in contents.messages["/ground_truth/odom"]])
    np.testing.assert_allclose(truth[:, 0], traj["x"], atol=1e-5)
    # Log time is simulated time; the goal is the scenario's.
    times = np.array([t for t, _ in contents.messages["/clock"]]) * 1e-9
    np.testing.assert_allclose(times, traj["t"], atol=1e-6)
    goal = contents.messages["/goal_pose"][0][1].pose.position
    scenario = load_scenario(None)
    assert (goal.x, goal.y) == (scenario.goal.x, scenario.goal.y)
    plans = [m for _, m in contents.messages["/plan"] if m.poses]
    assert len(plans) > 0.8 * counts["/plan"] and plans[0].header.frame_id == "odom"


def test_a_bag_path_that_is_not_mcap_is_refused(tmp_path, capsys):
    assert sim_run(["--bag", str(tmp_path / "run.bag"), "--quiet"]) == 2
    assert "--bag" in capsys.readouterr().err
