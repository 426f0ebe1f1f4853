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
Perception benchmark: scan-only (and map) worlds, BARN-style score, beside objects mode.

Worlds: ``--fields`` seeded post fields (``--posts`` posts of 5-10 cm in a 20 m x 8 m field,
0.25 m vehicle; :func:`~ugv_ps_planner.sim.clutter.post_field`), plus every scenario in
``scenarios/perception`` (office map, office with an unmapped box, corridor). Each world runs
with ``perception: scan`` (the planner sees only ray-cast scans, and the map if any), with
``perception: objects`` (the obstacles as tracked circles and polygons, the default
``corridor_planes``: posts the slots cannot hold go into a corridor), and as ``slots``
(objects with ``corridor_planes: 0``, every obstacle competing for the NLP's slots, as the
planner ran before corridors). Map worlds have no objects form.

Per run: reached, contact, time to goal, replans, fallbacks (% of replans), replan ms p95, and
the BARN benchmark's score ``success x T_opt / clip(T, 2 T_opt, 8 T_opt)`` (at most 0.5) with
``T_opt`` the length of the shortest grid route keeping the vehicle radius from the true
statics, over ``v_max``.

    python bench/perception.py [--fields 5] [--posts 260] [--jobs 2] [--name perception]
    python bench/closed_loop.py --perception scan [the same options]
"""

from __future__ import annotations

import argparse
from dataclasses import replace
import multiprocessing
import os
from typing import Any, Dict, List, Optional, Tuple

from common import machine, markdown_table, pin_numerics, ROOT, write_results  # noqa: I100
import numpy as np
from ugv_ps_planner.planning.route import GridRouter
from ugv_ps_planner.sim.clutter import barn_score, FieldSpec, post_field
from ugv_ps_planner.sim.scenario import load_scenario, parse_scenario, Scenario
from ugv_ps_planner.sim.simulate import simulate
from ugv_ps_planner.sim.world import World

SCAN = {"beams": 720, "fov": 4.71, "range_max": 10.0, "range_noise": 0.01, "rate": 10.0,
        "mount": [0.1, 0.0, 0.0]}
SMALL = {"radius": 0.25, "v_max": 2.0, "omega_max": 3.0, "accel_max": 3.0, "alpha_max": 6.0}


def worlds(fields: int, posts: int, seed: int) -> List[Tuple[str, Scenario]]:
    """Return the benchmark's worlds: seeded post fields and the perception scenarios."""
    out = []
    for k in range(fields):
        doc = post_field(seed + k, FieldSpec(length=20.0, width=8.0, posts=posts, gap=0.6),
                         sensing_range=10.0, name=f"field_{seed + k}")
        doc.update(vehicle=SMALL, perception="scan", scan=SCAN)
        out.append((doc["name"], parse_scenario(doc, doc["name"])))
    for path in sorted((ROOT / "scenarios" / "perception").glob("*.yaml")):
        sc = load_scenario(str(path))
        out.append((sc.name, sc))
    return out


def optimal_time(scenario: Scenario) -> float:
    """Return the reference path length (grid route on the true statics) over ``v_max``."""
    statics = [o.at_start() for o in scenario.obstacles if not o.moving]
    world = World(scenario.obstacles, scenario.map_grid)
    if world.map_cells is not None:
        statics.append(world.map_cells)
    router = GridRouter(scenario.workspace, 0.1, scenario.vehicle.radius)
    start, goal = scenario.start[:2], (scenario.goal.x, scenario.goal.y)
    route = router.route(start, goal, statics)
    length = route.length if route is not None else float(np.hypot(*(np.array(goal) - start)))
    return length / scenario.vehicle.v_max


def run(task: Tuple[str, Scenario, str, float, str, bool, float]) -> Dict[str, Any]:
    """Run one world in one perception mode and return its row."""
    name, scenario, mode, t_opt, timing, sight, slowdown = task
    monitor = {**scenario.planner.get("monitor", {}), "sight": sight}
    scenario = replace(scenario, planner={**scenario.planner, "timing": timing,
                                          "slowdown": slowdown, "monitor": monitor})
    if mode in ("objects", "slots"):
        # objects: the tracked circles and polygons with the default corridor_planes (the
        # posts go into a corridor when the slots cannot hold them); slots: corridor_planes
        # 0, every obstacle competes for the NLP's slots (the planner before corridors).
        planner = {k: v for k, v in scenario.planner.items() if k != "corridor_planes"}
        if mode == "slots":
            planner["corridor_planes"] = 0
        scenario = replace(scenario, perception="objects", planner=planner)
    m = simulate(scenario).metrics
    reached = bool(m["reached"]) and not m["collided"]
    replans = max(int(m["replans"]), 1)
    return {
        "world": name, "mode": mode, "reached": bool(m["reached"]),
        "collisions": int(m["collisions"]), "min_clearance": float(m["min_clearance"]),
        "time": m["time_to_goal"], "optimal_time": t_opt,
        "score": barn_score(reached, m["time_to_goal"], t_opt),
        "replans": int(m["replans"]), "fallbacks": int(m["fallbacks"]),
        "fallback_pct": 100.0 * int(m["fallbacks"]) / replans,
        "replan_ms_p95": m["solve_ms"]["p95"], "replan_ms_median": m["solve_ms"]["median"],
        "failure_statuses": m["failure_statuses"],
        "sight_limits": int(m["monitor_sight_limits"]), "monitor_stops": int(m["monitor_stops"]),
        "monitor_late_stops": int(m.get("monitor_late_stops", 0)),
    }


def summary(rows: List[Dict[str, Any]], mode: str) -> Dict[str, Any]:
    """Aggregate one mode's rows."""
    mine = [r for r in rows if r["mode"] == mode]
    p95 = [r["replan_ms_p95"] for r in mine if r["replan_ms_p95"] is not None]
    return {
        "mode": mode, "runs": len(mine),
        "reached_pct": 100.0 * np.mean([r["reached"] for r in mine]) if mine else None,
        "runs_with_contact": sum(1 for r in mine if r["collisions"]),
        "fallback_pct": 100.0 * sum(r["fallbacks"] for r in mine)
        / max(sum(r["replans"] for r in mine), 1),
        "replan_ms_p95_median": float(np.median(p95)) if p95 else None,
        "replan_ms_p95_worst": float(np.max(p95)) if p95 else None,
        "barn_score_mean": float(np.mean([r["score"] for r in mine])) if mine else None,
    }


def fmt(value: Optional[float], digits: int = 2) -> str:
    """Format a number or a dash."""
    return "-" if value is None else f"{value:.{digits}f}"


def add_arguments(parser: argparse.ArgumentParser, name: str = "perception") -> None:
    """Add the suite's options (shared with ``closed_loop.py --perception scan``)."""
    parser.add_argument("--fields", type=int, default=5, help="seeded post fields")
    parser.add_argument("--posts", type=int, default=260, help="posts asked per field")
    parser.add_argument("--field-seed", type=int, default=100, help="seed of the first field")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--name", default=name, help="results file stem")
    parser.add_argument(
        "--timing", choices=("wall", "iterations"), default="wall",
        help="solve bound: wall clock (verdicts depend on the load) or reproducible iterations",
    )
    parser.add_argument(
        "--slowdown", type=float, default=1.0, help="emulate a computer this many times slower"
    )
    parser.add_argument(
        "--sight", choices=("on", "off"), default="on",
        help="the collision monitor's speed limit to the seen free space (monitor.sight)",
    )


def main() -> None:
    """Parse the options and run the suite."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    add_arguments(parser)
    run_suite(parser.parse_args())


def run_suite(args: argparse.Namespace) -> None:
    """Run the suite and write bench/results/<name>.{md,json}."""
    pin_numerics(args.timing)
    tasks = []
    for name, sc in worlds(args.fields, args.posts, args.field_seed):
        t_opt = optimal_time(sc)
        sight = args.sight == "on"
        tasks.append((name, sc, "scan", t_opt, args.timing, sight, args.slowdown))
        if sc.map_grid is None:
            for mode in ("objects", "slots"):
                tasks.append((name, sc, mode, t_opt, args.timing, sight, args.slowdown))
    with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
        rows = pool.map(run, tasks, chunksize=1)
    sums = [summary(rows, mode) for mode in ("scan", "objects", "slots")]
    headers = ["mode", "runs", "reached", "runs with contact", "fallbacks % of replans",
               "replan ms p95 (median of worlds, worst)", "BARN score mean"]
    table = markdown_table(headers, [[
        s["mode"], s["runs"], f"{fmt(s['reached_pct'], 1)} %", s["runs_with_contact"],
        fmt(s["fallback_pct"], 1),
        f"{fmt(s['replan_ms_p95_median'], 0)} ({fmt(s['replan_ms_p95_worst'], 0)})",
        fmt(s["barn_score_mean"], 3)] for s in sums])
    per_world = markdown_table(
        ["world", "mode", "reached", "contact", "min clearance m", "time s", "T_opt s", "score",
         "fallbacks %", "replan ms p95", "sight limits", "monitor stops"],
        [[r["world"], r["mode"], "yes" if r["reached"] else "no", r["collisions"],
          fmt(r["min_clearance"], 3), fmt(r["time"], 1), fmt(r["optimal_time"], 1),
          fmt(r["score"], 3), fmt(r["fallback_pct"], 1), fmt(r["replan_ms_p95"], 0),
          r["sight_limits"], r["monitor_stops"]] for r in rows])
    info = machine()
    text = "\n".join([
        "# Perception benchmark", "",
        f"Machine: {info}; {args.jobs} worker processes", "",
        f"{args.fields} seeded post fields (seeds from {args.field_seed}, {args.posts} posts "
        "asked, "
        "5-10 cm, gap >= 0.6 m, 20 m x 8 m, 0.25 m vehicle at 2 m/s) and the scenarios in "
        "scenarios/perception. scan: the planner sees only ray-cast scans (720 beams, 10 m, "
        "1 cm noise) and the map if any; objects: the obstacles as tracked circles and polygons "
        "(the simulator's position noise), with the default corridor_planes; slots: the same "
        "with corridor_planes 0, every obstacle in the NLP's slots (map worlds have no "
        "objects form). BARN score: success x T_opt / clip(T, 2 T_opt, 8 T_opt), T_opt = "
        "grid route length / v_max (at most 0.5).", "",
        "Command: `python bench/perception.py " + " ".join(
            f"--{k.replace('_', '-')} {v}" for k, v in vars(args).items()
            if k in ("fields", "posts", "field_seed", "jobs", "name", "timing", "sight",
                     "slowdown")) + "`",
        "",
        f"Timing: {args.timing}, slowdown {args.slowdown:g}" + (
            " (each replan charged iterations x iteration_cost of simulated time: the same "
            "verdicts on any machine; replan ms are modelled)" if args.timing == "iterations"
            else " (wall clock: the verdicts depend on the load)"), "",
        "## Summary", "", table, "", "## Per world", "", per_world, ""])
    write_results(args.name, text, {"machine": info, "args": vars(args), "summary": sums,
                                    "rows": rows})


if __name__ == "__main__":
    main()
