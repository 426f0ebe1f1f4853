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
Collision-aware straight-line initial guesses for the UGV trajectory optimiser.

The seed used a straight line at 1 m/s. A straight line through the middle of an obstacle is a
bad start for a local NLP solver: the constraint gradient has no sideways component there, so
the solver may stall on the symmetric saddle. This module bends the line around the obstacles
(each point inside an inflated circle is pushed radially out, to the side the line already
favours), smooths it, and gives it a trapezoidal speed profile, so the guess is dynamically
plausible and on one side of every obstacle.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from ..core.angles import unwrap_near
from ..core.datatypes import FloatArray
from ..models.vehicle import OMEGA, V, VehicleParams, YAW
from ..obstacles.base import Obstacle

#: Shortest guess duration, s (keeps the time grid non-degenerate for a goal at the start).
MIN_DURATION = 0.5


def resample(polyline: FloatArray, samples: int) -> FloatArray:
    """Resample ``polyline`` (rows ``x, y``) to ``samples`` points equally spaced in arc length."""
    pts = np.asarray(polyline, dtype=float)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    if arc[-1] <= 1e-12:
        return np.repeat(pts[:1], samples, axis=0)
    s = np.linspace(0.0, arc[-1], samples)
    return np.column_stack([np.interp(s, arc, pts[:, 0]), np.interp(s, arc, pts[:, 1])])


def bend_path(
    start: Tuple[float, float],
    goal: Tuple[float, float],
    obstacles: Sequence[Obstacle],
    clearance: float,
    samples: int = 80,
    times: Optional[FloatArray] = None,
    passes: int = 30,
    through: Optional[FloatArray] = None,
) -> FloatArray:
    """
    Return ``samples`` points from ``start`` to ``goal`` pushed outside the obstacles.

    Parameters
    ----------
    start, goal : tuple of float
        End points (kept fixed).
    obstacles : sequence of Obstacle
        Obstacles (each by its bounding circle); moving ones are taken at ``times`` (one per
        sample) when given.
    clearance : float
        Extra distance kept from each circle (vehicle radius plus a margin).
    samples : int
        Number of points.
    times : numpy.ndarray, optional
        Time of each sample, for moving obstacles; ``t = 0`` otherwise.
    passes : int
        Push-and-smooth iterations.
    through : numpy.ndarray, optional
        A polyline to start from (e.g. a grid route) instead of the straight segment. Its
        corners are rounded by at least ``passes // 2`` smoothing passes (each followed by the
        push out of the obstacles), since a heading jump makes a poor dynamic guess. With a
        corner (more than two points) points are pushed straight out of a circle: the route
        chose its side, which need not be the straight line's.

    """
    p0 = np.asarray(start, dtype=float)
    p1 = np.asarray(goal, dtype=float)
    routed = through is not None and len(through) > 2
    if through is not None and len(through) >= 2:
        pts = resample(np.vstack([p0, np.asarray(through, dtype=float)[1:-1], p1]), samples)
    else:
        s = np.linspace(0.0, 1.0, samples)
        pts = p0[None, :] + s[:, None] * (p1 - p0)[None, :]
    direction = p1 - p0
    length = float(np.hypot(*direction))
    normal = (
        np.array([-direction[1], direction[0]]) / length if length > 1e-9 else np.array([0.0, 1.0])
    )
    t = np.zeros(samples) if times is None else np.asarray(times, dtype=float)
    circles = [ob.bounding_circle() for ob in obstacles]  # polygons: their enclosing circle
    for _ in range(passes):
        moved = False
        for ob in circles:
            centre = ob.position(t)
            radius = ob.radius + clearance
            rel = pts - centre
            dist = np.hypot(rel[:, 0], rel[:, 1])
            inside = dist < radius
            inside[0] = inside[-1] = False
            if not inside.any():
                continue
            moved = True
            away = rel[inside] / np.maximum(dist[inside], 1e-9)[:, None]
            centred = dist[inside] < 0.2 * radius
            if routed:
                # A route round obstacles already passes on the side it chose (with room):
                # push straight out, a point at the centre across the route's local direction.
                local = _local_normals(pts)[inside]
                away[centred] = local[centred]
            else:
                side = float(np.sign(np.dot(centre[inside].mean(axis=0) - p0, normal)))
                side = -side if side != 0.0 else 1.0
                # A point almost at the centre has no radial direction: push it sideways.
                away[centred] = side * normal
                # Bias the push to the chosen side so the path does not split round the circle.
                away = away + 0.5 * side * normal
            away /= np.maximum(np.hypot(away[:, 0], away[:, 1]), 1e-9)[:, None]
            pts[inside] = centre[inside] + away * radius * 1.05
        if not moved and (through is None or _ >= passes // 2):
            break
        smoothed = pts.copy()
        smoothed[1:-1] = 0.25 * pts[:-2] + 0.5 * pts[1:-1] + 0.25 * pts[2:]
        pts = smoothed
    return pts


def _local_normals(pts: FloatArray) -> FloatArray:
    """Return the unit normal (to the left) of a polyline's local direction at each point."""
    d = np.gradient(pts, axis=0)
    n = np.column_stack([-d[:, 1], d[:, 0]])
    return n / np.maximum(np.hypot(n[:, 0], n[:, 1]), 1e-9)[:, None]


def speed_profile(
    length: float, v0: float, v_cruise: float, accel: float, steps: int = 400
) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """
    Time, arc length and speed of a profile that covers ``length`` and stops at its end.

    Starts at speed ``max(v0, 0)``, accelerates at ``accel`` up to ``v_cruise`` and brakes at
    ``accel`` to arrive at rest, forward-integrated on ``steps`` steps.
    """
    v0 = min(max(float(v0), 0.0), v_cruise)
    length = max(float(length), 1e-9)
    estimate = length / v_cruise + v_cruise / accel + 1e-3
    dt = estimate / steps
    t_list, s_list, v_list = [0.0], [0.0], [v0]
    s, v = 0.0, v0
    while s < length - 1e-9 and len(t_list) < 20 * steps:
        v = min(
            v_cruise,
            v + accel * dt,
            math.sqrt(max(2.0 * accel * (length - s), 0.0)) + accel * dt * 0.5,
        )
        v = max(v, 1e-3)
        s = min(s + v * dt, length)
        t_list.append(t_list[-1] + dt)
        s_list.append(s)
        v_list.append(v)
    v_list[-1] = 0.0
    return np.array(t_list), np.array(s_list), np.array(v_list)


def straight_guess(
    start: FloatArray,
    goal: FloatArray,
    tau: FloatArray,
    vehicle: VehicleParams,
    obstacles: Sequence[Obstacle] = (),
    clearance: float = 0.0,
    tf: Optional[float] = None,
    speed_fraction: float = 0.8,
    accel_fraction: float = 0.6,
    route: Optional[FloatArray] = None,
) -> Tuple[float, FloatArray, FloatArray]:
    """
    Return ``(tf, X, U)`` at the nodes ``tau`` for a bent-line guess with a speed profile.

    ``start`` and ``goal`` are full states ``(x, y, yaw, v, omega)``. Without ``tf`` the guess
    drives the whole path and stops at the goal, and ``tf`` is its duration. With ``tf`` shorter
    than that (a bounded horizon) it drives the same profile for ``tf`` seconds and ends short of
    the goal; with ``tf`` longer, the profile is slowed down uniformly to last ``tf``.
    ``route`` (a polyline from start to goal, e.g. :class:`~ugv_ps_planner.planning.route.Route`)
    replaces
    the straight segment as the path to bend.
    """
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    v_cruise = speed_fraction * vehicle.v_max
    accel = accel_fraction * vehicle.accel_max
    path = bend_path(start[:2], goal[:2], (), clearance, through=route)
    if obstacles:
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
        pt, ps, _ = speed_profile(arc[-1], start[V], v_cruise, accel)
        path = bend_path(
            start[:2], goal[:2], obstacles, clearance, times=np.interp(arc, ps, pt), through=route
        )
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
    pt, ps, pv = speed_profile(arc[-1], start[V], v_cruise, accel)
    # Turning on the spot (a goal at the start with another heading) takes time too.
    turn = abs(float(goal[YAW]) - float(start[YAW])) / (0.5 * vehicle.omega_max)
    natural = max(float(pt[-1]), turn, MIN_DURATION)
    duration = natural if tf is None else max(float(tf), MIN_DURATION)
    scale = max(natural / duration, 1e-6) if duration > natural else 1.0
    times = (tau + 1.0) * duration / 2.0
    s = np.interp(times * scale, pt, ps)
    v = np.interp(times * scale, pt, pv) * scale
    xs = np.interp(s, arc, path[:, 0])
    ys = np.interp(s, arc, path[:, 1])
    seg_heading = np.unwrap(np.arctan2(np.diff(path[:, 1]), np.diff(path[:, 0])))
    seg_heading += 2.0 * np.pi * np.round((start[2] - seg_heading[0]) / (2.0 * np.pi))
    mid = 0.5 * (arc[:-1] + arc[1:])
    yaw = np.interp(s, mid, seg_heading)
    yaw[0] = start[YAW]
    reaches = s[-1] >= arc[-1] - 1e-6
    if reaches:
        yaw[-1] = unwrap_near(goal[YAW], yaw[-2] if yaw.size > 2 else yaw[0])
    omega = np.clip(np.gradient(yaw, times), -vehicle.omega_max, vehicle.omega_max)
    x_guess = np.column_stack([xs, ys, yaw, np.clip(v, vehicle.speed_min, vehicle.v_max), omega])
    x_guess[0] = start
    if reaches:
        x_guess[-1, :2] = goal[:2]
        x_guess[-1, 3:] = goal[3:]
    u_guess = np.column_stack(
        [
            np.clip(np.gradient(x_guess[:, V], times), -vehicle.accel_max, vehicle.accel_max),
            np.clip(np.gradient(x_guess[:, OMEGA], times), -vehicle.alpha_max, vehicle.alpha_max),
        ]
    )
    return duration, x_guess, u_guess
