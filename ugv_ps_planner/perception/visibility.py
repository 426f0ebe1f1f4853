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
Free-space evidence in the polar frame of past scans: whether a point was seen through.

A return at a place that an earlier beam passed *beyond* is in space known to have been free:
something came there (a mover). A grid of carved cells cannot tell this reliably. A beam that
grazes a surface passes through cells that hold part of that surface, and a return there later
would look like an arrival. The test here is made per point, in each past scan's own polar
frame: the point's bearing from that scan's sensor picks the beams that bracket it and those
that pass within a margin of it sideways. The point counts as seen through only if **all** of
them reached farther than the point's range plus the margin. At grazing incidence one of them
ends on the surface, and beside a silhouette one ends on the body that cast it, so a surface is
never "seen through" itself. The margin grows with range by the heading uncertainty between
scans, which moves far returns sideways.

The least free length over a window of beams is a range-minimum query: each fan keeps a sparse
table (the minimum of every run of ``2**k`` beams), so one point costs two lookups whatever
its window, instead of one pass over the fan per beam of the widest window.

Free length of a beam (REP 117): a valid range is its range; ``+inf`` (no return) is free up to
``range_max``; NaN, ``-inf`` and out-of-limit values give no evidence (zero).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Iterable, Tuple

import numpy as np

from .scan import LaserScan
from ..core.datatypes import FloatArray

#: Most beams on each side that :func:`seen_through` consults for one point.
MAX_SPREAD = 30


@dataclass(frozen=True)
class RayFan:
    """
    One past scan as free-space evidence: where it was taken and how far each beam was free.

    Attributes
    ----------
    x, y : float
        Sensor position in the world, m.
    start : float
        World bearing of the first beam, rad.
    increment : float
        Angle between beams, rad (positive).
    free : ndarray
        Free length of every beam, m (see the module docstring); kept as a read-only copy.
    table : ndarray
        Range-minimum table of ``free`` (:func:`min_table`), made at construction.

    """

    x: float
    y: float
    start: float
    increment: float
    free: FloatArray
    table: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        """Freeze a copy of ``free`` and make its range-minimum table."""
        free = np.array(self.free, dtype=float).ravel()
        free.setflags(write=False)
        object.__setattr__(self, "free", free)
        object.__setattr__(self, "table", min_table(free))

    def window_min(self, first: np.ndarray, last: np.ndarray) -> FloatArray:
        """
        Return the least free length over beams ``first..last`` (inclusive), per query.

        Parameters
        ----------
        first, last : ndarray of int
            Beam indices, clipped to the fan; ``last`` below ``first`` is read as ``first``.

        Returns
        -------
        ndarray

        """
        n = len(self.free)
        lo = np.clip(first, 0, n - 1)
        hi = np.maximum(np.clip(last, 0, n - 1), lo)
        level = _floor_log2(hi - lo + 1)
        return np.minimum(self.table[level, lo], self.table[level, hi - (1 << level) + 1])


def _floor_log2(counts: np.ndarray) -> np.ndarray:
    """Return ``floor(log2(c))`` of positive integers, exactly (the bit length less one)."""
    level = np.floor(np.log2(counts)).astype(np.int64)
    # log2 rounds up just below a power of two for large counts: step back where it did.
    return level - ((np.int64(1) << level) > counts)


def min_table(values: FloatArray) -> FloatArray:
    """
    Return the sparse table of ``values`` for range-minimum queries.

    Row ``k`` holds, at column ``i``, the minimum of ``values[i : i + 2**k]`` (columns whose run
    would pass the end keep the previous row's value; a query never reads them).

    Parameters
    ----------
    values : ndarray, shape (n,)
        The values to query (a fan's free lengths).

    Returns
    -------
    ndarray, shape (max(1, floor(log2(n)) + 1), n)

    """
    n = len(values)
    levels = max(1, int(math.floor(math.log2(n))) + 1) if n else 1
    table = np.empty((levels, n))
    table[0] = values
    for k in range(1, levels):
        half = 1 << (k - 1)
        table[k] = table[k - 1]
        table[k, : n - half] = np.minimum(table[k - 1, : n - half], table[k - 1, half:])
    return table


def ray_fan(scan: LaserScan, pose: Tuple[float, float, float]) -> RayFan:
    """Return the free-space evidence of ``scan`` taken from the sensor's world ``pose``."""
    r = np.asarray(scan.ranges, dtype=float)
    valid = np.isfinite(r) & (r >= scan.range_min) & (r <= scan.range_max)
    free = np.where(valid, r, np.where(np.isposinf(r), scan.range_max, 0.0))
    return RayFan(float(pose[0]), float(pose[1]), float(pose[2] + scan.angle_min),
                  float(scan.angle_increment), free)


def seen_through(
    points: FloatArray, fans: Iterable[RayFan], margin: float, bearing_noise: float = 0.0
) -> np.ndarray:
    """
    Return, per point, whether some fan's beams passed beyond it by more than a margin.

    The margin at range ``d`` is ``margin + d * bearing_noise``: a heading error between two
    scans moves far points sideways by ``d`` times it. Every beam of the fan that passes within
    that margin of the point sideways (and at least the two that bracket its bearing) must have
    reached that margin beyond the point's range: a point just beside the silhouette of
    something a beam grazed last time is not free space.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        World positions to test.
    fans : iterable of RayFan
        Past scans.
    margin : float
        The distance, along and across the beams, by which the point must lie in the seen
        free space, m.
    bearing_noise : float
        Heading uncertainty between the scans, rad (the margin grows with range by it).

    Returns
    -------
    ndarray of bool, shape (n,)

    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    out = np.zeros(len(pts), dtype=bool)
    for fan in fans:
        n = len(fan.free)
        if not len(pts) or n < 2:
            continue
        dx, dy = pts[:, 0] - fan.x, pts[:, 1] - fan.y
        dist = np.hypot(dx, dy)
        slack = margin + dist * bearing_noise
        rel = np.mod(np.arctan2(dy, dx) - fan.start, 2.0 * math.pi) / fan.increment
        lower = np.floor(rel).astype(np.int64)
        inside = (lower >= 0) & (lower + 1 < n)
        # Beams within ``margin`` sideways: half-width in beams, capped (a point at the sensor).
        spread = np.arctan2(slack, np.maximum(dist, 1e-6)) / fan.increment
        width = np.minimum(np.floor(spread).astype(np.int64), MAX_SPREAD)
        # A negative margin consults no beam (the window is empty: nothing blocks).
        reach = np.where(width >= 0, fan.window_min(lower - width, lower + width + 1), np.inf)
        out |= inside & (reach > dist + slack)
    return out
