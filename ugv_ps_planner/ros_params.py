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

from dataclasses import dataclass
import math
from typing import Any, Dict, List, Sequence, Tuple, Type

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from .settings import iter_settings, range_text, Spec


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
