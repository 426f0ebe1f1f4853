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
Fallback manoeuvres: a straight stop, or an evasion when the stop would be run into.

:func:`brake_plan` returns the safest fallback from a state against obstacles described at its
start: the straight brake at the deceleration limits (speed and yaw rate only ever decrease)
when it keeps the margin for the look-ahead, standing still included; otherwise the evasive
manoeuvre (turning stops, or speed x yaw-rate moves held and then braked, inside the workspace)
with the most clearance, when it beats the straight stop. The profiles integrate the vehicle
model at its limits.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from .plans import EVADE_HOLD, EVADE_SPEEDS, FALLBACK_LOOKAHEAD, TimedPlan
from ..core.datatypes import FloatArray, Workspace
from ..models.vehicle import OMEGA, step_toward, V, VehicleParams
from ..obstacles.circle import CircleObstacle
from ..obstacles.queries import surface_clearance


def brake_plan(
    x0: FloatArray,
    t0: float,
    vehicle: VehicleParams,
    obstacles: Sequence[CircleObstacle],
    step: float = 0.02,
    margin: float = 0.0,
    workspace: Optional[Workspace] = None,
) -> TimedPlan:
    """
    Return the safest fallback from ``x0``: a straight stop, or an evasive manoeuvre.

    The brake is a straight stop: speed and yaw rate both ramp to zero at the acceleration
    limits, so neither ever grows. It is checked against ``obstacles`` (described at ``t0``)
    until the stop and then ``FALLBACK_LOOKAHEAD`` seconds standing still, since a stopped
    vehicle can still be run into. When it keeps ``margin``, it is the plan (kind ``brake``).

    Otherwise (a mover heading for where the vehicle would stand, or a stop that ends in an
    obstacle) evasive manoeuvres are tried: stops turning at +-50 % / 100 % of the yaw-rate
    limit, and each speed of ``EVADE_SPEEDS`` (fractions of the limit; reverse only if the
    vehicle may) with each yaw rate, held for ``EVADE_HOLD`` seconds and then braked to a stop,
    kept inside ``workspace``. The one with the largest minimum clearance over the same
    look-ahead is taken (kind ``evade``) when it beats the straight stop; otherwise the straight
    stop is the least-bad manoeuvre.
    """
    obstacles = list(obstacles)
    lookahead = FALLBACK_LOOKAHEAD

    def clearance(times: FloatArray, states: FloatArray) -> float:
        if workspace is not None and not all(workspace.contains(x, y) for x, y in states[:, :2]):
            return -math.inf
        if not obstacles:
            return math.inf
        return float(surface_clearance(states, times, obstacles, vehicle.radius).min())

    times, states = _brake_profile(x0, vehicle, 0.0, step)
    times, states = _hold_still(times, states, lookahead, 5 * step)
    best: Tuple[float, FloatArray, FloatArray, str] = (
        clearance(times, states), times, states, "brake"
    )
    if best[0] < margin:
        for fraction in (0.5, -0.5, 1.0, -1.0):
            times, states = _brake_profile(x0, vehicle, fraction * vehicle.omega_max, step)
            times, states = _hold_still(times, states, lookahead, 5 * step)
            clear = clearance(times, states)
            if clear > best[0] + 1e-3:
                best = (clear, times, states, "evade")
        for speed in EVADE_SPEEDS:
            v_target = float(np.clip(speed * vehicle.v_max, vehicle.speed_min, vehicle.v_max))
            if speed < 0 and v_target >= 0.0:
                continue
            for fraction in (0.0, 0.5, -0.5, 1.0, -1.0):
                times, states = _move_profile(
                    x0, vehicle, v_target, fraction * vehicle.omega_max, EVADE_HOLD, 2.5 * step
                )
                times, states = _hold_still(times, states, lookahead, 5 * step)
                clear = clearance(times, states)
                if clear > best[0] + 1e-3:
                    best = (clear, times, states, "evade")
    clear, times, states, kind = best

    def evaluate(rel: FloatArray) -> FloatArray:
        return np.stack([np.interp(rel, times, states[:, i]) for i in range(5)], axis=-1)

    return TimedPlan(t0, kind, float(times[-1]), evaluate, None, "", clear)


def _brake_profile(
    x0: FloatArray, vehicle: VehicleParams, omega_target: float, step: float
) -> Tuple[FloatArray, FloatArray]:
    """Integrate a stop at the deceleration limit with a yaw-rate target while moving."""
    x = np.asarray(x0, dtype=float).copy()
    rows = [x.copy()]
    times = [0.0]
    limit = max(abs(x[V]) / vehicle.accel_max, abs(x[OMEGA]) / vehicle.alpha_max) + 2.0
    t = 0.0
    while t < limit:
        moving = abs(x[V]) > 1e-3
        x = step_toward(x, 0.0, omega_target if moving else 0.0, step, vehicle)
        t += step
        rows.append(x.copy())
        times.append(t)
        if not moving and abs(x[OMEGA]) < 1e-3:
            break
    return np.array(times), np.array(rows)


def _move_profile(
    x0: FloatArray,
    vehicle: VehicleParams,
    v_target: float,
    omega_target: float,
    hold: float,
    step: float,
) -> Tuple[FloatArray, FloatArray]:
    """Drive toward ``(v_target, omega_target)`` for ``hold`` seconds, then brake to a stop."""
    x = np.asarray(x0, dtype=float).copy()
    rows = [x.copy()]
    t = 0.0
    while t < hold - 1e-9:
        x = step_toward(x, v_target, omega_target, step, vehicle)
        t += step
        rows.append(x.copy())
    times, states = _brake_profile(x, vehicle, 0.0, step)
    return np.concatenate([np.linspace(0.0, t, len(rows)), t + times[1:]]), np.vstack(
        [np.array(rows), states[1:]]
    )


def _hold_still(
    times: FloatArray, states: FloatArray, lookahead: float, step: float
) -> Tuple[FloatArray, FloatArray]:
    """Extend a profile that ends stopped with its last pose until ``lookahead`` seconds."""
    if times[-1] >= lookahead:
        return times, states
    extra = np.arange(times[-1] + step, lookahead + 0.5 * step, step)
    still = np.repeat(states[-1:], len(extra), axis=0)
    still[:, 3:] = 0.0
    return np.concatenate([times, extra]), np.vstack([states, still])
