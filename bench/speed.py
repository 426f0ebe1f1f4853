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
Solve speed at N = 20 with 8 obstacle slots and check points on, against the SLSQP reference.

For each scenario: the median of ``--repeats`` cold solves, the median of warm re-solves after a
0.1 s shift of the start along the previous solution (obstacles re-based to the new time), and
the median of ``--ref-repeats`` SLSQP finite-difference solves of the same NLP, all in one run,
interleaved. Targets: cold <= 40 ms, warm <= 10 ms, SLSQP / cold >= 100.

    python bench/speed.py [--repeats 21] [--ref-repeats 3]
"""

from __future__ import annotations

import argparse

from common import machine, markdown_table, median, percentile, ROOT, write_results  # noqa: I100
from reference_slsqp import solve_slsqp
from ugv_ps_planner.planning.problem import UGVTrajectoryOptimizer
from ugv_ps_planner.sim.scenario import load_scenario

SCENARIOS = (
    "thesis_large_mid_45_45",
    "thesis_multiple_obstacles",
    "thesis_moving_case3",
    "thesis_small_obstacles",
)
SHIFT = 0.1


def run_scenario(name: str, repeats: int, ref_repeats: int) -> dict:
    """Time cold, warm and reference solves on one scenario."""
    scenario = load_scenario(str(ROOT / "scenarios" / f"{name}.yaml"))
    obstacles = scenario.obstacles_at_start()
    moved = [o.shifted(SHIFT) for o in obstacles]
    opt = UGVTrajectoryOptimizer(scenario.vehicle, scenario.problem_config(nodes=20, slots=8))
    opt.solve(
        scenario.start, scenario.goal, obstacles, scenario.workspace
    )  # first call builds the solver
    cold_ms, warm_ms, warm_iters, cold_iters, ref_ms = [], [], [], [], []
    ref = None
    for k in range(repeats):
        cold = opt.solve(scenario.start, scenario.goal, obstacles, scenario.workspace)
        cold_ms.append(cold.solve_time * 1e3)
        cold_iters.append(cold.iterations)
        start = cold.state(SHIFT)[0]
        warm = opt.solve(start, scenario.goal, moved, scenario.workspace, warm=cold, shift=SHIFT)
        warm_ms.append(warm.solve_time * 1e3)
        warm_iters.append(warm.iterations)
        if k < ref_repeats:
            ref = solve_slsqp(opt, scenario.start, scenario.goal, obstacles, scenario.workspace)
            ref_ms.append(ref.solve_time * 1e3)
    return {
        "scenario": name,
        "cold_ms": median(cold_ms),
        "cold_p95_ms": percentile(cold_ms, 95),
        "cold_iterations": median(cold_iters),
        "warm_ms": median(warm_ms),
        "warm_p95_ms": percentile(warm_ms, 95),
        "warm_iterations": median(warm_iters),
        "warm_success": bool(warm.success),
        "warm_clearance": warm.min_clearance,
        "ref_ms": median(ref_ms),
        "ref_success": bool(ref.success),
        "ratio": median(ref_ms) / median(cold_ms),
        "cold_success": bool(cold.success),
        "cold_clearance": cold.min_clearance,
    }


def main() -> None:
    """Run all scenarios and write bench/results/speed.{md,json}."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--repeats", type=int, default=21)
    parser.add_argument("--ref-repeats", type=int, default=3)
    args = parser.parse_args()
    info = machine()
    results = []
    for name in SCENARIOS:
        r = run_scenario(name, args.repeats, args.ref_repeats)
        results.append(r)
        print(
            f"{name}: cold {r['cold_ms']:.1f} ms, warm {r['warm_ms']:.1f} ms, SLSQP "
            f"{r['ref_ms']:.0f} ms, ratio {r['ratio']:.0f}"
        )
    headers = [
        "scenario",
        "cold median ms (p95)",
        "cold iters",
        "warm median ms (p95)",
        "warm iters",
        "SLSQP-FD median ms",
        "SLSQP / cold",
        "dense clearance cold / warm m",
    ]
    rows = [
        [
            r["scenario"],
            f"{r['cold_ms']:.1f} ({r['cold_p95_ms']:.1f})",
            f"{r['cold_iterations']:.0f}",
            f"{r['warm_ms']:.1f} ({r['warm_p95_ms']:.1f})",
            f"{r['warm_iterations']:.0f}",
            f"{r['ref_ms']:.0f}" + ("" if r["ref_success"] else " (failed)"),
            f"{r['ratio']:.0f}x",
            f"{r['cold_clearance']:.3f} / {r['warm_clearance']:.3f}",
        ]
        for r in results
    ]
    md = "\n".join(
        [
            "# Solve speed at N = 20, 8 obstacle slots, 3 check points per interval",
            "",
            f"Machine: {info}",
            "",
            f"Cold: from the bent-line guess. Warm: after a {SHIFT} s shift of the start, "
            "primal-dual warm start.",
            f"{args.repeats} repeats (SLSQP: {args.ref_repeats}), interleaved in one process. "
            "Targets: cold <= 40 ms,",
            "warm <= 10 ms, SLSQP / cold >= 100.",
            "",
            markdown_table(headers, rows),
        ]
    )
    path = write_results("speed", md, {"machine": info, "results": results})
    print(path.read_text())


if __name__ == "__main__":
    main()
