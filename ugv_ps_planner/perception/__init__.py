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
Perception: what a vehicle's sensors give, turned into obstacles of the protocol (ROS-free).

* :mod:`.scan` -- laser scans (REP 117 ranges), their checks and bounds, beams to points;
* :mod:`.pose_history` -- the odometry pose at a scan's stamp, interpolated;
* :mod:`.segmentation` -- adaptive-breakpoint clusters and circle fits;
* :mod:`.occupancy` -- occupancy grids (map_server maps): checks, bounds, occupied cells;
* :mod:`.world_model` -- the world model: a static memory of scan returns with ray carving,
  map cells, and the moving clusters as tracked circles.
"""
