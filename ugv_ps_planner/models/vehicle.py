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
Differential-drive vehicle model: limits and the kinematics of the offset reference point.

State ``X = (x, y, yaw, v, omega)``, control ``U = (u1, u2) = (dv/dt, domega/dt)``. ``(x, y)`` is
the reference point C at distance ``d`` ahead of the wheel-axle midpoint A:

    dx/dt = v cos(yaw) - d omega sin(yaw)
    dy/dt = v sin(yaw) + d omega cos(yaw)     (the seed prints "- d omega cos": a sign error;
    dyaw/dt = omega, dv/dt = u1, domega/dt = u2   differentiate y_C = y_A + d sin(yaw) to check)

The node converts between the odometry frame (base_link at A) and C with :func:`axle_to_reference`
and :func:`reference_to_axle`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from ..core.datatypes import FloatArray
from ..core.settings import setting, validate_settings

STATE_NAMES = ("x", "y", "yaw", "v", "omega")
CONTROL_NAMES = ("u1", "u2")
N_STATE = 5
N_CONTROL = 2


@dataclass
class VehicleParams:
    """Vehicle geometry and limits (seed thesis defaults; see the field metadata)."""

    radius: float = setting(
        0.42, "Radius of the circle that covers the vehicle, m.", low=0.01, high=20.0
    )
    offset_d: float = setting(
        0.0,
        "Distance of the reference point ahead of the wheel-axle midpoint, m.",
        low=0.0,
        high=10.0,
    )
    v_max: float = setting(3.0, "Speed limit, m/s.", low=0.01, high=100.0)
    omega_max: float = setting(10.0, "Yaw-rate limit, rad/s.", low=0.01, high=100.0)
    accel_max: float = setting(5.0, "Limit on |dv/dt|, m/s^2.", low=0.01, high=100.0)
    alpha_max: float = setting(5.0, "Limit on |domega/dt|, rad/s^2.", low=0.01, high=100.0)
    v_min: Optional[float] = setting(
        None,
        "Lowest (most negative) speed, m/s (default -v_max).",
        kind="float",
        low=-100.0,
        high=0.0,
        optional=True,
    )
    a_lat: Optional[float] = setting(
        None,
        "Lateral-acceleration limit |v omega| <= a_lat, m/s^2 (0 or null: none).",
        kind="float",
        low=0.0,
        high=100.0,
        strict=True,
        optional=True,
        none_as=0.0,
    )

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first invalid field."""
        validate_settings(self, "vehicle.")

    def plausible(self, v: float, omega: float, factor: float) -> bool:
        """
        Whether a measured ``(v, omega)`` is physically possible for this vehicle.

        Anything faster than ``factor`` times the limits plus 0.1 (m/s, rad/s) is a sensor or
        driver fault, not a state to plan from.
        """
        top = max(self.v_max, abs(self.speed_min))
        return abs(v) <= factor * top + 0.1 and abs(omega) <= factor * self.omega_max + 0.1

    @property
    def speed_min(self) -> float:
        """Return the lowest allowed speed (``v_min`` or ``-v_max``)."""
        return -self.v_max if self.v_min is None else float(self.v_min)

    def control_bounds(self) -> Tuple[FloatArray, FloatArray]:
        """Return ``(u_lb, u_ub)``."""
        ub = np.array([self.accel_max, self.alpha_max])
        return -ub, ub

    def velocity_bounds(self) -> Tuple[FloatArray, FloatArray]:
        """Return the bounds of ``(v, omega)``."""
        return np.array([self.speed_min, -self.omega_max]), np.array([self.v_max, self.omega_max])


def kinematics_casadi(x: ca.SX, u: ca.SX, d: ca.SX) -> ca.SX:
    """Return ``dX/dt`` for the offset-point kinematics (CasADi symbols)."""
    yaw, v, omega = x[2], x[3], x[4]
    return ca.vertcat(
        v * ca.cos(yaw) - d * omega * ca.sin(yaw),
        v * ca.sin(yaw) + d * omega * ca.cos(yaw),
        omega,
        u[0],
        u[1],
    )


def kinematics(x: ArrayLike, u: ArrayLike, d: float) -> FloatArray:
    """Return ``dX/dt`` for the offset-point kinematics in numpy, broadcasting over rows."""
    xa = np.asarray(x, dtype=float)
    ua = np.asarray(u, dtype=float)
    yaw, v, omega = xa[..., 2], xa[..., 3], xa[..., 4]
    return np.stack(
        [
            v * np.cos(yaw) - d * omega * np.sin(yaw),
            v * np.sin(yaw) + d * omega * np.cos(yaw),
            omega,
            ua[..., 0],
            ua[..., 1],
        ],
        axis=-1,
    )


def step_toward(
    x: ArrayLike, v_cmd: float, omega_cmd: float, dt: float, vehicle: "VehicleParams"
) -> FloatArray:
    """
    Advance the state ``dt`` seconds toward commanded speeds, at the acceleration limits.

    The base model of the simulator and of the planner's predictions: ``dv/dt`` and
    ``domega/dt`` drive the speeds to their commands as fast as the limits allow, and the pose
    follows the offset-point kinematics (midpoint rule).
    """
    xa = np.asarray(x, dtype=float)
    u = np.array(
        [
            np.clip((v_cmd - xa[3]) / dt, -vehicle.accel_max, vehicle.accel_max),
            np.clip((omega_cmd - xa[4]) / dt, -vehicle.alpha_max, vehicle.alpha_max),
        ]
    )
    mid = xa + 0.5 * dt * kinematics(xa, u, vehicle.offset_d)
    return xa + dt * kinematics(mid, u, vehicle.offset_d)
