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
test in this process uses, spins every node on a :class:`SingleThreadedExecutor` of its own in
a background thread, and shuts everything down in ``__exit__`` (the pattern of rclpy's own
``test_executor.py``). One executor per node, as ``planner_node`` runs in production: rclpy's
MultiThreadedExecutor busy-waits on queued callbacks (rclpy issue #1452), and in one process
its threads took the GIL from the planner and the simulated world alike (command gaps of 1-2 s
on a loaded 2-core machine, where the node in its own process keeps 50-90 ms).
"""

import itertools
import os
import threading
import time
from typing import Any, Callable, List

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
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
    """A private ROS context, one executor per node spinning in the background, and cleanup."""

    def __init__(self) -> None:
        self.domain = next_domain()
        self.context = Context()
        rclpy.init(context=self.context, domain_id=self.domain)
        self.nodes: List[Node] = []
        self.executors: List[SingleThreadedExecutor] = []
        self._threads: List[threading.Thread] = []
        self._started = False
        self._stop = threading.Event()

    def add(self, node: Node) -> Node:
        """Give a node an executor of its own (spinning at once if the harness has started)."""
        self.nodes.append(node)
        executor = SingleThreadedExecutor(context=self.context)
        executor.add_node(node)
        self.executors.append(executor)
        if self._started:
            self._spin(executor)
        return node

    def _spin(self, executor: SingleThreadedExecutor) -> None:
        def loop() -> None:
            while not self._stop.is_set() and self.context.ok():
                executor.spin_once(timeout_sec=0.05)

        thread = threading.Thread(target=loop, daemon=True)
        thread.start()
        self._threads.append(thread)

    def start(self) -> None:
        """Spin every node's executor in a daemon thread of its own."""
        self._started = True
        for executor in self.executors:
            self._spin(executor)

    def spinning(self) -> bool:
        """Whether every node's spin thread is still alive (no callback killed it)."""
        return bool(self._threads) and all(t.is_alive() for t in self._threads)

    def __enter__(self) -> "RosHarness":
        """Enter the context."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Shut down the executors, destroy the nodes and the context."""
        try:
            # Stop spinning first, then shut the executors down: shutting one down while its
            # thread is inside spin_once raced with the guard conditions it destroys.
            self._stop.set()
            for thread in self._threads:
                thread.join(timeout=5.0)
            for executor in self.executors:
                executor.shutdown(timeout_sec=5.0)
        finally:
            for node in self.nodes:
                node.destroy_node()
            rclpy.shutdown(context=self.context)


class MatchedPublisher:
    """
    A publisher whose first message waits until a subscription has matched it.

    DDS discovers every endpoint on its own: a subscription that has matched one of a peer's
    publishers may not yet have matched another, and a message published before the match is
    lost for a volatile subscription. A test that publishes once (a goal, a marker array) uses
    this so that the message is not lost to discovery timing.
    """

    def __init__(self, publisher: Any, timeout: float = 10.0) -> None:
        self._publisher = publisher
        self._timeout = timeout

    def publish(self, msg: Any) -> None:
        """Publish ``msg``, first waiting (up to the timeout) for a matched subscription."""
        wait_for(lambda: self._publisher.get_subscription_count() > 0, self._timeout)
        self._publisher.publish(msg)


def wait_for(predicate: Callable[[], bool], timeout: float, period: float = 0.02) -> bool:
    """Poll ``predicate`` until it is true or ``timeout`` seconds pass; return its last value."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(period)
    return bool(predicate())
