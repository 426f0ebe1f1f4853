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
Runtime reconfiguration of the planner: settings applied at once, or a new NLP built off-thread.

:class:`Reconfigurator` belongs to the node's planning thread. A change that does not shape the
NLP is applied at once; one that does is prepared (:meth:`ReconfigurablePlanner.prepare`) in a
daemon thread while the current planner keeps planning, and adopted when ready. The newest
settings win when several arrive during one build.
"""

from __future__ import annotations

import gc
import threading
from typing import Any, Callable, Optional

from ..planning.config import PlannerConfig
from ..planning.protocol import ReconfigurablePlanner


def settle_memory() -> None:
    """
    Collect garbage once, then exclude everything alive from later collections (gc.freeze).

    The NLP, CasADi, numpy and rclpy leave about a million long-lived objects, and a full
    collection over them took 25-70 ms with the GIL held: every 1.6 s under a 350-marker flood
    the cmd_vel timer missed a period (p99 90 ms against 53 ms with the heap frozen).
    """
    gc.collect()
    gc.freeze()


class BackgroundBuild:
    """One :meth:`prepare` of a planner in a daemon thread; ``result`` is its output or error."""

    def __init__(self, planner: ReconfigurablePlanner, config: PlannerConfig) -> None:
        self.config = config
        self.result: Any = None
        self.failed = False
        self._thread = threading.Thread(
            target=self._work, args=(planner,), name="ugv_ps_planner.nlp_build", daemon=True
        )
        self._thread.start()

    def _work(self, planner: ReconfigurablePlanner) -> None:
        try:
            self.result = planner.prepare(self.config)
        except Exception as exc:  # noqa: BLE001 - reported by the node; the old NLP stays
            self.result, self.failed = exc, True

    @property
    def done(self) -> bool:
        """Return True once the build has finished (successfully or not)."""
        return not self._thread.is_alive()


class Reconfigurator:
    """
    Applies new planner settings from the planning thread (see the module docstring).

    ``log(level, text)`` reports what happened; ``applied`` is the configuration in use.
    """

    def __init__(
        self,
        planner: ReconfigurablePlanner,
        config: PlannerConfig,
        log: Callable[[str, str], None],
    ) -> None:
        self.planner = planner
        self.applied = config
        self._log = log
        self._wanted: Optional[PlannerConfig] = None
        self._build: Optional[BackgroundBuild] = None

    def step(self, config: Optional[PlannerConfig]) -> None:
        """Take new settings (or None) and advance: apply, start a build, or adopt one."""
        if config is not None:
            self._wanted = config
        wanted = self._wanted
        if wanted is None:
            return
        planner = self.planner
        if not planner.needs_rebuild(wanted):
            planner.reconfigure(wanted)
            self._adopted(wanted, "planner reconfigured")
            return
        build = self._build
        if build is None or build.config.rebuild_key() != wanted.rebuild_key():
            if build is None or build.done:
                self._build = BackgroundBuild(planner, wanted)
                self._log("info", "building a new NLP in the background; the current one "
                                  "keeps planning")
            return
        if not build.done:
            return
        self._build = None
        self._wanted = None
        if build.failed:
            self._log("error", f"NLP build failed, the old one stays: {build.result}")
            return
        planner.reconfigure(wanted, build.result)
        settle_memory()
        self._adopted(wanted, "planner reconfigured with the new NLP")

    def _adopted(self, config: PlannerConfig, text: str) -> None:
        self.applied = config
        self._wanted = None
        self._log("info", text)
