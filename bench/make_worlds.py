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
Write the perception scenarios (scenarios/perception/) and the office map they use.

    python bench/make_worlds.py

* ``posts_barn_<seed>.yaml`` -- BARN-like clutter: a few hundred posts of 5-10 cm in a
  20 m x 8 m field (seeded, :func:`~ugv_ps_planner.sim.clutter.post_field`), a 0.25 m vehicle,
  scan-only perception;
* ``office.yaml`` -- a map_server map (``maps/office.yaml`` + PGM) of rooms, a corridor and
  doors, with people walking, scan + map;
* ``office_box.yaml`` -- the office with a box on the floor that is not in the map;
* ``corridor_scan.yaml`` -- the closed-loop corridor, scan-only.

The files are deterministic: the same script writes the same bytes.
"""

from pathlib import Path

import numpy as np
from PIL import Image
from ugv_ps_planner.sim.clutter import FieldSpec, post_field
import yaml

ROOT = Path(__file__).resolve().parents[1] / "scenarios" / "perception"
SCAN = {"beams": 720, "fov": 4.71, "range_max": 10.0, "range_noise": 0.01, "rate": 10.0,
        "mount": [0.1, 0.0, 0.0]}
SMALL = {"radius": 0.25, "v_max": 2.0, "omega_max": 3.0, "accel_max": 3.0, "alpha_max": 6.0}
RES = 0.05
#: Door width, m: the route search keeps radius + margin + 0.1 m from the jambs (0.5 m here).
DOOR = 1.5


def office_map() -> np.ndarray:
    """Return the office's occupancy image (255 free, 0 wall), 30 m x 16 m at 5 cm."""
    w, h = int(30 / RES), int(16 / RES)
    img = np.full((h, w), 255, dtype=np.uint8)
    t = int(0.15 / RES)

    def wall(x0: float, y0: float, x1: float, y1: float) -> None:
        c0, c1 = sorted((int(x0 / RES), int(x1 / RES)))
        r0, r1 = sorted((int(y0 / RES), int(y1 / RES)))
        top = max(h - 1 - (r1 + t), 0)
        img[top:h - r0, max(c0, 0):min(c1 + t, w)] = 0

    wall(0, 0, 30, 0), wall(0, 15.85, 30, 15.85), wall(0, 0, 0, 16), wall(29.85, 0, 29.85, 16)
    # A corridor along y = 7..9 between two rows of rooms, with doors of DOOR metres.
    for y in (7.0, 9.0):
        x = 0.0
        for door in (4.0, 11.0, 18.0, 25.0):
            wall(x, y, door, y)
            x = door + DOOR
        wall(x, y, 30, y)
    for x in (8.0, 15.0, 22.0):
        wall(x, 0, x, 7), wall(x, 9, x, 16)
    return img


def write(name: str, doc: dict) -> None:
    """Write one scenario file."""
    (ROOT / name).write_text(yaml.safe_dump(doc, sort_keys=False, width=100))


def main() -> None:
    """Write every scenario and the map."""
    ROOT.mkdir(parents=True, exist_ok=True)
    maps = ROOT / "maps"
    maps.mkdir(exist_ok=True)
    Image.fromarray(office_map()).save(maps / "office.pgm")
    (maps / "office.yaml").write_text(yaml.safe_dump({
        "image": "office.pgm", "resolution": RES, "origin": [0.0, 0.0, 0.0], "negate": 0,
        "occupied_thresh": 0.65, "free_thresh": 0.196, "mode": "trinary"}, sort_keys=False))
    for seed in (1, 2, 3):
        doc = post_field(seed, FieldSpec(length=20.0, width=8.0, posts=260, gap=0.6),
                         sensing_range=10.0, name=f"posts_barn_{seed}")
        doc.update(vehicle=SMALL, perception="scan", scan=SCAN, version=3)
        write(f"posts_barn_{seed}.yaml", doc)
    people = [
        # Keeps to one side of the corridor (a walker on its centre line, head-on and not
        # giving way, leaves no room in a 1.85 m corridor: see the README's limitations).
        {"name": "walker_corridor", "radius": 0.3,
         "waypoints": [[0.0, 27.0, 7.6], [12.0, 5.0, 7.6], [20.0, 27.0, 7.6]]},
        {"name": "crosser", "radius": 0.3,
         "waypoints": [[0.0, 18.6, 12.0], [4.0, 18.6, 12.0], [8.0, 18.6, 4.0]]},
    ]
    office = {
        "name": "office", "version": 3,
        "description": "A 30 m x 16 m office map (rooms, a corridor, 1.5 m doors) and two "
                       "people; from a room to the room across the corridor.",
        "bounds": {"x": [0.5, 29.5], "y": [0.5, 15.5]},
        "vehicle": SMALL,
        "start": {"x": 2.0, "y": 3.0, "yaw": 1.57},
        "goal": {"x": 26.5, "y": 13.0, "yaw": 0.0},
        "map": "maps/office.yaml", "perception": "scan", "scan": SCAN,
        "obstacles": people, "time_limit": 90.0, "seed": 4,
    }
    write("office.yaml", office)
    box = dict(office, name="office_box",
               description="The office with a box on the floor in the corridor that is not "
                           "in the map: only the scan sees it (1.4 m left beside it).",
               obstacles=[{"name": "box", "polygon": [[13.0, 7.2], [13.8, 7.2], [13.8, 7.6],
                                                      [13.0, 7.6]]}])
    write("office_box.yaml", box)
    corridor = yaml.safe_load((ROOT.parent / "closed_loop" / "corridor.yaml").read_text())
    corridor.update(name="corridor_scan", perception="scan", scan=SCAN, version=3)
    corridor.pop("sensing_range", None)
    corridor.pop("noise", None)
    write("corridor_scan.yaml", corridor)


if __name__ == "__main__":
    main()
