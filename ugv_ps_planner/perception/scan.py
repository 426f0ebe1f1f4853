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
Laser scans: the ROS-free form of ``sensor_msgs/LaserScan``, its checks, and beams to points.

:class:`LaserScan` holds what the planner needs of a scan. :func:`check_scan` refuses a scan
that cannot be placed in the world (bad angles, a ranges length inconsistent with them, bad
limits) with the reason, and :func:`bounded` thins a scan with more than ``MAX_BEAMS`` beams by
an integer stride (the beams kept are evenly spread; the count is the caller's to report).
:func:`beam_points` applies REP 117: ``+inf`` is no return (a free ray to ``range_max``), NaN
is an invalid beam, and finite ranges outside ``[range_min, range_max]`` are ignored.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional, Tuple

import numpy as np

from ..core.datatypes import FloatArray

#: Most beams a scan may have before it is thinned (a 0.05 degree, 360 degree scanner has 7200).
MAX_BEAMS = 8192


@dataclass(frozen=True)
class LaserScan:
    """
    One laser scan in the sensor frame.

    Attributes
    ----------
    stamp : float
        Time of the first beam, s.
    angle_min, angle_increment : float
        Angle of the first beam and the step between beams, rad (counter-clockwise).
    range_min, range_max : float
        Valid range interval, m.
    ranges : ndarray
        One range per beam, m (REP 117 values: ``inf`` no return, ``nan`` invalid).
    frame_id : str
        The sensor frame the scan says it is in.
    angle_max : float, optional
        Angle of the last beam as the scan states it (checked against the ranges' length).

    """

    stamp: float
    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: FloatArray
    frame_id: str = ""
    angle_max: Optional[float] = None

    def angles(self) -> FloatArray:
        """Return each beam's angle in the sensor frame, rad."""
        return self.angle_min + self.angle_increment * np.arange(len(self.ranges))


def check_scan(scan: LaserScan) -> Optional[str]:
    """Return why ``scan`` cannot be used, or None when it can."""
    numbers = (scan.stamp, scan.angle_min, scan.angle_increment, scan.range_min)
    if not all(math.isfinite(v) for v in numbers):
        return "non-finite stamp, angle or range_min"
    if not scan.angle_increment > 0.0:
        return f"angle_increment must be > 0 (got {scan.angle_increment:g})"
    if not (scan.range_min >= 0.0 and scan.range_max > scan.range_min):
        return f"bad range limits [{scan.range_min:g}, {scan.range_max:g}]"
    n = len(scan.ranges)
    if n == 0:
        return "no beams"
    if scan.angle_max is not None:
        if not math.isfinite(scan.angle_max):
            return "non-finite angle_max"
        expected = (scan.angle_max - scan.angle_min) / scan.angle_increment + 1.0
        if abs(expected - n) > max(1.5, 0.01 * n):
            return f"{n} ranges for {expected:.0f} beams between angle_min and angle_max"
    if n * scan.angle_increment > 2.0 * math.pi + 2.0 * scan.angle_increment:
        return f"{n} beams of {scan.angle_increment:g} rad cover more than a turn"
    return None


def bounded(scan: LaserScan, max_beams: int = MAX_BEAMS) -> Tuple[LaserScan, int]:
    """Return ``scan`` thinned to at most ``max_beams`` beams, and the number of beams dropped."""
    n = len(scan.ranges)
    if n <= max_beams:
        return scan, 0
    stride = int(math.ceil(n / max_beams))
    kept = np.asarray(scan.ranges, dtype=float)[::stride]
    thinned = LaserScan(
        scan.stamp, scan.angle_min, scan.angle_increment * stride, scan.range_min,
        scan.range_max, kept, scan.frame_id, None,
    )
    return thinned, n - len(kept)


def beam_points(
    scan: LaserScan, pose: Tuple[float, float, float]
) -> Tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """
    Return the scan's returns and free rays in the world, from the sensor's world ``pose``.

    Returns
    -------
    hits : ndarray, shape (n, 2)
        World positions of the valid returns, in beam order.
    hit_ranges : ndarray, shape (n,)
        Their ranges (for the segmentation's distance threshold).
    hit_beams : ndarray, shape (n,)
        Their beam indices.
    free_ends : ndarray, shape (m, 2)
        End points of the free stretch of every usable beam: just short of a return, or
        ``range_max`` for no return (``+inf``). Rays start at the sensor.

    """
    r = np.asarray(scan.ranges, dtype=float)
    angles = scan.angles() + pose[2]
    valid = np.isfinite(r) & (r >= scan.range_min) & (r <= scan.range_max)
    open_ray = np.isposinf(r)
    direction = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    origin = np.array(pose[:2], dtype=float)
    hits = origin + direction[valid] * r[valid, None]
    reach = np.where(open_ray, scan.range_max, r)
    usable = valid | open_ray
    free_ends = origin + direction[usable] * reach[usable, None]
    return hits, r[valid], np.flatnonzero(valid), free_ends
