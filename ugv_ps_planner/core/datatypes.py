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
Plain data shared by every layer: state estimates, obstacle observations, goals, workspace.

``FloatArray`` is the one array alias of the package. States refer to the planning reference
point (:mod:`ugv_ps_planner.models.vehicle`). Nothing here imports CasADi or rclpy.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Optional

import numpy as np
from numpy.typing import NDArray

from .settings import setting, validate_settings

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class StateEstimate:
    """A time-stamped estimate of the vehicle state ``(x, y, yaw, v, omega)``."""

    t: float
    x: float
    y: float
    yaw: float
    v: float = 0.0
    omega: float = 0.0

    def vector(self) -> FloatArray:
        """Return the state as ``[x, y, yaw, v, omega]``."""
        return np.array([self.x, self.y, self.yaw, self.v, self.omega], dtype=float)

    def is_finite(self) -> bool:
        """Return True when every field is a finite number."""
        return all(
            math.isfinite(v) for v in (self.t, self.x, self.y, self.yaw, self.v, self.omega)
        )


@dataclass(frozen=True)
class ObstacleObservation:
    """
    One sighting of an obstacle: identity, centre, radius and time stamp.

    A moving obstacle is seen as a circle (centre and radius; the tracker estimates its
    motion). A static obstacle of another shape (a convex polygon from a map, a wall from a
    scan) also carries the shape itself in ``shape``: an object of the obstacle protocol
    (:class:`ugv_ps_planner.obstacles.base.Obstacle`), validated when it was built, that the
    tracker keeps as it is. ``x, y, radius`` are then its bounding circle (what the sensing
    range and the relevance ranking use).
    """

    ident: str
    x: float
    y: float
    radius: float
    stamp: float
    shape: Optional[Any] = None

    def is_valid(self) -> bool:
        """Return True when finite, with a positive radius."""
        finite = all(math.isfinite(v) for v in (self.x, self.y, self.radius, self.stamp))
        return finite and self.radius > 0


@dataclass(frozen=True)
class Goal:
    """A goal pose with terminal speed and yaw rate (rest by default)."""

    x: float
    y: float
    yaw: float
    v: float = 0.0
    omega: float = 0.0

    def state(self) -> FloatArray:
        """Return the goal as a state vector ``(x, y, yaw, v, omega)``."""
        return np.array([self.x, self.y, self.yaw, self.v, self.omega], dtype=float)


#: The largest |coordinate| a workspace may have (the range of ``bounds.*``), m.
COORDINATE_RANGE = 1e6


@dataclass
class Workspace:
    """Axis-aligned bounds of the reference point, m (see the field metadata)."""

    x_min: float = setting(
        -50.0, "Lower x bound of the reference point, m (a fixed box: see workspace.mode).",
        low=-COORDINATE_RANGE, high=COORDINATE_RANGE,
    )
    x_max: float = setting(
        50.0, "Upper x bound of the reference point, m (a fixed box: see workspace.mode).",
        low=-COORDINATE_RANGE, high=COORDINATE_RANGE,
    )
    y_min: float = setting(
        -50.0, "Lower y bound of the reference point, m (a fixed box: see workspace.mode).",
        low=-COORDINATE_RANGE, high=COORDINATE_RANGE,
    )
    y_max: float = setting(
        50.0, "Upper y bound of the reference point, m (a fixed box: see workspace.mode).",
        low=-COORDINATE_RANGE, high=COORDINATE_RANGE,
    )

    def __post_init__(self) -> None:
        validate_settings(self, "bounds.")
        if not (self.x_min < self.x_max and self.y_min < self.y_max):
            raise ValueError(
                "bounds: x_min < x_max and y_min < y_max are required, got "
                f"x [{self.x_min}, {self.x_max}], y [{self.y_min}, {self.y_max}]"
            )

    @classmethod
    def spanning(cls, points: FloatArray, pad: float = 0.0) -> "Workspace":
        """
        Return the box of ``points`` (n x 2) grown by ``pad``, cut to ``COORDINATE_RANGE``.

        Points that are valid themselves (|coordinate| up to the range) near its edge would
        otherwise give a box no workspace may have: a fuzzed goal at 999 990 m made the goal
        callback raise on its window (goal +- 20 m).
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        lo = np.maximum(pts.min(axis=0) - pad, -COORDINATE_RANGE)
        hi = np.minimum(pts.max(axis=0) + pad, COORDINATE_RANGE)
        return cls(float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))

    def contains(self, x: float, y: float, pad: float = 0.0) -> bool:
        """Return True when ``(x, y)`` lies inside, at least ``pad`` from the edges."""
        return (
            self.x_min + pad <= x <= self.x_max - pad and self.y_min + pad <= y <= self.y_max - pad
        )
