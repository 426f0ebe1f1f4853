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
The ROS-free closed loop: a planner drives the simulated world of a scenario.

:func:`simulate` runs one scenario: each control period the planner gets a noisy odometry
estimate (:mod:`~ugv_ps_planner.sim.world`) and the observations since the last one, and
returns a command for the simulated base. Collisions are checked on the true surface distance
at every physics step (default 10 ms). A run ends when the planner reports the final goal
reached (unless ``sim.stop_at_goal`` is false), or at the time limit. :class:`RunRecorder`
accumulates a run (the ROS sim node uses it too) and :class:`SimResult` holds it.

Metrics (JSON keys): ``reached``, ``collided``, ``collisions`` (contact events; of them
``collisions_moving`` began while the vehicle moved faster than ``MOVING_SPEED``, and
``collisions_stopped`` while it stood: something ran into it),
``min_clearance`` (m, surface to surface, whole run), ``time_to_goal`` (s, null if not reached),
``path_length`` (m), ``replans``, ``solve_ms`` {``median``, ``p95``, ``max``},
``solver_failures``, ``fallbacks``, ``trajectory`` (``t, x, y, yaw, v, omega, v_cmd, omega_cmd,
clearance``), plus ``scenario``, ``planner``, ``brakes``, ``replan_reasons``, ``sim_time`` and
``obstacles`` (their true tracks).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import json
import math
import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple

import numpy as np
from numpy.typing import NDArray

from .bag import RunBag
from .crowd import Crowd
from .perceive import ScanPerception
from .scenario import Scenario
from .world import DiffDriveBase, observe, odometry, World
from .. import registry
from ..core.datatypes import FloatArray, ObstacleObservation
from ..models.vehicle import OMEGA, V, YAW
from ..planning.plans import MOVING_SPEED
from ..planning.protocol import LocalPlanner


@dataclass
class SimResult:
    """Everything a run produced: metrics for JSON and arrays for plots."""

    metrics: Dict[str, Any]
    times: FloatArray
    states: FloatArray
    commands: FloatArray
    clearance: FloatArray
    obstacle_centres: FloatArray
    obstacle_present: NDArray[np.bool_]
    plans: List[Tuple[float, FloatArray]] = field(default_factory=list)
    goals: List[Tuple[float, Tuple[float, float, float]]] = field(default_factory=list)
    solve_times: List[float] = field(default_factory=list)
    #: Under scan perception: the world model's static memory at the end (what the planner saw).
    perceived: Optional[FloatArray] = None

    def save(self, path: str) -> None:
        """
        Write the run to an ``.npz`` file (metrics as JSON inside).

        Atomically: written beside the target and renamed, so a reader never sees half a file.
        """
        partial = f"{path}.partial.npz"
        np.savez_compressed(
            partial,
            metrics=json.dumps(self.metrics),
            times=self.times,
            states=self.states,
            commands=self.commands,
            clearance=self.clearance,
            obstacle_centres=self.obstacle_centres,
            obstacle_present=self.obstacle_present,
            goals=json.dumps(self.goals),
            solve_times=np.asarray(self.solve_times, dtype=float),
        )
        os.replace(partial, path)

    @classmethod
    def load(cls, path: str) -> "SimResult":
        """Read a run written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as data:
            return cls(
                metrics=json.loads(str(data["metrics"])),
                times=data["times"],
                states=data["states"],
                commands=data["commands"],
                clearance=data["clearance"],
                obstacle_centres=data["obstacle_centres"],
                obstacle_present=data["obstacle_present"],
                goals=[(t, tuple(g)) for t, g in json.loads(str(data["goals"]))],
                solve_times=data["solve_times"].tolist(),
            )


def _sets(block: Mapping[str, Any], group: str, name: str) -> bool:
    """Whether a scenario's planner block sets ``group.name``."""
    nested = block.get(group)
    return isinstance(nested, Mapping) and name in nested


def make_planner(kind: str, scenario: Scenario, **overrides: Any) -> LocalPlanner:
    """
    Build the named planner (see :mod:`~ugv_ps_planner.registry`) calibrated for a scenario.

    The planner knows the scenario's sensor noise and command latency, as a calibrated robot
    would, unless the scenario's planner block sets them.
    """
    config = scenario.planner_config(**overrides)
    # The planner knows its sensors' noise and the base's latency, as a calibrated robot would.
    if scenario.latency > 0 and "command_latency" not in scenario.planner:
        config.command_latency = scenario.latency
    if scenario.noise.obstacle_pos > 0 and not _sets(scenario.planner, "tracker",
                                                     "position_noise"):
        config.tracker = replace(
            config.tracker, position_noise=max(scenario.noise.obstacle_pos, 1e-3)
        )
    return registry.make_planner(kind, scenario.vehicle, scenario.box, config)


def simulate(
    scenario: Scenario,
    planner: Optional[LocalPlanner] = None,
    planner_kind: str = "ps",
    record_plans: bool = False,
    on_control: Optional[Callable[[float, LocalPlanner], None]] = None,
    bag: Optional[RunBag] = None,
    crowd: Optional[Crowd] = None,
) -> SimResult:
    """
    Run one closed-loop simulation of ``scenario`` and return its metrics and traces.

    ``on_control(t, planner)`` is called before every control step (e.g. to reconfigure the
    planner mid-run in a test); ``bag`` records the run (:class:`~.bag.RunBag`); ``crowd``
    adds reactive agents (:mod:`.crowd`) that avoid each other and the vehicle.
    """
    planner = planner or make_planner(planner_kind, scenario)
    rng = np.random.default_rng(scenario.seed)
    base = DiffDriveBase(scenario.start, scenario.vehicle, scenario.latency)
    world = World(scenario.obstacles, scenario.map_grid, crowd)
    spec = scenario.sim
    dt = spec.dt
    ctrl_period = 1.0 / spec.control_rate
    sense_period = 1.0 / spec.sensing_rate
    goal_queue = list(scenario.goal_changes)
    config = getattr(planner, "config", None)
    recorder = RunRecorder(
        scenario,
        world,
        float(getattr(config, "goal_tolerance", 0.3)),
        float(getattr(config, "yaw_tolerance", math.inf)),
    )
    planner.set_goal(scenario.goal, 0.0)
    if scenario.route is not None and hasattr(planner, "set_route"):
        planner.set_route(scenario.route)
    if bag is not None:
        bag.goal(0.0, scenario.goal)
        if scenario.map_grid is not None:
            bag.latch_map(0.0, scenario.map_grid)
    steps = int(math.ceil(scenario.time_limit / dt))
    ctrl_every = max(int(round(ctrl_period / dt)), 1)
    sense_every = max(int(round(sense_period / dt)), 1)
    pending_obs: List[ObstacleObservation] = []
    perceiver = ScanPerception.for_scenario(scenario, config)
    if perceiver is not None and hasattr(planner, "set_map_extent"):
        planner.set_map_extent(perceiver.model.map_extent)
    plans: List[Tuple[float, FloatArray]] = []
    last_plan_record = -math.inf
    for k in range(steps + 1):
        t = k * dt
        while goal_queue and t >= goal_queue[0][0] - 1e-9:
            _, new_goal = goal_queue.pop(0)
            planner.set_goal(new_goal, t)
            recorder.goal_changed(t, new_goal)
            if bag is not None:
                bag.goal(t, new_goal)
        if k % sense_every == 0:
            if perceiver is not None:
                scanning = scenario.perception == "scan"
                sensed = perceiver.sense(world, base.x, t, rng, scanning)
                if scanning and hasattr(planner, "set_sensed_space"):
                    planner.set_sensed_space(perceiver.model.fans)
            else:
                sensed = observe(
                    world, base.x, t, scenario.sensing_range, scenario.noise.obstacle_pos, rng
                )
            pending_obs.extend(sensed)
            if bag is not None:
                scan = perceiver.last_scan if perceiver is not None and scanning else None
                bag.sensed(t, sensed, scan)
        recorder.physics(t, base.x)
        if k % ctrl_every == 0:
            if on_control is not None:
                on_control(t, planner)
            estimate = odometry(base.x, t, scenario.noise, rng)
            planner.update(estimate, pending_obs, t)
            pending_obs = []
            cmd = planner.command(estimate, t)
            base.send(cmd[0], cmd[1], t)
            recorder.control(t, base.x, cmd)
            if bag is not None:
                bag.control(t, estimate.vector(), base.x, cmd, planner)
            if record_plans and t - last_plan_record >= 0.2 - 1e-9:
                samples = planner.plan_samples(t, 40)
                if samples is not None:
                    plans.append((t, samples[:, :3].copy()))
                last_plan_record = t
            finished = recorder.finished(t, base.x, planner.goal_reached and not goal_queue)
            if finished and spec.stop_at_goal:
                break
        if k == steps:
            break
        base.step(t, dt)
        world.advance(dt, base.x)
    result = recorder.result(planner.name, planner.stats, recorder.goal_tolerance)
    result.plans = plans
    if perceiver is not None:
        static = perceiver.model.static_points()
        result.perceived = None if static is None else np.asarray(static.points, dtype=float)
    return result


class RunRecorder:
    """
    Accumulates a run and computes its metrics (shared by :func:`simulate` and the ROS sim node).

    Call :meth:`physics` every physics step (collision check on the true state), :meth:`control`
    every control step (trace), :meth:`goal_changed` when the goal moves, :meth:`finished` to
    learn whether the run is over, and :meth:`result` at the end.
    """

    def __init__(
        self,
        scenario: Scenario,
        world: World,
        goal_tolerance: float = 0.3,
        yaw_tolerance: float = math.inf,
    ) -> None:
        self.scenario = scenario
        self.world = world
        self.goal_tolerance = goal_tolerance
        self.yaw_tolerance = yaw_tolerance
        self.entered_at: Optional[float] = None
        self.goals: List[Tuple[float, Tuple[float, float, float]]] = [
            (0.0, (scenario.goal.x, scenario.goal.y, scenario.goal.yaw))
        ]
        self.rows: List[FloatArray] = []
        self.cmds: List[Tuple[float, float]] = []
        self.clear_rows: List[float] = []
        self.centres: List[FloatArray] = []
        self.present: List[List[bool]] = []
        self.min_clear = math.inf
        self.contacts = 0
        self.contacts_moving = 0
        self.in_contact = False
        self.path_length = 0.0
        self.reached_at: Optional[float] = None
        self.t = 0.0
        self._clearance = math.inf
        self._last_xy: Optional[FloatArray] = None

    def goal_changed(self, t: float, goal: Any) -> None:
        """Record a goal change."""
        self.goals.append((t, (goal.x, goal.y, goal.yaw)))

    def physics(self, t: float, x: FloatArray) -> float:
        """Check contact at the true state and accumulate path length; return the clearance."""
        self.t = t
        if self._last_xy is not None:
            self.path_length += float(np.hypot(*(x[:2] - self._last_xy)))
        self._last_xy = np.array(x[:2], dtype=float)
        clearance = self.world.clearance(x, t, self.scenario.vehicle.radius)
        self.min_clear = min(self.min_clear, clearance)
        touching = clearance < 0.0
        if touching and not self.in_contact:
            self.contacts += 1
            if abs(float(x[V])) > MOVING_SPEED or abs(float(x[OMEGA])) > MOVING_SPEED:
                self.contacts_moving += 1
        self.in_contact = touching
        self._clearance = clearance
        return clearance

    def control(self, t: float, x: FloatArray, cmd: Tuple[float, float]) -> None:
        """Append one trace row; note when the true state entered the goal tolerances."""
        gx, gy, gyaw = self.goals[-1][1]
        inside = math.hypot(x[0] - gx, x[1] - gy) <= self.goal_tolerance and abs(
            math.remainder(float(x[YAW]) - gyaw, 2.0 * math.pi)
        ) <= self.yaw_tolerance
        if not inside:
            self.entered_at = None
        elif self.entered_at is None:
            self.entered_at = t
        self.rows.append(np.r_[t, x])
        self.cmds.append((float(cmd[0]), float(cmd[1])))
        self.clear_rows.append(self._clearance)
        self.centres.append(self.world.centres(t))
        self.present.append([o.exists(t) for o in self.world.obstacles])

    def finished(self, t: float, x: FloatArray, reached: bool) -> bool:
        """Return True once the final goal is reached and the vehicle stopped (or 3 s after)."""
        if not reached:
            self.reached_at = None
            return False
        if self.reached_at is None:
            self.reached_at = t
        return abs(float(x[V])) < 0.02 or t - self.reached_at > 3.0

    def result(self, planner_name: str, stats: Any, goal_tolerance: float) -> SimResult:
        """Return the metrics and traces of the run."""
        scenario, world = self.scenario, self.world
        states = np.array(self.rows) if self.rows else np.zeros((0, 6))
        final = states[-1, 1:] if len(states) else scenario.start
        final_goal = self.goals[-1][1]
        true_error = math.hypot(final[0] - final_goal[0], final[1] - final_goal[1])
        reached = (
            self.reached_at is not None
            and true_error <= 2.0 * goal_tolerance + 3.0 * scenario.noise.odom_pos
        )
        centres = self.centres
        metrics = {
            "scenario": scenario.name,
            "planner": planner_name,
            "reached": bool(reached),
            "collided": self.contacts > 0,
            "collisions": int(self.contacts),
            "collisions_moving": int(self.contacts_moving),
            "collisions_stopped": int(self.contacts - self.contacts_moving),
            "min_clearance": float(self.min_clear) if math.isfinite(self.min_clear) else None,
            # Entering the tolerances for good, as the benchmark's oracle is timed; "reached"
            # itself needs the planner to report arrival at rest (``time_at_rest``).
            "time_to_goal": (
                float(self.entered_at if self.entered_at is not None else self.reached_at)
                if reached
                else None
            ),
            "time_at_rest": float(self.reached_at) if reached else None,
            "path_length": self.path_length,
            **stats.metrics(),
            "sim_time": float(self.t),
            "final_position_error": true_error,
            "trajectory": _trajectory_dict(
                states, np.array(self.cmds).reshape(-1, 2), np.array(self.clear_rows)
            ),
            "obstacles": [
                {
                    "name": world.names[i],
                    "radius": o.radius,
                    "track": [
                        [round(float(c[i][0]), 4), round(float(c[i][1]), 4)]
                        for c in centres[:: max(1, len(centres) // 200)]
                    ],
                }
                for i, o in enumerate(world.obstacles)
            ],
        }
        n = len(self.rows)
        return SimResult(
            metrics=metrics,
            times=states[:, 0],
            states=states[:, 1:],
            commands=np.array(self.cmds).reshape(-1, 2),
            clearance=np.array(self.clear_rows),
            obstacle_centres=np.array(centres) if world.obstacles else np.zeros((n, 0, 2)),
            obstacle_present=(
                np.array(self.present, dtype=bool)
                if world.obstacles
                else np.zeros((n, 0), dtype=bool)
            ),
            goals=self.goals,
            solve_times=list(stats.solve_times),
        )


def _trajectory_dict(
    states: FloatArray, cmds: FloatArray, clearance: FloatArray, max_rows: int = 1500
) -> Dict[str, List[float]]:
    """Return the executed trajectory as JSON lists (decimated to at most ``max_rows``)."""
    every = max(1, int(math.ceil(len(states) / max_rows)))
    sel = slice(None, None, every)
    names = ("t", "x", "y", "yaw", "v", "omega")
    out = {name: [round(float(v), 5) for v in states[sel, i]] for i, name in enumerate(names)}
    out["v_cmd"] = [round(float(v), 5) for v in cmds[sel, 0]]
    out["omega_cmd"] = [round(float(v), 5) for v in cmds[sel, 1]]
    out["clearance"] = [round(float(v), 5) if math.isfinite(v) else None for v in clearance[sel]]
    return out


# ---------------------------------------------------------------------------- CLI
