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
The numeric environment of a run, and how to pin it so that results do not depend on the CPU.

The simulator's ``timing: iterations`` mode charges computation by IPOPT iterations, so the
load of the machine does not change a run. The CPU still can: NumPy picks, at import, SIMD
kernels for the CPU it finds (AVX2 and FMA on one machine, AVX-512 on another), its
OpenBLAS picks matrix kernels the same way (Haswell kernels here, others elsewhere), and so
does glibc's libm for ``sin``, ``exp`` and the like (FMA variants where the CPU has FMA). Those
round differently in the last bit, and a closed loop amplifies a last bit into a different
run: crowd seed 1 reaches its goal in 25.05 s with this machine's OpenBLAS kernels and in
28.5 s with an SSE one, as the committed table recorded on an earlier machine (README,
"Reproducibility").

:func:`pinned_environment` returns an environment that turns NumPy's run-time dispatch off
(every kernel is the baseline one compiled into the wheel, the same on every x86-64 CPU that
runs the wheel at all), fixes OpenBLAS's kernel and masks FMA and AVX from libm's choice.
The environment has to be set before NumPy and libm are loaded, so :func:`ensure_pinned`
re-executes the current program with it once.
:func:`describe` is the line a result file records.
"""

from __future__ import annotations

import os
import sys
from typing import Dict, List, Mapping, Optional, Sequence

#: Set (to "1") in a pinned process; :func:`ensure_pinned` re-executes only without it.
PINNED_FLAG = "UGV_PS_PINNED_NUMERICS"
#: Set to "0" to run unpinned (the machine's fastest kernels, results tied to the CPU).
OPT_OUT = "UGV_PS_PIN_NUMERICS"
#: The OpenBLAS kernel of a pinned run (NumPy's OpenBLAS reads it): an SSE3 kernel, which
#: every x86-64 CPU runs.
OPENBLAS_CORE = "Prescott"
#: glibc's libm picks FMA/AVX2 variants of ``sin``, ``exp`` and others by CPU (ifuncs): a
#: pinned run masks those features from the selection (glibc >= 2.26; others ignore it).
GLIBC_HWCAPS = "glibc.cpu.hwcaps=-AVX,-AVX2,-FMA,-FMA4,-AVX512F"


def _umath():
    """Return NumPy's compiled umath module (its place moved in NumPy 2)."""
    try:
        from numpy._core import _multiarray_umath as umath  # NumPy >= 2
    except ImportError:  # pragma: no cover - NumPy 1.x
        from numpy.core import _multiarray_umath as umath  # type: ignore[no-redef]
    return umath


def dispatch_targets() -> List[str]:
    """Return the SIMD targets NumPy can dispatch to at run time (beyond its baseline)."""
    return [str(name) for name in getattr(_umath(), "__cpu_dispatch__", [])]


def active_targets() -> List[str]:
    """Return the dispatch targets this process's NumPy uses (its CPU has them, none disabled)."""
    features = getattr(_umath(), "__cpu_features__", {})
    return [name for name in dispatch_targets() if features.get(name)]


def pinned_environment(base: Optional[Mapping[str, str]] = None) -> Dict[str, str]:
    """
    Return ``base`` (default: ``os.environ``) with the numeric environment pinned.

    Parameters
    ----------
    base : mapping, optional
        The environment to extend.

    Returns
    -------
    dict
        With ``NPY_DISABLE_CPU_FEATURES`` naming every dispatch target of the installed NumPy,
        ``OPENBLAS_CORETYPE`` set to :data:`OPENBLAS_CORE`, :data:`GLIBC_HWCAPS` added to
        ``GLIBC_TUNABLES`` and :data:`PINNED_FLAG` set.

    """
    env = dict(os.environ if base is None else base)
    env["NPY_DISABLE_CPU_FEATURES"] = " ".join(dispatch_targets())
    env["OPENBLAS_CORETYPE"] = OPENBLAS_CORE
    tunables = [t for t in env.get("GLIBC_TUNABLES", "").split(":")
                if t and not t.startswith("glibc.cpu.hwcaps=")]
    env["GLIBC_TUNABLES"] = ":".join([*tunables, GLIBC_HWCAPS])
    env[PINNED_FLAG] = "1"
    return env


def is_pinned() -> bool:
    """Whether this process runs pinned (no NumPy dispatch target in use, the flag set)."""
    return (os.environ.get(PINNED_FLAG) == "1" and not active_targets()
            and os.environ.get("OPENBLAS_CORETYPE") == OPENBLAS_CORE
            and GLIBC_HWCAPS in os.environ.get("GLIBC_TUNABLES", ""))


def program_argv() -> List[str]:
    """Return the arguments that start this program again after the interpreter's path."""
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    if spec is not None and spec.name:  # python -m package.module ...
        name = spec.name[: -len(".__main__")] if spec.name.endswith(".__main__") else spec.name
        return ["-m", name, *sys.argv[1:]]
    return list(sys.argv)


def ensure_pinned(argv: Optional[Sequence[str]] = None) -> None:
    """
    Re-execute the running program with the pinned environment, unless it has it already.

    Nothing happens in a pinned process, or when :data:`OPT_OUT` is ``0``. ``argv`` defaults
    to :func:`program_argv` (a script, a console entry point or ``python -m``).
    """
    if os.environ.get(PINNED_FLAG) == "1" or os.environ.get(OPT_OUT) == "0":
        return
    args = program_argv() if argv is None else list(argv)
    sys.stdout.flush()
    sys.stderr.flush()
    os.execve(sys.executable, [sys.executable, *args], pinned_environment())


def describe() -> str:
    """Return one line naming NumPy, its kernels in use and OpenBLAS's kernel setting."""
    import numpy as np

    active = active_targets()
    kernels = "+".join(active) if active else "baseline only"
    core = os.environ.get("OPENBLAS_CORETYPE", "auto")
    libm = "libm baseline" if GLIBC_HWCAPS in os.environ.get("GLIBC_TUNABLES", "") else "libm auto"
    pinned = "pinned" if is_pinned() else "not pinned"
    return (f"NumPy {np.__version__} ({kernels}), OpenBLAS core {core}, {libm}, "
            f"numerics {pinned}")
