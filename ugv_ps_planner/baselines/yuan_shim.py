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
Parametric polynomial replanner in the manner of Yuan & Shim (2013), for a differential drive.

Yuan and Shim plan the flat outputs ``(x, y)`` of a car-like robot as polynomials in time whose
boundary conditions fix all but one coefficient per axis, and choose that free pair ``(a, b)`` so
that the trajectory clears every obstacle predicted at constant velocity. The condition "clear of
obstacle ``i`` at time ``t``" is the outside of a circle in the ``(a, b)`` plane, so the admissible
set is the outside of a union of circles, and the optimal choice is its point nearest the origin
(the unperturbed, nominal trajectory). The plan is re-based on the measured state at sampling
times and kept when nothing has changed.

Adaptation to the differential drive (whose flat outputs are also ``(x, y)``, the heading being
``atan2(y', x')``), with ``tau = t - t_k`` and the horizon ``h = T - t_k``:

* **Nominal part.** A quintic per axis matching position, velocity and acceleration at ``t_k``
  (position and velocity ``v (cos yaw, sin yaw)`` from the state estimate, acceleration from the
  previous plan, zero at the first plan) and at ``T``: the goal position, zero acceleration and
  the velocity ``approach_speed (cos yaw_g, sin yaw_g)``. A polynomial that arrives at rest
  arrives with a heading fixed by its third derivative, not by the goal; the small approach speed
  along the goal yaw is what makes the trajectory *arrive* with the goal heading (set it to 0 to
  arrive at rest and turn in place instead). The base stops it from there in a few centimetres.
* **Free part.** ``a g(tau)`` in x and ``b g(tau)`` in y with the paper's bump
  ``g = tau^3 (h - tau)^3``, scaled here by ``64 / h^6`` so that ``max g = 1``: then ``|(a, b)|``
  is the largest deviation from the nominal path in metres. The scaling multiplies both free
  coefficients by the same constant, so the admissible set and its min-norm point are unchanged
  up to that constant.
* **Arrival time.** The smallest horizon on the geometric grid ``h_0 r^k`` (``h_0`` from the
  remaining distance and ``v_max``) whose plan respects the limits and clears the obstacles; ``T``
  is then kept between replans, as the paper does, and re-chosen on the same grid (stretched as
  far as needed) only when the current one has become infeasible.
* **Free-coefficient choice** (:func:`select_free_coefficients`). Instead of the paper's closed
  form on a line ``b = k a``, the ``(a, b)`` plane is searched directly: the exact minimiser of
  ``a^2 + b^2`` outside a union of disks is the origin, the point of one circle nearest the origin,
  or an intersection of two circles; those candidates (plus evenly spaced boundary points) are
  checked against every disk and the admissible one of least norm is returned. The circles come
  from samples every ``select_dt``; the choice is then checked every ``check_dt`` and violated
  samples are added until it holds there too (constraint generation).
* **Predictions.** Obstacles come from :class:`~ugv_ps_planner.obstacles.ObstacleTracker` (never
  ground truth) and move at their estimated constant velocity, except that a statistically
  insignificant or very small velocity is taken as zero (over a 20 s plan, a few cm/s of noise
  on a standing post would close a corridor). The tracker's radius inflation is applied for one
  sampling period ahead (``growth_horizon``): the plan is re-checked against fresh estimates at
  every sampling time anyway. ``R_i = vehicle radius + obstacle radius + margin``.
* **Tracking.** The reference ``(x, y, x', y', x'', y'')`` at ``now`` gives the feed-forward
  ``v = |(x', y')|`` (signed: negative when the reference runs behind the vehicle and reversing is
  allowed) and ``omega = (x' y'' - y' x'') / |(x', y')|^2`` (zero below ``1e-3`` m/s), corrected by
  a Kanayama-type law on the state error whose lateral loop has a fixed bandwidth (its gains
  scale with 1 / speed, so it does not stiffen at speed). With an offset reference point
  (``d > 0``) the point is fully actuated and exact feedback linearisation is used instead.
* **Turning in place.** At (near) rest with the goal more than ``rotate_threshold`` off the
  heading (a goal behind the vehicle), the planner first turns toward it and then plans; within
  ``goal_tolerance`` at the end of the plan it turns in place to the goal yaw if needed.

At each sampling time the plan is kept unless the goal changed, a new obstacle appeared, the
current plan is no longer admissible against the updated predictions, the vehicle left the plan
by more than ``tracking_error_replan`` or the plan ran out; only recomputations count as replans.
When no admissible ``(a, b)`` exists on any horizon of the grid the planner counts a solver
failure (status ``no_admissible_plan``), a fallback and a brake, commands a full-deceleration stop
and retries at every sampling time. A collision-free plan that exceeds the limits on every
horizon is used anyway (counted in ``limit_violations``): the base saturates and the feedback
copes.

Known limits of the method: the bump vanishes with two derivatives at both ends, so the free term
has almost no authority just after ``t_k`` and just before ``T`` (an obstacle close ahead, or one
near the goal at the arrival time, can only be handled by a longer horizon or not at all); one
bump gives one detour, so a slalom needs successive replans; and an obstacle sitting within
``R_i`` of the goal makes every plan inadmissible (the vehicle waits).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
import math
import time
from typing import List, Optional, Sequence, Tuple

import numpy as np
from numpy.polynomial import polynomial as npoly
from numpy.typing import NDArray

from ..core.angles import wrap_angle
from ..core.datatypes import FloatArray, Goal, ObstacleObservation, StateEstimate, Workspace
from ..core.validation import check_integer, check_number
from ..models.vehicle import VehicleParams
from ..obstacles.circle import CircleObstacle
from ..obstacles.tracking import ObstacleTracker, TrackerConfig
from ..planning.protocol import PlannerStats

#: Relative slack of the "outside the circle" test (points exactly on a boundary are admissible).
_BOUNDARY_RTOL = 1e-9
#: A kept plan may dip this far (m) below the required distance between the samples it was
#: chosen on (the samples of later checks fall elsewhere; the margin covers it).
_KEEP_SLACK = 0.01
#: Below this speed (m/s) the reference heading is taken from the acceleration, then the vehicle.
_V_EPS = 1e-3


# --------------------------------------------------------------------------- configuration
@dataclass
class YuanShimConfig:
    """
    Settings of :class:`YuanShimPlanner`.

    Attributes
    ----------
    replan_period : float
        Sampling period ``T_s`` of the re-selection, s (the paper used 1 s).
    margin : float
        Clearance kept beyond touching, m: ``R_i = vehicle radius + obstacle radius + margin``.
    goal_tolerance : float
        Position tolerance of the goal, m.
    yaw_tolerance : float
        Heading tolerance of the goal, rad.
    approach_speed : float
        Speed of the plan at the goal along the goal yaw, m/s (0: arrive at rest, then turn in
        place).
    limit_fraction : float
        Fraction of ``v_max``, ``accel_max`` and ``omega_max`` a plan may use (headroom for the
        tracking feedback), in (0, 1].
    horizon_min : float
        Shortest planning horizon ``T - t_k``, s.
    horizon_max : float
        Longest planning horizon, s (the grid stops there).
    horizon_ratio : float
        Ratio ``r > 1`` of the geometric grid of horizons (the stretch factor).
    horizon_steps : int
        Number of grid horizons tried per replan before giving up.
    check_dt : float
        Time step of the collision and limit samples along the plan, s.
    select_dt : float
        Time step of the samples whose circles start the ``(a, b)`` search, s (violations at
        the ``check_dt`` samples are added as found).
    select_rounds : int
        Rounds of that constraint generation before the horizon is given up.
    max_check_samples : int
        Cap on those samples per plan; must cover ``horizon_max / check_dt`` (checked), so the
        step never exceeds ``check_dt``.
    max_deviation : float
        Largest admissible ``|(a, b)|``, i.e. deviation from the nominal path, m.
    growth_horizon : float
        The tracker's radius inflation (velocity uncertainty, see ``CircleObstacle.radius_at``)
        is applied up to this prediction time and held beyond it, s (0 ignores it). The default,
        one sampling period, covers what the estimate can drift before the plan is checked again
        against fresh estimates; longer values make every freshly seen obstacle (inflated until
        the tracker has settled) close gaps such as a corridor, and the planner brakes.
    min_obstacle_speed : float
        Tracked obstacles estimated slower than this are predicted standing still, m/s (the
        velocity noise of a standing obstacle, extrapolated over a long plan, would otherwise
        close narrow gaps).
    velocity_sigma : float
        ... or slower than this many standard deviations of their speed estimate.
    boundary_points : int
        Extra candidate points per circle in the ``(a, b)`` search (the exact candidates are
        always included).
    exact_circles : int
        Cap on the circles whose pairwise intersections are candidates (the ones that reach
        nearest the origin); the search is exact while no more circles can be active.
    tracking_error_replan : float
        Position error from the plan that triggers a replan, m.
    k_x : float
        Longitudinal tracking gain, 1/s.
    track_bandwidth : float
        Natural frequency of the lateral tracking loop, rad/s (keep it well below what
        ``alpha_max`` lets the yaw rate follow).
    track_damping : float
        Damping ratio of the lateral tracking loop.
    k_position : float
        Position gain of the feedback-linearised law used when the reference point is offset
        (``d > 0``), 1/s.
    rotate_threshold : float
        At rest, a goal bearing more than this off the heading is first turned to in place, rad.
    rotate_speed : float
        "At rest" means ``|v|`` below this, m/s.
    align_tolerance : float
        The in-place turn toward the goal stops within this heading error, rad.
    k_rotate : float
        Gain of the in-place turns, 1/s.
    tracker : TrackerConfig
        Settings of the obstacle tracker.

    """

    replan_period: float = 0.2
    margin: float = 0.1
    goal_tolerance: float = 0.3
    yaw_tolerance: float = 0.35
    approach_speed: float = 0.2
    limit_fraction: float = 0.9
    horizon_min: float = 1.0
    horizon_max: float = 60.0
    horizon_ratio: float = 1.15
    horizon_steps: int = 30
    check_dt: float = 0.1
    select_dt: float = 0.3
    select_rounds: int = 4
    max_check_samples: int = 600
    max_deviation: float = 10.0
    growth_horizon: float = 0.2
    min_obstacle_speed: float = 0.2
    velocity_sigma: float = 2.0
    boundary_points: int = 16
    exact_circles: int = 60
    tracking_error_replan: float = 0.4
    k_x: float = 1.0
    track_bandwidth: float = 1.0
    track_damping: float = 0.8
    k_position: float = 2.0
    rotate_threshold: float = 1.2
    rotate_speed: float = 0.15
    align_tolerance: float = 0.1
    k_rotate: float = 3.0
    tracker: TrackerConfig = field(default_factory=TrackerConfig)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first invalid field."""
        positive = (
            "replan_period",
            "goal_tolerance",
            "yaw_tolerance",
            "horizon_min",
            "horizon_max",
            "check_dt",
            "select_dt",
            "max_deviation",
            "tracking_error_replan",
            "k_x",
            "track_bandwidth",
            "track_damping",
            "k_position",
            "rotate_threshold",
            "align_tolerance",
            "k_rotate",
        )
        for name in positive:
            check_number(name, getattr(self, name), low=0.0, strict=True)
        for name in (
            "margin",
            "approach_speed",
            "growth_horizon",
            "min_obstacle_speed",
            "velocity_sigma",
            "rotate_speed",
        ):
            check_number(name, getattr(self, name), low=0.0)
        check_number("limit_fraction", self.limit_fraction, 0.0, 1.0, strict=True)
        check_number("horizon_ratio", self.horizon_ratio, low=1.0, strict=True)
        for name, low in (
            ("horizon_steps", 1),
            ("max_check_samples", 4),
            ("boundary_points", 0),
            ("exact_circles", 2),
            ("select_rounds", 1),
        ):
            check_integer(name, getattr(self, name), low)
        if self.horizon_max < self.horizon_min:
            raise ValueError(
                f"horizon_max: must be >= horizon_min ({self.horizon_min}), got "
                f"{self.horizon_max!r}"
            )
        if self.max_check_samples * self.check_dt < self.horizon_max:
            raise ValueError(
                "max_check_samples: must be >= horizon_max / check_dt = "
                f"{self.horizon_max / self.check_dt:.0f}, "
                f"got {self.max_check_samples!r}"
            )
        if not isinstance(self.tracker, TrackerConfig):
            raise ValueError(f"tracker: must be a TrackerConfig, got {self.tracker!r}")


# --------------------------------------------------------------------------- polynomials
def quintic_coefficients(
    p0: float, v0: float, a0: float, pf: float, vf: float, af: float, horizon: float
) -> FloatArray:
    """
    Ascending coefficients of the quintic on ``[0, horizon]`` with the given end conditions.

    Parameters
    ----------
    p0, v0, a0 : float
        Value, first and second derivative at ``tau = 0``.
    pf, vf, af : float
        The same at ``tau = horizon``.
    horizon : float
        Length of the interval (> 0).

    Returns
    -------
    ndarray, shape (6,)
        ``c`` with ``p(tau) = sum c_k tau^k``.

    """
    h = float(horizon)
    c0, c1, c2 = p0, v0, 0.5 * a0
    # Residuals at tau = h after the first three terms, solved for c3, c4, c5.
    r0 = pf - (c0 + c1 * h + c2 * h**2)
    r1 = vf - (c1 + 2.0 * c2 * h)
    r2 = af - 2.0 * c2
    m = np.array(
        [[h**3, h**4, h**5], [3 * h**2, 4 * h**3, 5 * h**4], [6 * h, 12 * h**2, 20 * h**3]]
    )
    c3, c4, c5 = np.linalg.solve(m, np.array([r0, r1, r2]))
    return np.array([c0, c1, c2, c3, c4, c5], dtype=float)


def bump_coefficients(horizon: float) -> FloatArray:
    """
    Ascending coefficients of ``g(tau) = 64 tau^3 (horizon - tau)^3 / horizon^6``.

    ``g`` and its first two derivatives vanish at both ends, and ``max g = g(horizon / 2) = 1``.
    """
    h = float(horizon)
    base = npoly.polymul(npoly.polypow([0.0, 1.0], 3), npoly.polypow([h, -1.0], 3))
    return base * (64.0 / h**6)


@dataclass
class PolynomialPlan:
    """
    A planned trajectory ``p(t) = nominal(tau) + (a, b) g(tau)``, ``tau = t - t0`` in [0, horizon].

    Attributes
    ----------
    t0 : float
        Sampling time ``t_k`` the plan starts at, s.
    horizon : float
        ``T - t_k``, s.
    cx, cy : ndarray
        Ascending coefficients of the nominal quintics.
    cg : ndarray
        Ascending coefficients of the bump ``g``.
    a, b : float
        Free coefficients.

    """

    t0: float
    horizon: float
    cx: FloatArray
    cy: FloatArray
    cg: FloatArray
    a: float = 0.0
    b: float = 0.0

    @property
    def t_end(self) -> float:
        """Arrival time ``T``, s."""
        return self.t0 + self.horizon

    def with_free(self, a: float, b: float) -> "PolynomialPlan":
        """Return the same nominal plan with other free coefficients."""
        return dataclasses.replace(self, a=float(a), b=float(b))

    def coefficients(self) -> Tuple[FloatArray, FloatArray]:
        """Ascending coefficients of the full x and y polynomials."""
        cx = npoly.polyadd(self.cx, self.a * self.cg)
        cy = npoly.polyadd(self.cy, self.b * self.cg)
        return cx, cy

    def evaluate(self, t: object) -> Tuple[FloatArray, FloatArray, FloatArray]:
        """
        Position, velocity and acceleration at absolute times ``t`` (clamped to the plan).

        Returns three arrays of shape ``(n, 2)``.
        """
        tau = np.clip(np.atleast_1d(np.asarray(t, dtype=float)) - self.t0, 0.0, self.horizon)
        out = []
        for c in self.coefficients():
            d1 = npoly.polyder(c)
            out.append(
                (
                    npoly.polyval(tau, c),
                    npoly.polyval(tau, d1),
                    npoly.polyval(tau, npoly.polyder(d1)),
                )
            )
        (x, vx, ax), (y, vy, ay) = out
        return np.stack([x, y], 1), np.stack([vx, vy], 1), np.stack([ax, ay], 1)


# --------------------------------------------------------------------------- (a, b) selection
def free_term_circles(
    nominal: FloatArray, bump: FloatArray, centres: FloatArray, radii: FloatArray
) -> Tuple[FloatArray, FloatArray]:
    """
    Return the circles of the ``(a, b)`` plane that the collision-avoidance condition excludes.

    ``|nominal_j + (a, b) g_j - o_ij| >= R_ij`` is
    ``|(a, b) - (o_ij - nominal_j) / g_j| >= R_ij / g_j``: the outside of a circle. Samples with
    ``g_j = 0`` (the end points) are left out; the free term cannot act there.

    Parameters
    ----------
    nominal : ndarray, shape (n, 2)
        Nominal positions at the sample times.
    bump : ndarray, shape (n,)
        ``g`` at the sample times.
    centres : ndarray, shape (n, m, 2)
        Predicted obstacle centres at the sample times.
    radii : ndarray, shape (n, m)
        Required centre distances ``R_ij``.

    Returns
    -------
    tuple of ndarray
        Circle centres ``(k, 2)`` and radii ``(k,)`` in the ``(a, b)`` plane, obstacle by obstacle.

    """
    keep = bump > 0.0
    if not np.any(keep) or centres.shape[1] == 0:
        return np.zeros((0, 2)), np.zeros(0)
    g = bump[keep][:, None]
    c = (centres[keep] - nominal[keep][:, None, :]) / g[..., None]
    r = radii[keep] / g
    # Obstacle-major order: consecutive circles belong to one obstacle at neighbouring times.
    return c.transpose(1, 0, 2).reshape(-1, 2), r.T.reshape(-1)


def _outside_all(points: FloatArray, centres: FloatArray, radii: FloatArray) -> NDArray[np.bool_]:
    """
    Which points lie outside (or on) every circle.

    The circles are tried in growing blocks, largest first, and only the points still admissible
    go on to the next block, so that a crowded plane costs little.
    """
    ok = np.ones(len(points), dtype=bool)
    if len(centres) == 0 or len(points) == 0:
        return ok
    order = np.argsort(-radii, kind="stable")
    centres, radii = centres[order], radii[order]
    limit = (radii * (1.0 - _BOUNDARY_RTOL)) ** 2 - (centres**2).sum(1)
    alive = np.arange(len(points))
    sq = (points**2).sum(1)
    start, size = 0, 64
    while start < len(centres) and len(alive):
        sl = slice(start, start + size)
        start, size = start + size, 512
        for lo in range(0, len(alive), 2048):  # chunks bound the memory of the distance table
            idx = alive[lo:lo + 2048]
            # |p - c|^2 - |c|^2 = |p|^2 - 2 p.c, compared without forming the differences.
            d2 = sq[idx][:, None] - 2.0 * (points[idx] @ centres[sl].T)
            ok[idx] = np.all(d2 >= limit[sl][None, :], axis=1)
        alive = alive[ok[alive]]
    return ok


def _drop_contained(
    centres: FloatArray, radii: FloatArray, reach: int = 8
) -> Tuple[FloatArray, FloatArray]:
    """
    Remove disks that lie inside one of their ``reach`` neighbours on either side.

    The union is unchanged. Consecutive disks (neighbouring sample times of one obstacle) are the
    ones that nest, so comparing neighbours only keeps the cost linear.
    """
    n = len(centres)
    drop = np.zeros(n, dtype=bool)
    for k in range(1, min(reach, n - 1) + 1):
        gap = np.hypot(*(centres[k:] - centres[:-k]).T)
        # i = j + k inside j, or j inside i; equal disks drop the later one. A disk is dropped
        # only inside a larger (or equal and earlier) one, so by transitivity every dropped disk
        # lies inside a kept one.
        inner_later = gap + radii[k:] <= radii[:-k]
        inner_earlier = (gap + radii[:-k] <= radii[k:]) & ~inner_later
        drop[k:] |= inner_later
        drop[:-k] |= inner_earlier
    return centres[~drop], radii[~drop]


def _circle_intersections(centres: FloatArray, radii: FloatArray) -> FloatArray:
    """All pairwise intersection points of the given circles, shape ``(k, 2)``."""
    n = len(centres)
    if n < 2:
        return np.zeros((0, 2))
    i, j = np.triu_indices(n, 1)
    c1, c2, r1, r2 = centres[i], centres[j], radii[i], radii[j]
    delta = c2 - c1
    d = np.hypot(delta[:, 0], delta[:, 1])
    ok = (d > 1e-12) & (d <= r1 + r2) & (d >= np.abs(r1 - r2))
    if not np.any(ok):
        return np.zeros((0, 2))
    c1, delta, d, r1, r2 = c1[ok], delta[ok], d[ok], r1[ok], r2[ok]
    along = (r1**2 - r2**2 + d**2) / (2.0 * d)
    h = np.sqrt(np.maximum(r1**2 - along**2, 0.0))
    unit = delta / d[:, None]
    perp = np.stack([-unit[:, 1], unit[:, 0]], 1)
    base = c1 + along[:, None] * unit
    return np.concatenate([base + h[:, None] * perp, base - h[:, None] * perp])


def admissible_candidates(
    centres: FloatArray,
    radii: FloatArray,
    boundary_points: int = 16,
    max_norm: float = math.inf,
    max_exact: int = 60,
) -> FloatArray:
    """
    Admissible ``(a, b)`` candidates (outside every circle), sorted by increasing norm.

    The candidates are the origin, the point of each circle nearest the origin, ``boundary_points``
    evenly spaced points on each circle and the pairwise intersections of the circles that can be
    active at the optimum (those whose nearest point is no farther than the best candidate found
    without intersections; at most ``max_exact`` of them). The first row is therefore the exact
    minimiser of ``a^2 + b^2`` outside the union of the disks (unless more than ``max_exact``
    circles qualify, when it is the best among the candidates).

    Parameters
    ----------
    centres : ndarray, shape (k, 2)
        Circle centres in the ``(a, b)`` plane.
    radii : ndarray, shape (k,)
        Circle radii.
    boundary_points : int
        Evenly spaced extra candidates per circle.
    max_norm : float
        Candidates with a larger norm are discarded (and circles lying entirely beyond it
        ignored).
    max_exact : int
        Cap on the circles whose pairwise intersections are computed.

    Returns
    -------
    ndarray, shape (p, 2)
        Admissible candidates, nearest the origin first; empty when there is none.

    """
    centres = np.asarray(centres, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    dist = np.hypot(centres[:, 0], centres[:, 1])
    near = dist - radii
    relevant = near <= max_norm
    centres, radii = _drop_contained(centres[relevant], radii[relevant])
    origin = np.zeros((1, 2))
    if len(centres) == 0:
        return origin
    dist = np.hypot(centres[:, 0], centres[:, 1])
    near = dist - radii
    direction = np.where(
        dist[:, None] > 1e-12, centres / np.maximum(dist, 1e-12)[:, None], [[1.0, 0.0]]
    )
    cands = np.concatenate([origin, centres - radii[:, None] * direction])
    ok = _outside_all(cands, centres, radii)
    # Only circles whose nearest point is within the best norm found so far can be active.
    bound = float(np.hypot(*cands[ok].T).min()) if np.any(ok) else max_norm
    if math.isfinite(bound):
        active = np.flatnonzero(near <= bound + 1e-9 * (1.0 + bound))
    else:
        active = np.arange(len(centres))
    active = active[np.argsort(near[active], kind="stable")][:max_exact]
    found = [cands[ok]]
    if boundary_points > 0 and len(active):
        phi = np.linspace(0.0, 2.0 * math.pi, boundary_points, endpoint=False)
        ring = np.stack([np.cos(phi), np.sin(phi)], 1)
        pts = (centres[active, None, :] + radii[active, None, None] * ring[None]).reshape(-1, 2)
        found.append(pts[_outside_all(pts, centres, radii)])
    inter = _circle_intersections(centres[active], radii[active])
    if len(inter):
        inter = inter[np.hypot(inter[:, 0], inter[:, 1]) <= max_norm]
        found.append(inter[_outside_all(inter, centres, radii)])
    cands = np.concatenate(found)
    norms = np.hypot(cands[:, 0], cands[:, 1]) if len(cands) else np.zeros(0)
    keep = norms <= max_norm
    cands, norms = cands[keep], norms[keep]
    return cands[np.argsort(norms, kind="stable")]


def select_free_coefficients(
    centres: FloatArray,
    radii: FloatArray,
    boundary_points: int = 16,
    max_norm: float = math.inf,
) -> Optional[FloatArray]:
    """
    Return the admissible ``(a, b)`` minimising ``a^2 + b^2``: outside every circle, or None.

    Returns the origin when it lies outside every circle (no obstacle interferes with the
    nominal plan). See :func:`admissible_candidates`.
    """
    cands = admissible_candidates(centres, radii, boundary_points, max_norm)
    return cands[0].copy() if len(cands) else None


# --------------------------------------------------------------------------- tracking
def reference_velocity(state: StateEstimate, offset_d: float) -> FloatArray:
    """Velocity of the reference point from a state estimate."""
    c, s = math.cos(state.yaw), math.sin(state.yaw)
    return np.array(
        [state.v * c - offset_d * state.omega * s, state.v * s + offset_d * state.omega * c]
    )


def flat_feedforward(vel: FloatArray, acc: FloatArray) -> Tuple[float, float, float]:
    """
    Heading, speed and yaw rate of a unicycle following a flat-output reference.

    Returns ``(yaw, speed, omega)`` with ``yaw = atan2(y', x')``, ``speed = |(x', y')|`` and
    ``omega = (x' y'' - y' x'') / speed^2`` (0 below ``1e-3`` m/s; the heading then comes from
    the acceleration, or is NaN when that vanishes too).
    """
    speed = float(math.hypot(vel[0], vel[1]))
    if speed > _V_EPS:
        return (
            math.atan2(vel[1], vel[0]),
            speed,
            float((vel[0] * acc[1] - vel[1] * acc[0]) / speed**2),
        )
    if math.hypot(acc[0], acc[1]) > 1e-6:
        return math.atan2(acc[1], acc[0]), speed, 0.0
    return math.nan, speed, 0.0


def tracking_command(
    state: StateEstimate,
    pos: FloatArray,
    vel: FloatArray,
    acc: FloatArray,
    gains: Tuple[float, float, float],
    allow_reverse: bool,
) -> Tuple[float, float]:
    """
    Kanayama-type tracking law for the axle point (``d = 0``).

    With the errors ``(e_x, e_y, e_th)`` of the reference in the vehicle frame,
    ``v = v_r cos e_th + k_x e_x`` and ``omega = omega_r + 2 zeta w_n sin e_th + w_n^2 e_y / v_r``:
    the linearised lateral error then obeys ``e_y'' + 2 zeta w_n e_y' + w_n^2 e_y = 0`` at any
    speed (``|v_r|`` is floored at 0.5 m/s in the lateral gain). ``gains = (k_x, w_n, zeta)``.

    The reference runs forward when its direction is within 90 degrees of the vehicle heading and
    in reverse otherwise (when allowed), so a cusp of the flat outputs is driven through by
    reversing instead of by an instant half turn.
    """
    k_x, w_n, zeta = gains
    yaw_r, speed, omega_r = flat_feedforward(vel, acc)
    if math.isnan(yaw_r):
        yaw_r = state.yaw
    v_r = speed
    if allow_reverse and math.cos(yaw_r - state.yaw) < 0.0:
        yaw_r += math.pi
        v_r = -speed
    c, s = math.cos(state.yaw), math.sin(state.yaw)
    dx, dy = pos[0] - state.x, pos[1] - state.y
    e_x = c * dx + s * dy
    e_y = -s * dx + c * dy
    e_th = float(wrap_angle(yaw_r - state.yaw))
    v = v_r * math.cos(e_th) + k_x * e_x
    lateral = w_n**2 / max(abs(v_r), 0.5) * (1.0 if v_r >= 0.0 else -1.0)
    omega = omega_r + 2.0 * zeta * w_n * math.sin(e_th) + lateral * e_y
    return v, omega


def offset_point_command(
    state: StateEstimate, pos: FloatArray, vel: FloatArray, k_position: float, offset_d: float
) -> Tuple[float, float]:
    """
    Exact feedback linearisation of the offset reference point (``d > 0``).

    ``(x', y') = R(yaw) (v, d omega)``, so ``(v, omega)`` follows from the desired point velocity
    ``vel + k_position (pos - p)``.
    """
    want = vel + k_position * (pos - np.array([state.x, state.y]))
    c, s = math.cos(state.yaw), math.sin(state.yaw)
    return float(c * want[0] + s * want[1]), float((-s * want[0] + c * want[1]) / offset_d)


def turn_command(error: float, gain: float, omega_max: float, alpha_max: float) -> float:
    """Yaw rate of an in-place turn: proportional, capped so the turn can stop in time."""
    cap = min(omega_max, math.sqrt(2.0 * alpha_max * abs(error)))
    return float(np.clip(gain * error, -cap, cap))


def brake_command(
    state: StateEstimate, vehicle: VehicleParams, period: float
) -> Tuple[float, float]:
    """Return the emergency-stop command: ``(v, omega)`` stepped toward 0 at full deceleration."""
    dv = vehicle.accel_max * period
    dw = vehicle.alpha_max * period
    v = math.copysign(max(abs(state.v) - dv, 0.0), state.v) if math.isfinite(state.v) else 0.0
    w = (
        math.copysign(max(abs(state.omega) - dw, 0.0), state.omega)
        if math.isfinite(state.omega)
        else 0.0
    )
    return v, w


# --------------------------------------------------------------------------- the planner
class YuanShimPlanner:
    """
    Parametric polynomial replanner (Yuan & Shim 2013) implementing ``LocalPlanner``.

    Parameters
    ----------
    vehicle : VehicleParams, optional
        Vehicle geometry and limits (defaults: the seed's).
    config : YuanShimConfig, optional
        Planner settings.
    workspace : Workspace, optional
        Bounds the planned reference point must stay inside (``vehicle.radius`` from the edges);
        None: unbounded.
    goal_tolerance, yaw_tolerance : float, optional
        Override the goal tolerances of ``config``.

    Attributes
    ----------
    name : str
        ``"yuan_shim"``.
    stats : PlannerStats
        Replans (recomputations only; a kept plan is not counted), their wall times, failures
        (no admissible plan), fallbacks and brakes (each failed computation brakes).
    tracker : ObstacleTracker
        The velocity estimator fed by :meth:`update`.
    limit_violations : int
        Plans used although they exceed the limits.

    """

    name = "yuan_shim"

    def __init__(
        self,
        vehicle: Optional[VehicleParams] = None,
        config: Optional[YuanShimConfig] = None,
        workspace: Optional[Workspace] = None,
        goal_tolerance: Optional[float] = None,
        yaw_tolerance: Optional[float] = None,
    ) -> None:
        self.vehicle = vehicle or VehicleParams()
        cfg = config or YuanShimConfig()
        overrides = {
            k: v
            for k, v in (("goal_tolerance", goal_tolerance), ("yaw_tolerance", yaw_tolerance))
            if v is not None
        }
        self.config = dataclasses.replace(cfg, **overrides) if overrides else cfg
        self.workspace = workspace
        self.tracker = ObstacleTracker(self.config.tracker)
        self.stats = PlannerStats()
        self._goal: Optional[Goal] = None
        self._plan: Optional[PolynomialPlan] = None
        self._arrival: Optional[float] = None
        self._pending: Optional[str] = None
        self._mode = "idle"  # idle | track | rotate | align | done
        self._last_sample = -math.inf
        self._reached = False
        self._braking = False
        #: Plans used although they exceed the limits (no horizon of the grid satisfied them).
        self.limit_violations = 0

    # ------------------------------------------------------------------ protocol
    @property
    def goal_reached(self) -> bool:
        """Return True once the goal tolerances are met (the planner then commands a stop)."""
        return self._reached

    @property
    def plan(self) -> Optional[PolynomialPlan]:
        """Return the current polynomial plan; None while turning in place, braking or idle."""
        return self._plan

    @property
    def mode(self) -> str:
        """``idle``, ``track``, ``rotate`` (turning toward the goal), ``align`` or ``done``."""
        return self._mode

    def set_goal(self, goal: Goal, now: float) -> None:
        """Set (or change) the goal; the next update replans at once with a new arrival time."""
        for name in ("x", "y", "yaw"):
            if not math.isfinite(getattr(goal, name)):
                raise ValueError(f"goal.{name}: must be finite, got {getattr(goal, name)!r}")
        self._goal = goal
        self._plan = None
        self._arrival = None
        self._pending = "goal"
        self._mode = "track"
        self._reached = False

    def clear_goal(self) -> None:
        """Forget the goal: the vehicle stops."""
        self._goal = None
        self._plan = None
        self._arrival = None
        self._pending = None
        self._mode = "idle"
        self._reached = False

    def update(
        self, state: StateEstimate, observations: Sequence[ObstacleObservation], now: float
    ) -> None:
        """Track the obstacles; at sampling times (or at once on a trigger) re-select the plan."""
        valid = [o for o in observations if o.is_valid()]
        created = self.tracker.update(valid, now)
        if not state.is_finite():
            return
        self._step(state, now, "new_obstacle" if created else None)

    def command(self, state: StateEstimate, now: float) -> Tuple[float, float]:
        """Return the ``(v, omega)`` command at ``now``: plan feed-forward + tracking feedback."""
        if self._goal is None or not state.is_finite():
            return 0.0, 0.0
        if self._pending is not None:
            self._step(state, now, None)
        if self._reached or self._check_reached(state, now):
            return 0.0, 0.0
        cfg, veh = self.config, self.vehicle
        if self._mode == "align":
            err = float(wrap_angle(self._goal.yaw - state.yaw))
            return self._clip(0.0, turn_command(err, cfg.k_rotate, veh.omega_max, veh.alpha_max))
        if self._mode == "rotate":
            err = float(wrap_angle(self._bearing(state) - state.yaw))
            return self._clip(0.0, turn_command(err, cfg.k_rotate, veh.omega_max, veh.alpha_max))
        if self._plan is None:
            return brake_command(state, veh, cfg.replan_period)
        pos, vel, acc = (arr[0] for arr in self._plan.evaluate(now))
        if now >= self._plan.t_end:
            vel, acc = vel.copy(), np.zeros(2)
        if veh.offset_d > 0.0:
            v, w = offset_point_command(state, pos, vel, cfg.k_position, veh.offset_d)
        else:
            gains = (cfg.k_x, cfg.track_bandwidth, cfg.track_damping)
            v, w = tracking_command(state, pos, vel, acc, gains, veh.speed_min < 0.0)
        return self._clip(v, w)

    def plan_samples(self, now: float, count: int = 40) -> Optional[FloatArray]:
        """Return the current plan from ``now`` to arrival as rows ``(t, x, y)``, or None."""
        if self._plan is None or self._goal is None or self._reached or count < 1:
            return None
        t_end = max(self._plan.t_end, now)
        times = np.linspace(now, t_end, count) if count > 1 else np.array([now])
        pos = self._plan.evaluate(times)[0]
        return np.column_stack([times, pos])

    # ------------------------------------------------------------------ sampling-time logic
    def _step(self, state: StateEstimate, now: float, trigger: Optional[str]) -> None:
        """Decide to keep, recompute or suspend the plan (at a sampling time or on a trigger)."""
        if self._goal is None or self._reached:
            self._pending = None
            return
        reason = self._pending or trigger
        due = now - self._last_sample >= self.config.replan_period - 1e-9
        if reason is None and not due:
            return
        self._pending = None
        self._last_sample = now
        if self._check_reached(state, now):
            return
        cfg = self.config
        dist = math.hypot(self._goal.x - state.x, self._goal.y - state.y)
        ending = self._plan is None or now >= self._plan.t_end - cfg.replan_period
        if (dist <= cfg.goal_tolerance and ending) or (
            self._mode == "align" and dist <= 1.5 * cfg.goal_tolerance
        ):
            self._mode, self._plan = "align", None
            return
        if self._mode == "align":
            reason = reason or "left_goal"
        off = abs(float(wrap_angle(self._bearing(state) - state.yaw)))
        at_rest = abs(state.v) <= cfg.rotate_speed
        if self._mode == "rotate":
            if off > cfg.align_tolerance:
                return
            reason = "rotated"
        elif at_rest and off > cfg.rotate_threshold and dist > 2.0 * cfg.goal_tolerance:
            self._mode, self._plan, self._arrival = "rotate", None, None
            return
        self._mode = "track"
        if reason is None:
            reason = self._keep_or_replan_reason(state, now)
            if reason is None:
                return
        self._replan(state, now, reason)

    def _keep_or_replan_reason(self, state: StateEstimate, now: float) -> Optional[str]:
        """Why the current plan cannot be kept at this sampling time (None: keep it)."""
        plan = self._plan
        if plan is None:
            return "retry"
        if now >= plan.t_end:
            return "overrun"
        pos = plan.evaluate(now)[0][0]
        if math.hypot(pos[0] - state.x, pos[1] - state.y) > self.config.tracking_error_replan:
            return "tracking_error"
        if not self._plan_admissible(plan, state, now):
            return "predicted_collision"
        return None

    def _replan(self, state: StateEstimate, now: float, reason: str) -> None:
        """Recompute the plan from the measured state; brake when nothing admissible exists."""
        start = time.perf_counter()
        self.stats.replans += 1
        self.stats.count_reason(reason)
        plan = self._search(
            state, now, reset_arrival=reason in ("goal", "rotated", "overrun", "left_goal")
        )
        self.stats.solve_times.append(time.perf_counter() - start)
        if plan is None:
            self.stats.count_failure("no_admissible_plan")
            self.stats.fallbacks += 1
            self.stats.brakes += 1
            self._plan = None
            self._braking = True
            return
        if not self._within_limits(plan):
            self.limit_violations += 1
        self._plan = plan
        self._arrival = plan.t_end
        self._braking = False

    # ------------------------------------------------------------------ planning
    def _search(
        self, state: StateEstimate, now: float, reset_arrival: bool
    ) -> Optional[PolynomialPlan]:
        """
        Try the kept arrival time, then the horizon grid; return the first admissible plan.

        The grid runs ``h_0 r^k`` from
        ``h_0 = max(horizon_min, distance / (limit_fraction v_max))`` up to ``horizon_max``: the
        first horizon whose plan respects the limits and clears the obstacles wins, i.e. the
        arrival time is stretched just as far as needed. A collision-free plan that exceeds the
        limits on every horizon is returned as a last resort (the base saturates and the feedback
        copes); None when nothing is collision-free.
        """
        cfg, goal = self.config, self._goal
        assert goal is not None
        p0 = np.array([state.x, state.y])
        v0 = reference_velocity(state, self.vehicle.offset_d)
        a0 = np.zeros(2)
        if self._plan is not None and not self._braking and now <= self._plan.t_end:
            a0 = self._plan.evaluate(now)[2][0]
        dist = math.hypot(goal.x - p0[0], goal.y - p0[1])
        lower = min(
            max(cfg.horizon_min, dist / (cfg.limit_fraction * self.vehicle.v_max)), cfg.horizon_max
        )
        grid = [lower * cfg.horizon_ratio**k for k in range(cfg.horizon_steps)]
        horizons = [h for h in grid if h <= cfg.horizon_max * (1.0 + 1e-9)]
        if (
            not reset_arrival
            and self._arrival is not None
            and lower <= self._arrival - now <= cfg.horizon_max
        ):
            horizons.insert(0, self._arrival - now)
        vf = cfg.approach_speed * np.array([math.cos(goal.yaw), math.sin(goal.yaw)])
        obstacles = self._predict(now)
        backup: Optional[PolynomialPlan] = None
        for h in horizons:
            nominal = PolynomialPlan(
                now,
                h,
                quintic_coefficients(p0[0], v0[0], a0[0], goal.x, vf[0], 0.0, h),
                quintic_coefficients(p0[1], v0[1], a0[1], goal.y, vf[1], 0.0, h),
                bump_coefficients(h),
            )
            if not self._within_limits(nominal):
                continue
            plan = self._choose_free(nominal, obstacles, p0)
            if plan is None:
                continue
            if self._within_limits(plan):
                return plan
            backup = backup or plan
        return backup

    def _sample_times(self, plan: PolynomialPlan, start: float) -> FloatArray:
        """Absolute sample times from ``start`` to the arrival time."""
        span = max(plan.t_end - start, 0.0)
        n = (
            int(min(max(math.ceil(span / self.config.check_dt), 2), self.config.max_check_samples))
            + 1
        )
        return np.linspace(start, plan.t_end, n)

    def _obstacle_geometry(
        self, obstacles: Sequence[CircleObstacle], times: FloatArray, now: float, p0: FloatArray
    ) -> Tuple[FloatArray, FloatArray]:
        """
        Predicted centres ``(n, m, 2)`` and required distances ``(n, m)`` at ``times``.

        The required distance is vehicle radius + (grown) obstacle radius + margin, relaxed for an
        obstacle already closer than that at ``now`` to its current distance (but never below the
        touching distance), so that a plan can lead out of the margin.
        """
        tau = times - now
        if not obstacles:
            return np.zeros((len(times), 0, 2)), np.zeros((len(times), 0))
        centres = np.stack([ob.position(tau) for ob in obstacles], axis=1)
        grow = np.minimum(tau, self.config.growth_horizon)
        base = np.array([ob.radius for ob in obstacles])[None, :] + self.vehicle.radius
        radii = np.stack([ob.radius_at(grow) for ob in obstacles], axis=1)
        required = radii + self.vehicle.radius + self.config.margin
        d0 = np.hypot(*(centres[0] - p0).T)
        relaxed = np.maximum(d0 - 1e-3, base[0])
        required = np.minimum(required, np.where(d0 < required[0], relaxed, np.inf)[None, :])
        return centres, required

    def _choose_free(
        self, nominal: PolynomialPlan, obstacles: Sequence[CircleObstacle], p0: FloatArray
    ) -> Optional[PolynomialPlan]:
        """
        Return the nominal plan with the min-norm admissible ``(a, b)`` in the workspace, or None.

        Constraint generation: the circles of every ``select_dt`` start the search; the choice is
        then checked at every ``check_dt`` sample, the violated samples join the circle set and
        the search repeats (at most ``select_rounds`` times), so that the result is admissible at
        every ``check_dt`` sample at a fraction of the cost.
        """
        cfg = self.config
        times = self._sample_times(nominal, nominal.t0)
        pos = nominal.evaluate(times)[0]
        if not obstacles:
            return self._first_inside(nominal, np.zeros((1, 2)))
        centres, required = self._obstacle_geometry(obstacles, times, nominal.t0, p0)
        end_gap = np.hypot(*(centres[-1] - pos[-1]).T) - required[-1]
        if np.any(end_gap < 0.0):  # the goal is occupied at the arrival time
            return None
        bump = npoly.polyval(times - nominal.t0, nominal.cg)
        stride = max(int(round(cfg.select_dt / cfg.check_dt)), 1)
        use = np.zeros(len(times), dtype=bool)
        use[::stride] = True
        use[-1] = True
        for _ in range(cfg.select_rounds):
            circles = free_term_circles(pos[use], bump[use], centres[use], required[use])
            cands = admissible_candidates(
                circles[0], circles[1], cfg.boundary_points, cfg.max_deviation, cfg.exact_circles
            )
            plan = self._first_inside(nominal, cands)
            if plan is None:
                return None
            full = pos + bump[:, None] * np.array([plan.a, plan.b])
            gap = (
                np.hypot(full[:, None, 0] - centres[..., 0], full[:, None, 1] - centres[..., 1])
                - required
            )
            bad = np.any(gap < -1e-6, axis=1) & ~use
            if not np.any(bad):
                return plan
            use |= bad
        return None

    def _first_inside(
        self, nominal: PolynomialPlan, cands: FloatArray
    ) -> Optional[PolynomialPlan]:
        """Return the nominal plan with the first candidate ``(a, b)`` that fits the workspace."""
        if self.workspace is None:
            return nominal.with_free(*cands[0]) if len(cands) else None
        for ab in cands[:50]:
            plan = nominal.with_free(*ab)
            if self._inside_workspace(plan):
                return plan
        return None

    def _inside_workspace(self, plan: PolynomialPlan) -> bool:
        """Return True when the sampled plan stays inside the workspace."""
        if self.workspace is None:
            return True
        pos = plan.evaluate(self._sample_times(plan, plan.t0))[0]
        return all(
            self.workspace.contains(float(x), float(y), self.vehicle.radius) for x, y in pos
        )

    def _within_limits(self, plan: PolynomialPlan) -> bool:
        """
        Return True when speed, tangential acceleration and yaw rate keep within the limits.

        Each must stay within the allowed fraction (``limit_fraction``) of its limit.
        """
        f, veh = self.config.limit_fraction, self.vehicle
        _, vel, acc = plan.evaluate(self._sample_times(plan, plan.t0))
        speed = np.hypot(vel[:, 0], vel[:, 1])
        if speed.max() > f * veh.v_max + 1e-9:
            return False
        moving = speed > 0.05
        if not np.any(moving):
            return bool(np.hypot(acc[:, 0], acc[:, 1]).max() <= f * veh.accel_max)
        vm, am, sm = vel[moving], acc[moving], speed[moving]
        tangential = (vm * am).sum(1) / sm
        omega = (vm[:, 0] * am[:, 1] - vm[:, 1] * am[:, 0]) / sm**2
        return bool(
            np.abs(tangential).max() <= f * veh.accel_max
            and np.abs(omega).max() <= f * veh.omega_max
        )

    def _plan_admissible(self, plan: PolynomialPlan, state: StateEstimate, now: float) -> bool:
        """Return True when the rest of the plan clears every obstacle as predicted now."""
        obstacles = self._predict(now)
        if not obstacles:
            return True
        times = self._sample_times(plan, now)
        pos = plan.evaluate(times)[0]
        centres, required = self._obstacle_geometry(
            obstacles, times, now, np.array([state.x, state.y])
        )
        gap = (
            np.hypot(pos[:, None, 0] - centres[..., 0], pos[:, None, 1] - centres[..., 1])
            - required
        )
        return bool(gap.min() >= -_KEEP_SLACK)

    # ------------------------------------------------------------------ helpers
    def _predict(self, now: float) -> List[CircleObstacle]:
        """
        Return the tracked obstacles described at ``now``, insignificant velocities zeroed.

        A speed below ``min_obstacle_speed`` or below ``velocity_sigma`` standard deviations of
        its estimate (a track seen only a few times) is taken as zero: the plan reaches tens of
        seconds ahead, where such a velocity would shift a standing obstacle by metres.
        """
        cfg = self.config
        out = []
        for ob in self.tracker.predict(now):
            if ob.moving:
                track = self.tracker.tracks.get(ob.ident)
                sigma = track.speed_std() if track is not None else 0.0
                if math.hypot(ob.vx, ob.vy) < max(
                    cfg.min_obstacle_speed, cfg.velocity_sigma * sigma
                ):
                    ob = dataclasses.replace(ob, vx=0.0, vy=0.0)
            out.append(ob)
        return out

    def _bearing(self, state: StateEstimate) -> float:
        """Direction from the vehicle to the goal."""
        assert self._goal is not None
        return math.atan2(self._goal.y - state.y, self._goal.x - state.x)

    def _check_reached(self, state: StateEstimate, now: float) -> bool:
        """
        Latch ``goal_reached`` when both tolerances are met.

        While a plan is being tracked, only in its last sampling period: the plan ends at the goal
        with the goal heading, so the vehicle is not stopped at the edge of the tolerance circle
        while it is still turning in.
        """
        if self._goal is None:
            return False
        plan = self._plan
        if (
            self._mode == "track"
            and plan is not None
            and now < plan.t_end - self.config.replan_period
        ):
            return False
        dist = math.hypot(self._goal.x - state.x, self._goal.y - state.y)
        yaw_err = abs(float(wrap_angle(self._goal.yaw - state.yaw)))
        if dist <= self.config.goal_tolerance and yaw_err <= self.config.yaw_tolerance:
            self._reached = True
            self._mode = "done"
            self._plan = None
        return self._reached

    def _clip(self, v: float, omega: float) -> Tuple[float, float]:
        """Bound a command by the velocity limits; a non-finite one becomes a stop."""
        if not (math.isfinite(v) and math.isfinite(omega)):
            return 0.0, 0.0
        veh = self.vehicle
        return float(np.clip(v, veh.speed_min, veh.v_max)), float(
            np.clip(omega, -veh.omega_max, veh.omega_max)
        )


__all__: List[str] = [
    "YuanShimConfig",
    "YuanShimPlanner",
    "PolynomialPlan",
    "quintic_coefficients",
    "bump_coefficients",
    "free_term_circles",
    "admissible_candidates",
    "select_free_coefficients",
]
