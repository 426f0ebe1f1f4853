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
Static structure as convex free space: a corridor of convex regions along the route.

The NLP cannot hold one slot per post of a cluttered field, per map cell or per laser return.
Instead the static structure (static circles, convex polygons, point sets from scans and maps)
becomes a sequence of convex free regions around the route the planner follows, and every
constrained point of the NLP (node or check point) must lie in the region it is assigned to:
``H`` linear constraints per point, whatever the number of obstacles. This is the safe-flight-
corridor idea (Liu et al. 2017, the DecompUtil library; the seeds' corridor decomposition).

Construction of one region around a seed segment ``p -> q`` (:func:`free_region`):

1. a box around the segment (``box`` metres beyond its ends and to each side) bounds it, so
   that everything outside the box is outside the region;
2. of the primitives left inside, the one nearest the segment gives a half-plane: through its
   surface point nearest the segment, normal to the direction from the segment (the
   supporting line of a convex primitive, so the whole primitive lies beyond it, and the
   segment lies inside). Every primitive beyond the new line is dropped. Repeated up to
   ``H - 4`` times;
3. what is left after that (dense clutter) is cut off by shrinking the box sides.

Every region therefore excludes every primitive it was built from, by construction, and uses
exactly ``H`` half-planes (unused ones are ``0 . p <= 1``). Obstacle half-planes are moved in
by the clearance ``pad`` (vehicle radius plus margin); the box is not.

:class:`Corridor` holds the regions of consecutive route pieces and assigns the NLP's points
to them by their arc length along the route (monotone in time). A point whose successor lies
in the next region is constrained to both (their intersection), so the chord between any two
consecutive points lies in one convex region.

Why hand-written with numpy rather than ``pydecomp`` (DecompUtil's binding): pydecomp needs
``pycddlib``, which PyPI ships only as source (it needs the cddlib and GMP headers and a C
compiler), and its ellipsoid decomposition returns a variable number of facets per region,
while the NLP needs a fixed number. Step 2 is the half-plane step of DecompUtil without the
ellipsoid dilation; the cost is measured in the README (perception benchmark).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import List, Optional, Sequence, Tuple

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon
from shapely.ops import nearest_points

from ..core.datatypes import FloatArray
from ..obstacles.base import Obstacle
from ..obstacles.circle import CircleObstacle
from ..obstacles.points import PointSetObstacle
from ..obstacles.polygon import PolygonObstacle

#: The four box half-planes of every region.
BOX_PLANES = 4
#: Shortest route piece a region is built around, m.
MIN_PIECE = 0.25
#: An unused half-plane: ``0 x + 0 y <= 1``.
UNUSED_PLANE = (0.0, 0.0, 1.0)


@dataclass(frozen=True)
class FreeRegion:
    """
    A convex free region ``{p : normals @ p <= offsets}`` for the vehicle centre.

    ``normals`` is ``(H, 2)`` (unit rows, or zero rows for unused planes), ``offsets`` ``(H,)``.
    """

    normals: FloatArray
    offsets: FloatArray
    seed: FloatArray

    def violation(self, points: FloatArray) -> FloatArray:
        """Return ``max_i (n_i . p - b_i)`` per point (<= 0 inside)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.max(pts @ self.normals.T - self.offsets[None, :], axis=1)

    def contains(self, points: FloatArray, tol: float = 1e-9) -> np.ndarray:
        """Return, per point, whether it lies in the region."""
        return self.violation(points) <= tol

    def rows(self) -> FloatArray:
        """Return the half-planes as rows ``(nx, ny, b)``, shape ``(H, 3)``."""
        return np.column_stack([self.normals, self.offsets])

    def clear_of(self, primitives: "Primitives", pad: float) -> bool:
        """
        Whether every primitive is at least ``pad`` from the region (so it is still free).

        Sufficient test: each disc or polygon lies beyond one half-plane by ``pad`` (plus the
        disc's radius). A primitive near a corner may fail it while clear: the region is then
        called occupied, which is the safe side.
        """
        used = np.any(self.normals != 0.0, axis=1)
        n, b = self.normals[used], self.offsets[used]
        if len(primitives.centres):
            beyond = primitives.centres @ n.T - b[None, :] - primitives.radii[:, None]
            if not np.all(np.max(beyond, axis=1) >= pad - 1e-9):
                return False
        for ring in primitives.polygons:
            if not np.max(np.min(ring @ n.T - b[None, :], axis=0)) >= pad - 1e-9:
                return False
        return True

    def relaxed_to(self, point: FloatArray) -> "FreeRegion":
        """Return the region with each half-plane moved out just enough to hold ``point``."""
        p = np.asarray(point, dtype=float)
        offsets = np.maximum(self.offsets, self.normals @ p + 1e-6)
        return FreeRegion(self.normals, offsets, self.seed)


@dataclass(frozen=True)
class Primitives:
    """Static structure near a region: discs ``(centres, radii)`` and convex polygons."""

    centres: FloatArray
    radii: FloatArray
    polygons: Tuple[FloatArray, ...] = ()

    @property
    def count(self) -> int:
        """Return how many primitives there are."""
        return len(self.centres) + len(self.polygons)


def gather(statics: Sequence[Obstacle], centre: FloatArray, reach: float) -> Primitives:
    """
    Return the static primitives within ``reach`` of ``centre``.

    Static circles are discs, point sets are discs of their radius (from their k-d tree), convex
    polygons stay polygons; any other static shape is represented by its bounding circle.
    """
    centres: List[FloatArray] = []
    radii: List[FloatArray] = []
    polygons: List[FloatArray] = []
    for ob in statics:
        if isinstance(ob, PointSetObstacle):
            near = ob.near(centre, reach + ob.radius)
            if len(near):
                centres.append(near)
                radii.append(np.full(len(near), ob.radius))
        elif isinstance(ob, PolygonObstacle):
            ring = np.asarray(ob.vertices)
            if np.min(np.hypot(*(ring - centre).T)) <= reach + _span(ring):
                polygons.append(ring)
        else:
            circle = ob if isinstance(ob, CircleObstacle) else ob.bounding_circle()
            if math.hypot(circle.x - centre[0], circle.y - centre[1]) <= reach + circle.radius:
                centres.append(np.array([[circle.x, circle.y]]))
                radii.append(np.array([circle.radius]))
    return Primitives(
        np.vstack(centres) if centres else np.zeros((0, 2)),
        np.concatenate(radii) if radii else np.zeros(0),
        tuple(polygons),
    )


def _span(ring: FloatArray) -> float:
    """Return the diameter bound of a polygon (its bounding-box diagonal)."""
    return float(np.hypot(*(ring.max(axis=0) - ring.min(axis=0))))


def _closest_on_segment(p: FloatArray, q: FloatArray, points: FloatArray) -> FloatArray:
    """Return the point of segment ``p -> q`` nearest each of ``points``."""
    d = q - p
    length2 = float(d @ d)
    if length2 <= 0.0:
        return np.repeat(p[None, :], len(points), axis=0)
    s = np.clip(((points - p) @ d) / length2, 0.0, 1.0)
    return p[None, :] + s[:, None] * d[None, :]


def free_region(
    p: FloatArray,
    q: FloatArray,
    primitives: Primitives,
    planes: int,
    pad: float,
    box: float,
) -> FreeRegion:
    """
    Return the convex free region around the seed segment ``p -> q`` (module docstring).

    When the half-planes run out before the box is clear (dense clutter), the box is halved
    (up to twice) before its sides are shrunk, since shrinking can cut into the seed.

    Parameters
    ----------
    p, q : numpy.ndarray
        Seed segment end points.
    primitives : Primitives
        Static structure near the segment.
    planes : int
        Half-planes of the region, ``H >= 4`` (four are the box).
    pad : float
        Clearance of the vehicle centre from the primitives (vehicle radius plus margin), m.
    box : float
        Half-width of the box, and its reach beyond the segment's ends, m.

    """
    return region_and_leftover(p, q, primitives, planes, pad, box)[0]


def region_and_leftover(
    p: FloatArray, q: FloatArray, primitives: Primitives, planes: int, pad: float, box: float
) -> Tuple[FreeRegion, int]:
    """Return :func:`free_region`'s region and how many primitives its box sides cut off."""
    region, left = _region(p, q, primitives, planes, pad, box)
    for smaller in (box / 2.0, box / 4.0):
        if not left:
            break
        region, left = _region(p, q, primitives, planes, pad, smaller)
    return region, left


def _region(
    p: FloatArray, q: FloatArray, primitives: Primitives, planes: int, pad: float, box: float
) -> Tuple[FreeRegion, int]:
    """Return one region with a given box, and how many primitives the box sides cut off."""
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    length = float(np.hypot(*(q - p)))
    u = (q - p) / length if length > 1e-9 else np.array([1.0, 0.0])
    w = np.array([-u[1], u[0]])
    # Box sides, as (normal, offset for the centre): back, front, left, right.
    box_n = np.array([-u, u, w, -w])
    box_b = np.array([-u @ p + box, u @ q + box, w @ p + box, -(w @ p) + box])
    normals: List[FloatArray] = []
    offsets: List[float] = []
    centres, radii = primitives.centres, primitives.radii
    # A primitive matters unless it lies entirely beyond a box side moved out by the pad.
    alive = _beyond_none(centres, radii, box_n, box_b + pad)
    polys = [ring for ring in primitives.polygons
             if not np.any(np.min(ring @ box_n.T - (box_b + pad)[None, :], axis=0) >= 0)]
    for _ in range(max(planes - BOX_PLANES, 0)):
        best = _nearest(p, q, centres[alive], radii[alive], polys)
        if best is None:
            break
        n, b = best
        normals.append(n)
        offsets.append(b - pad)
        keep = centres[alive] @ n - radii[alive] < b - 1e-9
        alive[np.flatnonzero(alive)[~keep]] = False
        polys = [ring for ring in polys if np.min(ring @ n) < b - 1e-9]
    # Whatever is left is cut off by the box sides.
    left = int(np.count_nonzero(alive)) + len(polys)
    for c, r in zip(centres[alive], radii[alive]):
        box_b = _shrink_box(box_b, box_n, p, u, w, length, c[None, :], r, pad)
    for ring in polys:
        box_b = _shrink_box(box_b, box_n, p, u, w, length, ring, 0.0, pad)
    rows_n = np.vstack([box_n] + ([np.array(normals)] if normals else []))
    rows_b = np.concatenate([box_b, np.array(offsets)])
    unused = planes - len(rows_b)
    if unused > 0:
        rows_n = np.vstack([rows_n, np.zeros((unused, 2))])
        rows_b = np.concatenate([rows_b, np.ones(unused)])
    return FreeRegion(rows_n, rows_b, np.array([p, q])), left


def _beyond_none(
    centres: FloatArray, radii: FloatArray, normals: FloatArray, offsets: FloatArray
) -> np.ndarray:
    """Return which discs are not entirely beyond any of the half-planes (still relevant)."""
    if len(centres) == 0:
        return np.zeros(0, dtype=bool)
    beyond = (centres @ normals.T - radii[:, None]) >= offsets[None, :]
    return ~np.any(beyond, axis=1)


def _nearest(
    p: FloatArray, q: FloatArray, centres: FloatArray, radii: FloatArray,
    polygons: Sequence[FloatArray],
) -> Optional[Tuple[FloatArray, float]]:
    """
    Return the supporting half-plane ``(n, b)`` of the primitive nearest the seed segment.

    For a disc the line through its surface point nearest the segment, normal to the
    direction from the segment; for a polygon the same through its nearest point (a
    supporting line of the convex polygon). A primitive the segment crosses gets the line
    normal to the segment's side it mostly lies on.
    """
    best: Optional[Tuple[float, FloatArray, float]] = None
    if len(centres):
        foot = _closest_on_segment(p, q, centres)
        delta = centres - foot
        dist = np.hypot(*delta.T)
        gap = dist - radii
        k = int(np.argmin(gap))
        if dist[k] > 1e-9:
            n = delta[k] / dist[k]
        else:
            u = q - p
            n = np.array([-u[1], u[0]]) / max(float(np.hypot(*u)), 1e-9)
        best = (float(gap[k]), n, float(centres[k] @ n - radii[k]))
    if polygons:
        seg = LineString([tuple(p), tuple(q)]) if np.any(p != q) else shapely.Point(p)
        for ring in polygons:
            poly = Polygon(ring)
            gap = float(shapely.distance(seg, poly))
            if best is not None and gap >= best[0]:
                continue
            a, o = nearest_points(seg, poly)
            delta = np.array([o.x - a.x, o.y - a.y])
            size = float(np.hypot(*delta))
            if size > 1e-9:
                n = delta / size
            else:
                centre = ring.mean(axis=0)
                foot = _closest_on_segment(p, q, centre[None, :])[0]
                d = centre - foot
                n = d / max(float(np.hypot(*d)), 1e-9)
            best = (gap, n, float(np.min(ring @ n)))
    if best is None:
        return None
    return best[1], best[2]


def _shrink_box(
    box_b: FloatArray, box_n: FloatArray, p: FloatArray, u: FloatArray, w: FloatArray,
    length: float, points: FloatArray, radius: float, pad: float,
) -> FloatArray:
    """
    Move one box side in so that a primitive (points with a radius) lies beyond it.

    The side is chosen by where the primitive is: to the left or right of the seed line, or
    ahead of or behind the seed when it straddles the line.
    """
    rel = points - p
    along = rel @ u
    across = rel @ w
    out = box_b.copy()
    if np.min(across) - radius > 0.0:
        out[2] = min(out[2], float(np.min(points @ box_n[2])) - radius - pad)
    elif np.max(across) + radius < 0.0:
        out[3] = min(out[3], float(np.min(points @ box_n[3])) - radius - pad)
    elif np.mean(along) > 0.5 * length:
        out[1] = min(out[1], float(np.min(points @ box_n[1])) - radius - pad)
    else:
        out[0] = min(out[0], float(np.min(points @ box_n[0])) - radius - pad)
    return out


@dataclass(frozen=True)
class Corridor:
    """
    Convex free regions along a route, and the assignment of the NLP's points to them.

    ``arcs[i]`` is where region ``i``'s seed starts along ``route`` (metres of arc length).
    """

    regions: Tuple[FreeRegion, ...]
    arcs: FloatArray
    route: FloatArray

    @property
    def planes(self) -> int:
        """Return the half-planes per region."""
        return int(self.regions[0].normals.shape[0])

    def sound(self, tol: float = 1e-6) -> bool:
        """
        Whether every region holds its own seed.

        A region can lose its seed when the route passes closer to the structure than the pad
        (box sides shrunk around leftovers); the NLP's points assigned to it would then have no
        feasible position, so such a corridor is not used.
        """
        for reg in self.regions[1:]:  # the first is relaxed to the vehicle
            if not np.all(reg.contains(reg.seed, tol)):
                return False
        return True

    def advanced(
        self, start: FloatArray, statics: Sequence[Obstacle], pad: float, box: float,
        reach: float,
    ) -> Optional["Corridor"]:
        """
        Return this corridor from the region holding ``start`` on, if it is still good; or None.

        Good: some region holds ``start`` (the vehicle has not left the corridor), the regions
        from there on still cover ``reach`` metres of the route (or its end), and each is still
        clear of ``statics`` by ``pad`` (:meth:`FreeRegion.clear_of`; newly seen structure
        inside a region invalidates the corridor). Keeping the same regions from one replan to
        the next keeps the warm start feasible.
        """
        start = np.asarray(start, dtype=float)
        inside = [i for i, reg in enumerate(self.regions) if reg.contains(start[None, :2])[0]]
        if not inside:
            return None
        first = inside[0]
        total = float(np.hypot(*np.diff(self.route, axis=0).T).sum())
        here = float(self.arc_of(start[None, :2])[0])
        last = self.regions[-1].seed
        end = float(self.arcs[-1] + np.hypot(*(last[1] - last[0])))
        if end < total - 1e-6 and end - here < reach:
            return None  # short of the look-ahead and of the route's end: extend it
        for reg in self.regions[first:]:
            seed = reg.seed
            centre = 0.5 * (seed[0] + seed[1])
            near = gather(statics, centre, 0.5 * float(np.hypot(*(seed[1] - seed[0])))
                          + box * math.sqrt(2.0) + pad)
            if not reg.clear_of(near, pad):
                return None
        regions = (self.regions[first].relaxed_to(start[:2]),) + self.regions[first + 1:]
        return Corridor(regions, self.arcs[first:], self.route)

    def arc_of(self, points: FloatArray) -> FloatArray:
        """Return the arc length of each point's projection onto the route."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        a, b = self.route[:-1], self.route[1:]
        d = b - a
        length2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
        rel = pts[:, None, :] - a[None, :, :]
        s = np.clip(np.einsum("pij,ij->pi", rel, d) / length2[None, :], 0.0, 1.0)
        foot = a[None, :, :] + s[:, :, None] * d[None, :, :]
        dist = np.hypot(*(pts[:, None, :] - foot).transpose(2, 0, 1))
        k = np.argmin(dist, axis=1)
        starts = np.concatenate([[0.0], np.cumsum(np.sqrt(length2))])[:-1]
        return starts[k] + s[np.arange(len(pts)), k] * np.sqrt(length2[k])

    def assign(self, taus: FloatArray, points: FloatArray) -> np.ndarray:
        """
        Return the region index of each point (monotone in time along the route).

        ``taus`` are the points' normalised times, ``points`` their guessed positions.
        """
        order = np.argsort(taus, kind="stable")
        arcs = np.maximum.accumulate(self.arc_of(points)[order])
        index = np.clip(np.searchsorted(self.arcs, arcs, side="right") - 1, 0,
                        len(self.regions) - 1)
        # One region at a time: a point whose successor skipped a region would have to lie in
        # two regions that need not meet. The points then lag the guess (a slower plan), and
        # the last ones catch up with the last region where the guess ends there.
        for k in range(1, len(index)):
            index[k] = min(index[k], index[k - 1] + 1)
        tail = len(self.regions) - 1
        if index[-1] < tail <= int(np.max(np.searchsorted(self.arcs, arcs, side="right") - 1)):
            for k in range(len(index) - 1, 0, -1):
                index[k] = max(index[k], tail - (len(index) - 1 - k))
                if index[k] - index[k - 1] <= 1:
                    break
        out = np.empty(len(taus), dtype=int)
        out[order] = index
        return out

    def point_rows(self, taus: FloatArray, points: FloatArray) -> FloatArray:
        """
        Return each point's constraint rows: its region's half-planes and its successor's.

        Shape ``(M, 2 H, 3)``; the second set is unused unless the next point in time lies in
        another region (then the point must lie in both).
        """
        index = self.assign(taus, points)
        h = self.planes
        rows = np.tile(np.array(UNUSED_PLANE), (len(taus), 2 * h, 1))
        order = np.argsort(taus, kind="stable")
        for pos, j in enumerate(order):
            rows[j, :h] = self.regions[index[j]].rows()
            if pos + 1 < len(order):
                nxt = index[order[pos + 1]]
                if nxt != index[j]:
                    rows[j, h:] = self.regions[nxt].rows()
        return rows


def build_corridor(
    route: FloatArray,
    statics: Sequence[Obstacle],
    planes: int,
    pad: float,
    box: float,
    piece: float,
    reach: float,
    start: Optional[FloatArray] = None,
) -> Corridor:
    """
    Return the corridor of free regions along the first ``reach`` metres of ``route``.

    The route is cut into pieces of at most ``piece`` metres; each gets a region
    (:func:`free_region`). A piece whose region had to be cut by its box sides (more
    primitives than half-planes) is split in two, down to :data:`MIN_PIECE`: shorter seeds
    need fewer half-planes. The first region is relaxed to hold ``start`` (the vehicle, which
    may already be closer to something than the pad).
    """
    pts = np.asarray(route, dtype=float).reshape(-1, 2)
    if len(pts) == 1:
        pts = np.vstack([pts, pts])
    regions: List[FreeRegion] = []
    arcs: List[float] = []
    travelled = 0.0
    pending = list(reversed(_pieces(pts, piece, reach)))
    while pending:
        a, b = pending.pop()
        length = float(np.hypot(*(b - a)))
        near = gather(statics, 0.5 * (a + b), 0.5 * length + box * math.sqrt(2.0) + pad)
        region, left = region_and_leftover(a, b, near, planes, pad, box)
        if left and length > 2.0 * MIN_PIECE:
            mid = 0.5 * (a + b)
            pending.extend([(mid, b), (a, mid)])
            continue
        regions.append(region)
        arcs.append(travelled)
        travelled += length
    if start is not None:
        regions[0] = regions[0].relaxed_to(start)
    return Corridor(tuple(regions), np.array(arcs), pts)


def _pieces(route: FloatArray, piece: float, reach: float) -> List[Tuple[FloatArray, FloatArray]]:
    """Cut a polyline into segments of at most ``piece`` metres, up to ``reach`` metres."""
    out: List[Tuple[FloatArray, FloatArray]] = []
    travelled = 0.0
    for a, b in zip(route[:-1], route[1:]):
        length = float(np.hypot(*(b - a)))
        count = max(int(math.ceil(length / piece)), 1)
        for k in range(count):
            if travelled >= reach and out:
                return out
            s0, s1 = k / count, (k + 1) / count
            out.append((a + s0 * (b - a), a + s1 * (b - a)))
            travelled += length / count
    return out
