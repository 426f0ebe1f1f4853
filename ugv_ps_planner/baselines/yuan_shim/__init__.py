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
* **Predictions.** Obstacles come from :class:`~ugv_ps_planner.obstacles.tracking.ObstacleTracker`
  (never
  ground truth) and move at their estimated constant velocity, except that a statistically
  insignificant or very small velocity is taken as zero (over a 20 s plan, a few cm/s of noise
  on a standing post would close a corridor). The tracker's radius inflation is applied for one
  sampling period ahead (``growth_horizon``): the plan is re-checked against fresh estimates at
  every sampling time anyway. ``R_i = vehicle radius + obstacle radius + margin``.
* **Tracking.** The reference ``(x, y, x', y', x'', y'')`` at ``now`` gives the feed-forward
  ``v = |(x', y')|`` (signed: negative when the reference runs behind the vehicle and reversing is
  allowed) and ``omega = (x' y'' - y' x'') / |(x', y')|^2`` (zero below ``1e-3`` m/s), corrected by
  the project's Kanayama-type law (:mod:`ugv_ps_planner.planning.tracking_law`) with a lateral
  loop of fixed bandwidth (an infinite ``gain``: its gains scale with 1 / speed, so it does not
  stiffen at speed; ``|v_r|`` is floored at 0.5 m/s in the lateral gain). With an offset
  reference point (``d > 0``) the point is fully actuated and the law's exact feedback
  linearisation is used instead.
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

The package is split by responsibility: :mod:`.polynomials` (the quintics, the bump and
:class:`PolynomialPlan`), :mod:`.admissible` (the ``(a, b)`` circles, the admissible candidates
and the choice of the free coefficients), :mod:`.tracking` (feed-forward and reverse handling
over the shared tracking law) and :mod:`.planner` (:class:`YuanShimConfig` and
:class:`YuanShimPlanner`, on :class:`~ugv_ps_planner.baselines.base.BaselinePlanner`).
"""

from typing import List

from .admissible import admissible_candidates, free_term_circles, select_free_coefficients
from .planner import YuanShimConfig, YuanShimPlanner
from .polynomials import bump_coefficients, PolynomialPlan, quintic_coefficients
from .tracking import flat_feedforward, reference_velocity, tracking_command

__all__: List[str] = [
    "YuanShimConfig",
    "YuanShimPlanner",
    "PolynomialPlan",
    "quintic_coefficients",
    "bump_coefficients",
    "free_term_circles",
    "admissible_candidates",
    "select_free_coefficients",
    "flat_feedforward",
    "reference_velocity",
    "tracking_command",
]
