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
"""Tests of the pinned numeric environment (core/numerics.py)."""

import os
import subprocess
import sys
import textwrap

from ugv_ps_planner.core import numerics

#: A computation whose last bits depend on the OpenBLAS kernel (and so on the CPU).
PRODUCT = textwrap.dedent("""
    import hashlib
    import numpy as np
    from ugv_ps_planner.core import numerics
    r = np.random.default_rng(0)
    a, b = r.standard_normal((97, 61)), r.standard_normal((61, 83))
    print(hashlib.sha1((a @ b).tobytes()).hexdigest(), numerics.is_pinned())
""")


def _run(code, env):
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         timeout=120, check=True)
    return out.stdout.split()


def _clean_env(**extra):
    env = numerics.machine_environment()
    env.update(extra)
    return env


def test_the_machine_environment_undoes_the_pin_and_keeps_everything_else():
    base = {"PATH": "/bin", "GLIBC_TUNABLES": "glibc.malloc.check=3",
            "NPY_ENABLE_CPU_FEATURES": "X86_V3"}
    pinned = numerics.pinned_environment(base)
    assert pinned["GLIBC_TUNABLES"].endswith(numerics.GLIBC_HWCAPS)
    back = numerics.machine_environment({**pinned, numerics.OPT_OUT: "0"})
    assert back == {"PATH": "/bin", "GLIBC_TUNABLES": "glibc.malloc.check=3"}
    assert "GLIBC_TUNABLES" not in numerics.machine_environment(
        {"GLIBC_TUNABLES": numerics.GLIBC_HWCAPS})


def test_the_pinned_environment_turns_every_numpy_dispatch_target_off():
    env = numerics.pinned_environment({})
    assert env["NPY_DISABLE_CPU_FEATURES"].split() == numerics.dispatch_targets()
    assert env["OPENBLAS_CORETYPE"] == numerics.OPENBLAS_CORE
    assert env["GLIBC_TUNABLES"] == numerics.GLIBC_HWCAPS
    assert env[numerics.PINNED_FLAG] == "1"
    assert "NPY_ENABLE_CPU_FEATURES" not in numerics.pinned_environment(
        {"NPY_ENABLE_CPU_FEATURES": "X86_V3"})
    mixed = numerics.pinned_environment({"GLIBC_TUNABLES": "glibc.malloc.check=0:"
                                                           "glibc.cpu.hwcaps=-SSE4_2"})
    assert mixed["GLIBC_TUNABLES"] == f"glibc.malloc.check=0:{numerics.GLIBC_HWCAPS}"
    code = "from ugv_ps_planner.core import numerics; print(numerics.active_targets())"
    assert _run(code, numerics.pinned_environment(_clean_env())) == ["[]"]


def test_the_machine_picks_the_kernels_unpinned_and_not_pinned():
    # Two machines are emulated by the OpenBLAS kernel each would pick for itself (an AVX one
    # needs a CPU with AVX).
    cores = ("Sandybridge", "Nehalem") if " avx " in f" {_cpu_flags()} " else ("Nehalem",)
    machines = [_clean_env(OPENBLAS_CORETYPE=core) for core in cores]
    unpinned = [_run(PRODUCT, env) for env in machines]
    if len(unpinned) == 2:
        assert unpinned[0][0] != unpinned[1][0]  # the last bits differ: the test can fail
    pinned = [_run(PRODUCT, numerics.pinned_environment(env)) for env in machines]
    # Pinned, every machine computes what the pinned kernel computes, whatever its own.
    reference = _run(PRODUCT, _clean_env(OPENBLAS_CORETYPE=numerics.OPENBLAS_CORE))[0]
    assert [p[0] for p in pinned] == [reference] * len(machines)
    assert all(p[1] == "True" for p in pinned)


def test_ensure_pinned_re_executes_the_program_once_unless_opted_out(tmp_path):
    script = tmp_path / "prog.py"
    script.write_text(textwrap.dedent("""
        import os, sys
        from ugv_ps_planner.core import numerics
        print("start", flush=True)
        numerics.ensure_pinned()
        print(numerics.is_pinned(), sys.argv[1:], os.environ.get("OPENBLAS_CORETYPE"))
    """))
    run = subprocess.run([sys.executable, str(script), "a", "b"], env=_clean_env(),
                         capture_output=True, text=True, timeout=120, check=True)
    assert run.stdout.split("\n")[:3] == ["start", "start",
                                          f"True ['a', 'b'] {numerics.OPENBLAS_CORE}"]
    run = subprocess.run([sys.executable, str(script)], env=_clean_env(**{numerics.OPT_OUT: "0"}),
                         capture_output=True, text=True, timeout=120, check=True)
    assert run.stdout.split("\n")[:2] == ["start", "False [] None"]
    # python -c CODE and interpreter flags come back as they were; a NumPy feature request of
    # the user's (which NumPy refuses beside the pin) is dropped.
    code = script.read_text() + "\nprint(sys.flags.dont_write_bytecode)"
    run = subprocess.run([sys.executable, "-B", "-c", code, "z"],
                         env=_clean_env(NPY_ENABLE_CPU_FEATURES="X86_V3"),
                         capture_output=True, text=True, timeout=120, check=True)
    assert run.stdout.split("\n")[:4] == ["start", "start",
                                          f"True ['z'] {numerics.OPENBLAS_CORE}", "1"]


def test_describe_names_numpy_its_kernels_and_whether_pinned():
    line = _run("from ugv_ps_planner.core import numerics; print(numerics.describe())",
                numerics.pinned_environment(_clean_env()))
    assert " ".join(line).endswith("(baseline only), OpenBLAS core Prescott, libm baseline, "
                                   "numerics pinned")


def test_program_argv_starts_a_module_run_as_a_module_again(tmp_path):
    (tmp_path / "pkg_probe").mkdir()
    (tmp_path / "pkg_probe" / "__init__.py").write_text("")
    (tmp_path / "pkg_probe" / "main.py").write_text(textwrap.dedent("""
        from ugv_ps_planner.core import numerics
        print(numerics.program_argv())
    """))
    env = _clean_env(PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]))
    run = subprocess.run([sys.executable, "-m", "pkg_probe.main", "x"], env=env,
                         capture_output=True, text=True, timeout=120, check=True)
    assert run.stdout.strip() == "['-m', 'pkg_probe.main', 'x']"


def test_libm_s_cpu_specific_variants_are_masked_when_pinned():
    code = textwrap.dedent("""
        import hashlib, math, random
        r = random.Random(0)
        xs = [r.uniform(-10.0, 10.0) for _ in range(20000)]
        print(hashlib.sha1(repr([math.sin(x) + math.exp(x) for x in xs]).encode()).hexdigest())
    """)
    # This machine, and one without FMA and AVX (its libm would pick the SSE2 variants).
    machines = [_clean_env(), _clean_env(GLIBC_TUNABLES=numerics.GLIBC_HWCAPS)]
    unpinned = [_run(code, env) for env in machines]
    pinned = [_run(code, numerics.pinned_environment(env)) for env in machines]
    assert pinned[0] == pinned[1]
    assert unpinned[1] == pinned[0]
    if " fma " in f" {_cpu_flags()} ":  # then this machine's libm picks other variants
        assert unpinned[0] != unpinned[1]


def _cpu_flags():
    try:
        with open("/proc/cpuinfo", encoding="ascii") as info:
            return next((line.split(":", 1)[1] for line in info if line.startswith("flags")), "")
    except OSError:
        return ""
