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
map_server map files: a YAML description and its image (PGM, PNG), read into an occupancy grid.

:func:`load_map` reads the YAML keys map_server reads (``image`` relative to the YAML file,
``resolution``, ``origin``, ``negate``, ``occupied_thresh``, ``free_thresh``, ``mode``
``trinary``/``scale``/``raw``), reads the image with Pillow, and returns the
:class:`~ugv_ps_planner.perception.occupancy.OccupancyGrid` map_server would publish (row 0 at
the bottom, ``-1`` unknown). Every error names the file and the field.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict

import numpy as np
import yaml

from ..perception.occupancy import check_grid, OccupancyGrid

MAP_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")


class MapError(ValueError):
    """A map file that cannot be used (the message names the file and the field)."""


def load_map(path: str) -> OccupancyGrid:
    """Read a map_server YAML file and its image into an occupancy grid."""
    where = str(path)
    try:
        meta = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise MapError(f"{where}: cannot read the map YAML: {exc}") from None
    if not isinstance(meta, dict):
        raise MapError(f"{where}: must be a mapping with keys {', '.join(MAP_KEYS)}")
    unknown = sorted(set(meta) - set(MAP_KEYS))
    if unknown:
        raise MapError(f"{where}: unknown key(s) {', '.join(unknown)}")
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise MapError(f"{where}: {key}: required")
    resolution = _number(meta, "resolution", where)
    origin = meta["origin"]
    if not (isinstance(origin, list) and len(origin) == 3):
        raise MapError(f"{where}: origin: must be [x, y, yaw]")
    origin_t = tuple(_number({"origin": v}, "origin", where) for v in origin)
    occupied = _number(meta, "occupied_thresh", where, 0.65)
    free = _number(meta, "free_thresh", where, 0.25)
    negate = bool(meta.get("negate", 0))
    mode = meta.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise MapError(f"{where}: mode: must be trinary, scale or raw, got {mode!r}")
    image_path = Path(path).parent / str(meta["image"])
    pixels = _read_image(image_path, where)
    data = _occupancy(pixels, negate, occupied, free, mode)
    height, width = pixels.shape
    grid = OccupancyGrid(resolution, width, height, origin_t, data.reshape(-1))  # type: ignore
    reason = check_grid(grid)
    if reason is not None:
        raise MapError(f"{where}: {reason}")
    return grid


def _number(meta: Dict[str, Any], key: str, where: str, default: Any = None) -> float:
    """Return a finite number from ``meta`` (or ``default``), naming the field otherwise."""
    value = meta.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise MapError(f"{where}: {key}: must be a finite number, got {value!r}")
    return float(value)


def _read_image(image_path: Path, where: str) -> np.ndarray:
    """Return the image as a 2-D uint8 array, top row first (as stored)."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(image_path) as img:
            return np.asarray(img.convert("L"), dtype=np.uint8)
    except (OSError, UnidentifiedImageError) as exc:
        raise MapError(f"{where}: image: cannot read {image_path}: {exc}") from None


def _occupancy(
    pixels: np.ndarray, negate: bool, occupied: float, free: float, mode: str
) -> np.ndarray:
    """Return map_server's cell values (bottom row first) from the image pixels."""
    if mode == "raw":
        cells = pixels.astype(np.int8)
    else:
        p = pixels.astype(float) / 255.0 if negate else (255.0 - pixels.astype(float)) / 255.0
        cells = np.full(pixels.shape, -1, dtype=np.int8)
        cells[p > occupied] = 100
        cells[p < free] = 0
        if mode == "scale":
            between = (p >= free) & (p <= occupied)
            scaled = 99.0 * (p - free) / max(occupied - free, 1e-9)
            cells[between] = np.round(scaled[between]).astype(np.int8)
    return np.flipud(cells)
