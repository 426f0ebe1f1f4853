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

"""Message conversions and the obstacle inbox, on messages only (no DDS, no rclpy.init)."""

import math
from pathlib import Path

from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Point, PoseStamped, Quaternion, Twist, TwistStamped
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.serialization import serialize_message
from shapely.geometry import Polygon
from ugv_ps_planner.obstacles.circle import CircleObstacle
from ugv_ps_planner.obstacles.polygon import PolygonObstacle
from ugv_ps_planner.ros import conversions as conv
from ugv_ps_planner.ros.inbox import cdr_sequence_length, EMPTY_ARRAY, ObstacleInbox
from ugv_ps_planner.ros.sim_node import sighting_markers
from ugv_ps_planner.sim.scenario import load_scenario
from ugv_ps_planner.sim.world import observe, World
from visualization_msgs.msg import Marker, MarkerArray

ROOT = Path(__file__).resolve().parents[1]

FRAME = "odom"


def odometry(x=1.0, y=2.0, q=(0.0, 0.0, 0.0, 1.0), v=0.5, omega=0.2, stamp=(3, 500_000_000)):
    msg = Odometry()
    msg.header.frame_id = FRAME
    msg.header.stamp = Time(sec=stamp[0], nanosec=stamp[1])
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation = Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])
    msg.twist.twist.linear.x = v
    msg.twist.twist.angular.z = omega
    return msg


def yaw_quaternion(yaw, scale=1.0):
    return (0.0, 0.0, scale * math.sin(yaw / 2), scale * math.cos(yaw / 2))


def marker(kind=Marker.CYLINDER, x=0.0, y=0.0, size=1.0, ns="obs", ident=0, yaw=0.0,
           frame=FRAME, stamp=(0, 0), lifetime=(0, 0), action=Marker.ADD, points=(), width=None):
    m = Marker()
    m.header.frame_id = frame
    m.header.stamp = Time(sec=stamp[0], nanosec=stamp[1])
    m.ns, m.id, m.type, m.action = ns, ident, kind, action
    m.pose.position.x, m.pose.position.y = float(x), float(y)
    qx, qy, qz, qw = yaw_quaternion(yaw)
    m.pose.orientation = Quaternion(x=qx, y=qy, z=qz, w=qw)
    m.scale.x = float(size)
    m.scale.y = float(size if width is None else width)
    m.lifetime = Duration(sec=lifetime[0], nanosec=lifetime[1])
    m.points = [Point(x=float(px), y=float(py), z=0.0) for px, py in points]
    return m


def array(*markers):
    return MarkerArray(markers=list(markers))


# ---------------------------------------------------------------------------- odometry, goals
def test_odometry_moves_the_axle_point_to_the_reference_point():
    yaw = 0.7
    state = conv.odometry_to_state(odometry(q=yaw_quaternion(yaw)), 0.3, fallback_time=9.0)
    assert state.t == pytest.approx(3.5)
    assert state.yaw == pytest.approx(yaw)
    assert (state.x, state.y) == pytest.approx((1.0 + 0.3 * math.cos(yaw),
                                                2.0 + 0.3 * math.sin(yaw)))
    assert (state.v, state.omega) == (0.5, 0.2)
    # An unset stamp takes the fallback time; no offset keeps the axle point.
    state = conv.odometry_to_state(odometry(stamp=(0, 0)), 0.0, fallback_time=9.0)
    assert state.t == 9.0 and (state.x, state.y) == (1.0, 2.0) and state.yaw == 0.0


@pytest.mark.parametrize("yaw", [0.0, 1.0, -2.5, math.pi - 1e-6, 3.0])
@pytest.mark.parametrize("scale", [1.0, 0.01, 7.0])
def test_yaw_from_a_quaternion_unit_or_not(yaw, scale):
    qx, qy, qz, qw = yaw_quaternion(yaw, scale)
    assert conv.yaw_from_quaternion(Quaternion(x=qx, y=qy, z=qz, w=qw)) == pytest.approx(yaw)
    # The negated quaternion is the same rotation.
    assert conv.yaw_from_quaternion(Quaternion(x=-qx, y=-qy, z=-qz, w=-qw)) == pytest.approx(
        yaw, abs=1e-9)


def test_yaw_of_a_tilted_quaternion_is_its_heading():
    # Yaw 0.5 then a 0.2 rad roll: the heading of the x axis is still 0.5.
    cr, sr, cy, sy = math.cos(0.1), math.sin(0.1), math.cos(0.25), math.sin(0.25)
    q = Quaternion(x=cy * sr, y=sy * sr, z=sy * cr, w=cy * cr)
    assert conv.yaw_from_quaternion(q) == pytest.approx(0.5)


@pytest.mark.parametrize(
    "changes, needle",
    [
        ({"x": math.nan}, "odometry pose has non-finite values"),
        ({"y": math.inf}, "odometry pose has non-finite values"),
        ({"x": 2e6}, "odometry pose has implausible values"),
        ({"v": math.nan}, "odometry twist has non-finite values"),
        ({"omega": 2e3}, "odometry twist has implausible values"),
        ({"q": (0.0, 0.0, 0.0, 0.0)}, "zero quaternion"),
        ({"q": (0.0, 0.0, 1e-7, 0.0)}, "zero quaternion"),
        ({"q": (0.0, 0.0, math.nan, 1.0)}, "quaternion has non-finite components"),
    ],
)
def test_bad_odometry_raises_message_error(changes, needle):
    with pytest.raises(conv.MessageError, match=needle):
        conv.odometry_to_state(odometry(**changes), 0.2, 0.0)


def test_pose_to_goal_checks_the_frame_and_applies_the_offset():
    msg = PoseStamped()
    msg.header.frame_id = FRAME
    msg.pose.position.x, msg.pose.position.y = 4.0, -1.0
    qx, qy, qz, qw = yaw_quaternion(-1.2)
    msg.pose.orientation = Quaternion(x=qx, y=qy, z=qz, w=qw)
    goal = conv.pose_to_goal(msg, FRAME, 0.5)
    assert (goal.x, goal.y, goal.yaw) == pytest.approx(
        (4.0 + 0.5 * math.cos(-1.2), -1.0 + 0.5 * math.sin(-1.2), -1.2))
    assert (goal.v, goal.omega) == (0.0, 0.0)
    msg.header.frame_id = ""
    assert conv.pose_to_goal(msg, FRAME, 0.0).x == 4.0  # empty: the planning frame
    msg.header.frame_id = "map"
    with pytest.raises(conv.MessageError, match="goal is in frame 'map' but the planning frame "
                                                "is 'odom'"):
        conv.pose_to_goal(msg, FRAME, 0.0)
    msg.header.frame_id = FRAME
    msg.pose.position.x = math.nan
    with pytest.raises(conv.MessageError, match="goal position has non-finite values"):
        conv.pose_to_goal(msg, FRAME, 0.0)


# ---------------------------------------------------------------------------- markers
def test_cylinders_and_spheres_are_circles():
    msg = array(marker(Marker.CYLINDER, 3.0, 4.0, 2.0, ident=1, stamp=(7, 0)),
                marker(Marker.SPHERE, -1.0, 0.5, 0.6, ns="people", ident=2))
    obs, deleted, delete_all, rejected = conv.markers_to_observations(msg, FRAME, now=20.0)
    assert (deleted, delete_all, rejected) == ([], False, [])
    (a, life_a), (b, life_b) = obs
    assert (a.ident, a.x, a.y, a.radius, a.stamp) == ("obs/1", 3.0, 4.0, 1.0, 7.0)
    assert a.shape is None and b.shape is None
    assert (b.ident, b.x, b.y, b.radius, b.stamp) == ("people/2", -1.0, 0.5, 0.3, 20.0)
    assert life_a == life_b == 0.0


def test_a_cube_is_a_rotated_rectangle_polygon():
    yaw = math.pi / 6
    msg = array(marker(Marker.CUBE, 5.0, 3.0, 4.0, width=2.0, ident=7, yaw=yaw))
    (ob, _), = conv.markers_to_observations(msg, FRAME, 1.0)[0]
    c, s = math.cos(yaw), math.sin(yaw)
    corners = {(round(5.0 + c * dx - s * dy, 9), round(3.0 + s * dx + c * dy, 9))
               for dx, dy in ((2, 1), (-2, 1), (-2, -1), (2, -1))}
    assert {(round(x, 9), round(y, 9)) for x, y in ob.shape.vertices} == corners
    assert Polygon(ob.shape.vertices).area == pytest.approx(8.0)
    assert (ob.x, ob.y) == pytest.approx((5.0, 3.0))
    assert ob.radius == pytest.approx(math.sqrt(5.0))
    assert ob.ident == "obs/7" and ob.is_valid()


def test_a_line_strip_is_a_polygon_placed_by_the_marker_pose():
    square = [(0, 0), (2, 0), (2, 1), (0, 1), (0, 0)]  # closed, in the marker frame
    msg = array(marker(Marker.LINE_STRIP, 10.0, -2.0, 0.05, ident=3, yaw=math.pi / 2,
                       points=square))
    (ob, _), = conv.markers_to_observations(msg, FRAME, 1.0)[0]
    # Rotated by 90 degrees about the pose, then moved to (10, -2).
    expected = {(10.0, -2.0), (10.0, 0.0), (9.0, 0.0), (9.0, -2.0)}
    assert {(round(x, 9) + 0.0, round(y, 9) + 0.0) for x, y in ob.shape.vertices} == expected
    assert (ob.x, ob.y) == pytest.approx((9.5, -1.0))
    shape = PolygonObstacle(ob.shape.vertices)
    assert shape.contains(9.5, -1.0) and not shape.contains(10.5, -1.0)


def test_bad_markers_are_dropped_alone_with_the_reason():
    concave = [(0, 0), (2, 0), (2, 2), (1, 0.5), (0, 2)]
    msg = array(
        marker(Marker.CYLINDER, 1.0, 1.0, 1.0, ident=0),
        marker(Marker.LINE_STRIP, ident=1, points=concave),
        marker(Marker.ARROW, ident=2),
        marker(Marker.CYLINDER, ident=3, frame="map"),
        marker(Marker.CYLINDER, ident=4, size=0.0),
        marker(Marker.CYLINDER, ident=5, x=math.nan),
        marker(Marker.CUBE, ident=6, size=1.0, width=-1.0),
        marker(Marker.LINE_STRIP, ident=7, points=[(math.cos(a), math.sin(a)) for a in
                                                   np.linspace(0, 6, 65)]),
        marker(Marker.CYLINDER, ident=8, lifetime=(-1, 0)),
        marker(Marker.CYLINDER, ident=9, action=5),
        marker(Marker.SPHERE, 2.0, 2.0, 1.0, ident=10),
    )
    obs, _, _, rejected = conv.markers_to_observations(msg, FRAME, 1.0)
    assert [o.ident for o, _ in obs] == ["obs/0", "obs/10"]
    assert len(rejected) == 9
    needles = ["marker obs/1: polygon obs/1: must be convex", "type 0 is not a CYLINDER",
               "marker obs/3 is in frame 'map'", "marker obs/4 has radius 0.0 <= 0",
               "marker obs/5 has non-finite values", "marker obs/6 has a non-positive size",
               "marker obs/7 has more than 64 points", "marker obs/8 has a bad lifetime",
               "unknown action 5"]
    for needle, reason in zip(needles, rejected):
        assert needle in reason, (needle, reason)


def test_delete_deleteall_and_lifetime():
    msg = array(
        marker(Marker.CYLINDER, ident=1),
        marker(action=Marker.DELETE, ident=2),
        marker(action=Marker.DELETEALL),
        marker(Marker.CYLINDER, ident=3, lifetime=(2, 500_000_000)),
        marker(action=Marker.DELETE, ns="other", ident=4),
    )
    obs, deleted, delete_all, rejected = conv.markers_to_observations(msg, FRAME, 1.0)
    assert delete_all and rejected == []
    assert [(o.ident, life) for o, life in obs] == [("obs/3", 2.5)]
    assert deleted == ["other/4"]  # the delete before the DELETEALL is moot


# ---------------------------------------------------------------------------- outgoing
def test_path_message_gives_base_link_poses():
    rows = np.array([[0.0, 1.0, 1.0, 0.0], [0.5, 2.0, 1.5, math.pi / 2], [1.25, 2.0, 3.0, 3.0]])
    stamp = Time(sec=4, nanosec=0)
    path = conv.path_message(rows, FRAME, 0.5, stamp)
    assert path.header.frame_id == FRAME and path.header.stamp == stamp
    assert len(path.poses) == 3
    for row, pose in zip(rows, path.poses):
        p = pose.pose.position
        assert (p.x, p.y) == pytest.approx((row[1] - 0.5 * math.cos(row[3]),
                                            row[2] - 0.5 * math.sin(row[3])))
        assert conv.yaw_from_quaternion(pose.pose.orientation) == pytest.approx(row[3])
        assert conv.stamp_to_seconds(pose.header.stamp) == pytest.approx(row[0])
        assert pose.header.frame_id == FRAME
    assert conv.path_message(None, FRAME, 0.5, stamp).poses == []


def test_twist_message_zeroes_non_finite_values():
    twist = conv.twist_message(1.5, -0.3, False, "base_link", Time())
    assert isinstance(twist, Twist) and (twist.linear.x, twist.angular.z) == (1.5, -0.3)
    twist = conv.twist_message(math.nan, math.inf, False, "base_link", Time())
    assert (twist.linear.x, twist.angular.z) == (0.0, 0.0)
    stamped = conv.twist_message(-math.inf, 0.7, True, "base_link", Time(sec=2))
    assert isinstance(stamped, TwistStamped)
    assert stamped.header.frame_id == "base_link" and stamped.header.stamp.sec == 2
    assert (stamped.twist.linear.x, stamped.twist.angular.z) == (0.0, 0.7)


def test_obstacle_markers_draw_circles_predictions_and_polygons():
    static = CircleObstacle(1.0, 2.0, 0.5, ident="s")
    mover = CircleObstacle(0.0, 0.0, 1.0, vx=1.0, vy=0.0, growth=0.2, ident="m")
    box = PolygonObstacle.rectangle(5.0, 5.0, 2.0, 1.0, ident="b")
    msg = conv.obstacle_markers([static, mover, box], FRAME, Time(sec=1), horizon=2.0, steps=4)
    kinds = [m.type for m in msg.markers]
    assert msg.markers[0].action == Marker.DELETEALL
    # static: 1 cylinder; mover: 5 predicted cylinders and an arrow; polygon: a LINE_STRIP.
    assert kinds[1:] == [Marker.CYLINDER] * 6 + [Marker.ARROW, Marker.LINE_STRIP]
    assert msg.markers[1].scale.x == 1.0 and msg.markers[1].pose.position.x == 1.0
    last = msg.markers[6]  # the mover predicted 2 s ahead, grown by 0.2 m/s
    assert last.pose.position.x == pytest.approx(2.0)
    assert last.scale.x == pytest.approx(2.0 * (1.0 + 0.4))
    assert len({(m.ns, m.id) for m in msg.markers[1:]}) == len(msg.markers) - 1
    strip = msg.markers[-1]
    points = [(p.x, p.y) for p in strip.points]
    assert len(points) == 5 and points[0] == points[-1]
    assert {(round(x, 9), round(y, 9)) for x, y in points} == {(6.0, 5.5), (4.0, 5.5),
                                                               (4.0, 4.5), (6.0, 4.5)}
    # The outline parses back to the same polygon.
    back = conv.markers_to_observations(array(strip), FRAME, 1.0)[0][0][0]
    assert Polygon(back.shape.vertices).equals(box.shape)


def test_diagnostics_message_formats_values():
    msg = conv.diagnostics_message("planner", DiagnosticStatus.WARN, "slow",
                                   [("solve_ms", 12.345678), ("failures", 3), ("clear", math.nan),
                                    ("kind", "brake")], Time(sec=5), "ugv")
    status, = msg.status
    assert status.level == DiagnosticStatus.WARN and status.name == "planner"
    assert status.message == "slow" and status.hardware_id == "ugv"
    assert [(kv.key, kv.value) for kv in status.values] == [
        ("solve_ms", "12.35"), ("failures", "3"), ("clear", "nan"), ("kind", "brake")]
    assert msg.header.stamp.sec == 5


def test_stamps_round_trip():
    assert conv.stamp_to_seconds(conv.seconds_to_stamp(12.25)) == 12.25
    assert conv.seconds_to_stamp(-3.0) == Time(sec=0, nanosec=0)
    assert conv.seconds_to_stamp(1.9999999999).nanosec <= 999_999_999


# ---------------------------------------------------------------------------- the inbox
@pytest.mark.parametrize("count", [0, 1, 500])
def test_cdr_sequence_length_of_real_marker_arrays(count):
    data = serialize_message(array(*[marker(ident=i) for i in range(count)]))
    assert cdr_sequence_length(data) == count


def test_cdr_sequence_length_reads_both_byte_orders_and_refuses_other_data():
    assert cdr_sequence_length(EMPTY_ARRAY) == 0
    assert cdr_sequence_length(bytes([0, 0, 0, 0, 0, 0, 1, 2])) == 258
    assert cdr_sequence_length(bytes([0, 1, 0, 0, 2, 1, 0, 0])) == 258
    assert cdr_sequence_length(b"\x00\x01\x00") is None
    assert cdr_sequence_length(bytes([1, 1, 0, 0, 0, 0, 0, 0])) is None
    assert cdr_sequence_length(bytes([0, 2, 0, 0, 0, 0, 0, 0])) is None


class Drops:
    """A fake ``drop`` that records every call."""

    def __init__(self):
        self.calls = []

    def __call__(self, kind, text, count):
        self.calls.append((kind, text, count))

    def kinds(self):
        return [kind for kind, _, _ in self.calls]


def inbox(drops, max_markers=200, max_array_markers=1000, blind_time=1.5):
    return ObstacleInbox(drops, max_markers, max_array_markers, blind_time)


def test_offer_and_drain_give_the_observations():
    drops = Drops()
    box = inbox(drops)
    msg = array(marker(Marker.CYLINDER, 3.0, 4.0, 2.0, ident=1, lifetime=(0, 500_000_000)),
                marker(Marker.CUBE, 6.0, 0.0, 2.0, width=1.0, ident=2),
                marker(Marker.ARROW, ident=3))
    box.offer(serialize_message(msg), FRAME, now=10.0)
    batch = box.drain(10.1, origin=(0.0, 0.0))
    assert [(o.ident, o.x, o.y, o.radius, o.stamp) for o in batch.observations[:1]] == [
        ("obs/1", 3.0, 4.0, 1.0, 10.0)]
    shape = batch.observations[1].shape
    assert shape is not None and len(shape.vertices) == 4
    assert not batch.delete_all and batch.deleted == [] and batch.expired == []
    assert drops.kinds() == ["bad_marker"]  # the arrow
    # The circle's 0.5 s lifetime runs out (from its arrival).
    assert box.drain(10.6, origin=None).expired == ["obs/1"]
    assert box.drain(11.0, origin=None).observations == []
    box.offer(b"\x07garbage", FRAME, now=11.0)
    assert drops.kinds()[-1] == "obstacles_undecodable"


def test_an_oversize_array_is_refused_and_blinds_the_node():
    drops = Drops()
    box = inbox(drops, max_markers=5, max_array_markers=10, blind_time=1.5)
    assert not box.blind(0.0)
    box.offer(serialize_message(array(*[marker(ident=i) for i in range(11)])), FRAME, now=5.0)
    assert box.refused_arrays == 1
    assert drops.calls[0][0] == "obstacles_oversize" and "11 markers" in drops.calls[0][1]
    assert box.blind(5.0) and box.blind(6.49) and not box.blind(6.5)
    assert box.drain(5.1, origin=(0.0, 0.0)).observations == []
    # An array at the limit is taken (and capped to the nearest five).
    box.offer(serialize_message(array(*[marker(ident=i, x=i) for i in range(10)])), FRAME, 7.0)
    assert box.refused_arrays == 1 and len(box.drain(7.0, (0.0, 0.0)).observations) == 5


def test_max_markers_keeps_the_nearest():
    drops = Drops()
    box = inbox(drops, max_markers=2)
    # Surface distances from (10, 0): 9.0, 2.5, 0.5, 6.0, 1.0 (the big one is near).
    msg = array(marker(x=0.0, size=2.0, ident=0), marker(x=7.0, size=1.0, ident=1),
                marker(x=13.0, size=5.0, ident=2), marker(x=16.5, size=1.0, ident=3),
                marker(x=10.0, y=1.5, size=1.0, ident=4))
    box.offer(serialize_message(msg), FRAME, now=1.0)
    batch = box.drain(1.0, origin=(10.0, 0.0))
    assert [o.ident for o in batch.observations] == ["obs/2", "obs/4"]
    (kind, text, count), = drops.calls
    assert (kind, count) == ("markers_capped", 3) and "kept the 2 nearest of 5" in text


def test_a_backlog_of_arrays_drops_the_oldest():
    drops = Drops()
    box = inbox(drops)
    for k in range(10):
        box.offer(serialize_message(array(marker(ident=k))), FRAME, now=float(k))
    assert drops.kinds() == ["obstacles_backlog"] * 2
    batch = box.drain(10.0, None)
    assert [o.ident for o in batch.observations] == [f"obs/{k}" for k in range(2, 10)]


def test_the_simulators_sightings_of_a_polygon_world_round_trip_through_markers():
    scenario = load_scenario(str(ROOT / "scenarios" / "closed_loop" / "walls.yaml"))
    world = World(scenario.obstacles)
    state = np.array([*scenario.start[:2], 0.0, 0.0, 0.0])
    seen = observe(world, state, 0.0, 1e3, 0.0, np.random.default_rng(0))
    msg = sighting_markers(seen, world.names, FRAME, Time(sec=1))
    assert len(msg.markers) == len(seen) == len(scenario.obstacles)
    obs, _, _, rejected = conv.markers_to_observations(msg, FRAME, 1.0)
    assert not rejected
    shapes = [ob.shape for ob, _ in obs if ob.shape is not None]
    truth = [o.static_shape for o in scenario.obstacles if o.static_shape is not None]
    assert len(shapes) == len(truth) > 0
    for shape in shapes:
        assert any(Polygon(shape.vertices).equals(Polygon(t.vertices)) for t in truth)
