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
Reproduce the thesis's Table 1 side by side with the fmincon-like reference, plus a no-cut sweep.

Table 1: node counts 6, 7, 8, 9, 10, 12, 25, objective ``time_effort``, the multi-obstacle seed
case (``scenarios/thesis_multiple_obstacles.yaml``). Each row solves the *same* NLP cold with
IPOPT (exact derivatives) and with scipy SLSQP using finite-difference gradients (what fmincon
does by default), from the same initial guess, in the same process, alternating the two.

Sweep: every thesis scenario at every node count of the table; the dense clearance of every
solution reported as a success must be >= 0.

    python bench/table1.py [--repeats 5] [--ref-repeats 2]
"""

from __future__ import annotations

import argparse
import math
from typing import Any, Dict, List

from common import machine, markdown_table, median, ROOT, write_results  # noqa: I100
from reference_slsqp import solve_slsqp
from ugv_ps_planner.planning.problem import UGVTrajectoryOptimizer
from ugv_ps_planner.sim.scenario import load_scenario

NODES = (6, 7, 8, 9, 10, 12, 25)
THESIS_SECONDS = {
    6: 0.558836,
    7: 1.004668,
    8: 1.459270,
    9: 1.300093,
    10: 1.796466,
    12: 1.757472,
    25: 12.986705,
}


def fmt(value: float, digits: int = 3) -> str:
    """Format a number, or a dash for NaN/inf."""
    return f"{value:.{digits}f}" if math.isfinite(value) else "-"


def table1(repeats: int, ref_repeats: int) -> Dict[str, Any]:
    """Run the Table 1 comparison."""
    scenario = load_scenario(str(ROOT / "scenarios" / "thesis_multiple_obstacles.yaml"))
    obstacles = scenario.obstacles_at_start()
    rows: List[Dict[str, Any]] = []
    for n in NODES:
        opt = UGVTrajectoryOptimizer(
            scenario.vehicle, scenario.problem_config(nodes=n, objective="time_effort")
        )
        ours, ref = [], []
        for k in range(max(repeats, ref_repeats)):
            if k < repeats:
                ours.append(
                    opt.solve(scenario.start, scenario.goal, obstacles, scenario.workspace)
                )
            if k < ref_repeats:
                ref.append(
                    solve_slsqp(opt, scenario.start, scenario.goal, obstacles, scenario.workspace)
                )
        o, r = ours[-1], ref[-1]
        ours_ms = median(s.solve_time for s in ours) * 1e3
        ref_ms = median(s.solve_time for s in ref) * 1e3
        rows.append(
            {
                "nodes": n,
                "check_points": opt.config.effective_check_points,
                "ours_ms": ours_ms,
                "ref_ms": ref_ms,
                "ratio": ref_ms / ours_ms,
                "ours_success": o.success,
                "ours_status": o.status,
                "ours_cost": o.cost,
                "ours_clearance": o.min_clearance,
                "ours_integration_error": o.integration_error,
                "ref_success": r.success,
                "ref_status": r.status,
                "ref_cost": r.cost,
                "ref_clearance": r.min_clearance,
                "thesis_s": THESIS_SECONDS[n],
            }
        )
        print(
            f"N={n}: ours {ours_ms:.1f} ms ({o.status}), SLSQP {ref_ms:.0f} ms ({r.status}), "
            f"ratio {ref_ms / ours_ms:.0f}"
        )
    return {"scenario": scenario.name, "rows": rows}


def no_cut_sweep() -> Dict[str, Any]:
    """Every thesis scenario at every Table 1 node count: success and dense clearance."""
    rows = []
    for path in sorted((ROOT / "scenarios").glob("thesis_*.yaml")):
        scenario = load_scenario(str(path))
        obstacles = scenario.obstacles_at_start()
        for n in NODES:
            opt = UGVTrajectoryOptimizer(scenario.vehicle, scenario.problem_config(nodes=n))
            s = opt.solve(scenario.start, scenario.goal, obstacles, scenario.workspace)
            rows.append(
                {
                    "scenario": scenario.name,
                    "nodes": n,
                    "success": s.success,
                    "status": s.status,
                    "min_clearance": s.min_clearance,
                    "tf": s.tf,
                    "solve_ms": s.solve_time * 1e3,
                }
            )
    return {"rows": rows}


def main() -> None:
    """Run both parts and write bench/results/table1.{md,json}."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="IPOPT solves per row (median)")
    parser.add_argument("--ref-repeats", type=int, default=2, help="SLSQP solves per row (median)")
    args = parser.parse_args()
    info = machine()
    t1 = table1(args.repeats, args.ref_repeats)
    sweep = no_cut_sweep()
    headers = [
        "N",
        "check pts",
        "ours median ms",
        "SLSQP-FD median ms",
        "ratio",
        "ours J",
        "SLSQP J",
        "ours dense clearance m",
        "SLSQP dense clearance m",
        "thesis fmincon s",
    ]
    rows = []
    for r in t1["rows"]:
        ours_j = fmt(r["ours_cost"], 4) if r["ours_success"] else f"fail ({r['ours_status']})"
        ref_j = fmt(r["ref_cost"], 4) if r["ref_success"] else f"fail ({r['ref_status'][:40]})"
        rows.append(
            [
                r["nodes"],
                r["check_points"],
                fmt(r["ours_ms"], 1),
                fmt(r["ref_ms"], 0),
                f"{r['ratio']:.0f}x",
                ours_j,
                ref_j,
                fmt(r["ours_clearance"]),
                fmt(r["ref_clearance"]),
                r["thesis_s"],
            ]
        )
    reported = [r for r in sweep["rows"] if r["success"]]
    worst = min(
        (r["min_clearance"] for r in reported if math.isfinite(r["min_clearance"])),
        default=float("inf"),
    )
    failures = [
        f"{r['scenario']} N={r['nodes']} ({r['status']})"
        for r in sweep["rows"]
        if not r["success"]
    ]
    md = [
        f"# Table 1 reproduction ({t1['scenario']}, objective time_effort)",
        "",
        f"Machine: {info}",
        "",
        "Both solvers get the same NLP (same transcription, check points, margin and initial "
        "guess).",
        "Dense clearance is the minimum surface-to-surface distance on a fine grid of the "
        "interpolated",
        "trajectory (negative = the path crosses an obstacle between constraint points). Our "
        "solver",
        "re-solves when its dense check fails; SLSQP's answer is reported as it comes.",
        "",
        markdown_table(headers, rows),
        "",
        f"## No-cut sweep: {len(sweep['rows'])} solves (every thesis scenario x N in "
        f"{list(NODES)})",
        "",
        f"- reported as success: {len(reported)}; minimum dense clearance among them: "
        f"{fmt(worst, 4)} m",
        f"- not reported as a solution: {len(failures)}"
        + (": " + "; ".join(failures) if failures else ""),
    ]
    path = write_results(
        "table1", "\n".join(md), {"machine": info, "table1": t1, "no_cut_sweep": sweep}
    )
    print(path.read_text())


if __name__ == "__main__":
    main()
