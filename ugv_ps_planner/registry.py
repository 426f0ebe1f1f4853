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
The one registry of local planners: a name, and how to build that planner.

The simulator, the command-line programs and the benchmarks build planners by name through
:func:`make_planner`; :data:`PLANNERS` is the list they offer. Every planner implements
:class:`~ugv_ps_planner.planning.protocol.LocalPlanner`.
"""

from __future__ import annotations

from typing import Any, Callable, Dict, Optional

from .baselines import make as make_baseline
from .core.datatypes import Workspace
from .models.vehicle import VehicleParams
from .planning.config import PlannerConfig
from .planning.protocol import LocalPlanner
from .planning.receding_horizon import RecedingHorizonPlanner


def _ps(vehicle: VehicleParams, workspace: Optional[Workspace], config: Any) -> LocalPlanner:
    return RecedingHorizonPlanner(vehicle, config, workspace)


def _baseline(kind: str) -> Callable[[VehicleParams, Optional[Workspace], Any], LocalPlanner]:
    def build(vehicle: VehicleParams, workspace: Optional[Workspace], config: Any
              ) -> LocalPlanner:
        return make_baseline(kind, vehicle, workspace, config)

    return build


#: Builders by name: ps (ours), yuan_shim and dwa (the baselines).
BUILDERS: Dict[str, Callable[[VehicleParams, Optional[Workspace], Any], LocalPlanner]] = {
    "ps": _ps,
    "yuan_shim": _baseline("yuan_shim"),
    "dwa": _baseline("dwa"),
}
#: The planner names, in the order the tables list them.
PLANNERS = tuple(BUILDERS)


def make_planner(
    kind: str,
    vehicle: Optional[VehicleParams] = None,
    workspace: Optional[Workspace] = None,
    config: Optional[PlannerConfig] = None,
) -> LocalPlanner:
    """
    Build the planner named kind.

    config is the PS planner's settings; the baselines take from it what they share
    (goal tolerances, margin, tracker settings). Without a ``workspace`` box the PS planner's
    workspace follows ``config.workspace`` (a window or the map's extent) and the baselines
    are unbounded.
    """
    if kind not in BUILDERS:
        raise ValueError(f"unknown planner {kind!r}: choose one of {', '.join(PLANNERS)}")
    return BUILDERS[kind](
        vehicle or VehicleParams(), workspace, config or PlannerConfig()
    )
