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
Scan segmentation into clusters, and the circle of each cluster.

:func:`segment` is the adaptive breakpoint detector (Borges and Aldon, 2004), as the
``obstacle_detector`` package uses: consecutive returns belong to one cluster unless their gap
exceeds ``r sin(dphi) / sin(lambda - dphi) + 3 sigma``, which grows with the range ``r`` (the
spacing of returns on a surface seen at the incidence ``lambda`` from ``dphi`` apart), so
far-away surfaces are not shredded and near ones are not fused. :func:`fit_circle` gives a
cluster's enclosing circle: centroid, and the largest distance from it plus the noise.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import List, Optional, Tuple

import numpy as np

from ..core.datatypes import FloatArray


@dataclass(frozen=True)
class Cluster:
    """One cluster of consecutive returns (world positions) and its circle."""

    points: FloatArray
    x: float
    y: float
    radius: float

    @property
    def extent(self) -> float:
        """Return the diameter of the enclosing circle, m."""
        return 2.0 * self.radius


def segment(
    hits: FloatArray,
    ranges: FloatArray,
    beams: FloatArray,
    angle_increment: float,
    incidence: float = math.radians(10.0),
    noise: float = 0.01,
    max_gap_beams: int = 3,
) -> List[FloatArray]:
    """
    Return the clusters of ``hits`` (in beam order), each an ``(n, 2)`` array.

    Parameters
    ----------
    hits, ranges, beams
        Returns, their ranges and beam indices (see :func:`~.scan.beam_points`).
    angle_increment
        Angle between beams, rad.
    incidence
        The breakpoint detector's ``lambda``: the most grazing incidence of a surface still
        seen as continuous, rad.
    noise
        Range noise, m (``3 sigma`` is added to the threshold).
    max_gap_beams
        Invalid beams that may separate two returns of one cluster.

    """
    n = len(hits)
    if n == 0:
        return []
    if n == 1:
        return [hits.copy()]
    dphi = angle_increment * np.maximum(np.diff(beams), 1)
    threshold = ranges[:-1] * np.sin(dphi) / np.sin(max(incidence - float(angle_increment),
                                                        1e-3)) + 3.0 * noise
    gap = np.hypot(*np.diff(hits, axis=0).T)
    breaks = (gap > threshold) | (np.diff(beams) > max_gap_beams + 1)
    cuts = np.flatnonzero(breaks) + 1
    return [c for c in np.split(hits, cuts) if len(c)]


def fit_circle(
    points: FloatArray, noise: float = 0.01, sensor: Optional[FloatArray] = None
) -> Cluster:
    """
    Return the cluster with its enclosing circle.

    A laser sees the near side of a body only, so the centroid of the returns lies in front of
    the body's centre. With three returns or more, an algebraic least-squares circle (Kasa's
    fit) gives the centre when it lies behind the returns as seen from ``sensor`` and its
    radius is plausible (at most the cluster's width); otherwise the centroid is moved away
    from the sensor by 2/pi of the cluster's half-width (a disc seen from one side) and the
    radius grows by the rest of it. The radius covers every return and the fitted circle, plus
    ``noise``.
    """
    centroid = points.mean(axis=0)
    half_width = float(np.max(np.hypot(*(points - centroid).T)))
    centre, fitted = centroid, 0.0
    away = None
    if sensor is not None:
        direction = centroid - np.asarray(sensor, dtype=float)
        norm = float(np.hypot(*direction))
        if norm > 1e-9:
            away = direction / norm
    circle = _kasa(points) if len(points) >= 3 else None
    if circle is not None and away is not None:
        c, r = circle
        behind = float(np.dot(c - centroid, away)) >= -noise
        if behind and r <= 2.0 * half_width + 3.0 * noise:
            centre, fitted = c, r
    slack = 0.0
    if fitted == 0.0 and away is not None:
        centre = centroid + (2.0 / math.pi) * half_width * away
        slack = (1.0 - 2.0 / math.pi) * half_width  # the unseen far side, conservatively
    radius = max(float(np.max(np.hypot(*(points - centre).T))) + slack, fitted) + noise
    return Cluster(points, float(centre[0]), float(centre[1]), max(radius, noise))


def _kasa(points: FloatArray) -> Optional[Tuple[FloatArray, float]]:
    """Return the least-squares circle ``(centre, radius)`` through ``points`` (or None)."""
    a = np.column_stack([2.0 * points, np.ones(len(points))])
    b = np.einsum("ij,ij->i", points, points)
    try:
        sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    except np.linalg.LinAlgError:
        return None
    r2 = sol[2] + sol[0] ** 2 + sol[1] ** 2
    if not np.isfinite(r2) or r2 <= 0.0:
        return None
    return sol[:2], float(math.sqrt(r2))
