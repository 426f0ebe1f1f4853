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
Every fault class of the fault-injection catalogue, launch-free, over DDS on loopback.

Each test runs one :class:`~ugv_ps_planner.fault_injection.Fault`: the simulated world
tampers with its messages (or abuses the node) while planner_node drives the vehicle, and the
outcome must be the fault's expected safe one: no contact, no callback exception, and the
fault's own check (a counted drop, a refused parameter, an evasion, a kept command period...).
``bench/fault_injection.py`` runs the same catalogue against planner_node in its own process.
"""

import time

import pytest
from rclpy.parameter import Parameter
from ros_helpers import RosHarness
from ugv_ps_planner.ros.fault_injection import FaultRun
from ugv_ps_planner.ros.faults import CATALOGUE
from ugv_ps_planner.ros.planner_node import PlannerNode


def run_in_process(fault):
    run = FaultRun(fault)
    overrides = [Parameter(k, value=v) for k, v in fault.node_parameters(run.scenario).items()]
    with RosHarness() as ros:
        planner = ros.add(PlannerNode(context=ros.context, parameter_overrides=overrides))
        ros.add(run.make_world(ros.context))
        ros.start()
        run.wait()
        outcome = run.outcome(timing=False)  # timing: bench/fault_injection.py
        outcome.observed["nonfinite_commands"] = planner.nonfinite_commands
    return outcome


@pytest.mark.parametrize("make", CATALOGUE, ids=[make().name for make in CATALOGUE])
def test_fault_has_its_safe_outcome(make):
    fault = make()
    outcome = run_in_process(fault)
    assert outcome.observed["nonfinite_commands"] == 0
    assert not outcome.contact, (fault.name, outcome.min_clearance, outcome.notes,
                                 outcome.observed, outcome.diagnostics)
    assert outcome.exceptions == 0, outcome.diagnostics
    assert outcome.verdict, (fault.name, outcome.notes, outcome.diagnostics, outcome.observed)


class _World:
    """Stand-in world node: reports the goal reached after ``after`` seconds."""

    def __init__(self, after):
        self._at = time.monotonic() + after

    @property
    def done(self):
        return time.monotonic() >= self._at


@pytest.mark.parametrize("reached_after, must_reach, patience, low, high", [
    (0.6, True, 10.0, 0.55, 2.0),    # reached during the extension: it stops waiting then
    (100.0, True, 2.0, 0.85, 2.5),   # never reached: duration + patience x duration, no more
    (100.0, False, 10.0, 0.25, 0.8),  # a fault that need not reach: the duration only
])
def test_a_run_waits_past_its_duration_only_while_its_goal_is_ahead(
    reached_after, must_reach, patience, low, high
):
    fault = CATALOGUE[0]()
    fault.must_reach = must_reach
    run = FaultRun(fault)
    run.node = _World(reached_after)
    start = time.monotonic()
    run.wait(duration=0.3, patience=patience)
    assert low <= time.monotonic() - start <= high
