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

"""Shared helpers for the benchmarks: machine description, statistics, result files."""

from __future__ import annotations

import datetime as _dt
import json
import os
from pathlib import Path
import platform
import statistics
import sys
from typing import Any, Dict, Iterable, List, Sequence

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
sys.path.insert(0, str(ROOT))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", "77")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from ugv_ps_planner.core import numerics  # noqa: E402


def pin_numerics(timing: str) -> None:
    """
    Restart a reproducible-mode benchmark once with pinned numerics (``core/numerics.py``).

    With ``timing`` ``"iterations"`` the table is then the same on any x86-64 CPU: NumPy's,
    OpenBLAS's and libm's CPU-specific kernels are off (``UGV_PS_PIN_NUMERICS=0`` keeps them).
    Wall-clock benchmarks keep the machine's kernels: they measure the machine.
    """
    if timing == "iterations":
        numerics.ensure_pinned()


def require_usable_domain() -> None:
    """
    End a ROS benchmark with exit code 2 and one line when ``ROS_DOMAIN_ID`` is unusable.

    The nodes refuse such a domain the same way (:func:`ugv_ps_planner.ros.runtime.
    domain_problem`); without this check Fast DDS would end the benchmark with exit code 1.
    """
    from ugv_ps_planner.ros.runtime import domain_problem

    problem = domain_problem(os.environ.get("ROS_DOMAIN_ID"))
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        sys.exit(2)


def machine() -> str:
    """One line describing the CPU, core count, Python and CasADi versions, and the date."""
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import casadi

    return (
        f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"CasADi {casadi.__version__}, {numerics.describe()}, {_dt.date.today().isoformat()}"
    )


def median(values: Iterable[float]) -> float:
    """Median of a non-empty iterable."""
    return float(statistics.median(list(values)))


def percentile(values: Sequence[float], q: float) -> float:
    """Return the q-th percentile, q in 0..100, with linear interpolation."""
    import numpy as np

    return float(np.percentile(np.asarray(values, dtype=float), q))


def markdown_table(headers: List[str], rows: List[List[Any]]) -> str:
    """Format a GitHub markdown table."""
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(str(c) for c in row) + " |")
    return "\n".join(lines)


def write_results(name: str, markdown: str, data: Dict[str, Any]) -> Path:
    """Write ``bench/results/<name>.md`` and ``.json``; return the markdown path."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    md_path = RESULTS / f"{name}.md"
    md_path.write_text(markdown + "\n", encoding="utf-8")
    (RESULTS / f"{name}.json").write_text(
        json.dumps(data, indent=1, default=float), encoding="utf-8"
    )
    return md_path
