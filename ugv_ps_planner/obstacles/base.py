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
The obstacle protocol: what every shape offers the planner, the NLP and the simulator.

An obstacle is described at ``t = 0`` (the time of its description) and may move. Every shape
implements :class:`Obstacle`: clearance of points at times, containment with a pad, the
prediction shift, a bounding circle, the geometry the router and the plots need, and its
contribution to the NLP: a :class:`SlotFamily` (how one slot of that shape is written as a
constraint on the vehicle's position, and how an obstacle is packed into the slot's runtime
parameters). Consumers handle obstacles only through this protocol; adding a shape is one new
module here, plus its message and scenario parsing.
"""

from __future__ import annotations

import math
from typing import Any, Hashable, Protocol, Sequence, Tuple

import numpy as np

from ..core.datatypes import FloatArray

#: Where unused slots are parked (m from the origin).
PARK_DISTANCE = 1.0e4


class SlotFamily(Protocol):
    """
    One kind of obstacle slot of the NLP: its parameters and its clearance constraint.

    Attributes
    ----------
    name : str
        Family name (a block of the NLP's parameter layout).
    size : int
        Runtime parameters per slot.

    """

    name: str
    size: int

    def gap(self, x: Any, y: Any, t: Any, p: Any) -> Tuple[Any, Any]:
        """
        Return ``(gap, active)`` of one slot (CasADi expressions).

        ``gap >= 0`` is the clearance constraint of a vehicle centre at ``(x, y)`` at time
        ``t``, the obstacle grown by the padding it was packed with; ``active`` is 1 for a used
        slot and 0 for a parked one.
        """

    def pack(self, obstacle: "Obstacle", pad: float) -> FloatArray:
        """Return the slot parameters of ``obstacle`` grown by ``pad`` (vehicle + margin), m."""

    def park(self, index: int, count: int) -> FloatArray:
        """Return the parameters of an unused slot (far away and inactive)."""


class Obstacle(Protocol):
    """What the planner, the optimiser, the router, the simulator and the plots need."""

    ident: str

    @property
    def moving(self) -> bool:
        """Return True when the obstacle moves."""

    @property
    def slot_family(self) -> SlotFamily:
        """Return the NLP slot family of this shape."""

    def clearance(
        self, points: FloatArray, times: FloatArray, inflated: bool = False
    ) -> FloatArray:
        """
        Return the signed distance from ``points`` (rows ``x, y`` at ``times``) to the surface.

        Negative inside. With ``inflated``, the predicted growth of an uncertain obstacle counts.
        """

    def contains(self, x: float, y: float, pad: float = 0.0, t: float = 0.0) -> bool:
        """Whether the point is inside the obstacle grown by ``pad`` at time ``t``."""

    def shifted(self, dt: float) -> "Obstacle":
        """Return the same obstacle described ``dt`` seconds later."""

    def bounding_circle(self) -> Any:
        """Return the smallest-known enclosing :class:`CircleObstacle` (same motion)."""

    def segment_distance(self, p: FloatArray, q: FloatArray, upper: float = math.inf) -> Any:
        """
        Return the smallest distance from the segment ``p -> q`` to the obstacle (t = 0).

        ``p`` and ``q`` are points ``(2,)`` (a float is returned) or rows of points ``(n, 2)``
        (an array ``(n,)``, one distance per segment). A distance above ``upper`` may be
        returned as any value above it (``inf``): a clearance test needs no more, and a
        search that knows its bound can stop early.
        """

    def occupancy(self, gx: FloatArray, gy: FloatArray, pad: float) -> np.ndarray:
        """Return a boolean grid: True where a grid point is inside the obstacle grown by pad."""

    def outline(self, t: float = 0.0, count: int = 32) -> FloatArray:
        """Return the boundary at time ``t`` as a closed polyline, rows ``x, y``."""

    def signature(self) -> Hashable:
        """Return a coarse, hashable description (to tell when the static map changed)."""


def parked_position(index: int, count: int) -> Tuple[float, float]:
    """Where unused slot ``index`` of ``count`` is parked: spread on a far circle."""
    angle = 2.0 * np.pi * index / max(count, 1)
    return PARK_DISTANCE * float(np.cos(angle)), PARK_DISTANCE * float(np.sin(angle))


def split_by_family(obstacles: Sequence[Obstacle]) -> dict:
    """Group obstacles by the name of their slot family, keeping their order."""
    out: dict = {}
    for ob in obstacles:
        out.setdefault(ob.slot_family.name, []).append(ob)
    return out
