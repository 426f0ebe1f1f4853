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
Fuzz soak: randomized malformed messages thrown at planner_node for a bounded time.

Hypothesis strategies over the message fields (NaN, inf, huge and subnormal numbers, zero and
non-unit quaternions, random frames, every marker type and action, odd scales and lifetimes,
stamps) drive odometry, goals and obstacle markers into a live node over DDS, mixed with
well-formed traffic so that the node also plans and commands. At the end: callback exceptions
(must be 0), non-finite commands produced (must be 0), non-finite cmd_vel received (must be 0),
and how many messages the node dropped.

    python bench/fuzz_soak.py [--minutes 10]
"""

import argparse
import math
import os
import random
import sys
import threading
import time

from common import machine, markdown_table, ROOT, write_results

sys.path.insert(0, str(ROOT / "test"))

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(150, 220)))

from fuzzing import FuzzPeer, message_strategy, run_fuzz  # noqa: E402
import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import MultiThreadedExecutor  # noqa: E402
from ugv_ps_planner.planner_node import PlannerNode  # noqa: E402


def main() -> None:
    """Run the soak and write bench/results/fuzz_soak.{md,json}."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--minutes", type=float, default=10.0)
    args = parser.parse_args()
    context = Context()
    rclpy.init(context=context, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    executor = MultiThreadedExecutor(num_threads=3, context=context)
    node = PlannerNode(context=context)
    peer = FuzzPeer(context)
    executor.add_node(node)
    executor.add_node(peer)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        sent = run_fuzz(peer, args.minutes * 60.0, message_strategy())
        time.sleep(1.0)
    finally:
        executor.shutdown()
        counts = dict(node._throttle.counts)
        nonfinite = node.nonfinite_commands
        node.destroy_node()
        peer.destroy_node()
        rclpy.shutdown(context=context)
    exceptions = sum(v for k, v in counts.items() if k.startswith("exception:"))
    dropped = sum(v for k, v in counts.items() if k.startswith("bad_"))
    received_bad = sum(1 for v, w in peer.commands if not (math.isfinite(v) and math.isfinite(w)))
    info = machine()
    rows = [["messages sent", sent], ["messages dropped by the node (counted)", dropped],
            ["callback exceptions", exceptions], ["non-finite commands produced", nonfinite],
            ["cmd_vel received", len(peer.commands)],
            ["non-finite cmd_vel received", received_bad],
            ["replans during the soak", node.planner.stats.replans]]
    md = "\n".join([
        "# Fuzz soak of planner_node", "", f"Machine: {info}", "",
        f"{args.minutes:g} minutes of Hypothesis-generated messages over DDS (localhost).", "",
        markdown_table(["measure", "value"], rows),
        "", "Drop reasons seen: " + ", ".join(sorted(k for k in counts if k.startswith("bad_"))),
    ])
    data = {"machine": info, "sent": sent, "counts": counts, "exceptions": exceptions,
            "nonfinite_commands": nonfinite, "nonfinite_received": received_bad}
    path = write_results("fuzz_soak", md, data)
    print(path.read_text())
    if exceptions or nonfinite or received_bad:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
