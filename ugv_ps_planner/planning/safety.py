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
Safety checks of plans against predicted obstacles, and dead reckoning.

Pure functions the receding-horizon planner's safety decisions rest on: when a plan first
touches a predicted obstacle, how much clearance a vehicle standing still keeps, and where the
vehicle is by now given the last estimate and the commands the plan in use has issued since.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from .plans import TimedPlan
from ..core.datatypes import FloatArray, StateEstimate
from ..models.vehicle import OMEGA, step_toward, V, VehicleParams
from ..obstacles.base import Obstacle
from ..obstacles.queries import surface_clearance

#: Dead-reckoning step, s.
RECKONING_STEP = 0.02


def first_collision(
    plan: TimedPlan, now: float, obstacles: Sequence[Obstacle], vehicle_radius: float
) -> float:
    """
    Return the absolute time at which ``plan`` first touches a predicted obstacle, or inf.

    ``obstacles`` are described at ``now`` (inflated predictions count). The plan is sampled at
    about 10 points per second of its remaining duration.
    """
    if not obstacles:
        return math.inf
    count = int(min(max(10.0 * (plan.t_end - now), 20), 400))
    times, states = plan.samples(now, count)
    gaps = surface_clearance(states, times - now, obstacles, vehicle_radius, inflated=True)
    hit = np.flatnonzero(gaps.min(axis=1) < 0.0)
    return float(times[hit[0]]) if hit.size else math.inf


def standing_clearance(
    x: FloatArray, obstacles: Sequence[Obstacle], vehicle_radius: float, lookahead: float
) -> float:
    """Return the smallest clearance of a vehicle standing at ``x`` for ``lookahead`` seconds."""
    if not obstacles:
        return math.inf
    times = np.linspace(0.0, lookahead, 31)
    still = np.repeat(np.asarray(x, dtype=float)[None, :], times.size, axis=0)
    return float(surface_clearance(still, times, obstacles, vehicle_radius).min())


def dead_reckon(
    state: StateEstimate,
    plan: Optional[TimedPlan],
    t: float,
    vehicle: VehicleParams,
    max_span: float,
) -> FloatArray:
    """
    Propagate an estimate to time ``t`` through the commands ``plan`` issues meanwhile.

    The plan's reference speeds are taken as the commands (zero without a plan), reached at the
    acceleration limits; at most ``max_span`` seconds are propagated.
    """
    x = state.vector()
    t0 = state.t
    steps = min(max(int(math.ceil((t - t0) / RECKONING_STEP)), 0),
                int(max_span / RECKONING_STEP))
    if steps == 0:
        return x
    dt = (t - t0) / steps
    now = t0
    for _ in range(steps):
        if plan is not None:
            ref = plan.state(now)
            v_cmd, w_cmd = float(ref[V]), float(ref[OMEGA])
        else:
            v_cmd, w_cmd = 0.0, 0.0
        x = step_toward(x, v_cmd, w_cmd, dt, vehicle)
        now += dt
    return x
