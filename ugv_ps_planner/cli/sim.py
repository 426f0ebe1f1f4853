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
``ugv_ps_sim``: closed-loop simulation of a scenario with a planner, from the command line.

    ugv_ps_sim [SCENARIO.yaml] [--planner ps|yuan_shim|dwa] [--json OUT] [--plot OUT.png]
               [--animate OUT.gif] [--quiet]

Exit code 0 when the goal is reached without collision, 1 otherwise, 2 on bad input. Metrics
(JSON keys): ``reached``, ``collided``, ``collisions`` (contact events), ``min_clearance`` (m,
surface to surface, whole run), ``time_to_goal`` (s, entering the goal tolerances for good;
null if not reached), ``time_at_rest`` (s, reached at rest), ``path_length`` (m), ``replans``,
``solve_ms`` {``median``, ``p95``, ``max``}, ``solver_failures``, ``fallbacks``, ``trajectory``
(``t, x, y, yaw, v, omega, v_cmd, omega_cmd, clearance``), plus ``scenario``, ``planner``,
``brakes``, ``replan_reasons``, ``sim_time``, ``obstacles`` (their true tracks) and ``numerics``
(NumPy, its kernels and whether they were pinned: a scenario with ``planner: {timing:
iterations}`` runs pinned, the same on any x86-64 CPU; see ``core/numerics.py``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional

from ..core import numerics
from ..registry import PLANNERS
from ..sim.bag import RunBag
from ..sim.scenario import load_scenario, ScenarioError
from ..sim.simulate import make_planner, simulate


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser."""
    parser = argparse.ArgumentParser(
        prog="ugv_ps_sim",
        description="Closed-loop simulation of a scenario with the receding-horizon PS planner "
        "(or a baseline).",
    )
    parser.add_argument(
        "scenario", nargs="?", help="scenario YAML (default: the embedded seed case)"
    )
    parser.add_argument(
        "--planner",
        choices=PLANNERS,
        default="ps",
        help="planner to drive the vehicle (default ps)",
    )
    parser.add_argument("--json", dest="json_out", help="write the metrics JSON here")
    parser.add_argument("--plot", dest="plot_out", help="write a PNG figure here")
    parser.add_argument(
        "--animate", dest="gif_out", help="write an animated GIF of the plans here"
    )
    parser.add_argument(
        "--bag", dest="bag_out",
        help="record the run as a ROS 2 bag, one MCAP file (e.g. out/run.mcap)",
    )
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")
    return parser


def run(argv: Optional[List[str]] = None) -> int:
    """
    Run the simulator from the command line (the entry point).

    Returns 0 when the goal is reached without collision, 1 otherwise, 2 on bad input.
    """
    args = build_parser().parse_args(argv)
    try:
        scenario = load_scenario(args.scenario)
        if argv is None and scenario.planner.get("timing") == "iterations":
            # The reproducible mode: the same run on any CPU (core/numerics.py), so the
            # program starts again, once, with the pinned kernels.
            numerics.ensure_pinned()
        planner = make_planner(args.planner, scenario)
    except (ScenarioError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.bag_out and not args.bag_out.endswith(".mcap"):
        print(f"error: --bag: {args.bag_out!r} must end in .mcap", file=sys.stderr)
        return 2
    bag = RunBag(args.bag_out) if args.bag_out else None
    try:
        result = simulate(scenario, planner, record_plans=bool(args.gif_out), bag=bag)
    finally:
        if bag is not None:
            bag.close()
    m = {**result.metrics, "numerics": numerics.describe()}
    if args.json_out:
        Path(args.json_out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json_out).write_text(json.dumps(m, indent=1), encoding="utf-8")
    if args.plot_out or args.gif_out:
        from ..sim.plotting import animate_run, plot_run

        if args.plot_out:
            plot_run(result, scenario, args.plot_out)
        if args.gif_out:
            animate_run(result, scenario, args.gif_out)
    if not args.quiet:
        print(summary_line(m))
        if bag is not None:
            counts = bag.bag.counts
            print(f"  bag: {args.bag_out} ({sum(counts.values())} messages on {len(counts)} "
                  "topics)")
        for label, out in (
            ("json", args.json_out),
            ("plot", args.plot_out),
            ("animation", args.gif_out),
        ):
            if out:
                print(f"  {label}: {out}")
    return 0 if m["reached"] and not m["collided"] else 1


def summary_line(m: Dict[str, Any]) -> str:
    """One line: reached, time, clearance, solve times."""
    ttg = f"{m['time_to_goal']:.2f} s" if m["time_to_goal"] is not None else "not reached"
    clear = f"{m['min_clearance']:.3f} m" if m["min_clearance"] is not None else "n/a"
    solve = m["solve_ms"]
    solve_txt = (
        f"solve median {solve['median']:.1f} ms, p95 {solve['p95']:.1f} ms, max "
        f"{solve['max']:.1f} ms"
        if solve["median"] is not None
        else "no solves"
    )
    return (
        f"{m['scenario']} [{m['planner']}]: {'REACHED' if m['reached'] else 'NOT REACHED'} in "
        f"{ttg}, "
        f"collisions {m['collisions']}, min clearance {clear}, replans {m['replans']}, "
        f"{solve_txt}, "
        f"failures {m['solver_failures']}, fallbacks {m['fallbacks']}"
    )


def main() -> None:
    """Console entry point."""
    sys.exit(run())


if __name__ == "__main__":
    main()
