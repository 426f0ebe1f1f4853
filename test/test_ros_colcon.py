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
``colcon build`` of the package, and the installed planner_node as ``ros2 run`` would start it.

The build uses colcon-core, colcon-ros and ament_package from PyPI into a temporary workspace.
The installed executable is then started in its own process (with localhost discovery and this
test's domain); the test checks that it publishes ``cmd_vel``, and that on SIGINT it sends a
zero command and exits cleanly.
"""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from geometry_msgs.msg import Twist
import pytest
from ros_helpers import RosHarness, wait_for

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "ugv_ps_planner"


@pytest.fixture(scope="module")
def install(tmp_path_factory):
    """Build the package with colcon into a temporary workspace; return its install space."""
    base = tmp_path_factory.mktemp("colcon")
    colcon = Path(sys.executable).with_name("colcon")
    assert colcon.exists(), "colcon-core is a test dependency (pip install -e '.[test]')"
    proc = subprocess.run(
        [str(colcon), "--log-base", str(base / "log"), "build", "--base-paths", str(ROOT),
         "--build-base", str(base / "build"), "--install-base", str(base / "install")],
        capture_output=True, text=True, timeout=600, cwd=base,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert f"Finished <<< {PACKAGE}" in proc.stdout
    return base / "install"


def test_colcon_installs_executables_config_and_manifest(install):
    lib = install / PACKAGE / "lib" / PACKAGE
    for exe in ("planner_node", "sim_node", "ugv_ps_demo", "ugv_ps_solve", "ugv_ps_sim"):
        assert (lib / exe).is_file() and os.access(lib / exe, os.X_OK), exe
    share = install / PACKAGE / "share" / PACKAGE
    assert (share / "package.xml").read_text() == (ROOT / "package.xml").read_text()
    assert (share / "config" / "planner.yaml").is_file()
    index = install / PACKAGE / "share" / "ament_index" / "resource_index" / "packages"
    assert (index / PACKAGE).exists()


def installed_env(install, domain):
    site = next((install / PACKAGE / "lib").glob("python3*/site-packages"))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(site), env.get("PYTHONPATH", "")])
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(domain)
    env["PYTHONFAULTHANDLER"] = "1"  # a hang can be dumped with SIGABRT
    return env


def test_installed_planner_node_starts_and_stops_with_a_zero_command(install, tmp_path):
    exe = install / PACKAGE / "lib" / PACKAGE / "planner_node"
    params = install / PACKAGE / "share" / PACKAGE / "config" / "planner.yaml"
    with RosHarness() as ros:
        received = []
        probe = ros.add(ros_node(ros.context, received))
        ros.start()
        log = open(tmp_path / "node.log", "w")
        proc = subprocess.Popen(
            [str(exe), "--ros-args", "--params-file", str(params)],
            env=installed_env(install, ros.domain), stdout=log, stderr=subprocess.STDOUT,
        )
        try:
            assert wait_for(lambda: len(received) >= 5, 30.0), (tmp_path / "node.log").read_text()
            count = len(received)
            proc.send_signal(signal.SIGINT)
            try:
                code = proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                # Dump every thread's stack into the log (faulthandler), then fail with it.
                proc.send_signal(signal.SIGABRT)
                proc.wait(timeout=10)
                log.flush()
                raise AssertionError("planner_node did not exit 20 s after SIGINT:\n"
                                     + (tmp_path / "node.log").read_text()[-6000:]) from None
            assert code == 0
            time.sleep(0.3)
        finally:
            if proc.poll() is None:
                proc.kill()
            log.close()
        text = (tmp_path / "node.log").read_text()
        assert "ready: N=20" in text and "Traceback" not in text
        assert len(received) > count and received[-1] == (0.0, 0.0)
        del probe


def ros_node(context, received):
    """Create a subscriber recording (v, omega) of every cmd_vel."""
    from rclpy.node import Node

    node = Node("colcon_probe", context=context)
    node.create_subscription(
        Twist, "cmd_vel", lambda m: received.append((m.linear.x, m.angular.z)), 10
    )
    return node


def test_shebang_uses_this_interpreter(install):
    exe = install / PACKAGE / "lib" / PACKAGE / "planner_node"
    first = exe.read_text().splitlines()[0]
    assert first.startswith("#!") and Path(first[2:].strip()).exists()
