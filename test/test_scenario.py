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

"""Scenario files: every shipped file loads and solves; every kind of bad file is rejected."""

import json
from pathlib import Path
import subprocess
import sys

import pytest
from ugv_ps_planner.sim.scenario import (
    DEFAULT_SCENARIO,
    load_scenario,
    parse_scenario,
    ScenarioError,
)
import yaml

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "scenarios").glob("thesis_*.yaml"))


def base() -> dict:
    return yaml.safe_load(DEFAULT_SCENARIO)


def test_shipped_thesis_scenarios_exist_and_load():
    names = {p.stem for p in SCENARIOS}
    for expected in (
        "thesis_free_45_45",
        "thesis_free_60_30",
        "thesis_large_mid_45_45",
        "thesis_large_near_start",
        "thesis_large_near_goal",
        "thesis_small_obstacles",
        "thesis_multiple_obstacles",
        "thesis_moving_case1",
        "thesis_moving_case2",
        "thesis_moving_case3",
    ):
        assert expected in names
    for path in SCENARIOS:
        scenario = load_scenario(str(path))
        assert scenario.name == path.stem


def test_default_scenario_matches_the_documented_example():
    scenario = load_scenario(None)
    assert scenario.name == "seed-large-obstacle"
    assert scenario.vehicle.radius == 0.42
    assert [o.radius for o in scenario.obstacles] == [3.0, 0.5]
    assert scenario.obstacles[1].vx == -1.06


def mutate(path, value):
    """Return the default scenario with ``path`` (a tuple of keys/indices) set to ``value``."""
    data = base()
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


BAD = [
    (("colour",), "blue", r"colour: unknown key"),
    (("vehicle", "wheelbase"), 1.0, r"vehicle\.wheelbase: unknown key"),
    (("obstacles", 0, "height"), 2.0, r"obstacles\[0\]\.height: unknown key"),
    (("start",), KeyError, r"start: missing required key"),
    (("goal", "yaw"), KeyError, r"goal\.yaw: missing required key"),
    (("obstacles", 1, "radius"), KeyError, r"obstacles\[1\]\.radius: missing required key"),
    (("start", "x"), float("nan"), r"start\.x: must be finite"),
    (("goal", "y"), float("inf"), r"goal\.y: must be finite"),
    (("obstacles", 1, "vx"), float("-inf"), r"obstacles\[1\]\.vx: must be finite"),
    (("vehicle", "v_max"), float("nan"), r"vehicle\.v_max: must be finite"),
    (("start", "yaw"), "north", r"start\.yaw: must be a number"),
    (("start", "v"), True, r"start\.v: must be a number"),
    (("obstacles", 0, "radius"), 0.0, r"obstacles\[0\]\.radius: must be > 0"),
    (("obstacles", 0, "radius"), -1.0, r"obstacles\[0\]\.radius: must be > 0"),
    (("vehicle", "radius"), -0.42, r"vehicle\.radius: must be > 0"),
    (("bounds", "x"), [50, -50], r"bounds\.x: inverted"),
    (("bounds", "y"), [3, 3], r"bounds\.y: inverted"),
    (("bounds", "x"), [0], r"bounds\.x: must be a pair"),
    (("start", "x"), 60.0, r"start: .* outside the bounds"),
    (("goal", "x"), -51.0, r"goal: .* outside the bounds"),
    (("objective",), "fastest", r"objective: must be one of"),
    (("obstacles",), {"x": 1}, r"obstacles: must be a list"),
    (("ocp",), {"nodes": 1}, r"ocp: nodes: must be an integer"),
    (("ocp",), {"speed": 1}, r"ocp\.speed: unknown key"),
]


@pytest.mark.parametrize("path,value,pattern", BAD)
def test_bad_scenarios_name_the_field(path, value, pattern):
    with pytest.raises(ScenarioError, match=pattern):
        parse_scenario(mutate(path, value), "bad.yaml")


def test_start_inside_an_obstacle_is_rejected():
    data = base()
    data["start"].update({"x": 19.8, "y": 19.8})  # under the mover at t = 0
    with pytest.raises(ScenarioError, match=r"start: inside obstacle obstacles\[1\]"):
        parse_scenario(data, "bad.yaml")


def test_goal_inside_a_static_obstacle_is_rejected():
    data = base()
    data["goal"].update({"x": 16.0, "y": 15.0})
    with pytest.raises(ScenarioError, match=r"goal: inside static obstacle obstacles\[0\]"):
        parse_scenario(data, "bad.yaml")


def test_not_a_mapping_and_bad_yaml(tmp_path):
    with pytest.raises(ScenarioError, match="must be a mapping"):
        parse_scenario([1, 2, 3], "list.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: [unclosed\n")
    with pytest.raises(ScenarioError, match=r"broken\.yaml: line \d+, column \d+: invalid YAML"):
        load_scenario(str(broken))
    with pytest.raises(ScenarioError, match="cannot read file"):
        load_scenario(str(tmp_path / "missing.yaml"))


def run_cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "ugv_ps_planner.cli.solve", *args],
        capture_output=True,
        text=True,
        cwd=cwd or ROOT,
        timeout=300,
    )


def test_cli_bad_file_exits_2_without_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(mutate(("obstacles", 0, "radius"), -2.0)))
    proc = run_cli(str(bad))
    assert proc.returncode == 2
    assert "obstacles[0].radius: must be > 0" in proc.stderr
    assert "Traceback" not in proc.stderr
    proc = run_cli(str(tmp_path / "nope.yaml"))
    assert (
        proc.returncode == 2
        and "cannot read file" in proc.stderr
        and "Traceback" not in proc.stderr
    )


def test_cli_writes_json_with_every_key_and_a_plot(tmp_path):
    out_json = tmp_path / "r.json"
    out_png = tmp_path / "r.png"
    proc = run_cli(
        str(ROOT / "scenarios" / "thesis_large_mid_45_45.yaml"),
        "--nodes",
        "12",
        "--json",
        str(out_json),
        "--plot",
        str(out_png),
    )
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out_json.read_text())
    for key in (
        "success",
        "status",
        "tf",
        "cost",
        "solve_ms",
        "iterations",
        "nodes",
        "min_clearance",
        "integration_error",
        "trajectory",
    ):
        assert key in doc
    assert doc["success"] is True and doc["nodes"] == 12
    assert doc["min_clearance"] >= 0.0
    for key in ("t", "x", "y", "yaw", "v", "omega", "u1", "u2"):
        assert len(doc["trajectory"][key]) == len(doc["trajectory"]["t"]) > 50
    assert out_png.stat().st_size > 20000
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_obstacle_free_reports_null_clearance(tmp_path):
    out_json = tmp_path / "free.json"
    proc = run_cli(
        str(ROOT / "scenarios" / "thesis_free_45_45.yaml"), "--json", str(out_json), "--quiet"
    )
    assert proc.returncode == 0 and proc.stdout == ""
    doc = json.loads(out_json.read_text())
    assert doc["min_clearance"] is None
    assert doc["tf"] == pytest.approx(14.742, rel=5e-3)


def test_cli_warm_timing_starts_from_the_shifted_start_and_reaches_the_goal(tmp_path):
    out_json = tmp_path / "warm.json"
    scenario_path = ROOT / "scenarios" / "thesis_moving_case1.yaml"
    proc = run_cli(str(scenario_path), "--nodes", "20", "--repeat", "3", "--warm-shift", "0.3",
                   "--json", str(out_json))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out_json.read_text())
    assert len(doc["cold_ms_all"]) == len(doc["warm_ms_all"]) == 3
    assert doc["cold_ms"] > 0 and doc["warm_ms"] > 0
    assert doc["warm_success"] is True and 1 <= doc["warm_iterations"] < doc["iterations"]
    warm, cold = doc["warm_trajectory"], doc["trajectory"]
    # It starts where the cold solution is 0.3 s in, and ends where the cold one ends.
    k = min(range(len(cold["t"])), key=lambda i: abs(cold["t"][i] - 0.3))
    assert abs(warm["x"][0] - cold["x"][k]) < 0.05 and abs(warm["y"][0] - cold["y"][k]) < 0.05
    assert abs(warm["x"][-1] - cold["x"][-1]) < 0.05 and abs(warm["y"][-1] - cold["y"][-1]) < 0.05
    assert abs(doc["warm_tf"] - (doc["tf"] - 0.3)) < 0.3
    for bad in (["--repeat", "0"], ["--warm-shift", "-1"], ["--warm-shift", "1e9"]):
        proc = run_cli(str(scenario_path), *bad)
        assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
        assert bad[0] in proc.stderr
