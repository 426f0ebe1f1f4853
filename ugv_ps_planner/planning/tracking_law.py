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
The trajectory-tracking law: one implementation for the PS planner and the baselines.

For the axle point (``d = 0``), a Kanayama-type law: with the reference's errors in the vehicle
frame ``(e_along, e_cross, e_yaw)``,

    v     = v_r cos(e_yaw) + k_along e_along
    omega = omega_r + 2 zeta w_n sin(e_yaw) + (w_n^2 / v_r) e_cross

so that the linearised cross-track error obeys ``e'' + 2 zeta w_n e' + w_n^2 e = 0``. The
natural frequency is ``w_n = min(gain |v_r|, bandwidth)`` (a fixed ``bandwidth`` with an
infinite ``gain``), and ``|v_r|`` is floored at ``speed_floor`` in the lateral gain. For an
offset reference point (``d > 0``) the kinematics are exactly linearised instead:
``(x', y') = R(yaw) (v, d omega)``, so ``(v, omega)`` follows from the wanted point velocity
``vel + k_along (pos - p)``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Tuple

from ..core.angles import wrap_angle
from ..core.datatypes import FloatArray, StateEstimate


@dataclass(frozen=True)
class TrackingGains:
    """
    Gains of the tracking law (see the module docstring).

    Attributes
    ----------
    k_along : float
        Along-track (and, for ``d > 0``, position) gain, 1/s.
    gain : float
        Cross-track natural frequency per unit speed, rad/m (``inf``: always ``bandwidth``).
    bandwidth : float
        Cap on the cross-track natural frequency, rad/s.
    damping : float
        Damping ratio of the cross-track error dynamics.
    speed_floor : float
        Floor on ``|v_r|`` in the lateral gain, m/s.

    """

    k_along: float
    gain: float
    bandwidth: float
    damping: float
    speed_floor: float = 1e-3


def kanayama(
    state: StateEstimate,
    position: Tuple[float, float],
    yaw_ref: float,
    v_ref: float,
    omega_ref: float,
    gains: TrackingGains,
) -> Tuple[float, float]:
    """Return ``(v, omega)`` tracking a reference pose and speeds with the axle point."""
    c, s = math.cos(state.yaw), math.sin(state.yaw)
    dx, dy = position[0] - state.x, position[1] - state.y
    e_along = c * dx + s * dy
    e_cross = -s * dx + c * dy
    e_yaw = float(wrap_angle(yaw_ref - state.yaw))
    v = v_ref * math.cos(e_yaw) + gains.k_along * e_along
    # A fixed natural frequency (infinite gain) holds at rest too (inf * 0 would be NaN).
    if math.isinf(gains.gain):
        w_n = gains.bandwidth
    else:
        w_n = min(gains.gain * abs(v_ref), gains.bandwidth)
    if abs(v_ref) > 1e-3 or gains.speed_floor > 1e-3:
        lateral = w_n * w_n / max(abs(v_ref), gains.speed_floor) * (1.0 if v_ref >= 0 else -1.0)
    else:
        lateral = 0.0
    omega = omega_ref + 2.0 * gains.damping * w_n * math.sin(e_yaw) + lateral * e_cross
    return v, omega


def offset_point(
    state: StateEstimate,
    position: FloatArray,
    velocity: FloatArray,
    k_position: float,
    offset_d: float,
) -> Tuple[float, float]:
    """Return ``(v, omega)`` driving the offset point toward ``position`` at ``velocity``."""
    want_x = velocity[0] + k_position * (position[0] - state.x)
    want_y = velocity[1] + k_position * (position[1] - state.y)
    c, s = math.cos(state.yaw), math.sin(state.yaw)
    return float(c * want_x + s * want_y), float((-s * want_x + c * want_y) / offset_d)
