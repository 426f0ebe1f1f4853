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
ROS parameters declared from the settings dataclasses, with descriptors, in one loop.

Each parameter comes from a dataclass field (planner, tracker, vehicle, bounds, node). Its
description is the field's entry in the class's numpydoc ``Attributes`` section and its range
comes from :data:`RANGES`; validation is the dataclass's own, so a rejected value comes back
with the dataclass's reason. Optional fields are mapped to plain ROS types: ``check_points`` -1
means automatic, ``vehicle.a_lat`` 0 means no lateral-acceleration limit.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, MISSING
import math
import re
from typing import Any, Dict, List, Tuple, Type

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

#: (low, high) of numeric parameters; others are only checked by their dataclass.
RANGES: Dict[str, Tuple[float, float]] = {
    "nodes": (2, 200),
    "slots": (0, 64),
    "check_points": (-1, 50),
    "replan_period": (0.01, 10.0),
    "solve_budget": (1e-4, 5.0),
    "horizon": (0.5, 120.0),
    "max_free_time": (0.5, 600.0),
    "margin": (0.0, 5.0),
    "goal_tolerance": (0.01, 10.0),
    "yaw_tolerance": (0.01, 3.15),
    "control_authority": (0.1, 1.0),
    "command_latency": (0.0, 2.0),
    "control_rate": (1.0, 200.0),
    "odom_timeout": (0.01, 10.0),
    "diagnostics_period": (0.05, 60.0),
    "plan_points": (2, 1000),
    "vehicle.radius": (0.01, 20.0),
    "vehicle.v_max": (0.01, 100.0),
    "vehicle.omega_max": (0.01, 100.0),
    "vehicle.accel_max": (0.01, 100.0),
    "vehicle.alpha_max": (0.01, 100.0),
    "vehicle.offset_d": (0.0, 10.0),
    "vehicle.a_lat": (0.0, 100.0),
    "vehicle.v_min": (-100.0, 0.0),
}


@dataclass(frozen=True)
class ParamSpec:
    """One ROS parameter: its name, default, description, and the dataclass field it sets."""

    name: str
    default: Any
    description: str
    group: str
    field: str
    read_only: bool = False


def field_docs(cls: Type) -> Dict[str, str]:
    """Descriptions of a dataclass's fields from its numpydoc ``Attributes`` section."""
    doc = cls.__doc__ or ""
    docs: Dict[str, str] = {}
    in_attrs = False
    names: List[str] = []
    for line in doc.splitlines():
        stripped = line.strip()
        if stripped == "Attributes":
            in_attrs = True
            continue
        if not in_attrs or set(stripped) <= {"-"} and stripped:
            continue
        match = re.match(r"^(\s*)([A-Za-z_][\w, ]*?)\s*:\s*\S.*$", line)
        if match and len(match.group(1)) <= 4:
            names = [n.strip() for n in match.group(2).split(",")]
            for n in names:
                docs[n] = ""
            continue
        if stripped and names:
            for n in names:
                docs[n] = (docs[n] + " " + stripped).strip()
    return docs


def _ros_default(group: str, name: str, value: Any) -> Any:
    """Map an Optional/None default to its ROS stand-in."""
    if name == "check_points" and value is None:
        return -1
    if group == "vehicle" and name == "a_lat" and value is None:
        return 0.0
    if group == "vehicle" and name == "v_min" and value is None:
        return -1.0  # placeholder: replaced by -v_max in vehicle_specs
    if (
        isinstance(value, int)
        and not isinstance(value, bool)
        and group != "planner"
        and name not in ("slots", "nodes")
    ):
        return float(value) if name not in ("plan_points",) else value
    return value


def specs_for(
    cls: Type,
    group: str,
    prefix: str = "",
    read_only: bool = False,
    skip: Tuple[str, ...] = (),
    instance: Any = None,
) -> List[ParamSpec]:
    """Parameter specs for every scalar field of ``cls`` (defaults from ``instance`` if given)."""
    docs = field_docs(cls)
    out = []
    for f in fields(cls):
        if f.name in skip or f.name.isupper():
            continue
        if instance is not None:
            value = getattr(instance, f.name)
        elif f.default is not MISSING:
            value = f.default
        else:
            continue
        if not isinstance(value, (bool, int, float, str)) and value is not None:
            continue
        out.append(
            ParamSpec(
                prefix + f.name,
                _ros_default(group, f.name, value),
                docs.get(f.name, f.name),
                group,
                f.name,
                read_only,
            )
        )
    return out


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """Return the ROS descriptor of a spec: description, range, read-only flag."""
    d = ParameterDescriptor(description=spec.description, read_only=spec.read_only)
    bounds = RANGES.get(spec.name)
    if bounds is not None and not isinstance(spec.default, bool):
        if isinstance(spec.default, int):
            d.integer_range = [
                IntegerRange(from_value=int(bounds[0]), to_value=int(bounds[1]), step=1)
            ]
        elif isinstance(spec.default, float) and math.isfinite(spec.default):
            d.floating_point_range = [
                FloatingPointRange(
                    from_value=float(bounds[0]), to_value=float(bounds[1]), step=0.0
                )
            ]
    return d


def to_field(spec: ParamSpec, value: Any) -> Any:
    """Convert a ROS value back to the dataclass field value (undoing the Optional stand-ins)."""
    if spec.field == "check_points":
        return None if int(value) < 0 else int(value)
    if spec.group == "vehicle" and spec.field == "a_lat":
        return None if float(value) <= 0.0 else float(value)
    if isinstance(spec.default, float) and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value
