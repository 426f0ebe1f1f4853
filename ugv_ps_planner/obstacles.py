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
from typing import Iterable, List, Optional, Protocol, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .validation import check_number

FloatArray = NDArray[np.float64]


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


def surface_clearance(
    positions: FloatArray,
    times: FloatArray,
    obstacles: Sequence[CircleObstacle],
    vehicle_radius: float,
    inflated: bool = False,
) -> FloatArray:
    """
    Surface-to-surface clearance of the vehicle at ``positions`` (at ``times``) per obstacle.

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
    """
    Return ``(inside, index)`` for the first obstacle holding the point at time ``t``.

    An obstacle holds the point when its circle, grown by ``clearance``, contains it. The result
    is ``(False, -1)`` when no obstacle does.
    """
    for i, ob in enumerate(obstacles):
        cx, cy = ob.position(t)[0]
        if math.hypot(x - cx, y - cy) < ob.radius + clearance:
            return True, i
    return False, -1


# ---------------------------------------------------------------------------- tracking
@dataclass
class TrackerConfig:
    """
    Settings of the per-identity constant-velocity Kalman filter.

    Attributes
    ----------
    position_noise : float
        Standard deviation of an observed centre, m.
    accel_noise : float
        Standard deviation of the white acceleration that drives the velocity, m/s^2.
    initial_speed_std : float
        Velocity standard deviation of a new track, m/s.
    timeout : float
        A track not observed for this long is dropped, s.
    inflation_sigma : float
        Predicted radii grow at ``inflation_sigma`` times the velocity standard deviation.
    max_growth : float
        Cap on that growth rate, m/s.
    max_inflation : float
        Cap on the inflation itself, m (the growth saturates there).
    static_speed : float
        A track whose estimated speed stays below this is treated as static (zero velocity, no
        inflation) once it is ``static_age`` old, m/s. A constant-velocity filter never becomes
        certain that a pillar will not move; without this, every static obstacle would swell.
    static_age : float
        Age a track needs before it can be classified static, s.

    """

    position_noise: float = 0.05
    accel_noise: float = 0.1
    initial_speed_std: float = 3.0
    timeout: float = 1.0
    inflation_sigma: float = 2.0
    max_growth: float = 0.5
    max_inflation: float = 1.0
    static_speed: float = 0.1
    static_age: float = 1.0

    def __post_init__(self) -> None:
        for name in (
            "position_noise",
            "accel_noise",
            "initial_speed_std",
            "timeout",
            "inflation_sigma",
            "max_growth",
            "max_inflation",
            "static_speed",
            "static_age",
        ):
            check_number(f"tracker.{name}", getattr(self, name), 0.0)
        check_number("tracker.timeout", self.timeout, 0.0, strict=True)
        check_number("tracker.max_inflation", self.max_inflation, 0.0, strict=True)


@dataclass
class Track:
    """Filter state of one obstacle: ``s = [x, y, vx, vy]`` with covariance ``P`` at ``stamp``."""

    ident: str
    s: FloatArray
    P: FloatArray
    radius: float
    stamp: float
    first_seen: float
    updates: int = 1

    def is_static(self, speed: float, age: float) -> bool:
        """Slower than ``speed`` and observed for at least ``age`` seconds."""
        return self.stamp - self.first_seen >= age and math.hypot(self.s[2], self.s[3]) < speed

    def speed_std(self) -> float:
        """Largest standard deviation of the velocity estimate, m/s."""
        return float(math.sqrt(max(np.linalg.eigvalsh(self.P[2:, 2:]).max(), 0.0)))


def _transition(dt: float, accel_noise: float) -> Tuple[FloatArray, FloatArray]:
    """Constant-velocity transition matrix and process noise over ``dt``."""
    f = np.eye(4)
    f[0, 2] = f[1, 3] = dt
    q1 = np.array([[dt**3 / 3.0, dt**2 / 2.0], [dt**2 / 2.0, dt]]) * accel_noise**2
    q = np.zeros((4, 4))
    q[np.ix_([0, 2], [0, 2])] = q1
    q[np.ix_([1, 3], [1, 3])] = q1
    return f, q


class ObstacleTracker:
    """
    Tracks circular obstacles by identity and estimates their velocities.

    Observations carry positions only; each identity gets a constant-velocity Kalman filter.
    Observations older than their track are ignored, and tracks expire after ``timeout``.
    """

    def __init__(self, config: Optional[TrackerConfig] = None) -> None:
        self.config = config or TrackerConfig()
        self.tracks: dict = {}

    def reset(self) -> None:
        """Forget every track."""
        self.tracks.clear()

    def update(self, observations: Iterable["ObstacleObservationLike"], now: float) -> List[str]:
        """Fuse observations; drop expired tracks; return the identities of new tracks."""
        created: List[str] = []
        cfg = self.config
        r = np.eye(2) * cfg.position_noise**2
        h = np.zeros((2, 4))
        h[0, 0] = h[1, 1] = 1.0
        for ob in sorted(observations, key=lambda o: o.stamp):
            track = self.tracks.get(ob.ident)
            if track is None:
                p0 = np.diag([cfg.position_noise**2] * 2 + [cfg.initial_speed_std**2] * 2)
                self.tracks[ob.ident] = Track(
                    ob.ident, np.array([ob.x, ob.y, 0.0, 0.0]), p0, ob.radius, ob.stamp, ob.stamp
                )
                created.append(ob.ident)
                continue
            dt = ob.stamp - track.stamp
            if dt < 0:
                continue
            f, q = _transition(dt, cfg.accel_noise)
            s = f @ track.s
            p = f @ track.P @ f.T + q
            innovation = np.array([ob.x, ob.y]) - h @ s
            gain = p @ h.T @ np.linalg.inv(h @ p @ h.T + r)
            track.s = s + gain @ innovation
            track.P = (np.eye(4) - gain @ h) @ p
            track.P = 0.5 * (track.P + track.P.T)
            track.radius = ob.radius
            track.stamp = ob.stamp
            track.updates += 1
        self.prune(now)
        return created

    def prune(self, now: float) -> List[str]:
        """Drop tracks not observed within the timeout; return their identities."""
        stale = [k for k, t in self.tracks.items() if now - t.stamp > self.config.timeout]
        for key in stale:
            del self.tracks[key]
        return stale

    def remove(self, ident: str) -> None:
        """Forget one track (e.g. a DELETE marker)."""
        self.tracks.pop(ident, None)

    def predict(self, t: float, inflate: bool = True) -> List[CircleObstacle]:
        """
        Every track as a :class:`CircleObstacle` described at time ``t``.

        Tracks classified static come out with zero velocity and no inflation. For the others,
        the centre is the filter prediction; with ``inflate`` the radius grows over the
        prediction gap and keeps growing, from ``inflation_sigma`` times the velocity uncertainty,
        saturating at ``max_inflation``.
        """
        out = []
        for track in self.tracks.values():
            dt = max(t - track.stamp, 0.0)
            x, y, vx, vy = track.s
            if track.is_static(self.config.static_speed, self.config.static_age):
                out.append(CircleObstacle(track.s[0], track.s[1], track.radius, ident=track.ident))
                continue
            growth = (
                min(self.config.inflation_sigma * track.speed_std(), self.config.max_growth)
                if inflate
                else 0.0
            )
            base = CircleObstacle(
                track.s[0],
                track.s[1],
                track.radius,
                vx,
                vy,
                growth,
                track.ident,
                self.config.max_inflation,
            )
            out.append(base.shifted(dt))
        return out


class ObstacleObservationLike(Protocol):
    """
    Anything with ``ident, x, y, radius, stamp``.

    See :class:`interfaces.ObstacleObservation`.
    """

    ident: str
    x: float
    y: float
    radius: float
    stamp: float


def in_sensing_range(
    observations: Iterable[ObstacleObservationLike], x: float, y: float, sensing_range: float
) -> List:
    """Observations whose circle reaches within ``sensing_range`` of ``(x, y)``."""
    return [o for o in observations if math.hypot(o.x - x, o.y - y) - o.radius <= sensing_range]


def closest_approach(
    obstacles: Sequence[CircleObstacle],
    path_times: FloatArray,
    path_xy: FloatArray,
    vehicle_radius: float,
) -> Tuple[FloatArray, FloatArray]:
    """Per obstacle, the smallest surface gap to a path sampled at ``path_times`` and its time."""
    gaps = np.full(len(obstacles), np.inf)
    when = np.zeros(len(obstacles))
    for i, ob in enumerate(obstacles):
        g = (
            np.hypot(*(path_xy - ob.position(path_times)).T)
            - ob.radius_at(path_times)
            - vehicle_radius
        )
        k = int(np.argmin(g))
        gaps[i], when[i] = g[k], path_times[k]
    return gaps, when


def select_relevant(
    obstacles: Sequence[CircleObstacle],
    path_times: FloatArray,
    path_xy: FloatArray,
    count: int,
    vehicle_radius: float,
    time_weight: float = 0.5,
) -> List[CircleObstacle]:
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
