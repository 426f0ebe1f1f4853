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
Convex polygons: static structure (walls, boxes, blocks) as one obstacle each.

A :class:`PolygonObstacle` holds the vertices of a convex polygon (either orientation on input,
counter-clockwise inside; at most :data:`MAX_EDGES` edges, see :func:`convex_outline`). Its
geometry (signed distance, containment, the distance of a segment, rasterisation) comes from
shapely, vectorised.

:class:`PolygonSlots` is its NLP slot family. Outside a convex polygon means outside at least
one of its edges' half-planes, ``max_k (n_k . p - b_k) >= R``; the max is smoothed by a
log-sum-exp of sharpness ``s``, shifted down by ``log(K) / s`` so that the smooth value never
exceeds the max: the constraint is conservative (by at most ``log(K) / s``, 5 cm at the
defaults), and the max itself underestimates the distance near the corners (conservative
too). The dense verification of every plan uses the exact distance.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Hashable, Sequence, Tuple

import casadi as ca
import numpy as np
import shapely
from shapely.geometry import Polygon

from .base import parked_position
from .circle import CircleObstacle
from ..core.datatypes import FloatArray

#: Most edges of a polygon in the NLP; a convex outline with more is replaced by its minimum
#: rotated rectangle (which contains it).
MAX_EDGES = 8
#: Sharpness of the smooth max over the edges, 1/m.
SHARPNESS = 40.0
#: Offset that makes an unused edge's term vanish (n = 0, b = this), m.
UNUSED_EDGE = 1.0e3


def convex_outline(points: Sequence[Sequence[float]], where: str = "polygon") -> FloatArray:
    """
    Return the vertices of a convex polygon, counter-clockwise, without the closing repeat.

    Raises ``ValueError`` naming ``where`` when the points are not a simple convex polygon of
    positive area (fewer than 3 distinct points, self-intersecting, or concave).
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"{where}: needs at least 3 [x, y] vertices, got {points!r}")
    if not np.all(np.isfinite(pts)):
        raise ValueError(f"{where}: vertices must be finite numbers")
    if len(pts) > 1 and np.allclose(pts[0], pts[-1]):
        pts = pts[:-1]
    if len(pts) < 3:
        raise ValueError(f"{where}: needs at least 3 distinct [x, y] vertices, got {points!r}")
    poly = Polygon(pts)
    if not poly.is_valid or poly.area <= 1e-9:
        raise ValueError(f"{where}: not a simple polygon of positive area (self-intersecting?)")
    hull = poly.convex_hull
    if hull.area - poly.area > 1e-9 * max(hull.area, 1.0):
        raise ValueError(f"{where}: must be convex (its convex hull is larger)")
    ring = np.asarray(shapely.geometry.polygon.orient(hull, 1.0).exterior.coords)[:-1]
    return _drop_collinear(ring)


def _drop_collinear(ring: FloatArray) -> FloatArray:
    """Remove vertices that lie on the segment between their neighbours."""
    keep = []
    n = len(ring)
    for i in range(n):
        a, b, c = ring[i - 1], ring[i], ring[(i + 1) % n]
        cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
        if abs(cross) > 1e-12:
            keep.append(b)
    return np.array(keep)


@dataclass(frozen=True)
class PolygonObstacle:
    """
    A static convex polygon (see the module docstring).

    Attributes
    ----------
    vertices : tuple of (x, y)
        Counter-clockwise vertices (normalised by :func:`convex_outline` on construction).
    ident : str
        Identity (free text).

    """

    vertices: Tuple[Tuple[float, float], ...]
    ident: str = ""

    def __post_init__(self) -> None:
        ring = convex_outline(self.vertices, f"polygon {self.ident}".strip())
        if len(ring) > MAX_EDGES:
            rect = Polygon(ring).minimum_rotated_rectangle
            ring = convex_outline(np.asarray(rect.exterior.coords), f"polygon {self.ident}")
        object.__setattr__(self, "vertices", tuple((float(x), float(y)) for x, y in ring))
        object.__setattr__(self, "_shape", Polygon(ring))

    @classmethod
    def rectangle(
        cls, cx: float, cy: float, length: float, width: float, yaw: float = 0.0, ident: str = ""
    ) -> "PolygonObstacle":
        """Return a ``length`` x ``width`` rectangle centred at ``(cx, cy)``, rotated by yaw."""
        c, s = math.cos(yaw), math.sin(yaw)
        corners = [(sx * length / 2, sy * width / 2) for sx, sy in ((1, 1), (-1, 1), (-1, -1),
                                                                    (1, -1))]
        return cls(tuple((cx + c * x - s * y, cy + s * x + c * y) for x, y in corners), ident)

    @property
    def shape(self) -> Polygon:
        """Return the shapely polygon."""
        return self._shape  # type: ignore[attr-defined]

    @property
    def moving(self) -> bool:
        """Polygons are static."""
        return False

    @property
    def slot_family(self) -> "PolygonSlots":
        """Return the NLP slot family of polygons."""
        return POLYGON_SLOTS

    def clearance(
        self, points: FloatArray, times: FloatArray, inflated: bool = False
    ) -> FloatArray:
        """Signed distance from ``points`` to the polygon (negative inside); static."""
        pts = np.asarray(points, dtype=float)[:, :2]
        outside = shapely.distance(self.shape, shapely.points(pts))
        inside = shapely.contains_xy(self.shape, pts[:, 0], pts[:, 1])
        if inside.any():
            depth = shapely.distance(self.shape.exterior, shapely.points(pts[inside]))
            outside = outside.copy()
            outside[inside] = -depth
        return np.asarray(outside, dtype=float)

    def contains(self, x: float, y: float, pad: float = 0.0, t: float = 0.0) -> bool:
        """Whether ``(x, y)`` is inside the polygon grown by ``pad``."""
        return bool(self.clearance(np.array([[x, y]]), np.zeros(1))[0] < pad)

    def shifted(self, dt: float) -> "PolygonObstacle":
        """Return the polygon itself (it does not move)."""
        return self

    def bounding_circle(self) -> CircleObstacle:
        """Return a circle around the polygon: centred on its centroid, through the far vertex."""
        c = self.shape.centroid
        far = max(math.hypot(x - c.x, y - c.y) for x, y in self.vertices)
        return CircleObstacle(float(c.x), float(c.y), max(far, 1e-3), ident=self.ident)

    def segment_distance(self, p: FloatArray, q: FloatArray, upper: float = math.inf) -> Any:
        """Smallest distance from segments ``p -> q`` to the polygon (0 when one crosses)."""
        pa, qa = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
        lines = shapely.linestrings(np.stack([pa.reshape(-1, 2), qa.reshape(-1, 2)], axis=1))
        gaps = np.asarray(shapely.distance(self.shape, lines), dtype=float)
        return float(gaps[0]) if pa.ndim == 1 else gaps

    def occupancy(self, gx: FloatArray, gy: FloatArray, pad: float) -> np.ndarray:
        """Boolean grid: True where a grid point is inside the polygon grown by ``pad``."""
        grown = self.shape.buffer(pad, join_style="mitre") if pad > 0 else self.shape
        return shapely.contains_xy(grown, gx, gy)

    def outline(self, t: float = 0.0, count: int = 32) -> FloatArray:
        """Return the closed boundary polyline."""
        return np.vstack([np.array(self.vertices), self.vertices[0]])

    def signature(self) -> Hashable:
        """Return the vertices to 0.1 m."""
        return ("polygon",) + tuple((round(x, 1), round(y, 1)) for x, y in self.vertices)

    def half_planes(self) -> Tuple[FloatArray, FloatArray]:
        """Return ``(normals (K, 2), offsets (K,))`` with outward unit normals: inside n.p <= b."""
        ring = np.array(self.vertices)
        edges = np.roll(ring, -1, axis=0) - ring
        normals = np.column_stack([edges[:, 1], -edges[:, 0]])  # outward for counter-clockwise
        normals /= np.linalg.norm(normals, axis=1)[:, None]
        return normals, np.einsum("ij,ij->i", normals, ring)


class PolygonSlots:
    """The NLP slot family of convex polygons (see the module docstring)."""

    name = "polygon"
    size = 3 * MAX_EDGES + 1

    def gap(self, x: Any, y: Any, t: Any, p: Any) -> Tuple[Any, Any]:
        """Return ``(smooth max_k (n_k . p - b_k) - log(K) / s, active)`` of one slot."""
        terms = [
            SHARPNESS * (p[3 * k] * x + p[3 * k + 1] * y - p[3 * k + 2]) for k in range(MAX_EDGES)
        ]
        smooth = ca.logsumexp(ca.vertcat(*terms)) / SHARPNESS
        return smooth - math.log(MAX_EDGES) / SHARPNESS, p[3 * MAX_EDGES]

    def pack(self, obstacle: Any, pad: float) -> FloatArray:
        """Return the slot parameters: each edge's normal and offset grown by ``pad``."""
        normals, offsets = obstacle.half_planes()
        out = np.zeros(self.size)
        out[: 3 * MAX_EDGES] = np.tile([0.0, 0.0, UNUSED_EDGE], MAX_EDGES)
        for k, (n, b) in enumerate(zip(normals, offsets)):
            out[3 * k: 3 * k + 3] = [n[0], n[1], b + pad]
        out[-1] = 1.0
        return out

    def park(self, index: int, count: int) -> FloatArray:
        """Return an unused polygon slot: every edge unused, inactive."""
        x, y = parked_position(index, count)
        out = np.tile([0.0, 0.0, UNUSED_EDGE], MAX_EDGES).astype(float)
        out[0:3] = [1.0, 0.0, x - 1.0]  # one real edge keeps the term finite and far away
        return np.r_[out, 0.0]


POLYGON_SLOTS = PolygonSlots()
