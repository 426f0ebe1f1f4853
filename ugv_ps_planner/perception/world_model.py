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
The world model: laser scans and a map in, static structure and tracked movers out.

Each scan is placed in the planning frame with the sensor's pose at its stamp. Then:

1. **Clusters and classification.** The returns are segmented (adaptive breakpoints,
   :mod:`.segmentation`) and each cluster gets its enclosing circle. A cluster no wider than
   ``max_mover_size`` is a mover when its returns mostly lie where one of the last
   ``free_memory`` scans saw through (something entered known free space,
   :mod:`.visibility`), when it moved ``min_motion`` and left free space behind it, or when it
   continues a mover of the previous scan. Everything else -- walls, and new structure coming
   into view -- is structure at once: a post first seen is never mistaken for a mover of
   unknown velocity, nor a piece of wall whose visible part shifts as the vehicle drives by.
2. **Carving and memory.** Memory cells of ``cell`` metres along every free stretch of a beam
   lose a hit; cells of structure returns gain one (capped at ``max_hits``; movers add none).
   A cell with ``static_hits`` or more is static structure. The memory is bounded: cells
   farther than ``memory_radius`` from the vehicle are forgotten first, and at most
   ``max_static_cells`` are kept.
3. **Association.** Mover circles are matched to the previous scan's by the Hungarian method
   (``scipy.optimize.linear_sum_assignment``) on the distance to their predicted positions,
   gated by ``gate``; a match keeps its identity, so the planner's Kalman tracker estimates its
   velocity; the rest get new identities.

:meth:`WorldModel.observations` returns the obstacles for the planner: the movers of the last
scan, the static memory as one point set (discs covering the cells), and the map's occupied
cells as another. The static ones are re-issued at every call, so what was once established is
kept while the scanner is silent; a replaced map replaces the old one.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math
from typing import Deque, Dict, List, Optional, Tuple

import numpy as np
from scipy.optimize import linear_sum_assignment

from .occupancy import check_grid, extent_of, map_obstacle, OccupancyGrid, occupied_centres
from .pose_history import Pose
from .scan import beam_points, bounded, check_scan, LaserScan, MAX_BEAMS
from .segmentation import Cluster, fit_circle, segment
from .visibility import ray_fan, RayFan, seen_through
from ..core.datatypes import FloatArray, ObstacleObservation, Workspace
from ..core.settings import setting
from ..obstacles.points import PointSetObstacle

_SHIFT = 32
_BIAS = 1 << 24  # cells of +-16.7 M (1,677 km at 0.1 m); keys stay below 2^57
#: First returns a track keeps (evenly thinned) for its "left free space behind" test.
FIRST_POINTS = 32
#: Memory cells a track remembers as its own deposit (while it was structure).
OWN_CELLS = 256


@dataclass
class WorldModelConfig:
    """Settings of the world model (see the module docstring; ROS parameters ``world.*``)."""

    cell: float = setting(0.1, "Cell size of the static scan memory, m.", low=0.02, high=1.0)
    static_hits: int = setting(
        2, "Net returns (returns minus carvings) for a memory cell to be static.", low=1,
        high=50,
    )
    max_hits: int = setting(10, "Cap on a memory cell's net returns.", low=1, high=1000)
    range_noise: float = setting(
        0.02, "Range noise of the scanner, m (segmentation threshold and circle padding).",
        low=0.0, high=1.0,
    )
    incidence: float = setting(
        0.17, "Most grazing incidence of a surface still seen as one cluster, rad.",
        low=0.02, high=1.5,
    )
    min_cluster_points: int = setting(
        1, "Fewest returns of a mover cluster.", low=1, high=100
    )
    max_mover_size: float = setting(
        1.2, "Clusters wider than this are structure, not movers, m.", low=0.1, high=10.0
    )
    free_memory: int = setting(
        10, "Past scans kept as free-space evidence (a return where they saw through is a mover).",
        low=1, high=100,
    )
    free_margin: float = setting(
        0.2, "How far both beams bracketing a point must have passed beyond it for the point to"
        " be in known free space, m.", low=0.0, high=5.0,
    )
    bearing_noise: float = setting(
        0.01, "Heading uncertainty between scans (odometry drift over free_memory scans), rad;"
        " free_margin grows with range by it.", low=0.0, high=0.5,
    )
    min_motion: float = setting(
        0.25, "A followed cluster that moved this far from where it was first seen is a mover, m.",
        low=0.01, high=10.0,
    )
    min_vacated: float = setting(
        0.5, "Fraction of a followed cluster's first cells seen free since, for its motion to"
        " make it a mover (a piece of a wall whose visible part shifts vacates nothing).",
        low=0.0, high=1.0,
    )
    rest_time: float = setting(
        2.0, "A mover that stays within min_motion for this long is structure again, s.",
        low=0.1, high=600.0,
    )
    gate: float = setting(
        0.8, "Largest distance of a mover from its predicted position to keep its identity, m.",
        low=0.05, high=10.0,
    )
    memory_radius: float = setting(
        30.0, "Static memory cells farther than this from the vehicle are forgotten, m.",
        low=1.0, high=1000.0,
    )
    max_static_cells: int = setting(
        200_000, "Most static memory cells kept (nearest first).", low=100, high=5_000_000
    )
    map_threshold: int = setting(
        65, "Occupancy (0..100) at and above which a map cell is occupied.", low=1, high=100
    )
    unknown_occupied: bool = setting(
        True, "Treat unknown map cells (-1) as occupied (true) or free (false)."
    )
    max_scan_age: float = setting(
        0.5, "Scans older than this against the clock are dropped, s.", low=0.01, high=10.0
    )
    max_scan_lead: float = setting(
        0.1, "Scans stamped more than this in the future are dropped, s.", low=0.0, high=10.0
    )


@dataclass
class _Track:
    """A small cluster followed over scans: identity, position, velocity, where first seen."""

    ident: str
    x: float
    y: float
    vx: float
    vy: float
    t: float
    x0: float
    y0: float
    t0: float
    points0: FloatArray
    own: np.ndarray
    moving: bool = False
    rest_t: float = 0.0
    rest_x: float = 0.0
    rest_y: float = 0.0


class WorldModel:
    """
    Scans and a map in, obstacles of the protocol out (see the module docstring).

    ``counters`` counts what was dropped and why (``scan_refused``, ``scan_stale``,
    ``scan_future``, ``scan_no_pose``, ``beams_thinned``, ``map_refused``).
    """

    def __init__(self, config: Optional[WorldModelConfig] = None):
        self.config = config or WorldModelConfig()
        self.memory: Dict[int, int] = {}
        self.tracks: List[_Track] = []
        self.mover_obs: List[ObstacleObservation] = []
        self._fans: Deque[Tuple[float, RayFan]] = deque(maxlen=self.config.free_memory)
        self.map_points: Optional[PointSetObstacle] = None
        #: The map's extent in the planning frame (None: no map).
        self.map_extent: Optional[Workspace] = None
        self._static: Optional[PointSetObstacle] = None
        self._static_dirty = False
        self._next_id = 0
        self.counters: Dict[str, int] = {}
        self.scans = 0
        self.last_reason = ""

    # ------------------------------------------------------------------ inputs
    def add_scan(
        self, scan: LaserScan, sensor_pose: Optional[Pose], now: float,
        max_beams: int = MAX_BEAMS,
    ) -> bool:
        """
        Take one scan seen from ``sensor_pose`` (world x, y, yaw at its stamp).

        Returns False (and counts why in ``counters``, the reason in ``last_reason``) when the
        scan is refused: inconsistent, too old or in the future against ``now``, or without a
        pose. Nothing established before is changed then.
        """
        cfg = self.config
        reason = check_scan(scan)
        if reason is not None:
            return self._refuse("scan_refused", reason)
        if scan.stamp < now - cfg.max_scan_age:
            return self._refuse("scan_stale", f"stamp {now - scan.stamp:.2f} s old")
        if scan.stamp > now + cfg.max_scan_lead:
            return self._refuse("scan_future", f"stamp {scan.stamp - now:.2f} s ahead")
        if sensor_pose is None or not all(math.isfinite(v) for v in sensor_pose):
            return self._refuse("scan_no_pose", "no odometry pose at the scan's stamp")
        scan, thinned = bounded(scan, max_beams)
        if thinned:
            self._count("beams_thinned", thinned)
        hits, ranges, beams, free_ends = beam_points(scan, sensor_pose)
        origin = np.array(sensor_pose[:2], dtype=float)
        hit_keys = self._keys(hits)
        free_keys = self._free_cells(origin, free_ends, hit_keys)
        fan = ray_fan(scan, sensor_pose)
        movers, structure = self._classify(hits, ranges, beams, scan, origin, fan)
        self._carve(free_keys)
        self._add_hits(self._keys(structure))
        self._forget(origin)
        self._fans.append((scan.stamp, fan))
        self.scans += 1
        return True

    def set_map(
        self, grid: OccupancyGrid, offset: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    ) -> bool:
        """Take a map (replacing the previous one); False, counted, when it is refused."""
        reason = check_grid(grid)
        if reason is not None:
            return self._refuse("map_refused", reason)
        centres = occupied_centres(
            grid, self.config.map_threshold, self.config.unknown_occupied, offset
        )
        self.map_points = map_obstacle(centres, grid.resolution) if len(centres) else None
        self.map_extent = extent_of(grid, offset)
        return True

    def clear(self) -> None:
        """Forget the scan memory and the movers (the map is kept)."""
        self.memory.clear()
        self.tracks = []
        self.mover_obs = []
        self._fans.clear()
        self._static = None
        self._static_dirty = False

    # ----------------------------------------------------------------- outputs
    def observations(self, now: float) -> List[ObstacleObservation]:
        """Return the movers of the last scan and the static sets, stamped ``now``."""
        out = list(self.mover_obs)
        static = self.static_points()
        for shape in (static, self.map_points):
            if shape is not None:
                out.append(_as_observation(shape, now))
        return out

    @property
    def fans(self) -> Tuple[RayFan, ...]:
        """Return the free-space evidence of the last scans (``free_memory`` of them)."""
        return tuple(f for _, f in self._fans)

    def static_points(self) -> Optional[PointSetObstacle]:
        """Return the static scan memory as one point set (None when empty)."""
        if self._static_dirty:
            cells = np.array([k for k, n in self.memory.items() if n >= self.config.static_hits],
                             dtype=np.int64)
            if len(cells):
                centres = (_decode(cells) + 0.5) * self.config.cell
                self._static = PointSetObstacle(
                    centres, self.config.cell / math.sqrt(2.0), ident="scan:static"
                )
            else:
                self._static = None
            self._static_dirty = False
        return self._static

    # --------------------------------------------------------------- internals
    def _keys(self, points: FloatArray) -> np.ndarray:
        """Return the unique memory keys of the cells of ``points``."""
        if not len(points):
            return np.zeros(0, dtype=np.int64)
        return np.unique(_encode(np.floor(points / self.config.cell).astype(np.int64)))

    def _free_cells(
        self, origin: FloatArray, ends: FloatArray, hit_keys: np.ndarray
    ) -> np.ndarray:
        """
        Return the keys of the cells the free stretches of the beams pass through.

        Cells with a return in the same scan are not free: at grazing incidence the rays to a
        wall pass through the cells of the wall's other returns.
        """
        empty = np.zeros(0, dtype=np.int64)
        if not len(ends):
            return empty
        cell = self.config.cell
        delta = ends - origin
        length = np.hypot(*delta.T)
        # Stop a cell short of the return, so a surface never carves itself.
        usable = np.maximum(length - 1.5 * cell, 0.0)
        steps = int(math.ceil(float(usable.max()) / (0.5 * cell))) if len(usable) else 0
        if steps <= 0:
            return empty
        frac = np.linspace(0.0, 1.0, steps + 1)
        unit = delta / np.maximum(length, 1e-9)[:, None]
        samples = origin + unit[:, None, :] * (usable[:, None, None] * frac[None, :, None])
        return np.setdiff1d(self._keys(samples.reshape(-1, 2)), hit_keys, assume_unique=True)

    def _carve(self, keys: np.ndarray) -> None:
        """Take a hit from every memory cell seen free (dropping cells at zero)."""
        if not self.memory or not len(keys):
            return
        known = np.fromiter(self.memory.keys(), dtype=np.int64, count=len(self.memory))
        for key in known[np.isin(known, keys)]:
            k = int(key)
            count = self.memory[k] - 1
            if count <= 0:
                del self.memory[k]
            else:
                self.memory[k] = count
            self._static_dirty = True

    def _add_hits(self, keys: np.ndarray) -> None:
        """Give every cell with a return one more hit (once per scan)."""
        if not len(keys):
            return
        cap = self.config.max_hits
        for key in keys:
            k = int(key)
            self.memory[k] = min(self.memory.get(k, 0) + 1, cap)
        self._static_dirty = True

    def _forget(self, origin: FloatArray) -> None:
        """Drop memory cells beyond ``memory_radius``, then the farthest over the cap."""
        cfg = self.config
        if not self.memory:
            return
        keys = np.fromiter(self.memory.keys(), dtype=np.int64, count=len(self.memory))
        centres = (_decode(keys) + 0.5) * cfg.cell
        dist = np.hypot(*(centres - origin).T)
        drop = dist > cfg.memory_radius
        if len(keys) - int(drop.sum()) > cfg.max_static_cells:
            order = np.argsort(dist)
            drop[order[cfg.max_static_cells:]] = True
        if drop.any():
            for key in keys[drop]:
                del self.memory[int(key)]
            self._static_dirty = True

    def _classify(
        self, hits: FloatArray, ranges: FloatArray, beams: FloatArray, scan: LaserScan,
        origin: FloatArray, fan: RayFan,
    ) -> Tuple[List[Cluster], FloatArray]:
        """
        Split the returns into mover circles and static structure.

        Every cluster no wider than ``max_mover_size`` is followed over scans (Hungarian
        association within ``gate``). It is a mover once it has moved ``min_motion`` from
        where it was first seen *and* left free space behind (``min_vacated`` of its first
        returns were seen through since: the centre of a piece of wall shifts with the
        viewpoint, but the wall stays where it was), or when most of its returns lie where one
        of the last ``free_memory`` scans saw through (it came into known free space: an
        approaching body is a mover at its first return there; :mod:`.visibility`); a mover
        stays one while it is followed, unless it is matched to established structure (most of
        its cells static memory that it did not lay down itself: a mover leaving past a door
        jamb does not hand its track to the jamb), or until it has stood still for
        ``rest_time``. Everything else -- walls, posts, new structure coming into view -- is
        structure at once.
        """
        cfg = self.config
        clusters = segment(hits, ranges, beams, scan.angle_increment, cfg.incidence,
                           cfg.range_noise)
        past = [f for _, f in self._fans]
        small: List[Cluster] = []
        structure = []
        for points in clusters:
            circle = fit_circle(points, cfg.range_noise, origin)
            if circle.extent > cfg.max_mover_size or len(points) < cfg.min_cluster_points:
                structure.append(points)
            else:
                small.append(circle)
        matched = dict(self._matches(small, scan.stamp))
        entered = self._entered_free_space(small, past)
        tracks: List[_Track] = []
        movers: List[Cluster] = []
        self.mover_obs = []
        for i, circle in enumerate(small):
            old = self.tracks[matched[i]] if i in matched else None
            track = self._follow(old, circle, scan.stamp)
            displaced = (math.hypot(track.x - track.x0, track.y - track.y0) > cfg.min_motion
                         and self._vacated(track, fan))
            keys = self._keys(circle.points)
            structure_there = self._mostly_static(keys, track.own)
            track.moving = (track.moving or displaced or bool(entered[i])) and not structure_there
            tracks.append(track)
            self._settle(track, circle)
            if not track.moving:
                track.own = np.union1d(track.own, keys)[-OWN_CELLS:]
            if track.moving:
                movers.append(circle)
                self.mover_obs.append(ObstacleObservation(
                    track.ident, circle.x, circle.y, circle.radius, scan.stamp))
            else:
                structure.append(circle.points)
        self.tracks = tracks
        points = np.vstack(structure) if structure else np.zeros((0, 2))
        return movers, points

    def _entered_free_space(self, circles: List[Cluster], past: List[RayFan]) -> np.ndarray:
        """Return, per circle, whether most of its returns lie where a past scan saw through."""
        if not circles or not past:
            return np.zeros(len(circles), dtype=bool)
        sizes = [len(c.points) for c in circles]
        owner = np.repeat(np.arange(len(circles)), sizes)
        inside = seen_through(np.vstack([c.points for c in circles]), past,
                              self.config.free_margin, self.config.bearing_noise)
        free = np.bincount(owner, weights=inside, minlength=len(circles))
        return 2 * free >= np.array(sizes)

    def _follow(self, old: Optional[_Track], circle: Cluster, stamp: float) -> _Track:
        """Return the track of ``circle``: ``old`` moved on, or a new one."""
        if old is None:
            ident = f"scan:{self._next_id}"
            self._next_id += 1
            step = max(1, len(circle.points) // FIRST_POINTS)
            return _Track(ident, circle.x, circle.y, 0.0, 0.0, stamp, circle.x, circle.y,
                          stamp, circle.points[::step], np.zeros(0, dtype=np.int64), False,
                          stamp, circle.x, circle.y)
        dt = stamp - old.t
        vx, vy = ((circle.x - old.x) / dt, (circle.y - old.y) / dt) if dt > 1e-6 else (0.0, 0.0)
        return _Track(old.ident, circle.x, circle.y, vx, vy, stamp, old.x0, old.y0, old.t0,
                      old.points0, old.own, old.moving, old.rest_t, old.rest_x, old.rest_y)

    def _settle(self, track: _Track, circle: Cluster) -> None:
        """
        Demote a mover that stood still for ``rest_time``; it starts over from where it stands.

        The place it last moved ``min_motion`` from is kept; past ``rest_time`` there, the track
        is structure again, with this scan as its first sight (it needs new evidence to be a
        mover: moving away and leaving free space behind).
        """
        cfg = self.config
        if not track.moving or math.hypot(track.x - track.rest_x,
                                          track.y - track.rest_y) > cfg.min_motion:
            track.rest_t, track.rest_x, track.rest_y = track.t, track.x, track.y
            return
        if track.t - track.rest_t > cfg.rest_time:
            step = max(1, len(circle.points) // FIRST_POINTS)
            track.moving = False
            track.x0, track.y0, track.t0 = track.x, track.y, track.t
            track.points0 = circle.points[::step]
            track.rest_t, track.rest_x, track.rest_y = track.t, track.x, track.y

    def _vacated(self, track: _Track, fan: RayFan) -> bool:
        """Whether ``min_vacated`` of the first returns of ``track`` were seen through since."""
        since = [f for t, f in self._fans if t > track.t0] + [fan]
        through = seen_through(track.points0, since, self.config.free_margin,
                               self.config.bearing_noise)
        return bool(len(through) and through.mean() >= self.config.min_vacated)

    def _mostly_static(self, keys: np.ndarray, own: np.ndarray) -> bool:
        """
        Whether at least half of the cells ``keys`` are static memory laid down by others.

        Cells in ``own`` (what this track deposited while it stood still as structure) do not
        count: a person who stood, then walks off slowly, still overlaps their own footprint.
        """
        need = self.config.static_hits
        static = sum(1 for k in keys if self.memory.get(int(k), 0) >= need)
        if len(own):
            static -= sum(1 for k in np.intersect1d(keys, own)
                          if self.memory.get(int(k), 0) >= need)
        return 2 * static >= len(keys) > 0

    def _matches(self, circles: List[Cluster], stamp: float) -> List[Tuple[int, int]]:
        """
        Return ``(circle, previous mover)`` index pairs matched within ``gate``.

        Hungarian assignment on the distance of each circle to each mover's predicted
        position.
        """
        if not circles or not self.tracks:
            return []
        centres = np.array([[c.x, c.y] for c in circles])
        dt = np.array([max(stamp - m.t, 0.0) for m in self.tracks])
        predicted = np.array([[m.x + m.vx * d, m.y + m.vy * d]
                              for m, d in zip(self.tracks, dt)])
        cost = np.hypot(*(centres[:, None, :] - predicted[None, :, :]).transpose(2, 0, 1))
        rows, cols = linear_sum_assignment(cost)
        return [(int(i), int(j)) for i, j in zip(rows, cols) if cost[i, j] <= self.config.gate]

    def _refuse(self, counter: str, reason: str) -> bool:
        """Count a refused input and remember why."""
        self._count(counter)
        self.last_reason = reason
        return False

    def _count(self, counter: str, amount: int = 1) -> None:
        """Increment a counter."""
        self.counters[counter] = self.counters.get(counter, 0) + amount


def _as_observation(shape: PointSetObstacle, now: float) -> ObstacleObservation:
    """Return a static point set as an observation (its bounding circle, the set as shape)."""
    pts = np.asarray(shape.points, dtype=float).reshape(-1, 2)
    centre = pts.mean(axis=0)
    radius = float(np.max(np.hypot(*(pts - centre).T))) + shape.radius + 1e-6
    return ObstacleObservation(shape.ident, float(centre[0]), float(centre[1]), radius, now,
                               shape)


def _encode(cells: np.ndarray) -> np.ndarray:
    """Return one int64 key per integer cell ``(n, 2)``."""
    return ((cells[:, 0] + _BIAS) << _SHIFT) | (cells[:, 1] + _BIAS)


def _decode(keys: np.ndarray) -> FloatArray:
    """Return the integer cells ``(n, 2)`` of keys (as floats)."""
    ix = (keys >> _SHIFT) - _BIAS
    iy = (keys & ((1 << _SHIFT) - 1)) - _BIAS
    return np.stack([ix, iy], axis=1).astype(float)
