"""Scenario files (YAML): loading and validation with errors that name the field.

Version 1 (open-loop solve)::

    name: seed-large-obstacle
    vehicle: {radius: 0.42, offset_d: 0.0, v_max: 3.0, omega_max: 10.0, accel_max: 5.0, alpha_max: 5.0}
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

Rejected, with :class:`ScenarioError` naming the field (the CLIs exit with code 2): unknown or
missing keys, values of the wrong type, non-finite numbers, a radius <= 0, inverted bounds, and a
start or goal outside the bounds or inside an obstacle (the start against every obstacle at
``t = 0``, the goal against the static ones).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import yaml

from .model import VehicleParams
from .obstacles import CircleObstacle
from .ugv_problem import OBJECTIVES, Goal, UGVProblemConfig, Workspace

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


class ScenarioError(ValueError):
    """A scenario file is invalid; the message names the file and the field."""


@dataclass
class ObstacleSpec:
    """One obstacle of a scenario: constant velocity, or piecewise-linear waypoints."""

    x: float
    y: float
    radius: float
    vx: float = 0.0
    vy: float = 0.0
    name: str = ""

    def at_start(self) -> CircleObstacle:
        """The obstacle as a constant-velocity circle described at ``t = 0``."""
        return CircleObstacle(self.x, self.y, self.radius, self.vx, self.vy, ident=self.name)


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

    def problem_config(self, **overrides: Any) -> UGVProblemConfig:
        """The NLP configuration: defaults, then the ``ocp:`` block, then ``overrides``.

        Obstacle slots default to the number of obstacles (at least one).
        """
        values: Dict[str, Any] = {"objective": self.objective, "slots": max(1, len(self.obstacles))}
        values.update(self.ocp)
        values.update({k: v for k, v in overrides.items() if v is not None})
        return UGVProblemConfig(**values)

    def circle_obstacles(self) -> List[CircleObstacle]:
        """The obstacles as constant-velocity circles at ``t = 0``."""
        return [ob.at_start() for ob in self.obstacles]


# ---------------------------------------------------------------------------- field checks
class _Checker:
    """Validation helpers that prefix every error with the file name."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, message: str) -> ScenarioError:
        """Return an error for field ``where``."""
        return ScenarioError(f"{self.source}: {where}: {message}")

    def mapping(self, value: Any, where: str, allowed: Sequence[str], required: Sequence[str] = ()) -> Mapping[str, Any]:
        """Check that ``value`` is a mapping with only ``allowed`` keys and all ``required``."""
        if not isinstance(value, Mapping):
            raise self.fail(where, f"must be a mapping, got {type(value).__name__}")
        for key in value:
            if key not in allowed:
                raise self.fail(f"{where}.{key}" if where else str(key), f"unknown key (allowed: {', '.join(allowed)})")
        for key in required:
            if key not in value:
                raise self.fail(f"{where}.{key}" if where else str(key), "missing required key")
        return value

    def number(self, value: Any, where: str, positive: bool = False, non_negative: bool = False) -> float:
        """Check a finite real number (booleans are not numbers here)."""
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


TOP_LEVEL_KEYS = ("name", "description", "vehicle", "bounds", "start", "goal", "objective", "obstacles", "ocp")
VEHICLE_KEYS = tuple(f.name for f in fields(VehicleParams))
STATE_KEYS = ("x", "y", "yaw", "v", "omega")
OBSTACLE_KEYS = ("x", "y", "radius", "vx", "vy", "name")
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


def _obstacle(chk: _Checker, raw: Any, where: str, allowed: Sequence[str]) -> Dict[str, Any]:
    """Parse the common fields of one obstacle; returns the raw mapping checked for keys."""
    data = chk.mapping(raw, where, allowed, required=("x", "y", "radius"))
    out: Dict[str, Any] = {}
    for key, value in data.items():
        if key == "name":
            out[key] = chk.text(value, f"{where}.name")
        elif key in ("x", "y", "vx", "vy"):
            out[key] = chk.number(value, f"{where}.{key}")
        elif key == "radius":
            out[key] = chk.number(value, f"{where}.radius", positive=True)
        else:
            out[key] = value
    return out


def _ocp_block(chk: _Checker, raw: Any, where: str = "ocp") -> Dict[str, Any]:
    """Parse an ``ocp:`` override block, checking it against :class:`UGVProblemConfig`."""
    data = dict(chk.mapping(raw, where, OCP_KEYS))
    try:
        UGVProblemConfig(**data)
    except (TypeError, ValueError) as exc:
        raise chk.fail(where, str(exc)) from None
    return data


def check_placement(
    chk: _Checker,
    workspace: Workspace,
    vehicle: VehicleParams,
    start: Dict[str, float],
    goal: Dict[str, float],
    obstacles: Sequence[Tuple[str, CircleObstacle]],
) -> None:
    """Reject a start or goal outside the bounds, or inside an obstacle."""
    for where, pose in (("start", start), ("goal", goal)):
        if not workspace.contains(pose["x"], pose["y"]):
            raise chk.fail(
                where,
                f"({pose['x']}, {pose['y']}) is outside the bounds x [{workspace.x_min}, {workspace.x_max}], "
                f"y [{workspace.y_min}, {workspace.y_max}]",
            )
    for name, ob in obstacles:
        gap = math.hypot(start["x"] - ob.x, start["y"] - ob.y) - ob.radius - vehicle.radius
        if gap < 0:
            raise chk.fail("start", f"inside obstacle {name} (surface clearance {gap:.3f} m at t = 0)")
        if not ob.moving:
            gap = math.hypot(goal["x"] - ob.x, goal["y"] - ob.y) - ob.radius - vehicle.radius
            if gap < 0:
                raise chk.fail("goal", f"inside static obstacle {name} (surface clearance {gap:.3f} m)")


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
    check_placement(chk, workspace, vehicle, start, goal, [(f"obstacles[{i}]", o.at_start()) for i, o in enumerate(obstacles)])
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
        raise ScenarioError(f"{source}: {where}: invalid YAML ({getattr(exc, 'problem', None) or exc})") from None


def load_scenario(path: Optional[str] = None) -> Scenario:
    """Load and validate a scenario file; ``None`` gives the embedded default."""
    data, source = read_yaml(path)
    return parse_scenario(data, source)
