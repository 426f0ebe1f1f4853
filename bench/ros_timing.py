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
ROS timing benchmark: cmd_vel jitter while solves run, and odometry-to-plan latency.

planner_node runs in its own process (as on a vehicle); this process plays the base: it
integrates cmd_vel with the simulator's base model, publishes odometry at 50 Hz, publishes
``--obstacles`` moving obstacles as markers, and sends goals back and forth so the planner keeps
solving (N = 20, 8 slots). Two phases in the same run: ``idle`` (no goal, so no solves: the
DDS/executor floor) and ``busy``. Reported: cmd_vel inter-arrival periods (median, p99, max)
against the nominal 50 ms, and the latency from an odometry message to the Path computed from it
(each Path's header stamp is the stamp of the odometry it used).

    python bench/ros_timing.py [--seconds 60] [--obstacles 8]
"""

import argparse
import math
import os
import random
import signal
import subprocess
import sys
import threading
import time

from common import machine, markdown_table, percentile, require_usable_domain, write_results

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(1, 101)))

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import PoseStamped, Twist  # noqa: E402
from nav_msgs.msg import Odometry, Path  # noqa: E402
import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.qos import qos_profile_sensor_data  # noqa: E402
from ugv_ps_planner.models.vehicle import VehicleParams  # noqa: E402
from ugv_ps_planner.ros import conversions as conv  # noqa: E402
from ugv_ps_planner.sim.world import DiffDriveBase  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

NOMINAL = 0.05
GOALS = [(20.0, 0.0, 0.0), (0.0, 0.0, math.pi)]


class Base(Node):
    """The simulated vehicle and world on the bench side."""

    def __init__(self, obstacles: int) -> None:
        super().__init__("timing_base")
        self.base = DiffDriveBase(np.zeros(5), VehicleParams())
        self.cmd_times = []
        self.latencies = []
        self.lock = threading.Lock()
        self.phase = "idle"
        self.periods = {"idle": [], "busy": []}
        self._last_cmd = None
        self.odom_pub = self.create_publisher(Odometry, "odom", qos_profile_sensor_data)
        self.goal_pub = self.create_publisher(PoseStamped, "goal_pose", 10)
        self.obs_pub = self.create_publisher(MarkerArray, "obstacles", 10)
        self.create_subscription(Twist, "cmd_vel", self._on_cmd, 10)
        self.create_subscription(Path, "plan", self._on_path, 10)
        self.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 10)
        #: The planner's own view of its command periods, last report per phase.
        self.sender = {}
        rng = np.random.default_rng(7)
        self.obstacles = [
            (rng.uniform(3, 17), rng.uniform(-6, 6), rng.uniform(0.3, 0.7), rng.uniform(-0.6, 0.6),
             rng.uniform(-0.6, 0.6)) for _ in range(obstacles)
        ]
        self.t0 = time.monotonic()
        self.goal_index = 0
        self.create_timer(0.02, self._on_tick)
        self.create_timer(0.1, self._on_markers)

    def _on_cmd(self, msg: Twist) -> None:
        now = time.monotonic()
        with self.lock:
            if self._last_cmd is not None:
                self.periods[self.phase].append(now - self._last_cmd)
            self._last_cmd = now
        self.base.send(msg.linear.x, msg.angular.z, now)

    def _on_diag(self, msg: DiagnosticArray) -> None:
        values = {kv.key: kv.value for st in msg.status for kv in st.values}
        if "cmd_period_ms_p99" in values:
            self.sender[self.phase] = {
                k: float(values[f"cmd_period_ms_{k}"]) for k in ("median", "p99", "max")
            }

    def _on_path(self, msg: Path) -> None:
        if not msg.poses:
            return
        latency = time.time() - conv.stamp_to_seconds(msg.header.stamp)
        if self.phase == "busy":
            self.latencies.append(latency)

    def _on_tick(self) -> None:
        now = time.monotonic()
        for _ in range(2):
            self.base.step(now, 0.01)
        x = self.base.x
        self.odom_pub.publish(conv.odometry_message(x, 0.0, "odom", "base_link",
                                                    self.get_clock().now().to_msg()))
        if self.phase == "busy":
            gx, gy, _ = GOALS[self.goal_index]
            if math.hypot(x[0] - gx, x[1] - gy) < 0.6 and abs(x[3]) < 0.05:
                self.goal_index = 1 - self.goal_index
                self.send_goal()

    def _on_markers(self) -> None:
        t = time.monotonic() - self.t0
        stamp = self.get_clock().now().to_msg()
        msg = MarkerArray()
        for i, (x, y, r, vx, vy) in enumerate(self.obstacles):
            # Bounce inside the field so they stay relevant.
            px = 3 + (x - 3 + vx * t) % 28
            px = px if px <= 17 else 34 - px
            py = -6 + (y + 6 + vy * t) % 24
            py = py if py <= 6 else 12 - py
            msg.markers.append(conv.obstacle_marker("bench", i, px, py, r, "odom", stamp, 1.0))
        self.obs_pub.publish(msg)

    def send_goal(self) -> None:
        gx, gy, gyaw = GOALS[self.goal_index]
        msg = PoseStamped()
        msg.header.frame_id = "odom"
        msg.pose.position.x, msg.pose.position.y = gx, gy
        msg.pose.orientation = conv.quaternion_from_yaw(gyaw)
        self.goal_pub.publish(msg)


def stats(values, scale=1e3):
    """Median, p99 and max of a list (scaled to ms)."""
    if not values:
        return {"n": 0, "median": None, "p99": None, "max": None}
    v = np.asarray(values) * scale
    return {"n": int(v.size), "median": float(np.median(v)), "p95": percentile(v, 95),
            "p99": percentile(v, 99), "max": float(v.max())}


def main() -> None:
    """Run both phases and write bench/results/ros_timing.{md,json}."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--seconds", type=float, default=60.0, help="length of the busy phase")
    parser.add_argument("--idle", type=float, default=10.0, help="length of the idle phase")
    parser.add_argument("--obstacles", type=int, default=8)
    args = parser.parse_args()
    require_usable_domain()
    node_proc = subprocess.Popen(
        [sys.executable, "-m", "ugv_ps_planner.ros.planner_node", "--ros-args", "-p", "slots:=8",
         "-p", "nodes:=20", "-p", "bounds.x_min:=-10.0", "-p", "bounds.x_max:=30.0"],
        env=dict(os.environ), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    rclpy.init()
    base = Base(args.obstacles)
    executor = SingleThreadedExecutor()
    executor.add_node(base)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        time.sleep(3.0)  # discovery and the node's NLP build
        with base.lock:
            base.periods["idle"].clear()
            base._last_cmd = None
        time.sleep(args.idle)
        idle_sender = dict(base.sender.get("idle", {}))
        with base.lock:
            base.phase = "busy"
            base._last_cmd = None
        base.send_goal()
        time.sleep(args.seconds)
    finally:
        node_proc.send_signal(signal.SIGINT)
        try:
            node_proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            node_proc.kill()
        executor.shutdown()
        base.destroy_node()
        rclpy.shutdown()
    idle, busy = stats(base.periods["idle"]), stats(base.periods["busy"])
    latency = stats(base.latencies)
    info = machine()

    def row(label, s, ratio=True):
        return [label, s["n"], f"{s['median']:.1f}", f"{s['p99']:.1f}", f"{s['max']:.1f}",
                f"{s['p99'] / (NOMINAL * 1e3):.2f}" if ratio else "-"]

    busy_sender = dict(base.sender.get("busy", {}))

    def sender_row(label, s):
        if not s:
            return [label, "-", "-", "-", "-", "-"]
        return [label, "last 400", f"{s['median']:.1f}", f"{s['p99']:.1f}", f"{s['max']:.1f}",
                f"{s['p99'] / (NOMINAL * 1e3):.2f}"]

    rows = [row("cmd_vel period received, idle (no solves)", idle),
            row("cmd_vel period received, busy (solving)", busy),
            sender_row("cmd_vel period sent (node's diagnostics), idle", idle_sender),
            sender_row("cmd_vel period sent (node's diagnostics), busy", busy_sender),
            row("odometry -> Path latency", latency, ratio=False)]
    md = "\n".join([
        "# ROS timing: cmd_vel jitter and odometry-to-plan latency",
        "",
        f"Machine: {info}",
        "",
        f"planner_node in its own process (N = 20, 8 slots, {args.obstacles} moving obstacles, "
        "goals "
        f"back and forth); {args.idle:.0f} s idle then {args.seconds:.0f} s busy, in one run. "
        "Nominal cmd_vel period 50 ms (targets: busy p99 <= 1.5 x nominal; latency p50 <= 30 ms).",
        "",
        markdown_table(["measure", "samples", "median ms", "p99 ms", "max ms", "p99 / nominal"],
                       rows),
    ])
    path = write_results("ros_timing", md, {"machine": info, "idle": idle, "busy": busy,
                                            "latency": latency, "sent_idle": idle_sender,
                                            "sent_busy": busy_sender})
    print(path.read_text())


if __name__ == "__main__":
    main()
