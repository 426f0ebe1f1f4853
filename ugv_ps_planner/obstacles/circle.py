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
Circular obstacles: constant-velocity prediction, tracking, sensing range, relevance.

An obstacle is a circle of ``radius`` whose centre moves as ``(x + vx t, y + vy t)`` from the time
it was described (``t = 0``). ``growth`` inflates the predicted radius with prediction time to
cover velocity uncertainty, saturating at ``growth_cap``: ``radius + cap tanh(growth t / cap)``
(linear, ``radius + growth t``, with an infinite cap). Without the cap a long horizon would see a
barely-tracked obstacle swell to many metres.

:class:`ObstacleTracker` turns position-only observations into such predictions with one
constant-velocity Kalman filter per identity; :func:`in_sensing_range` and
:func:`select_relevant` pick what the optimiser's fixed number of slots should hold.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..core.datatypes import FloatArray


@dataclass(frozen=True)
class CircleObstacle:
    """
    A circle moving at constant velocity.

    Attributes
    ----------
    x, y : float
        Centre at ``t = 0``, m.
    radius : float
        Radius, m (> 0).
    vx, vy : float
        Velocity, m/s (zero for a static obstacle).
    growth : float
        Initial rate of radius growth with prediction time, m/s (>= 0).
    growth_cap : float
        Largest inflation, m (> 0; ``inf`` for linear growth).
    ident : str
        Track identity (free text).

    """

    x: float
    y: float
    radius: float
    vx: float = 0.0
    vy: float = 0.0
    growth: float = 0.0
    ident: str = ""
    growth_cap: float = math.inf

    def __post_init__(self) -> None:
        for name in ("x", "y", "radius", "vx", "vy", "growth"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"obstacle {name} must be finite, got {value!r}")
        if self.radius <= 0:
            raise ValueError(f"obstacle radius must be > 0, got {self.radius}")
        if self.growth < 0:
            raise ValueError(f"obstacle growth must be >= 0, got {self.growth}")
        if not self.growth_cap > 0:
            raise ValueError(f"obstacle growth_cap must be > 0, got {self.growth_cap}")

    @property
    def moving(self) -> bool:
        """Return True when the velocity is non-zero."""
        return self.vx != 0.0 or self.vy != 0.0

    def position(self, t: ArrayLike) -> FloatArray:
        """Centre at times ``t``: shape ``(len(t), 2)``."""
        times = np.atleast_1d(np.asarray(t, dtype=float))
        return np.stack([self.x + self.vx * times, self.y + self.vy * times], axis=-1)

    def radius_at(self, t: ArrayLike) -> FloatArray:
        """Predicted (inflated) radius at times ``t``."""
        times = np.atleast_1d(np.asarray(t, dtype=float))
        return self.radius + inflation(times, self.growth, self.growth_cap)

    def shifted(self, dt: float) -> "CircleObstacle":
        """Return the same obstacle described ``dt`` seconds later (its prediction re-based)."""
        dt = max(dt, 0.0)
        grown = float(inflation(np.array([dt]), self.growth, self.growth_cap)[0])
        cap = self.growth_cap - grown if math.isfinite(self.growth_cap) else math.inf
        # The saturating growth continues from where it is: its slope there, and what is left.
        rate = (
            self.growth
            if not math.isfinite(self.growth_cap)
            else self.growth * (1.0 - (grown / self.growth_cap) ** 2)
        )
        return CircleObstacle(
            self.x + self.vx * dt,
            self.y + self.vy * dt,
            self.radius + grown,
            self.vx,
            self.vy,
            max(rate, 0.0),
            self.ident,
            max(cap, 1e-6),
        )


def inflation(times: FloatArray, growth: float, cap: float) -> FloatArray:
    """Radius inflation ``cap tanh(growth t / cap)`` (``growth t`` when ``cap`` is infinite)."""
    if growth == 0.0:
        return np.zeros_like(times)
    if not math.isfinite(cap):
        return growth * times
    return cap * np.tanh(growth * times / cap)


def circle_arrays(obstacles: Sequence[CircleObstacle]) -> FloatArray:
    """
    Return the circles as one array, rows ``(x, y, vx, vy, radius, growth, cap)``.

    An infinite cap is kept as ``inf``.
    """
    return np.array(
        [(o.x, o.y, o.vx, o.vy, o.radius, o.growth, o.growth_cap) for o in obstacles],
        dtype=float,
    ).reshape(-1, 7)


def inflation_matrix(times: FloatArray, growth: FloatArray, cap: FloatArray) -> FloatArray:
    """:func:`inflation` for many circles at once: shape ``(len(times), len(growth))``."""
    t = np.asarray(times, dtype=float)[:, None]
    finite = np.isfinite(cap)
    safe_cap = np.where(finite, cap, 1.0)
    saturating = safe_cap * np.tanh(growth * t / safe_cap)
    return np.where(finite, saturating, growth * t)
