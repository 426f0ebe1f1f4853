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
The admissible set of the free coefficients ``(a, b)`` and the choice of its min-norm point.

Clearing obstacle ``i`` at sample ``j`` is the outside of a circle of the ``(a, b)`` plane
(:func:`free_term_circles`), so the admissible set is the outside of a union of disks. The exact
minimiser of ``a^2 + b^2`` there is the origin, the point of one circle nearest the origin, or an
intersection of two circles: :func:`admissible_candidates` lists those candidates (plus evenly
spaced boundary points) that are outside every disk, nearest the origin first, and
:func:`select_free_coefficients` returns the first. :func:`choose_free` applies this to a nominal
plan by constraint generation over the sample times, against the obstacle geometry of
:func:`obstacle_geometry`.
"""

from __future__ import annotations

import math
from typing import Callable, List, Optional, Protocol, Sequence, Tuple

import numpy as np
from numpy.polynomial import polynomial as npoly
from numpy.typing import NDArray

from .polynomials import PolynomialPlan
from ...core.datatypes import FloatArray
from ...obstacles.circle import CircleObstacle

#: Relative slack of the "outside the circle" test (points exactly on a boundary are admissible).
_BOUNDARY_RTOL = 1e-9
#: A chosen ``(a, b)`` may miss the required distance by this much at a sample (m).
_SELECT_SLACK = 1e-6

#: Picks the first candidate ``(a, b)`` that makes an acceptable plan of a nominal one, or None.
Picker = Callable[[PolynomialPlan, FloatArray], Optional[PolynomialPlan]]


class SelectionConfig(Protocol):
    """The settings :func:`choose_free` reads (a ``YuanShimConfig`` has them)."""

    check_dt: float
    select_dt: float
    select_rounds: int
    boundary_points: int
    max_deviation: float
    exact_circles: int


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


# --------------------------------------------------------------------------- applied to a plan
def obstacle_geometry(
    obstacles: Sequence[CircleObstacle],
    times: FloatArray,
    now: float,
    p0: FloatArray,
    vehicle_radius: float,
    margin: float,
    growth_horizon: float,
) -> Tuple[FloatArray, FloatArray]:
    """
    Return the predicted centres ``(n, m, 2)`` and required distances ``(n, m)`` at ``times``.

    The required distance is vehicle radius + obstacle radius (grown by the tracker's inflation
    up to ``growth_horizon`` ahead of ``now``) + ``margin``, relaxed for an obstacle already
    closer than that at ``now`` to its current distance from ``p0`` (but never below the touching
    distance), so that a plan can lead out of the margin.
    """
    tau = times - now
    if not obstacles:
        return np.zeros((len(times), 0, 2)), np.zeros((len(times), 0))
    centres = np.stack([ob.position(tau) for ob in obstacles], axis=1)
    grow = np.minimum(tau, growth_horizon)
    base = np.array([ob.radius for ob in obstacles])[None, :] + vehicle_radius
    radii = np.stack([ob.radius_at(grow) for ob in obstacles], axis=1)
    required = radii + vehicle_radius + margin
    d0 = np.hypot(*(centres[0] - p0).T)
    relaxed = np.maximum(d0 - 1e-3, base[0])
    required = np.minimum(required, np.where(d0 < required[0], relaxed, np.inf)[None, :])
    return centres, required


def clearance_gaps(pos: FloatArray, centres: FloatArray, required: FloatArray) -> FloatArray:
    """Return the distance of each position ``(n, 2)`` from each centre minus the required one."""
    return (
        np.hypot(pos[:, None, 0] - centres[..., 0], pos[:, None, 1] - centres[..., 1]) - required
    )


def first_samples(count: int, stride: int) -> NDArray[np.bool_]:
    """Flag every ``stride``-th of ``count`` samples and the last: the circles to start with."""
    use = np.zeros(count, dtype=bool)
    use[::stride] = True
    use[-1] = True
    return use


def choose_free(
    nominal: PolynomialPlan,
    times: FloatArray,
    centres: FloatArray,
    required: FloatArray,
    config: SelectionConfig,
    pick: Picker,
) -> Optional[PolynomialPlan]:
    """
    Return the nominal plan with the min-norm admissible ``(a, b)`` that ``pick`` accepts.

    Constraint generation: the circles of every ``select_dt`` start the search; the choice is
    then checked at every sample of ``times`` (``check_dt`` apart), the violated samples join the
    circle set and the search repeats (at most ``select_rounds`` times), so that the result is
    admissible at every sample at a fraction of the cost.

    Parameters
    ----------
    nominal : PolynomialPlan
        The plan with ``(a, b) = (0, 0)``.
    times : ndarray, shape (n,)
        Absolute sample times from the plan's start to its arrival.
    centres, required : ndarray
        Obstacle centres ``(n, m, 2)`` and required distances ``(n, m)`` at ``times``
        (:func:`obstacle_geometry`).
    config : SelectionConfig
        Sampling and search settings.
    pick : callable
        ``pick(nominal, candidates)``: the plan of the first acceptable candidate (e.g. inside
        the workspace), or None.

    Returns
    -------
    PolynomialPlan or None
        None when the goal is occupied at the arrival time or nothing admissible is accepted.

    """
    pos = nominal.evaluate(times)[0]
    end_gap = np.hypot(*(centres[-1] - pos[-1]).T) - required[-1]
    if np.any(end_gap < 0.0):  # the goal is occupied at the arrival time
        return None
    bump = npoly.polyval(times - nominal.t0, nominal.cg)
    use = first_samples(len(times), max(int(round(config.select_dt / config.check_dt)), 1))
    for _ in range(config.select_rounds):
        circles = free_term_circles(pos[use], bump[use], centres[use], required[use])
        cands = admissible_candidates(
            circles[0],
            circles[1],
            config.boundary_points,
            config.max_deviation,
            config.exact_circles,
        )
        plan = pick(nominal, cands)
        if plan is None:
            return None
        full = pos + bump[:, None] * np.array([plan.a, plan.b])
        bad = np.any(clearance_gaps(full, centres, required) < -_SELECT_SLACK, axis=1) & ~use
        if not np.any(bad):
            return plan
        use |= bad
    return None


__all__: List[str] = [
    "Picker",
    "SelectionConfig",
    "admissible_candidates",
    "choose_free",
    "clearance_gaps",
    "first_samples",
    "free_term_circles",
    "obstacle_geometry",
    "select_free_coefficients",
]
