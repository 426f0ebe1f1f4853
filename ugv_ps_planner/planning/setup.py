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
Set-up of a receding-horizon planner: its cost bounds, and the NLP it builds.

:func:`check_planner_setup` refuses settings whose memory or build cost would exceed the
stated bounds (the route grid, the NLP size) with the numbers and what to change.
:func:`build_optimizer` builds the NLP for a configuration; it touches no planner, so the ROS
node runs it in a background thread while the current NLP keeps planning.
"""

from __future__ import annotations

from dataclasses import replace
import math
from typing import Optional

from .config import PlannerConfig
from .problem import UGVTrajectoryOptimizer
from .problem_config import check_nlp_size
from .route import GridRouter
from .workspace import MAX_ROUTE_CELLS
from ..core.datatypes import Workspace
from ..models.vehicle import VehicleParams


def finest_route_resolution(workspace: Workspace) -> float:
    """
    Return the finest route resolution (rounded up to cm) whose grid stays within the bound.

    The grid has ``ceil(size / resolution) + 1`` points per axis, so the bound is met a little
    above ``sqrt(area / MAX_ROUTE_CELLS)``.
    """
    width = workspace.x_max - workspace.x_min
    height = workspace.y_max - workspace.y_min
    resolution = math.ceil(100.0 * math.sqrt(width * height / MAX_ROUTE_CELLS)) / 100.0
    while GridRouter.cell_count(workspace, resolution) > MAX_ROUTE_CELLS:
        resolution = round(resolution + 0.01, 2)
    return resolution


def check_planner_setup(
    config: PlannerConfig, vehicle: VehicleParams, workspace: Optional[Workspace]
) -> None:
    """
    Reject settings whose memory or build cost would exceed the stated bounds.

    The route grid must have at most ``MAX_ROUTE_CELLS`` cells over the workspace, and the NLP
    must stay within the bounds of :mod:`~ugv_ps_planner.planning.problem_config`
    (``MAX_NLP_VARIABLES`` variables, ``MAX_NLP_CONSTRAINTS`` constraints). Raises
    ``ValueError`` with the numbers and what to change. Without a ``workspace`` (a moving
    window, sized to the bound) only the NLP is checked.
    """
    cells = 0 if workspace is None else GridRouter.cell_count(workspace, config.route_resolution)
    if workspace is not None and cells > MAX_ROUTE_CELLS:
        width = workspace.x_max - workspace.x_min
        height = workspace.y_max - workspace.y_min
        finest = finest_route_resolution(workspace)
        raise ValueError(
            f"route_resolution: {config.route_resolution:g} m gives {cells:,} route cells over "
            f"the {width:g} x {height:g} m workspace, above the bound of {MAX_ROUTE_CELLS:,} "
            f"(about 50 MB); use route_resolution >= {finest:.2f} or a smaller workspace"
        )
    check_nlp_size(config.problem_config())


def build_optimizer(vehicle: VehicleParams, config: PlannerConfig) -> UGVTrajectoryOptimizer:
    """
    Build the NLP for ``config``, on the base's limits scaled by the control authority.

    Pure: it touches no planner, so it can run in a background thread while the current
    optimizer keeps planning (:meth:`RecedingHorizonPlanner.reconfigure` then adopts it).
    """
    limits = replace(
        vehicle,
        accel_max=vehicle.accel_max * config.control_authority,
        alpha_max=vehicle.alpha_max * config.control_authority,
    )
    optimizer = UGVTrajectoryOptimizer(limits, config.problem_config())
    # On the wall clock every size of the slot ladder is built now: one built at its first use
    # would stall that replan. Modelled timing does not charge the build, so it stays lazy.
    optimizer.prepare(ladder=config.timing == "wall")
    return optimizer
