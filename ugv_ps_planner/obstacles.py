"""Circular obstacles and their constant-velocity prediction.

An obstacle is a circle of ``radius`` whose centre moves as ``(x + vx t, y + vy t)`` from the time
it was described (``t = 0``). ``growth`` inflates the predicted radius linearly with prediction
time, ``radius + growth t``, to cover velocity uncertainty.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, List, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CircleObstacle:
    """A circle moving at constant velocity.

    Attributes
    ----------
    x, y : float
        Centre at ``t = 0``, m.
    radius : float
        Radius, m (> 0).
    vx, vy : float
        Velocity, m/s (zero for a static obstacle).
    growth : float
        Radius growth with prediction time, m/s (>= 0).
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

    def __post_init__(self) -> None:
        for name in ("x", "y", "radius", "vx", "vy", "growth"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"obstacle {name} must be finite, got {value!r}")
        if self.radius <= 0:
            raise ValueError(f"obstacle radius must be > 0, got {self.radius}")
        if self.growth < 0:
            raise ValueError(f"obstacle growth must be >= 0, got {self.growth}")

    @property
    def moving(self) -> bool:
        """True when the velocity is non-zero."""
        return self.vx != 0.0 or self.vy != 0.0

    def position(self, t: ArrayLike) -> FloatArray:
        """Centre at times ``t``: shape ``(len(t), 2)``."""
        times = np.atleast_1d(np.asarray(t, dtype=float))
        return np.stack([self.x + self.vx * times, self.y + self.vy * times], axis=-1)

    def radius_at(self, t: ArrayLike) -> FloatArray:
        """Predicted (inflated) radius at times ``t``."""
        return self.radius + self.growth * np.atleast_1d(np.asarray(t, dtype=float))

    def shifted(self, dt: float) -> "CircleObstacle":
        """The same obstacle described ``dt`` seconds later (its prediction re-based)."""
        return CircleObstacle(
            self.x + self.vx * dt,
            self.y + self.vy * dt,
            self.radius + self.growth * max(dt, 0.0),
            self.vx,
            self.vy,
            self.growth,
            self.ident,
        )


def surface_clearance(
    positions: FloatArray,
    times: FloatArray,
    obstacles: Sequence[CircleObstacle],
    vehicle_radius: float,
    inflated: bool = False,
) -> FloatArray:
    """Surface-to-surface clearance of the vehicle at ``positions`` (at ``times``) per obstacle.

    Returns shape ``(len(times), len(obstacles))``: centre distance minus both radii. With
    ``inflated`` the predicted radius includes ``growth``.
    """
    if not obstacles:
        return np.full((len(times), 0), np.inf)
    cols = []
    for ob in obstacles:
        centre = ob.position(times)
        radius = ob.radius_at(times) if inflated else np.full(len(times), ob.radius)
        cols.append(np.hypot(*(positions[:, :2] - centre).T) - radius - vehicle_radius)
    return np.stack(cols, axis=1)


def min_clearance(
    positions: FloatArray,
    times: FloatArray,
    obstacles: Iterable[CircleObstacle],
    vehicle_radius: float,
) -> float:
    """Minimum surface clearance over all times and obstacles (``inf`` with no obstacles)."""
    obs: List[CircleObstacle] = list(obstacles)
    if not obs:
        return float("inf")
    return float(surface_clearance(positions, times, obs, vehicle_radius).min())


def point_in_obstacle(
    x: float, y: float, obstacles: Iterable[CircleObstacle], clearance: float = 0.0, t: float = 0.0
) -> Tuple[bool, int]:
    """Return ``(inside, index)`` for the first obstacle whose circle (grown by ``clearance``) holds
    the point at time ``t``; ``(False, -1)`` otherwise."""
    for i, ob in enumerate(obstacles):
        cx, cy = ob.position(t)[0]
        if math.hypot(x - cx, y - cy) < ob.radius + clearance:
            return True, i
    return False, -1
