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
The tracking of a Yuan-Shim plan by the axle point: flat feed-forward over the shared law.

The reference ``(x, y, x', y', x'', y'')`` gives the feed-forward heading, speed and yaw rate
(:func:`flat_feedforward`); :func:`tracking_command` turns the reference around when it runs
behind the vehicle (if reversing is allowed) and corrects with the project's Kanayama-type law
(:func:`~ugv_ps_planner.planning.tracking_law.kanayama`) at the fixed lateral bandwidth of
:func:`fixed_bandwidth_gains`. The offset reference point (``d > 0``) uses
:func:`~ugv_ps_planner.planning.tracking_law.offset_point` directly.
"""

from __future__ import annotations

import math
from typing import List, Tuple

import numpy as np

from ...core.datatypes import FloatArray, StateEstimate
from ...planning.tracking_law import kanayama, TrackingGains

#: Below this speed (m/s) the reference heading is taken from the acceleration, then the vehicle.
_V_EPS = 1e-3
#: Floor on the reference speed in the lateral gain of the tracking law, m/s.
_SPEED_FLOOR = 0.5


def reference_velocity(state: StateEstimate, offset_d: float) -> FloatArray:
    """Return the velocity of the reference point from a state estimate."""
    c, s = math.cos(state.yaw), math.sin(state.yaw)
    return np.array(
        [state.v * c - offset_d * state.omega * s, state.v * s + offset_d * state.omega * c]
    )


def flat_feedforward(vel: FloatArray, acc: FloatArray) -> Tuple[float, float, float]:
    """
    Return the heading, speed and yaw rate of a unicycle following a flat-output reference.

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


def fixed_bandwidth_gains(k_x: float, bandwidth: float, damping: float) -> TrackingGains:
    """
    Return the gains of the shared tracking law for a lateral loop of fixed bandwidth.

    An infinite ``gain`` makes the natural frequency ``bandwidth`` at any speed, and ``|v_r|``
    is floored at 0.5 m/s in the lateral gain (so the gains do not grow without bound at low
    speed).

    Parameters
    ----------
    k_x : float
        Longitudinal gain, 1/s.
    bandwidth : float
        Natural frequency of the lateral loop, rad/s.
    damping : float
        Its damping ratio.

    Returns
    -------
    TrackingGains

    """
    return TrackingGains(
        k_along=k_x, gain=math.inf, bandwidth=bandwidth, damping=damping, speed_floor=_SPEED_FLOOR
    )


def tracking_command(
    state: StateEstimate,
    pos: FloatArray,
    vel: FloatArray,
    acc: FloatArray,
    gains: TrackingGains,
    allow_reverse: bool,
) -> Tuple[float, float]:
    """
    Return the axle-point (``d = 0``) command tracking a flat-output reference.

    The feed-forward comes from :func:`flat_feedforward` and the feedback from
    :func:`~ugv_ps_planner.planning.tracking_law.kanayama`. The reference runs forward when its
    direction is within 90 degrees of the vehicle heading and in reverse otherwise (when
    allowed), so a cusp of the flat outputs is driven through by reversing instead of by an
    instant half turn.
    """
    yaw_r, speed, omega_r = flat_feedforward(vel, acc)
    if math.isnan(yaw_r):
        yaw_r = state.yaw
    v_r = speed
    if allow_reverse and math.cos(yaw_r - state.yaw) < 0.0:
        yaw_r += math.pi
        v_r = -speed
    return kanayama(state, (float(pos[0]), float(pos[1])), yaw_r, v_r, omega_r, gains)


__all__: List[str] = [
    "fixed_bandwidth_gains",
    "flat_feedforward",
    "reference_velocity",
    "tracking_command",
]
