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
ROS message <-> planner types.

Message classes only: no rclpy, no node, no executor.

Everything a message can carry that the planner must not see (NaN or inf, a zero quaternion,
a radius <= 0, an unknown marker type or action, a frame other than the planning frame) raises
:class:`MessageError` with the reason, so the node can drop the message with a throttled
warning and keep running.

Frames: the planning frame is the ``header.frame_id`` of the odometry (e.g. ``odom``). There is
no tf2 on the target machine, so goals and obstacles must already be expressed in that frame;
anything else is rejected (an empty ``frame_id`` is taken to mean the planning frame).

Points: odometry and goals describe ``base_link`` (the wheel-axle midpoint A). The planner works
with the reference point C = A + d (cos yaw, sin yaw) (:mod:`ugv_ps_planner.models.vehicle`); the
conversions here apply that offset in both directions, so published paths are base_link poses.
"""

from __future__ import annotations

import math
from typing import Any, Iterable, List, Optional, Sequence, Tuple

from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PoseStamped, Quaternion, Twist, TwistStamped
from nav_msgs.msg import Odometry, Path
import numpy as np
from visualization_msgs.msg import Marker, MarkerArray

from ..core.angles import axle_to_reference, reference_to_axle
from ..core.datatypes import COORDINATE_RANGE, Goal, ObstacleObservation, StateEstimate
from ..models.vehicle import OMEGA, V, X, Y, YAW
from ..obstacles.base import Obstacle
from ..obstacles.circle import CircleObstacle
from ..obstacles.polygon import PolygonObstacle
from ..perception.occupancy import OccupancyGrid
from ..perception.scan import LaserScan


class MessageError(ValueError):
    """A message the planner cannot use; the text says why."""


def stamp_to_seconds(stamp: Time) -> float:
    """``builtin_interfaces/Time`` as float seconds."""
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


def seconds_to_stamp(t: float) -> Time:
    """Float seconds as ``builtin_interfaces/Time`` (clamped at 0)."""
    t = max(float(t), 0.0)
    sec = int(math.floor(t))
    nanosec = min(int(round((t - sec) * 1e9)), 999_999_999)
    return Time(sec=sec, nanosec=nanosec)


def duration_to_seconds(d: Duration) -> float:
    """``builtin_interfaces/Duration`` as float seconds."""
    return float(d.sec) + 1e-9 * float(d.nanosec)


def yaw_from_quaternion(q: Quaternion) -> float:
    """
    Return the yaw of a quaternion (normalised first).

    Raises on a zero or non-finite quaternion.
    """
    values = (q.x, q.y, q.z, q.w)
    if not all(math.isfinite(v) for v in values):
        raise MessageError("quaternion has non-finite components")
    norm = math.sqrt(sum(v * v for v in values))
    if norm < 1e-6:
        raise MessageError("zero quaternion")
    x, y, z, w = (v / norm for v in values)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quaternion_from_yaw(yaw: float) -> Quaternion:
    """Return the quaternion of a rotation by ``yaw`` about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


#: Most points of a LINE_STRIP outline.
MAX_OUTLINE_POINTS = 64
#: Largest plausible coordinate (m: the range a workspace may have) and speed (m/s or rad/s).
#: Finite but absurd values (1e300) would overflow the optimiser's arithmetic, so they are
#: rejected like NaN.
MAX_COORDINATE = COORDINATE_RANGE
MAX_RATE = 1.0e3


def _finite(where: str, *values: float, limit: float = MAX_COORDINATE) -> None:
    if not all(math.isfinite(v) for v in values):
        raise MessageError(f"{where} has non-finite values")
    if any(abs(v) > limit for v in values):
        raise MessageError(f"{where} has implausible values (beyond {limit:g})")


def check_frame(frame_id: str, planning_frame: str, what: str) -> None:
    """Reject a frame other than the planning frame (empty means the planning frame)."""
    if frame_id and planning_frame and frame_id != planning_frame:
        raise MessageError(
            f"{what} is in frame '{frame_id}' but the planning frame is '{planning_frame}' (no "
            "tf2 here: "
            "publish it in the odometry frame)"
        )


def odometry_to_state(msg: Odometry, offset_d: float, fallback_time: float) -> StateEstimate:
    """
    Odometry of base_link as a state estimate of the reference point.

    Speeds come from ``twist.twist`` (body frame): ``linear.x`` and ``angular.z``. The stamp is the
    header's, or ``fallback_time`` when the header is unset.
    """
    p = msg.pose.pose.position
    t = msg.twist.twist
    _finite("odometry pose", p.x, p.y)
    _finite("odometry twist", t.linear.x, t.angular.z, limit=MAX_RATE)
    yaw = yaw_from_quaternion(msg.pose.pose.orientation)
    stamp = stamp_to_seconds(msg.header.stamp)
    x, y = axle_to_reference(p.x, p.y, yaw, offset_d)
    return StateEstimate(
        stamp if stamp > 0 else fallback_time, x, y, yaw, float(t.linear.x), float(t.angular.z)
    )


def pose_to_goal(msg: PoseStamped, planning_frame: str, offset_d: float) -> Goal:
    """Convert a goal pose (RViz's 2D Goal Pose) for base_link to a goal of the reference point."""
    check_frame(msg.header.frame_id, planning_frame, "goal")
    p = msg.pose.position
    _finite("goal position", p.x, p.y)
    yaw = yaw_from_quaternion(msg.pose.orientation)
    x, y = axle_to_reference(p.x, p.y, yaw, offset_d)
    return Goal(x, y, yaw)


#: Most poses of a global path taken (a 2 km path at 2 cm spacing).
MAX_PATH_POSES = 100_000


def path_to_route(msg: Path, planning_frame: str, offset_d: float) -> Tuple[np.ndarray, Goal]:
    """
    Convert a global path (nav_msgs/Path of base_link poses) to route points and its goal.

    The goal is the last pose (its yaw included; a position-only goal drops it later); the
    route points are the poses' positions. Raises :class:`MessageError` for a foreign frame,
    too many poses, or a non-finite position; an empty path is the caller's to handle.
    """
    check_frame(msg.header.frame_id, planning_frame, "global_plan")
    if len(msg.poses) > MAX_PATH_POSES:
        raise MessageError(f"global_plan has {len(msg.poses)} poses, more than {MAX_PATH_POSES}")
    pts = np.array([(p.pose.position.x, p.pose.position.y) for p in msg.poses], dtype=float)
    if not np.all(np.isfinite(pts)):
        raise MessageError("global_plan has a non-finite position")
    last = PoseStamped()
    last.header = msg.header
    last.pose = msg.poses[-1].pose
    return pts, pose_to_goal(last, planning_frame, offset_d)


def markers_to_observations(
    msg: MarkerArray, planning_frame: str, now: float
) -> Tuple[List[Tuple[ObstacleObservation, float]], List[str], bool, List[str]]:
    """
    Parse a MarkerArray of obstacles.

    Each marker with action ADD/MODIFY is one obstacle with identity ``"ns/id"``: a CYLINDER or
    SPHERE is a circle (its position, radius ``scale.x / 2``); a LINE_STRIP is the closed
    outline of a static convex polygon (its points, placed by the marker pose); a CUBE is a
    static rectangle ``scale.x`` x ``scale.y`` at the marker pose, rotated by its yaw. DELETE
    removes one identity, DELETEALL all of them. Returns ``(observations with their lifetime in
    s (0 = forever), deleted identities, delete_all, reasons for the markers that were
    dropped)``; a bad marker is dropped alone. It reads rclpy messages and rosbags-decoded ones
    alike (the same field names).
    """
    observations: List[Tuple[ObstacleObservation, float]] = []
    deleted: List[str] = []
    delete_all = False
    rejected: List[str] = []
    for marker in msg.markers:
        ident = f"{marker.ns}/{marker.id}"
        try:
            if marker.action == Marker.DELETEALL:
                delete_all = True
                observations.clear()
                deleted.clear()
                continue
            if marker.action == Marker.DELETE:
                deleted.append(ident)
                continue
            if marker.action != Marker.ADD:
                raise MessageError(f"unknown action {marker.action}")
            if marker.type not in MARKER_SHAPES:
                raise MessageError(
                    f"type {marker.type} is not a CYLINDER, SPHERE, CUBE or LINE_STRIP"
                )
            check_frame(marker.header.frame_id, planning_frame, f"marker {ident}")
            stamp = stamp_to_seconds(marker.header.stamp)
            lifetime = duration_to_seconds(marker.lifetime)
            if not math.isfinite(lifetime) or lifetime < 0:
                raise MessageError(f"marker {ident} has a bad lifetime")
            stamp = stamp if stamp > 0 else now
            observations.append((_marker_obstacle(marker, ident, stamp), lifetime))
        except MessageError as exc:
            rejected.append(str(exc))
    return observations, deleted, delete_all, rejected


#: The marker types that describe an obstacle.
MARKER_SHAPES = (Marker.CYLINDER, Marker.SPHERE, Marker.CUBE, Marker.LINE_STRIP)


def _marker_obstacle(marker: Marker, ident: str, stamp: float) -> ObstacleObservation:
    """One obstacle observation from a marker of one of :data:`MARKER_SHAPES`."""
    p = marker.pose.position
    _finite(f"marker {ident}", p.x, p.y, marker.scale.x)
    if marker.type in (Marker.CYLINDER, Marker.SPHERE):
        radius = 0.5 * float(marker.scale.x)
        if radius <= 0.0:
            raise MessageError(f"marker {ident} has radius {radius} <= 0")
        return ObstacleObservation(ident, float(p.x), float(p.y), radius, stamp)
    yaw = yaw_from_quaternion(marker.pose.orientation)
    if marker.type == Marker.CUBE:
        _finite(f"marker {ident}", marker.scale.y)
        if marker.scale.x <= 0.0 or marker.scale.y <= 0.0:
            raise MessageError(f"marker {ident} has a non-positive size")
        shape = PolygonObstacle.rectangle(
            float(p.x), float(p.y), float(marker.scale.x), float(marker.scale.y), yaw, ident
        )
    else:
        if len(marker.points) > MAX_OUTLINE_POINTS:
            raise MessageError(f"marker {ident} has more than {MAX_OUTLINE_POINTS} points")
        c, s = math.cos(yaw), math.sin(yaw)
        local = [(float(q.x), float(q.y)) for q in marker.points]
        _finite(f"marker {ident}", *(v for q in local for v in q))
        points = [(p.x + c * x - s * y, p.y + s * x + c * y) for x, y in local]
        try:
            shape = PolygonObstacle(tuple(points), ident)
        except ValueError as exc:
            raise MessageError(f"marker {ident}: {exc}") from None
    circle = shape.bounding_circle()
    return ObstacleObservation(ident, circle.x, circle.y, circle.radius, stamp, shape)


def path_message(samples: Optional[np.ndarray], frame: str, offset_d: float, stamp: Time) -> Path:
    """
    Build a nav_msgs/Path of base_link poses from plan rows ``(t, x, y, yaw, ...)``.

    Each pose is stamped with its time along the trajectory. ``None`` gives an empty path (plan
    cleared).
    """
    path = Path()
    path.header.frame_id = frame
    path.header.stamp = stamp
    if samples is None:
        return path
    for row in samples:
        pose = PoseStamped()
        pose.header.frame_id = frame
        pose.header.stamp = seconds_to_stamp(row[0])
        ax, ay = reference_to_axle(float(row[1]), float(row[2]), float(row[3]), offset_d)
        pose.pose.position.x, pose.pose.position.y = ax, ay
        pose.pose.orientation = quaternion_from_yaw(float(row[3]))
        path.poses.append(pose)
    return path


def twist_message(v: float, omega: float, stamped: bool, frame: str, stamp: Time):
    """
    Build a ``Twist`` or ``TwistStamped`` with ``linear.x = v``, ``angular.z = omega``.

    Non-finite values become 0.
    """
    v = float(v) if math.isfinite(v) else 0.0
    omega = float(omega) if math.isfinite(omega) else 0.0
    twist = Twist()
    twist.linear.x = v
    twist.angular.z = omega
    if not stamped:
        return twist
    msg = TwistStamped()
    msg.header.frame_id = frame
    msg.header.stamp = stamp
    msg.twist = twist
    return msg


def obstacle_markers(
    obstacles: Sequence[Obstacle], frame: str, stamp: Time, horizon: float, steps: int = 5
) -> MarkerArray:
    """
    Tracked obstacles now (solid) and predicted over ``horizon`` (fading), plus velocity arrows.

    Circles are CYLINDERs; other shapes are their closed outline as a LINE_STRIP. Starts with
    a DELETEALL in the node's namespace so vanished tracks disappear in RViz.
    """
    out = MarkerArray()
    clear = Marker()
    clear.action = Marker.DELETEALL
    clear.header.frame_id = frame
    out.markers.append(clear)
    for i, ob in enumerate(obstacles):
        if not isinstance(ob, CircleObstacle):
            out.markers.append(outline_marker(ob, "predicted", i * (steps + 2), frame, stamp))
            continue
        for k in range(steps + 1 if ob.moving else 1):  # a static obstacle needs one
            t = horizon * k / steps
            centre = ob.position(t)[0]
            m = Marker()
            m.header.frame_id = frame
            m.header.stamp = stamp
            m.ns = "predicted"
            m.id = i * (steps + 2) + k
            m.type = Marker.CYLINDER
            m.action = Marker.ADD
            m.pose.position.x, m.pose.position.y = float(centre[0]), float(centre[1])
            m.pose.orientation.w = 1.0
            d = 2.0 * float(ob.radius_at(t)[0])
            m.scale.x = m.scale.y = d
            m.scale.z = 0.1
            m.color.r, m.color.g, m.color.b = (1.0, 0.3, 0.1) if ob.moving else (0.4, 0.4, 0.4)
            m.color.a = 0.8 if k == 0 else 0.5 * (1.0 - k / (steps + 1))
            out.markers.append(m)
        if ob.moving:
            arrow = Marker()
            arrow.header.frame_id = frame
            arrow.header.stamp = stamp
            arrow.ns = "velocity"
            arrow.id = i
            arrow.type = Marker.ARROW
            arrow.action = Marker.ADD
            arrow.pose.position.x, arrow.pose.position.y = float(ob.x), float(ob.y)
            arrow.pose.orientation = quaternion_from_yaw(math.atan2(ob.vy, ob.vx))
            arrow.scale.x = max(math.hypot(ob.vx, ob.vy), 0.05)
            arrow.scale.y = arrow.scale.z = 0.1
            arrow.color.r, arrow.color.a = 1.0, 1.0
            out.markers.append(arrow)
    return out


def outline_marker(ob: Obstacle, ns: str, ident: int, frame: str, stamp: Time,
                   lifetime: float = 0.0) -> Marker:
    """Return a LINE_STRIP marker of an obstacle's closed outline (polygons are sent so)."""
    m = Marker()
    m.header.frame_id = frame
    m.header.stamp = stamp
    m.ns = ns
    m.id = ident
    m.type = Marker.LINE_STRIP
    m.action = Marker.ADD
    m.pose.orientation.w = 1.0
    m.scale.x = 0.05
    m.color.r = m.color.g = m.color.b = 0.4
    m.color.a = 1.0
    m.points = [Point(x=float(x), y=float(y), z=0.0) for x, y in ob.outline()]
    sec = int(lifetime)
    m.lifetime = Duration(sec=sec, nanosec=int((lifetime - sec) * 1e9))
    return m


def diagnostics_message(
    name: str,
    level: bytes,
    message: str,
    values: Iterable[Tuple[str, object]],
    stamp: Time,
    hardware_id: str = "",
) -> DiagnosticArray:
    """
    Build a DiagnosticArray with one status.

    ``level`` is ``DiagnosticStatus.OK``/``WARN``/``ERROR``.
    """
    status = DiagnosticStatus()
    status.level = level
    status.name = name
    status.message = message
    status.hardware_id = hardware_id
    status.values = [KeyValue(key=str(k), value=_fmt(v)) for k, v in values]
    array = DiagnosticArray()
    array.header.stamp = stamp
    array.status.append(status)
    return array


def _fmt(value: object) -> str:
    """Diagnostics values are strings."""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.4g}"
    return str(value)


def obstacle_marker(
    ident_ns: str,
    ident: int,
    x: float,
    y: float,
    radius: float,
    frame: str,
    stamp: Time,
    lifetime: float = 0.0,
) -> Marker:
    """One CYLINDER marker describing a circular obstacle (what the simulator publishes)."""
    m = Marker()
    m.header.frame_id = frame
    m.header.stamp = stamp
    m.ns = ident_ns
    m.id = ident
    m.type = Marker.CYLINDER
    m.action = Marker.ADD
    m.pose.position.x, m.pose.position.y = float(x), float(y)
    m.pose.orientation.w = 1.0
    m.scale.x = m.scale.y = 2.0 * float(radius)
    m.scale.z = 1.0
    m.color.r = m.color.g = m.color.b = 0.5
    m.color.a = 1.0
    sec = int(lifetime)
    m.lifetime = Duration(sec=sec, nanosec=int((lifetime - sec) * 1e9))
    return m


def odometry_message(
    x: np.ndarray, offset_d: float, frame: str, child: str, stamp: Time
) -> Odometry:
    """Odometry of base_link from a reference-point state ``(x, y, yaw, v, omega)``."""
    msg = Odometry()
    msg.header.frame_id = frame
    msg.header.stamp = stamp
    msg.child_frame_id = child
    ax, ay = reference_to_axle(float(x[X]), float(x[Y]), float(x[YAW]), offset_d)
    msg.pose.pose.position.x, msg.pose.pose.position.y = ax, ay
    msg.pose.pose.orientation = quaternion_from_yaw(float(x[YAW]))
    msg.twist.twist.linear.x = float(x[V])
    msg.twist.twist.angular.z = float(x[OMEGA])
    return msg


def laser_scan_from_message(msg: Any) -> LaserScan:
    """
    Return the ROS-free form of a ``sensor_msgs/LaserScan`` (nothing checked yet).

    The checks (angles, length, limits) are :func:`~ugv_ps_planner.perception.scan.check_scan`'s.
    """
    ranges = np.asarray(msg.ranges, dtype=float)
    return LaserScan(
        stamp=stamp_to_seconds(msg.header.stamp),
        angle_min=float(msg.angle_min),
        angle_increment=float(msg.angle_increment),
        range_min=float(msg.range_min),
        range_max=float(msg.range_max),
        ranges=ranges,
        frame_id=str(msg.header.frame_id),
        angle_max=float(msg.angle_max),
    )


def grid_header(msg: Any) -> Tuple[float, int, int]:
    """Return an OccupancyGrid's resolution, width and height (before its data is touched)."""
    info = msg.info
    return float(info.resolution), int(info.width), int(info.height)


def occupancy_grid_from_message(msg: Any) -> OccupancyGrid:
    """Return the ROS-free form of a decoded ``nav_msgs/OccupancyGrid`` (checked later)."""
    info = msg.info
    o = info.origin
    yaw = yaw_from_quaternion(o.orientation) if _nonzero(o.orientation) else 0.0
    return OccupancyGrid(
        resolution=float(info.resolution),
        width=int(info.width),
        height=int(info.height),
        origin=(float(o.position.x), float(o.position.y), yaw),
        data=np.asarray(msg.data, dtype=np.int8),
        stamp=stamp_to_seconds(msg.header.stamp),
        frame_id=str(msg.header.frame_id),
    )


def _nonzero(q: Any) -> bool:
    """Whether a quaternion is not all zeros (a default-constructed orientation)."""
    return any(abs(float(getattr(q, k))) > 0.0 for k in ("x", "y", "z", "w"))


def laser_scan_message(scan: LaserScan, stamp: Time) -> Any:
    """Return a ``sensor_msgs/LaserScan`` of a (simulated) scan."""
    from sensor_msgs.msg import LaserScan as LaserScanMsg

    msg = LaserScanMsg()
    msg.header.stamp = stamp
    msg.header.frame_id = scan.frame_id
    msg.angle_min = float(scan.angle_min)
    msg.angle_increment = float(scan.angle_increment)
    msg.angle_max = float(scan.angle_min + scan.angle_increment * (len(scan.ranges) - 1))
    msg.range_min = float(scan.range_min)
    msg.range_max = float(scan.range_max)
    msg.ranges = np.asarray(scan.ranges, dtype=np.float32).tolist()
    return msg


def occupancy_grid_message(grid: OccupancyGrid, frame: str, stamp: Time) -> Any:
    """Return a ``nav_msgs/OccupancyGrid`` of a map."""
    from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg

    msg = OccupancyGridMsg()
    msg.header.stamp = stamp
    msg.header.frame_id = frame
    msg.info.map_load_time = stamp
    msg.info.resolution = float(grid.resolution)
    msg.info.width = int(grid.width)
    msg.info.height = int(grid.height)
    msg.info.origin.position.x = float(grid.origin[0])
    msg.info.origin.position.y = float(grid.origin[1])
    msg.info.origin.orientation = quaternion_from_yaw(float(grid.origin[2]))
    msg.data = np.asarray(grid.data, dtype=np.int8).tolist()
    return msg
