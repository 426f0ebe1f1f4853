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
Test configuration: keep every DDS participant on loopback, with a domain of its own.

This runs before any test module imports rclpy, which is what makes the settings stick.

With pytest-xdist (``make test`` runs two workers, ``--dist loadgroup``), every test of a
``test_ros_*`` module is in one group, so one worker runs all of them, one at a time: they
are closed loops on the wall clock (the planner and the simulated world in one process, bound
by one GIL, about one core), and no two of them share the loopback DDS traffic or a domain.
The other worker runs the solver and simulator tests beside them.
"""

import os

import pytest

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(40 + os.getpid() % 50))
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")


#: The xdist group of the tests that start ROS nodes (see the module docstring).
ROS_GROUP = "ros"


def pytest_collection_modifyitems(config: pytest.Config, items: list) -> None:
    """Put every test of a ``test_ros_*`` module into the ROS group (one worker, in turn)."""
    for item in items:
        if item.path.name.startswith("test_ros_"):
            item.add_marker(pytest.mark.xdist_group(ROS_GROUP))
