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
Baseline local planners for the closed-loop benchmark.

Both implement :class:`ugv_ps_planner.planning.protocol.LocalPlanner`, like the pseudospectral
planner,
so the simulator can drive any of them:

* :class:`YuanShimPlanner` (``yuan_shim``): a parametric polynomial replanner after Yuan & Shim
  (2013): quintic flat outputs to the goal plus a free bump term whose coefficients are chosen,
  at sampling times, as the admissible point nearest the origin outside the collision circles.
* :class:`DWAPlanner` (``dwa``): a dynamic-window reactive planner after Fox, Burgard & Thrun
  (1997) in the manner of Nav2's DWB controller.

Both derive from :class:`~ugv_ps_planner.baselines.base.BaselinePlanner` (goal bookkeeping, the
inputs without a state, holds, the brake and the in-place turn) and estimate obstacle velocities
themselves from position-only observations with
:class:`ugv_ps_planner.obstacles.tracking.ObstacleTracker`. :func:`make` builds either by name,
taking the
settings they share with the PS planner's configuration.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Optional

from .base import BaselinePlanner
from .dwa import DWAConfig, DWAPlanner
from .yuan_shim import YuanShimConfig, YuanShimPlanner
from ..core.datatypes import Workspace
from ..models.vehicle import VehicleParams

__all__ = [
    "BaselinePlanner",
    "DWAConfig",
    "DWAPlanner",
    "YuanShimConfig",
    "YuanShimPlanner",
    "BASELINES",
    "SHARED_FIELDS",
    "make",
]

#: Planner name -> (planner class, config class).
BASELINES = {"yuan_shim": (YuanShimPlanner, YuanShimConfig), "dwa": (DWAPlanner, DWAConfig)}

#: Settings taken over from another planner's configuration (e.g. the PS planner's), by name.
SHARED_FIELDS = {
    "yuan_shim": ("goal_tolerance", "yaw_tolerance", "margin", "replan_period", "tracker"),
    "dwa": ("goal_tolerance", "yaw_tolerance", "margin", "tracker"),
}


def make(
    kind: str,
    vehicle: Optional[VehicleParams] = None,
    workspace: Optional[Workspace] = None,
    config: Any = None,
) -> BaselinePlanner:
    """
    Build the baseline named ``kind`` (``yuan_shim`` or ``dwa``).

    Parameters
    ----------
    kind : str
        Planner name.
    vehicle : VehicleParams, optional
        Vehicle geometry and limits.
    workspace : Workspace, optional
        Bounds of the reference point.
    config : object, optional
        The baseline's own config (used as is), or any object with some of the attributes in
        ``SHARED_FIELDS[kind]`` (e.g. the PS planner's config: goal tolerances, margin, tracker
        settings), which then override the baseline's defaults.

    Returns
    -------
    BaselinePlanner
        A :class:`YuanShimPlanner` or a :class:`DWAPlanner`.

    """
    if kind not in BASELINES:
        raise ValueError(f"unknown baseline {kind!r}: choose one of {', '.join(BASELINES)}")
    planner_cls, config_cls = BASELINES[kind]
    if config is None or isinstance(config, config_cls):
        own = config
    else:
        shared = {
            name: getattr(config, name) for name in SHARED_FIELDS[kind] if hasattr(config, name)
        }
        own = dataclasses.replace(config_cls(), **shared)  # replace() re-runs the validation
    return planner_cls(vehicle, own, workspace)
