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
Machine load: the named closed-loop suite in wall-clock timing beside CPU-bound processes.

    python bench/machine_load.py [--burners 2] [--name machine_load]

Starts ``--burners`` processes that spin on arithmetic for the whole run (what perception,
logging and a browser do to a vehicle computer), then runs ``bench/closed_loop.py --named
--count 0 --planners ps --timing wall --jobs 1`` in the same machine. Wall-clock timing is the
node's default: here the solver's budget is real time, so the verdicts are those of a loaded
computer (and may differ from run to run; the iterations-timed suites are the reproducible
ones). The load average during the run is written beside the table. Results go to
``bench/results/<name>.{md,json}``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
from pathlib import Path
import subprocess
import sys
import time
from typing import List

RESULTS = Path(__file__).resolve().parent / "results"


def burn(stop_at: float) -> None:
    """Spin on arithmetic until ``stop_at`` (wall time)."""
    x = 0.0
    while time.time() < stop_at:
        for k in range(100_000):
            x += k * 1e-9


def main(argv: List[str]) -> int:
    """Run the suite under load and annotate its table with the load average."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--burners", type=int, default=2)
    parser.add_argument("--name", default="machine_load")
    parser.add_argument("--limit", type=float, default=3600.0, help="wall seconds at most")
    args = parser.parse_args(argv)
    stop_at = time.time() + args.limit
    burners = [multiprocessing.get_context("spawn").Process(target=burn, args=(stop_at,))
               for _ in range(args.burners)]
    for b in burners:
        b.start()
    time.sleep(5.0)
    before = os.getloadavg()
    start = time.time()
    command = [sys.executable, str(Path(__file__).with_name("closed_loop.py")), "--named",
               "--count", "0", "--planners", "ps", "--timing", "wall", "--jobs", "1",
               "--name", args.name]
    code = subprocess.call(command)
    after = os.getloadavg()
    for b in burners:
        b.terminate()
        b.join()
    note = (f"\nMachine load: {args.burners} CPU-bound processes ran beside the suite; load "
            f"average {before[0]:.1f} at the start, {after[0]:.1f} (1 min) / {after[1]:.1f} "
            f"(5 min) at the end, {time.time() - start:.0f} s. Command: `python "
            f"bench/machine_load.py --burners {args.burners} --name {args.name}`.\n")
    md = RESULTS / f"{args.name}.md"
    if md.exists():
        md.write_text(md.read_text(encoding="utf-8") + note, encoding="utf-8")
    print(note)
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
