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
A recorder node: the run's topics over DDS into an MCAP bag (:class:`~..sim.bag.BagWriter`).

Every topic is subscribed raw (rclpy hands over the CDR sample, nothing is deserialized), so
the bag holds exactly what was on the wire, stamped with the node clock (simulated time under
``use_sim_time``). The topics are those of a run (``RUN_TOPICS``): the planner's inputs and
outputs with their absolute names; one that nobody publishes is simply absent from the bag.
"""

from __future__ import annotations

from typing import Any, List, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy,
    qos_profile_sensor_data,
    QoSProfile,
    ReliabilityPolicy,
)
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import MarkerArray

from ..sim.bag import BagWriter

_RELIABLE = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
_LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)


def run_topics(stamped: bool = False) -> List[Tuple[str, Any, QoSProfile]]:
    """Return ``(topic, message class, QoS)`` of every topic of a run."""
    return [
        ("/odom", Odometry, qos_profile_sensor_data),
        ("/ground_truth/odom", Odometry, qos_profile_sensor_data),
        ("/goal_pose", PoseStamped, _RELIABLE),
        ("/obstacles", MarkerArray, _RELIABLE),
        ("/scan", LaserScan, qos_profile_sensor_data),
        ("/map", OccupancyGrid, _LATCHED),
        ("/plan", Path, _RELIABLE),
        ("/cmd_vel", TwistStamped if stamped else Twist, _RELIABLE),
        ("/diagnostics", DiagnosticArray, _RELIABLE),
        ("/ugv_ps_planner/predicted_obstacles", MarkerArray, _RELIABLE),
        ("/clock", Clock, _RELIABLE),
    ]


def type_name(cls: Any) -> str:
    """Return the ROS type name (``pkg/msg/Name``) of an rclpy message class."""
    return f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"


class BagRecorder(Node):
    """
    Record topics into an MCAP bag until :meth:`close` (see the module docstring).

    Parameters
    ----------
    path : str
        The ``.mcap`` file.
    topics : sequence of (str, type, QoSProfile), optional
        What to record (default :func:`run_topics`).

    """

    def __init__(
        self, path: str, topics: Sequence[Tuple[str, Any, QoSProfile]] = (),
        stamped: bool = False, **kwargs: Any,
    ) -> None:
        super().__init__("ugv_ps_bag_recorder", **kwargs)
        self.bag = BagWriter(path)
        self.errors = 0
        for topic, cls, qos in topics or run_topics(stamped):
            self.create_subscription(
                cls, topic, self._writer(topic, type_name(cls)), qos, raw=True
            )

    def _writer(self, topic: str, msgtype: str) -> Any:
        def write(data: bytes) -> None:
            try:
                self.bag.write(topic, msgtype, data, self.get_clock().now().nanoseconds)
            except ValueError:
                self.errors += 1  # closed while a sample was in flight

        return write

    def close(self) -> None:
        """Finish the bag file."""
        self.bag.close()
