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
Fault-injection benchmark: every fault of the catalogue against planner_node in its own process.

For each fault of :data:`ugv_ps_planner.fault_injection.CATALOGUE`, ``planner_node`` is started
as a process of its own (as on a vehicle), the simulated world runs in this process and tampers
with its messages or abuses the node over loopback DDS, and the outcome is judged: contact with
any obstacle the node was told about, minimum clearance, command period p99 at the receiver
(target 1.5 x the nominal 50 ms for the floods and abuses), callback exceptions and drops from
the node's diagnostics, the node's memory. A mistyped command-line option is the last row.

    python bench/fault_injection.py [--only NAME[,NAME...]] [--name fault_injection]
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import random
import subprocess
import sys
import tempfile
import threading
import time
from typing import Any, Dict, List, Optional

from common import (  # noqa: I100
    machine, markdown_table, require_usable_domain, ROOT, write_results,
)

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(1, 101)))

from geometry_msgs.msg import Twist  # noqa: E402
import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from ugv_ps_planner.ros.fault_injection import Fault, FaultRun  # noqa: E402
from ugv_ps_planner.ros.faults import CATALOGUE  # noqa: E402

HEADERS = ["fault", "expected", "contact", "min clearance m", "cmd p99 ms", "exceptions",
           "drops", "observed", "node RSS MiB (start -> end)", "verdict"]


def rss_mib(pid: int) -> float:
    """Resident memory of a process, MiB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def planner_arguments(run: FaultRun, fault: Fault) -> List[str]:
    """``--ros-args`` of planner_node for a fault's scenario and parameters."""
    args = ["--ros-args"]
    for key, value in fault.node_parameters(run.scenario).items():
        text = str(value).lower() if isinstance(value, bool) else repr(value)
        args += ["-p", f"{key}:={text}"]
    return args


def wait_for_commands(context: Context, executor: SingleThreadedExecutor, timeout: float) -> bool:
    """Wait until the planner node publishes cmd_vel (it is up); return whether it did."""
    probe = Node("fault_probe", context=context)
    seen = threading.Event()
    probe.create_subscription(Twist, "cmd_vel", lambda _: seen.set(), 10)
    executor.add_node(probe)
    ok = seen.wait(timeout)
    executor.remove_node(probe)
    probe.destroy_node()
    return ok


def run_fault(fault: Fault) -> Dict[str, Any]:
    """Run one fault against a planner_node process; return its table row and details."""
    run = FaultRun(fault)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    log = tempfile.NamedTemporaryFile("w+", prefix=f"{fault.name}_", suffix=".log")
    node = subprocess.Popen(
        [sys.executable, "-m", "ugv_ps_planner.ros.planner_node", *planner_arguments(run, fault)],
        env=env, stdout=subprocess.DEVNULL, stderr=log, text=True,
    )
    context = Context()
    rclpy.init(context=context, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    executor = SingleThreadedExecutor(context=context)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        if not wait_for_commands(context, executor, 60.0):
            raise RuntimeError(f"{fault.name}: planner_node did not come up")
        rss_start = rss_mib(node.pid)
        executor.add_node(run.make_world(context))
        run.wait()
        rss_end = rss_mib(node.pid)
        outcome = run.outcome(timing=True)
    finally:
        node.send_signal(2)
        try:
            node.wait(timeout=15)
        except subprocess.TimeoutExpired:
            node.kill()
            node.wait()
        log.seek(0)
        err = log.read()
        log.close()
        executor.shutdown()
        if run.node is not None:
            run.node.destroy_node()
        rclpy.shutdown(context=context)
    row = outcome.row(fault)
    row.insert(8, f"{rss_start:.0f} -> {rss_end:.0f}")
    return {
        "row": row,
        "verdict": outcome.verdict,
        "outcome": dict(vars(outcome)),
        "node_log_tail": err.strip().splitlines()[-5:],
    }


def cli_typo_row() -> Dict[str, Any]:
    """Run a mistyped option: one line saying what is wrong, exit code 2, no traceback."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run(
        [sys.executable, "-m", "ugv_ps_planner.ros.planner_node", "--ros-args", "--params-fil",
         "x"],
        env=env, capture_output=True, text=True, timeout=60,
    )
    line = proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else ""
    ok = proc.returncode == 2 and "--params-file" in line and "Traceback" not in proc.stderr
    row = ["cli_typo", "exit 2, one line naming the option and the fix", "-", "-", "-", "0",
           "-", f"exit {proc.returncode}: {line[:70]}", "-", "PASS" if ok else "FAIL"]
    return {"row": row, "verdict": ok, "stderr": proc.stderr}


def main(argv: Optional[List[str]] = None) -> int:
    """Run the catalogue and write bench/results/<name>.{md,json}."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--only", default="", help="comma-separated fault names")
    parser.add_argument("--name", default="fault_injection", help="results file stem")
    args = parser.parse_args(argv)
    require_usable_domain()
    wanted = {n for n in args.only.split(",") if n}
    results = []
    for make in CATALOGUE:
        fault = make()
        if wanted and fault.name not in wanted:
            continue
        started = time.monotonic()
        result = run_fault(fault)
        print(f"{fault.name}: {result['row'][-1]} ({time.monotonic() - started:.0f} s) "
              f"{result['row'][7]}", flush=True)
        results.append(result)
    if not wanted or "cli_typo" in wanted:
        results.append(cli_typo_row())
    info = machine()
    md = "\n".join([
        "# Fault injection against planner_node", "",
        f"Machine: {info}", "",
        "planner_node in its own process; the simulated world in the benchmark's process, "
        "over loopback DDS. Contact: with any obstacle the node was told about (true geometry). "
        "cmd p99: command period at the receiver (nominal 50 ms; target <= 75 ms for the floods "
        "and abuses). Drops: the node's dropped_messages.", "",
        markdown_table(HEADERS, [r["row"] for r in results]),
    ])
    path = write_results(args.name, md, {"machine": info, "results": results})
    print(path.read_text())
    return 0 if all(r["verdict"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
