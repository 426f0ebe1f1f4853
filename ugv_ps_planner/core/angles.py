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
Angles and the two points of the vehicle: wrapping, unwrapping, axle midpoint and reference point.

``(x, y)`` of a plan is the reference point C at distance ``d`` ahead of the wheel-axle midpoint
A (``base_link``): C = A + d (cos yaw, sin yaw). :func:`axle_to_reference` and
:func:`reference_to_axle` convert between them; :func:`wrap_angle` and :func:`unwrap_near` keep
headings continuous.
"""

from __future__ import annotations

import math
from typing import Tuple

import numpy as np
from numpy.typing import ArrayLike

from .datatypes import FloatArray


def axle_to_reference(x: float, y: float, yaw: float, d: float) -> Tuple[float, float]:
    """Map the axle-midpoint position A to the reference point C = A + d (cos yaw, sin yaw)."""
    return x + d * math.cos(yaw), y + d * math.sin(yaw)


def reference_to_axle(x: float, y: float, yaw: float, d: float) -> Tuple[float, float]:
    """Inverse of :func:`axle_to_reference`."""
    return x - d * math.cos(yaw), y - d * math.sin(yaw)


def wrap_angle(angle: ArrayLike) -> FloatArray:
    """Wrap angles to ``[-pi, pi)``."""
    return (np.asarray(angle, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def unwrap_near(angle: float, reference: float) -> float:
    """Return the representative of ``angle`` (mod 2 pi) closest to ``reference``."""
    return float(reference + wrap_angle(angle - reference))
