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
ROS parameters declared from the settings dataclasses' field metadata, in one loop.

Each parameter is one :func:`~ugv_ps_planner.settings.setting` field of a settings dataclass
(node, planner, tracker, vehicle, bounds): its description, range and read-only flag come from
the field's :class:`~ugv_ps_planner.settings.Spec`, and validation is the dataclass's own, so a
rejected value comes back with the dataclass's reason. Optional fields are mapped to plain ROS
values by their ``none_as`` stand-in: ``check_points`` -1 means automatic, ``vehicle.a_lat`` 0
means no lateral-acceleration limit; ``vehicle.v_min`` is declared as ``-vehicle.v_max``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from typing import Any, Dict, List, Sequence, Tuple, Type

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from ..core.datatypes import Workspace
from ..core.settings import iter_settings, range_text, setting, Spec, validate_settings
from ..models.vehicle import VehicleParams
from ..obstacles.tracking import TrackerConfig
from ..planning.config import PlannerConfig
from ..planning.receding_horizon import check_planner_setup


@dataclass(frozen=True)
class ParamSpec:
    """One ROS parameter: its name, default, the dataclass field it sets and that field's spec."""

    name: str
    default: Any
    group: str
    field: str
    spec: Spec
    kind: str
    read_only: bool = False

    @property
    def description(self) -> str:
        """Return the description with the accepted range."""
        return self.spec.description + range_text(self.spec)


def specs_for(
    cls: Type, group: str, prefix: str = "", read_only: bool = False, instance: Any = None
) -> List[ParamSpec]:
    """
    Parameter specs for every scalar setting of ``cls`` (nested settings skipped).

    Defaults come from ``instance`` when given; ``None`` defaults become their stand-in.
    """
    out = []
    for name, f, spec, kind in iter_settings(cls):
        if "." in name:
            continue  # nested settings are declared as their own group
        value = getattr(instance, f.name) if instance is not None else f.default
        if value is None:
            value = spec.none_as
        if value is None:
            continue
        if kind == "float":
            value = float(value)
        out.append(
            ParamSpec(
                prefix + name, value, group, f.name, spec, kind, read_only or spec.read_only
            )
        )
    return out


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """Return the ROS descriptor of a spec: description, range, read-only flag."""
    d = ParameterDescriptor(description=spec.description, read_only=spec.read_only)
    low, high = spec.spec.low, spec.spec.high
    if spec.kind == "int" and low is not None and high is not None:
        floor = int(low)
        if spec.spec.none_as is not None:
            floor = min(floor, int(spec.spec.none_as))
        d.integer_range = [IntegerRange(from_value=floor, to_value=int(high), step=1)]
    elif spec.kind == "float" and low is not None and high is not None:
        floor = float(low)
        if spec.spec.none_as is not None:
            floor = min(floor, float(spec.spec.none_as))
        if math.isfinite(floor) and math.isfinite(high):
            d.floating_point_range = [
                FloatingPointRange(from_value=floor, to_value=float(high), step=0.0)
            ]
    return d


def to_field(spec: ParamSpec, value: Any) -> Any:
    """Convert a ROS value back to the dataclass field value (undoing the ``None`` stand-ins)."""
    none_as = spec.spec.none_as
    if none_as is not None and spec.spec.optional:
        if spec.kind == "int" and isinstance(value, int) and value <= none_as:
            return None
        if spec.kind == "float" and isinstance(value, (int, float)) and value <= none_as:
            return None
    if spec.kind == "float" and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def group_values(
    values: Dict[str, Any], specs: Sequence[ParamSpec]
) -> Dict[str, Dict[str, Any]]:
    """Sort parameter values into ``{group: {field: value}}`` (stand-ins undone)."""
    groups: Dict[str, Dict[str, Any]] = {}
    for spec in specs:
        groups.setdefault(spec.group, {})[spec.field] = to_field(spec, values[spec.name])
    return groups


def render_parameter_file(
    header: str, specs: Sequence[ParamSpec], titles: Dict[str, str]
) -> str:
    """Render parameters with their defaults and descriptions as a ROS 2 params file."""
    lines = [header.rstrip("\n"), "/**:", "  ros__parameters:"]
    group = None
    for spec in specs:
        if spec.group != group:
            group = spec.group
            lines.append(f"    # --- {titles.get(group, group)}")
        lines.append(f"    {spec.name}: {_yaml_value(spec.default)}  # {spec.description}")
    return "\n".join(lines) + "\n"


def _yaml_value(value: Any) -> str:
    """One YAML scalar."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, float) and math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    return repr(value)


def declared_names(specs: Sequence[ParamSpec]) -> Tuple[str, ...]:
    """Return the names of the declared parameters."""
    return tuple(s.name for s in specs)


@dataclass
class NodeConfig:
    """Node-level settings (see the field metadata)."""

    control_rate: float = setting(
        20.0, "Rate of cmd_vel and of the planning loop, Hz.", low=1.0, high=200.0,
        read_only=True,
    )
    odom_timeout: float = setting(
        0.5,
        "Odometry older than this (node clock) stops the vehicle; stamps further from the "
        "clock are dropped, s.",
        low=0.01,
        high=10.0,
    )
    cmd_vel_stamped: bool = setting(
        False, "Publish geometry_msgs/TwistStamped instead of Twist.", read_only=True
    )
    base_frame: str = setting("base_link", "frame_id of TwistStamped commands.", read_only=True)
    plan_points: int = setting(60, "Poses in each published Path.", low=2, high=1000)
    diagnostics_period: float = setting(
        1.0, "Period of /diagnostics, s.", low=0.05, high=60.0
    )
    prediction_display: float = setting(
        3.0,
        "How far ahead ~/predicted_obstacles shows each obstacle's predicted motion, s.",
        low=0.0,
        high=60.0,
    )
    warn_period: float = setting(
        2.0, "Shortest interval between two warnings of the same kind, s.", low=0.01, high=600.0
    )
    planning_frame: str = setting(
        "",
        "Frame of odometry, goals and obstacles; empty: the first odometry message's frame.",
        read_only=True,
    )
    display_tracks: int = setting(
        32,
        "Tracks shown on ~/predicted_obstacles (the nearest; building markers costs the "
        "planning thread time).",
        low=0,
        high=1024,
    )
    max_markers: int = setting(
        200,
        "Obstacle markers kept per array (the nearest to the vehicle); the rest are dropped "
        "and counted.",
        low=1,
        high=4096,
    )
    max_array_markers: int = setting(
        1000,
        "Obstacle arrays with more markers are refused undecoded (decoding costs the planning "
        "thread about 20 us per marker); the vehicle then stops for tracker.timeout.",
        low=1,
        high=100000,
    )

    def __post_init__(self) -> None:
        validate_settings(self)
        if self.max_markers > self.max_array_markers:
            raise ValueError(
                f"max_markers: must not exceed max_array_markers ({self.max_array_markers}), "
                f"got {self.max_markers}"
            )


def parameter_specs() -> List[ParamSpec]:
    """Every parameter of the node, in declaration order."""
    specs = specs_for(NodeConfig, "node")
    specs += specs_for(PlannerConfig, "planner")
    specs += specs_for(TrackerConfig, "tracker", prefix="tracker.")
    vehicle = VehicleParams()
    vspecs = specs_for(VehicleParams, "vehicle", prefix="vehicle.", read_only=True)
    vspecs += [
        ParamSpec("vehicle.v_min", -vehicle.v_max, "vehicle", "v_min", s.spec, s.kind, True)
        for s in specs_for(VehicleParams, "vehicle", instance=replace(vehicle, v_min=-1.0))
        if s.field == "v_min"
    ]
    order = [s.name for s in specs_for(VehicleParams, "vehicle", prefix="vehicle.")]
    order.insert(6, "vehicle.v_min")
    vspecs.sort(key=lambda s: order.index(s.name))
    specs += vspecs
    specs += specs_for(Workspace, "bounds", prefix="bounds.", read_only=True)
    return specs


PARAMETER_FILE_HEADER = """\
# Parameters of ugv_ps_planner's planner_node (every declared parameter, with its default,
# description and accepted range).
# Load with:
#   ros2 run ugv_ps_planner planner_node --ros-args --params-file <share>/config/planner.yaml
# Read-only parameters (vehicle.*, bounds.*, control_rate, cmd_vel_stamped, base_frame,
# planning_frame, use_sim_time) take effect at start-up; the others can also be changed at
# runtime (invalid values are rejected with the reason).
# Generated by `python -m ugv_ps_planner.planner_node --write-params config/planner.yaml`.
"""


#: Section titles of the parameter file, by parameter group.
GROUP_TITLES = {
    "node": "node",
    "planner": "receding-horizon planner",
    "tracker": "obstacle tracker",
    "vehicle": "vehicle (read-only)",
    "bounds": "workspace bounds of the reference point (read-only)",
}


def parameter_file() -> str:
    """Render every declared parameter with its default and description as a params file."""
    specs = parameter_specs()
    # The planning frame first: it is the one a user most often has to set.
    specs.sort(key=lambda s: s.name != "planning_frame")
    return render_parameter_file(PARAMETER_FILE_HEADER, specs, GROUP_TITLES)


def build_configs(
    values: Dict[str, Any], specs: Sequence[ParamSpec]
) -> Tuple[NodeConfig, PlannerConfig, VehicleParams, Workspace]:
    """
    Build the settings objects from parameter values; raise ValueError naming a bad one.

    Besides each field's range, the combinations are checked: the route grid and the NLP must
    stay within their stated memory and build-time bounds.
    """
    groups = group_values(values, specs)
    try:
        node = NodeConfig(**groups["node"])
        tracker = TrackerConfig(**groups["tracker"])
        planner = PlannerConfig(**groups["planner"], tracker=tracker)
        vehicle = VehicleParams(**groups["vehicle"])
        bounds = Workspace(**groups["bounds"])
        check_planner_setup(planner, vehicle, bounds)
    except (TypeError, ValueError) as exc:
        raise ValueError(str(exc)) from None
    return node, planner, vehicle, bounds
