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
Process runtime shared by the package's nodes: start-up, shutdown, throttled logging.

:func:`run_node` initialises rclpy, spins one node and turns every start-up error a user can
make (a mistyped argument, an unreadable parameter file, a rejected value, a bad scenario) into
one line on stderr and exit code 2, and so does a ``ROS_DOMAIN_ID`` that DDS cannot use
(:func:`domain_problem`: Fast DDS ends the process with exit code 1 on a domain above 232).
:class:`Throttle` counts events by kind and says when one may be logged, so a flood of bad
input costs one log line per ``period``.
"""

from __future__ import annotations

import difflib
import math
import os
import signal
import sys
import threading
import time
from typing import Any, Callable, Dict, List, Optional, Sequence

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.node import Node
from rclpy.utilities import remove_ros_args

#: The largest domain id Fast DDS accepts: its ports (7400 + 250 x domain + offsets) must fit
#: in 16 bits. Above it the middleware exits the process with code 1 at the first node.
MAX_DOMAIN_ID = 232

#: The command-line options rcl understands after ``--ros-args``.
ROS_OPTIONS = (
    "--ros-args",
    "-r",
    "--remap",
    "-p",
    "--param",
    "--params-file",
    "-e",
    "--enclave",
    "--log-level",
    "--log-config-file",
    "--log-file-name",
    "--enable-rosout-logs",
    "--disable-rosout-logs",
    "--enable-stdout-logs",
    "--disable-stdout-logs",
    "--enable-external-lib-logs",
    "--disable-external-lib-logs",
)


class Throttle:
    """
    Counts events by key; at most one log line per key every ``period`` seconds (wall clock).

    Thread-safe: the executor's callbacks and the planning thread share one.
    """

    def __init__(self, period: float) -> None:
        self.period = period
        self._last: Dict[str, float] = {}
        self._counts: Dict[str, int] = {}
        self._lock = threading.Lock()

    def ready(self, key: str, count: int = 1) -> bool:
        """Count ``count`` events of ``key``; True when one may be logged now."""
        now = time.monotonic()
        with self._lock:
            self._counts[key] = self._counts.get(key, 0) + count
            if now - self._last.get(key, -math.inf) >= self.period:
                self._last[key] = now
                return True
        return False

    @property
    def counts(self) -> Dict[str, int]:
        """Return a copy of the counts by key."""
        with self._lock:
            return dict(self._counts)

    def total(self, prefix: str) -> int:
        """Return the sum of the counts whose key starts with ``prefix``."""
        with self._lock:
            return sum(v for k, v in self._counts.items() if k.startswith(prefix))


def raise_interrupt(signum: int, frame: Any) -> None:
    """SIGTERM handler: unwind like Ctrl-C so the zero command still goes out."""
    raise KeyboardInterrupt


def warn_unknown_overrides(node: Node, declared: Sequence[str]) -> None:
    """
    Warn about parameters given on the command line or in a file that the node does not have.

    ROS ignores them silently, so a typo in a parameter file would otherwise go unnoticed.
    """
    overrides = getattr(node, "_parameter_overrides", {}) or {}
    known = set(declared) | {"use_sim_time", "qos_overrides", "start_type_description_service"}
    unknown = sorted(
        name for name in overrides if name not in known and not name.startswith("qos_overrides.")
    )
    if unknown:
        node.get_logger().warning(f"unknown parameters ignored: {', '.join(unknown)}")


def argument_problem(argv: Sequence[str], known: Sequence[str] = ()) -> str:
    """
    Describe what is wrong with command-line arguments, or return an empty string.

    ``argv`` excludes the program name. Arguments outside ``--ros-args ... [--]`` must be in
    ``known``; a mistyped option gets a suggestion.
    """
    try:
        extra = [a for a in remove_ros_args(["prog", *argv])[1:] if a not in known]
    except Exception:  # noqa: BLE001 - a bad --ros-args section: rclpy.init reports it
        return ""
    if not extra:
        return ""
    hint = difflib.get_close_matches(extra[0], ROS_OPTIONS, n=1)
    suggestion = f"; did you mean '--ros-args {hint[0]}'?" if hint else ""
    return (
        f"unknown argument(s) {' '.join(extra)}: ROS options go after --ros-args "
        f"(e.g. --ros-args --params-file FILE){suggestion}"
    )


def unknown_ros_argument_message(exc: Exception) -> str:
    """Turn rcl's ``UnknownROSArgsError`` (a list as its text) into a sentence with a hint."""
    text = str(exc).strip("[]").replace("'", "")
    first = text.split(",")[0].strip()
    hint = difflib.get_close_matches(first, ROS_OPTIONS, n=1)
    suggestion = f"; did you mean '{hint[0]}'?" if hint else ""
    return f"unknown ROS argument(s) after --ros-args: {text}{suggestion}"


def domain_problem(value: Optional[str]) -> str:
    """
    Say why a ``ROS_DOMAIN_ID`` value cannot be used, or return an empty string.

    Unset or empty is the default domain (0). Otherwise it must be a whole number in
    ``[0, MAX_DOMAIN_ID]``.
    """
    if value is None or not value.strip():
        return ""
    text = value.strip()
    if not (text.isascii() and text.isdigit()):  # what rcl parses: ASCII digits only
        return f"ROS_DOMAIN_ID: must be a whole number in [0, {MAX_DOMAIN_ID}], got {value!r}"
    if int(text) > MAX_DOMAIN_ID:
        return (f"ROS_DOMAIN_ID: must be in [0, {MAX_DOMAIN_ID}] (the DDS port range), "
                f"got {int(text)}")
    return ""


def run_node(
    make_node: Callable[[], Node],
    make_executor: Callable[[], Executor],
    args: Optional[List[str]] = None,
    on_exit: Optional[Callable[[Any], None]] = None,
) -> None:
    """
    Initialise rclpy, spin one node until Ctrl-C or SIGTERM, then clean up.

    A ``ROS_DOMAIN_ID`` DDS cannot use, bad command-line arguments, an unreadable parameter
    file, rejected parameter values and invalid scenario files end the process with a one-line
    message and exit code 2 (no traceback). ``on_exit`` runs before the node is destroyed
    (e.g. to send a zero command).
    """
    argv = list(sys.argv if args is None else ["prog", *args])
    problem = domain_problem(os.environ.get("ROS_DOMAIN_ID")) or argument_problem(argv[1:])
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        sys.exit(2)
    try:
        rclpy.init(args=argv, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    except Exception as exc:  # noqa: B902 - rcl reports bad arguments as RCLError
        if type(exc).__name__ == "UnknownROSArgsError":
            print(f"error: {unknown_ros_argument_message(exc)}", file=sys.stderr)
        else:
            print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    signal.signal(signal.SIGTERM, raise_interrupt)
    # A process started in the background of a non-interactive shell inherits SIGINT ignored
    # (POSIX), and Python then installs no handler: a launcher's SIGINT would never stop the
    # node. Ctrl-C and SIGINT are the documented stop, so take them back explicitly.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    node = None
    code = 0
    try:
        node = make_node()
        executor = make_executor()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, ParameterException) as exc:
        print(f"error: {exc}", file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            if on_exit is not None:
                on_exit(node)
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    if code:
        sys.exit(code)
