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
Settings fields with their description, unit and range in the field metadata.

Every configuration dataclass (vehicle, planner, tracker, node, ...) declares its fields with
:func:`setting`. The metadata is the single source of what a knob means and which values it
takes: :func:`validate_settings` checks an instance against it (the message names the field),
the ROS layer declares parameters with the same description and range, and the parameter file
is generated from it. Nothing is parsed from docstrings.
"""

from __future__ import annotations

from dataclasses import dataclass, Field, field, fields, is_dataclass, MISSING
import math
from typing import Any, Callable, Dict, Iterator, Mapping, Optional, Sequence, Tuple

from .validation import check_integer, check_number

#: Metadata key of a field's :class:`Spec`.
SPEC = "ugv_ps_planner.spec"


@dataclass(frozen=True)
class Spec:
    """
    What a settings field means and which values it accepts.

    Attributes
    ----------
    description : str
        One sentence, with the unit, as it appears in ROS descriptors and the parameter file.
    low, high : float, optional
        Inclusive range of a number (``low`` is exclusive with ``strict``).
    strict : bool
        Exclude ``low`` itself.
    finite : bool
        Reject infinities (NaN is always rejected).
    kind : str, optional
        ``"int"``, ``"float"``, ``"bool"`` or ``"str"``; inferred from the default when omitted
        (needed when the default is ``None``).
    optional : bool
        ``None`` is a valid value (e.g. "automatic" or "no limit").
    none_as : object
        The stand-in of ``None`` where a plain value is needed (a ROS parameter).
    choices : tuple
        The accepted values of a string setting.
    read_only : bool
        Only taken at start-up by the ROS node.
    rebuild : bool
        A change needs the NLP rebuilt.
    flatten : bool
        For nested settings: their fields are named without this field's prefix (the
        planner's ``problem`` block: ``nodes``, not ``problem.nodes``).

    """

    description: str
    low: Optional[float] = None
    high: Optional[float] = None
    strict: bool = False
    finite: bool = True
    kind: Optional[str] = None
    optional: bool = False
    none_as: Any = None
    choices: Tuple[str, ...] = ()
    read_only: bool = False
    rebuild: bool = False
    flatten: bool = False


def setting(
    default: Any = MISSING,
    description: str = "",
    *,
    factory: Optional[Callable[[], Any]] = None,
    **spec: Any,
) -> Any:
    """
    Declare a dataclass field with its :class:`Spec` (see the module docstring).

    ``factory`` gives a ``default_factory`` (nested settings); ``spec`` holds the
    :class:`Spec` fields other than the description.
    """
    metadata = {SPEC: Spec(description, **spec)}
    if factory is not None:
        return field(default_factory=factory, metadata=metadata)
    return field(default=default, metadata=metadata)


def spec_of(f: Field) -> Optional[Spec]:
    """Return the :class:`Spec` of a dataclass field, or None when it has none."""
    return f.metadata.get(SPEC)


def default_of(f: Field) -> Any:
    """Return the default value of a field (calling its factory), or MISSING."""
    if f.default is not MISSING:
        return f.default
    if f.default_factory is not MISSING:  # type: ignore[misc]
        return f.default_factory()  # type: ignore[misc]
    return MISSING


def kind_of(f: Field, spec: Spec) -> str:
    """
    Return the value kind of a field.

    One of ``int``, ``float``, ``bool``, ``str``, ``mapping`` (a dict of option names to
    scalars) or ``nested`` (settings inside settings).
    """
    if spec.kind is not None:
        return spec.kind
    default = default_of(f)
    if is_dataclass(default):
        return "nested"
    if isinstance(default, dict):
        return "mapping"
    if isinstance(default, bool):
        return "bool"
    if isinstance(default, int):
        return "int"
    if isinstance(default, float):
        return "float"
    if isinstance(default, str):
        return "str"
    raise TypeError(f"setting {f.name}: give kind= for a default of {default!r}")


def check_value(name: str, value: Any, spec: Spec, kind: str) -> Any:
    """
    Check one value against its spec; return it normalised (ints accepted for floats).

    Raises ``ValueError`` naming ``name``.
    """
    if value is None:
        if spec.optional:
            return None
        raise ValueError(f"{name}: a value is required, got None")
    if kind == "bool":
        if not isinstance(value, bool):
            raise ValueError(f"{name}: must be true or false, got {value!r}")
        return value
    if kind == "vector":  # checked by its class (not a ROS parameter)
        return value
    if kind == "mapping":
        if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
            raise ValueError(f"{name}: must be a mapping of option names to values, got {value!r}")
        for key, item in value.items():
            if isinstance(item, float) and not math.isfinite(item):
                raise ValueError(f"{name}.{key}: must be finite, got {item!r}")
            if not isinstance(item, (bool, int, float, str)):
                raise ValueError(f"{name}.{key}: must be a number, a string or a boolean")
        return dict(value)
    if kind == "str":
        if not isinstance(value, str):
            raise ValueError(f"{name}: must be a string, got {value!r}")
        if spec.choices and value not in spec.choices:
            raise ValueError(f"{name}: must be one of {', '.join(spec.choices)}, got {value!r}")
        return value
    low = None if spec.low is None else spec.low
    high = None if spec.high is None else spec.high
    if kind == "int":
        check_integer(
            name,
            value,
            None if low is None else int(math.ceil(low + (1 if spec.strict else 0))),
            None if high is None else int(high),
        )
        return value
    check_number(name, value, low, high, strict=spec.strict, finite=spec.finite)
    return float(value)


def validate_settings(obj: Any, prefix: str = "") -> None:
    """
    Check every field of a settings dataclass that has a :class:`Spec`.

    Values are normalised in place (an int given for a float becomes a float). Nested settings
    are validated with their own prefix. Raises ``ValueError`` naming the first bad field.
    """
    for f in fields(obj):
        spec = spec_of(f)
        if spec is None:
            continue
        name = prefix + f.name
        value = getattr(obj, f.name)
        kind = kind_of(f, spec)
        if kind == "nested":
            if not is_dataclass(value) or type(value) is not type(default_of(f)):
                raise ValueError(f"{name}: must be a {type(default_of(f)).__name__}")
            validate_settings(value, prefix if spec.flatten else name + ".")
            continue
        normalised = check_value(name, value, spec, kind)
        if type(normalised) is not type(value):
            object.__setattr__(obj, f.name, normalised)


def iter_settings(cls: type, prefix: str = "") -> Iterator[Tuple[str, Field, Spec, str]]:
    """Yield ``(dotted name, field, spec, kind)`` of every scalar setting (nested: flattened)."""
    for f in fields(cls):
        spec = spec_of(f)
        if spec is None:
            continue
        kind = kind_of(f, spec)
        if kind == "nested":
            inner = prefix if spec.flatten else prefix + f.name + "."
            yield from iter_settings(type(default_of(f)), inner)
        else:
            yield prefix + f.name, f, spec, kind


def settings_paths(cls: type) -> Dict[str, Tuple[str, ...]]:
    """Map every setting's public (dotted) name to its attribute path in the object tree."""
    out: Dict[str, Tuple[str, ...]] = {}

    def walk(klass: type, prefix: str, path: Tuple[str, ...]) -> None:
        for f in fields(klass):
            spec = spec_of(f)
            if spec is None:
                continue
            if kind_of(f, spec) == "nested":
                inner = prefix if spec.flatten else prefix + f.name + "."
                walk(type(default_of(f)), inner, path + (f.name,))
            else:
                out[prefix + f.name] = path + (f.name,)

    walk(cls, "", ())
    return out


def get_setting(obj: Any, path: Sequence[str]) -> Any:
    """Return the value at an attribute path (see :func:`settings_paths`)."""
    for name in path:
        obj = getattr(obj, name)
    return obj


def settings_from_mapping(cls: type, data: Mapping[str, Any], where: str = "") -> Any:
    """
    Build a settings object from a mapping (a scenario file block, merged values).

    Keys are the public names: flattened nested fields by their own name, other nested
    settings as a nested mapping under their field name (``tracker: {timeout: 2}``) or by
    dotted name (``tracker.timeout``). Unknown keys raise ``ValueError`` naming them and the
    accepted ones.
    """
    values: Dict[str, Any] = {}
    nested: Dict[str, Dict[str, Any]] = {}
    flat_owner: Dict[str, str] = {}
    kinds: Dict[str, Tuple[Field, Spec, str]] = {}
    for f in fields(cls):
        spec = spec_of(f)
        if spec is None:
            continue
        kind = kind_of(f, spec)
        kinds[f.name] = (f, spec, kind)
        if kind == "nested" and spec.flatten:
            for inner in fields(type(default_of(f))):
                if spec_of(inner) is not None:
                    flat_owner[inner.name] = f.name
    for key, value in data.items():
        head, _, rest = str(key).partition(".")
        if head in kinds and kinds[head][2] == "nested":
            if rest:
                nested.setdefault(head, {})[rest] = value
            elif isinstance(value, Mapping):
                nested.setdefault(head, {}).update(value)
            elif is_dataclass(value):
                values[head] = value
            else:
                raise ValueError(f"{where}{key}: must be a mapping")
        elif key in kinds:
            values[key] = value
        elif head in flat_owner or key in flat_owner:
            nested.setdefault(flat_owner[head if head in flat_owner else key], {})[key] = value
        else:
            accepted = sorted(set(kinds) | set(flat_owner))
            raise ValueError(f"{where}{key}: unknown setting (accepted: {', '.join(accepted)})")
    for name, inner in nested.items():
        f, spec, _ = kinds[name]
        # Unset inner fields keep the outer field's default (its factory), not the inner class's.
        base = values.get(name, default_of(f))
        merged = {**settings_to_mapping(base), **inner}
        inner_where = where if spec.flatten else f"{where}{name}."
        values[name] = settings_from_mapping(type(default_of(f)), merged, inner_where)
    try:
        return cls(**values)
    except TypeError as exc:
        raise ValueError(f"{where.rstrip('.') or cls.__name__}: {exc}") from None


def settings_to_mapping(obj: Any) -> Dict[str, Any]:
    """Return a settings object as a mapping that :func:`settings_from_mapping` accepts."""
    out: Dict[str, Any] = {}
    for f in fields(obj):
        value = getattr(obj, f.name)
        spec = spec_of(f)
        if spec is not None and kind_of(f, spec) == "nested":
            inner = settings_to_mapping(value)
            if spec.flatten:
                out.update(inner)
            else:
                out[f.name] = inner
        else:
            out[f.name] = value
    return out


def updated(obj: Any, **changes: Any) -> Any:
    """
    Return a copy of a settings object with changes given by public (flattened) names.

    A mapping given for a nested settings block changes only the fields it names
    (``tracker={"timeout": 2}`` keeps the rest of the tracker block); a mapping-valued setting
    (``solver.ipopt``) is replaced whole, so options can be removed.
    """
    return settings_from_mapping(
        type(obj), merged_mapping(type(obj), settings_to_mapping(obj), changes)
    )


def nested_blocks(cls: type) -> Dict[str, type]:
    """Return ``{public name: settings class}`` of the nested blocks (through flattened ones)."""
    blocks: Dict[str, type] = {}
    for f in fields(cls):
        spec = spec_of(f)
        if spec is None or kind_of(f, spec) != "nested":
            continue
        inner = type(default_of(f))
        if spec.flatten:
            blocks.update(nested_blocks(inner))
        else:
            blocks[f.name] = inner
    return blocks


def merged_mapping(
    cls: type, base: Mapping[str, Any], changes: Mapping[str, Any]
) -> Dict[str, Any]:
    """Return ``base`` with ``changes`` applied, merging the blocks of nested settings."""
    blocks = nested_blocks(cls)
    out = dict(base)
    for key, value in changes.items():
        if key in blocks and isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merged_mapping(blocks[key], out[key], value)
        else:
            out[key] = value
    return out


def describe(cls: type) -> Dict[str, str]:
    """Return ``{name: description with range}`` for every setting of ``cls`` (for docs)."""
    out = {}
    for name, _, spec, _ in iter_settings(cls):
        out[name] = spec.description + range_text(spec)
    return out


def range_text(spec: Spec) -> str:
    """Return the range of a spec as text, e.g. ``" [0, 5]"`` (empty when unbounded)."""
    if spec.choices:
        return f" ({' | '.join(spec.choices)})"
    if spec.low is None and spec.high is None:
        return ""
    low = "-inf" if spec.low is None else f"{spec.low:g}"
    high = "inf" if spec.high is None else f"{spec.high:g}"
    return f" {'(' if spec.strict else '['}{low}, {high}]"
