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

"""Hypothesis strategies for malformed planner inputs, and a peer node that publishes them."""

import math
import threading
import time

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import PoseStamped, Quaternion, Twist
from hypothesis import given, HealthCheck, Phase, settings, strategies as st
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from visualization_msgs.msg import Marker, MarkerArray

NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e308, -1e308, 5e-324, float("nan"), float("inf")]),
    st.floats(-60.0, 60.0),
    st.floats(-60.0, 60.0),
)
FRAMES = st.one_of(st.sampled_from(["odom", "odom", "odom", "", "map", "base_link"]),
                   st.text(max_size=6))
STAMPS = st.builds(Time, sec=st.integers(0, 2**31 - 1), nanosec=st.integers(0, 999_999_999))
DURATIONS = st.builds(Duration, sec=st.integers(-5, 5), nanosec=st.integers(0, 999_999_999))
QUATERNIONS = st.one_of(
    st.builds(Quaternion, x=NUMBERS, y=NUMBERS, z=NUMBERS, w=NUMBERS),
    st.just(Quaternion(x=0.0, y=0.0, z=0.0, w=0.0)),
    st.floats(-3.2, 3.2).map(lambda a: Quaternion(z=math.sin(a / 2), w=math.cos(a / 2))),
)


@st.composite
def odometry(draw) -> Odometry:
    """Draw odometry with any pose, orientation, twist, frame and stamp."""
    msg = Odometry()
    msg.header.frame_id = draw(FRAMES)
    msg.header.stamp = draw(st.one_of(STAMPS, st.just(Time())))
    msg.pose.pose.position.x = draw(NUMBERS)
    msg.pose.pose.position.y = draw(NUMBERS)
    msg.pose.pose.orientation = draw(QUATERNIONS)
    msg.twist.twist.linear.x = draw(NUMBERS)
    msg.twist.twist.angular.z = draw(NUMBERS)
    return msg


@st.composite
def goal(draw) -> PoseStamped:
    """Draw a goal with any position, orientation and frame."""
    msg = PoseStamped()
    msg.header.frame_id = draw(FRAMES)
    msg.pose.position.x = draw(NUMBERS)
    msg.pose.position.y = draw(NUMBERS)
    msg.pose.orientation = draw(QUATERNIONS)
    return msg


@st.composite
def marker(draw) -> Marker:
    """Draw a marker of any type and action, with any geometry, identity and lifetime."""
    m = Marker()
    m.header.frame_id = draw(FRAMES)
    m.header.stamp = draw(st.one_of(STAMPS, st.just(Time())))
    m.ns = draw(st.text(max_size=4))
    m.id = draw(st.integers(-3, 20))
    m.type = draw(st.sampled_from([Marker.CYLINDER, Marker.SPHERE, Marker.CUBE, Marker.ARROW, 42]))
    m.action = draw(st.sampled_from([Marker.ADD, Marker.DELETE, Marker.DELETEALL, 7]))
    m.pose.position.x = draw(NUMBERS)
    m.pose.position.y = draw(NUMBERS)
    m.pose.orientation = draw(QUATERNIONS)
    m.scale.x = draw(NUMBERS)
    m.lifetime = draw(DURATIONS)
    return m


def message_strategy():
    """Return the strategy of one (topic, message) pair: odometry, a goal or a MarkerArray."""
    arrays = st.lists(marker(), max_size=12).map(lambda ms: MarkerArray(markers=ms))
    return st.one_of(st.tuples(st.just("odom"), odometry()), st.tuples(st.just("goal"), goal()),
                     st.tuples(st.just("obstacles"), arrays))


class FuzzPeer(Node):
    """Publishes fuzzed messages (and a valid odometry stream); records every cmd_vel."""

    def __init__(self, context) -> None:
        super().__init__("fuzz_peer", context=context)
        self.pubs = {
            "odom": self.create_publisher(Odometry, "odom", qos_profile_sensor_data),
            "goal": self.create_publisher(PoseStamped, "goal_pose", 10),
            "obstacles": self.create_publisher(MarkerArray, "obstacles", 10),
        }
        self.commands = []
        self._lock = threading.Lock()
        self.create_subscription(Twist, "cmd_vel", self._on_cmd, 10)

    def _on_cmd(self, msg: Twist) -> None:
        with self._lock:
            self.commands.append((msg.linear.x, msg.angular.z))

    def publish(self, topic: str, msg) -> None:
        """Publish on one of the node's input topics."""
        self.pubs[topic].publish(msg)


def run_fuzz(peer: FuzzPeer, seconds: float, strategy, rate: float = 300.0,
             batch: int = 100) -> int:
    """
    Publish generated messages for about ``seconds``; return how many were sent.

    Hypothesis runs in batches of ``batch`` examples (generation only, no shrinking) until the
    time is up, so the run is bounded whatever the generation speed.
    """
    end = time.monotonic() + seconds
    sent = [0]
    valid = Odometry()
    valid.header.frame_id = "odom"
    valid.pose.pose.orientation.w = 1.0

    @settings(max_examples=batch, deadline=None, database=None, derandomize=False,
              phases=[Phase.generate], suppress_health_check=list(HealthCheck))
    @given(item=strategy)
    def fuzz(item) -> None:
        if time.monotonic() > end:
            return
        topic, msg = item
        peer.publish(topic, msg)
        if sent[0] % 5 == 0:
            valid.header.stamp = peer.get_clock().now().to_msg()
            peer.publish("odom", valid)
        sent[0] += 1
        time.sleep(1.0 / rate)

    while time.monotonic() < end:
        fuzz()
    return sent[0]
