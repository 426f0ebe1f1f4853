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

_DOMAINS = itertools.count()
_BASE = 100 + (os.getpid() % 10) * 12


def next_domain() -> int:
    """Return a domain id that no other test in this process has used."""
    return _BASE + next(_DOMAINS)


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
