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
Global-path following: long routes through map-less post fields, given as a global path.

    python bench/global_path.py [--seeds 0 1 2] [--length 200] [--workspace window|fixed]

Each world (seeded) is a winding path of ``--length`` metres (a sine of 6 m amplitude) through a
field of posts scattered around it, with a post put *on* the path every 25 m (what a global
planner's map did not have: the planner must bypass it locally). The planner is given the path
(scenario ``route:``), senses obstacles within 10 m, and must reach the end. Reported per world:
reached, collisions, time, the largest backwards step of the progress along the path (progress
is monotone except for bypasses), the largest deviation from the path, bypasses. The solver is
bounded by iterations and replans are charged to simulated time (``--timing iterations``, the
default), so the table does not depend on the machine. The worlds give no ``bounds`` by default:
the planner's workspace is a window that moves along the path (``--workspace fixed`` gives the
box round the whole route instead). Results go to ``bench/results/global_path.md``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
import sys
from typing import Any, Dict, List

from common import pin_numerics
import numpy as np
from tqdm import tqdm
from ugv_ps_planner.planning.guide import GuidePath, project
from ugv_ps_planner.sim.scenario import parse_scenario
from ugv_ps_planner.sim.simulate import make_planner, simulate

RESULTS = Path(__file__).resolve().parent / "results"
AMPLITUDE, PERIOD = 6.0, 60.0


def path_y(x: np.ndarray) -> np.ndarray:
    """Return the path's centre line at ``x``."""
    return AMPLITUDE * np.sin(2.0 * math.pi * x / PERIOD)


def world(
    seed: int, length: float, timing: str = "iterations", workspace: str = "window"
) -> Dict[str, Any]:
    """Return the scenario mapping of one seeded world, boxed when ``workspace`` is fixed."""
    rng = np.random.default_rng(seed)
    xs = np.linspace(0.0, length, int(length / 2.0) + 1)
    route = np.column_stack([xs, path_y(xs)])
    posts: List[List[float]] = []
    for x in np.arange(25.0, length - 10.0, 25.0):  # on the path
        posts.append([float(x), float(path_y(np.array([x]))[0]), 0.4])
    tries = 0
    while len(posts) < int(length * 0.6) and tries < 20000:
        tries += 1
        x = rng.uniform(8.0, length - 8.0)
        y = float(path_y(np.array([x]))[0]) + rng.uniform(-7.0, 7.0)
        r = rng.uniform(0.15, 0.5)
        if all(math.hypot(x - a, y - b) - r - c > 1.6 for a, b, c in posts):
            posts.append([round(x, 3), round(y, 3), round(r, 3)])
    end = route[-1]
    box = {"x": [-5.0, length + 5.0], "y": [-AMPLITUDE - 10.0, AMPLITUDE + 10.0]}
    return {
        "name": f"global_path_{seed}",
        "bounds": box if workspace == "fixed" else None,
        "start": {"x": 0.0, "y": 0.0, "yaw": math.atan2(AMPLITUDE * 2 * math.pi / PERIOD, 1)},
        "goal": {"x": float(end[0]), "y": float(end[1]), "yaw": 0.0},
        "route": route.round(3).tolist(),
        "obstacles": [{"x": x, "y": y, "radius": r} for x, y, r in posts],
        "sensing_range": 10.0,
        "time_limit": length / 1.0 + 30.0,
        "seed": seed,
        "planner": {"yaw_tolerance": math.inf, "timing": timing},
    }


def run_world(seed: int, length: float, timing: str, workspace: str) -> Dict[str, Any]:
    """Simulate one world; return its row."""
    scenario = parse_scenario(world(seed, length, timing, workspace), f"<global_path {seed}>")
    planner = make_planner("ps", scenario)
    result = simulate(scenario, planner)
    m = result.metrics
    traj = m["trajectory"]
    guide = GuidePath(scenario.route)
    progress, worst_back, deviation = 0.0, 0.0, 0.0
    best = 0.0
    for x, y in zip(traj["x"], traj["y"]):
        s, _, d = project(guide.points, guide.arc, np.array([x, y]), progress - 2.0,
                          progress + 30.0)
        worst_back = max(worst_back, best - s)
        best = max(best, s)
        progress = best
        deviation = max(deviation, d)
    bypasses = planner.guide.bypasses if planner.guide is not None else 0
    return {
        "world": scenario.name, "length_m": round(guide.length, 1),
        "posts": len(scenario.obstacles), "reached": m["reached"],
        "collisions": m["collisions"], "time_s": m["time_to_goal"],
        "progress_m": round(best, 1), "max_back_m": round(worst_back, 2),
        "max_deviation_m": round(deviation, 2), "bypasses": bypasses,
        "fallbacks": m["fallbacks"], "replans": m["replans"],
        "workspace_moves": m["workspace_moves"],
    }


def main(argv: List[str]) -> int:
    """Run the worlds and write the table."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--length", type=float, default=200.0)
    parser.add_argument("--name", default="global_path")
    parser.add_argument(
        "--timing", choices=("wall", "iterations"), default="iterations",
        help="solve bound: reproducible iteration counts (default) or wall clock",
    )
    parser.add_argument(
        "--workspace", choices=("window", "fixed"), default="window",
        help="no bounds (a window moving along the path, default) or a box round the route",
    )
    args = parser.parse_args(argv)
    pin_numerics(args.timing)
    rows = []
    for seed in tqdm(args.seeds, unit="world", file=sys.stderr, dynamic_ncols=True):
        row = run_world(seed, args.length, args.timing, args.workspace)
        tqdm.write(str(row), file=sys.stdout)
        rows.append(row)
    keys = list(rows[0])
    lines = [f"# Global-path following (`python bench/global_path.py --seeds "
             f"{' '.join(map(str, args.seeds))} --length {args.length:g} --timing "
             f"{args.timing} --workspace {args.workspace}`)", "",
             "Timing `iterations`: each replan is charged iterations x iteration_cost of "
             "simulated time, so the table is the same on any machine.", "",
             "| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    lines += ["| " + " | ".join(str(r[k]) for k in keys) + " |" for r in rows]
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / f"{args.name}.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    ok = all(r["reached"] and r["collisions"] == 0 for r in rows)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
