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
Circles: the shape of every tracked obstacle, static or moving at constant velocity.

A :class:`CircleObstacle` is a circle of ``radius`` whose centre moves as ``(x + vx t, y + vy
t)`` from the time it was described (``t = 0``). Its predicted radius grows with prediction
time to hold every position the obstacle can reach (a reachable set, not a constant-velocity
tube): ``radius + cap tanh(u(t) / cap)``, with the reach

    ``u(t) = growth t + accel t^2 / 2`` up to ``t* = reach_time``, then growing at the rate it
    had there, ``growth + accel t*``.

``growth`` covers the velocity's uncertainty, ``accel`` an acceleration the prediction does not
know (a person who stops, turns or sets off), and ``t*`` caps the reach's rate at the class's
largest speed. ``growth_cap`` saturates the inflation (linear in ``u`` with an infinite cap):
without it a long horizon would see a barely-tracked obstacle swell to many metres.

:class:`CircleSlots` is its NLP slot family: ``(x, y, vx, vy, R, growth, active, cap, accel,
t*)`` per slot, with the clearance ``|p(t) - o(t)| - R(t) >= 0``. :func:`circle_arrays` and
:func:`inflation_matrix` vectorise the geometry over many circles.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Hashable, Optional, Sequence, Tuple

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from .base import parked_position
from ..core.datatypes import FloatArray

#: Stand-in for an infinite growth cap in the NLP (tanh(g t / cap) cap = g t to 1e-9 relative).
UNCAPPED = 1.0e4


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
    accel : float
        Unknown acceleration the reach covers, m/s^2 (>= 0).
    reach_time : float
        Time after which the reach grows no faster, s (> 0; ``inf``: it keeps accelerating).

    """

    x: float
    y: float
    radius: float
    vx: float = 0.0
    vy: float = 0.0
    growth: float = 0.0
    ident: str = ""
    growth_cap: float = math.inf
    accel: float = 0.0
    reach_time: float = math.inf

    def __post_init__(self) -> None:
        for name in ("x", "y", "radius", "vx", "vy", "growth", "accel"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"obstacle {name} must be finite, got {value!r}")
        if self.radius <= 0:
            raise ValueError(f"obstacle radius must be > 0, got {self.radius}")
        if self.growth < 0:
            raise ValueError(f"obstacle growth must be >= 0, got {self.growth}")
        if not self.growth_cap > 0:
            raise ValueError(f"obstacle growth_cap must be > 0, got {self.growth_cap}")
        if self.accel < 0:
            raise ValueError(f"obstacle accel must be >= 0, got {self.accel}")
        if not self.reach_time > 0:
            raise ValueError(f"obstacle reach_time must be > 0, got {self.reach_time}")

    @property
    def reach_rate(self) -> float:
        """Return the fastest the reach grows, m/s (``inf`` when it keeps accelerating)."""
        if self.accel == 0.0:
            return self.growth
        return self.growth + self.accel * self.reach_time

    @property
    def moving(self) -> bool:
        """Return True when the velocity is non-zero."""
        return self.vx != 0.0 or self.vy != 0.0

    @property
    def slot_family(self) -> "CircleSlots":
        """Return the NLP slot family of circles."""
        return CIRCLE_SLOTS

    def clearance(
        self, points: FloatArray, times: FloatArray, inflated: bool = False
    ) -> FloatArray:
        """Distance from ``points`` at ``times`` to the circle's surface (negative inside)."""
        centre = self.position(times)
        radius = self.radius_at(times) if inflated else self.radius
        return np.hypot(*(np.asarray(points)[:, :2] - centre).T) - radius

    def contains(self, x: float, y: float, pad: float = 0.0, t: float = 0.0) -> bool:
        """Whether ``(x, y)`` is inside the circle grown by ``pad`` at time ``t``."""
        cx, cy = self.x + self.vx * t, self.y + self.vy * t
        return math.hypot(x - cx, y - cy) < self.radius + pad

    def bounding_circle(self) -> "CircleObstacle":
        """Return the circle itself."""
        return self

    def segment_distance(self, p: FloatArray, q: FloatArray, upper: float = math.inf) -> Any:
        """Smallest distance from segments ``p -> q`` to the circle (at ``t = 0``; exact)."""
        pa, qa = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
        gaps = segment_circle_gaps(
            pa.reshape(-1, 2), qa.reshape(-1, 2), np.array([[self.x, self.y]]),
            np.array([self.radius]),
        )[:, 0]
        return float(gaps[0]) if pa.ndim == 1 else gaps

    def occupancy(self, gx: FloatArray, gy: FloatArray, pad: float) -> np.ndarray:
        """Boolean grid: True where a grid point is inside the circle grown by ``pad``."""
        return np.hypot(gx - self.x, gy - self.y) < self.radius + pad

    def outline(self, t: float = 0.0, count: int = 32) -> FloatArray:
        """Return the circle at time ``t`` as a closed polyline (the predicted radius)."""
        a = np.linspace(0.0, 2.0 * np.pi, count + 1)
        (cx, cy), r = self.position(t)[0], float(self.radius_at(t)[0])
        return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])

    def signature(self) -> Hashable:
        """Return a coarse description: centre to 1 m, radius to 0.1 m."""
        return ("circle", round(self.x, 0), round(self.y, 0), round(self.radius, 1))

    def position(self, t: ArrayLike) -> FloatArray:
        """Centre at times ``t``: shape ``(len(t), 2)``."""
        times = np.atleast_1d(np.asarray(t, dtype=float))
        return np.stack([self.x + self.vx * times, self.y + self.vy * times], axis=-1)

    def radius_at(self, t: ArrayLike) -> FloatArray:
        """Predicted (inflated) radius at times ``t``."""
        times = np.atleast_1d(np.asarray(t, dtype=float))
        return self.radius + inflation(
            times, self.growth, self.growth_cap, self.accel, self.reach_time
        )

    def shifted(self, dt: float) -> "CircleObstacle":
        """
        Return the same obstacle described ``dt`` seconds later (its prediction re-based).

        The inflation continues from where it is: what has grown joins the radius, the cap
        keeps what is left, and the reach goes on at its slope there (with its acceleration
        until ``reach_time``), both scaled by the saturation's slope at ``dt``.
        """
        dt = max(dt, 0.0)
        grown = float(inflation(np.array([dt]), self.growth, self.growth_cap, self.accel,
                                self.reach_time)[0])
        finite = math.isfinite(self.growth_cap)
        cap = self.growth_cap - grown if finite else math.inf
        slope = 1.0 - (grown / self.growth_cap) ** 2 if finite else 1.0
        ramp = min(dt, self.reach_time)
        rate = (self.growth + self.accel * ramp) * slope
        left = self.reach_time - ramp
        return CircleObstacle(
            self.x + self.vx * dt,
            self.y + self.vy * dt,
            self.radius + grown,
            self.vx,
            self.vy,
            max(rate, 0.0),
            self.ident,
            max(cap, 1e-6),
            self.accel * slope if left > 0.0 else 0.0,
            left if left > 0.0 else math.inf,
        )


def reach(times: FloatArray, growth: Any, accel: Any, reach_time: Any) -> Any:
    """
    Return the reach ``u(t)``: ``growth t + accel t^2 / 2`` until ``reach_time``, then linear.

    Broadcasts like numpy (times against per-obstacle arrays).
    """
    ramp = np.minimum(times, reach_time)
    rate = growth + accel * ramp
    return growth * ramp + 0.5 * accel * ramp * ramp + rate * (times - ramp)


def inflation(
    times: FloatArray, growth: float, cap: float, accel: float = 0.0,
    reach_time: float = math.inf,
) -> FloatArray:
    """Radius inflation ``cap tanh(u(t) / cap)`` (``u(t)`` when ``cap`` is infinite)."""
    if growth == 0.0 and accel == 0.0:
        return np.zeros_like(times)
    u = reach(times, growth, accel, reach_time)
    if not math.isfinite(cap):
        return u
    return cap * np.tanh(u / cap)


def segment_circle_gaps(
    starts: FloatArray, ends: FloatArray, centres: FloatArray, radii: FloatArray
) -> FloatArray:
    """
    Return the distances from segments to circle surfaces: shape ``(segments, circles)``.

    ``starts`` and ``ends`` are ``(n, 2)``, ``centres`` ``(m, 2)``, ``radii`` ``(m,)``; a
    negative distance means the segment enters the circle.
    """
    d = ends - starts
    length2 = np.einsum("ni,ni->n", d, d)
    rel = centres[None, :, :] - starts[:, None, :]
    safe = np.where(length2 > 0.0, length2, 1.0)
    s = np.clip(np.einsum("nmi,ni->nm", rel, d) / safe[:, None], 0.0, 1.0)
    s = np.where(length2[:, None] > 0.0, s, 0.0)
    off = rel - s[:, :, None] * d[:, None, :]
    return np.hypot(off[..., 0], off[..., 1]) - radii[None, :]


def circle_arrays(obstacles: Sequence[CircleObstacle]) -> FloatArray:
    """
    Return the circles as one array, rows ``(x, y, vx, vy, radius, growth, cap, accel, t*)``.

    An infinite cap or reach time is kept as ``inf``.
    """
    return np.array(
        [(o.x, o.y, o.vx, o.vy, o.radius, o.growth, o.growth_cap, o.accel, o.reach_time)
         for o in obstacles],
        dtype=float,
    ).reshape(-1, 9)


def inflation_matrix(
    times: FloatArray, growth: FloatArray, cap: FloatArray, accel: Optional[FloatArray] = None,
    reach_time: Optional[FloatArray] = None,
) -> FloatArray:
    """:func:`inflation` for many circles at once: shape ``(len(times), len(growth))``."""
    t = np.asarray(times, dtype=float)[:, None]
    a = np.zeros_like(growth) if accel is None else accel
    ts = np.full_like(growth, np.inf) if reach_time is None else reach_time
    u = reach(t, growth, a, ts)
    finite = np.isfinite(cap)
    safe_cap = np.where(finite, cap, 1.0)
    return np.where(finite, safe_cap * np.tanh(u / safe_cap), u)


class CircleSlots:
    """The NLP slot family of circles (see the module docstring)."""

    name = "circle"
    size = 10

    def gap(self, x: Any, y: Any, t: Any, p: Any) -> Tuple[Any, Any]:
        """Return ``(|p(t) - o(t)| - R(t), active)`` of one circle slot."""
        ox = p[0] + p[2] * t
        oy = p[1] + p[3] * t
        cap = p[7]
        ramp = ca.fmin(t, p[9])
        u = p[5] * ramp + 0.5 * p[8] * ramp * ramp + (p[5] + p[8] * ramp) * (t - ramp)
        radius = p[4] + cap * ca.tanh(u / cap)
        dist = ca.sqrt((x - ox) ** 2 + (y - oy) ** 2 + 1e-12)
        return dist - radius, p[6]

    def pack(self, obstacle: Any, pad: float) -> FloatArray:
        """Return the slot parameters of a circle grown by ``pad``."""
        ob = obstacle
        cap = ob.growth_cap if math.isfinite(ob.growth_cap) else UNCAPPED
        ramp = ob.reach_time if math.isfinite(ob.reach_time) else UNCAPPED
        return np.array([ob.x, ob.y, ob.vx, ob.vy, ob.radius + pad, ob.growth, 1.0, cap,
                         ob.accel, ramp])

    def park(self, index: int, count: int) -> FloatArray:
        """Return an unused circle slot: far away, inactive."""
        x, y = parked_position(index, count)
        return np.array([x, y, 0.0, 0.0, 1.0, 0.0, 0.0, UNCAPPED, 0.0, UNCAPPED])


CIRCLE_SLOTS = CircleSlots()
