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
Run recording as a ROS 2 bag: one MCAP file with the ``ros2`` profile.

The file is what rosbag2's MCAP storage writes and what Foxglove and ``ros2 bag`` open:
CDR-encoded messages on channels with ``ros2msg`` schemas (the message definition with its
dependencies, concatenated as rosbag2 does). Nothing here serializes by hand:

* the container is written by the ``mcap`` library (Foxglove's reference implementation);
* the schemas come from the ``rosbags`` type store for ROS 2 Jazzy (``generate_msgdef``);
* the message bytes are CDR from rclpy (the demo records raw DDS samples) or from the
  ``rosbags`` serializer (the ROS-free simulator builds ``rosbags`` messages).

:func:`read_bag` is the reader of the round trip: topics, types, counts, and every message
decoded by ``rosbags``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

from mcap.reader import make_reader
from mcap.writer import Writer
import numpy as np
from rosbags.typesys import get_typestore, Stores
from rosbags.typesys.base import Nodetype

#: Message types are looked up in this ROS 2 distribution's type store.
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def full_type(msgtype: str) -> str:
    """Return ``pkg/msg/Name`` for ``pkg/msg/Name`` or ``pkg/Name``."""
    parts = msgtype.split("/")
    return msgtype if len(parts) == 3 else f"{parts[0]}/msg/{parts[-1]}"


def serialize(message: Any, msgtype: str) -> bytes:
    """Return the CDR bytes of a ``rosbags`` message of ``msgtype``."""
    return bytes(TYPESTORE.serialize_cdr(message, full_type(msgtype)))


@dataclass
class BagWriter:
    """
    An MCAP bag being written (see the module docstring); use as a context manager.

    Parameters
    ----------
    path : str or Path
        The ``.mcap`` file to write (its folder is created).

    Attributes
    ----------
    counts : dict
        Messages written per topic.

    """

    path: Path
    counts: Dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.path = Path(self.path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._stream = open(self.path, "wb")
        self._writer = Writer(self._stream)
        self._writer.start(profile="ros2", library="ugv_ps_planner")
        self._schemas: Dict[str, int] = {}
        self._channels: Dict[str, Tuple[int, str]] = {}
        self._closed = False

    def _schema(self, msgtype: str) -> int:
        name = full_type(msgtype)
        if name not in self._schemas:
            text, _ = TYPESTORE.generate_msgdef(name, ros_version=2)
            self._schemas[name] = self._writer.register_schema(
                name=name, encoding="ros2msg", data=text.encode()
            )
        return self._schemas[name]

    def write(
        self, topic: str, msgtype: str, data: bytes, log_time_ns: int,
        publish_time_ns: Optional[int] = None,
    ) -> None:
        """
        Write one CDR message on ``topic`` (registered on first use with ``msgtype``).

        Raises
        ------
        ValueError
            When ``topic`` was registered with another type, or the bag is closed.

        """
        if self._closed:
            raise ValueError(f"bag {self.path} is closed")
        name = full_type(msgtype)
        if topic not in self._channels:
            cid = self._writer.register_channel(
                topic=topic, message_encoding="cdr", schema_id=self._schema(name)
            )
            self._channels[topic] = (cid, name)
        cid, known = self._channels[topic]
        if known != name:
            raise ValueError(f"topic {topic}: registered as {known}, got {name}")
        stamp = max(int(log_time_ns), 0)
        self._writer.add_message(
            channel_id=cid, log_time=stamp, data=bytes(data),
            publish_time=stamp if publish_time_ns is None else max(int(publish_time_ns), 0),
            sequence=self.counts.get(topic, 0),
        )
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def close(self) -> None:
        """Finish the file (summary and index); further writes are refused."""
        if self._closed:
            return
        self._closed = True
        self._writer.finish()
        self._stream.close()

    def __enter__(self) -> "BagWriter":
        """Enter the context."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the bag."""
        self.close()


@dataclass
class BagContents:
    """What :func:`read_bag` found: profile, topics with types, and the decoded messages."""

    profile: str
    types: Dict[str, str]
    messages: Dict[str, List[Tuple[int, Any]]]

    def counts(self) -> Dict[str, int]:
        """Return the number of messages per topic."""
        return {topic: len(items) for topic, items in self.messages.items()}


def read_bag(path: str | Path) -> BagContents:
    """Read an MCAP bag: every message decoded with the ``rosbags`` type store, by topic."""
    messages: Dict[str, List[Tuple[int, Any]]] = {}
    types: Dict[str, str] = {}
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        profile = reader.get_header().profile
        for schema, channel, message in reader.iter_messages():
            types[channel.topic] = schema.name
            decoded = TYPESTORE.deserialize_cdr(message.data, schema.name)
            messages.setdefault(channel.topic, []).append((message.log_time, decoded))
    return BagContents(profile, types, messages)


# ---------------------------------------------------------------------- messages (ROS-free)
_NUMPY = {"float32": np.float32, "float64": np.float64, "int8": np.int8, "uint8": np.uint8,
          "int16": np.int16, "uint16": np.uint16, "int32": np.int32, "uint32": np.uint32,
          "int64": np.int64, "uint64": np.uint64, "byte": np.uint8, "char": np.uint8,
          "bool": np.bool_}


def _default(node: Tuple[Any, Any]) -> Any:
    """Return the zero value of one field definition of the type store."""
    kind, spec = node
    if kind == Nodetype.NAME:
        return message(spec)
    if kind == Nodetype.BASE:
        name = spec[0]
        return "" if name in ("string", "wstring") else (False if name == "bool" else (
            0.0 if name.startswith("float") else 0))
    inner, length = spec
    if inner[0] == Nodetype.BASE and inner[1][0] in _NUMPY:
        return np.zeros(length if kind == Nodetype.ARRAY else 0, dtype=_NUMPY[inner[1][0]])
    return [_default(inner) for _ in range(length)] if kind == Nodetype.ARRAY else []


def message(msgtype: str, **values: Any) -> Any:
    """
    Return a ``rosbags`` message of ``msgtype``: ``values`` given, every other field zero.

    Raises
    ------
    TypeError
        For a field the type does not have.

    """
    name = full_type(msgtype)
    _, fields = TYPESTORE.fielddefs[name]
    known = {f for f, _ in fields}
    unknown = set(values) - known
    if unknown:
        raise TypeError(f"{name} has no field {sorted(unknown)}")
    args = {f: values[f] if f in values else _default(node) for f, node in fields}
    return TYPESTORE.types[name](**args)


def stamp_of(t: float) -> Any:
    """Return a ``builtin_interfaces/Time`` of ``t`` seconds (clamped at zero)."""
    ns = max(int(round(t * 1e9)), 0)
    return message("builtin_interfaces/msg/Time", sec=ns // 1_000_000_000,
                   nanosec=ns % 1_000_000_000)


def header(t: float, frame: str) -> Any:
    """Return a ``std_msgs/Header``."""
    return message("std_msgs/msg/Header", stamp=stamp_of(t), frame_id=frame)


def pose(x: float, y: float, yaw: float) -> Any:
    """Return a planar ``geometry_msgs/Pose``."""
    return message(
        "geometry_msgs/msg/Pose",
        position=message("geometry_msgs/msg/Point", x=float(x), y=float(y), z=0.0),
        orientation=message("geometry_msgs/msg/Quaternion", x=0.0, y=0.0,
                            z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0)),
    )


def twist(v: float, w: float) -> Any:
    """Return a ``geometry_msgs/Twist`` of forward speed ``v`` and yaw rate ``w``."""
    return message(
        "geometry_msgs/msg/Twist",
        linear=message("geometry_msgs/msg/Vector3", x=float(v), y=0.0, z=0.0),
        angular=message("geometry_msgs/msg/Vector3", x=0.0, y=0.0, z=float(w)),
    )


def odometry(t: float, state: Sequence[float], frame: str, child: str) -> Any:
    """Return ``nav_msgs/Odometry`` of a reference-point state ``(x, y, yaw, v, omega)``."""
    x, y, yaw, v, w = (float(s) for s in state[:5])
    return message(
        "nav_msgs/msg/Odometry", header=header(t, frame), child_frame_id=child,
        pose=message("geometry_msgs/msg/PoseWithCovariance", pose=pose(x, y, yaw)),
        twist=message("geometry_msgs/msg/TwistWithCovariance", twist=twist(v, w)),
    )


def circle_markers(
    t: float, frame: str, circles: Sequence[Tuple[str, float, float, float]], ns: str,
    rgba: Tuple[float, float, float, float],
) -> Any:
    """Return a ``MarkerArray`` of CYLINDER markers ``(ident, x, y, radius)`` (DELETEALL first)."""
    markers = [message("visualization_msgs/msg/Marker", header=header(t, frame), ns=ns,
                       action=3)]
    color = message("std_msgs/msg/ColorRGBA", r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])
    for k, (_, x, y, r) in enumerate(circles):
        markers.append(message(
            "visualization_msgs/msg/Marker", header=header(t, frame), ns=ns, id=k, type=3,
            action=0, pose=pose(x, y, 0.0), color=color,
            scale=message("geometry_msgs/msg/Vector3", x=2.0 * r, y=2.0 * r, z=0.5),
        ))
    return message("visualization_msgs/msg/MarkerArray", markers=markers)


def path_message(t: float, frame: str, samples: Optional[np.ndarray]) -> Any:
    """Return a ``nav_msgs/Path`` of plan samples ``(t, x, y, yaw, ...)`` (empty for None)."""
    poses = []
    for row in ([] if samples is None else samples):
        poses.append(message("geometry_msgs/msg/PoseStamped", header=header(row[0], frame),
                             pose=pose(row[1], row[2], row[3])))
    return message("nav_msgs/msg/Path", header=header(t, frame), poses=poses)


def diagnostics(t: float, name: str, level: int, text: str, values: Dict[str, Any]) -> Any:
    """Return a ``diagnostic_msgs/DiagnosticArray`` with one status."""
    pairs = [message("diagnostic_msgs/msg/KeyValue", key=str(k), value=str(v))
             for k, v in values.items()]
    status = message("diagnostic_msgs/msg/DiagnosticStatus", level=int(level), name=name,
                     message=text, hardware_id="ugv_ps_sim", values=pairs)
    return message("diagnostic_msgs/msg/DiagnosticArray", header=header(t, ""),
                   status=[status])


def scan_message(t: float, frame: str, scan: Any) -> Any:
    """Return a ``sensor_msgs/LaserScan`` of a :class:`~..perception.scan.LaserScan`."""
    ranges = np.asarray(scan.ranges, dtype=np.float32)
    last = scan.angle_min + scan.angle_increment * max(len(ranges) - 1, 0)
    return message(
        "sensor_msgs/msg/LaserScan", header=header(t, frame), angle_min=float(scan.angle_min),
        angle_max=float(last), angle_increment=float(scan.angle_increment),
        range_min=float(scan.range_min), range_max=float(scan.range_max), ranges=ranges,
    )


def grid_message(t: float, frame: str, grid: Any) -> Any:
    """Return a ``nav_msgs/OccupancyGrid`` of a :class:`~..perception.occupancy.OccupancyGrid`."""
    info = message("nav_msgs/msg/MapMetaData", map_load_time=stamp_of(t),
                   resolution=float(grid.resolution), width=int(grid.width),
                   height=int(grid.height), origin=pose(*grid.origin))
    return message("nav_msgs/msg/OccupancyGrid", header=header(t, frame), info=info,
                   data=np.asarray(grid.data, dtype=np.int8).ravel())


class RunBag:
    """
    The ROS-free simulator's run as a bag: the topics the node would see and publish.

    :func:`~.simulate.simulate` calls :meth:`latch_map`, :meth:`goal`, :meth:`sensed` and
    :meth:`control`; the
    log time is simulated time. ``/odom`` is the noisy estimate the planner was given,
    ``/ground_truth/odom`` the true state; ``/plan`` and the predictions are recorded at
    ``display_rate``, ``/diagnostics`` once per second.
    """

    def __init__(self, path: str | Path, frame: str = "odom", display_rate: float = 5.0):
        self.bag = BagWriter(Path(path))
        self.frame = frame
        self._display = 1.0 / display_rate
        self._last_display = -math.inf
        self._last_diag = -math.inf

    def _put(self, topic: str, msgtype: str, msg: Any, t: float) -> None:
        self.bag.write(topic, msgtype, serialize(msg, msgtype), int(round(t * 1e9)))

    def latch_map(self, t: float, grid: Any) -> None:
        """Record the scenario's map (latched at the start, as map_server publishes it)."""
        self._put("/map", "nav_msgs/msg/OccupancyGrid", grid_message(t, self.frame, grid), t)

    def goal(self, t: float, goal: Any) -> None:
        """Record the goal at the start and at every change."""
        msg = message("geometry_msgs/msg/PoseStamped", header=header(t, self.frame),
                      pose=pose(goal.x, goal.y, goal.yaw))
        self._put("/goal_pose", "geometry_msgs/msg/PoseStamped", msg, t)

    def sensed(self, t: float, observations: Sequence[Any], scan: Any = None) -> None:
        """
        Record one sensing step: the scan (if any) and the planner's circles as markers.

        Under scan perception the circles are the movers the world model made of the scans.
        """
        if scan is not None:
            self._put("/scan", "sensor_msgs/msg/LaserScan", scan_message(t, "laser", scan), t)
        circles = [(o.ident, o.x, o.y, o.radius) for o in observations if o.shape is None]
        self._put("/obstacles", "visualization_msgs/msg/MarkerArray",
                  circle_markers(t, self.frame, circles, "obstacles", (0.8, 0.2, 0.2, 0.8)), t)

    def control(
        self, t: float, estimate: Sequence[float], truth: Sequence[float],
        cmd: Tuple[float, float], planner: Any,
    ) -> None:
        """Record one control step: clock, odometry, command; plan and predictions at 5 Hz."""
        self._put("/clock", "rosgraph_msgs/msg/Clock",
                  message("rosgraph_msgs/msg/Clock", clock=stamp_of(t)), t)
        self._put("/odom", "nav_msgs/msg/Odometry",
                  odometry(t, estimate, self.frame, "base_link"), t)
        self._put("/ground_truth/odom", "nav_msgs/msg/Odometry",
                  odometry(t, truth, self.frame, "base_link"), t)
        self._put("/cmd_vel", "geometry_msgs/msg/Twist", twist(*cmd), t)
        if t - self._last_display >= self._display - 1e-9:
            self._last_display = t
            self._put("/plan", "nav_msgs/msg/Path",
                      path_message(t, self.frame, planner.plan_samples(t, 40)), t)
            snap = getattr(planner, "snapshot", None)
            predicted = [] if snap is None else [
                (getattr(o, "ident", ""), c.x, c.y, c.radius)
                for o in snap.obstacles for c in [o.bounding_circle()]
            ]
            self._put("/ugv_ps_planner/predicted_obstacles", "visualization_msgs/msg/MarkerArray",
                      circle_markers(t, self.frame, predicted, "predicted", (1.0, 0.6, 0.0, 0.5)),
                      t)
        if t - self._last_diag >= 1.0 - 1e-9:
            self._last_diag = t
            metrics = planner.stats.metrics()
            values = {k: v for k, v in metrics.items() if isinstance(v, (int, float, str))}
            self._put("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray",
                      diagnostics(t, "ugv_ps_planner: planner", 0, "simulated run", values), t)

    def close(self) -> None:
        """Finish the file."""
        self.bag.close()
