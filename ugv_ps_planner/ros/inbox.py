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
The node's obstacle inbox: raw MarkerArrays in, bounded batches of observations out.

The executor hands each ``obstacles`` message over *serialized*, and the subscription callback
does almost nothing with it: it reads the marker count from the CDR length prefix, refuses an
array with more than ``max_array_markers`` (counted; the node then stops for ``blind_time``
seconds, since it cannot know what the array held), and queues the rest as bytes. The planning
thread decodes them when it drains the inbox, with rosbags' pure-Python CDR decoder: rclpy's
own decoder holds the GIL for about 48 us per marker (a quarter of a second for 5,000 markers),
which would stall every other callback; the pure-Python one yields the GIL every few hundred
microseconds, so the ``cmd_vel`` timer keeps its period while a large array is decoded. Of an
array's circles only the ``max_markers`` nearest to the vehicle are kept. Everything refused or
cut is counted.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
import math
import struct
import threading
from typing import Any, Callable, Deque, Dict, List, Optional, Tuple

from . import conversions as conv
from ..core.datatypes import ObstacleObservation

#: Report a drop: ``(kind, text, count)``; the node counts it and warns, throttled.
DropFn = Callable[[str, str, int], None]
#: Serialized arrays waiting for the planning thread; older ones are dropped (counted).
MAX_QUEUED_ARRAYS = 8
#: The message type of the ``obstacles`` topic.
MARKER_ARRAY = "visualization_msgs/msg/MarkerArray"
#: An empty MarkerArray, little-endian CDR.
EMPTY_ARRAY = bytes([0, 1, 0, 0, 0, 0, 0, 0])


@dataclass
class InboxBatch:
    """What arrived since the last drain: observations, deletions, expiries."""

    observations: List[ObstacleObservation] = field(default_factory=list)
    deleted: List[str] = field(default_factory=list)
    delete_all: bool = False
    expired: List[str] = field(default_factory=list)


def cdr_sequence_length(data: bytes) -> Optional[int]:
    """
    Return the length of the sequence that starts a CDR-encoded message, or None.

    A MarkerArray is one sequence of markers, so this is its marker count, read without
    decoding anything: a 4-byte encapsulation header (representation id ``00 00`` big or
    ``00 01`` little endian, two option bytes) and then the ``uint32`` length.
    """
    if len(data) < 8 or data[0] != 0:
        return None
    if data[1] == 1:
        return int(struct.unpack_from("<I", data, 4)[0])
    if data[1] == 0:
        return int(struct.unpack_from(">I", data, 4)[0])
    return None


_TYPESTORE: Any = None


#: rosbags name of the map message type.
OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"


def decode_message(data: bytes, type_name: str) -> Any:
    """Decode a serialized message with rosbags (pure Python: it yields the GIL)."""
    global _TYPESTORE
    if _TYPESTORE is None:
        from rosbags.typesys import get_typestore, Stores

        _TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
    return _TYPESTORE.deserialize_cdr(data, type_name)


def decode_marker_array(data: bytes) -> Any:
    """Decode a serialized MarkerArray (see :func:`decode_message`)."""
    return decode_message(data, MARKER_ARRAY)


class ObstacleInbox:
    """
    Bounded buffer between the ``obstacles`` subscription and the planning thread.

    Parameters
    ----------
    drop : callable
        ``drop(kind, text)`` counts a refused input and warns (throttled).
    max_markers : int
        Circles kept per array (the nearest to the vehicle).
    max_array_markers : int
        Arrays announcing more markers are refused undecoded.
    blind_time : float
        How long a refused array leaves the node blind, s.
    max_pending : int
        Most observations waiting for the planning thread.

    """

    def __init__(
        self,
        drop: DropFn,
        max_markers: int,
        max_array_markers: int,
        blind_time: float,
        max_pending: int = 4096,
    ) -> None:
        self._drop = drop
        self.max_markers = max_markers
        self.max_array_markers = max_array_markers
        self.blind_time = blind_time
        self.max_pending = max_pending
        self._lock = threading.Lock()
        self._queue: Deque[Tuple[bytes, str, float]] = deque()
        self._expiry: Dict[str, float] = {}
        self._blind_until = -math.inf
        self.refused_arrays = 0
        decode_marker_array(EMPTY_ARRAY)  # the decoder generates its code on first use

    def blind(self, now: float) -> bool:
        """Whether a refused array left the node without a trustworthy obstacle picture."""
        return now < self._blind_until

    def offer(self, data: bytes, frame: str, now: float) -> None:
        """
        Take one serialized MarkerArray (``frame``: the planning frame) in the executor thread.

        Only the marker count is read here; decoding waits for :meth:`drain`.
        """
        count = cdr_sequence_length(data)
        if count is None:
            self._drop("obstacles_undecodable", "dropped an obstacles message: not CDR", 1)
            return
        if count > self.max_array_markers:
            self.refused_arrays += 1
            with self._lock:
                self._blind_until = max(self._blind_until, now + self.blind_time)
            self._drop(
                "obstacles_oversize",
                f"refused an obstacles array of {count} markers (max_array_markers "
                f"{self.max_array_markers}) before decoding it: the vehicle stops for "
                f"{self.blind_time:g} s, since it cannot see what the array holds",
                1,
            )
            return
        with self._lock:
            self._queue.append((data, frame, now))
            late = len(self._queue) > MAX_QUEUED_ARRAYS
            if late:
                self._queue.popleft()
        if late:
            self._drop(
                "obstacles_backlog",
                "dropped an old obstacles array: the planning thread is not keeping up",
                1,
            )

    def drain(self, now: float, origin: Optional[Tuple[float, float]]) -> InboxBatch:
        """
        Decode what arrived (planning thread) and hand it over; expire markers past lifetime.

        ``origin`` (the vehicle position) decides which circles are the nearest.
        """
        with self._lock:
            queued = list(self._queue)
            self._queue.clear()
        batch = InboxBatch()
        for data, frame, arrival in queued:
            self._decode(data, frame, arrival, origin, batch)
        expired = [k for k, t in self._expiry.items() if t < now]
        for key in expired:
            del self._expiry[key]
        batch.expired = expired
        excess = len(batch.observations) - self.max_pending
        if excess > 0:
            del batch.observations[:excess]
            self._drop("obstacles_backlog", f"dropped {excess} old obstacle observations", excess)
        return batch

    def _decode(
        self,
        data: bytes,
        frame: str,
        arrival: float,
        origin: Optional[Tuple[float, float]],
        batch: InboxBatch,
    ) -> None:
        """Decode one array into ``batch`` (a bad array or marker is dropped and counted)."""
        try:
            msg = decode_marker_array(data)
        except Exception as exc:  # noqa: BLE001 - the decoder raises several types on bad CDR
            self._drop("obstacles_undecodable", f"dropped an obstacles message: {exc}", 1)
            return
        observations, deleted, delete_all, rejected = conv.markers_to_observations(
            msg, frame, arrival
        )
        for reason in rejected:
            self._drop("bad_marker", f"dropped obstacle marker: {reason}", 1)
        if delete_all:
            batch.observations.clear()
            batch.deleted.clear()
            self._expiry.clear()
            batch.delete_all = True
        batch.deleted.extend(deleted)
        for ident in deleted:
            self._expiry.pop(ident, None)
        for ob, lifetime in self._nearest(observations, origin):
            batch.observations.append(ob)
            if lifetime > 0:
                self._expiry[ob.ident] = arrival + lifetime
            else:
                self._expiry.pop(ob.ident, None)

    def _nearest(
        self,
        observations: List[Tuple[ObstacleObservation, float]],
        origin: Optional[Tuple[float, float]],
    ) -> List[Tuple[ObstacleObservation, float]]:
        """Keep the ``max_markers`` circles nearest to ``origin`` (surface distance)."""
        excess = len(observations) - self.max_markers
        if excess <= 0:
            return observations
        ox, oy = origin if origin is not None else (0.0, 0.0)
        observations = sorted(
            observations, key=lambda item: math.hypot(item[0].x - ox, item[0].y - oy)
            - item[0].radius
        )
        self._drop(
            "markers_capped",
            f"kept the {self.max_markers} nearest of {len(observations)} obstacle markers "
            f"(max_markers), dropped {excess}",
            excess,
        )
        return observations[: self.max_markers]
