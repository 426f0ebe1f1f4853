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
Field checks of scenario files: every block's parser, with errors that name the file and field.

:class:`Checker` prefixes every error with the file name; the ``parse_*`` functions check one
block each (vehicle, poses, obstacles of every shape, waypoint tracks, the planner and ``ocp``
blocks, goal changes) and :func:`check_placement` rejects a start or goal outside the bounds or
inside an obstacle. :mod:`~ugv_ps_planner.sim.scenario` assembles a scenario from them.
"""

from __future__ import annotations

from dataclasses import fields
import math
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..core.datatypes import Goal, Workspace
from ..core.settings import settings_from_mapping
from ..models.vehicle import VehicleParams
from ..obstacles.base import Obstacle
from ..obstacles.polygon import convex_outline, PolygonObstacle
from ..planning.config import PlannerConfig
from ..planning.problem_config import UGVProblemConfig


class ScenarioError(ValueError):
    """A scenario file is invalid; the message names the file and the field."""


class Checker:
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


VEHICLE_KEYS = tuple(f.name for f in fields(VehicleParams))


STATE_KEYS = ("x", "y", "yaw", "v", "omega")


OBSTACLE_KEYS = ("x", "y", "radius", "vx", "vy", "name", "waypoints", "appear_at", "polygon")


POLYGON_KEYS = ("polygon", "name", "appear_at")
SEGMENT_KEYS = ("segment", "width", "name", "appear_at")
#: Thickness of a segment obstacle without a ``width``, m (a wall seen by a scanner).
SEGMENT_WIDTH = 0.05


OCP_KEYS = tuple(n for n in UGVProblemConfig.field_names())


def parse_vehicle(chk: Checker, raw: Any) -> VehicleParams:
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


def parse_state(chk: Checker, raw: Any, where: str, allowed: Sequence[str]) -> Dict[str, float]:
    """Parse a ``start`` or ``goal`` pose."""
    data = chk.mapping(raw, where, allowed, required=("x", "y", "yaw"))
    return {key: chk.number(value, f"{where}.{key}") for key, value in data.items()}


def parse_polygon(chk: Checker, raw: Any, where: str) -> Dict[str, Any]:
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
    name = chk.text(data["name"], f"{where}.name") if "name" in data else ""
    try:
        convex_outline(vertices, f"{where}.polygon")
        shape = PolygonObstacle(tuple(vertices), name)
    except ValueError as exc:
        raise ScenarioError(f"{chk.source}: {exc}") from None
    out: Dict[str, Any] = {"static_shape": shape}
    if name:
        out["name"] = name
    if "appear_at" in data:
        out["appear_at"] = chk.number(data["appear_at"], f"{where}.appear_at", non_negative=True)
    return out


def parse_segment(chk: Checker, raw: Any, where: str) -> Dict[str, Any]:
    """
    Parse a static segment ``{segment: [[x0, y0], [x1, y1]], width, name, appear_at}``.

    It becomes the thin rectangle of ``width`` (default ``SEGMENT_WIDTH``) around the segment.
    """
    data = chk.mapping(raw, where, SEGMENT_KEYS, required=("segment",))
    value = data["segment"]
    if not isinstance(value, list) or len(value) != 2:
        raise chk.fail(f"{where}.segment", "must be [[x0, y0], [x1, y1]]")
    ends = []
    for k, row in enumerate(value):
        if not isinstance(row, (list, tuple)) or len(row) != 2:
            raise chk.fail(f"{where}.segment[{k}]", f"must be [x, y], got {row!r}")
        ends.append([chk.number(v, f"{where}.segment[{k}][{i}]") for i, v in enumerate(row)])
    width = chk.number(data.get("width", SEGMENT_WIDTH), f"{where}.width", positive=True)
    (x0, y0), (x1, y1) = ends
    length = math.hypot(x1 - x0, y1 - y0)
    if length < 1e-6:
        raise chk.fail(f"{where}.segment", "its two ends coincide")
    nx, ny = -(y1 - y0) / length * width / 2, (x1 - x0) / length * width / 2
    polygon = [[x0 + nx, y0 + ny], [x1 + nx, y1 + ny], [x1 - nx, y1 - ny], [x0 - nx, y0 - ny]]
    rest = {k: v for k, v in data.items() if k in ("name", "appear_at")}
    return parse_polygon(chk, {"polygon": polygon, **rest}, where)


def parse_obstacle(chk: Checker, raw: Any, where: str, allowed: Sequence[str]) -> Dict[str, Any]:
    """Parse one obstacle (constant velocity, a waypoint track, a polygon or a segment)."""
    if isinstance(raw, Mapping) and "polygon" in raw:
        return parse_polygon(chk, raw, where)
    if isinstance(raw, Mapping) and "segment" in raw:
        return parse_segment(chk, raw, where)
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
            out[key] = parse_waypoints(chk, value, f"{where}.waypoints")
    return out


def parse_waypoints(chk: Checker, value: Any, where: str) -> List[Tuple[float, float, float]]:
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


def parse_boolean(chk: Checker, value: Any, where: str) -> bool:
    """Check a boolean."""
    if not isinstance(value, bool):
        raise chk.fail(where, f"must be true or false, got {value!r}")
    return value


def planner_config_of(data: Mapping[str, Any]) -> PlannerConfig:
    """Build a PlannerConfig from a ``planner:`` block (flat names, nested blocks allowed)."""
    return PlannerConfig.from_mapping(data)


def parse_planner_block(chk: Checker, raw: Any) -> Dict[str, Any]:
    """Parse a ``planner:`` block, checking it against the planner's settings."""
    allowed = tuple(dict.fromkeys(
        [name.split(".")[0] for name in PlannerConfig.setting_names()] + ["problem"]
    ))
    data = dict(chk.mapping(raw, "planner", allowed))
    if "sensing_range" in data and data["sensing_range"] is not None:
        chk.number(data["sensing_range"], "planner.sensing_range", positive=True)
    try:
        planner_config_of(data)
    except (TypeError, ValueError) as exc:
        raise chk.fail("planner", str(exc)) from None
    return data


def parse_goal_changes(
    chk: Checker,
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
            if surface_gap(ob, values) < vehicle.radius:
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


def parse_ocp_block(chk: Checker, raw: Any, where: str = "ocp") -> Dict[str, Any]:
    """Parse an ``ocp:`` override block, checking it against :class:`UGVProblemConfig`."""
    data = dict(chk.mapping(raw, where, OCP_KEYS))
    try:
        settings_from_mapping(UGVProblemConfig, data)
    except (TypeError, ValueError) as exc:
        raise chk.fail(where, str(exc)) from None
    return data


def check_placement(
    chk: Checker,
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
        gap = surface_gap(ob, start) - vehicle.radius
        if gap < 0 and present:
            raise chk.fail(
                "start", f"inside obstacle {name} (surface clearance {gap:.3f} m at t = 0)"
            )
        if not ob.moving:
            gap = surface_gap(ob, goal) - vehicle.radius
            if gap < 0:
                raise chk.fail(
                    "goal", f"inside static obstacle {name} (surface clearance {gap:.3f} m)"
                )


def surface_gap(ob: Obstacle, pose: Mapping[str, float]) -> float:
    """Surface distance from a pose's position to an obstacle at ``t = 0``."""
    return float(ob.clearance(np.array([[pose["x"], pose["y"]]]), np.zeros(1))[0])


#: Most waypoints of a scenario's ``route:``.
MAX_ROUTE_POINTS = 100_000


def parse_route(chk: Checker, raw: Any, workspace: Workspace) -> Optional[np.ndarray]:
    """
    Parse ``route: [[x, y], ...]``, a global path to follow; None when absent.

    At least two waypoints, finite, inside the bounds.
    """
    if raw is None:
        return None
    if not isinstance(raw, list) or len(raw) < 2:
        raise chk.fail("route", "must be a list of at least two [x, y] waypoints")
    if len(raw) > MAX_ROUTE_POINTS:
        raise chk.fail("route", f"at most {MAX_ROUTE_POINTS} waypoints, got {len(raw)}")
    out = []
    for k, item in enumerate(raw):
        where = f"route[{k}]"
        if not isinstance(item, (list, tuple)) or len(item) != 2:
            raise chk.fail(where, "must be [x, y]")
        x, y = (chk.number(v, where) for v in item)
        if not workspace.contains(x, y):
            raise chk.fail(where, f"({x}, {y}) is outside the bounds")
        out.append((x, y))
    return np.array(out, dtype=float)
