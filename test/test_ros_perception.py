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

"""planner_node's scan and map inputs: good ones build the world model, bad ones are dropped."""

import math
from pathlib import Path
import time

from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
import numpy as np
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from ros_helpers import RosHarness, wait_for
from sensor_msgs.msg import LaserScan as LaserScanMsg
from test_ros_node import Probe, run_with_scenario_settings, twist_of
from ugv_ps_planner.perception.occupancy import OccupancyGrid
from ugv_ps_planner.perception.scan import LaserScan
from ugv_ps_planner.planning.workspace import covers
from ugv_ps_planner.ros import conversions as conv
from ugv_ps_planner.ros.planner_node import PlannerNode
from ugv_ps_planner.sim.clutter import FieldSpec, post_field
from ugv_ps_planner.sim.raycast import cast_rays
from ugv_ps_planner.sim.scenario import parse_scenario

ROOT = Path(__file__).resolve().parents[1]
ANGLES = np.linspace(-2.0, 2.0, 401)
#: A wall 3 m ahead, seen from the origin.
WALL_RANGES = cast_rays((0.0, 0.0), ANGLES, 10.0, np.zeros((0, 3)),
                        np.array([[3.0, -10.0, 3.0, 10.0]]))


def scan_message(node, ranges=WALL_RANGES, shift=0.0, frame="laser", inc=None):
    inc = float(ANGLES[1] - ANGLES[0]) if inc is None else inc
    scan = LaserScan(0.0, float(ANGLES[0]), inc, 0.05, 10.0, np.asarray(ranges, float), frame)
    stamp = node.get_clock().now().nanoseconds * 1e-9 + shift
    return conv.laser_scan_message(scan, conv.seconds_to_stamp(stamp))


def grid_message(node, width=40, height=40, resolution=0.1, data=None):
    cells = np.zeros(width * height, dtype=np.int8) if data is None else data
    grid = OccupancyGrid(resolution, width, height, (2.0, -2.0, 0.0), cells)
    msg = conv.occupancy_grid_message(grid, "odom", node.get_clock().now().to_msg())
    if data is not None:
        msg.data = np.asarray(data, dtype=np.int8).tolist()
    return msg


def add_scan_peer(ros, probe):
    probe.scan_pub = probe.create_publisher(LaserScanMsg, "scan", qos_profile_sensor_data)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    probe.map_pub = probe.create_publisher(OccupancyGridMsg, "map", latched)


def test_bad_scans_and_maps_are_dropped_counted_and_the_node_keeps_its_period():
    with RosHarness() as ros:
        node = ros.add(PlannerNode(context=ros.context, parameter_overrides=[
            Parameter("scan.frame_id", value="laser")]))
        probe = ros.add(Probe(ros.context))
        add_scan_peer(ros, probe)
        ros.start()
        assert wait_for(lambda: node._frame == "odom", 5.0)
        for _ in range(4):  # a good wall, made static
            probe.scan_pub.publish(scan_message(node))
            time.sleep(0.12)
        assert wait_for(lambda: node.world.static_points() is not None, 3.0)
        established = node.world.static_points().points.copy()
        time.sleep(1.0)  # the odometry history now reaches back further than the stale scan
        start = len(probe.commands())
        t0 = time.monotonic()

        # Each message is stamped when it is sent (the node drops scans older than
        # max_scan_age: one stamped before the others were sent would be refused as stale).
        def too_long():
            msg = scan_message(node)
            msg.angle_max = 0.5                                 # length vs angles
            return msg

        def huge():
            msg = scan_message(node, np.full(100_000, 3.0), inc=2 * math.pi / 100_000)
            msg.angle_min = -math.pi
            msg.angle_max = math.pi
            return msg

        bad = [
            lambda: scan_message(node, np.full(401, np.nan)),  # every beam invalid
            lambda: scan_message(node, np.full(401, np.inf)),  # every beam no return
            lambda: scan_message(node, np.full(401, 0.01)),    # below range_min
            lambda: scan_message(node, inc=0.0),               # angle_increment 0
            lambda: scan_message(node, inc=-0.01),             # negative
            lambda: scan_message(node, frame="camera"),        # wrong frame
            lambda: scan_message(node, shift=30.0),            # future
            lambda: scan_message(node, shift=-30.0),           # too old
            lambda: scan_message(node, shift=-0.9),            # stale (odometry still known)
            too_long,
            huge,
        ]
        for make in bad:
            probe.scan_pub.publish(make())
            time.sleep(0.05)
        # 400 kB over best effort can lose a fragment on a loaded machine: like a sensor
        # stream, the huge scan is sent again (at most 10 times) until one arrives.
        for _ in range(10):
            if node._throttle.counts.get("drop:scan_thinned", 0):
                break
            time.sleep(0.2)
            probe.scan_pub.publish(huge())
        probe.map_pub.publish(grid_message(node, resolution=0.0))
        time.sleep(0.2)
        probe.map_pub.publish(grid_message(node, data=np.zeros(7)))
        time.sleep(0.2)
        too_big = OccupancyGridMsg()
        too_big.header.frame_id = "odom"
        too_big.info.resolution = 0.05
        too_big.info.width = too_big.info.height = 20_000
        probe.map_pub.publish(too_big)
        time.sleep(1.0)
        elapsed = time.monotonic() - t0
        counts = node._throttle.counts
        assert counts.get("drop:scan_frame", 0) >= 1
        assert counts.get("drop:scan_refused", 0) >= 3  # increment 0, negative, length
        assert counts.get("drop:scan_no_pose", 0) >= 2  # future and too old stamps
        assert counts.get("drop:scan_stale", 0) >= 1  # older than world.max_scan_age
        assert counts.get("drop:scan_thinned", 0) >= 1
        assert counts.get("drop:map_refused", 0) >= 3
        assert not any(k.startswith("exception:") for k in counts), counts
        cmds = probe.commands()[start:]
        assert len(cmds) >= 0.7 * elapsed * 20, "cmd_vel lost its period"
        assert all(math.isfinite(twist_of(m).linear.x) for _, m in cmds)
        # What the good scans established is still there (the all-inf scan carved nothing
        # that a later good scan does not restore; the NaN one changed nothing).
        for _ in range(3):
            probe.scan_pub.publish(scan_message(node))
            time.sleep(0.12)
        kept = node.world.static_points()
        assert kept is not None and np.max(kept.distances(established)) < 0.15


def test_a_good_map_blocks_goals_inside_it_and_can_be_replaced():
    with RosHarness() as ros:
        node = ros.add(PlannerNode(context=ros.context))
        probe = ros.add(Probe(ros.context))
        add_scan_peer(ros, probe)
        ros.start()
        assert wait_for(lambda: node._frame == "odom", 5.0)
        data = np.zeros(40 * 40, dtype=np.int8)
        data.reshape(40, 40)[15:25, 15:25] = 100  # a 1 m block at (3.5..4.5, -0.5..0.5)
        probe.map_pub.publish(grid_message(node, data=data))
        assert wait_for(lambda: node.world.map_points is not None, 5.0)
        assert node.world.map_points.distances(np.array([[4.0, 0.0]]))[0] < 0
        # The workspace becomes the map's extent (grown to hold the vehicle at the origin).
        policy = node.planner.workspace_policy
        extent = policy.map_extent
        assert policy.mode == "map"
        assert np.allclose([extent.x_min, extent.x_max, extent.y_min, extent.y_max],
                           [2.0, 6.0, -2.0, 2.0], atol=1e-5)
        probe.goal_pub.publish(probe.goal(5.0, 1.5, 0.0))

        def holds() -> bool:  # the extent, grown by radius + 1 m round the vehicle and goal
            ws = node.planner.workspace
            return (covers(ws, extent) and ws.contains(5.0, 1.5, pad=1.0) and ws.x_min < -1.0
                    and ws.x_max < 6.5 and ws.y_max < 3.0)

        assert wait_for(holds, 5.0)
        probe.map_pub.publish(grid_message(node, data=np.zeros(1600, dtype=np.int8)))
        assert wait_for(lambda: node.world.map_points is None, 5.0)
        assert node._map_received


#: The scanner of the perception scenarios (bench/make_worlds.py).
SCAN_SPEC = {"beams": 720, "fov": 4.71, "range_max": 10.0, "range_noise": 0.01, "rate": 10.0,
             "mount": [0.1, 0.0, 0.0]}


def test_scan_only_closed_loop_over_dds():
    # A seeded post field, sensed by scans only, over DDS. (How fast the corridor NLP gets
    # through tight clutter is measured by bench/perception.py, not asserted here: a wall-clock
    # limit on progress would make this a timed test.)
    doc = post_field(2, FieldSpec(length=14.0, width=8.0, posts=30, gap=1.4), sensing_range=10.0)
    doc.update(perception="scan", scan=SCAN_SPEC, version=3)
    scenario = parse_scenario(doc, "<scan post field>")
    # The node runs the scenario's planner settings (the corridor among them), as the demo does.
    result, node = run_with_scenario_settings(scenario, wall_limit=90.0)
    m = result.metrics
    assert m["collisions"] == 0 and m["min_clearance"] > 0.0
    assert m["reached"], m["final_position_error"]
    assert node.world.scans > 50
    assert not any(k.startswith("exception:") for k in node._throttle.counts)
