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
Queries on sets of obstacles of any shape: clearance, containment, sensing, relevance.

Circles are handled as one vectorised batch; every other shape answers through the
:class:`~ugv_ps_planner.obstacles.base.Obstacle` protocol. :func:`in_sensing_range` and
:func:`select_relevant` pick what the optimiser's fixed number of slots should hold.
"""

from __future__ import annotations

import math
from typing import Iterable, List, Protocol, Sequence, Tuple

import numpy as np

from .base import Obstacle
from .circle import circle_arrays, CircleObstacle, inflation_matrix
from ..core.datatypes import FloatArray


def surface_clearance(
    positions: FloatArray,
    times: FloatArray,
    obstacles: Sequence[Obstacle],
    vehicle_radius: float,
    inflated: bool = False,
) -> FloatArray:
    """
    Surface-to-surface clearance of the vehicle at ``positions`` (at ``times``) per obstacle.

    Returns shape ``(len(times), len(obstacles))``: distance to each obstacle's surface minus
    the vehicle radius. With ``inflated`` the predicted growth of uncertain tracks counts.
    """
    times = np.atleast_1d(np.asarray(times, dtype=float))
    positions = np.asarray(positions, dtype=float)
    if not len(obstacles):
        return np.full((len(times), 0), np.inf)
    out = np.empty((len(times), len(obstacles)))
    circles = [i for i, o in enumerate(obstacles) if isinstance(o, CircleObstacle)]
    if circles:
        c = circle_arrays([obstacles[i] for i in circles])
        t = times[:, None]
        dx = positions[:, 0:1] - (c[:, 0] + c[:, 2] * t)
        dy = positions[:, 1:2] - (c[:, 1] + c[:, 3] * t)
        radius = c[:, 4] + (
            inflation_matrix(times, c[:, 5], c[:, 6], c[:, 7], c[:, 8]) if inflated else 0.0
        )
        out[:, circles] = np.hypot(dx, dy) - radius
    for i, ob in enumerate(obstacles):
        if not isinstance(ob, CircleObstacle):
            out[:, i] = ob.clearance(positions, times, inflated)
    return out - vehicle_radius


def closing_rates(
    obstacles: Sequence[Obstacle], inflated: bool = False, duration: float = math.inf
) -> FloatArray:
    """
    Return, per obstacle, a bound on how fast its surface can move within ``duration``: m/s.

    A circle moves at its velocity and, ``inflated``, grows at most as fast as its reach
    does (the saturation only slows it): ``growth + accel min(duration, reach_time)``.
    Every other shape is static.
    """
    out = np.zeros(len(obstacles))
    for i, ob in enumerate(obstacles):
        if isinstance(ob, CircleObstacle):
            grow = ob.growth + ob.accel * min(duration, ob.reach_time) if ob.accel else ob.growth
            out[i] = math.hypot(ob.vx, ob.vy) + (grow if inflated else 0.0)
    return out


def interval_bounds(
    gaps: FloatArray, times: FloatArray, speeds: FloatArray, rates: FloatArray
) -> FloatArray:
    """
    Return a guaranteed lower bound of the clearance on each interval between samples.

    ``gaps`` (samples x obstacles) is the clearance at ``times``; ``speeds`` bounds the
    vehicle's speed on each interval and ``rates`` each obstacle's (:func:`closing_rates`).
    The clearance to an obstacle changes at most at their sum ``L``, so on an interval of
    length ``dt`` it stays above the meeting point of the two cones from its ends,
    ``(g_i + g_{i+1} - L dt) / 2``: the minimum cannot fall between samples unseen, whatever
    the relative speed. Shape ``(samples - 1,)``, the minimum over the obstacles.
    """
    g = np.asarray(gaps, dtype=float)
    dt = np.diff(np.asarray(times, dtype=float))[:, None]
    lip = np.asarray(speeds, dtype=float)[:, None] + np.asarray(rates, dtype=float)[None, :]
    between = 0.5 * (g[:-1] + g[1:] - lip * dt)
    return np.minimum(between, np.minimum(g[:-1], g[1:])).min(axis=1)


def certified_minimum(
    gaps: FloatArray, times: FloatArray, speeds: FloatArray, rates: FloatArray
) -> float:
    """Return a guaranteed lower bound of the clearance over all samples and intervals."""
    g = np.asarray(gaps, dtype=float)
    if g.size == 0:
        return math.inf
    if len(g) < 2:
        return float(g.min())
    return float(interval_bounds(g, times, speeds, rates).min())


def min_clearance(
    positions: FloatArray,
    times: FloatArray,
    obstacles: Iterable[Obstacle],
    vehicle_radius: float,
) -> float:
    """Minimum surface clearance over all times and obstacles (``inf`` with no obstacles)."""
    obs: List[Obstacle] = list(obstacles)
    if not obs:
        return float("inf")
    return float(surface_clearance(positions, times, obs, vehicle_radius).min())


def point_in_obstacle(
    x: float, y: float, obstacles: Iterable[Obstacle], clearance: float = 0.0, t: float = 0.0
) -> Tuple[bool, int]:
    """
    Return ``(inside, index)`` for the first obstacle holding the point at time ``t``.

    An obstacle holds the point when it contains it grown by ``clearance``. The result is
    ``(False, -1)`` when no obstacle does.
    """
    for i, ob in enumerate(obstacles):
        if ob.contains(x, y, clearance, t):
            return True, i
    return False, -1


class ObstacleObservationLike(Protocol):
    """
    Anything with ``ident, x, y, radius, stamp``.

    See :class:`~ugv_ps_planner.core.datatypes.ObstacleObservation`.
    """

    ident: str
    x: float
    y: float
    radius: float
    stamp: float


def in_sensing_range(
    observations: Iterable[ObstacleObservationLike], x: float, y: float, sensing_range: float
) -> List:
    """Observations whose (bounding) circle reaches within ``sensing_range`` of ``(x, y)``."""
    return [o for o in observations if math.hypot(o.x - x, o.y - y) - o.radius <= sensing_range]


def closest_approach(
    obstacles: Sequence[Obstacle],
    path_times: FloatArray,
    path_xy: FloatArray,
    vehicle_radius: float,
) -> Tuple[FloatArray, FloatArray]:
    """Per obstacle, the smallest surface gap to a path sampled at ``path_times`` and its time."""
    if not len(obstacles):
        return np.zeros(0), np.zeros(0)
    gaps = surface_clearance(path_xy, path_times, obstacles, vehicle_radius, inflated=True)
    k = np.argmin(gaps, axis=0)
    return gaps[k, np.arange(gaps.shape[1])], np.asarray(path_times, dtype=float)[k]


def select_relevant(
    obstacles: Sequence[Obstacle],
    path_times: FloatArray,
    path_xy: FloatArray,
    count: int,
    vehicle_radius: float,
    time_weight: float = 0.5,
) -> List[Obstacle]:
    """
    Return the ``count`` obstacles that matter most along a predicted vehicle path.

    For each obstacle, the closest approach between its prediction and the path (sampled at
    ``path_times``) gives a surface gap ``g`` and a time ``t*``; the score ``g + time_weight t*``
    ranks near and imminent obstacles first (``time_weight`` in m/s trades distance for time).
    """
    if len(obstacles) <= count:
        return list(obstacles)
    gaps, when = closest_approach(obstacles, path_times, path_xy, vehicle_radius)
    order = np.argsort(gaps + time_weight * when, kind="stable")[:count]
    return [obstacles[i] for i in order]
