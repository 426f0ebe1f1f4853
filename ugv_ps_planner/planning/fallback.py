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

:func:`safe_continuation` is the verified continuation of a plan: the plan followed up to its
latest point from which a straight stop keeps the margin, then that stop. A plan that is kept
when a solve fails, or that ends in motion (a horizon plan), is executed through it, so the
vehicle never runs out of a plan at a speed it cannot stop from.
"""

from __future__ import annotations

from dataclasses import astuple
import math
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .plans import (
    EVADE_HOLD, EVADE_SPEEDS, FALLBACK_LOOKAHEAD, LAST_RESORT_SPEEDS, MOVING_SPEED, TimedPlan,
)
from .safety import first_collision
from ..core.datatypes import FloatArray, Workspace
from ..models.vehicle import OMEGA, step_toward, V, VehicleParams, YAW
from ..obstacles.circle import CircleObstacle
from ..obstacles.queries import surface_clearance


#: Turns of the step-aside candidates, from the heading at which the vehicle stops, rad.
STEP_HEADINGS = tuple(k * math.pi / 4.0 for k in (2, -2, 1, -1, 3, -3, 4, 0))
#: Distances of the step-aside candidates, m.
STEP_DISTANCES = (0.3, 0.7, 1.5)


def brake_plan(
    x0: FloatArray,
    t0: float,
    vehicle: VehicleParams,
    obstacles: Sequence[CircleObstacle],
    step: float = 0.02,
    margin: float = 0.0,
    workspace: Optional[Workspace] = None,
    vetoed: Optional[Callable[[FloatArray], bool]] = None,
) -> TimedPlan:
    """
    Return the safest fallback from ``x0``: a straight stop, or an evasive manoeuvre.

    The brake is a straight stop: speed and yaw rate both ramp to zero at the acceleration
    limits, so neither ever grows. It is checked against ``obstacles`` (described at ``t0``)
    until the stop and then ``FALLBACK_LOOKAHEAD`` seconds standing still, since a stopped
    vehicle can still be run into. When it keeps ``margin``, it is the plan (kind ``brake``).

    Otherwise (a mover heading for where the vehicle would stand, or a stop that ends in an
    obstacle) evasive manoeuvres are tried: stops turning at +-50 % / 100 % of the yaw-rate
    limit, and each speed of ``EVADE_SPEEDS`` (fractions of the forward and reverse limits;
    reverse only if the vehicle may) with each yaw rate, held for ``EVADE_HOLD`` seconds and
    then braked to a stop, kept inside ``workspace``; when none keeps the margin, the same at
    ``LAST_RESORT_SPEEDS`` (full reverse). The one with the largest minimum clearance over the
    same look-ahead is taken (kind ``evade``) when it beats the straight stop; otherwise the
    straight stop is the least-bad manoeuvre. When no manoeuvre keeps the margin, one that keeps
    clearance for as long as the vehicle moves (any contact is something walking into a
    stopped vehicle) beats every one that meets an obstacle while driving, whatever their
    minimum clearances: contact while moving is the last resort, and among such manoeuvres the
    one with the largest clearance while moving is taken. When every held move meets a wall
    or a mover, short steps aside are tried (stop, turn in place by a multiple of 45 degrees,
    drive ``STEP_DISTANCES``, stop).

    ``vetoed(states)`` says whether the vehicle's last safeguard (the collision monitor) would
    stop an evasion with those states, say because it drives into space no scan has seen:
    such an evasion would leave the vehicle standing where it is, so it is never chosen over
    the straight stop.
    """
    obstacles = list(obstacles)
    lookahead = FALLBACK_LOOKAHEAD

    def score(times: FloatArray, states: FloatArray) -> Tuple[int, float, float]:
        """Rank a manoeuvre: clear, else passively safe (stopped at contact), else least bad."""
        if workspace is not None and not all(workspace.contains(x, y) for x, y in states[:, :2]):
            return (-1, -math.inf, -math.inf)
        if not obstacles:
            return (2, math.inf, math.inf)
        gaps = surface_clearance(states, times, obstacles, vehicle.radius).min(axis=1)
        clear = float(gaps.min())
        if clear >= margin:
            return (2, clear, clear)
        moving = (np.abs(states[:, V]) > MOVING_SPEED) | (np.abs(states[:, OMEGA]) > MOVING_SPEED)
        while_moving = float(gaps[moving].min()) if moving.any() else math.inf
        if while_moving >= 0.0:
            return (1, clear, clear)
        return (0, while_moving, clear)

    times, states = _brake_profile(x0, vehicle, 0.0, step)
    times, states = _hold_still(times, states, lookahead, 5 * step)
    best: Tuple[Tuple[int, float, float], FloatArray, FloatArray, str] = (
        score(times, states), times, states, "brake"
    )

    def better(rank: Tuple[int, float, float], states: FloatArray) -> bool:
        """Whether an evasion beats the best so far (and the monitor would let it run)."""
        wins = rank[0] > best[0][0] or (rank[0] == best[0][0] and rank[1] > best[0][1] + 1e-3)
        # The veto is the costly test: only a candidate that would win is put to it.
        return wins and (vetoed is None or not vetoed(states))

    if best[0][0] < 2:
        for fraction in (0.5, -0.5, 1.0, -1.0):
            times, states = _brake_profile(x0, vehicle, fraction * vehicle.omega_max, step)
            times, states = _hold_still(times, states, lookahead, 5 * step)
            rank = score(times, states)
            if better(rank, states):
                best = (rank, times, states, "evade")
        for tier in (EVADE_SPEEDS, LAST_RESORT_SPEEDS):
            if best[0][0] == 2:
                break
            for v_target in evasion_speeds(vehicle, tier):
                for fraction in (0.0, 0.5, -0.5, 1.0, -1.0):
                    times, states = _move_profile(
                        x0, vehicle, v_target, fraction * vehicle.omega_max, EVADE_HOLD,
                        2.5 * step,
                    )
                    times, states = _hold_still(times, states, lookahead, 5 * step)
                    rank = score(times, states)
                    if better(rank, states):
                        best = (rank, times, states, "evade")
        if best[0][0] < 2:
            # Short steps aside (stop, turn in place, drive a little, stop): in a corridor
            # every held move meets a wall, yet a few tenths of a metre clear a walker.
            stop = _brake_profile(x0, vehicle, 0.0, 2.0 * step)
            for offset in STEP_HEADINGS:
                for distance in STEP_DISTANCES:
                    times, states = _step_profile(stop, vehicle, offset, distance, 2.0 * step)
                    times, states = _hold_still(times, states, lookahead, 5 * step)
                    rank = score(times, states)
                    if better(rank, states):
                        best = (rank, times, states, "evade")
    (_, _, clear), times, states, kind = best

    def evaluate(rel: FloatArray) -> FloatArray:
        return np.stack([np.interp(rel, times, states[:, i]) for i in range(5)], axis=-1)

    return TimedPlan(t0, kind, float(times[-1]), evaluate, None, "", clear)


def evasion_speeds(vehicle: VehicleParams, fractions: Sequence[float]) -> List[float]:
    """
    Return held speeds of evasive candidates, m/s.

    Parameters
    ----------
    vehicle : VehicleParams
        The limits.
    fractions : sequence of float
        Positive fractions scale ``v_max``, negative ones the reverse limit ``-speed_min``
        (``EVADE_SPEEDS``, ``LAST_RESORT_SPEEDS``).

    Returns
    -------
    list of float
        The speeds; a vehicle that may not reverse gets none backwards, and coinciding speeds
        appear once.

    """
    speeds: List[float] = []
    for fraction in fractions:
        limit = vehicle.v_max if fraction > 0 else -vehicle.speed_min
        v_target = float(fraction * limit)
        if v_target != 0.0 and v_target not in speeds:
            speeds.append(v_target)
    return speeds


def stop_clearance(
    x: FloatArray,
    t_rel: float,
    vehicle: VehicleParams,
    obstacles: Sequence[CircleObstacle],
    workspace: Optional[Workspace] = None,
    step: float = 0.04,
) -> Tuple[float, FloatArray, FloatArray]:
    """
    Return the clearance of a straight stop from ``x`` starting ``t_rel`` s after ``obstacles``.

    The stop is followed by ``FALLBACK_LOOKAHEAD`` seconds standing still. Returns the minimum
    surface clearance (-inf when the stop leaves ``workspace``, inf without obstacles) and the
    stop's times (from its start) and states.
    """
    times, states = _brake_profile(x, vehicle, 0.0, step)
    times, states = _hold_still(times, states, FALLBACK_LOOKAHEAD, 5 * step)
    if workspace is not None and not all(workspace.contains(px, py) for px, py in states[:, :2]):
        return -math.inf, times, states
    if not obstacles:
        return math.inf, times, states
    clear = surface_clearance(states, times + t_rel, list(obstacles), vehicle.radius)
    return float(clear.min()), times, states


def moving_stop_clearance(
    x: FloatArray,
    t_rel: float,
    vehicle: VehicleParams,
    obstacles: Sequence[CircleObstacle],
    step: float = 0.04,
) -> float:
    """
    Return the smallest clearance of a straight stop from ``x`` while the vehicle still moves.

    The stop starts ``t_rel`` s after ``obstacles`` are described; their predicted sets count
    (inflated), and what happens once the vehicle stands is not part of it: the passive-safety
    test (anything that then reaches it walks into a stopped vehicle). Inf without obstacles.
    """
    if not obstacles:
        return math.inf
    times, states = _brake_profile(x, vehicle, 0.0, step)
    moving = (np.abs(states[:, V]) > MOVING_SPEED) | (np.abs(states[:, OMEGA]) > MOVING_SPEED)
    moving[0] = True
    gaps = surface_clearance(states[moving], times[moving] + t_rel, list(obstacles),
                             vehicle.radius, inflated=True)
    return float(gaps.min())


def safe_continuation(
    plan: TimedPlan,
    now: float,
    vehicle: VehicleParams,
    obstacles: Sequence[CircleObstacle],
    margin: float,
    hit: Optional[float] = None,
    workspace: Optional[Workspace] = None,
    spacing: float = 0.2,
) -> Optional[TimedPlan]:
    """
    Return ``plan`` followed to its latest safe stopping point, then stopped; or None.

    Parameters
    ----------
    plan
        The plan to continue (collision-free from ``now`` until ``hit``).
    now
        Absolute time at which ``obstacles`` are described.
    vehicle, obstacles, margin, workspace
        The stop from a candidate point must keep ``margin`` against ``obstacles`` and stay
        inside ``workspace`` (see :func:`stop_clearance`).
    hit
        Absolute time of the plan's first predicted contact (inf when none; computed when
        None): candidate points lie before it.
    spacing
        Spacing of the candidate stopping points, s (the plan's end is always a candidate).

    Returns
    -------
    TimedPlan or None
        The same plan (kind, mode and solution) until the stopping point and the straight stop
        after it; ``plan`` itself when it ends at rest without contact (standing at its end is
        the parked vehicle's business) or its end is a safe stop; None when no point from
        ``now`` on is a safe stopping point.

    """
    if hit is None:
        hit = first_collision(plan, now, obstacles, vehicle.radius)
    if math.isinf(hit) and abs(plan.state(plan.t_end)[V]) < 1e-3:
        return plan
    end = min(plan.t_end, hit - spacing)
    if end < now:
        return None
    candidates = np.append(np.arange(end, now, -spacing), now) if end > now else np.array([now])
    for tau in candidates:
        clear, times, states = stop_clearance(
            plan.state(float(tau)), float(tau) - now, vehicle, obstacles, workspace
        )
        if clear >= margin:
            if tau >= plan.t_end - 1e-9 and abs(states[0, V]) < 1e-3:
                return plan
            return _spliced(plan, float(tau), times, states)
    return None


def _spliced(plan: TimedPlan, tau: float, times: FloatArray, states: FloatArray) -> TimedPlan:
    """Return ``plan`` until absolute time ``tau``, then the stop ``(times, states)``."""
    cut = tau - plan.t0
    inner = plan.evaluate_fn

    def evaluate(rel: FloatArray) -> FloatArray:
        rel = np.atleast_1d(np.asarray(rel, dtype=float))
        out = inner(np.minimum(rel, cut))
        after = rel > cut
        if np.any(after):
            r = rel[after] - cut
            out = np.array(out, dtype=float, copy=True)
            out[after] = np.stack([np.interp(r, times, states[:, i]) for i in range(5)], axis=-1)
        return out

    duration = cut + float(times[-1])
    return TimedPlan(
        plan.t0, plan.kind, duration, evaluate, plan.solution, plan.mode, plan.clearance
    )


def turn_plan(
    x0: FloatArray,
    t0: float,
    heading: float,
    vehicle: VehicleParams,
    obstacles: Sequence[CircleObstacle],
    step: float = 0.02,
    workspace: Optional[Workspace] = None,
) -> TimedPlan:
    """
    Return a turn in place from rest to face ``heading`` (kind ``turn``), then standing still.

    A circular vehicle turning in place covers no new ground, so against static structure it
    is as safe as standing; it is still checked against ``obstacles`` (movers, predicted from
    ``t0``) over the turn and ``FALLBACK_LOOKAHEAD`` seconds, and its clearance is the plan's.
    The yaw rate ramps at the angular acceleration limit, is held at half the yaw-rate limit and
    ramps down so the turn ends at ``heading`` (within the stepping) and at rest.
    """
    times, rows = _turn_profile(x0, heading, vehicle, step, 0.5 * vehicle.omega_max)
    times_a, states = _hold_still(times, rows, FALLBACK_LOOKAHEAD, 5 * step)
    clear = math.inf
    if workspace is not None and not workspace.contains(float(x0[0]), float(x0[1])):
        clear = -math.inf
    elif obstacles:
        clear = float(surface_clearance(states, times_a, list(obstacles), vehicle.radius).min())

    def evaluate(rel: FloatArray) -> FloatArray:
        return np.stack([np.interp(rel, times_a, states[:, i]) for i in range(5)], axis=-1)

    return TimedPlan(t0, "turn", float(times_a[-1]), evaluate, None, "", clear)


def _turn_profile(
    x0: FloatArray, heading: float, vehicle: VehicleParams, step: float, rate: float
) -> Tuple[FloatArray, FloatArray]:
    """
    Integrate a turn in place from rest to face ``heading``, ending at rest.

    The yaw rate ramps at the angular acceleration limit, is held at ``rate`` (rad/s) and
    ramps down so that the turn ends at ``heading`` (within the stepping).
    """
    x = np.asarray(x0, dtype=float).copy()
    x[V] = 0.0
    rows, times, t = [x.copy()], [0.0], 0.0
    limit = math.pi / rate + 2.0 * rate / vehicle.alpha_max
    while t < limit:
        error = math.remainder(heading - float(x[YAW]), 2.0 * math.pi)
        if abs(error) < 0.02 and abs(float(x[OMEGA])) < 1e-3:
            break
        # The fastest yaw rate from which a stop at alpha_max ends at the heading.
        reach = math.sqrt(2.0 * vehicle.alpha_max * abs(error))
        target = math.copysign(min(rate, reach), error)
        x = step_toward(x, 0.0, target, step, vehicle)
        t += step
        rows.append(x.copy())
        times.append(t)
    if float(x[OMEGA]) != 0.0:  # the last few mrad/s: one step at alpha_max ends at rest
        x = step_toward(x, 0.0, 0.0, step, vehicle)
        t += step
        rows.append(x.copy())
        times.append(t)
    return np.array(times), np.array(rows)


def _step_profile(
    stop: Tuple[FloatArray, FloatArray],
    vehicle: VehicleParams,
    offset: float,
    distance: float,
    step: float,
) -> Tuple[FloatArray, FloatArray]:
    """
    Return a step aside: the straight ``stop``, a turn in place by ``offset``, ``distance``.

    ``stop`` is the straight brake from the start (:func:`_brake_profile`, shared by every
    step aside). What follows starts at rest and is the same for every start up to a rigid
    motion (the model is invariant under translations and rotations), so it is integrated once
    per vehicle (:func:`_rest_step`) and placed at the pose where the stop ends.
    """
    times, states = stop
    rest_t, rest = _rest_step(vehicle, offset, distance, step)
    px, py, yaw = states[-1, 0], states[-1, 1], states[-1, YAW]
    c, s = math.cos(yaw), math.sin(yaw)
    placed = rest[1:].copy()
    placed[:, 0] = px + c * rest[1:, 0] - s * rest[1:, 1]
    placed[:, 1] = py + s * rest[1:, 0] + c * rest[1:, 1]
    placed[:, YAW] += yaw
    return np.concatenate([times, times[-1] + rest_t[1:]]), np.vstack([states, placed])


#: Step-aside profiles from rest at the origin, by vehicle limits, offset, distance and step.
_REST_STEPS: Dict[Tuple[object, ...], Tuple[FloatArray, FloatArray]] = {}


def _rest_step(
    vehicle: VehicleParams, offset: float, distance: float, step: float
) -> Tuple[FloatArray, FloatArray]:
    """
    Return a step aside from rest at the origin: turn by ``offset``, drive ``distance``, stop.

    The turn runs at the yaw-rate limit; the drive is forward, at the speed from which a stop
    at the acceleration limit still ends after ``distance`` (at most ``v_max``), and a
    straight stop ends it at rest. Cached (the arrays are shared: do not modify them).
    """
    key = (astuple(vehicle), offset, distance, step)
    found = _REST_STEPS.get(key)
    if found is not None:
        return found
    parts_t: List[FloatArray] = []
    parts_x: List[FloatArray] = []

    def append(times: FloatArray, states: FloatArray) -> FloatArray:
        """Append a profile that starts where the last one ended; return its end state."""
        start = float(parts_t[-1][-1]) if parts_t else 0.0
        parts_t.append(start + times[1:] if parts_t else times)
        parts_x.append(states[1:] if parts_x else states)
        return states[-1]

    x = append(*_turn_profile(np.zeros(5), offset, vehicle, step, vehicle.omega_max)).copy()
    begin = x[:2].copy()
    rows, times = [x.copy()], [0.0]
    limit = distance / max(vehicle.v_max, 1e-6) + 2.0 * vehicle.v_max / vehicle.accel_max
    while times[-1] < limit:
        left = distance - float(np.hypot(*(x[:2] - begin)))
        if left <= 0.0:
            break
        v_cmd = min(vehicle.v_max, math.sqrt(2.0 * vehicle.accel_max * left))
        x = step_toward(x, v_cmd, 0.0, step, vehicle)
        rows.append(x.copy())
        times.append(times[-1] + step)
    x = append(np.array(times), np.array(rows))
    append(*_brake_profile(x, vehicle, 0.0, step))
    if len(_REST_STEPS) > 512:
        _REST_STEPS.clear()
    found = (np.concatenate(parts_t), np.vstack(parts_x))
    _REST_STEPS[key] = found
    return found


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
