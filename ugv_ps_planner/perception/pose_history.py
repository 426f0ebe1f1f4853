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
A short history of odometry poses, interpolated at a sensor's stamp.

A scan is taken at its own stamp, not at the latest odometry; the vehicle may have moved
several centimetres and turned in between. :class:`PoseHistory` keeps the last poses (bounded)
and returns the pose at any time inside them (linear in position, shortest way in yaw), a
short constant-velocity extrapolation past the newest, and None outside that (too old, or too
far in the future: the scan is then dropped by the caller and counted).
"""

from __future__ import annotations

from collections import deque
import math
from typing import Deque, Optional, Tuple

from ..core.angles import wrap_angle
from ..core.datatypes import StateEstimate

Pose = Tuple[float, float, float]


class PoseHistory:
    """
    Bounded odometry history.

    Parameters
    ----------
    span : float
        Seconds of history kept.
    extrapolation : float
        Longest extrapolation past the newest pose, s.
    capacity : int
        Most poses kept whatever their rate.

    """

    def __init__(self, span: float = 2.0, extrapolation: float = 0.1, capacity: int = 400):
        self.span = span
        self.extrapolation = extrapolation
        self.poses: Deque[StateEstimate] = deque(maxlen=capacity)

    def add(self, state: StateEstimate) -> None:
        """Append an estimate (ignored unless newer than the newest)."""
        if self.poses and state.t <= self.poses[-1].t:
            return
        self.poses.append(state)
        while self.poses and self.poses[-1].t - self.poses[0].t > self.span:
            self.poses.popleft()

    def clear(self) -> None:
        """Forget every pose."""
        self.poses.clear()

    def at(self, t: float) -> Optional[Pose]:
        """Return the pose at ``t``, or None when ``t`` is outside the history."""
        if not self.poses or not math.isfinite(t):
            return None
        newest = self.poses[-1]
        if t >= newest.t:
            dt = t - newest.t
            if dt > self.extrapolation:
                return None
            yaw = newest.yaw + newest.omega * dt
            return (newest.x + newest.v * math.cos(yaw) * dt,
                    newest.y + newest.v * math.sin(yaw) * dt, float(wrap_angle(yaw)))
        if t < self.poses[0].t:
            return None
        for older, newer in zip(reversed(list(self.poses)[:-1]), reversed(self.poses)):
            if older.t <= t <= newer.t:
                w = (t - older.t) / max(newer.t - older.t, 1e-9)
                dyaw = float(wrap_angle(newer.yaw - older.yaw))
                return (older.x + w * (newer.x - older.x), older.y + w * (newer.y - older.y),
                        float(wrap_angle(older.yaw + w * dyaw)))
        return None


def mounted(base: Pose, mount: Pose) -> Pose:
    """Return the world pose of a sensor at ``mount`` (x, y, yaw on the base) on ``base``."""
    c, s = math.cos(base[2]), math.sin(base[2])
    mx, my, myaw = mount
    return (base[0] + c * mx - s * my, base[1] + s * mx + c * my,
            float(wrap_angle(base[2] + myaw)))
