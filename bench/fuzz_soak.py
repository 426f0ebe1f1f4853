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
Fuzz soak: randomized malformed messages thrown at planner_node (its own process) for a while.

Hypothesis strategies over the message fields (NaN, inf, huge and subnormal numbers, zero and
non-unit quaternions, random frames, every marker type and action, odd scales and lifetimes,
stamps) drive odometry, goals and obstacle markers into a live ``planner_node`` process over
DDS, mixed with well-formed traffic so that the node also plans and commands. Reported: callback
exceptions and non-finite commands (from the node's diagnostics; both must be 0), non-finite
cmd_vel received (must be 0), the node's drops, and its resident memory every minute: the growth
after the warm-up (target <= 5 MiB over 15 minutes).

    python bench/fuzz_soak.py [--minutes 15] [--warmup 2]
"""

import argparse
import math
import os
from pathlib import Path
import random
import subprocess
import sys
import threading
import time

from common import machine, markdown_table, require_usable_domain, ROOT, write_results

sys.path.insert(0, str(ROOT / "test"))

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(1, 101)))

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from fuzzing import FuzzPeer, message_strategy, run_fuzz  # noqa: E402
import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402


def rss_mib(pid: int) -> float:
    """Resident memory of a process, MiB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return math.nan


def main() -> None:
    """Run the soak and write bench/results/fuzz_soak.{md,json}."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--minutes", type=float, default=15.0)
    parser.add_argument("--warmup", type=float, default=2.0, help="minutes before RSS counts")
    args = parser.parse_args()
    require_usable_domain()
    node = subprocess.Popen(
        [sys.executable, "-m", "ugv_ps_planner.ros.planner_node"],
        env=dict(os.environ, PYTHONPATH=str(ROOT)), stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    context = Context()
    rclpy.init(context=context, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    executor = SingleThreadedExecutor(context=context)
    peer = FuzzPeer(context)
    diagnostics = {}
    peer.create_subscription(
        DiagnosticArray, "/diagnostics",
        lambda msg: diagnostics.update({kv.key: kv.value for s in msg.status for kv in s.values}),
        10)
    executor.add_node(peer)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    memory = []
    sent = 0
    try:
        time.sleep(5.0)  # the node builds its NLP
        start = time.monotonic()
        while time.monotonic() - start < args.minutes * 60.0:
            sent += run_fuzz(peer, 60.0, message_strategy())
            memory.append(((time.monotonic() - start) / 60.0, rss_mib(node.pid)))
            print(f"{memory[-1][0]:.1f} min: RSS {memory[-1][1]:.1f} MiB, sent {sent}",
                  flush=True)
        time.sleep(2.0)
    finally:
        node.send_signal(2)
        try:
            node.wait(timeout=15)
        except subprocess.TimeoutExpired:
            node.kill()
        executor.shutdown()
        peer.destroy_node()
        rclpy.shutdown(context=context)
    exceptions = int(diagnostics.get("callback_exceptions", "-1"))
    nonfinite = int(diagnostics.get("nonfinite_commands", "-1"))
    dropped = int(diagnostics.get("dropped_messages", "-1"))
    received_bad = sum(1 for v, w in peer.commands if not (math.isfinite(v) and math.isfinite(w)))
    warm = [m for t, m in memory if t >= args.warmup]
    growth = warm[-1] - warm[0] if len(warm) >= 2 else math.nan
    info = machine()
    rows = [["messages sent", sent], ["messages dropped by the node (counted)", dropped],
            ["callback exceptions", exceptions], ["non-finite commands produced", nonfinite],
            ["cmd_vel received", len(peer.commands)],
            ["non-finite cmd_vel received", received_bad],
            ["replans during the soak", diagnostics.get("replans", "?")],
            [f"node RSS after {args.warmup:g} min warm-up / at the end, MiB",
             f"{warm[0]:.1f} / {warm[-1]:.1f}" if warm else "-"],
            ["RSS growth after warm-up, MiB", f"{growth:.1f}"]]
    md = "\n".join([
        "# Fuzz soak of planner_node", "", f"Machine: {info}", "",
        f"{args.minutes:g} minutes of Hypothesis-generated messages over DDS (localhost) into a "
        "planner_node process.", "",
        markdown_table(["measure", "value"], rows), "",
        "RSS per minute (MiB): " + ", ".join(f"{m:.1f}" for _, m in memory),
    ])
    data = {"machine": info, "sent": sent, "diagnostics": diagnostics, "memory": memory,
            "exceptions": exceptions, "nonfinite_commands": nonfinite,
            "nonfinite_received": received_bad, "rss_growth_mib": growth}
    path = write_results("fuzz_soak", md, data)
    print(path.read_text())
    if exceptions != 0 or nonfinite != 0 or received_bad or not growth <= 5.0:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
