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
import platform
import sys
from typing import Dict, List, Mapping, Optional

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
    env.pop("NPY_ENABLE_CPU_FEATURES", None)  # NumPy refuses to import with both set
    env["NPY_DISABLE_CPU_FEATURES"] = " ".join(dispatch_targets())
    env["OPENBLAS_CORETYPE"] = OPENBLAS_CORE
    tunables = [t for t in env.get("GLIBC_TUNABLES", "").split(":")
                if t and not t.startswith("glibc.cpu.hwcaps=")]
    env["GLIBC_TUNABLES"] = ":".join([*tunables, GLIBC_HWCAPS])
    env[PINNED_FLAG] = "1"
    return env


def machine_environment(base: Optional[Mapping[str, str]] = None) -> Dict[str, str]:
    """
    Return ``base`` (default: ``os.environ``) with every kernel choice left to the machine.

    The inverse of :func:`pinned_environment`, for a child process that must run on the
    machine's own kernels (a wall-clock run, or a test that compares both). A reproducible-mode
    program started with it pins itself again (:func:`ensure_pinned`).

    Parameters
    ----------
    base : mapping, optional
        The environment to start from.

    Returns
    -------
    dict
        Without the NumPy CPU-feature variables, ``OPENBLAS_CORETYPE``, :data:`PINNED_FLAG`
        and :data:`OPT_OUT`, and with :data:`GLIBC_HWCAPS`-style masks taken out of
        ``GLIBC_TUNABLES`` (other tunables kept).

    """
    env = dict(os.environ if base is None else base)
    for key in ("NPY_DISABLE_CPU_FEATURES", "NPY_ENABLE_CPU_FEATURES", "OPENBLAS_CORETYPE",
                PINNED_FLAG, OPT_OUT):
        env.pop(key, None)
    tunables = [t for t in env.pop("GLIBC_TUNABLES", "").split(":")
                if t and not t.startswith("glibc.cpu.hwcaps=")]
    if tunables:
        env["GLIBC_TUNABLES"] = ":".join(tunables)
    return env


def supported() -> bool:
    """Whether pinning applies here: Linux on x86-64 (the OpenBLAS core and glibc tunable)."""
    return sys.platform.startswith("linux") and platform.machine().lower() in ("x86_64", "amd64")


def is_pinned() -> bool:
    """Whether this process runs pinned (no NumPy dispatch target in use, the flag set)."""
    return (supported() and os.environ.get(PINNED_FLAG) == "1" and not active_targets()
            and os.environ.get("OPENBLAS_CORETYPE") == OPENBLAS_CORE and _libm_masked())


def _libm_masked() -> bool:
    """Whether this process's glibc tunables mask FMA and AVX from libm (:data:`GLIBC_HWCAPS`)."""
    return GLIBC_HWCAPS in os.environ.get("GLIBC_TUNABLES", "")


def program_argv() -> Optional[List[str]]:
    """
    Return the arguments that start this program again after the interpreter's path.

    They are the interpreter's own (``sys.orig_argv``: its flags, ``-m module`` or ``-c code``
    kept); None for a program read from standard input, which cannot be read twice.
    """
    args = list(getattr(sys, "orig_argv", [sys.executable, *sys.argv]))[1:]
    return None if sys.argv[:1] == ["-"] else args


def ensure_pinned() -> None:
    """
    Re-execute the running program (:func:`program_argv`) with the pinned environment.

    Nothing happens in a pinned process, when :data:`OPT_OUT` is ``0``, off Linux x86-64
    (:func:`supported`), or for a program read from standard input (a warning says it runs
    unpinned).
    """
    if os.environ.get(PINNED_FLAG) == "1" or os.environ.get(OPT_OUT) == "0" or not supported():
        return
    args = program_argv()
    if args is None:
        print("warning: a program read from stdin cannot be restarted with pinned numerics; "
              "it runs unpinned", file=sys.stderr)
        return
    sys.stdout.flush()
    sys.stderr.flush()
    os.execve(sys.executable, [sys.executable, *args], pinned_environment())


def describe() -> str:
    """Return one line naming NumPy, its kernels in use, OpenBLAS's and libm's settings."""
    import numpy as np

    active = active_targets()
    kernels = "+".join(active) if active else "baseline only"
    core = os.environ.get("OPENBLAS_CORETYPE", "auto")
    libm = "libm baseline" if _libm_masked() else "libm auto"
    pinned = "pinned" if is_pinned() else "not pinned"
    return (f"NumPy {np.__version__} ({kernels}), OpenBLAS core {core}, {libm}, "
            f"numerics {pinned}")
