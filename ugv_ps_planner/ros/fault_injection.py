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
Fault injection: a catalogue of input and timing faults, each with its expected safe outcome.

Every :class:`Fault` is a closed-loop run of the simulated world (:class:`SimNode`) against a
planner node over DDS, in which the world's messages are tampered with (future or lagging
stamps, duplicate identities, floods, impossible speeds, backwards stamps) or the node is
abused (parameters, clocks, goal floods). :class:`FaultRun` runs one and returns an
:class:`Outcome`: contact with any obstacle the node was told about, minimum clearance, the
command period at the receiver, callback exceptions and drops from the node's diagnostics, and
the fault's own observations; :meth:`Fault.judge` gives the verdict against what it expects.

The catalogue is :mod:`~ugv_ps_planner.ros.faults`. The launch-free tests run each fault with
the node in the same process; ``bench/fault_injection.py`` runs them against ``planner_node``
in a process of its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
import threading
import time
from typing import Any, Dict, List, Optional, Tuple

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from rcl_interfaces.msg import Log
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
import yaml

from . import conversions as conv
from .parameters import parameter_specs, parameter_values
from .sim_node import SimNode, WorldHooks
from ..sim.scenario import parse_scenario, Scenario

#: Name of the planner node whose diagnostics and logs are read.
PLANNER_NODE = "ugv_ps_planner"
#: The command-period target under any fault: 1.5 x the nominal 50 ms.
CMD_P99_LIMIT_MS = 75.0


def stamp_shifted(stamp: Time, seconds: float) -> Time:
    """Return a stamp moved by ``seconds`` (clamped at zero)."""
    return conv.seconds_to_stamp(conv.stamp_to_seconds(stamp) + seconds)


def world(obstacles: str = "", goal: Tuple[float, float] = (16.0, 0.0), extra: str = "") -> str:
    """Return the faults' common scenario: 16 m along x in a 40 x 30 m yard, 15 m sensing."""
    return f"""
start: {{x: 0.0, y: 0.0, yaw: 0.0}}
goal: {{x: {goal[0]}, y: {goal[1]}, yaw: 0.0}}
bounds: {{x: [-10, 30], y: [-15, 15]}}
obstacles: [{obstacles}]
sensing_range: 15.0
time_limit: 60.0
sim: {{stop_at_goal: false}}
{extra}
"""


POST_ON_PATH = "{name: post, x: 8.0, y: 0.0, radius: 0.5}"


@dataclass
class Outcome:
    """What one fault run produced (see :meth:`FaultRun.outcome`)."""

    fault: str
    contact: bool
    min_clearance: float
    cmd_p99_ms: float
    cmd_max_ms: float
    commands: int
    exceptions: int
    drops: int
    reached: bool
    final_error: float
    diagnostics: Dict[str, str] = field(default_factory=dict)
    observed: Dict[str, Any] = field(default_factory=dict)
    verdict: bool = False
    notes: str = ""

    def row(self, fault: "Fault") -> List[str]:
        """Return the table row: fault, expected, observed figures, verdict."""
        return [
            fault.name,
            fault.expected,
            "yes" if self.contact else "no",
            f"{self.min_clearance:.2f}" if math.isfinite(self.min_clearance) else "inf",
            f"{self.cmd_p99_ms:.0f}" if math.isfinite(self.cmd_p99_ms) else "-",
            str(self.exceptions),
            str(self.drops),
            self.notes,
            "PASS" if self.verdict else "FAIL",
        ]


class Fault(WorldHooks):
    """
    One fault: what it does to the world's messages or the node, and what must follow.

    Subclasses override the :class:`WorldHooks` methods and :meth:`check`.
    """

    name = "fault"
    what = ""
    expected = "no contact"
    scenario = world(POST_ON_PATH)
    duration = 14.0
    planner_parameters: Dict[str, Any] = {}
    must_reach = True

    def __init__(self) -> None:
        self.run: Optional["FaultRun"] = None
        self.seen: Dict[str, Any] = {}

    def load(self) -> Scenario:
        """Return the scenario of this fault."""
        return parse_scenario(yaml.safe_load(self.scenario), self.name)

    def node_parameters(self, scenario: Scenario) -> Dict[str, Any]:
        """
        Return the planner node's parameters for this fault.

        The scenario's vehicle, bounds and sensing range (the defaults left out), then the
        fault's own.
        """
        config = scenario.planner_config().updated(sensing_range=float(scenario.sensing_range))
        values = parameter_values(config, scenario.vehicle, scenario.box)
        defaults = {s.name: s.default for s in parameter_specs()}
        out = {k: v for k, v in values.items() if defaults.get(k) != v}
        out.update(self.planner_parameters)
        return out

    def check(self, outcome: Outcome) -> Tuple[bool, str]:
        """Fault-specific verdict and notes beyond "no contact, no exception"."""
        return True, ""

    #: Whether the command period is part of the verdict (the floods and abuses).
    timed = False

    def judge(self, outcome: Outcome, timing: bool = True) -> Outcome:
        """
        Set the verdict: no contact, no callback exception, reached if required, check().

        With ``timing`` (the benchmark, node in a process of its own), faults marked ``timed``
        also need the command period p99 within 1.5x nominal (75 ms at 20 Hz); the launch-free
        tests leave timing to the benchmark.
        """
        ok, notes = self.check(outcome)
        base = not outcome.contact and outcome.exceptions == 0
        if timing and self.timed and not outcome.cmd_p99_ms <= CMD_P99_LIMIT_MS:
            ok, notes = False, (notes + "; " if notes else "") + "command period p99 too long"
        if self.must_reach and not outcome.reached:
            ok, notes = False, (notes + "; " if notes else "") + "goal not reached"
        outcome.verdict = bool(base and ok)
        outcome.notes = notes
        return outcome


# ---------------------------------------------------------------------------- obstacle input


# ---------------------------------------------------------------------------- planner and goals


# ---------------------------------------------------------------------------- time and parameters


# ---------------------------------------------------------------------------- running one
class FaultRun:
    """
    One fault against a planner node: the world node, its probes, and the outcome.

    The caller creates the world node with :meth:`make_world` in its context, spins it (and,
    in-process, the planner node), calls :meth:`wait` and then :meth:`outcome`.
    """

    def __init__(self, fault: Fault) -> None:
        self.fault = fault
        fault.run = self
        self.scenario = fault.load()
        self.node: Optional[SimNode] = None
        self.diagnostics: Dict[str, str] = {}
        self.diagnostic_times: List[float] = []
        self.info_lines = 0
        self.max_tracked = 0
        self.started = time.monotonic()
        self._client: Optional[AsyncParameterClient] = None
        self._lock = threading.Lock()

    def make_world(self, context: Any) -> SimNode:
        """Create the world node (with the fault's hooks and the probes) in ``context``."""
        node = SimNode(
            self.scenario,
            hooks=self.fault,
            context=context,
            parameter_overrides=[Parameter("wait_for_subscribers", value=True)],
        )
        node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 10)
        node.create_subscription(Log, "/rosout", self._on_log, 100)
        self._client = AsyncParameterClient(node, PLANNER_NODE)
        self.node = node
        return node

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name.startswith("ugv_ps_planner"):
                with self._lock:
                    self.diagnostics = {kv.key: kv.value for kv in status.values}
                    self.diagnostic_times.append(time.monotonic())
                    tracked = int(self.diagnostics.get("tracked_obstacles", "0"))
                    self.max_tracked = max(self.max_tracked, tracked)

    def _on_log(self, msg: Log) -> None:
        if msg.name == PLANNER_NODE and msg.level == Log.INFO:
            self.info_lines += 1

    def set_parameters(self, values: Dict[str, Any]) -> Any:
        """Ask the planner node to set parameters (atomically); return the future."""
        assert self._client is not None
        return self._client.set_parameters_atomically(
            [Parameter(k, value=v) for k, v in values.items()]
        )

    @staticmethod
    def result_of(future: Any) -> Optional[List[Any]]:
        """Return the SetParametersResult list of a finished parameter request, else None."""
        if future is None or not future.done() or future.result() is None:
            return None
        return [future.result().result]

    def wait(self, duration: Optional[float] = None, patience: float = 1.0) -> None:
        """
        Let the run go for the fault's duration (wall clock), longer if the goal is still ahead.

        A fault that must reach its goal gets up to ``patience`` x the duration more while the
        world has not seen the vehicle reach it: on a slower computer the same run makes
        progress more slowly (more fallbacks, fewer replans), which is not what a fault is
        judged on. Contact and the command period are judged over the whole run, extension
        included.
        """
        self.started = time.monotonic()
        length = self.fault.duration if duration is None else duration
        time.sleep(length)
        deadline = time.monotonic() + patience * length
        while (
            self.fault.must_reach
            and self.node is not None
            and not self.node.done
            and time.monotonic() < deadline
        ):
            time.sleep(0.1)

    def outcome(self, timing: bool = True) -> Outcome:
        """Collect and judge the outcome of the run (``timing``: see :meth:`Fault.judge`)."""
        assert self.node is not None
        node = self.node
        result = node.result("ps", _NoStats())
        m = result.metrics
        # A copy first: the node's control timer appends from its own thread, and iterating
        # the deque while it grows raises (seen once under load). tuple() copies in one step.
        stamps = np.array([t for t in tuple(node.cmd_times) if t > self.started + 1.0])
        gaps = np.diff(stamps) * 1e3 if stamps.size > 2 else np.array([math.nan])
        traj = m["trajectory"]
        t = np.asarray(traj["t"])
        v_cmd = np.abs(np.asarray(traj["v_cmd"]))
        speed = np.abs(np.asarray(traj["v"]))
        observed: Dict[str, Any] = {
            "max_tracked": self.max_tracked,
            "info_lines": self.info_lines,
            "all_commands_zero": bool(node.commands_received > 0 and node.max_abs_command == 0.0),
            "max_speed_flooded": float(speed[(t > 1.5) & (t < 6.0)].max(initial=0.0)),
            "cmd_before_fault": float(v_cmd[(t > 1.8) & (t < 2.0)].max(initial=0.0)),
            "max_cmd_during_fault": float(v_cmd[(t > 2.1) & (t < 4.0)].max(initial=0.0)),
            **closest_approach(traj),
        }
        with self._lock:
            diagnostics = dict(self.diagnostics)
        outcome = Outcome(
            fault=self.fault.name,
            contact=bool(m["collided"]),
            min_clearance=math.inf if m["min_clearance"] is None else float(m["min_clearance"]),
            cmd_p99_ms=float(np.percentile(gaps, 99)),
            cmd_max_ms=float(np.max(gaps)),
            commands=int(node.commands_received),
            exceptions=int(diagnostics.get("callback_exceptions", "0")),
            drops=int(diagnostics.get("dropped_messages", "0")),
            reached=bool(node.done),
            final_error=float(m["final_position_error"]),
            diagnostics=diagnostics,
            observed=observed,
        )
        return self.fault.judge(outcome, timing)


def closest_approach(traj: Dict[str, Any]) -> Dict[str, Any]:
    """
    Return where and how the run came closest to an obstacle (for a failed fault's report).

    Parameters
    ----------
    traj : dict
        The run's ``trajectory`` (the simulator's schema: ``t``, ``x``, ``y``, ``v``,
        ``v_cmd``, ``clearance``).

    Returns
    -------
    dict
        ``closest_t`` (s), ``closest_xy`` (m), ``closest_v`` and ``closest_v_cmd`` (m/s) at
        the sample of least clearance; empty when no sample has a finite clearance.

    """
    clearance = np.asarray(traj.get("clearance", []), dtype=float)
    finite = np.isfinite(clearance)
    if not finite.any():
        return {}
    k = int(np.argmin(np.where(finite, clearance, np.inf)))
    return {
        "closest_t": round(float(traj["t"][k]), 2),
        "closest_xy": [round(float(traj["x"][k]), 3), round(float(traj["y"][k]), 3)],
        "closest_v": round(float(traj["v"][k]), 3),
        "closest_v_cmd": round(float(traj["v_cmd"][k]), 3),
    }


class _NoStats:
    """Stand-in planner statistics for the world's run metrics (the node keeps its own)."""

    def metrics(self) -> Dict[str, Any]:
        return {}

    solve_times: List[float] = []
