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

"""A short fuzz of planner_node's inputs (the 10-minute soak is ``bench/fuzz_soak.py``)."""

import math
import time

from fuzzing import FuzzPeer, message_strategy, run_fuzz
from ros_helpers import RosHarness
from ugv_ps_planner.ros.planner_node import PlannerNode


def test_fuzzed_messages_raise_nothing_and_never_yield_a_nonfinite_command():
    with RosHarness() as ros:
        node = ros.add(PlannerNode(context=ros.context))
        peer = ros.add(FuzzPeer(ros.context))
        ros.start()
        time.sleep(0.5)
        sent = run_fuzz(peer, 15.0, message_strategy(), rate=200.0)
        time.sleep(0.5)
        counts = dict(node._throttle.counts)
        assert sent > 200
        assert not [k for k in counts if k.startswith("exception:")], counts
        assert node.dropped_messages > 50
        assert node.nonfinite_commands == 0
        commands = peer.commands
        assert commands and all(math.isfinite(v) and math.isfinite(w) for v, w in commands)
