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

Each parameter is one :func:`~ugv_ps_planner.core.settings.setting` field of a settings dataclass
(node, planner with its NLP, solver and tracker blocks, vehicle, bounds): its description, range
and read-only flag come from
the field's :class:`~ugv_ps_planner.core.settings.Spec`, and validation is the dataclass's own, so
a
rejected value comes back with the dataclass's reason. Optional fields are mapped to plain ROS
values by their ``none_as`` stand-in: ``check_points`` -1 means automatic, ``vehicle.a_lat`` 0
means no lateral-acceleration limit; ``vehicle.v_min`` is declared as ``-vehicle.v_max``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
import math
from typing import Any, Dict, List, Optional, Sequence, Tuple, Type

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
import yaml

from ..core.datatypes import Workspace
from ..core.settings import (
    default_of,
    get_setting,
    kind_of,
    range_text,
    setting,
    settings_from_mapping,
    settings_paths,
    Spec,
    spec_of,
    validate_settings,
)
from ..models.vehicle import VehicleParams
from ..planning.config import PlannerConfig
from ..planning.setup import check_planner_setup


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
    Parameter specs for every scalar setting of ``cls``, nested settings included.

    Nested settings are named with their field as a prefix (``tracker.timeout``,
    ``solver.max_iter``) unless flattened (the planner's ``problem``: ``nodes``). Defaults
    come from ``instance`` when given; ``None`` defaults become their stand-in; a mapping
    setting (``solver.ipopt``) is a YAML mapping in a string parameter.
    """
    out = []
    source = instance if instance is not None else cls()
    for name, path in settings_paths(cls).items():
        spec, kind = _spec_and_kind(cls, path)
        if kind == "vector":
            continue  # not a ROS parameter (set it in a scenario file or from Python)
        value = get_setting(source, path)
        if kind == "mapping":
            value = yaml.safe_dump(value, default_flow_style=True).strip() if value else ""
        if value is None:
            value = spec.none_as
        if value is None:
            continue
        if kind == "float":
            value = float(value)
        out.append(
            ParamSpec(prefix + name, value, group, name, spec, kind, read_only or spec.read_only)
        )
    return out


def _spec_and_kind(cls: Type, path: Sequence[str]) -> Tuple[Spec, str]:
    """Return the spec and kind of the setting at an attribute path."""
    klass = cls
    for name in path[:-1]:
        f = {g.name: g for g in fields(klass)}[name]
        klass = type(default_of(f))
    f = {g.name: g for g in fields(klass)}[path[-1]]
    spec = spec_of(f)
    assert spec is not None
    return spec, kind_of(f, spec)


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
    """
    Convert a ROS value back to the setting's value (undoing the ``None`` stand-ins).

    A mapping setting is parsed from its YAML text; a bad one raises ``ValueError`` naming it.
    """
    if spec.kind == "mapping":
        return _mapping(spec.name, value)
    none_as = spec.spec.none_as
    if none_as is not None and spec.spec.optional:
        if spec.kind == "int" and isinstance(value, int) and value <= none_as:
            return None
        if spec.kind == "float" and isinstance(value, (int, float)) and value <= none_as:
            return None
    if spec.kind == "float" and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def to_ros_value(spec: ParamSpec, value: Any) -> Any:
    """Convert a setting's value to its ROS parameter value (the inverse of :func:`to_field`)."""
    if spec.kind == "mapping":
        return yaml.safe_dump(value, default_flow_style=True).strip() if value else ""
    if value is None:
        return spec.spec.none_as
    if spec.kind == "float":
        return float(value)
    return value


def _mapping(name: str, text: Any) -> Dict[str, Any]:
    """Parse the YAML mapping of a mapping parameter (empty text: no entries)."""
    if not isinstance(text, str):
        raise ValueError(f"{name}: must be a YAML mapping in a string, got {text!r}")
    if not text.strip():
        return {}
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ValueError(f"{name}: not a YAML mapping: {exc}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{name}: must be a YAML mapping, got {text!r}")
    return data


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
    text = repr(value)
    if isinstance(value, float) and "e" in text and "." not in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}.0e{exponent}"  # YAML 1.1 (PyYAML) needs the dot to read a float
    return text


def declared_names(specs: Sequence[ParamSpec]) -> Tuple[str, ...]:
    """Return the names of the declared parameters."""
    return tuple(s.name for s in specs)


@dataclass
class ScanInput:
    """Where the laser scanner is (no tf2: its pose on the base is a parameter)."""

    frame_id: str = setting(
        "", "Expected frame_id of scans; others are dropped (empty: accept any)."
    )
    mount_x: float = setting(0.0, "Scanner x on the base (axle midpoint), m.", low=-10.0,
                             high=10.0)
    mount_y: float = setting(0.0, "Scanner y on the base, m.", low=-10.0, high=10.0)
    mount_yaw: float = setting(0.0, "Scanner yaw on the base, rad.", low=-7.0, high=7.0)
    history: float = setting(
        2.0, "Odometry kept to place scans at their stamps, s (older scans are dropped).",
        low=0.1, high=30.0,
    )
    extrapolation: float = setting(
        0.1, "Longest extrapolation of odometry to a scan stamped after it, s.", low=0.0,
        high=1.0,
    )


@dataclass
class MapInput:
    """Where the map is in the planning frame."""

    offset_x: float = setting(0.0, "Map frame x in the planning frame, m.", low=-1e6, high=1e6)
    offset_y: float = setting(0.0, "Map frame y in the planning frame, m.", low=-1e6, high=1e6)
    offset_yaw: float = setting(0.0, "Map frame yaw in the planning frame, rad.", low=-7.0,
                                high=7.0)


@dataclass
class NodeConfig:
    """Node-level settings (see the field metadata)."""

    autostart: bool = setting(
        True,
        "Configure and activate at start-up, as an unmanaged node (ros2 run); false: start "
        "unconfigured and wait for a lifecycle manager (lifecycle_msgs/srv/ChangeState).",
        read_only=True,
    )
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

    scan: ScanInput = setting(description="The laser scanner input.", factory=ScanInput)
    map: MapInput = setting(  # noqa: A003 - the parameters are map.*
        description="The map input.", factory=MapInput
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
    # The planner's nested settings get a section each in the parameter file (by prefix).
    planner = specs_for(PlannerConfig, "planner")
    specs += [replace(s, group=s.name.split(".")[0]) if "." in s.name else s for s in planner]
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
    order = list(GROUP_TITLES)
    return sorted(specs, key=lambda s: order.index(s.group))


PARAMETER_FILE_HEADER = """\
# Parameters of ugv_ps_planner's planner_node (every declared parameter, with its default,
# description and accepted range).
# Load with:
#   ros2 run ugv_ps_planner planner_node --ros-args --params-file <share>/config/planner.yaml
# Read-only parameters (vehicle.*, bounds.*, control_rate, cmd_vel_stamped, base_frame,
# planning_frame, use_sim_time) take effect at start-up; the others can also be changed at
# runtime (invalid values are rejected with the reason).
# Generated by `python -m ugv_ps_planner.ros.planner_node --write-params config/planner.yaml`.
"""


#: Section titles of the parameter file, by parameter group.
GROUP_TITLES = {
    "node": "node",
    "planner": "receding-horizon planner and its NLP",
    "solver": "IPOPT (changes rebuild the NLP; solver.ipopt: any further option, YAML mapping)",
    "tracker": "obstacle tracker",
    "world": "world model (scans and maps in, static structure and movers out)",
    "monitor": "collision monitor on every command (independent of the optimiser)",
    "vehicle": "vehicle (read-only)",
    "workspace": "workspace: a fixed box, the map's extent or a moving window",
    "bounds": "fixed workspace box of the reference point (read-only; see workspace.mode)",
}


def parameter_file() -> str:
    """Render every declared parameter with its default and description as a params file."""
    specs = parameter_specs()
    # The planning frame first: it is the one a user most often has to set.
    specs.sort(key=lambda s: s.name != "planning_frame")
    return render_parameter_file(PARAMETER_FILE_HEADER, specs, GROUP_TITLES)


def build_configs(
    values: Dict[str, Any], specs: Sequence[ParamSpec], box_given: Optional[bool] = None
) -> Tuple[NodeConfig, PlannerConfig, VehicleParams, Optional[Workspace]]:
    """
    Build the settings objects from parameter values; raise ValueError naming a bad one.

    Besides each field's range, the combinations are checked: the route grid and the NLP must
    stay within their stated memory and build-time bounds. The box is None when none was
    given (``box_given``; by default: when every ``bounds.*`` keeps its default): the
    workspace then follows ``workspace.mode`` (with ``fixed``, the default box).
    """
    try:
        groups = group_values(values, specs)
        node = settings_from_mapping(NodeConfig, groups["node"], "node")
        planner = PlannerConfig.from_mapping(
            {**groups["planner"], **groups.get("tracker", {}), **groups.get("solver", {}),
             **groups.get("world", {}), **groups.get("monitor", {}),
             **groups.get("workspace", {})}
        )
        vehicle = VehicleParams(**groups["vehicle"])
        box = Workspace(**groups["bounds"])
        given = box != Workspace() if box_given is None else box_given
        bounds = box if given else None
        mode = planner.workspace.mode
        # Only a fixed box is a route grid as given (windows are sized to the cell bound).
        fixed = mode == "fixed" or (mode == "auto" and bounds is not None)
        check_planner_setup(planner, vehicle, box if fixed else None)
    except (TypeError, ValueError) as exc:
        raise ValueError(str(exc)) from None
    return node, planner, vehicle, bounds


def parameter_values(
    planner: PlannerConfig, vehicle: VehicleParams, workspace: Optional[Workspace]
) -> Dict[str, Any]:
    """
    Return the ROS parameter values that make a node run these settings.

    The inverse of :func:`build_configs` for the planner, vehicle and bounds groups (the node
    group keeps its defaults): what the demo and the fault-injection runs pass to planner_node.
    Without a ``workspace`` box the ``bounds.*`` keep their defaults (no box given).
    """
    sources = {"planner": planner, "solver": planner, "tracker": planner, "world": planner,
               "monitor": planner, "workspace": planner, "vehicle": vehicle,
               "bounds": workspace}
    out: Dict[str, Any] = {}
    for spec in parameter_specs():
        source = sources.get(spec.group)
        if source is None:
            continue  # the node group, or no box
        if spec.group == "vehicle" and spec.field == "v_min":
            out[spec.name] = float(vehicle.speed_min)
            continue
        path = settings_paths(type(source))[spec.field]
        out[spec.name] = to_ros_value(spec, get_setting(source, path))
    return out
