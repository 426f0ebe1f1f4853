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

    ugv_ps_solve [SCENARIO.yaml] [--nodes N] [--objective O]
                 [--json OUT] [--plot OUT.png]

Without a scenario it solves the embedded default (the seed's large obstacle with a mover).
``--nodes`` is the polynomial degree N (N + 1 CGL points). Exit codes: 0 when the solution is
verified, 1 when the solver fails or the dense check rejects the solution, 2 for a bad scenario
file or bad arguments (with a message naming the field, and no traceback).

JSON keys: ``success``, ``status``, ``tf``, ``cost``, ``solve_ms``, ``iterations``, ``nodes``,
``min_clearance`` (m, surface to surface on a fine grid; null without obstacles),
``integration_error`` (m, RK re-integration of the controls against the interpolated path),
``trajectory`` (sampled ``t, x, y, yaw, v, omega, u1, u2``), plus ``scenario``, ``objective``,
``check_points``, ``slots``, ``attempts``, ``verify_ms`` and the ``node_values``.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional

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
    optimizer = UGVTrajectoryOptimizer(scenario.vehicle, config)
    solution = optimizer.solve(
        scenario.start, scenario.goal, scenario.obstacles_at_start(), scenario.workspace
    )
    doc = solution_to_dict(solution, scenario)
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
        for label, out in (("json", args.json_out), ("plot", args.plot_out)):
            if out:
                print(f"  {label}: {out}")
    return 0 if solution.success else 1


def main() -> None:
    """Console entry point."""
    sys.exit(run())


if __name__ == "__main__":
    main()
