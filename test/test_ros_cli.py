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
The node executables on bad start-up input: one line naming the problem, exit code 2.

Each case starts the executable in its own process (localhost discovery and this run's domain
come from conftest.py through the environment).
"""

import os
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run(module, *ros_args, timeout=60):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [sys.executable, "-m", module, "--ros-args", *ros_args],
        capture_output=True, text=True, timeout=timeout, env=env,
    )


def params_file(tmp_path, body):
    path = tmp_path / "params.yaml"
    path.write_text("/**:\n  ros__parameters:\n" + body)
    return str(path)


@pytest.mark.parametrize(
    "body, needle",
    [
        ("    nodes: 1\n", "nodes"),
        ("    margin: wide\n", "margin"),
        ("    vehicle.radius: -1.0\n", "vehicle.radius"),
        ("    objective: fastest\n", "objective"),
        ("    nodes: [1, 2\n", "params file"),
    ],
)
def test_planner_node_rejects_bad_parameter_files(tmp_path, body, needle):
    proc = run("ugv_ps_planner.ros.planner_node", "--params-file", params_file(tmp_path, body))
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def test_planner_node_rejects_a_missing_parameter_file():
    proc = run("ugv_ps_planner.ros.planner_node", "--params-file", "/nonexistent/params.yaml")
    assert proc.returncode == 2
    assert "params.yaml" in proc.stderr and "Traceback" not in proc.stderr


def test_sim_node_rejects_a_bad_scenario_naming_the_field(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(
        "start: {x: 0, y: 0, yaw: 0}\ngoal: {x: 10, y: 0, yaw: 0}\n"
        "planner: {tracker: {timeout: abc}}\n"
    )
    proc = run("ugv_ps_planner.ros.sim_node", "-p", f"scenario:={path}")
    assert proc.returncode == 2
    assert "tracker.timeout: must be a number" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_installed_parameter_file_lists_every_parameter_with_its_default():
    from ugv_ps_planner.ros.parameters import parameter_file, parameter_specs
    import yaml

    shipped = (ROOT / "config" / "planner.yaml").read_text()
    values = yaml.safe_load(shipped)["/**"]["ros__parameters"]
    specs = parameter_specs()
    assert set(values) == {s.name for s in specs}
    for spec in specs:
        assert values[spec.name] == spec.default, spec.name
    assert shipped == parameter_file(), "run planner_node --write-params config/planner.yaml"


def test_write_params_needs_a_file_name():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run(
        [sys.executable, "-m", "ugv_ps_planner.ros.planner_node", "--write-params"],
        capture_output=True, text=True, timeout=60, env=env)
    assert proc.returncode == 2 and "usage" in proc.stderr


@pytest.mark.parametrize("value", ["233", "1000", "-1", "five"])
def test_a_domain_id_dds_cannot_use_is_refused_naming_it_before_dds_ends_the_process(value):
    # Fast DDS exits the process with code 1 (and a line a user may never see) at the first
    # node on a domain above 232: the cause of an aborted test suite with no traceback.
    env = dict(os.environ, PYTHONPATH=str(ROOT), ROS_DOMAIN_ID=value)
    for module in ("ugv_ps_planner.ros.planner_node", "ugv_ps_planner.ros.sim_node"):
        proc = subprocess.run([sys.executable, "-m", module], capture_output=True, text=True,
                              timeout=60, env=env)
        assert proc.returncode == 2, (module, proc.returncode, proc.stderr)
        assert "ROS_DOMAIN_ID" in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def test_domain_problem_accepts_what_dds_accepts():
    from ugv_ps_planner.ros.runtime import domain_problem, MAX_DOMAIN_ID
    for good in (None, "", "0", "61", str(MAX_DOMAIN_ID), " 7 "):
        assert domain_problem(good) == "", good
    assert "got 233" in domain_problem(str(MAX_DOMAIN_ID + 1))
    for bad in ("\u00b2", "\u0663", "1e2", "0x10", "+5"):  # not plain ASCII digits
        assert "ROS_DOMAIN_ID" in domain_problem(bad), bad


def test_the_test_harness_never_hands_out_a_domain_dds_refuses():
    from ros_helpers import next_domain, POOL
    from ugv_ps_planner.ros.runtime import MAX_DOMAIN_ID
    domains = [next_domain() for _ in range(3 * len(POOL))]
    assert all(0 <= d <= MAX_DOMAIN_ID for d in domains)
    assert str(os.environ["ROS_DOMAIN_ID"]) not in map(str, domains)
    # Consecutive contexts never share a domain.
    assert all(a != b for a, b in zip(domains, domains[1:]))
