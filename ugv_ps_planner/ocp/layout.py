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
Named layouts of an NLP's runtime parameter vector.

A :class:`ParameterLayout` names the scalar parameters (``w_effort``, ``target_x``, ...) and
the blocks of repeated slots (``circle`` x 8 of 8 values, ...), so that the problem definition
reads ``layout.scalar(p, "w_effort")`` and the packing code writes ``values["w_effort"]``
instead of keeping index arithmetic by hand. Adding a weight is one more name.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np

from ..core.datatypes import FloatArray


@dataclass(frozen=True)
class ParameterLayout:
    """
    The parameter vector: named scalars first, then each block's slots one after another.

    Attributes
    ----------
    scalars : tuple of str
        Names of the scalar parameters, in order.
    blocks : tuple of (name, slot size, slot count)
        Repeated slot blocks, in order.

    """

    scalars: Tuple[str, ...]
    blocks: Tuple[Tuple[str, int, int], ...] = ()

    @property
    def size(self) -> int:
        """Return the length of the parameter vector."""
        return len(self.scalars) + sum(size * count for _, size, count in self.blocks)

    def index(self, name: str) -> int:
        """Return the position of a scalar parameter."""
        try:
            return self.scalars.index(name)
        except ValueError:
            raise KeyError(f"no scalar parameter {name!r} (have {', '.join(self.scalars)})")

    def scalar(self, p: Any, name: str) -> Any:
        """Return scalar ``name`` of a parameter vector (numeric or symbolic)."""
        return p[self.index(name)]

    def block_start(self, block: str) -> int:
        """Return where block ``block`` starts."""
        start = len(self.scalars)
        for name, size, count in self.blocks:
            if name == block:
                return start
            start += size * count
        raise KeyError(f"no parameter block {block!r}")

    def block_shape(self, block: str) -> Tuple[int, int]:
        """Return ``(slot size, slot count)`` of a block."""
        for name, size, count in self.blocks:
            if name == block:
                return size, count
        raise KeyError(f"no parameter block {block!r}")

    def slot(self, p: Any, block: str, i: int) -> Any:
        """Return the parameters of slot ``i`` of ``block`` (a slice of ``p``)."""
        size, count = self.block_shape(block)
        if not 0 <= i < count:
            raise IndexError(f"{block} slot {i} of {count}")
        start = self.block_start(block) + size * i
        return p[start: start + size]

    def pack(
        self, scalars: Dict[str, float], slots: Dict[str, Sequence[FloatArray]]
    ) -> FloatArray:
        """
        Build a parameter vector from named scalars and every block's slot vectors.

        Every scalar and every slot of every block must be given.
        """
        missing = [n for n in self.scalars if n not in scalars]
        if missing:
            raise ValueError(f"parameters missing: {', '.join(missing)}")
        parts: List[FloatArray] = [np.array([float(scalars[n]) for n in self.scalars])]
        for name, size, count in self.blocks:
            rows = list(slots.get(name, ()))
            if len(rows) != count:
                raise ValueError(f"block {name}: {len(rows)} slots given, {count} expected")
            for row in rows:
                row = np.asarray(row, dtype=float)
                if row.shape != (size,):
                    raise ValueError(f"block {name}: a slot has shape {row.shape}, not ({size},)")
                parts.append(row)
        return np.concatenate(parts)
