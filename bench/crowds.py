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
Reactive crowds: the planner crosses seeded crowds whose agents avoid each other and it.

    python bench/crowds.py [--runs 200] [--seed 0] [--jobs 2] [--slowdown 1]

Each run (seeded) is a 16 m crossing of a 16 m x 12 m hall with 5-20 social-force agents
(``ugv_ps_planner.sim.crowd``). Agents walk 2-4 random waypoints in a loop at 0.6-1.4 m/s;
some pause at their waypoints (0.5-2 s, then set off in a new direction), some turn back at a
random moment, some cut across the vehicle's corridor, and one in ten does not react to the
vehicle at all. The planner sees the agents as noisy circles within 8 m (a tracker estimates
their velocities). The solver is bounded by iterations and replans are charged to simulated
time (``timing: iterations``): the table is the same on any machine; ``--slowdown K``
emulates a computer K times slower. Reported: success (reached, no contact), contacts while
the vehicle moved and while it stood (an agent walking into it), time over the free-space
minimum time, and the collision monitor's interventions. Results go to
``bench/results/crowds.{md,json}``.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import sys
from typing import Any, Dict, List, Optional, Tuple

from common import machine, markdown_table, pin_numerics, write_results
import numpy as np
from tqdm import tqdm
from ugv_ps_planner.core.datatypes import Goal
from ugv_ps_planner.planning.problem import UGVProblemConfig, UGVTrajectoryOptimizer
from ugv_ps_planner.sim.crowd import Agent, Crowd
from ugv_ps_planner.sim.scenario import parse_scenario
from ugv_ps_planner.sim.simulate import simulate
import yaml

HALL_X, HALL_Y = (1.5, 14.5), (-6.0, 6.0)
VEHICLE = {"radius": 0.35, "v_max": 1.5, "omega_max": 2.0, "accel_max": 1.5, "alpha_max": 3.0}


def agents_of(rng: np.random.Generator) -> List[Agent]:
    """Return one seeded crowd's scripts (see the module docstring)."""
    count = int(rng.integers(5, 21))
    out: List[Agent] = []
    starts: List[Tuple[float, float]] = []
    while len(out) < count:
        if rng.random() < 0.3:  # a cutter: across the vehicle's corridor
            x = float(rng.uniform(*HALL_X))
            side = float(rng.choice([-1.0, 1.0]))
            points = [(x, side * 5.5), (x + float(rng.uniform(-2, 2)), -side * 5.5)]
        else:
            points = [(float(rng.uniform(*HALL_X)), float(rng.uniform(*HALL_Y)))
                      for _ in range(int(rng.integers(2, 5)))]
        first = points[0]
        if math.hypot(first[0], first[1]) < 2.5 or any(
                math.hypot(first[0] - a, first[1] - b) < 0.9 for a, b in starts):
            continue
        starts.append(first)
        out.append(Agent(
            points, speed=float(rng.uniform(0.6, 1.4)), radius=float(rng.uniform(0.22, 0.3)),
            pause=float(rng.uniform(0.5, 2.0)) if rng.random() < 0.4 else 0.0,
            turn_back_at=float(rng.uniform(2.0, 10.0)) if rng.random() < 0.3 else math.inf,
            attentive=bool(rng.random() >= 0.1),
        ))
    return out


def scenario_of(
    seed: int, slowdown: float, settings: Optional[Dict[str, Any]] = None
) -> Dict[str, Any]:
    """Return the scenario mapping of one run (the hall, no static obstacles)."""
    rng = np.random.default_rng(10_000 + seed)
    goal_y = float(rng.uniform(-2.0, 2.0))
    return {
        "name": f"crowd_{seed}", "vehicle": VEHICLE,
        "start": {"x": 0.0, "y": 0.0, "yaw": 0.0}, "goal": {"x": 16.0, "y": goal_y, "yaw": 0.0},
        "obstacles": [], "sensing_range": 8.0, "time_limit": 60.0, "seed": seed,
        "noise": {"obstacle_pos": 0.02},
        "planner": {"timing": "iterations", "slowdown": slowdown, "yaw_tolerance": math.inf,
                    **(settings or {})},
    }


def free_time(scenario: Any) -> float:
    """Return the minimum time of the crossing without agents (one solve)."""
    opt = UGVTrajectoryOptimizer(scenario.vehicle, UGVProblemConfig(objective="time"))
    goal = Goal(scenario.goal.x, scenario.goal.y, 0.0)
    sol = opt.solve(scenario.start, goal, [], free_heading=True)
    return float(sol.tf)


def run(task: Tuple[int, float, Dict[str, Any]]) -> Dict[str, Any]:
    """Simulate one seeded crowd; return its row."""
    seed, slowdown, settings = task
    rng = np.random.default_rng(seed)
    scenario = parse_scenario(scenario_of(seed, slowdown, settings), f"<crowd {seed}>")
    agents = agents_of(rng)
    crowd = Crowd(agents, scenario.vehicle.radius)
    m = simulate(scenario, crowd=crowd).metrics
    t_free = free_time(scenario)
    reached = bool(m["reached"]) and not m["collided"]
    return {
        "seed": seed, "agents": len(agents), "reached": bool(m["reached"]),
        "success": reached, "collisions_moving": int(m["collisions_moving"]),
        "collisions_stopped": int(m["collisions_stopped"]),
        "min_clearance": float(m["min_clearance"]), "time": m["time_to_goal"],
        "free_time": t_free,
        "time_ratio": (m["time_to_goal"] / t_free) if m["time_to_goal"] else None,
        "fallbacks": int(m["fallbacks"]), "evasions": int(m["evasions"]),
        "replans": int(m["replans"]),
        "monitor_slowdowns": int(m["monitor_slowdowns"]),
        "monitor_stops": int(m["monitor_stops"]),
        "monitor_late_stops": int(m.get("monitor_late_stops", 0)),
        "standing_slowdowns": int(m["standing_slowdowns"]),
    }


def parse_settings(items: List[str]) -> Dict[str, Any]:
    """Return ``NAME=VALUE`` items as a nested settings mapping (values read as YAML)."""
    out: Dict[str, Any] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise SystemExit(f"error: --set {item!r}: expected NAME=VALUE")
        *groups, key = name.strip().split(".")  # tracker.reach_accel: the scenario's nesting
        block = out
        for group in groups:
            block = block.setdefault(group, {})
        block[key] = yaml.safe_load(value)
    return out


def main(argv: List[str]) -> int:
    """Run the crowds and write the tables."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--slowdown", type=float, default=1.0)
    parser.add_argument("--name", default="crowds")
    parser.add_argument(
        "--set", action="append", default=[], metavar="NAME=VALUE",
        help="a planner setting for every run, e.g. tracker.reach_accel=0 (repeatable)")
    args = parser.parse_args(argv)
    pin_numerics("iterations")  # every crowd runs in iterations timing
    settings = parse_settings(args.set)
    try:
        parse_scenario(scenario_of(args.seed, args.slowdown, settings), "--set")
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    tasks = [(args.seed + k, args.slowdown, settings) for k in range(args.runs)]
    with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
        rows = list(tqdm(pool.imap(run, tasks), total=len(tasks), unit="run",
                         file=sys.stderr, dynamic_ncols=True))
    n = len(rows)
    ratios = [r["time_ratio"] for r in rows if r["success"] and r["time_ratio"]]
    summary = {
        "runs": n, "success_pct": 100.0 * sum(r["success"] for r in rows) / n,
        "runs_with_contact_moving": sum(r["collisions_moving"] > 0 for r in rows),
        "runs_with_contact_stopped": sum(r["collisions_stopped"] > 0 for r in rows),
        "time_ratio_median": float(np.median(ratios)) if ratios else None,
        "time_ratio_p90": float(np.percentile(ratios, 90)) if ratios else None,
        "monitor_slowdowns": sum(r["monitor_slowdowns"] for r in rows),
        "monitor_stops": sum(r["monitor_stops"] for r in rows),
        "monitor_late_stops": sum(r.get("monitor_late_stops", 0) for r in rows),
        "evasions": sum(r["evasions"] for r in rows),
        "fallback_pct": 100.0 * sum(r["fallbacks"] for r in rows)
        / max(sum(r["replans"] for r in rows), 1),
    }
    table = markdown_table(
        ["runs", "success", "runs with contact while moving", "runs with contact while stopped",
         "time / free-space minimum (median, p90)", "fallbacks % of replans",
         "monitor slowdowns / stops", "evasions"],
        [[n, f"{summary['success_pct']:.1f} %", summary["runs_with_contact_moving"],
          summary["runs_with_contact_stopped"],
          f"{summary['time_ratio_median']:.2f}, {summary['time_ratio_p90']:.2f}"
          if ratios else "-", f"{summary['fallback_pct']:.1f}",
          f"{summary['monitor_slowdowns']} / {summary['monitor_stops']}",
          summary["evasions"]]])
    bad = [r for r in rows if not r["success"]]
    failures = markdown_table(
        ["seed", "agents", "reached", "contact moving", "contact stopped", "min clearance m"],
        [[r["seed"], r["agents"], r["reached"], r["collisions_moving"],
          r["collisions_stopped"], f"{r['min_clearance']:.3f}"] for r in bad]) if bad else \
        "none"
    info = machine()
    text = "\n".join([
        "# Reactive crowds", "", f"Machine: {info}; {args.jobs} worker processes", "",
        f"Command: `python bench/crowds.py --runs {args.runs} --seed {args.seed} --jobs "
        f"{args.jobs} --slowdown {args.slowdown:g}"
        + "".join(f" --set {item}" for item in args.set) + "`", "",
        "Timing: iterations (each replan charged iterations x iteration_cost of simulated "
        "time, slowdown "
        f"{args.slowdown:g}): the same verdicts on any machine.", "",
        "## Summary", "", table, "", "## Runs that failed", "", failures, ""])
    write_results(args.name, text, {"machine": info, "args": vars(args), "summary": summary,
                                    "rows": rows})
    print(text)
    return 0 if summary["runs_with_contact_moving"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
