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

:class:`DiffDriveModel` owns the state and control names, the dimensions, the one right-hand
side (:func:`kinematics`, for CasADi symbols and numpy rows alike), the bounds and "at rest";
``X, Y, YAW, V, OMEGA`` name the state indices. The node converts between the odometry frame
(base_link at A) and C with :func:`~ugv_ps_planner.core.angles.axle_to_reference`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from ..core.datatypes import FloatArray
from ..core.settings import setting, validate_settings

STATE_NAMES = ("x", "y", "yaw", "v", "omega")
CONTROL_NAMES = ("u1", "u2")
N_STATE = len(STATE_NAMES)
N_CONTROL = len(CONTROL_NAMES)
#: Index of every state by name, and the names as constants: ``state[V]`` is the speed.
STATE_INDEX = {name: i for i, name in enumerate(STATE_NAMES)}
X, Y, YAW, V, OMEGA = (STATE_INDEX[n] for n in STATE_NAMES)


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


class Backend:
    """The operations the right-hand side needs, for numpy arrays or CasADi symbols."""

    def __init__(self, symbolic: bool) -> None:
        self.symbolic = symbolic
        self.cos = ca.cos if symbolic else np.cos
        self.sin = ca.sin if symbolic else np.sin

    def component(self, x: Any, i: int) -> Any:
        """Component ``i`` of a state (column vector symbolically, last axis numerically)."""
        return x[i] if self.symbolic else x[..., i]

    def stack(self, parts: Sequence[Any]) -> Any:
        """Stack components back into a vector (rows numerically)."""
        if self.symbolic:
            return ca.vertcat(*parts)
        return np.stack(np.broadcast_arrays(*parts), axis=-1)


SYMBOLIC = Backend(True)
NUMERIC = Backend(False)


def _backend(x: Any) -> Backend:
    return SYMBOLIC if isinstance(x, (ca.SX, ca.MX, ca.DM)) else NUMERIC


def kinematics(x: Any, u: Any, d: Any) -> Any:
    """
    Return ``dX/dt`` of the offset-point kinematics: the one right-hand side of the model.

    It takes CasADi column vectors (and returns one) or numpy arrays of states and controls as
    rows (and broadcasts over them).
    """
    ops = _backend(x)
    if ops is NUMERIC:
        x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
    yaw, v, omega = (ops.component(x, STATE_INDEX[n]) for n in ("yaw", "v", "omega"))
    return ops.stack(
        [
            v * ops.cos(yaw) - d * omega * ops.sin(yaw),
            v * ops.sin(yaw) + d * omega * ops.cos(yaw),
            omega,
            ops.component(u, 0),
            ops.component(u, 1),
        ]
    )


def kinematics_casadi(x: ca.SX, u: ca.SX, d: ca.SX) -> ca.SX:
    """Return ``dX/dt`` for CasADi symbols (:func:`kinematics`)."""
    return kinematics(x, u, d)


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
    if xa.shape == (N_STATE,):
        return _step_one(xa, float(v_cmd), float(omega_cmd), float(dt), vehicle)
    u = np.array(
        [
            np.clip((v_cmd - xa[V]) / dt, -vehicle.accel_max, vehicle.accel_max),
            np.clip((omega_cmd - xa[OMEGA]) / dt, -vehicle.alpha_max, vehicle.alpha_max),
        ]
    )
    mid = xa + 0.5 * dt * kinematics(xa, u, vehicle.offset_d)
    return xa + dt * kinematics(mid, u, vehicle.offset_d)


def _step_one(
    x: FloatArray, v_cmd: float, omega_cmd: float, dt: float, vehicle: "VehicleParams"
) -> FloatArray:
    """
    :func:`step_toward` for one state, in floats: the same operations in the same order.

    Bit for bit the array path's result (numpy's ``cos`` and ``sin``; tested), a tenth of its
    time (3 against 32 microseconds): the fallback's candidate rollouts, dead reckoning and the
    simulator step one state hundreds of times per cycle.
    """
    px, py, yaw, v, omega = (float(c) for c in x)
    d = vehicle.offset_d
    u_v = min(max((v_cmd - v) / dt, -vehicle.accel_max), vehicle.accel_max)
    u_w = min(max((omega_cmd - omega) / dt, -vehicle.alpha_max), vehicle.alpha_max)
    half = 0.5 * dt
    # The midpoint's pose does not enter the rates; its heading and speeds do.
    m_yaw, m_v, m_w = yaw + half * omega, v + half * u_v, omega + half * u_w
    c, s = float(np.cos(m_yaw)), float(np.sin(m_yaw))
    return np.array([
        px + dt * (m_v * c - d * m_w * s),
        py + dt * (m_v * s + d * m_w * c),
        yaw + dt * m_w,
        v + dt * u_v,
        omega + dt * u_w,
    ])


@dataclass(frozen=True)
class DiffDriveModel:
    """
    The differential-drive model: names, dimensions, right-hand side, bounds, at rest.

    Everything that knows the state layout goes through this object (or the named indices of
    this module): the NLP, the planner's predictions, the fallback manoeuvres, the simulator.
    """

    params: VehicleParams
    state_names: Tuple[str, ...] = STATE_NAMES
    control_names: Tuple[str, ...] = CONTROL_NAMES

    @property
    def n_state(self) -> int:
        """Return the number of states."""
        return len(self.state_names)

    @property
    def n_control(self) -> int:
        """Return the number of controls."""
        return len(self.control_names)

    def index(self, name: str) -> int:
        """Return the index of a state by name."""
        return self.state_names.index(name)

    def rhs(self, x: Any, u: Any, d: Any = None) -> Any:
        """Return ``dX/dt`` (symbolic or numeric; ``d`` defaults to the vehicle's offset)."""
        return kinematics(x, u, self.params.offset_d if d is None else d)

    def position(self, x: Any) -> Tuple[Any, Any]:
        """Return the reference point ``(x, y)`` of a state (symbolic or numeric)."""
        ops = _backend(x)
        return ops.component(x, X), ops.component(x, Y)

    def speed(self, x: Any) -> Any:
        """Return the speed of a state."""
        return _backend(x).component(x, V)

    def lateral_acceleration(self, x: Any) -> Any:
        """Return ``v omega`` of a state (what ``a_lat`` bounds)."""
        ops = _backend(x)
        return ops.component(x, V) * ops.component(x, OMEGA)

    def state_bounds(self, x_range: Tuple[float, float], y_range: Tuple[float, float]) -> Tuple[
            FloatArray, FloatArray]:
        """Return ``(lower, upper)`` state bounds in a box of the reference point."""
        (v_lo, w_lo), (v_hi, w_hi) = self.params.velocity_bounds()
        return (
            np.array([x_range[0], y_range[0], -np.inf, v_lo, w_lo]),
            np.array([x_range[1], y_range[1], np.inf, v_hi, w_hi]),
        )

    def at_rest(self, x: FloatArray, speed: float, yaw_rate: float) -> bool:
        """Whether a state is slower than ``speed`` and turning slower than ``yaw_rate``."""
        return abs(float(x[V])) <= speed and abs(float(x[OMEGA])) <= yaw_rate

    def step(self, x: FloatArray, v_cmd: float, omega_cmd: float, dt: float) -> FloatArray:
        """Advance ``dt`` toward commanded speeds at the limits (:func:`step_toward`)."""
        return step_toward(x, v_cmd, omega_cmd, dt, self.params)
