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
"""planner_node as a managed node: transitions over lifecycle_msgs/srv/ChangeState, launch-free."""

import math
import time

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.parameter import Parameter
from ros_helpers import RosHarness, wait_for
from test_ros_node import moving, Probe, twist_of
from ugv_ps_planner.ros.planner_node import PlannerNode


def call(node, client, request, timeout=30.0):
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(request)
    assert wait_for(future.done, timeout), "no service reply"
    return future.result()


def transition(probe, tid):
    client = probe._lifecycle_clients[0]
    return call(probe, client, ChangeState.Request(transition=Transition(id=tid))).success


def state(probe):
    return call(probe, probe._lifecycle_clients[1], GetState.Request()).current_state.label


def managed(ros, extra=()):
    node = ros.add(PlannerNode(context=ros.context, parameter_overrides=[
        Parameter("autostart", value=False), *extra]))
    probe = ros.add(Probe(ros.context))
    probe._lifecycle_clients = (
        probe.create_client(ChangeState, "/ugv_ps_planner/change_state"),
        probe.create_client(GetState, "/ugv_ps_planner/get_state"),
    )
    ros.start()
    return node, probe


def commands_during(probe, seconds):
    with probe.lock:
        start = len(probe.cmds)
    time.sleep(seconds)
    with probe.lock:
        return [twist_of(m) for _, m in probe.cmds[start:]]


def test_transitions_build_publish_stop_and_release():
    with RosHarness() as ros:
        node, probe = managed(ros)
        assert state(probe) == "unconfigured"
        assert not hasattr(node, "planner")
        assert commands_during(probe, 0.5) == []
        # configure: the NLP is built, inputs are taken, nothing is commanded.
        assert transition(probe, Transition.TRANSITION_CONFIGURE)
        assert state(probe) == "inactive" and node.planner is not None
        assert wait_for(lambda: node._frame == "odom", 5.0)
        probe.goal_pub.publish(probe.goal(4.0, 0.0, 0.0))
        assert commands_during(probe, 0.6) == []
        # A goal while inactive is not kept (and counted as dropped).
        assert node._goal is None and node._throttle.counts.get("drop:goal_inactive", 0) >= 1
        # activate: commands flow and the vehicle is driven to the goal.
        assert transition(probe, Transition.TRANSITION_ACTIVATE)
        assert state(probe) == "active"
        probe.goal_pub.publish(probe.goal(4.0, 0.0, 0.0))
        assert wait_for(lambda: moving(probe), 20.0)
        # deactivate: exactly one zero, then silence.
        with probe.lock:
            before = len(probe.cmds)
        assert transition(probe, Transition.TRANSITION_DEACTIVATE)
        time.sleep(0.8)
        with probe.lock:
            after = [twist_of(m) for _, m in probe.cmds[before:]]
        tail = after[-1:]
        assert tail and tail[0].linear.x == 0.0 and tail[0].angular.z == 0.0
        assert all(math.isfinite(c.linear.x) for c in after)
        assert commands_during(probe, 0.6) == []
        # cleanup: back to unconfigured, everything released; configure again works.
        assert transition(probe, Transition.TRANSITION_CLEANUP)
        assert state(probe) == "unconfigured" and node.planner is None
        assert not node._plan_thread.is_alive()
        assert transition(probe, Transition.TRANSITION_CONFIGURE)
        assert transition(probe, Transition.TRANSITION_ACTIVATE)
        assert wait_for(lambda: len(commands_during(probe, 0.3)) > 0, 5.0)
        # shutdown from active: a zero, then finalized and silent.
        assert transition(probe, Transition.TRANSITION_ACTIVE_SHUTDOWN)
        assert state(probe) == "finalized"
        assert commands_during(probe, 0.6) == []
        # Every transition ran inside the executor: its spin thread is still alive.
        assert ros.spinning()


def test_configure_refuses_invalid_parameters_and_stays_unconfigured():
    with RosHarness() as ros:
        # Each value is in its range; together they are inconsistent (build_configs refuses).
        _, probe = managed(ros, [Parameter("max_markers", value=2000)])
        assert not transition(probe, Transition.TRANSITION_CONFIGURE)
        assert state(probe) == "unconfigured"
        assert commands_during(probe, 0.4) == []


def test_an_unmanaged_node_is_active_at_once():
    with RosHarness() as ros:
        node = ros.add(PlannerNode(context=ros.context))
        assert node.lifecycle_state == "active"
        probe = ros.add(Probe(ros.context))
        ros.start()
        assert wait_for(lambda: len(commands_during(probe, 0.2)) > 0, 5.0)
