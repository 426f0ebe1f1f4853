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
Static structure as a set of points: laser returns judged static, occupied map cells.

:class:`PointSetObstacle` is a static obstacle of the protocol made of many discs of one radius
(0 for scan returns, half a cell diagonal for map cells, so that the discs cover the cells).
Queries go through a k-d tree (``scipy.spatial.cKDTree``), so clearance, containment, grid
occupancy and segment distance cost ``O(log n)`` per query point whatever the number of points.

It has no NLP slots: its family is :data:`POINT_SLOTS` (size 0). The receding-horizon planner
keeps the vehicle away from it through the convex free regions of
:mod:`~ugv_ps_planner.planning.freespace` (a fixed number of half-planes per point of the NLP),
and verifies every plan against the points themselves.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Any, Hashable, Tuple

import numpy as np
from scipy.spatial import cKDTree

from .circle import CircleObstacle
from ..core.datatypes import FloatArray

#: Spacing of the samples along a segment in :meth:`PointSetObstacle.segment_distance`, m; the
#: distance returned is lowered by half of it, so it is a lower bound.
SEGMENT_STEP = 0.05
#: Cell size of :meth:`PointSetObstacle.signature`, m.
SIGNATURE_CELL = 0.5


class PointSlots:
    """The (empty) NLP slot family of point sets: they are avoided through free regions."""

    name = "points"
    size = 0

    def gap(self, x: Any, y: Any, t: Any, p: Any) -> Tuple[Any, Any]:
        """Point sets have no slots."""
        raise TypeError("point sets have no NLP slots; they are avoided through free regions")

    def pack(self, obstacle: Any, pad: float) -> FloatArray:
        """Point sets have no slots."""
        raise TypeError("point sets have no NLP slots; they are avoided through free regions")

    def park(self, index: int, count: int) -> FloatArray:
        """Point sets have no slots."""
        raise TypeError("point sets have no NLP slots; they are avoided through free regions")


POINT_SLOTS = PointSlots()


@dataclass(frozen=True, eq=False)
class PointSetObstacle:
    """
    Static discs of radius ``radius`` centred at ``points`` (see the module docstring).

    Parameters
    ----------
    points : numpy.ndarray
        Centres, shape ``(n, 2)``, finite; ``n >= 1``.
    radius : float
        Radius of every disc, m (``>= 0``).
    ident : str
        Identity (the source: ``map``, ``scan``, ...).

    """

    points: FloatArray
    radius: float = 0.0
    ident: str = ""
    _tree: Any = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float).reshape(-1, 2)
        if len(pts) == 0:
            raise ValueError(f"point set {self.ident}: needs at least one point")
        if not np.all(np.isfinite(pts)):
            raise ValueError(f"point set {self.ident}: points must be finite")
        if not (math.isfinite(self.radius) and self.radius >= 0.0):
            raise ValueError(f"point set {self.ident}: radius must be >= 0, got {self.radius}")
        pts.setflags(write=False)
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "_tree", cKDTree(pts))

    # -------------------------------------------------------------- protocol
    @property
    def moving(self) -> bool:
        """Return False: point sets are static."""
        return False

    @property
    def slot_family(self) -> PointSlots:
        """Return :data:`POINT_SLOTS` (no slots)."""
        return POINT_SLOTS

    def distances(self, points: FloatArray, upper: float = math.inf) -> FloatArray:
        """
        Return the distance from each query point (``x, y`` first) to the nearest disc.

        Distances above ``upper`` come back as ``inf``: the k-d tree then prunes every branch
        farther than that (2.5 times faster on an office map's 9 400 cells for a bound of
        0.6 m).
        """
        query = np.asarray(points, dtype=float)
        query = query.reshape(-1, query.shape[-1])[:, :2]
        d, _ = self._tree.query(query, distance_upper_bound=upper + self.radius)
        return np.asarray(d, dtype=float) - self.radius

    def clearance(
        self, points: FloatArray, times: FloatArray, inflated: bool = False
    ) -> FloatArray:
        """Return the signed distance from ``points`` to the nearest disc (static: any time)."""
        return self.distances(points)

    def contains(self, x: float, y: float, pad: float = 0.0, t: float = 0.0) -> bool:
        """Whether ``(x, y)`` is within ``pad`` of a disc."""
        return bool(self.distances(np.array([[x, y]]))[0] < pad)

    def shifted(self, dt: float) -> "PointSetObstacle":
        """Return itself: static."""
        return self

    def bounding_circle(self) -> CircleObstacle:
        """Return a circle around all the discs (centre of the bounding box)."""
        lo, hi = self.points.min(axis=0), self.points.max(axis=0)
        centre = 0.5 * (lo + hi)
        reach = float(np.max(np.hypot(*(self.points - centre).T))) + self.radius
        return CircleObstacle(float(centre[0]), float(centre[1]), max(reach, 1e-3),
                              ident=self.ident)

    def segment_distance(self, p: FloatArray, q: FloatArray, upper: float = math.inf) -> Any:
        """
        Return a lower bound of the distance from segments ``p -> q`` to the discs.

        Each segment is sampled every :data:`SEGMENT_STEP` at most; the nearest-sample distance
        less half a step bounds the true distance from below. Samples farther than ``upper``
        plus half a step are not resolved (``inf``), which leaves any bound below ``upper``
        as it is.
        """
        pa, qa = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
        starts, ends = pa.reshape(-1, 2), qa.reshape(-1, 2)
        lengths = np.hypot(*(ends - starts).T)
        counts = np.maximum(np.ceil(lengths / SEGMENT_STEP).astype(int), 1) + 1
        owner = np.repeat(np.arange(len(starts)), counts)
        offsets = np.concatenate([[0], np.cumsum(counts)[:-1]])
        frac = (np.arange(owner.size) - offsets[owner]) / (counts[owner] - 1)
        samples = starts[owner] + frac[:, None] * (ends - starts)[owner]
        step = lengths / (counts - 1)
        d = self.distances(samples, upper + 0.5 * SEGMENT_STEP) - 0.5 * step[owner]
        out = np.full(len(starts), np.inf)
        np.minimum.at(out, owner, d)
        return float(out[0]) if pa.ndim == 1 else out

    def occupancy(self, gx: FloatArray, gy: FloatArray, pad: float) -> np.ndarray:
        """Return a boolean grid: True where a grid point is within ``pad`` of a disc."""
        query = np.column_stack([np.ravel(gx), np.ravel(gy)])
        d, _ = self._tree.query(query, distance_upper_bound=pad + self.radius)
        return np.isfinite(np.asarray(d)).reshape(np.shape(gx)) & (
            np.asarray(d).reshape(np.shape(gx)) < pad + self.radius
        )

    def outline(self, t: float = 0.0, count: int = 32) -> FloatArray:
        """Return the centres (plots draw a point set as dots, not as a closed outline)."""
        return self.points.copy()

    def signature(self) -> Hashable:
        """Return the set of occupied :data:`SIGNATURE_CELL` cells (changes with the layout)."""
        cells = np.floor(self.points / SIGNATURE_CELL).astype(np.int64)
        # One 64-bit key per cell: a 1-D unique is 20 times faster than unique rows.
        keys = np.unique((cells[:, 0] << 32) + (cells[:, 1] & 0xFFFFFFFF))
        return ("points", round(self.radius, 2), hash(keys.tobytes()))

    def near(self, centre: FloatArray, reach: float) -> FloatArray:
        """Return the centres within ``reach`` of ``centre`` (for the free-space regions)."""
        idx = self._tree.query_ball_point(np.asarray(centre, dtype=float), reach)
        return self.points[np.asarray(idx, dtype=int)]
