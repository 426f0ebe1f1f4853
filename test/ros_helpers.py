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
Launch-free rclpy test harness: one Context and one ROS domain per test.

``conftest.py`` has already set ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``. Each
:class:`RosHarness` initialises its own :class:`rclpy.context.Context` on a domain id no other
test in this process uses, spins a :class:`MultiThreadedExecutor` in a background thread, and
shuts everything down in ``__exit__`` (the pattern of rclpy's own ``test_executor.py``).
"""

import itertools
import os
import threading
import time
from typing import Callable, List

import rclpy
from rclpy.context import Context
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node

#: Domain ids whose DDS ports lie below Linux's ephemeral port range (0-101) or above it
#: (215-232, the highest Fast DDS accepts: beyond it the middleware exits the process with
#: code 1), less the one the environment gives this process.
POOL = tuple(d for d in (*range(0, 102), *range(215, 233))
             if str(d) != os.environ.get("ROS_DOMAIN_ID"))
_DOMAINS = itertools.count((os.getpid() * 7) % len(POOL))


def next_domain() -> int:
    """
    Return a domain id for a new test context: distinct from the last ``len(POOL) - 1``.

    They cycle through :data:`POOL` from an offset set by the process id (so that two suites
    running side by side mostly use different ones); a context is shut down before the cycle
    comes back to its domain.
    """
    return POOL[next(_DOMAINS) % len(POOL)]


class RosHarness:
    """A private ROS context, an executor spinning in the background, and cleanup."""

    def __init__(self, threads: int = 4) -> None:
        self.domain = next_domain()
        self.context = Context()
        rclpy.init(context=self.context, domain_id=self.domain)
        self.executor = MultiThreadedExecutor(num_threads=threads, context=self.context)
        self.nodes: List[Node] = []
        self._thread = None

    def add(self, node: Node) -> Node:
        """Add a node to the executor (and to the cleanup list)."""
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def start(self) -> None:
        """Spin the executor in a daemon thread."""
        self._thread = threading.Thread(target=self.executor.spin, daemon=True)
        self._thread.start()

    def __enter__(self) -> "RosHarness":
        """Enter the context."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Shut down the executor, destroy the nodes and the context."""
        try:
            self.executor.shutdown(timeout_sec=5.0)
            if self._thread is not None:
                self._thread.join(timeout=5.0)
        finally:
            for node in self.nodes:
                node.destroy_node()
            rclpy.shutdown(context=self.context)


def wait_for(predicate: Callable[[], bool], timeout: float, period: float = 0.02) -> bool:
    """Poll ``predicate`` until it is true or ``timeout`` seconds pass; return its last value."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(period)
    return bool(predicate())
