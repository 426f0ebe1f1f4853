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

"""ROS parameters from the settings metadata: names, descriptors, stand-ins, round trips."""

from dataclasses import replace
import math
from pathlib import Path

import pytest
from ugv_ps_planner.core.datatypes import Workspace
from ugv_ps_planner.models.vehicle import VehicleParams
from ugv_ps_planner.planning.config import PlannerConfig
from ugv_ps_planner.planning.problem_config import MAX_NLP_CONSTRAINTS, nlp_size
from ugv_ps_planner.ros import parameters as P
import yaml

ROOT = Path(__file__).resolve().parents[1]
SPECS = P.parameter_specs()
BY_NAME = {s.name: s for s in SPECS}
DEFAULTS = {s.name: s.default for s in SPECS}


def values(**changes):
    out = dict(DEFAULTS)
    out.update(changes)
    return out


def test_parameter_names_are_unique_and_cover_every_group():
    names = [s.name for s in SPECS]
    assert len(names) == len(set(names))
    for name in ("nodes", "margin", "tracker.timeout", "solver.max_iter", "solver.ipopt",
                 "vehicle.v_min", "vehicle.a_lat", "bounds.x_min", "planning_frame",
                 "max_array_markers", "check_points", "route_resolution"):
        assert name in BY_NAME, name
    assert "terminal_controls" not in BY_NAME  # a vector: not a ROS parameter
    assert "problem" not in BY_NAME and not any(n.startswith("problem.") for n in names)
    assert {s.group for s in SPECS} == set(P.GROUP_TITLES)
    groups = [s.group for s in SPECS]
    assert groups == sorted(groups, key=list(P.GROUP_TITLES).index)
    assert BY_NAME["solver.max_iter"].group == "solver"
    assert BY_NAME["tracker.timeout"].group == "tracker" and BY_NAME["nodes"].group == "planner"
    assert all(s.read_only for s in SPECS if s.group in ("vehicle", "bounds"))
    assert BY_NAME["control_rate"].read_only and not BY_NAME["margin"].read_only
    # Defaults are the dataclasses' (the planner's profile for the NLP), stand-ins for None.
    assert (DEFAULTS["nodes"], DEFAULTS["margin"], DEFAULTS["check_points"]) == (20, 0.15, 1)
    assert DEFAULTS["vehicle.v_min"] == -3.0 and DEFAULTS["vehicle.a_lat"] == 0.0
    assert DEFAULTS["solver.ipopt"] == "" and DEFAULTS["sensing_range"] == math.inf
    assert isinstance(DEFAULTS["bounds.x_min"], float)


def test_descriptor_ranges_match_the_specs():
    checked = 0
    for spec in SPECS:
        d = P.descriptor(spec)
        assert d.read_only == spec.read_only
        assert d.description == spec.spec.description + P.range_text(spec.spec)
        low, high, none_as = spec.spec.low, spec.spec.high, spec.spec.none_as
        bounded = low is not None and high is not None
        if spec.kind == "int" and bounded:
            (r,) = d.integer_range
            floor = int(low) if none_as is None else min(int(low), int(none_as))
            assert (r.from_value, r.to_value, r.step) == (floor, int(high), 1), spec.name
            assert spec.spec.strict is False  # an exclusive integer bound would need low + 1
            checked += 1
        elif spec.kind == "float" and bounded and math.isfinite(high):
            (r,) = d.floating_point_range
            floor = low if none_as is None else min(low, none_as)
            assert (r.from_value, r.to_value) == (floor, high), spec.name
            checked += 1
        else:
            assert not d.integer_range and not d.floating_point_range, spec.name
    assert checked > 50
    # The stand-ins are inside the ranges: check_points -1 (automatic), a_lat 0 (no limit).
    (r,) = P.descriptor(BY_NAME["check_points"]).integer_range
    assert (r.from_value, r.to_value) == (-1, 20)
    (r,) = P.descriptor(BY_NAME["nodes"]).integer_range
    assert (r.from_value, r.to_value) == (2, 100)
    (r,) = P.descriptor(BY_NAME["vehicle.a_lat"]).floating_point_range
    assert (r.from_value, r.to_value) == (0.0, 100.0)
    (r,) = P.descriptor(BY_NAME["vehicle.v_min"]).floating_point_range
    assert (r.from_value, r.to_value) == (-100.0, 0.0)
    (r,) = P.descriptor(BY_NAME["margin"]).floating_point_range
    assert (r.from_value, r.to_value) == (0.0, 2.0)
    # No range where a bound is open or infinite.
    assert not P.descriptor(BY_NAME["sensing_range"]).floating_point_range
    assert not P.descriptor(BY_NAME["solver.max_wall_time"]).floating_point_range
    assert "[0.05, 60]" in P.descriptor(BY_NAME["tracker.timeout"]).description


def test_to_field_undoes_the_stand_ins():
    cp, a_lat = BY_NAME["check_points"], BY_NAME["vehicle.a_lat"]
    assert P.to_field(cp, -1) is None and P.to_field(cp, 3) == 3 and P.to_field(cp, 0) == 0
    assert P.to_field(a_lat, 0.0) is None and P.to_field(a_lat, 0) is None
    assert P.to_field(a_lat, 2) == 2.0 and isinstance(P.to_field(a_lat, 2), float)
    assert P.to_field(BY_NAME["margin"], 1) == 1.0 and isinstance(P.to_field(BY_NAME["margin"],
                                                                             1), float)
    assert P.to_field(BY_NAME["nodes"], 14) == 14
    assert P.to_ros_value(cp, None) == -1 and P.to_ros_value(a_lat, None) == 0.0
    assert P.to_ros_value(BY_NAME["margin"], 1) == 1.0


def test_to_field_parses_the_ipopt_yaml_and_names_the_parameter_when_bad():
    ipopt = BY_NAME["solver.ipopt"]
    assert P.to_field(ipopt, "{max_iter: 50, mu_strategy: monotone}") == {
        "max_iter": 50, "mu_strategy": "monotone"}
    assert P.to_field(ipopt, "") == {} and P.to_field(ipopt, "  ") == {}
    text = P.to_ros_value(ipopt, {"max_iter": 50, "tol": 1e-7})
    assert P.to_field(ipopt, text) == {"max_iter": 50, "tol": 1e-7}
    assert P.to_ros_value(ipopt, {}) == ""
    bad_values = (("[1, 2]", "must be a YAML mapping"), ("{max_iter: [", "not a YAML mapping"),
                  ("7", "must be a YAML mapping"), (5, "must be a YAML mapping in a string"))
    for bad, needle in bad_values:
        with pytest.raises(ValueError, match=r"^solver\.ipopt: " + needle):
            P.to_field(ipopt, bad)


def test_build_configs_of_the_defaults_gives_the_defaults():
    node, planner, vehicle, bounds = P.build_configs(DEFAULTS, SPECS)
    assert node == P.NodeConfig()
    assert planner == PlannerConfig()
    assert bounds is None  # every bounds.* at its default: no box given (workspace.mode auto)
    # v_min is declared as -v_max: the same vehicle, with the limit spelt out.
    assert vehicle == replace(VehicleParams(), v_min=-3.0)
    assert vehicle.speed_min == VehicleParams().speed_min and vehicle.a_lat is None


def test_build_configs_round_trips_parameter_values():
    planner = PlannerConfig().updated(
        nodes=14, margin=0.3, check_points=None, slots=4, polygon_slots=2, horizon=6.0,
        **{"tracker.timeout": 2.0, "solver.max_iter": 90, "solver.ipopt": {"max_iter": 70}},
    )
    vehicle = VehicleParams(v_max=2.0, a_lat=1.5)
    workspace = Workspace(-10.0, 30.0, -5.0, 5.0)
    given = P.parameter_values(planner, vehicle, workspace)
    assert given["nodes"] == 14 and given["check_points"] == -1
    assert given["vehicle.v_min"] == -2.0 and given["vehicle.a_lat"] == 1.5
    assert given["solver.ipopt"] == "{max_iter: 70}" and given["tracker.timeout"] == 2.0
    assert not set(given) & {s.name for s in SPECS if s.group == "node"}
    node, planner2, vehicle2, workspace2 = P.build_configs(values(**given), SPECS)
    assert planner2 == planner
    assert planner2.problem.check_points is None
    assert planner2.problem.solver.ipopt == {"max_iter": 70}
    assert vehicle2 == replace(vehicle, v_min=-2.0)
    assert workspace2 == workspace and node == P.NodeConfig()
    # Every value of the defaults is given back as it was declared.
    same = P.parameter_values(PlannerConfig(), VehicleParams(), Workspace())
    assert same == {k: DEFAULTS[k] for k in same}


@pytest.mark.parametrize(
    "changes, needle",
    [
        ({"nodes": 1}, r"^nodes: must be an integer in \[2, 100\], got 1"),
        ({"tracker.timeout": 0.0}, r"^tracker\.timeout: must be in \[0\.05, 60\]"),
        ({"solver.max_iter": 0}, r"^solver\.max_iter: must be an integer in"),
        ({"solver.ipopt": "{max_iter: [}"}, r"^solver\.ipopt: not a YAML mapping"),
        ({"solver.ipopt": "{no_such_option: 1}"}, r"^solver\.ipopt: IPOPT refused"),
        ({"vehicle.v_min": 1.0}, r"^vehicle\.v_min: must be in \[-100, 0\]"),
        ({"bounds.x_min": 60.0}, r"^bounds: x_min < x_max and y_min < y_max are required"),
        ({"max_markers": 2000}, r"^max_markers: must not exceed max_array_markers \(1000\)"),
        ({"objective": "fastest"}, r"^objective: must be one of"),
    ],
)
def test_build_configs_names_a_bad_value(changes, needle):
    with pytest.raises(ValueError, match=needle):
        P.build_configs(values(**changes), SPECS)


FIXED = {"workspace.mode": "fixed"}


def test_build_configs_refuses_a_route_grid_beyond_its_bound():
    with pytest.raises(ValueError) as err:
        P.build_configs(values(route_resolution=0.1, **FIXED), SPECS)
    text = str(err.value)
    assert text.startswith("route_resolution: 0.1 m gives 1,002,001 route cells")
    assert "100 x 100 m workspace" in text and "250,000" in text
    assert "use route_resolution >= " in text
    P.build_configs(values(route_resolution=0.25, **FIXED), SPECS)  # 401 x 401 cells: within
    # Without a fixed box the window is sized to the bound: a fine grid is accepted.
    P.build_configs(values(route_resolution=0.1), SPECS)


def test_the_suggested_route_resolution_is_accepted():
    with pytest.raises(ValueError) as err:
        P.build_configs(values(route_resolution=0.1, **FIXED), SPECS)
    suggested = float(str(err.value).split("use route_resolution >= ")[1].split()[0])
    # The grid has ceil(100 / r) + 1 points per axis: 0.2 gives 501^2 = 251,001 cells, too many.
    assert suggested == 0.21
    P.build_configs(values(route_resolution=suggested, **FIXED), SPECS)
    with pytest.raises(ValueError, match="^route_resolution: "):
        P.build_configs(values(route_resolution=round(suggested - 0.01, 2), **FIXED), SPECS)


def test_build_configs_refuses_an_nlp_beyond_its_bound():
    changes = {"nodes": 100, "slots": 64, "check_points": 20}
    config = PlannerConfig().updated(**changes)
    variables, constraints = nlp_size(config.problem)
    assert constraints > MAX_NLP_CONSTRAINTS
    with pytest.raises(ValueError) as err:
        P.build_configs(values(**changes), SPECS)
    text = str(err.value)
    assert text.startswith("nodes, slots, check_points: N = 100, 64 circle and 0 polygon slots "
                           "and 20 check points")
    assert f"{variables} variables and {constraints} constraints" in text
    assert "lower one of them" in text


def test_the_shipped_parameter_file_is_the_generated_one():
    shipped = (ROOT / "config" / "planner.yaml").read_text(encoding="utf-8")
    generated = P.parameter_file()
    assert shipped == generated
    loaded = yaml.safe_load(generated)["/**"]["ros__parameters"]
    assert list(loaded)[0] == "planning_frame"
    assert loaded == DEFAULTS
    assert all(type(loaded[k]) is type(v) for k, v in DEFAULTS.items())
    _, planner, _, _ = P.build_configs(loaded, SPECS)
    assert planner == PlannerConfig()
