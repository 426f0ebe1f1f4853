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
Scenario files (YAML): loading and validation with errors that name the field.

Version 1 (open-loop solve)::

    name: seed-large-obstacle
    vehicle: {radius: 0.42, offset_d: 0.0, v_max: 3.0, omega_max: 10.0, accel_max: 5.0, alpha_max:
    5.0}
    bounds: {x: [-50, 50], y: [-50, 50]}
    start: {x: 0.0, y: 0.0, yaw: 0.7853981634, v: 0.0, omega: 0.0}
    goal: {x: 30.0, y: 30.0, yaw: 0.7853981634}
    objective: time_effort          # time | time_effort | time_effort_clearance
    obstacles:
      - {x: 15.0, y: 15.0, radius: 3.0}                         # static
      - {x: 20.0, y: 20.0, radius: 0.5, vx: -1.06, vy: -1.06}   # constant velocity

Required: ``start`` and ``goal`` (``x``, ``y``, ``yaw``; ``v`` and ``omega`` default to 0). The
other sections are optional with the seed defaults. ``vehicle`` also accepts ``v_min`` and
``a_lat``; obstacles accept ``name``. An optional ``ocp:`` block overrides
:class:`~ugv_ps_planner.ugv_problem.UGVProblemConfig` fields (``nodes``, ``check_points``,
``margin``, ...), and an optional ``description`` is free text.

Version 2 (closed-loop simulation) adds, all optional::

    sensing_range: 20.0          # m; obstacles farther than this are not observed (default: inf)
    time_limit: 60.0             # s of simulated time (default 60)
    seed: 0                      # noise seed
    latency: 0.05                # command latency, s
    noise: {odom_pos: 0.02, odom_yaw: 0.01, obstacle_pos: 0.05}   # standard deviations
    planner: {nodes: 20, replan_period: 0.2, horizon: 8.0, slots: 8, check_points: 3,
              tracker: {position_noise: 0.05}}                    # PlannerConfig overrides
    sim: {dt: 0.01, control_rate: 20.0, sensing_rate: 10.0}
    goal_changes: [{t: 6.0, x: 10.0, y: 25.0, yaw: 1.57}]
    obstacles:
      - {radius: 1.0, waypoints: [[0, 10, 0], [5, 10, 10], [9, 0, 10]]}  # piecewise linear, holds
      the last
      - {x: 8, y: 8, radius: 1.0, appear_at: 4.0}                        # pops up at t = 4 s

A waypoint obstacle has no ``x``/``y``/``vx``/``vy``: its track gives its position (held before
the first and after the last time). Version-1 files are valid version-2 files.

Rejected, with :class:`ScenarioError` naming the field (the CLIs exit with code 2): unknown or
missing keys, values of the wrong type, non-finite numbers, a radius <= 0, inverted bounds, and a
start or goal outside the bounds or inside an obstacle (the start against every obstacle present
at ``t = 0``, goals against the static ones); also waypoint times that do not increase, and
planner settings the planner rejects.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import yaml

from ..core.datatypes import Goal, Workspace
from ..core.settings import settings_from_mapping
from ..models.vehicle import VehicleParams
from ..obstacles.base import Obstacle
from ..obstacles.circle import CircleObstacle
from ..obstacles.polygon import convex_outline, PolygonObstacle
from ..planning.config import PlannerConfig
from ..planning.problem_config import OBJECTIVES, UGVProblemConfig

#: The scenario the CLIs use when none is given: the seed's large obstacle with a mover.
DEFAULT_SCENARIO = """\
name: seed-large-obstacle
description: Thesis seed case, large obstacle mid-path plus the r = 0.5 m mover heading 5pi/4.
vehicle: {radius: 0.42, offset_d: 0.0, v_max: 3.0, omega_max: 10.0, accel_max: 5.0, alpha_max: 5.0}
bounds: {x: [-50, 50], y: [-50, 50]}
start: {x: 0.0, y: 0.0, yaw: 0.7853981634, v: 0.0, omega: 0.0}
goal: {x: 30.0, y: 30.0, yaw: 0.7853981634}
objective: time_effort
obstacles:
  - {x: 15.0, y: 15.0, radius: 3.0}
  - {x: 20.0, y: 20.0, radius: 0.5, vx: -1.06, vy: -1.06}
"""


#: The main job's default: the same seed case in closed loop (limited sensing, noise, latency).
DEFAULT_CLOSED_LOOP_SCENARIO = (
    DEFAULT_SCENARIO.replace("name: seed-large-obstacle", "name: seed-moving-closed-loop") + """\
sensing_range: 15.0
time_limit: 40.0
seed: 1
latency: 0.03
noise: {odom_pos: 0.01, odom_yaw: 0.005, obstacle_pos: 0.05}
"""
)


class ScenarioError(ValueError):
    """A scenario file is invalid; the message names the file and the field."""


@dataclass
class ObstacleSpec:
    """
    One obstacle of a scenario: a circle (constant velocity or waypoints), or a static polygon.

    A polygon's ``x, y`` are its centroid and ``radius`` its bounding radius (what sensing
    range and placement checks use); its true geometry is :meth:`shape`.
    """

    x: float = 0.0
    y: float = 0.0
    radius: float = 1.0
    vx: float = 0.0
    vy: float = 0.0
    name: str = ""
    waypoints: Optional[List[Tuple[float, float, float]]] = None
    appear_at: float = 0.0
    polygon: Optional[Tuple[Tuple[float, float], ...]] = None

    def __post_init__(self) -> None:
        if self.polygon is not None:
            shape = PolygonObstacle(tuple(self.polygon), self.name)
            self.polygon = shape.vertices
            circle = shape.bounding_circle()
            self.x, self.y, self.radius = circle.x, circle.y, circle.radius

    def shape(self, t: float = 0.0) -> Obstacle:
        """
        Return the obstacle's geometry described at time ``t``.

        A waypoint track moves with its current segment's velocity.
        """
        if self.polygon is not None:
            return PolygonObstacle(self.polygon, self.name)
        (x, y), (vx, vy) = self.position(t)[0], self.velocity(t)
        return CircleObstacle(float(x), float(y), self.radius, vx, vy, ident=self.name)

    @property
    def moving(self) -> bool:
        """Return True when it ever moves."""
        if self.polygon is not None:
            return False
        if self.waypoints is not None:
            pts = np.array(self.waypoints)[:, 1:]
            return bool(np.ptp(pts, axis=0).max() > 0)
        return self.vx != 0.0 or self.vy != 0.0

    def position(self, t: np.ndarray) -> np.ndarray:
        """Centre at times ``t``: shape ``(len(t), 2)``."""
        times = np.atleast_1d(np.asarray(t, dtype=float))
        if self.waypoints is None:
            return np.stack([self.x + self.vx * times, self.y + self.vy * times], axis=-1)
        w = np.asarray(self.waypoints, dtype=float)
        return np.stack(
            [np.interp(times, w[:, 0], w[:, 1]), np.interp(times, w[:, 0], w[:, 2])], axis=-1
        )

    def velocity(self, t: float) -> Tuple[float, float]:
        """Velocity at time ``t`` (the current segment's for a waypoint track)."""
        if self.waypoints is None:
            return self.vx, self.vy
        w = np.asarray(self.waypoints, dtype=float)
        k = int(np.searchsorted(w[:, 0], t, side="right"))
        if k == 0 or k >= len(w):
            return 0.0, 0.0
        dt = w[k, 0] - w[k - 1, 0]
        return float((w[k, 1] - w[k - 1, 1]) / dt), float((w[k, 2] - w[k - 1, 2]) / dt)

    def exists(self, t: float) -> bool:
        """Return True once the obstacle has appeared."""
        return t >= self.appear_at

    def at_start(self) -> Obstacle:
        """
        Return the obstacle described at ``t = 0`` (:meth:`shape`).

        A waypoint track is approximated by its first segment.
        """
        return self.shape(0.0)


@dataclass
class NoiseSpec:
    """Standard deviations of the simulated sensors."""

    odom_pos: float = 0.0
    odom_yaw: float = 0.0
    obstacle_pos: float = 0.0


@dataclass
class SimSpec:
    """
    Simulator rates (physics step, control rate, obstacle sensing rate) and run end.

    ``stop_at_goal`` ends the run once the goal is reached; without it the run lasts the whole
    ``time_limit`` (to see what happens to a parked vehicle).
    """

    dt: float = 0.01
    control_rate: float = 20.0
    sensing_rate: float = 10.0
    stop_at_goal: bool = True


@dataclass
class Scenario:
    """A validated scenario."""

    name: str
    vehicle: VehicleParams
    workspace: Workspace
    start: np.ndarray
    goal: Goal
    objective: str
    obstacles: List[ObstacleSpec]
    ocp: Dict[str, Any] = field(default_factory=dict)
    description: str = ""
    source: str = "<embedded>"
    sensing_range: float = math.inf
    time_limit: float = 60.0
    seed: int = 0
    latency: float = 0.0
    noise: NoiseSpec = field(default_factory=NoiseSpec)
    planner: Dict[str, Any] = field(default_factory=dict)
    sim: SimSpec = field(default_factory=SimSpec)
    goal_changes: List[Tuple[float, Goal]] = field(default_factory=list)

    def planner_config(self, **overrides: Any) -> PlannerConfig:
        """
        Build the planner settings from the defaults, the scenario and ``overrides``.

        Applied in order: defaults, the scenario's ``objective``, the ``planner:`` block, then
        ``overrides``.
        """
        values = {"objective": self.objective, **self.planner}
        values.update({k: v for k, v in overrides.items() if v is not None})
        return _planner_config(values)

    @property
    def all_static(self) -> List["ObstacleSpec"]:
        """Obstacles that never move."""
        return [o for o in self.obstacles if not o.moving]

    def problem_config(self, **overrides: Any) -> UGVProblemConfig:
        """
        Build the NLP configuration: defaults, then the ``ocp:`` block, then ``overrides``.

        Obstacle slots default to the number of obstacles of each shape (at least one circle
        slot).
        """
        polygons = sum(1 for o in self.obstacles if o.polygon is not None)
        values: Dict[str, Any] = {
            "objective": self.objective,
            "slots": max(1, len(self.obstacles) - polygons),
            "polygon_slots": polygons,
        }
        values.update(self.ocp)
        values.update({k: v for k, v in overrides.items() if v is not None})
        return settings_from_mapping(UGVProblemConfig, values)

    def obstacles_at_start(self) -> List[Obstacle]:
        """Return the obstacles present at ``t = 0``, described at ``t = 0``."""
        return [ob.at_start() for ob in self.obstacles if ob.appear_at <= 0.0]

    def circle_obstacles(self) -> List[Obstacle]:
        """Return the obstacles present at ``t = 0`` (the name predates polygons)."""
        return self.obstacles_at_start()


# ---------------------------------------------------------------------------- field checks
class _Checker:
    """Validation helpers that prefix every error with the file name."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, message: str) -> ScenarioError:
        """Return an error for field ``where``."""
        return ScenarioError(f"{self.source}: {where}: {message}")

    def mapping(
        self, value: Any, where: str, allowed: Sequence[str], required: Sequence[str] = ()
    ) -> Mapping[str, Any]:
        """Check that ``value`` is a mapping with only ``allowed`` keys and all ``required``."""
        if not isinstance(value, Mapping):
            raise self.fail(where, f"must be a mapping, got {type(value).__name__}")
        for key in value:
            if key not in allowed:
                raise self.fail(
                    f"{where}.{key}" if where else str(key),
                    f"unknown key (allowed: {', '.join(allowed)})",
                )
        for key in required:
            if key not in value:
                raise self.fail(f"{where}.{key}" if where else str(key), "missing required key")
        return value

    def number(
        self, value: Any, where: str, positive: bool = False, non_negative: bool = False
    ) -> float:
        """Check a finite real number; booleans are not numbers here."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(where, f"must be a number, got {value!r}")
        if not math.isfinite(value):
            raise self.fail(where, f"must be finite, got {value!r}")
        if positive and value <= 0:
            raise self.fail(where, f"must be > 0, got {value!r}")
        if non_negative and value < 0:
            raise self.fail(where, f"must be >= 0, got {value!r}")
        return float(value)

    def interval(self, value: Any, where: str) -> Tuple[float, float]:
        """Check a ``[low, high]`` pair with ``low < high``."""
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise self.fail(where, f"must be a pair [low, high], got {value!r}")
        low = self.number(value[0], f"{where}[0]")
        high = self.number(value[1], f"{where}[1]")
        if low >= high:
            raise self.fail(where, f"inverted or empty bounds: low {low} must be < high {high}")
        return low, high

    def text(self, value: Any, where: str) -> str:
        """Check a string."""
        if not isinstance(value, str):
            raise self.fail(where, f"must be a string, got {value!r}")
        return value


TOP_LEVEL_KEYS = (
    "name",
    "description",
    "vehicle",
    "bounds",
    "start",
    "goal",
    "objective",
    "obstacles",
    "ocp",
    "sensing_range",
    "time_limit",
    "seed",
    "latency",
    "noise",
    "planner",
    "sim",
    "goal_changes",
)
VEHICLE_KEYS = tuple(f.name for f in fields(VehicleParams))
STATE_KEYS = ("x", "y", "yaw", "v", "omega")
OBSTACLE_KEYS = ("x", "y", "radius", "vx", "vy", "name", "waypoints", "appear_at", "polygon")
POLYGON_KEYS = ("polygon", "name", "appear_at")
NOISE_KEYS = tuple(f.name for f in fields(NoiseSpec))
SIM_KEYS = tuple(f.name for f in fields(SimSpec))
OCP_KEYS = tuple(n for n in UGVProblemConfig.field_names())


def _vehicle(chk: _Checker, raw: Any) -> VehicleParams:
    """Parse the ``vehicle`` block."""
    data = chk.mapping(raw, "vehicle", VEHICLE_KEYS)
    values: Dict[str, Optional[float]] = {}
    for key, value in data.items():
        if value is None and key in ("v_min", "a_lat"):
            values[key] = None
            continue
        positive = key not in ("offset_d", "v_min")
        values[key] = chk.number(value, f"vehicle.{key}", positive=positive)
    try:
        return VehicleParams(**values)
    except ValueError as exc:
        raise ScenarioError(f"{chk.source}: {exc}") from None


def _state(chk: _Checker, raw: Any, where: str, allowed: Sequence[str]) -> Dict[str, float]:
    """Parse a ``start`` or ``goal`` pose."""
    data = chk.mapping(raw, where, allowed, required=("x", "y", "yaw"))
    return {key: chk.number(value, f"{where}.{key}") for key, value in data.items()}


def _polygon(chk: _Checker, raw: Any, where: str) -> Dict[str, Any]:
    """Parse a static convex polygon ``{polygon: [[x, y], ...], name, appear_at}``."""
    data = chk.mapping(raw, where, POLYGON_KEYS, required=("polygon",))
    value = data["polygon"]
    if not isinstance(value, list) or len(value) < 3:
        raise chk.fail(f"{where}.polygon", "must be a list of at least 3 [x, y] vertices")
    vertices = []
    for k, row in enumerate(value):
        if not isinstance(row, (list, tuple)) or len(row) != 2:
            raise chk.fail(f"{where}.polygon[{k}]", f"must be [x, y], got {row!r}")
        vertices.append(
            tuple(chk.number(v, f"{where}.polygon[{k}][{i}]") for i, v in enumerate(row))
        )
    try:
        convex_outline(vertices, f"{where}.polygon")
    except ValueError as exc:
        raise ScenarioError(f"{chk.source}: {exc}") from None
    out: Dict[str, Any] = {"polygon": tuple(vertices)}
    if "name" in data:
        out["name"] = chk.text(data["name"], f"{where}.name")
    if "appear_at" in data:
        out["appear_at"] = chk.number(data["appear_at"], f"{where}.appear_at", non_negative=True)
    return out


def _obstacle(chk: _Checker, raw: Any, where: str, allowed: Sequence[str]) -> Dict[str, Any]:
    """Parse one obstacle (constant velocity, a waypoint track, or a polygon)."""
    if isinstance(raw, Mapping) and "polygon" in raw:
        return _polygon(chk, raw, where)
    data = chk.mapping(raw, where, tuple(k for k in allowed if k != "polygon"),
                       required=("radius",))
    has_track = "waypoints" in data
    if has_track:
        for key in ("x", "y", "vx", "vy"):
            if key in data:
                raise chk.fail(
                    f"{where}.{key}", "not allowed with waypoints (the track gives the position)"
                )
    else:
        for key in ("x", "y"):
            if key not in data:
                raise chk.fail(f"{where}.{key}", "missing required key")
    out: Dict[str, Any] = {}
    for key, value in data.items():
        if key == "name":
            out[key] = chk.text(value, f"{where}.name")
        elif key in ("x", "y", "vx", "vy"):
            out[key] = chk.number(value, f"{where}.{key}")
        elif key == "radius":
            out[key] = chk.number(value, f"{where}.radius", positive=True)
        elif key == "appear_at":
            out[key] = chk.number(value, f"{where}.appear_at", non_negative=True)
        elif key == "waypoints":
            out[key] = _waypoints(chk, value, f"{where}.waypoints")
    return out


def _waypoints(chk: _Checker, value: Any, where: str) -> List[Tuple[float, float, float]]:
    """Parse ``[[t, x, y], ...]`` with strictly increasing times."""
    if not isinstance(value, list) or not value:
        raise chk.fail(where, "must be a non-empty list of [t, x, y]")
    out = []
    for k, row in enumerate(value):
        if not isinstance(row, (list, tuple)) or len(row) != 3:
            raise chk.fail(f"{where}[{k}]", f"must be [t, x, y], got {row!r}")
        t, x, y = (chk.number(v, f"{where}[{k}][{i}]") for i, v in enumerate(row))
        if out and t <= out[-1][0]:
            raise chk.fail(f"{where}[{k}][0]", f"times must increase (got {t} after {out[-1][0]})")
        out.append((t, x, y))
    return out


def _boolean(chk: _Checker, value: Any, where: str) -> bool:
    """Check a boolean."""
    if not isinstance(value, bool):
        raise chk.fail(where, f"must be true or false, got {value!r}")
    return value


def _planner_config(data: Mapping[str, Any]) -> PlannerConfig:
    """Build a PlannerConfig from a ``planner:`` block (flat names, nested blocks allowed)."""
    return PlannerConfig.from_mapping(data)


def _planner_block(chk: _Checker, raw: Any) -> Dict[str, Any]:
    """Parse a ``planner:`` block, checking it against the planner's settings."""
    allowed = tuple(dict.fromkeys(
        [name.split(".")[0] for name in PlannerConfig.setting_names()] + ["problem"]
    ))
    data = dict(chk.mapping(raw, "planner", allowed))
    if "sensing_range" in data and data["sensing_range"] is not None:
        chk.number(data["sensing_range"], "planner.sensing_range", positive=True)
    try:
        _planner_config(data)
    except (TypeError, ValueError) as exc:
        raise chk.fail("planner", str(exc)) from None
    return data


def _goal_changes(
    chk: _Checker,
    raw: Any,
    workspace: Workspace,
    statics: Sequence[Tuple[str, Obstacle]],
    vehicle: VehicleParams,
) -> List[Tuple[float, Goal]]:
    """Parse ``goal_changes: [{t, x, y, yaw[, v, omega]}, ...]``."""
    if not isinstance(raw, list):
        raise chk.fail("goal_changes", f"must be a list, got {type(raw).__name__}")
    out: List[Tuple[float, Goal]] = []
    for k, item in enumerate(raw):
        where = f"goal_changes[{k}]"
        data = chk.mapping(item, where, ("t",) + STATE_KEYS, required=("t", "x", "y", "yaw"))
        values = {key: chk.number(v, f"{where}.{key}") for key, v in data.items()}
        if values["t"] <= (out[-1][0] if out else 0.0):
            raise chk.fail(f"{where}.t", "must be > 0 and increase")
        if not workspace.contains(values["x"], values["y"]):
            raise chk.fail(where, f"({values['x']}, {values['y']}) is outside the bounds")
        for name, ob in statics:
            if _gap(ob, values) < vehicle.radius:
                raise chk.fail(where, f"inside static obstacle {name}")
        out.append(
            (
                values["t"],
                Goal(
                    values["x"],
                    values["y"],
                    values["yaw"],
                    values.get("v", 0.0),
                    values.get("omega", 0.0),
                ),
            )
        )
    return out


def _ocp_block(chk: _Checker, raw: Any, where: str = "ocp") -> Dict[str, Any]:
    """Parse an ``ocp:`` override block, checking it against :class:`UGVProblemConfig`."""
    data = dict(chk.mapping(raw, where, OCP_KEYS))
    try:
        settings_from_mapping(UGVProblemConfig, data)
    except (TypeError, ValueError) as exc:
        raise chk.fail(where, str(exc)) from None
    return data


def check_placement(
    chk: _Checker,
    workspace: Workspace,
    vehicle: VehicleParams,
    start: Dict[str, float],
    goal: Dict[str, float],
    obstacles: Sequence[Tuple[str, Obstacle, bool]],
) -> None:
    """
    Reject a start or goal outside the bounds, or inside an obstacle.

    ``obstacles`` holds ``(name, obstacle at t = 0, present at t = 0)``; the start is checked
    against the obstacles present at ``t = 0``, the goal against the static ones.
    """
    for where, pose in (("start", start), ("goal", goal)):
        if not workspace.contains(pose["x"], pose["y"]):
            raise chk.fail(
                where,
                f"({pose['x']}, {pose['y']}) is outside the bounds x [{workspace.x_min}, "
                f"{workspace.x_max}], "
                f"y [{workspace.y_min}, {workspace.y_max}]",
            )
    for name, ob, present in obstacles:
        gap = _gap(ob, start) - vehicle.radius
        if gap < 0 and present:
            raise chk.fail(
                "start", f"inside obstacle {name} (surface clearance {gap:.3f} m at t = 0)"
            )
        if not ob.moving:
            gap = _gap(ob, goal) - vehicle.radius
            if gap < 0:
                raise chk.fail(
                    "goal", f"inside static obstacle {name} (surface clearance {gap:.3f} m)"
                )


def _gap(ob: Obstacle, pose: Mapping[str, float]) -> float:
    """Surface distance from a pose's position to an obstacle at ``t = 0``."""
    return float(ob.clearance(np.array([[pose["x"], pose["y"]]]), np.zeros(1))[0])


def parse_scenario(data: Any, source: str = "<scenario>") -> Scenario:
    """Validate a parsed YAML document and return a :class:`Scenario`."""
    chk = _Checker(source)
    top = chk.mapping(data, "", TOP_LEVEL_KEYS, required=("start", "goal"))
    name = chk.text(top.get("name", Path(source).stem), "name")
    description = chk.text(top.get("description", ""), "description")
    vehicle = _vehicle(chk, top.get("vehicle", {}))
    bounds = chk.mapping(top.get("bounds", {}), "bounds", ("x", "y"))
    x_min, x_max = chk.interval(bounds.get("x", [-50.0, 50.0]), "bounds.x")
    y_min, y_max = chk.interval(bounds.get("y", [-50.0, 50.0]), "bounds.y")
    workspace = Workspace(x_min, x_max, y_min, y_max)
    start = _state(chk, top["start"], "start", STATE_KEYS)
    goal = _state(chk, top["goal"], "goal", STATE_KEYS)
    objective = top.get("objective", "time_effort")
    if objective not in OBJECTIVES:
        raise chk.fail("objective", f"must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    raw_obstacles = top.get("obstacles", []) or []
    if not isinstance(raw_obstacles, list):
        raise chk.fail("obstacles", f"must be a list, got {type(raw_obstacles).__name__}")
    obstacles = []
    for i, raw in enumerate(raw_obstacles):
        where = f"obstacles[{i}]"
        values = _obstacle(chk, raw, where, OBSTACLE_KEYS)
        values.setdefault("name", f"#{i}")
        obstacles.append(ObstacleSpec(**values))
    ocp = _ocp_block(chk, top.get("ocp", {}) or {})
    placed = []
    for i, o in enumerate(obstacles):
        circle = o.at_start()
        if o.moving and not circle.moving:  # a track that is momentarily at rest still moves
            circle = CircleObstacle(
                circle.x, circle.y, circle.radius, 1e-9, 0.0, ident=circle.ident
            )
        placed.append((f"obstacles[{i}]", circle, o.appear_at <= 0.0))
    check_placement(chk, workspace, vehicle, start, goal, placed)
    sensing_range = top.get("sensing_range", math.inf)
    if sensing_range is None:
        sensing_range = math.inf
    elif not (
        isinstance(sensing_range, float) and math.isinf(sensing_range) and sensing_range > 0
    ):
        sensing_range = chk.number(sensing_range, "sensing_range", positive=True)
    time_limit = chk.number(top.get("time_limit", 60.0), "time_limit", positive=True)
    seed = top.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise chk.fail("seed", f"must be an integer >= 0, got {seed!r}")
    latency = chk.number(top.get("latency", 0.0), "latency", non_negative=True)
    noise_raw = chk.mapping(top.get("noise", {}) or {}, "noise", NOISE_KEYS)
    noise = NoiseSpec(
        **{k: chk.number(v, f"noise.{k}", non_negative=True) for k, v in noise_raw.items()}
    )
    sim_raw = chk.mapping(top.get("sim", {}) or {}, "sim", SIM_KEYS)
    sim = SimSpec(
        **{
            k: (_boolean(chk, v, f"sim.{k}") if k == "stop_at_goal"
                else chk.number(v, f"sim.{k}", positive=True))
            for k, v in sim_raw.items()
        }
    )
    if sim.dt > 1.0 / sim.control_rate:
        raise chk.fail(
            "sim.dt",
            f"must not exceed the control period 1/control_rate = {1.0 / sim.control_rate}",
        )
    planner = _planner_block(chk, top.get("planner", {}) or {})
    statics = [(name, c) for name, c, _ in placed if not c.moving]
    goal_changes = _goal_changes(
        chk, top.get("goal_changes", []) or [], workspace, statics, vehicle
    )
    start_state = np.array([start[k] if k in start else 0.0 for k in STATE_KEYS])
    goal_pose = Goal(goal["x"], goal["y"], goal["yaw"], goal.get("v", 0.0), goal.get("omega", 0.0))
    return Scenario(
        name=name,
        vehicle=vehicle,
        workspace=workspace,
        start=start_state,
        goal=goal_pose,
        objective=objective,
        obstacles=obstacles,
        ocp=ocp,
        description=description,
        source=source,
        sensing_range=float(sensing_range),
        time_limit=time_limit,
        seed=int(seed),
        latency=latency,
        noise=noise,
        planner=planner,
        sim=sim,
        goal_changes=goal_changes,
    )


def read_yaml(path: Optional[str]) -> Tuple[Any, str]:
    """Read a YAML file (or the embedded default when ``path`` is None) and return its data."""
    if path is None:
        return yaml.safe_load(DEFAULT_SCENARIO), "<embedded default>"
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(f"{source}: cannot read file: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"{source}: not a UTF-8 text file") from None
    try:
        return yaml.safe_load(text), source
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "syntax"
        raise ScenarioError(
            f"{source}: {where}: invalid YAML ({getattr(exc, 'problem', None) or exc})"
        ) from None


def load_scenario(path: Optional[str] = None) -> Scenario:
    """Load and validate a scenario file; ``None`` gives the embedded default."""
    data, source = read_yaml(path)
    return parse_scenario(data, source)
