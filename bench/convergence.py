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
Spectral convergence of the minimum time on the obstacle-free 45/45 case toward 14.742 s.

Sweeps the polynomial degree N, solving objective ``time``; writes a table and a plot of the
relative error against N. Target: within 0.5 % for every N >= 20.

    python bench/convergence.py [--max-nodes 60]
"""

from __future__ import annotations

import argparse
import math

from common import machine, markdown_table, RESULTS, ROOT, write_results  # noqa: I100
from ugv_ps_planner.planning.problem import UGVTrajectoryOptimizer
from ugv_ps_planner.sim.scenario import load_scenario

T_STAR = math.hypot(30.0, 30.0) / 3.0 + 3.0 / 5.0


def main() -> None:
    """Run the sweep and write bench/results/convergence.{md,json,png}."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--max-nodes", type=int, default=60)
    args = parser.parse_args()
    scenario = load_scenario(str(ROOT / "scenarios" / "thesis_free_45_45.yaml"))
    rows = []
    for n in range(4, args.max_nodes + 1):
        opt = UGVTrajectoryOptimizer(
            scenario.vehicle, scenario.problem_config(nodes=n, objective="time", slots=0)
        )
        s = opt.solve(scenario.start, scenario.goal, [], scenario.workspace)
        rows.append(
            {
                "nodes": n,
                "tf": s.tf,
                "error_pct": 100 * (s.tf / T_STAR - 1),
                "success": s.success,
                "solve_ms": s.solve_time * 1e3,
                "integration_error": s.integration_error,
            }
        )
    worst = max(abs(r["error_pct"]) for r in rows if r["nodes"] >= 20)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.semilogy(
        [r["nodes"] for r in rows], [max(abs(r["error_pct"]), 1e-4) for r in rows], "o-", ms=3
    )
    ax.axhline(0.5, color="r", ls="--", label="0.5 % target (N >= 20)")
    ax.axvline(20, color="0.5", ls=":")
    ax.set_xlabel("polynomial degree N")
    ax.set_ylabel("|tf / 14.742 - 1|  [%]")
    ax.set_title("Minimum time, obstacle-free 45/45: convergence of tf")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    RESULTS.mkdir(parents=True, exist_ok=True)
    fig.savefig(RESULTS / "convergence.png", dpi=110)
    table = markdown_table(
        ["N", "tf s", "error %", "solve ms"],
        [
            [r["nodes"], f"{r['tf']:.4f}", f"{r['error_pct']:+.3f}", f"{r['solve_ms']:.1f}"]
            for r in rows
            if r["nodes"] in (4, 6, 8, 10, 12, 16, 20, 22, 24, 30, 40, 50, 60)
        ],
    )
    md = "\n".join(
        [
            "# Convergence of the minimum time toward 14.742 s (obstacle-free, 45/45 deg)",
            "",
            f"Machine: {machine()}",
            "",
            f"Worst |error| for N >= 20: {worst:.3f} % (target 0.5 %). The optimal speed profile "
            "is a",
            "trapezoid (bang-bang acceleration), which is not smooth, so convergence is "
            "algebraic and",
            "non-monotone rather than exponential. Plot: convergence.png.",
            "",
            table,
        ]
    )
    path = write_results("convergence", md, {"rows": rows, "worst_pct_n_ge_20": worst})
    print(path.read_text())


if __name__ == "__main__":
    main()
