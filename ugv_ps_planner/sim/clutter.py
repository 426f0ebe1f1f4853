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
Seeded generator of cluttered post fields (BARN-like worlds) as scenario documents.

:func:`post_field` draws posts by rejection sampling in a rectangle between start and goal,
keeping a minimum gap between post surfaces, and returns a scenario mapping that
:func:`~ugv_ps_planner.sim.scenario.parse_scenario` accepts. A route of the vehicle's width
through the field is not guaranteed; :func:`barn_score` scores a run the BARN way.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Any, Dict, List, Optional, Tuple

import numpy as np


@dataclass(frozen=True)
class FieldSpec:
    """Size and density of a post field."""

    length: float = field(default=16.0, metadata={"doc": "Field length along x, m."})
    width: float = field(default=8.0, metadata={"doc": "Field width along y, m."})
    posts: int = field(default=45, metadata={"doc": "Number of posts to place (at most)."})
    radius: Tuple[float, float] = field(
        default=(0.05, 0.10), metadata={"doc": "Range of post radii, m."}
    )
    gap: float = field(
        default=1.2, metadata={"doc": "Smallest distance between two post surfaces, m."}
    )
    lead: float = field(
        default=2.0, metadata={"doc": "Free distance before and after the field, m."}
    )


def post_field(
    seed: int, spec: FieldSpec = FieldSpec(), sensing_range: float = 8.0,
    time_limit: Optional[float] = None, name: Optional[str] = None,
) -> Dict[str, Any]:
    """
    Return a scenario mapping: start and goal on either side of a seeded field of posts.

    Parameters
    ----------
    seed
        Seed of the draw (the same seed gives the same field).
    spec
        Size and density; fewer posts than asked are placed when the gap does not allow more
        (after 200 rejections per post).
    sensing_range, time_limit, name
        Scenario fields (time limit default: 4x the straight-line time at 1 m/s plus 10 s).

    """
    rng = np.random.default_rng(seed)
    posts: List[Tuple[float, float, float]] = []
    lo, hi = spec.radius
    tries = 0
    while len(posts) < spec.posts and tries < 200 * spec.posts:
        tries += 1
        x = rng.uniform(spec.lead, spec.lead + spec.length)
        y = rng.uniform(-spec.width / 2, spec.width / 2)
        r = rng.uniform(lo, hi)
        if all(math.hypot(x - a, y - b) - r - c >= spec.gap for a, b, c in posts):
            posts.append((round(x, 3), round(y, 3), round(r, 3)))
    goal_x = 2 * spec.lead + spec.length
    half = spec.width / 2 + 4.0
    return {
        "name": name or f"posts_{seed}",
        "description": f"{len(posts)} seeded posts (seed {seed}) in a "
                       f"{spec.length:g} m x {spec.width:g} m field",
        "bounds": {"x": [-3.0, goal_x + 3.0], "y": [-half, half]},
        "start": {"x": 0.0, "y": 0.0, "yaw": 0.0},
        "goal": {"x": goal_x, "y": 0.0, "yaw": 0.0},
        "obstacles": [{"x": x, "y": y, "radius": r} for x, y, r in posts],
        "sensing_range": sensing_range,
        "time_limit": time_limit if time_limit is not None else 4.0 * goal_x + 10.0,
        "seed": seed,
    }


def barn_score(reached: bool, time: Optional[float], optimal_time: float) -> float:
    """
    Return the BARN benchmark's score of one run (at most 0.5).

    ``success x optimal_time / clip(time, 2 optimal_time, 8 optimal_time)``, with the optimal
    time the reference path length over ``v_max``.
    """
    if not reached or time is None or not math.isfinite(time) or optimal_time <= 0.0:
        return 0.0
    return float(optimal_time / np.clip(time, 2.0 * optimal_time, 8.0 * optimal_time))
