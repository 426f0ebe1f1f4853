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
The obstacle tracker: observations by identity in, predicted obstacles out.

:class:`ObstacleTracker` turns position-only circle observations into constant-velocity
predictions with one Kalman filter per identity (velocities are estimated, never given), with
a predicted radius that grows with the velocity uncertainty. Stamps are judged against the
clock, duplicate identities are split, the number of tracks is capped. Static polygons are kept
as they were seen, by identity, for as long as they keep being seen.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
import math
from typing import Dict, Iterable, List, Optional, Tuple

import numpy as np

from .base import Obstacle
from .circle import CircleObstacle
from .queries import ObstacleObservationLike
from ..core.datatypes import FloatArray
from ..core.settings import setting, validate_settings


@dataclass
class TrackerConfig:
    """Settings of the per-identity constant-velocity Kalman filter (see the field metadata)."""

    position_noise: float = setting(
        0.05, "Standard deviation of an observed centre, m.", low=0.001, high=5.0
    )
    accel_noise: float = setting(
        0.1,
        "Standard deviation of the white acceleration that drives a track's velocity, m/s^2.",
        low=0.001,
        high=50.0,
    )
    initial_speed_std: float = setting(
        3.0, "Velocity standard deviation of a new track, m/s.", low=0.01, high=50.0
    )
    timeout: float = setting(
        1.0,
        "A track that receives no observation for this long (by arrival time) is dropped, s.",
        low=0.05,
        high=60.0,
    )
    inflation_sigma: float = setting(
        2.0,
        "Predicted radii grow at this multiple of the velocity standard deviation.",
        low=0.0,
        high=10.0,
    )
    max_growth: float = setting(
        0.5, "Cap on the growth rate of predicted radii, m/s.", low=0.0, high=10.0
    )
    max_inflation: float = setting(
        1.0,
        "Cap on the inflation of predicted radii (the growth saturates there), m.",
        low=0.0,
        high=10.0,
        strict=True,
    )
    reach_accel: float = setting(
        1.0,
        "Unknown acceleration a moving track's predicted set covers: its radius grows with the "
        "reach growth t + reach_accel t^2 / 2 (0: a constant-velocity tube), m/s^2.",
        low=0.0,
        high=20.0,
    )
    reach_speed: float = setting(
        2.0,
        "Largest speed of the obstacles' class: the reach grows no faster than it plus the "
        "track's estimated speed (the fastest a position can leave its prediction), m/s.",
        low=0.0,
        high=50.0,
    )
    classes: str = setting(
        "",
        "Reach limits per obstacle class, 'name=accel/speed' separated by commas (e.g. "
        "'people=1.5/2.0,forklifts=2.5/5.0'): a track whose identity starts with 'name/' (a "
        "marker namespace) or 'name:' uses them instead of reach_accel and reach_speed.",
    )
    static_speed: float = setting(
        0.1,
        "A track slower than this, once static_age old, is static: zero velocity, no "
        "inflation, m/s.",
        low=0.0,
        high=5.0,
    )
    static_age: float = setting(
        1.0, "Age a track needs before it can be classified static, s.", low=0.0, high=60.0
    )
    pause_memory: float = setting(
        0.0,
        "A track seen moving within this time that now stands still is a paused mover, not "
        "structure: it keeps its reachable set (a person who stops can set off again); 0: "
        "off (measured on the crowd bench, 10 s and 3 s froze more crossings than they "
        "saved), s.",
        low=0.0,
        high=600.0,
    )
    onset_speed: float = setting(
        1.25,
        "Fastest a standing mover may already be walking while the tracker still holds it "
        "static (a start it has not yet seen): the stop guard's reachable set of a standing "
        "mover starts growing at this rate. 1.25 covers the 95th percentile measured by the "
        "tests for starts at 1-3 m/s^2 with 5 cm position noise at 10 Hz, m/s.",
        low=0.0,
        high=10.0,
    )
    first_sight_range: Optional[float] = setting(
        None,
        "A track first observed farther than this from the vehicle (centre distance less its "
        "radius) is held static from its first observation until it shows motion (a "
        "significant velocity, a displacement or a maneuver, each at maneuver_gate): a post "
        "coming into view is not a mover of unknown velocity. -1: automatic, the distance "
        "within which a mover at the class speed could reach a vehicle at full speed before "
        "its motion is certain (the planner derives it); inf: off, every new track is a "
        "mover until static_age, m.",
        kind="float", low=0.0, finite=False, optional=True, none_as=-1.0,
    )
    max_future: float = setting(
        0.05,
        "Observation stamps ahead of the clock are clamped to the clock; beyond this lead they "
        "are also counted as clock faults, s.",
        low=0.0,
        high=10.0,
    )
    max_lag: float = setting(
        3.0,
        "Observations stamped older than this are dropped and counted; younger lagging ones "
        "are predicted forward from their stamp, s.",
        low=0.1,
        high=60.0,
    )
    maneuver_gate: float = setting(
        13.8,
        "Normalised innovation squared above which an observation is a maneuver (13.8: the "
        "99.9 % point of chi-square with 2 degrees of freedom); the track's velocity is reset.",
        low=1.0,
        high=1000.0,
    )
    max_tracks: int = setting(
        256,
        "Most tracks kept; beyond it the farthest from the vehicle are dropped and counted.",
        low=1,
        high=4096,
    )

    def __post_init__(self) -> None:
        validate_settings(self, "tracker.")
        self.class_limits()  # a malformed table is reported now, naming the field

    def class_limits(self) -> Dict[str, Tuple[float, float]]:
        """Return the ``classes`` table as ``{name: (accel, speed)}`` (ValueError if malformed)."""
        out: Dict[str, Tuple[float, float]] = {}
        for item in filter(None, (part.strip() for part in self.classes.split(","))):
            name, sep, limits = item.partition("=")
            accel, slash, speed = limits.partition("/")
            try:
                values = (float(accel), float(speed))
            except ValueError:
                values = (math.nan, math.nan)
            if not (sep and slash and name.strip() and all(
                    math.isfinite(v) and v >= 0.0 for v in values)):
                raise ValueError(
                    f"tracker.classes: {item!r} is not 'name=accel/speed' with two numbers >= 0"
                )
            out[name.strip()] = values
        return out


def class_of(ident: str) -> str:
    """Return an identity's class: what comes before its first '/' or ':' (else empty)."""
    cut = min((i for i in (ident.find("/"), ident.find(":")) if i >= 0), default=-1)
    return ident[:cut] if cut > 0 else ""


def _reach(growth: float, speed: float, accel: float, top: float) -> Tuple[float, float]:
    """Return ``(accel, reach_time)``: the reach accelerates until it grows at ``top + speed``."""
    rate = top + speed
    if accel <= 0.0 or rate <= growth:
        return 0.0, math.inf
    return accel, (rate - growth) / accel


@dataclass
class TrackerCounters:
    """
    What the tracker refused or repaired, by cause (never silently).

    Attributes
    ----------
    future_clamped : int
        Observations stamped further than ``max_future`` ahead of the clock (clamped to it).
    too_old : int
        Observations older than ``max_lag`` (dropped).
    duplicates : int
        Extra observations of one identity at one instant at another place (kept as tracks of
        their own, ``ident~k``, instead of being fused into one estimate between them).
    over_capacity : int
        Tracks dropped because there were more than ``max_tracks`` (the farthest go).
    maneuvers : int
        Observations outside their track's predicted set (normalised innovation above
        ``maneuver_gate``): the obstacle changed its mind, and the track's velocity was reset.
    released : int
        Tracks held static since they came into view (``first_sight_range``) whose
        observations then showed motion: movers from then on.

    """

    future_clamped: int = 0
    too_old: int = 0
    duplicates: int = 0
    over_capacity: int = 0
    maneuvers: int = 0
    released: int = 0

    def as_dict(self) -> Dict[str, int]:
        """Return the counters by name."""
        return {f.name: int(getattr(self, f.name)) for f in fields(self)}


@dataclass
class Track:
    """
    Filter state of one obstacle: ``s = [x, y, vx, vy]`` with covariance ``P`` at ``stamp``.

    ``stamp`` is the measurement time of the last fused observation; ``last_seen`` is the clock
    time at which an observation of it last arrived (what keeps a lagging sensor's track alive).
    """

    ident: str
    s: FloatArray
    P: FloatArray
    radius: float
    stamp: float
    first_seen: float
    last_seen: float = -math.inf
    updates: int = 1
    #: The last raw observation (centre): where the collision monitor takes a mover.
    z: Tuple[float, float] = (math.nan, math.nan)
    #: The last stamp at which it was seen moving (:meth:`moving_now`); -inf: never.
    moved_at: float = -math.inf
    #: Where it was first observed (its centre).
    origin: Tuple[float, float] = (math.nan, math.nan)
    #: Whether an observation was ever ``TRAVEL`` metres (or more) from ``origin``: real
    #: motion, which a noisy post's velocity estimate alone is not.
    travelled: bool = False
    #: Held static since its first observation (first seen beyond ``first_sight_range``) and
    #: not yet released by evidence of motion (:meth:`shows_motion`, in
    #: :meth:`ObstacleTracker.update`).
    held: bool = False
    #: Classified static by its speed (:meth:`ObstacleTracker._settle`): it became slower than
    #: ``static_speed`` once ``static_age`` old, and has not since been faster than
    #: ``SETTLED_EXIT`` times that, nor maneuvered.
    settled: bool = False

    def is_static(self, speed: float, age: float) -> bool:
        """Slower than ``speed`` and observed for at least ``age`` seconds."""
        return self.stamp - self.first_seen >= age and math.hypot(self.s[2], self.s[3]) < speed

    def moving_now(self, speed: float, age: float) -> bool:
        """
        Return True when it is certainly moving: ``age`` old, faster than twice ``speed``.

        The speed must also exceed twice its standard deviation, so a post's noisy first
        velocity estimates do not count.
        """
        v = math.hypot(self.s[2], self.s[3])
        return (self.stamp - self.first_seen >= age and v >= 2.0 * speed
                and v > 2.0 * self.speed_std())

    def paused(self, memory: float) -> bool:
        """Return True when it moved within ``memory`` seconds: a mover that stands still."""
        return self.stamp - self.moved_at <= memory

    def static(self, cfg: "TrackerConfig") -> bool:
        """
        Return True when the track is classified static: held, or static by speed and age.

        A held track is static while younger than ``HELD_AGES`` times ``static_age`` (unless
        released); after that the speed classification decides, as for any track.
        """
        if self.held and self.stamp - self.first_seen < HELD_AGES * cfg.static_age:
            return True
        return self.settled

    def stands(self, cfg: "TrackerConfig") -> bool:
        """Return True for static structure: classified static, and not a paused mover."""
        return self.static(cfg) and not self.paused(cfg.pause_memory)

    def shows_motion(self, gate: float, r: float) -> bool:
        """
        Return True when its observations show motion at the chi-square ``gate`` (2 dof).

        Either the velocity estimate is significant (its normalised square above ``gate``)
        or the last observation lies outside ``gate`` of the first (both noisy: variance
        ``2 r``).
        """
        var_v = max(self.P[2, 2], self.P[3, 3], 1e-12)
        if (self.s[2] ** 2 + self.s[3] ** 2) / var_v > gate:
            return True
        dx, dy = self.z[0] - self.origin[0], self.z[1] - self.origin[1]
        return (dx * dx + dy * dy) / (2.0 * r) > gate

    def observed(self) -> Tuple[float, float]:
        """Return the last raw observation's centre (the filter's estimate before any)."""
        if math.isfinite(self.z[0]):
            return self.z
        return float(self.s[0]), float(self.s[1])

    def position_std(self) -> float:
        """Largest standard deviation of the position estimate, m (the axes are uncoupled)."""
        return math.sqrt(max(self.P[0, 0], self.P[1, 1], 0.0))

    def speed_std(self) -> float:
        """Largest standard deviation of the velocity estimate, m/s (the axes are uncoupled)."""
        return math.sqrt(max(self.P[2, 2], self.P[3, 3], 0.0))

    def position_at(self, t: float) -> FloatArray:
        """Predicted centre at time ``t`` (constant velocity)."""
        return self.s[:2] + self.s[2:] * max(t - self.stamp, 0.0)


def _innovation(track: Track, zx: float, zy: float, dt: float, accel_noise: float,
                r: float) -> float:
    """Return the normalised innovation squared of (zx, zy) against the track's prediction."""
    q = accel_noise * accel_noise
    q11 = q * dt**3 / 3.0
    s, cov = track.s, track.P
    total = 0.0
    for pos, vel, z in ((0, 2, zx), (1, 3, zy)):
        pxx = cov[pos, pos] + 2.0 * dt * cov[pos, vel] + dt * dt * cov[vel, vel] + q11
        nu = z - (s[pos] + dt * s[vel])
        total += nu * nu / (pxx + r)
    return total


def _restart(track: Track, zx: float, zy: float, dt: float, r: float, speed_std: float) -> None:
    """
    Restart a track's motion at a maneuver: position at the observation, velocity unknown.

    The new velocity guess is the displacement since the last estimate over ``dt`` (the
    obstacle's latest motion), with the covariance of a new track.
    """
    s, cov = track.s, track.P
    for pos, vel, z in ((0, 2, zx), (1, 3, zy)):
        s[vel] = (z - s[pos]) / dt if dt > 1e-6 else 0.0
        s[pos] = z
        cov[pos, pos] = r
        cov[pos, vel] = cov[vel, pos] = 0.0
        cov[vel, vel] = speed_std * speed_std


def _fuse(track: Track, zx: float, zy: float, dt: float, accel_noise: float, r: float) -> None:
    """
    One constant-velocity Kalman predict-and-update step of ``track`` with the centre (zx, zy).

    With white-acceleration noise, a position-only measurement and a diagonal initial
    covariance, the x and y axes never couple, so the filter runs as two 2-state filters in
    scalar arithmetic (the same numbers as the 4-state matrix form, several times faster).
    """
    q = accel_noise * accel_noise
    q11, q12, q22 = q * dt**3 / 3.0, q * dt**2 / 2.0, q * dt
    s, cov = track.s, track.P
    for pos, vel, z in ((0, 2, zx), (1, 3, zy)):
        pxx = cov[pos, pos] + 2.0 * dt * cov[pos, vel] + dt * dt * cov[vel, vel] + q11
        pxv = cov[pos, vel] + dt * cov[vel, vel] + q12
        pvv = cov[vel, vel] + q22
        predicted = s[pos] + dt * s[vel]
        k0, k1 = pxx / (pxx + r), pxv / (pxx + r)
        innovation = z - predicted
        s[pos] = predicted + k0 * innovation
        s[vel] = s[vel] + k1 * innovation
        cov[pos, pos] = (1.0 - k0) * pxx
        cov[pos, vel] = cov[vel, pos] = (1.0 - k0) * pxv
        cov[vel, vel] = pvv - k1 * pxv


#: How far from where it was first seen a track must be observed before it counts as a mover
#: that may set off again when it stands (:meth:`ObstacleTracker.standing_movers`), m: ten
#: times the largest position noise the tests use, so noise alone never gets there.
TRAVEL = 0.5
#: A track held static since its first sight stays so for this many ``static_age`` unless its
#: observations show motion; then the speed test decides, as for any track. At one
#: ``static_age`` a post's velocity estimate (5 cm noise, 10 Hz) still exceeds 0.1 m/s about
#: one time in five (its filter starts from ``initial_speed_std``).
HELD_AGES = 2.0
#: A track classified static by its speed leaves that class when faster than this many
#: ``static_speed`` (or at a maneuver).
SETTLED_EXIT = 1.4
#: Observations of one identity stamped within this many seconds are simultaneous.
SIMULTANEOUS = 1e-3
#: Two simultaneous observations of one identity closer than this are one object, m.
SAME_PLACE = 1e-3
#: Separator of the suffix that duplicate identities get (``ident~1``, ``ident~2``, ...).
DUPLICATE_MARK = "~"


class ObstacleTracker:
    """
    Tracks circular obstacles by identity and estimates their velocities.

    Observations carry positions only; each identity gets a constant-velocity Kalman filter.
    Stamps are judged against the clock passed to :meth:`update`: ahead of it they are clamped
    to it (counted beyond ``max_future``), older than ``max_lag`` they are dropped (counted),
    and in between a lagging observation is fused at its stamp and predicted forward. Tracks
    expire ``timeout`` after their last observation *arrived*, so a sensor with a constant lag
    keeps its tracks. Observations older than their track are ignored (but keep it alive).
    Simultaneous observations of one identity at different places become separate tracks.
    """

    def __init__(self, config: Optional[TrackerConfig] = None) -> None:
        self.config = config or TrackerConfig()
        self.tracks: Dict[str, Track] = {}
        #: Static shapes (polygons) by identity, with the clock time they were last seen.
        self.shapes: Dict[str, Tuple[Obstacle, float]] = {}
        self.counters = TrackerCounters()
        self.maneuvered: List[str] = []
        #: The automatic first-sight range (what ``first_sight_range: -1`` means), m: set by
        #: the planner from the vehicle and its timing; a tracker on its own holds none.
        self.auto_first_sight = math.inf
        self._class_cache: Tuple[Optional[TrackerConfig], Dict[str, Tuple[float, float]]] = (
            None, {})

    @property
    def _classes(self) -> Dict[str, Tuple[float, float]]:
        """Return the parsed ``classes`` table of the current configuration (it can change)."""
        if self._class_cache[0] is not self.config:
            self._class_cache = (self.config, self.config.class_limits())
        return self._class_cache[1]

    def _class_limits(self, ident: str) -> Tuple[float, float]:
        """Return a track's class limits ``(accel, speed)``: its ``classes`` entry or defaults."""
        return self._classes.get(
            class_of(ident), (self.config.reach_accel, self.config.reach_speed)
        )

    def reset(self) -> None:
        """Forget every track and shape."""
        self.tracks.clear()
        self.shapes.clear()

    @property
    def count(self) -> int:
        """Return how many obstacles are known (tracks and static shapes)."""
        return len(self.tracks) + len(self.shapes)

    def update(
        self,
        observations: Iterable["ObstacleObservationLike"],
        now: float,
        origin: Optional[Tuple[float, float]] = None,
    ) -> List[str]:
        """
        Fuse observations; drop expired tracks; return the identities of new tracks.

        ``origin`` (the vehicle position) decides which tracks go first when there are more
        than ``max_tracks``.
        """
        created: List[str] = []
        #: Identities whose latest observation was a maneuver (this update).
        self.maneuvered: List[str] = []
        cfg = self.config
        r = cfg.position_noise**2
        circles = []
        for ob in observations:
            if getattr(ob, "shape", None) is None:
                circles.append(ob)
                continue
            if ob.ident not in self.shapes:
                created.append(ob.ident)
            self.shapes[ob.ident] = (ob.shape, now)
        for stamp, ident, ob in self._admit(circles, now):
            track = self.tracks.get(ident)
            if track is None:
                p0 = np.diag([cfg.position_noise**2] * 2 + [cfg.initial_speed_std**2] * 2)
                self.tracks[ident] = Track(
                    ident, np.array([ob.x, ob.y, 0.0, 0.0]), p0, ob.radius, stamp, stamp, now,
                    z=(float(ob.x), float(ob.y)), origin=(float(ob.x), float(ob.y)),
                    held=self._first_seen_far(ob, origin),
                )
                created.append(ident)
                continue
            track.last_seen = now
            dt = stamp - track.stamp
            if dt < 0:
                continue
            maneuver = track.updates >= 2 and _innovation(
                track, float(ob.x), float(ob.y), dt, cfg.accel_noise, r
            ) > cfg.maneuver_gate
            if maneuver:
                _restart(track, float(ob.x), float(ob.y), dt, r, cfg.initial_speed_std)
                self.counters.maneuvers += 1
                self.maneuvered.append(ident)
                track.held = False
            else:
                _fuse(track, float(ob.x), float(ob.y), dt, cfg.accel_noise, r)
            track.radius = ob.radius
            track.stamp = stamp
            track.z = (float(ob.x), float(ob.y))
            self._settle(track, maneuver)
            if track.held and track.shows_motion(cfg.maneuver_gate, r):
                # Its static prediction no longer holds: a mover from now on, replanned at once.
                track.held = False
                self.counters.released += 1
                self.maneuvered.append(ident)
            if not track.travelled and math.hypot(
                    track.z[0] - track.origin[0], track.z[1] - track.origin[1]) >= TRAVEL:
                track.travelled = True
            track.updates += 1
            if track.moving_now(cfg.static_speed, cfg.static_age):
                track.moved_at = stamp
        self.prune(now)
        self._limit(now, origin)
        return [ident for ident in created if ident in self.tracks or ident in self.shapes]

    def _settle(self, track: Track, maneuvered: bool) -> None:
        """
        Update a track's speed classification, with hysteresis.

        It settles (static) once ``static_age`` old and slower than ``static_speed``; it
        leaves at a maneuver or faster than ``SETTLED_EXIT`` times ``static_speed``. A post's
        velocity estimate (5 cm noise, 10 Hz) is above 0.1 m/s in about 3 % of its updates:
        without the band posts flicker into movers of unknown velocity. Measured over 60 posts
        for 10 s: 1.3 % of their predictions are movers with an exit at 1.2 times, 0.6 % at
        1.4, 0.6 % at 1.6; the start a standing person makes unseen (p95, ``onset_speed``)
        grows from 1.06 m/s without the band to 1.22, 1.24 and 1.28 m/s.
        """
        cfg = self.config
        if maneuvered:
            track.settled = False
        elif track.settled:
            track.settled = math.hypot(track.s[2], track.s[3]) <= SETTLED_EXIT * cfg.static_speed
        else:
            track.settled = track.is_static(cfg.static_speed, cfg.static_age)

    @property
    def first_sight(self) -> float:
        """Return the range beyond which a new track starts held static, m (inf: none)."""
        value = self.config.first_sight_range
        return self.auto_first_sight if value is None else float(value)

    def _first_seen_far(self, ob: "ObstacleObservationLike",
                        origin: Optional[Tuple[float, float]]) -> bool:
        """Whether a new track starts held static: first seen beyond the first-sight range."""
        reach = self.first_sight
        if origin is None or not math.isfinite(reach):
            return False
        return math.hypot(ob.x - origin[0], ob.y - origin[1]) - ob.radius > reach

    def _admit(
        self, observations: Iterable["ObstacleObservationLike"], now: float
    ) -> List[Tuple[float, str, "ObstacleObservationLike"]]:
        """
        Judge the stamps and split duplicate identities: ``(stamp, identity, observation)``.

        The result is sorted by stamp, ready to be fused in order.
        """
        cfg = self.config
        by_ident: Dict[str, List[Tuple[float, "ObstacleObservationLike"]]] = {}
        for ob in observations:
            stamp = float(ob.stamp)
            if stamp > now:
                if stamp > now + cfg.max_future:
                    self.counters.future_clamped += 1
                stamp = now
            elif now - stamp > cfg.max_lag:
                self.counters.too_old += 1
                continue
            by_ident.setdefault(ob.ident, []).append((stamp, ob))
        out: List[Tuple[float, str, "ObstacleObservationLike"]] = []
        for ident, items in by_ident.items():
            items.sort(key=lambda item: item[0])
            k = 0
            while k < len(items):
                group = [items[k]]
                k += 1
                while k < len(items) and items[k][0] - group[0][0] <= SIMULTANEOUS:
                    group.append(items[k])
                    k += 1
                out.extend(self._split_group(ident, group))
        out.sort(key=lambda item: item[0])
        return out

    def _split_group(
        self, ident: str, group: List[Tuple[float, "ObstacleObservationLike"]]
    ) -> List[Tuple[float, str, "ObstacleObservationLike"]]:
        """
        Give simultaneous observations of ``ident`` at different places identities of their own.

        Exact repeats collapse into one. The distinct ones are matched greedily, nearest first,
        to the existing tracks of ``ident`` and its ``ident~k`` twins; the rest get new suffixes.
        """
        distinct: List[Tuple[float, "ObstacleObservationLike"]] = []
        for stamp, ob in group:
            if all(math.hypot(ob.x - o.x, ob.y - o.y) > SAME_PLACE for _, o in distinct):
                distinct.append((stamp, ob))
        if len(distinct) == 1:
            return [(distinct[0][0], ident, distinct[0][1])]
        self.counters.duplicates += len(distinct) - 1
        stamp = distinct[0][0]
        prefix = ident + DUPLICATE_MARK
        names = [n for n in self.tracks if n == ident or n.startswith(prefix)]
        pairs = sorted(
            (
                (float(np.hypot(*(self.tracks[n].position_at(stamp) - (ob.x, ob.y)))), i, n)
                for i, (_, ob) in enumerate(distinct)
                for n in names
            ),
        )
        assigned: Dict[int, str] = {}
        taken = set()
        for _, i, name in pairs:
            if i not in assigned and name not in taken:
                assigned[i] = name
                taken.add(name)
        suffix = 0
        for i in range(len(distinct)):
            if i in assigned:
                continue
            candidate = ident
            while candidate in taken:
                suffix += 1
                candidate = f"{prefix}{suffix}"
            assigned[i] = candidate
            taken.add(candidate)
        return [(st, assigned[i], ob) for i, (st, ob) in enumerate(distinct)]

    def _limit(self, now: float, origin: Optional[Tuple[float, float]]) -> None:
        """Keep at most ``max_tracks``: the nearest to ``origin`` (or the freshest)."""
        excess = len(self.tracks) - self.config.max_tracks
        if excess <= 0:
            return
        if origin is not None:
            ox, oy = origin

            def rank(t: Track) -> float:
                x, y = t.position_at(now)
                return -math.hypot(x - ox, y - oy)

        else:

            def rank(t: Track) -> float:
                return t.last_seen

        for track in sorted(self.tracks.values(), key=rank)[:excess]:
            del self.tracks[track.ident]
        self.counters.over_capacity += excess

    def prune(self, now: float) -> List[str]:
        """Drop tracks whose last observation arrived more than ``timeout`` ago."""
        stale = [k for k, t in self.tracks.items() if now - t.last_seen > self.config.timeout]
        for key in stale:
            del self.tracks[key]
        gone = [k for k, (_, seen) in self.shapes.items() if now - seen > self.config.timeout]
        for key in gone:
            del self.shapes[key]
        stale += gone
        return stale

    def remove(self, ident: str) -> None:
        """Forget one track and its duplicate twins (e.g. a DELETE marker)."""
        prefix = ident + DUPLICATE_MARK
        for name in [n for n in self.tracks if n == ident or n.startswith(prefix)]:
            del self.tracks[name]
        self.shapes.pop(ident, None)

    def raw(self) -> List[Obstacle]:
        """
        Return what the collision monitor takes as observed: where every track stands.

        A track that stands (classified static, not a paused mover) is a plain circle at the
        filter's position, its radius grown by ``inflation_sigma`` standard deviations of that
        position: one observation is as noisy as the sensor (``position_noise``), and a
        monitor with a margin below that noise keeps no margin (measured: a post's last
        observation 13 cm off its true centre, with 5 cm noise, let a command through whose
        stop touched it; the filter's position was 2.7 cm off at most). No velocity or
        prediction enters. The other tracks are at their last observation and carry the
        filter's velocity, only to mark them as movers (the collision monitor skips those);
        static shapes are as they are.
        """
        cfg = self.config
        out: List[Obstacle] = []
        for track in self.tracks.values():
            if track.stands(cfg):
                grown = track.radius + cfg.inflation_sigma * track.position_std()
                out.append(CircleObstacle(track.s[0], track.s[1], grown, ident=track.ident))
            else:
                vx, vy = float(track.s[2]), float(track.s[3])
                if vx == 0.0 and vy == 0.0:
                    vx = 1e-9  # a mover at rest for an instant is still a mover
                zx, zy = track.observed()
                out.append(CircleObstacle(zx, zy, track.radius, vx, vy, ident=track.ident))
        out.extend(shape for shape, _ in self.shapes.values())
        return out

    def reach_limits(self, growth: float, speed: float, ident: str = "") -> Tuple[float, float]:
        """
        Return a moving track's reach ``(accel, reach_time)``.

        Its position can leave the constant-velocity prediction at most at its class's speed
        (``reach_speed``, or its entry in ``classes``) plus its own speed ``speed``: the reach
        accelerates at the class's acceleration from ``growth`` until it grows that fast.
        """
        return _reach(growth, speed, *self._class_limits(ident))

    def standing_movers(self, t: float) -> List[CircleObstacle]:
        """
        Return every standing mover as the set it can reach, described at time ``t``.

        A standing mover is a track classified static that was seen moving before and was
        observed ``TRAVEL`` metres or more from where it was first seen (a person who walked
        and stopped, whatever ``pause_memory`` says; a post whose noisy velocity estimate
        once looked like motion is not one): :meth:`predict` holds it still, but it
        can set off at any moment, and a start takes the tracker a few observations to see.
        Its set is centred on its last observation; its reach starts growing at
        ``onset_speed`` (the speed a start may reach unseen) and accelerates at the class's
        acceleration up to its speed (:meth:`reach_limits`), saturating at ``max_inflation``.
        What the planner's stop guard checks a stop against.
        """
        cfg = self.config
        out: List[CircleObstacle] = []
        for track in self.tracks.values():
            if not (track.travelled and math.isfinite(track.moved_at) and track.static(cfg)):
                continue
            accel, speed = self._class_limits(track.ident)
            growth = min(cfg.onset_speed, speed)
            zx, zy = track.observed()
            accel, reach_time = _reach(growth, 0.0, accel, speed)
            out.append(CircleObstacle(
                float(zx), float(zy), track.radius, 0.0, 0.0, growth, track.ident,
                cfg.max_inflation, accel, reach_time,
            ).shifted(max(t - track.stamp, 0.0)))
        return out

    def predict(self, t: float, inflate: bool = True) -> List[Obstacle]:
        """
        Every track as a :class:`CircleObstacle` described at time ``t``.

        Static shapes (polygons) come out as they are. Tracks classified static come out with
        zero velocity and no inflation, unless they are paused movers (seen moving within
        ``pause_memory``: a person who stopped can set off again). For the others,
        the centre is the filter prediction; with ``inflate`` the radius grows over the
        prediction gap and keeps growing as the set of positions it can reach: from
        ``inflation_sigma`` times the velocity uncertainty, accelerating at ``reach_accel``
        up to the class's speed (:meth:`reach_limits`), saturating at ``max_inflation``.
        """
        out = []
        for track in self.tracks.values():
            dt = max(t - track.stamp, 0.0)
            x, y, vx, vy = track.s
            static = track.static(self.config)
            if static and not track.paused(self.config.pause_memory):  # (track.stands)
                out.append(CircleObstacle(track.s[0], track.s[1], track.radius, ident=track.ident))
                continue
            if static and vx == 0.0 and vy == 0.0:
                vx = 1e-9  # a paused mover is still a mover
            growth = (
                min(self.config.inflation_sigma * track.speed_std(), self.config.max_growth)
                if inflate
                else 0.0
            )
            speed = math.hypot(vx, vy)
            limits = self._class_limits(track.ident)
            accel, reach_time = _reach(growth, speed, *limits) if inflate else (0.0, math.inf)
            base = CircleObstacle(
                track.s[0],
                track.s[1],
                track.radius,
                vx,
                vy,
                min(growth, limits[1] + speed),
                track.ident,
                self.config.max_inflation,
                accel,
                reach_time,
            )
            out.append(base.shifted(dt))
        out.extend(shape for shape, _ in self.shapes.values())
        return out
