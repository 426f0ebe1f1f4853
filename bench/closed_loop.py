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
Closed-loop benchmark: the PS planner against two baselines on random and named scenarios.

Random scenarios (seeded) put a start and a goal 25-40 m apart in a 60 x 40 m field with static
posts (``--density`` per 100 m^2 of the corridor between them) and constant-velocity movers
(``--movers``, speeds up to ``--max-speed`` x v_max) timed to cross the straight line while the
vehicle is on it. The vehicle senses 15 m, with odometry and obstacle-position noise and a 30 ms
command latency. A scenario is kept only if its *oracle* exists: the minimum-time open-loop
optimum (N = 30) solved with every obstacle's true future motion known; the discards are counted.
The oracle's time is when that optimum enters the goal tolerances for good, since that is when
the closed loop counts the goal reached. After the runs, every executed path is tried as a further
starting guess for the oracle (see ``refine_oracle``), so a slow local optimum does not flatter
the planners.

Every planner drives every scenario, one after the other in the same worker process: ``ps``
(ours), ``yuan_shim`` (the parametric polynomial replanner of the seed paper) and ``dwa`` (a
dynamic window planner like Nav2's DWB). ``--jobs`` worker processes (default: one per core)
share the scenarios; oracles are computed the same way. Reported per planner: success rate
(goal reached, no contact), collisions, time-to-goal / oracle (median over its successful runs),
and the distribution of planning times.

    python bench/closed_loop.py [--count 200] [--seed 0] [--planners ps,yuan_shim,dwa] [--named]
                                [--jobs 2]
    python bench/closed_loop.py --perception scan [--fields 5] [--posts 260]  (the perception
                                suite: bench/perception.py)
"""

from __future__ import annotations

import argparse
from dataclasses import replace
import math
import multiprocessing
import os
import sys
import time
from typing import Any, Dict, List, Optional, Tuple

from common import (  # noqa: I100
    machine, markdown_table, percentile, pin_numerics, ROOT, write_results,
)
import numpy as np
from tqdm import tqdm
from ugv_ps_planner.core.angles import wrap_angle
from ugv_ps_planner.planning.problem import UGVProblemConfig, UGVTrajectoryOptimizer
from ugv_ps_planner.planning.route import GridRouter
from ugv_ps_planner.registry import PLANNERS
from ugv_ps_planner.sim.scenario import load_scenario, parse_scenario, Scenario
from ugv_ps_planner.sim.simulate import simulate


def random_scenario(seed: int, density: float, movers: int, max_speed: float) -> Dict[str, Any]:
    """Build a seeded random scenario as a YAML-shaped dictionary (validated by the loader)."""
    rng = np.random.default_rng(seed)
    v_max = 3.0
    length = rng.uniform(25.0, 40.0)
    y0, y1 = rng.uniform(-8, 8, size=2)
    start = np.array([0.0, y0])
    goal = np.array([length, y1])
    heading = math.atan2(y1 - y0, length)
    obstacles: List[Dict[str, Any]] = []
    area = length * 16.0
    count = rng.poisson(density * area / 100.0)
    placed: List[tuple] = []
    for _ in range(count * 20):
        if len(placed) >= count:
            break
        x, y = rng.uniform(3.0, length - 3.0), rng.uniform(-16.0, 16.0)
        r = rng.uniform(0.4, 1.5)
        if np.hypot(*(start - [x, y])) < r + 2.5 or np.hypot(*(goal - [x, y])) < r + 2.5:
            continue
        if any(np.hypot(x - a, y - b) < r + c + 1.2 for a, b, c in placed):
            continue
        placed.append((x, y, r))
        obstacles.append(
            {
                "x": round(x, 3),
                "y": round(y, 3),
                "radius": round(r, 3),
                "name": f"post{len(placed)}",
            }
        )
    for k in range(movers):
        for _ in range(50):
            s = rng.uniform(0.25, 0.8)
            cross = start + s * (goal - start)
            t_cross = s * np.hypot(*(goal - start)) / (0.75 * v_max) + rng.uniform(-2.0, 2.0)
            speed = rng.uniform(0.3, max_speed) * v_max
            angle = (
                heading
                + rng.choice([-1, 1]) * rng.uniform(math.pi / 4, 3 * math.pi / 4)
                + rng.choice([0, math.pi])
            )
            vel = speed * np.array([math.cos(angle), math.sin(angle)])
            p0 = cross - vel * max(t_cross, 1.0)
            r = rng.uniform(0.4, 0.9)
            # Not on top of the vehicle early on, and not parked on the goal.
            early = min(np.hypot(*(p0 + vel * t - start)) for t in np.linspace(0, 3, 7))
            if early < r + 3.0:
                continue
            obstacles.append(
                {
                    "x": round(float(p0[0]), 3),
                    "y": round(float(p0[1]), 3),
                    "radius": round(r, 3),
                    "vx": round(float(vel[0]), 3),
                    "vy": round(float(vel[1]), 3),
                    "name": f"mover{k}",
                }
            )
            break
    return {
        "name": f"random_{seed}",
        "bounds": {"x": [-10.0, length + 10.0], "y": [-25.0, 25.0]},
        "start": {"x": 0.0, "y": float(y0), "yaw": float(heading + rng.uniform(-0.5, 0.5))},
        "goal": {
            "x": float(length),
            "y": float(y1),
            "yaw": float(heading + rng.uniform(-0.5, 0.5)),
        },
        "objective": "time_effort",
        "obstacles": obstacles,
        "sensing_range": 15.0,
        "time_limit": 60.0,
        "seed": int(seed),
        "latency": 0.03,
        "noise": {"odom_pos": 0.01, "odom_yaw": 0.005, "obstacle_pos": 0.05},
    }


_ORACLES: Dict[Tuple[int, int, str], UGVTrajectoryOptimizer] = {}


def _optimizer(scenario: Scenario, nodes: int, slots: int, objective: str, w_effort: float):
    """Return the oracle NLP for this size and objective (cached; margin 0, no re-integration)."""
    key = (nodes, slots, objective)
    opt = _ORACLES.get(key)
    if opt is None or opt.vehicle != scenario.vehicle:
        config = UGVProblemConfig(
            nodes=nodes, objective=objective, slots=slots, margin=0.0, w_effort=w_effort,
            verify_integration=False,
        )
        opt = UGVTrajectoryOptimizer(scenario.vehicle, config)
        _ORACLES[key] = opt
    if opt.config.w_effort != w_effort:
        opt.config = replace(opt.config, w_effort=w_effort)
    return opt


def _oracle_problem(scenario: Scenario, nodes: int) -> Tuple[Any, List[Any], Any, int]:
    """Return the minimum-time oracle NLP, its obstacles, the planner settings and slot count."""
    obstacles = scenario.obstacles_at_start()
    slots = max(4, 4 * math.ceil(len(obstacles) / 4))
    config = scenario.planner_config()
    fastest = _optimizer(scenario, nodes, slots, "time", config.problem.w_effort)
    return fastest, obstacles, config, slots


def oracle(scenario: Scenario, nodes: int = 30) -> Optional[float]:
    """
    Minimum-time open-loop optimum with the obstacles' true motion known (None: none found).

    Defined when every obstacle moves at constant velocity from t = 0 and the goal is fixed.
    The minimum-time NLP (objective ``time``, N = 30, margin 0) is solved from two guesses (the
    optimiser's default bent line, and the grid route round the static obstacles that the
    planner also uses); a guess that fails is retried from the planner-objective optimum. The
    best local optimum is the oracle. Returned: the time at which it enters the goal tolerances
    for good (see :func:`reach_time`).
    """
    if scenario.goal_changes or any(
        o.waypoints is not None or o.appear_at > 0 for o in scenario.obstacles
    ):
        return None
    fastest, obstacles, config, slots = _oracle_problem(scenario, nodes)
    args = (scenario.start, scenario.goal, obstacles, scenario.workspace)
    own = _optimizer(scenario, nodes, slots, config.problem.objective, config.problem.w_effort)
    statics = [o for o in obstacles if not o.moving]
    route = GridRouter(scenario.workspace, config.route_resolution).route(
        scenario.start[:2], (scenario.goal.x, scenario.goal.y), statics
    )
    best: Optional[float] = None
    for guess in (None, route.points if route is not None else None):
        sol = fastest.solve(*args, route=guess)
        if not sol.success:
            first = own.solve(*args, route=guess)
            if first.success:
                sol = fastest.solve(*args, warm=first, shift=0.0)
        if sol.success:
            t = reach_time(sol, scenario.goal, config.goal_tolerance, config.yaw_tolerance)
            best = t if best is None else min(best, t)
    return best


def reach_time(sol: Any, goal: Any, tolerance: float, yaw_tolerance: float) -> float:
    """
    First time the open-loop optimum is within the goal tolerances, for good.

    This is what the closed loop measures (the planner declares the goal reached on entering
    the tolerances), so the ratio compares like with like; it is a little below ``tf``.
    """
    times = np.linspace(0.0, sol.tf, 2001)
    states = sol.evaluate(times)[0]
    dist = np.hypot(states[:, 0] - goal.x, states[:, 1] - goal.y)
    yaw = np.abs(wrap_angle(states[:, 2] - goal.yaw))
    inside = (dist <= tolerance) & (yaw <= yaw_tolerance)
    outside = np.nonzero(~inside)[0]
    first = 0 if outside.size == 0 else min(int(outside[-1]) + 1, times.size - 1)
    return float(times[first])


def run_scenario(
    scenario: Scenario, planners: List[str], ref: Optional[float]
) -> List[Dict[str, Any]]:
    """Drive one scenario with every planner in turn; one row per planner."""
    rows = []
    paths = []
    for kind in planners:
        t0 = time.perf_counter()
        result = simulate(scenario, planner_kind=kind)
        m = result.metrics
        ok = bool(m["reached"] and not m["collided"])
        if ok:
            paths.append(result.states[:, :2])
        rows.append(
            {
                "scenario": scenario.name,
                "planner": kind,
                "success": ok,
                "reached": m["reached"],
                "collisions": m["collisions"],
                "collisions_moving": m.get("collisions_moving", m["collisions"]),
                "collisions_stopped": m.get("collisions_stopped", 0),
                "monitor_interventions": m.get("monitor_slowdowns", 0)
                + m.get("monitor_stops", 0),
                "monitor_late_stops": m.get("monitor_late_stops", 0),
                "min_clearance": m["min_clearance"],
                "time_to_goal": m["time_to_goal"],
                "solve_times_ms": [round(v * 1e3, 3) for v in result.solve_times],
                "replans": m["replans"],
                "failures": m["solver_failures"],
                "fallbacks": m["fallbacks"],
                "evasions": m["evasions"],
                "wall_s": time.perf_counter() - t0,
            }
        )
    best = refine_oracle(scenario, ref, paths) if ref is not None else None
    for row in rows:
        row["oracle_first"] = ref
        row["oracle"] = best
        ok = row["success"] and best
        row["ratio"] = (row["time_to_goal"] / best) if ok else None
    return rows


def refine_oracle(scenario: Scenario, ref: float, paths: List[Any], nodes: int = 30) -> float:
    """
    Improve the oracle with the executed paths as further starting guesses.

    A single polynomial solved from a straight or routed guess can settle in a slow local
    optimum (passing a mover on the wrong side); every path a planner actually drove is a guess
    in another homotopy class. The oracle is the best minimum-time optimum found from any of
    them, so it never flatters the planners.
    """
    fastest, obstacles, config, _ = _oracle_problem(scenario, nodes)
    best = ref
    for path in paths:
        step = max(len(path) // 60, 1)
        guess = np.vstack([path[::step], path[-1:]])
        sol = fastest.solve(
            scenario.start, scenario.goal, obstacles, scenario.workspace, route=guess
        )
        if sol.success:
            best = min(
                best, reach_time(sol, scenario.goal, config.goal_tolerance, config.yaw_tolerance)
            )
    return best


#: What forked workers read: (scenarios, planners, oracles), set before the pool starts.
_SUITE: Tuple[List[Scenario], List[str], Dict[str, Optional[float]]] = ([], [], {})


def _run_index(index: int) -> List[Dict[str, Any]]:
    scenarios, planners, oracles = _SUITE
    scenario = scenarios[index]
    return run_scenario(scenario, planners, oracles.get(scenario.name))


def _pool(jobs: int) -> Any:
    """Return a pool of forked workers (they inherit the globals), or None for one job."""
    return multiprocessing.get_context("fork").Pool(jobs) if jobs > 1 else None


def run_all(
    scenarios: List[Scenario],
    planners: List[str],
    oracles: Dict[str, Optional[float]],
    jobs: int = 1,
) -> List[Dict[str, Any]]:
    """Drive every scenario with every planner on ``jobs`` processes; rows in scenario order."""
    global _SUITE
    _SUITE = (scenarios, planners, oracles)
    pool = _pool(jobs)
    results = pool.imap(_run_index, range(len(scenarios))) if pool else map(
        _run_index, range(len(scenarios))
    )
    rows: List[Dict[str, Any]] = []
    # Progress and the estimated time left on stderr (tqdm); one line per scenario above it.
    bar = tqdm(total=len(scenarios), unit="scenario", file=sys.stderr, dynamic_ncols=True)
    try:
        for i, done in enumerate(results):
            rows.extend(done)
            bar.update(1)
            tqdm.write(
                f"[{i + 1}/{len(scenarios)}] {scenarios[i].name}: "
                + ", ".join(
                    f"{r['planner']} {'ok' if r['success'] else 'FAIL'}"
                    + (f" x{r['ratio']:.3f}" if r["ratio"] else "")
                    + (f" C{r['collisions']}" if r["collisions"] else "")
                    for r in done
                ),
                file=sys.stdout,
            )
    finally:
        bar.close()
        if pool:
            pool.close()
            pool.join()
    return rows


#: Generator settings the forked oracle workers read: (density, movers, max_speed).
_GENERATOR: Tuple[float, int, float] = (1.2, 2, 0.6)


def _candidate(seed: int) -> Tuple[Dict[str, Any], Optional[float]]:
    """Generate the scenario of ``seed`` and its oracle (None: invalid, or no oracle)."""
    data = random_scenario(seed, *_GENERATOR)
    try:
        scenario = parse_scenario(data, data["name"])
    except ValueError:
        return data, None
    return data, oracle(scenario)


def generate(
    count: int, first_seed: int, settings: Tuple[float, int, float], jobs: int
) -> Tuple[List[Scenario], Dict[str, Optional[float]], int]:
    """Keep the first ``count`` seeds from ``first_seed`` whose oracle exists; count discards."""
    global _GENERATOR
    _GENERATOR = settings
    scenarios: List[Scenario] = []
    oracles: Dict[str, Optional[float]] = {}
    discarded = 0
    seed = first_seed
    pool = _pool(jobs)
    try:
        while len(scenarios) < count:
            batch = range(seed, seed + max(count - len(scenarios), jobs))
            seed = batch.stop
            found = pool.map(_candidate, batch) if pool else list(map(_candidate, batch))
            for data, ref in found:
                if len(scenarios) >= count:
                    break
                if ref is None:
                    discarded += 1
                    continue
                scenario = parse_scenario(data, data["name"])
                scenarios.append(scenario)
                oracles[scenario.name] = ref
            print(f"generated {len(scenarios)} scenarios ({discarded} discarded)", flush=True)
    finally:
        if pool:
            pool.close()
            pool.join()
    return scenarios, oracles, discarded


def summarise(rows: List[Dict[str, Any]], planners: List[str]) -> List[Dict[str, Any]]:
    """Per-planner aggregates."""
    out = []
    for kind in planners:
        mine = [r for r in rows if r["planner"] == kind]
        ratios = [r["ratio"] for r in mine if r["ratio"] is not None]
        times = [t for r in mine for t in r["solve_times_ms"]]
        out.append(
            {
                "planner": kind,
                "runs": len(mine),
                "success_rate": sum(r["success"] for r in mine) / max(len(mine), 1),
                "runs_with_collision": sum(r["collisions"] > 0 for r in mine),
                "collision_events": sum(r["collisions"] for r in mine),
                "collisions_moving": sum(r.get("collisions_moving", 0) for r in mine),
                "collisions_stopped": sum(r.get("collisions_stopped", 0) for r in mine),
                "monitor_interventions": sum(r.get("monitor_interventions", 0) for r in mine),
                "monitor_late_stops": sum(r.get("monitor_late_stops", 0) for r in mine),
                "not_reached": sum(not r["reached"] for r in mine),
                "ratio_median": float(np.median(ratios)) if ratios else None,
                "ratio_p90": percentile(ratios, 90) if ratios else None,
                "ratio_count": len(ratios),
                "plan_ms_median": float(np.median(times)) if times else None,
                "plan_ms_p95": percentile(times, 95) if times else None,
                "plan_ms_max": float(max(times)) if times else None,
            }
        )
    return out


def fmt(value: Optional[float], digits: int = 3) -> str:
    """Format a number, or a dash for None."""
    return "-" if value is None else f"{value:.{digits}f}"


def main() -> None:
    """Generate, run and report."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--count", type=int, default=200, help="random scenarios to keep")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--density", type=float, default=1.2, help="static posts per 100 m^2")
    parser.add_argument("--movers", type=int, default=2)
    parser.add_argument(
        "--max-speed", type=float, default=0.6, help="mover speed cap as a fraction of v_max"
    )
    parser.add_argument("--planners", default=",".join(PLANNERS))
    parser.add_argument(
        "--named", action="store_true", help="also run every scenario in scenarios/closed_loop"
    )
    parser.add_argument("--name", default="closed_loop", help="results file stem")
    parser.add_argument(
        "--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: cores)"
    )
    parser.add_argument(
        "--timing", choices=("wall", "iterations"), default="wall",
        help="the PS planner's solve bound: wall clock, or reproducible iteration counts",
    )
    parser.add_argument(
        "--slowdown", type=float, default=1.0, help="emulate a computer this many times slower"
    )
    parser.add_argument(
        "--perception", choices=("objects", "scan"), default="objects",
        help="objects: this benchmark; scan: the perception suite (bench/perception.py)",
    )
    known, rest = parser.parse_known_args()
    pin_numerics(known.timing)
    if known.perception == "scan":
        import perception

        scan_parser = argparse.ArgumentParser(prog="closed_loop.py --perception scan")
        perception.add_arguments(scan_parser)
        scan_parser.add_argument("--perception", default="scan")
        perception.run_suite(scan_parser.parse_args(
            rest + [f"--jobs={known.jobs}", f"--timing={known.timing}",
                    f"--slowdown={known.slowdown}"]
            + ([f"--name={known.name}"] if known.name != "closed_loop" else [])))
        return
    args = parser.parse_args()
    planners = [p for p in args.planners.split(",") if p]
    info = machine()
    scenarios, oracles, discarded = generate(
        args.count, args.seed, (args.density, args.movers, args.max_speed), args.jobs
    )
    named: List[Scenario] = []
    if args.named:
        for path in sorted((ROOT / "scenarios" / "closed_loop").glob("*.yaml")):
            sc = load_scenario(str(path))
            named.append(sc)
            oracles[sc.name] = oracle(sc)
    timing = {"timing": args.timing, "slowdown": args.slowdown}
    suite = [replace(sc, planner={**sc.planner, **timing}) for sc in scenarios + named]
    rows = run_all(suite, planners, oracles, args.jobs)
    random_rows = [r for r in rows if r["scenario"].startswith("random_")]
    named_rows = [r for r in rows if not r["scenario"].startswith("random_")]
    summary_random = summarise(random_rows, planners)
    summary_all = summarise(rows, planners)
    headers = [
        "planner",
        "success",
        "runs with collision (events)",
        "not reached",
        "time / oracle median (p90, n)",
        "plan ms median",
        "plan ms p95",
        "plan ms max",
    ]

    def table(summary: List[Dict[str, Any]]) -> str:
        return markdown_table(
            headers,
            [
                [
                    s["planner"],
                    f"{100 * s['success_rate']:.1f} % of {s['runs']}",
                    f"{s['runs_with_collision']} ({s['collision_events']})",
                    s["not_reached"],
                    f"{fmt(s['ratio_median'])} ({fmt(s['ratio_p90'])}, {s['ratio_count']})",
                    fmt(s["plan_ms_median"], 1),
                    fmt(s["plan_ms_p95"], 1),
                    fmt(s["plan_ms_max"], 1),
                ]
                for s in summary
            ],
        )

    md = [
        "# Closed-loop benchmark",
        "",
        f"Machine: {info}; {args.jobs} worker processes",
        "",
        f"PS planner timing: {args.timing}, slowdown {args.slowdown:g}"
        + (" (iterations: each solve capped at budget / (iteration_cost x slowdown) IPOPT "
           "iterations, where the budget is solve_budget stretched to min_solve_iterations; "
           "each replan's iterations are charged to simulated time, and no replan starts "
           "before the last one is done; the verdicts do not depend on the machine's load)"
           if args.timing == "iterations" else " (wall clock: the verdicts depend on the load)")
        + ". Collisions while moving / while stopped, and the collision monitor's "
        "interventions, are in the JSON rows and summary.",
        "",
        f"{len(scenarios)} random scenarios (seeds from {args.seed}, density {args.density} "
        "posts / 100 m^2, "
        f"{args.movers} movers up to {args.max_speed} v_max; {discarded} generated scenarios "
        "discarded because "
        "their oracle does not exist)"
        + (f" plus {len(named)} named scenarios" if named else "")
        + ".",
        "Success = goal reached without contact. Time / oracle: executed time-to-goal over the "
        "time at which the minimum-time open-loop",
        "optimum (N = 30, obstacles' future known; best of several starting guesses, the "
        "executed paths included) enters the same goal tolerances "
        "(median over the planner's own successful runs).",
        "",
        "## Random scenarios",
        "",
        table(summary_random),
    ]
    if named:
        md += [
            "",
            "## Random and named scenarios together",
            "",
            table(summary_all),
            "",
            "## Named scenarios",
            "",
        ]
        md.append(
            markdown_table(
                ["scenario"] + planners,
                [
                    [sc.name]
                    + [
                        next(
                            (
                                "ok"
                                if r["success"]
                                else ("collision" if r["collisions"] else "not reached")
                            )
                            + (f" ({r['time_to_goal']:.1f} s)" if r["time_to_goal"] else "")
                            for r in named_rows
                            if r["scenario"] == sc.name and r["planner"] == p
                        )
                        for p in planners
                    ]
                    for sc in named
                ],
            )
        )
    failures = [
        f"{r['scenario']} [{r['planner']}]"
        for r in rows
        if not r["success"] and r["planner"] == "ps"
    ]
    md += ["", f"PS planner failures: {', '.join(failures) if failures else 'none'}"]
    path = write_results(
        args.name,
        "\n".join(md),
        {
            "machine": info,
            "summary_random": summary_random,
            "summary_all": summary_all,
            "rows": rows,
            "discarded": discarded,
        },
    )
    print(path.read_text())


if __name__ == "__main__":
    main()
