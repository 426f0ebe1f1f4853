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
The main job: planner_node and sim_node closing the loop over DDS on a seed scenario.

    ugv_ps_demo [SCENARIO.yaml] [--json OUT.json] [--plot OUT.png] [--wall-limit S]
                [--bag OUT.mcap]

planner_node runs in this process under a single-threaded executor and sim_node in a second
process (so the simulator's 100 Hz loop does not compete with the planner for the GIL), both
with localhost-only discovery and a domain of their own (set here, before rclpy is imported,
unless the caller set the domain). Without a scenario it runs the embedded seed moving-obstacle
case in closed loop. It writes the metrics JSON (the ROS-free simulator's schema) and a plot,
and prints a summary. With ``--bag`` every topic of the run is recorded into one MCAP file
(:mod:`.bag_recorder`), to open in Foxglove or replay with ``ros2 bag play``.
"""

from __future__ import annotations

import os
import random

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(1, 101)))

import argparse  # noqa: E402, I100
import json  # noqa: E402
from pathlib import Path  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402
from typing import List, Optional  # noqa: E402

from ..sim.scenario import (  # noqa: E402
    DEFAULT_CLOSED_LOOP_SCENARIO,
    load_scenario,
    parse_scenario,
    ScenarioError,
)


def planner_overrides(scenario) -> List:
    """ROS parameter overrides from a scenario's planner block, vehicle and bounds."""
    from rclpy.parameter import Parameter

    from .parameters import parameter_values

    config = scenario.planner_config().updated(sensing_range=float(scenario.sensing_range))
    values = parameter_values(config, scenario.vehicle, scenario.box)
    return [Parameter(name, value=value) for name, value in values.items()]


#: How long the simulator may take to start (first odometry at the planner), wall seconds.
START_TIMEOUT = 120.0


def _wait_for_run(planner_node, sim, scenario, wall_limit: Optional[float]) -> str:
    """
    Wait for the simulator to start, run and exit by itself; return what went wrong, if any.

    The simulator ends itself when the goal is reached or its time limit is over (it writes its
    result first), so no signal has to interrupt it at an unknown point. The run's wall-clock
    limit counts from the first odometry, not from the process start.
    """
    started = time.monotonic()
    while planner_node.planner.state is None:
        if sim.poll() is not None:
            return "the simulator exited before sending odometry"
        if time.monotonic() - started > START_TIMEOUT:
            return f"no odometry from the simulator within {START_TIMEOUT:g} s"
        time.sleep(0.05)
    limit = wall_limit if wall_limit is not None else scenario.time_limit + 30.0
    running = time.monotonic()
    while sim.poll() is None:
        if time.monotonic() - running > limit:
            return f"the run did not end within {limit:g} s of wall time"
        time.sleep(0.05)
    return ""


def run(argv: Optional[List[str]] = None) -> int:
    """Entry point; 0 when the goal is reached without collision."""
    parser = argparse.ArgumentParser(
        prog="ugv_ps_demo", description=__doc__.strip().splitlines()[0]
    )
    parser.add_argument(
        "scenario",
        nargs="?",
        help="scenario YAML (default: the embedded seed moving-obstacle case)",
    )
    parser.add_argument("--json", dest="json_out", default="out/demo.json")
    parser.add_argument("--plot", dest="plot_out", default="out/demo.png")
    parser.add_argument(
        "--wall-limit",
        type=float,
        default=None,
        help="wall seconds allowed after the first odometry (default: time_limit + 30)",
    )
    parser.add_argument(
        "--bag", dest="bag_out", default=None,
        help="record the run's topics into this MCAP bag (e.g. out/demo.mcap)",
    )
    args = parser.parse_args(argv)
    from .runtime import domain_problem

    problem = domain_problem(os.environ.get("ROS_DOMAIN_ID"))
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    if args.bag_out and not args.bag_out.endswith(".mcap"):
        print(f"error: --bag: {args.bag_out!r} must end in .mcap", file=sys.stderr)
        return 2
    try:
        if args.scenario:
            scenario_path = args.scenario
            scenario = load_scenario(scenario_path)
        else:
            import yaml

            scenario = parse_scenario(
                yaml.safe_load(DEFAULT_CLOSED_LOOP_SCENARIO), "<embedded closed-loop default>"
            )
            scenario_path = None
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2

    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    from .planner_node import PlannerNode
    from ..cli.sim import summary_line
    from ..sim.simulate import SimResult

    workdir = tempfile.mkdtemp(prefix="ugv_demo_")
    if scenario_path is None:
        scenario_path = os.path.join(workdir, "scenario.yaml")
        Path(scenario_path).write_text(DEFAULT_CLOSED_LOOP_SCENARIO, encoding="utf-8")
    result_file = os.path.join(workdir, "run.npz")
    sim_log = os.path.join(workdir, "sim_node.log")
    domain = int(os.environ["ROS_DOMAIN_ID"])
    context = Context()
    rclpy.init(
        context=context,
        domain_id=domain,
        signal_handler_options=rclpy.signals.SignalHandlerOptions.NO,
    )
    planner_node = None
    recorder = None
    executor = SingleThreadedExecutor(context=context)  # as planner_node runs it
    sim = None
    problem = ""
    try:
        planner_node = PlannerNode(
            context=context, parameter_overrides=planner_overrides(scenario)
        )
        executor.add_node(planner_node)
        if args.bag_out:
            from .bag_recorder import BagRecorder

            recorder = BagRecorder(
                args.bag_out, stamped=planner_node.node_config.cmd_vel_stamped, context=context
            )
            executor.add_node(recorder)
        tolerance = planner_node.planner.config.goal_tolerance
        with open(sim_log, "w", encoding="utf-8") as log:
            sim = subprocess.Popen(
                [
                    sys.executable,
                    "-m",
                    "ugv_ps_planner.ros.sim_node",
                    "--ros-args",
                    "-p",
                    f"scenario:={scenario_path}",
                    "-p",
                    f"result_file:={result_file}",
                    "-p",
                    f"goal_tolerance:={2.0 * tolerance}",
                    "-p",
                    "exit_when_done:=true",
                    "-p",
                    "wait_for_subscribers:=true",
                ],
                env=dict(os.environ),
                stdout=subprocess.DEVNULL,
                stderr=log,
            )
        print(
            f"{scenario.name}: planner_node (this process) + sim_node (pid {sim.pid}) over DDS, "
            f"domain {domain}, localhost only",
            flush=True,
        )
        spinner = threading.Thread(target=executor.spin, daemon=True)
        spinner.start()
        problem = _wait_for_run(planner_node, sim, scenario, args.wall_limit)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    finally:
        if sim is not None and sim.poll() is None:
            sim.send_signal(signal.SIGINT)
            try:
                sim.wait(timeout=10)
            except subprocess.TimeoutExpired:
                sim.kill()
        if planner_node is not None:
            planner_node.stop()
        executor.shutdown()
        if recorder is not None:
            recorder.close()
            recorder.destroy_node()
        if planner_node is not None:
            planner_node.destroy_node()
        rclpy.shutdown(context=context)
    if not os.path.exists(result_file):
        tail = Path(sim_log).read_text(encoding="utf-8", errors="replace").strip().splitlines()
        print(
            f"error: the simulator wrote no result ({problem or 'no reason known'}; exit code "
            f"{sim.returncode if sim is not None else None}); its log ends:",
            file=sys.stderr,
        )
        for line in tail[-10:]:
            print(f"  {line}", file=sys.stderr)
        return 1
    recorded = SimResult.load(result_file)
    stats = planner_node.planner.stats
    recorded.metrics.update({"planner": "ps (ROS 2)", **stats.metrics()})
    recorded.solve_times = list(stats.solve_times)
    metrics = recorded.metrics
    if args.json_out:
        Path(args.json_out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json_out).write_text(json.dumps(metrics, indent=1), encoding="utf-8")
    if args.plot_out:
        from ..sim.plotting import plot_run

        plot_run(recorded, scenario, args.plot_out)
    print(summary_line(metrics))
    if recorder is not None:
        counts = recorder.bag.counts
        print(f"  bag: {args.bag_out} ({sum(counts.values())} messages on {len(counts)} topics)")
    for label, out in (("json", args.json_out), ("plot", args.plot_out)):
        if out:
            print(f"  {label}: {out}")
    return 0 if metrics["reached"] and not metrics["collided"] else 1


def main() -> None:
    """Console entry point."""
    sys.exit(run())


if __name__ == "__main__":
    main()
