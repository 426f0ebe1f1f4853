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
Reactive crowds for the simulator: agents that avoid each other and the vehicle (social force).

Each agent walks its waypoints in a loop under Helbing's social-force model: a drive towards
the next waypoint at its preferred speed (relaxation time ``tau``), an exponential repulsion
from every other agent and from the vehicle (strength ``A``, range ``B``, weighted by an
anisotropy ``lambda`` towards what is in front, part of it turned to the agent's right for
what comes head-on), and a speed cap. Strengths are accelerations (m/s^2). Behaviours that break a
constant-velocity prediction are part of each agent's script:

* **pauses** -- it stands still at a waypoint for a while, then sets off (often sideways);
* **turn-backs** -- at a random moment it turns round and walks its route backwards;
* **cutters** -- its waypoints cross the vehicle's corridor;
* **inattentive** agents -- they do not react to the vehicle at all (a person on a phone).

The agents are integrated with the physics step (semi-implicit Euler), after the vehicle, so
they react to where it is. The model is deterministic for a given seed. The benchmark writes
its own model rather than using ``pysocialforce`` (which needs numba and a scene format of its
own); it is a dozen vectorised lines, tested for the properties the benchmark relies on.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import List, Optional, Sequence

import numpy as np

from ..core.datatypes import FloatArray


@dataclass
class Agent:
    """
    One walker's script.

    Attributes
    ----------
    waypoints : list of (x, y)
        Visited in a loop, m.
    speed : float
        Preferred walking speed, m/s.
    radius : float
        Body radius, m.
    pause : float
        Time it stands at each waypoint, s.
    turn_back_at : float
        Time at which it reverses its route (inf: never), s.
    attentive : bool
        Whether it reacts to the vehicle.

    """

    waypoints: List[Sequence[float]]
    speed: float = 1.2
    radius: float = 0.3
    pause: float = 0.0
    turn_back_at: float = math.inf
    attentive: bool = True


@dataclass
class SocialForce:
    """Parameters of the social-force model (Helbing and Molnar 1995; Moussaid et al.)."""

    tau: float = 0.5
    stop_time: float = 0.1
    agent_strength: float = 10.0
    agent_range: float = 0.3
    vehicle_strength: float = 15.0
    vehicle_range: float = 0.4
    anisotropy: float = 0.4
    sidestep: float = 0.4
    max_speed: float = 1.8
    arrive: float = 0.3


@dataclass
class Crowd:
    """
    The state of a reactive crowd (positions and velocities), advanced with the physics.

    Parameters
    ----------
    agents : list of Agent
        The scripts.
    vehicle_radius : float
        The vehicle's radius, m (the agents keep away from its body).
    model : SocialForce
        The force parameters.

    """

    agents: List[Agent]
    vehicle_radius: float = 0.4
    model: SocialForce = field(default_factory=SocialForce)

    def __post_init__(self) -> None:
        self.pos = np.array([a.waypoints[0] for a in self.agents], dtype=float).reshape(-1, 2)
        self.vel = np.zeros_like(self.pos)
        self.radii = np.array([a.radius for a in self.agents], dtype=float)
        self._target = np.ones(len(self.agents), dtype=int) % np.maximum(
            [len(a.waypoints) for a in self.agents], 1)
        self._waiting = np.zeros(len(self.agents))
        self._reversed = np.zeros(len(self.agents), dtype=bool)
        self.t = 0.0

    def _goal_points(self) -> FloatArray:
        """Return each agent's current waypoint."""
        return np.array([a.waypoints[k] for a, k in zip(self.agents, self._target)], dtype=float)

    def _drive(self) -> FloatArray:
        """Return the drive towards the waypoints (zero while waiting)."""
        m = self.model
        speed = np.array([a.speed for a in self.agents], dtype=float)
        to_goal = self._goal_points() - self.pos
        dist = np.maximum(np.hypot(to_goal[:, 0], to_goal[:, 1]), 1e-9)
        desired = to_goal / dist[:, None] * speed[:, None]
        waiting = self._waiting > 0.0
        desired[waiting] = 0.0
        # A walker stops within a few steps (stop_time), but eases into a new direction (tau).
        relax = np.where(waiting, m.stop_time, m.tau)
        return (desired - self.vel) / relax[:, None]

    def _repulsion(self, vehicle: Optional[FloatArray]) -> FloatArray:
        """Return the forces from the other agents and from the vehicle."""
        m = self.model
        n = len(self.agents)
        force = np.zeros((n, 2))
        heading = self.vel / np.maximum(np.hypot(self.vel[:, 0], self.vel[:, 1]), 1e-9)[:, None]
        sources = [(self.pos, self.radii, m.agent_strength, m.agent_range, np.ones(n, bool))]
        if vehicle is not None:
            attentive = np.array([a.attentive for a in self.agents], dtype=bool)
            sources.append((np.asarray(vehicle, dtype=float)[None, :2],
                            np.array([self.vehicle_radius]), m.vehicle_strength,
                            m.vehicle_range, attentive))
        for others, radii, strength, reach, who in sources:
            d = self.pos[:, None, :] - others[None, :, :]
            dist = np.maximum(np.hypot(d[..., 0], d[..., 1]), 1e-9)
            normal = d / dist[..., None]
            gap = self.radii[:, None] + radii[None, :] - dist
            mag = strength * np.exp(gap / reach)
            if others is self.pos:
                np.fill_diagonal(mag, 0.0)
            # Anisotropy: what is ahead counts fully, what is behind by lambda.
            cos = -(heading[:, None, :] * normal).sum(axis=-1)
            mag = mag * (m.anisotropy + (1.0 - m.anisotropy) * (1.0 + cos) / 2.0)
            # A share of the push turns to the agent's right: head-on pairs step aside.
            right = np.stack([normal[..., 1], -normal[..., 0]], axis=-1)
            push = normal + m.sidestep * np.maximum(cos, 0.0)[..., None] * right
            force += np.where(who[:, None], (mag[..., None] * push).sum(axis=1), 0.0)
        return force

    def _scripts(self, dt: float) -> None:
        """Advance waypoints, pauses and turn-backs."""
        m = self.model
        self._waiting = np.maximum(self._waiting - dt, 0.0)
        goals = self._goal_points()
        near = np.hypot(*(goals - self.pos).T) < m.arrive
        for i, a in enumerate(self.agents):
            count = len(a.waypoints)
            if not self._reversed[i] and self.t >= a.turn_back_at:
                self._reversed[i] = True
                self._target[i] = (self._target[i] - 1) % count
                continue
            if near[i] and self._waiting[i] <= 0.0 and count > 1:
                step = -1 if self._reversed[i] else 1
                self._target[i] = (self._target[i] + step) % count
                self._waiting[i] = a.pause

    def advance(self, dt: float, vehicle: Optional[FloatArray] = None) -> None:
        """Move the agents by one step ``dt`` (s), reacting to the vehicle at ``vehicle``."""
        if not len(self.agents):
            return
        self._scripts(dt)
        accel = self._drive() + self._repulsion(vehicle)
        self.vel = self.vel + accel * dt
        speed = np.hypot(self.vel[:, 0], self.vel[:, 1])
        cap = np.minimum(self.model.max_speed / np.maximum(speed, 1e-9), 1.0)
        self.vel *= cap[:, None]
        self.pos = self.pos + self.vel * dt
        self.t += dt
