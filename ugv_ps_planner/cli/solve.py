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
``ugv_ps_solve``: one open-loop solve of a scenario from start to goal.

    ugv_ps_solve [SCENARIO.yaml] [--nodes N] [--objective O] [--repeat K]
                 [--warm-shift S] [--json OUT] [--plot OUT.png]

Without a scenario it solves the embedded default (the seed's large obstacle with a mover).
``--nodes`` is the polynomial degree N (N + 1 CGL points). Exit codes: 0 when the solution is
verified, 1 when the solver fails or the dense check rejects the solution, 2 for a bad scenario
file or bad arguments (with a message naming the field, and no traceback).

JSON keys: ``success``, ``status``, ``tf``, ``cost``, ``solve_ms``, ``iterations``, ``nodes``,
``min_clearance`` (m, surface to surface on a fine grid; null without obstacles),
``integration_error`` (m, RK re-integration of the controls against the interpolated path),
``trajectory`` (sampled ``t, x, y, yaw, v, omega, u1, u2``), plus ``scenario``, ``objective``,
``check_points``, ``slots``, ``attempts``, ``verify_ms`` and the ``node_values``.

Warm timing: ``--repeat K`` times K cold solves and K warm re-solves; a warm re-solve starts
from the (first) cold solution with the start state moved ``--warm-shift`` S seconds along it
(default 0.1 s) and the obstacles described S seconds later, the previous primal and dual
given. The JSON gains ``cold_ms`` and ``warm_ms`` (medians of the whole call: solve and dense
verification), ``warm_iterations`` (median), ``warm_success`` (every warm re-solve verified),
``warm_status``, ``warm_tf``, ``warm_min_clearance`` and ``warm_trajectory`` (the same format as
``trajectory``, from the shifted start to the goal), plus ``repeat``, ``warm_shift``,
``cold_ms_all`` and ``warm_ms_all``.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
import sys
import time
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from ..planning.problem import UGVTrajectoryOptimizer
from ..planning.problem_config import OBJECTIVES
from ..planning.verification import UGVSolution
from ..sim.scenario import load_scenario, Scenario, ScenarioError


def _finite_or_none(value: float) -> Optional[float]:
    """JSON has no infinity or NaN: map them to null."""
    return float(value) if math.isfinite(value) else None


def solution_to_dict(
    solution: UGVSolution, scenario: Scenario, samples: int = 200
) -> Dict[str, Any]:
    """Build the CLI's JSON document for a solution."""
    cfg_nodes = solution.n
    return {
        "scenario": scenario.name,
        "success": bool(solution.success),
        "status": solution.status,
        "tf": float(solution.tf),
        "cost": float(solution.cost),
        "solve_ms": solution.solve_time * 1e3,
        "verify_ms": solution.verify_time * 1e3,
        "iterations": int(solution.iterations),
        "attempts": int(solution.attempts),
        "nodes": int(cfg_nodes),
        "min_clearance": _finite_or_none(solution.min_clearance),
        "integration_error": _finite_or_none(solution.integration_error),
        "trajectory": solution.trajectory(samples),
        "node_values": {
            "t": solution.t.tolist(),
            "x": solution.x.tolist(),
            "u": solution.u.tolist(),
        },
    }


def _timed_cold(
    optimizer: UGVTrajectoryOptimizer, scenario: Scenario, repeat: int
) -> Tuple[UGVSolution, List[float]]:
    """Return the first of ``repeat`` cold solves and the wall time of each, ms."""
    first: Optional[UGVSolution] = None
    times: List[float] = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        sol = optimizer.solve(
            scenario.start, scenario.goal, scenario.obstacles_at_start(), scenario.workspace
        )
        times.append((time.perf_counter() - t0) * 1e3)
        first = first or sol
    assert first is not None
    return first, times


def _timed_warm(
    optimizer: UGVTrajectoryOptimizer, scenario: Scenario, cold: UGVSolution, shift: float,
    repeat: int,
) -> Dict[str, Any]:
    """Time ``repeat`` warm re-solves from ``cold`` with the start moved ``shift`` s along it."""
    xs, _ = cold.evaluate(np.array([shift]))
    start = np.asarray(xs[0], dtype=float)
    obstacles = [ob.shape(shift) for ob in scenario.obstacles if ob.appear_at <= shift]
    times: List[float] = []
    iterations: List[int] = []
    solutions: List[UGVSolution] = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        sol = optimizer.solve(start, scenario.goal, obstacles, scenario.workspace, warm=cold,
                              shift=shift)
        times.append((time.perf_counter() - t0) * 1e3)
        iterations.append(int(sol.iterations))
        solutions.append(sol)
    last = solutions[-1]
    return {
        "warm_shift": shift,
        "warm_ms": float(np.median(times)),
        "warm_ms_all": times,
        "warm_iterations": int(np.median(iterations)),
        "warm_success": all(bool(s.success) for s in solutions),
        "warm_status": last.status,
        "warm_tf": float(last.tf),
        "warm_min_clearance": _finite_or_none(last.min_clearance),
        "warm_trajectory": last.trajectory(200),
    }


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser."""
    parser = argparse.ArgumentParser(
        prog="ugv_ps_solve",
        description="Solve one Chebyshev pseudospectral minimum-time trajectory, open loop.",
    )
    parser.add_argument(
        "scenario", nargs="?", help="scenario YAML (default: the embedded seed case)"
    )
    parser.add_argument(
        "--nodes", type=int, help="polynomial degree N (N + 1 CGL points); default 20"
    )
    parser.add_argument(
        "--objective", choices=OBJECTIVES, help="override the scenario's objective"
    )
    parser.add_argument(
        "--check-points",
        type=int,
        dest="check_points",
        help="clearance check points per node interval (default: max(3, ceil(64/N) - 1))",
    )
    parser.add_argument(
        "--repeat", type=int, default=1,
        help="cold solves and warm re-solves to time (medians reported); default 1",
    )
    parser.add_argument(
        "--warm-shift", type=float, default=0.1, dest="warm_shift",
        help="seconds the start moves along the cold solution for the warm re-solve (0.1)",
    )
    parser.add_argument("--json", dest="json_out", help="write the result as JSON here")
    parser.add_argument("--plot", dest="plot_out", help="write a PNG figure here")
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")
    return parser


def run(argv: Optional[List[str]] = None) -> int:
    """Entry point; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        scenario = load_scenario(args.scenario)
        config = scenario.problem_config(
            nodes=args.nodes, objective=args.objective, check_points=args.check_points
        )
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.repeat < 1 or args.repeat > 10000:
        print(f"error: --repeat: must be in [1, 10000], got {args.repeat}", file=sys.stderr)
        return 2
    if not (math.isfinite(args.warm_shift) and args.warm_shift >= 0.0):
        print(f"error: --warm-shift: must be a finite number >= 0 s, got {args.warm_shift}",
              file=sys.stderr)
        return 2
    optimizer = UGVTrajectoryOptimizer(scenario.vehicle, config)
    solution, cold_ms = _timed_cold(optimizer, scenario, args.repeat)
    doc = solution_to_dict(solution, scenario)
    doc.update(repeat=args.repeat, cold_ms=float(np.median(cold_ms)), cold_ms_all=cold_ms)
    if solution.success:
        if args.warm_shift >= solution.tf:
            print(f"error: --warm-shift: must be below the solution's final time "
                  f"{solution.tf:.3f} s, got {args.warm_shift}", file=sys.stderr)
            return 2
        doc.update(_timed_warm(optimizer, scenario, solution, args.warm_shift, args.repeat))
    doc["objective"] = config.objective
    doc["check_points"] = config.effective_check_points
    doc["slots"] = config.slots
    if args.json_out:
        Path(args.json_out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json_out).write_text(json.dumps(doc, indent=1), encoding="utf-8")
    if args.plot_out:
        from ..sim.plotting import plot_solution

        plot_solution(
            solution,
            args.plot_out,
            title=f"{scenario.name} ({config.objective})",
            goal_xy=(scenario.goal.x, scenario.goal.y),
        )
    if not args.quiet:
        clearance = "n/a" if doc["min_clearance"] is None else f"{doc['min_clearance']:.3f} m"
        print(
            f"{scenario.name}: {'OK' if solution.success else 'FAILED'} [{solution.status}] "
            f"tf={solution.tf:.3f} s cost={solution.cost:.4f} N={solution.n} "
            f"solve={doc['solve_ms']:.1f} ms iterations={solution.iterations} "
            f"min_clearance={clearance} "
            f"integration_error={doc['integration_error'] or float('nan'):.2e} m"
        )
        if "warm_ms" in doc:
            print(f"  cold {doc['cold_ms']:.1f} ms, warm {doc['warm_ms']:.1f} ms "
                  f"({doc['warm_iterations']} iterations, shift {args.warm_shift:g} s, "
                  f"{'verified' if doc['warm_success'] else 'FAILED'}; medians of "
                  f"{args.repeat})")
        for label, out in (("json", args.json_out), ("plot", args.plot_out)):
            if out:
                print(f"  {label}: {out}")
    return 0 if solution.success else 1


def main() -> None:
    """Console entry point."""
    sys.exit(run())


if __name__ == "__main__":
    main()
