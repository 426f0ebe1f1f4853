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

"""Settings metadata: validation, flat/nested/dotted mappings, round trips, rebuild keys."""

from dataclasses import dataclass, fields
import math
from typing import Optional

import pytest
from ugv_ps_planner.core.settings import (
    iter_settings,
    range_text,
    setting,
    settings_from_mapping,
    settings_paths,
    settings_to_mapping,
    spec_of,
    updated,
    validate_settings,
)
from ugv_ps_planner.obstacles.tracking import TrackerConfig
from ugv_ps_planner.ocp.solver import SolverOptions
from ugv_ps_planner.planning.config import planner_problem, PlannerConfig
from ugv_ps_planner.planning.problem_config import UGVProblemConfig


@dataclass
class Inner:
    """A nested block."""

    gain: float = setting(1.0, "A gain.", low=0.0, high=10.0)


@dataclass
class Knobs:
    """One field of every kind."""

    count: int = setting(3, "A count.", low=1, high=9)
    rate: float = setting(0.5, "A rate, 1/s.", low=0.0, high=2.0, strict=True)
    limit: float = setting(math.inf, "A limit (inf: none).", low=0.0, finite=False)
    cap: Optional[float] = setting(None, "A cap.", kind="float", low=0.0, high=5.0,
                                   optional=True, none_as=-1.0)
    mode: str = setting("fast", "A mode.", choices=("fast", "slow"))
    on: bool = setting(True, "A switch.")
    options: dict = setting(description="Options.", factory=dict)
    inner: Inner = setting(description="A nested block.", factory=Inner)


def make(**values):
    knobs = Knobs()
    for name, value in values.items():
        setattr(knobs, name, value)
    return knobs


@pytest.mark.parametrize(
    "values, needle",
    [
        ({"count": 0}, r"knobs\.count: must be an integer in \[1, 9\], got 0"),
        ({"count": 2.0}, r"knobs\.count: must be an integer, got 2\.0"),
        ({"count": True}, r"knobs\.count: must be an integer, got True"),
        ({"rate": 0.0}, r"knobs\.rate: must be in \(0, 2\], got 0\.0"),
        ({"rate": 2.5}, r"knobs\.rate: must be in \(0, 2\], got 2\.5"),
        ({"rate": float("nan")}, r"knobs\.rate: must be a number, got nan"),
        ({"rate": False}, r"knobs\.rate: must be a number, got False"),
        ({"rate": "1"}, r"knobs\.rate: must be a number, got '1'"),
        ({"limit": -1.0}, r"knobs\.limit: must be >= 0, got -1\.0"),
        ({"limit": float("nan")}, r"knobs\.limit: must be a number"),
        ({"cap": 6.0}, r"knobs\.cap: must be in \[0, 5\], got 6\.0"),
        ({"mode": "medium"}, r"knobs\.mode: must be one of fast, slow, got 'medium'"),
        ({"on": 1}, r"knobs\.on: must be true or false, got 1"),
        ({"options": {"a": float("inf")}}, r"knobs\.options\.a: must be finite"),
        ({"options": {"a": [1]}}, r"knobs\.options\.a: must be a number, a string or a boolean"),
        ({"inner": Inner(gain=11.0)}, r"knobs\.inner\.gain: must be in \[0, 10\], got 11\.0"),
        ({"inner": {"gain": 1.0}}, r"knobs\.inner: must be a Inner"),
    ],
)
def test_validate_settings_rejects_bad_values_naming_the_field(values, needle):
    with pytest.raises(ValueError, match=needle):
        validate_settings(make(**values), "knobs.")


def test_validate_settings_accepts_and_normalises():
    knobs = make(rate=1, limit=math.inf, cap=None, count=9, options={"x": 1, "y": "s"})
    validate_settings(knobs, "knobs.")
    assert knobs.rate == 1.0 and isinstance(knobs.rate, float)
    assert knobs.count == 9 and isinstance(knobs.count, int)
    assert knobs.cap is None and knobs.limit == math.inf
    knobs = make(rate=2.0, cap=5)
    validate_settings(knobs)
    assert knobs.cap == 5.0 and isinstance(knobs.cap, float)


def test_range_text_shows_the_bounds():
    specs = {f.name: spec_of(f) for f in fields(Knobs)}
    assert range_text(specs["count"]) == " [1, 9]"
    assert range_text(specs["rate"]) == " (0, 2]"
    assert range_text(specs["limit"]) == " [0, inf]"
    assert range_text(specs["mode"]) == " (fast | slow)"
    assert range_text(specs["on"]) == ""


@pytest.mark.parametrize(
    "cls, changes, needle",
    [
        (PlannerConfig, {"horizon": 0.5}, r"^horizon: must be in \[1, 60\], got 0\.5"),
        (PlannerConfig, {"nodes": 1}, r"^nodes: must be an integer in \[2, 100\], got 1"),
        (PlannerConfig, {"margin": float("nan")}, r"^margin: must be a number, got nan"),
        (PlannerConfig, {"margin": True}, r"^margin: must be a number, got True"),
        (PlannerConfig, {"tracker": {"timeout": 0.0}}, r"^tracker\.timeout: must be in"),
        (PlannerConfig, {"solver.max_iter": 0}, r"^solver\.max_iter: must be an integer in"),
        (PlannerConfig, {"objective": "fastest"}, r"^objective: must be one of time, "),
        (UGVProblemConfig, {"check_points": -1}, r"^check_points: must be an integer in"),
    ],
)
def test_composed_settings_name_the_bad_field(cls, changes, needle):
    with pytest.raises(ValueError, match=needle):
        settings_from_mapping(cls, changes)


def test_flat_names_go_into_the_flattened_problem_block():
    config = PlannerConfig.from_mapping({"nodes": 14, "margin": 0.2, "slots": 4, "horizon": 5.0})
    assert config.problem.nodes == 14
    assert config.problem.margin == 0.2
    assert config.problem.slots == 4
    assert config.horizon == 5.0
    # A block given whole is taken as it is.
    whole = PlannerConfig.from_mapping({"problem": UGVProblemConfig(nodes=12)})
    assert whole.problem.nodes == 12 and whole.problem.margin == 0.05


def test_a_flat_name_keeps_the_planner_profile_of_the_other_problem_fields():
    profile = planner_problem()
    config = PlannerConfig.from_mapping({"nodes": 14})
    assert config.problem.nodes == 14
    assert config.problem.w_effort == profile.w_effort == 0.1
    assert config.problem.margin == profile.margin == 0.15
    assert config.problem.check_points == profile.check_points == 1
    assert config.problem.limits_between_nodes is True


def test_no_problem_key_keeps_the_planner_profile():
    assert PlannerConfig.from_mapping({}).problem == planner_problem()
    assert PlannerConfig.from_mapping({"horizon": 4.0}).problem.margin == 0.15


def test_nested_and_dotted_names():
    config = PlannerConfig.from_mapping(
        {"tracker": {"timeout": 2.0, "max_tracks": 10}, "tracker.max_lag": 4.0,
         "solver.max_iter": 80, "solver": {"tol": 1e-5}}
    )
    assert config.tracker.timeout == 2.0
    assert config.tracker.max_tracks == 10
    assert config.tracker.max_lag == 4.0
    assert config.tracker.position_noise == TrackerConfig().position_noise
    assert config.problem.solver.max_iter == 80
    assert config.problem.solver.tol == 1e-5
    assert config.problem.solver.warm_max_iter == SolverOptions().warm_max_iter
    ipopt = PlannerConfig.from_mapping({"solver.ipopt": {"mu_strategy": "monotone"}})
    assert ipopt.problem.solver.ipopt == {"mu_strategy": "monotone"}
    assert ipopt.problem.solver.ipopt_options(False)["ipopt.mu_strategy"] == "monotone"


@pytest.mark.parametrize(
    "data, needle",
    [
        ({"nodez": 3}, r"^nodez: unknown setting \(accepted: .*\bnodes\b.*\btracker\b"),
        ({"tracker.bogus": 1}, r"^tracker\.bogus: unknown setting \(accepted: accel_noise"),
        ({"tracker": {"bogus": 1}}, r"^tracker\.bogus: unknown setting"),
        ({"solver.bogus": 1}, r"^solver\.bogus: unknown setting \(accepted: acceptable_tol"),
        ({"tracker": 3}, r"^tracker: must be a mapping"),
    ],
)
def test_unknown_keys_are_named(data, needle):
    with pytest.raises(ValueError, match=needle):
        PlannerConfig.from_mapping(data)


def test_where_prefixes_the_message():
    with pytest.raises(ValueError, match=r"^planner\.nodez: unknown setting"):
        PlannerConfig.from_mapping({"nodez": 1}, "planner.")


def test_settings_to_mapping_round_trips():
    config = PlannerConfig().updated(
        nodes=14, margin=0.3, horizon=6.0, **{"tracker.timeout": 2.5, "solver.max_iter": 90,
                                              "solver.ipopt": {"max_iter": 70}}
    )
    mapping = settings_to_mapping(config)
    assert mapping["nodes"] == 14 and "problem" not in mapping
    assert mapping["tracker"]["timeout"] == 2.5
    assert mapping["solver"]["max_iter"] == 90
    again = settings_from_mapping(PlannerConfig, mapping)
    assert again == config
    assert PlannerConfig.from_mapping(settings_to_mapping(PlannerConfig())) == PlannerConfig()
    # Every public name of settings_paths is in the mapping at its path.
    for name, path in settings_paths(PlannerConfig).items():
        value = mapping
        for part in name.split("."):
            value = value[part]
        obj = config
        for part in path:
            obj = getattr(obj, part)
        assert value == obj, name


def test_updated_changes_only_what_it_names():
    base = PlannerConfig().updated(**{"tracker.max_lag": 4.0, "solver.tol": 1e-5})
    changed = base.updated(**{"tracker.timeout": 2.0, "nodes": 16})
    assert changed.tracker.timeout == 2.0 and changed.tracker.max_lag == 4.0
    assert changed.problem.nodes == 16 and changed.problem.solver.tol == 1e-5
    assert changed.problem.margin == base.problem.margin == 0.15
    assert base.tracker.timeout == 1.0 and base.problem.nodes == 20  # the original is untouched
    assert updated(TrackerConfig(), timeout=3.0) == TrackerConfig(timeout=3.0)


def test_updated_with_a_nested_mapping_keeps_the_rest_of_the_block():
    base = PlannerConfig().updated(**{"tracker.max_lag": 4.0})
    changed = base.updated(tracker={"timeout": 2.0})
    assert changed.tracker.timeout == 2.0
    assert changed.tracker.max_lag == 4.0


def test_iter_settings_and_paths_name_every_setting_once():
    names = [name for name, _, _, _ in iter_settings(PlannerConfig)]
    paths = settings_paths(PlannerConfig)
    assert names == list(paths) == PlannerConfig.setting_names()
    assert len(set(names)) == len(names)
    assert paths["nodes"] == ("problem", "nodes")
    assert paths["solver.max_iter"] == ("problem", "solver", "max_iter")
    assert paths["solver.ipopt"] == ("problem", "solver", "ipopt")
    assert paths["tracker.timeout"] == ("tracker", "timeout")
    assert paths["horizon"] == ("horizon",)
    kinds = {name: kind for name, _, _, kind in iter_settings(PlannerConfig)}
    assert kinds["nodes"] == "int" and kinds["margin"] == "float"
    assert kinds["solver.ipopt"] == "mapping" and kinds["terminal_controls"] == "vector"
    assert kinds["objective"] == "str" and kinds["limits_between_nodes"] == "bool"


def test_rebuild_key_changes_only_for_rebuild_fields():
    base = PlannerConfig()
    key = base.rebuild_key()
    rebuild = set(PlannerConfig.rebuild_names())
    assert {"nodes", "slots", "polygon_slots", "check_points", "objective", "solve_budget",
            "control_authority", "solver.max_iter", "solver.ipopt"} <= rebuild
    assert not {"margin", "w_effort", "horizon", "tracker.timeout", "replan_period"} & rebuild
    for change in ({"margin": 0.3}, {"w_effort": 2.0}, {"horizon": 5.0},
                   {"tracker.timeout": 2.0}, {"replan_period": 0.5}, {"goal_tolerance": 0.5}):
        assert base.updated(**change).rebuild_key() == key, change
    for change in ({"nodes": 14}, {"slots": 4}, {"polygon_slots": 2}, {"check_points": None},
                   {"solve_budget": 0.2}, {"control_authority": 0.5},
                   {"solver.max_iter": 50}, {"solver.ipopt": {"max_iter": 50}},
                   {"objective": "time"}, {"limits_between_nodes": False}):
        assert base.updated(**change).rebuild_key() != key, change
    # The ipopt mapping is hashable in the key, whatever the order of its options.
    a = base.updated(**{"solver.ipopt": {"max_iter": 50, "mu_strategy": "monotone"}})
    b = base.updated(**{"solver.ipopt": {"mu_strategy": "monotone", "max_iter": 50}})
    assert a.rebuild_key() == b.rebuild_key()
    hash(a.rebuild_key())
    assert len(key) == len(PlannerConfig.rebuild_names())


def test_a_nested_change_of_the_ipopt_passthrough_replaces_it_like_a_dotted_one():
    base = PlannerConfig().updated(**{"solver.ipopt": {"mu_strategy": "monotone"}})
    for options in ({}, {"max_iter": 50}):
        dotted = base.updated(**{"solver.ipopt": options})
        nested = base.updated(solver={"ipopt": options})
        assert dotted.problem.solver.ipopt == options
        assert nested.problem.solver.ipopt == options
