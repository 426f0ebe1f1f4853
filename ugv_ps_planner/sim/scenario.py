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
:class:`~ugv_ps_planner.planning.problem_config.UGVProblemConfig` fields (``nodes``,
``check_points``,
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

from dataclasses import dataclass, field, fields, replace
import math
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import yaml

from .map_file import load_map, MapError
from .raycast import ScanSpec
from .scenario_fields import (
    check_placement,
    Checker,
    OBSTACLE_KEYS,
    parse_boolean,
    parse_goal_changes,
    parse_obstacle,
    parse_ocp_block,
    parse_planner_block,
    parse_route,
    parse_state,
    parse_vehicle,
    planner_config_of,
    ScenarioError,
    STATE_KEYS,
)
from ..core.datatypes import Goal, Workspace
from ..core.settings import settings_from_mapping
from ..models.vehicle import VehicleParams
from ..obstacles.base import Obstacle
from ..obstacles.circle import CircleObstacle
from ..perception.occupancy import map_obstacle, OccupancyGrid, occupied_centres
from ..planning.config import PlannerConfig
from ..planning.problem_config import OBJECTIVES, SLOT_FAMILIES, UGVProblemConfig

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


@dataclass
class ObstacleSpec:
    """
    One obstacle of a scenario: a circle (constant velocity or waypoints), or a static shape.

    ``static_shape`` is a static obstacle of any shape of the protocol (a convex polygon from
    ``{polygon: [...]}``); its ``x, y, radius`` are then its bounding circle (what sensing range
    and placement checks use), and :meth:`shape` returns it.
    """

    x: float = 0.0
    y: float = 0.0
    radius: float = 1.0
    vx: float = 0.0
    vy: float = 0.0
    name: str = ""
    waypoints: Optional[List[Tuple[float, float, float]]] = None
    appear_at: float = 0.0
    static_shape: Optional[Obstacle] = None

    def __post_init__(self) -> None:
        if self.static_shape is not None:
            circle = self.static_shape.bounding_circle()
            self.x, self.y, self.radius = circle.x, circle.y, circle.radius

    def shape(self, t: float = 0.0) -> Obstacle:
        """
        Return the obstacle's geometry described at time ``t``.

        A waypoint track moves with its current segment's velocity.
        """
        if self.static_shape is not None:
            return self.static_shape
        (x, y), (vx, vy) = self.position(t)[0], self.velocity(t)
        return CircleObstacle(float(x), float(y), self.radius, vx, vy, ident=self.name)

    @property
    def moving(self) -> bool:
        """Return True when it ever moves."""
        if self.static_shape is not None:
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
    #: The scenario's ``bounds`` box; without one, the area its places span.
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
    #: Whether ``bounds`` was given: the planner's fixed box (else its workspace moves).
    bounds_given: bool = True
    perception: str = "objects"
    scan: ScanSpec = field(default_factory=ScanSpec)
    map_grid: Optional[OccupancyGrid] = None
    #: A global path to follow (``route:`` waypoints), or None.
    route: Optional[np.ndarray] = None

    @property
    def box(self) -> Optional[Workspace]:
        """Return the planner's fixed box: the ``bounds`` given, or None (its workspace moves)."""
        return self.workspace if self.bounds_given else None

    def planner_config(self, **overrides: Any) -> PlannerConfig:
        """
        Build the planner settings from the defaults, the scenario and ``overrides``.

        Applied in order: defaults, the scenario's ``objective``, the ``planner:`` block, then
        ``overrides``. A scenario with ``bounds`` plans in that box (``workspace.mode`` auto
        becomes fixed, so the node does too even when the box equals the default one).
        """
        values = {"objective": self.objective, **self.planner}
        values.update({k: v for k, v in overrides.items() if v is not None})
        config = planner_config_of(values)
        if self.bounds_given and config.workspace.mode == "auto":
            config = config.updated(**{"workspace.mode": "fixed"})
        return config

    @property
    def all_static(self) -> List["ObstacleSpec"]:
        """Obstacles that never move."""
        return [o for o in self.obstacles if not o.moving]

    def problem_config(self, **overrides: Any) -> UGVProblemConfig:
        """
        Build the NLP configuration: defaults, then the ``ocp:`` block, then ``overrides``.

        Obstacle slots default to the number of obstacles of each shape (at least one circle
        slot), and there is no corridor (``corridor_planes`` 0): an open-loop solve holds every
        obstacle in a slot.
        """
        shapes = [o.at_start().slot_family.name for o in self.obstacles]
        values: Dict[str, Any] = {"objective": self.objective, "corridor_planes": 0}
        for family, name in SLOT_FAMILIES:
            values[name] = shapes.count(family.name)
        circles = SLOT_FAMILIES[0][1]
        values[circles] = max(1, values[circles])
        values.update(self.ocp)
        values.update({k: v for k, v in overrides.items() if v is not None})
        return settings_from_mapping(UGVProblemConfig, values)

    def obstacles_at_start(self) -> List[Obstacle]:
        """Return the obstacles present at ``t = 0``, described at ``t = 0``."""
        return [ob.at_start() for ob in self.obstacles if ob.appear_at <= 0.0]


# ---------------------------------------------------------------------------- field checks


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
    "route",
    "version",
    "perception",
    "scan",
    "map",
)
PERCEPTION_MODES = ("objects", "scan")
SCAN_KEYS = tuple(f.name for f in fields(ScanSpec))
NOISE_KEYS = tuple(f.name for f in fields(NoiseSpec))
SIM_KEYS = tuple(f.name for f in fields(SimSpec))


def parse_scenario(data: Any, source: str = "<scenario>") -> Scenario:
    """Validate a parsed YAML document and return a :class:`Scenario`."""
    chk = Checker(source)
    top = chk.mapping(data, "", TOP_LEVEL_KEYS, required=("start", "goal"))
    name = chk.text(top.get("name", Path(source).stem), "name")
    description = chk.text(top.get("description", ""), "description")
    vehicle = parse_vehicle(chk, top.get("vehicle", {}))
    bounds_given = top.get("bounds") is not None
    bounds = chk.mapping(top.get("bounds", {}) or {}, "bounds", ("x", "y"))
    x_min, x_max = chk.interval(bounds.get("x", [-1e6, 1e6]), "bounds.x")
    y_min, y_max = chk.interval(bounds.get("y", [-1e6, 1e6]), "bounds.y")
    # Without bounds the places are checked against no box; the scenario's box is then the
    # area it spans (see :func:`spanned_workspace`) and the planner's workspace moves.
    workspace = Workspace(x_min, x_max, y_min, y_max)
    start = parse_state(chk, top["start"], "start", STATE_KEYS)
    goal = parse_state(chk, top["goal"], "goal", STATE_KEYS)
    objective = top.get("objective", "time_effort")
    if objective not in OBJECTIVES:
        raise chk.fail("objective", f"must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    raw_obstacles = top.get("obstacles", []) or []
    if not isinstance(raw_obstacles, list):
        raise chk.fail("obstacles", f"must be a list, got {type(raw_obstacles).__name__}")
    obstacles = []
    for i, raw in enumerate(raw_obstacles):
        where = f"obstacles[{i}]"
        values = parse_obstacle(chk, raw, where, OBSTACLE_KEYS)
        values.setdefault("name", f"#{i}")
        obstacles.append(ObstacleSpec(**values))
    ocp = parse_ocp_block(chk, top.get("ocp", {}) or {})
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
            k: (parse_boolean(chk, v, f"sim.{k}") if k == "stop_at_goal"
                else chk.number(v, f"sim.{k}", positive=True))
            for k, v in sim_raw.items()
        }
    )
    if sim.dt > 1.0 / sim.control_rate:
        raise chk.fail(
            "sim.dt",
            f"must not exceed the control period 1/control_rate = {1.0 / sim.control_rate}",
        )
    version = top.get("version", 3)
    if version not in (1, 2, 3):
        raise chk.fail("version", f"must be 1, 2 or 3 (or absent), got {version!r}")
    perception = top.get("perception", "objects")
    if perception not in PERCEPTION_MODES:
        raise chk.fail("perception", f"must be one of {', '.join(PERCEPTION_MODES)}, "
                       f"got {perception!r}")
    scan = parse_scan_block(chk, top.get("scan", {}) or {})
    map_grid = None
    if top.get("map") is not None:
        map_grid = read_map_field(chk, top["map"], source)
        check_map_placement(chk, map_grid, vehicle, start, goal)
    if perception == "scan":
        sensing_range = scan.range_max
        noise = replace(noise, obstacle_pos=scan.range_noise)
        sim = replace(sim, sensing_rate=scan.rate)
    planner = parse_planner_block(chk, top.get("planner", {}) or {})
    if perception == "scan" or map_grid is not None:
        # Scan returns and map cells are point sets: the NLP keeps away from them through the
        # corridor (they have no slots), unless the scenario says otherwise.
        planner.setdefault("corridor_planes", SCAN_CORRIDOR_PLANES)
    statics = [(name, c) for name, c, _ in placed if not c.moving]
    goal_changes = parse_goal_changes(
        chk, top.get("goal_changes", []) or [], workspace, statics, vehicle
    )
    route = parse_route(chk, top.get("route"), workspace)
    if not bounds_given:
        spots = [start, goal] + [{"x": g.x, "y": g.y} for _, g in goal_changes]
        workspace = spanned_workspace(spots, route)
    start_state = np.array([start[k] if k in start else 0.0 for k in STATE_KEYS])
    goal_pose = Goal(goal["x"], goal["y"], goal["yaw"], goal.get("v", 0.0), goal.get("omega", 0.0))
    return Scenario(
        name=name,
        vehicle=vehicle,
        workspace=workspace,
        bounds_given=bounds_given,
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
        perception=perception,
        scan=scan,
        map_grid=map_grid,
        route=route,
    )


#: The box of a scenario without ``bounds``: at least this one, m ...
DEFAULT_SPAN = Workspace()
#: ... grown to hold its places with this much room, m.
SPAN_PAD = 20.0


def spanned_workspace(spots: Sequence[Dict[str, float]], route: Optional[np.ndarray]
                      ) -> Workspace:
    """
    Return the box of a scenario without ``bounds``: +-50 m grown to hold its places.

    The places are the start, the goal, the goal changes and the route, each with
    ``SPAN_PAD`` of room. This box is for plots and single solves; the closed-loop planner
    gets no box and moves its workspace (``workspace.mode``).
    """
    pts = np.array([[p["x"], p["y"]] for p in spots], dtype=float).reshape(-1, 2)
    if route is not None:
        pts = np.vstack([pts, route])
    lo = np.minimum(pts.min(axis=0) - SPAN_PAD, [DEFAULT_SPAN.x_min, DEFAULT_SPAN.y_min])
    hi = np.maximum(pts.max(axis=0) + SPAN_PAD, [DEFAULT_SPAN.x_max, DEFAULT_SPAN.y_max])
    return Workspace(float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))


#: Half-planes per free region in scan or map scenarios that do not set ``corridor_planes``.
SCAN_CORRIDOR_PLANES = 8


def parse_scan_block(chk: Checker, raw: Any) -> ScanSpec:
    """Parse the ``scan:`` block (see :class:`~ugv_ps_planner.sim.raycast.ScanSpec`)."""
    data = chk.mapping(raw, "scan", SCAN_KEYS)
    values: Dict[str, Any] = {}
    for key, value in data.items():
        where = f"scan.{key}"
        if key == "beams":
            if isinstance(value, bool) or not isinstance(value, int) or not 2 <= value <= 100000:
                raise chk.fail(where, f"must be an integer in [2, 100000], got {value!r}")
            values[key] = value
        elif key == "mount":
            if not isinstance(value, list) or len(value) != 3:
                raise chk.fail(where, f"must be [x, y, yaw], got {value!r}")
            values[key] = tuple(chk.number(v, f"{where}[{i}]") for i, v in enumerate(value))
        elif key in ("range_noise", "range_min"):
            values[key] = chk.number(value, where, non_negative=True)
        else:
            values[key] = chk.number(value, where, positive=True)
    spec = ScanSpec(**values)
    if spec.fov > 2 * math.pi + 1e-9:
        raise chk.fail("scan.fov", f"must be at most 2 pi, got {spec.fov}")
    if spec.range_min >= spec.range_max:
        raise chk.fail("scan.range_min", f"must be below range_max ({spec.range_max})")
    return spec


def read_map_field(chk: Checker, raw: Any, source: str) -> OccupancyGrid:
    """Read the ``map:`` field: a map_server YAML path relative to the scenario file."""
    if not isinstance(raw, str) or not raw:
        raise chk.fail("map", f"must be the path of a map_server YAML file, got {raw!r}")
    base = Path(source).parent if Path(source).exists() else Path.cwd()
    try:
        return load_map(str(base / raw))
    except MapError as exc:
        raise chk.fail("map", str(exc)) from None


def check_map_placement(
    chk: Checker, grid: OccupancyGrid, vehicle: VehicleParams, start: Dict[str, float],
    goal: Dict[str, float],
) -> None:
    """Refuse a start or goal whose footprint overlaps an occupied map cell."""
    centres = occupied_centres(grid, 65, False)
    if not len(centres):
        return
    cells = map_obstacle(centres, grid.resolution)
    for name, pose in (("start", start), ("goal", goal)):
        gap = float(cells.clearance(np.array([[pose["x"], pose["y"]]]), np.zeros(1))[0])
        if gap < vehicle.radius:
            raise chk.fail(name, f"the vehicle there overlaps an occupied map cell "
                                 f"(clearance {gap - vehicle.radius:.2f} m)")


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
