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
What the baseline planners share: goal bookkeeping, inputs, stops and in-place turns.

:class:`BaselinePlanner` is the base of :class:`~ugv_ps_planner.baselines.YuanShimPlanner` and
:class:`~ugv_ps_planner.baselines.DWAPlanner`. It holds the vehicle, the settings (with the goal
tolerances optionally overridden), the obstacle tracker and the statistics, and implements the
parts of :class:`~ugv_ps_planner.planning.protocol.LocalPlanner` (and of what the ROS node and
the simulator need beyond it, see
:class:`~ugv_ps_planner.planning.receding_horizon.RecedingHorizonPlanner`) that do not depend on
the method:

* the goal: :meth:`~BaselinePlanner.set_goal`, :meth:`~BaselinePlanner.clear_goal` and
  :attr:`~BaselinePlanner.goal_reached`;
* the obstacle inputs: :meth:`~BaselinePlanner.observe` (observations without a state),
  :meth:`~BaselinePlanner.forget` and :meth:`~BaselinePlanner.forget_all`;
* faulted inputs: :meth:`~BaselinePlanner.hold` stops the vehicle (a plain brake) until the next
  usable state arrives, and :meth:`~BaselinePlanner.command` without a state brakes from the
  last command toward zero;
* the stops and turns: :func:`brake_command` (one period of full deceleration) and
  :func:`turn_command` (an in-place turn that can stop in time).

A subclass implements ``update`` and ``plan_samples``, its control law in ``_control`` and the
reset of its plan in ``_drop_plan``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, cast, Dict, Generic, List, Optional, Protocol, Sequence, Tuple, TypeVar

import numpy as np

from ..core.angles import wrap_angle
from ..core.datatypes import Goal, ObstacleObservation, StateEstimate, Workspace
from ..models.vehicle import VehicleParams
from ..obstacles.tracking import ObstacleTracker, TrackerConfig
from ..planning.protocol import PlannerStats


class BaselineConfig(Protocol):
    """The settings every baseline has (its config dataclass has more)."""

    replan_period: float
    goal_tolerance: float
    yaw_tolerance: float
    k_rotate: float
    tracker: TrackerConfig


ConfigT = TypeVar("ConfigT", bound=BaselineConfig)


def turn_command(error: float, gain: float, omega_max: float, alpha_max: float) -> float:
    """
    Return the yaw rate of an in-place turn: proportional, capped so the turn can stop in time.

    Parameters
    ----------
    error : float
        Heading error to turn away, rad.
    gain : float
        Proportional gain, 1/s.
    omega_max : float
        Yaw-rate limit, rad/s.
    alpha_max : float
        Yaw-acceleration limit, rad/s^2: the rate is at most ``sqrt(2 alpha_max |error|)``.

    Returns
    -------
    float
        The yaw rate, of the sign of ``error``.

    """
    cap = min(omega_max, math.sqrt(2.0 * alpha_max * abs(error)))
    return float(np.clip(gain * error, -cap, cap))


def step_toward_zero(value: float, step: float) -> float:
    """Return ``value`` moved toward 0 by ``step`` (not past it); a non-finite value gives 0."""
    if not math.isfinite(value):
        return 0.0
    return math.copysign(max(abs(value) - step, 0.0), value)


def brake_command(
    v: float, omega: float, vehicle: VehicleParams, period: float
) -> Tuple[float, float]:
    """
    Return the emergency-stop command: ``(v, omega)`` stepped toward 0 at full deceleration.

    Parameters
    ----------
    v, omega : float
        Speed and yaw rate to brake from (non-finite ones become 0).
    vehicle : VehicleParams
        ``accel_max`` and ``alpha_max`` give the deceleration.
    period : float
        Time the step covers, s.

    Returns
    -------
    tuple of float
        ``(v, omega)``, no larger in magnitude than the input.

    """
    return (
        step_toward_zero(v, vehicle.accel_max * period),
        step_toward_zero(omega, vehicle.alpha_max * period),
    )


def _with_overrides(config: ConfigT, overrides: Dict[str, float]) -> ConfigT:
    """Return ``config``, or a validated copy with ``overrides`` applied (a dataclass)."""
    if not overrides:
        return config
    return cast(ConfigT, dataclasses.replace(cast(Any, config), **overrides))


class BaselinePlanner(Generic[ConfigT]):
    """
    Base of the baseline planners (see the module docstring).

    Parameters
    ----------
    vehicle : VehicleParams, optional
        Vehicle geometry and limits (defaults: the seed's).
    config : ConfigT
        Planner settings.
    workspace : Workspace, optional
        Bounds of the reference point; None: unbounded.
    goal_tolerance, yaw_tolerance : float, optional
        Override the goal tolerances of ``config``.

    Attributes
    ----------
    name : str
        The planner's name.
    stats : PlannerStats
        Replans, their wall times, failures, fallbacks and brakes.
    tracker : ObstacleTracker
        The velocity estimator fed with the observations.

    """

    name = "baseline"
    #: The mode a new goal starts in.
    active_mode = "track"

    def __init__(
        self,
        vehicle: Optional[VehicleParams],
        config: ConfigT,
        workspace: Optional[Workspace] = None,
        goal_tolerance: Optional[float] = None,
        yaw_tolerance: Optional[float] = None,
    ) -> None:
        self.vehicle = vehicle or VehicleParams()
        overrides = {
            k: v
            for k, v in (("goal_tolerance", goal_tolerance), ("yaw_tolerance", yaw_tolerance))
            if v is not None
        }
        self.config: ConfigT = _with_overrides(config, overrides)
        self.workspace = workspace
        self.tracker = ObstacleTracker(self.config.tracker)
        self.stats = PlannerStats()
        self._goal: Optional[Goal] = None
        self._pending: Optional[str] = None
        self._mode = "idle"
        self._reached = False
        self._holding = False
        self._last_command: Tuple[float, float] = (0.0, 0.0)
        self._last_command_t = -math.inf

    # ------------------------------------------------------------------ goal
    @property
    def goal_reached(self) -> bool:
        """Return True once the goal tolerances are met (the planner then commands a stop)."""
        return self._reached

    @property
    def mode(self) -> str:
        """Return ``hold`` while inputs fault, else the planner's own state: ``idle``, ..."""
        return "hold" if self._holding else self._mode

    def set_goal(self, goal: Goal, now: float) -> None:
        """Set (or change) the goal; the next update plans for it at once."""
        for name in ("x", "y", "yaw"):
            if not math.isfinite(getattr(goal, name)):
                raise ValueError(f"goal.{name}: must be finite, got {getattr(goal, name)!r}")
        self._goal = goal
        self._drop_plan()
        self._pending = "goal"
        self._mode = self.active_mode
        self._reached = False

    def clear_goal(self) -> None:
        """Forget the goal: the vehicle stops."""
        self._goal = None
        self._drop_plan()
        self._pending = None
        self._mode = "idle"
        self._reached = False

    # ------------------------------------------------------------------ inputs
    def forget(self, ident: str) -> None:
        """Forget one obstacle track (and its duplicate twins), e.g. on a DELETE marker."""
        self.tracker.remove(ident)

    def forget_all(self) -> None:
        """Forget every obstacle track (a DELETEALL marker)."""
        self.tracker.reset()

    def observe(self, observations: Sequence[ObstacleObservation], now: float) -> List[str]:
        """
        Ingest obstacle observations without a state estimate (e.g. while odometry is stale).

        A new track makes the next update with a state replan at once.

        Parameters
        ----------
        observations : sequence of ObstacleObservation
            The observations since the last call (invalid ones are ignored).
        now : float
            Clock time, s.

        Returns
        -------
        list of str
            The identities of new tracks.

        """
        created = self._ingest(observations, now)
        if created and self._pending is None:
            self._pending = "new_obstacle"
        return created

    def hold(self, now: float, reason: str) -> None:
        """
        Stop because an input is faulted (stale or bad odometry, refused obstacle input).

        The plan is dropped and :meth:`command` brakes from the last command toward zero until
        an update brings a usable state, which replans at once. A hold already under way is
        kept; one with an active goal counts a brake and the reason ``hold_<reason>``.
        """
        if self._holding:
            return
        self._holding = True
        self._drop_plan()
        if self._goal is not None and not self._reached:
            self.stats.count_reason(f"hold_{reason}")
            self.stats.brakes += 1

    def _ingest(self, observations: Sequence[ObstacleObservation], now: float) -> List[str]:
        """Feed the valid observations to the tracker; return the identities of new tracks."""
        return self.tracker.update([o for o in observations if o.is_valid()], now)

    def _resume(self) -> None:
        """End a hold on a usable state: the next step replans at once."""
        if self._holding:
            self._holding = False
            if self._pending is None:
                self._pending = "resume"

    # ------------------------------------------------------------------ outputs
    def command(self, state: Optional[StateEstimate], now: float) -> Tuple[float, float]:
        """
        Return the ``(v, omega)`` command at ``now`` (always finite).

        Zero without a goal (or with a non-finite state); without a ``state``, or during a
        :meth:`hold`, the last command stepped toward zero at full deceleration over the time
        since it was given; otherwise the planner's control law.
        """
        if self._goal is None:
            out = (0.0, 0.0)
        elif state is None or self._holding:
            out = self._coast_down(now)
        elif not state.is_finite():
            out = (0.0, 0.0)
        else:
            out = self._control(state, now)
        if not (math.isfinite(out[0]) and math.isfinite(out[1])):
            out = (0.0, 0.0)
        self._last_command, self._last_command_t = out, now
        return out

    def _coast_down(self, now: float) -> Tuple[float, float]:
        """Return the last command braked toward zero over the time since it was given."""
        elapsed = max(now - self._last_command_t, 0.0)
        if math.isnan(elapsed):
            elapsed = math.inf
        return brake_command(*self._last_command, self.vehicle, elapsed)

    def _brake(self, state: StateEstimate) -> Tuple[float, float]:
        """Return the state's ``(v, omega)`` braked at full deceleration over one period."""
        return brake_command(state.v, state.omega, self.vehicle, self.config.replan_period)

    def _turn_in_place(self, target_yaw: float, state: StateEstimate) -> Tuple[float, float]:
        """Return the command turning in place toward ``target_yaw`` (see :func:`turn_command`)."""
        veh = self.vehicle
        err = float(wrap_angle(target_yaw - state.yaw))
        return 0.0, turn_command(err, self.config.k_rotate, veh.omega_max, veh.alpha_max)

    # ------------------------------------------------------------------ for the subclasses
    def _control(self, state: StateEstimate, now: float) -> Tuple[float, float]:
        """Return the command of the planner's law for a finite ``state`` and a goal."""
        raise NotImplementedError

    def _drop_plan(self) -> None:
        """Forget the current plan (a new goal, no goal, a hold)."""


__all__: List[str] = [
    "BaselineConfig",
    "BaselinePlanner",
    "brake_command",
    "step_toward_zero",
    "turn_command",
]
