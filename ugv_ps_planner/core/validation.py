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
Field checks shared by every settings dataclass: a ``ValueError`` that names the field.

The configuration dataclasses (vehicle, optimiser, planner, tracker, baselines, node) validate
their fields with these two functions, so that a bad value from a scenario file, a ROS
parameter or Python code gives the same message: ``<name>: must be ..., got <value>``. Booleans
are not numbers here, and NaN is never accepted.
"""

from __future__ import annotations

import math
from typing import Optional


def check_number(
    name: str,
    value: object,
    low: Optional[float] = None,
    high: Optional[float] = None,
    *,
    strict: bool = False,
    finite: bool = True,
) -> None:
    """
    Raise ``ValueError`` unless ``value`` is a real number within the limits.

    Parameters
    ----------
    name : str
        Field name used in the message.
    value : object
        The value to check.
    low, high : float, optional
        Inclusive limits (``low`` is exclusive with ``strict``).
    strict : bool
        Require ``value > low`` rather than ``value >= low``.
    finite : bool
        Reject infinities (NaN is always rejected).

    """
    if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value):
        raise ValueError(f"{name}: must be a number, got {value!r}")
    if finite and not math.isfinite(value):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    below = low is not None and (value <= low if strict else value < low)
    above = high is not None and value > high
    if not (below or above):
        return
    if low is not None and high is not None:
        opening = "(" if strict else "["
        raise ValueError(f"{name}: must be in {opening}{low:g}, {high:g}], got {value!r}")
    if low is not None:
        raise ValueError(f"{name}: must be {'>' if strict else '>='} {low:g}, got {value!r}")
    raise ValueError(f"{name}: must be <= {high:g}, got {value!r}")


def check_integer(
    name: str, value: object, low: Optional[int] = None, high: Optional[int] = None
) -> None:
    """Raise ``ValueError`` unless ``value`` is an integer (not a bool) in ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"{name}: must be an integer, got {value!r}")
    if (low is not None and value < low) or (high is not None and value > high):
        if low is not None and high is not None:
            raise ValueError(f"{name}: must be an integer in [{low}, {high}], got {value!r}")
        if low is not None:
            raise ValueError(f"{name}: must be an integer >= {low}, got {value!r}")
        raise ValueError(f"{name}: must be an integer <= {high}, got {value!r}")
