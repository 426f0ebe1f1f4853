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


"""The shared field checks: every settings class reports the field and the rule it broke."""

import math

import pytest
from ugv_ps_planner.core.validation import check_integer, check_number
from ugv_ps_planner.models.vehicle import VehicleParams
from ugv_ps_planner.obstacles.tracking import TrackerConfig
from ugv_ps_planner.planning.config import PlannerConfig


@pytest.mark.parametrize(
    "args, kwargs, message",
    [
        (("w", True), {}, r"w: must be a number, got True"),
        (("w", "3"), {}, r"w: must be a number, got '3'"),
        (("w", math.nan), {}, r"w: must be a number, got nan"),
        (("w", math.inf), {}, r"w: must be finite, got inf"),
        (("w", -1.0, 0.0), {}, r"w: must be >= 0, got -1.0"),
        (("w", 0.0, 0.0), {"strict": True}, r"w: must be > 0, got 0.0"),
        (("w", 1.5, 0.1, 1.0), {}, r"w: must be in \[0.1, 1\], got 1.5"),
        (("w", 0.0, 0.0, 1.0), {"strict": True}, r"w: must be in \(0, 1\], got 0.0"),
        (("w", 0.5, None, 0.0), {}, r"w: must be <= 0, got 0.5"),
    ],
)
def test_check_number_names_the_field_and_the_rule(args, kwargs, message):
    with pytest.raises(ValueError, match=message):
        check_number(*args, **kwargs)


def test_check_number_accepts_values_in_range_and_inf_when_allowed():
    check_number("w", 0.0, 0.0)
    check_number("w", 1.0, 0.1, 1.0)
    check_number("w", math.inf, 0.0, strict=True, finite=False)
    check_number("w", -math.inf, finite=False)


@pytest.mark.parametrize(
    "value, low, high, message",
    [
        (2.0, 0, None, r"n: must be an integer, got 2.0"),
        (False, 0, None, r"n: must be an integer, got False"),
        (1, 2, 200, r"n: must be an integer in \[2, 200\], got 1"),
        (-1, 0, None, r"n: must be an integer >= 0, got -1"),
    ],
)
def test_check_integer(value, low, high, message):
    with pytest.raises(ValueError, match=message):
        check_integer("n", value, low, high)
    check_integer("n", 5, 0, 10)


@pytest.mark.parametrize(
    "build, message",
    [
        (lambda: VehicleParams(radius=0.0), r"vehicle\.radius: must be in \[0.01, 20\]"),
        (lambda: VehicleParams(v_min=0.5), r"vehicle\.v_min: must be in \[-100, 0\]"),
        (lambda: VehicleParams(v_max="fast"), r"vehicle\.v_max: must be a number"),
        (lambda: TrackerConfig(timeout="abc"), r"tracker\.timeout: must be a number"),
        (lambda: TrackerConfig(max_inflation=0.0), r"tracker\.max_inflation: must be in \(0, 10"),
        (lambda: PlannerConfig().updated(nodes=1), r"nodes: must be an integer in \[2, 100\]"),
        (lambda: PlannerConfig().updated(control_authority=0.0), r"control_authority: must be in"),
        (
            lambda: PlannerConfig().updated(sensing_range=math.nan),
            r"sensing_range: must be a number",
        ),
    ],
)
def test_settings_classes_use_the_shared_messages(build, message):
    with pytest.raises(ValueError, match=message):
        build()


def test_unlimited_sensing_range_is_allowed():
    assert PlannerConfig().updated(sensing_range=math.inf).sensing_range == math.inf
