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
Peer benchmark: the PS optimiser against a hand-written CasADi ``Opti`` multiple shooting.

    python bench/peers.py [--repeat 5] [--name peers]

Layouts: the thesis scenarios in ``scenarios/`` plus a wall of posts with one gap. Every
solver gets the same problem -- the same objective (``--objective``: ``time_effort``, the
planner's default, or pure minimum ``time``), the same bounds, the circles inflated by the same
margin, IPOPT with MUMPS -- and is timed interleaved, in one process:

* ``ps``: this project's optimiser at N = 20 (8 slots, or one per obstacle; between-node
  checks, dense verification included in its time);
* ``opti_ms_N``: multiple shooting with RK4 at N = 20 and 40, obstacle constraints at the
  shooting nodes only (what a hand-written script does); straight-line initial guess, as a
  user would write it.

Warm: the start moved 0.1 s along the previous solution, the previous primal (and, for Opti,
dual) given. Every answer is verified independently of its solver: the controls are
re-integrated (RK4, 1 ms) from the start and the clearance to the true obstacle motion is
taken on that fine grid. rockit is not installed by the project (an optional peer, left out
here: its multiple shooting is the same transcription as ``opti_ms``).
"""

from __future__ import annotations

import argparse
import math
import time
from typing import Any, Dict, List, Optional, Tuple

import casadi as ca
from common import machine, markdown_table, ROOT, write_results  # noqa: I100
import numpy as np
from ugv_ps_planner.planning.problem import UGVTrajectoryOptimizer
from ugv_ps_planner.sim.scenario import load_scenario, parse_scenario, Scenario

MARGIN = 0.05
SHIFT = 0.1


def layouts() -> List[Scenario]:
    """Return the thesis scenarios and a wall of posts with one gap."""
    out = [load_scenario(str(p)) for p in sorted((ROOT / "scenarios").glob("thesis_*.yaml"))]
    wall = [{"x": 10.0, "y": float(y), "radius": 0.5} for y in np.arange(-10.0, 10.1, 1.0)
            if abs(y - 3.0) > 1.2]
    out.append(parse_scenario({
        "name": "wall_with_gap", "start": {"x": 0.0, "y": 0.0, "yaw": 0.0},
        "goal": {"x": 20.0, "y": 0.0, "yaw": 0.0}, "obstacles": wall,
        "bounds": {"x": [-5, 25], "y": [-15, 15]}}, "wall_with_gap"))
    return out


def true_clearance(scenario: Scenario, times: np.ndarray, xy: np.ndarray) -> float:
    """Return the smallest surface clearance of the path to the true obstacle motion."""
    best = math.inf
    for ob in scenario.obstacles:
        pos = np.array([ob.position(float(t))[0] for t in times])
        gap = np.hypot(*(xy - pos).T) - ob.radius
        best = min(best, float(gap.min()))
    return best - scenario.vehicle.radius


def integrate(scenario: Scenario, x0: np.ndarray, times: np.ndarray, u: np.ndarray,
              dt: float = 1e-3) -> Tuple[np.ndarray, np.ndarray]:
    """Re-integrate piecewise-linear controls (RK4, ``dt``); return times and states."""
    fine = np.arange(0.0, times[-1] + 1e-12, dt)
    uf = np.column_stack([np.interp(fine, times, u[:, i]) for i in range(2)])
    x = np.asarray(x0, dtype=float).copy()
    out = [x.copy()]

    def f(s: np.ndarray, c: np.ndarray) -> np.ndarray:
        return np.array([s[3] * math.cos(s[2]), s[3] * math.sin(s[2]), s[4], c[0], c[1]])

    for k in range(len(fine) - 1):
        c = uf[k]
        k1 = f(x, c)
        k2 = f(x + 0.5 * dt * k1, c)
        k3 = f(x + 0.5 * dt * k2, c)
        k4 = f(x + dt * k3, c)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x.copy())
    return fine, np.array(out)


class OptiPeer:
    """Minimum-time multiple shooting with RK4 in CasADi Opti (a hand-written script)."""

    def __init__(self, scenario: Scenario, n: int, w_effort: float = 0.0) -> None:
        self.scenario, self.n = scenario, n
        veh = scenario.vehicle
        opti = ca.Opti()
        X = opti.variable(5, n + 1)
        U = opti.variable(2, n)
        T = opti.variable()
        self.x0 = opti.parameter(5)
        self.t0 = opti.parameter()
        dt = T / n

        def f(s: Any, c: Any) -> Any:
            return ca.vertcat(s[3] * ca.cos(s[2]), s[3] * ca.sin(s[2]), s[4], c[0], c[1])

        for k in range(n):
            s, c = X[:, k], U[:, k]
            k1 = f(s, c)
            k2 = f(s + dt / 2 * k1, c)
            k3 = f(s + dt / 2 * k2, c)
            k4 = f(s + dt * k3, c)
            opti.subject_to(X[:, k + 1] == s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
        opti.subject_to(X[:, 0] == self.x0)
        g = scenario.goal
        opti.subject_to(X[:, n] == ca.vertcat(g.x, g.y, g.yaw, 0, 0))
        opti.subject_to(opti.bounded(-veh.v_max if veh.v_min is None else veh.v_min, X[3, :],
                                     veh.v_max))
        opti.subject_to(opti.bounded(-veh.omega_max, X[4, :], veh.omega_max))
        opti.subject_to(opti.bounded(-veh.accel_max, U[0, :], veh.accel_max))
        opti.subject_to(opti.bounded(-veh.alpha_max, U[1, :], veh.alpha_max))
        opti.subject_to(opti.bounded(0.5, T, 200.0))
        for ob in scenario.obstacles:
            for k in range(n + 1):
                tk = self.t0 + k * dt
                ox = ob.x + ob.vx * tk if ob.waypoints is None else ob.position(0.0)[0][0]
                oy = ob.y + ob.vy * tk if ob.waypoints is None else ob.position(0.0)[0][1]
                r = ob.radius + veh.radius + MARGIN
                opti.subject_to((X[0, k] - ox) ** 2 + (X[1, k] - oy) ** 2 >= r * r)
        opti.minimize(T + w_effort * dt * ca.sumsqr(U))  # the PS objective's integral, MS form
        opti.solver("ipopt", {"print_time": False},
                    {"print_level": 0, "sb": "yes", "max_iter": 500})
        self.opti, self.X, self.U, self.T = opti, X, U, T
        self.last: Optional[Any] = None

    def solve(self, x0: np.ndarray, t0: float, warm: bool) -> Dict[str, Any]:
        """Solve (warm from the last solution, shifted by ``SHIFT``, when ``warm``)."""
        opti, n = self.opti, self.n
        opti.set_value(self.x0, x0)
        opti.set_value(self.t0, t0)
        if warm and self.last is not None:
            opti.set_initial(self.last.value_variables())
            opti.set_initial(opti.lam_g, self.last.value(opti.lam_g))
        else:
            g = self.scenario.goal
            line = np.linspace(x0[:2], [g.x, g.y], n + 1).T
            guess = np.vstack([line, np.full(n + 1, math.atan2(g.y - x0[1], g.x - x0[0])),
                               np.full(n + 1, 0.5 * self.scenario.vehicle.v_max),
                               np.zeros(n + 1)])
            opti.set_initial(self.X, guess)
            opti.set_initial(self.U, 0.0)
            dist = math.hypot(g.x - x0[0], g.y - x0[1])
            opti.set_initial(self.T, max(dist / (0.5 * self.scenario.vehicle.v_max), 1.0))
        t_start = time.perf_counter()
        try:
            sol = opti.solve()
            ok = True
        except RuntimeError:
            sol = opti.debug
            ok = False
        ms = (time.perf_counter() - t_start) * 1e3
        stats = opti.stats()
        if ok:
            self.last = sol
        T = float(sol.value(self.T))
        xs = np.asarray(sol.value(self.X))
        us = np.asarray(sol.value(self.U)).reshape(2, n)
        times = np.linspace(0.0, T, n + 1)
        u = np.vstack([us.T, us.T[-1:]])
        return {"ok": ok, "ms": ms, "iterations": int(stats.get("iter_count", -1)), "tf": T,
                "times": times, "u": u, "x0": xs[:, 0], "end": xs[:, -1]}


def verify(scenario: Scenario, x0: np.ndarray, t0: float, times: np.ndarray, u: np.ndarray,
           piecewise_constant: bool = False) -> Tuple[float, float]:
    """Return (end position error, true minimum clearance) of re-integrated controls."""
    if piecewise_constant:
        # Zero-order hold: repeat each interval's control at its start and just before its end.
        t2 = np.repeat(times, 2)[1:-1] - np.tile([0.0, 1e-9], len(times) - 1)
        u2 = np.repeat(u[:-1], 2, axis=0)
        times, u = t2, u2
    fine, states = integrate(scenario, x0, times, u)
    g = scenario.goal
    end = math.hypot(states[-1, 0] - g.x, states[-1, 1] - g.y)
    return end, true_clearance(scenario, fine + t0, states[:, :2])


def run_ps(scenario: Scenario, opt: UGVTrajectoryOptimizer, warm_from: Any) -> Dict[str, Any]:
    """One PS solve (cold, or warm from ``warm_from`` shifted by ``SHIFT``)."""
    if warm_from is None:
        x0, t0, obstacles = scenario.start, 0.0, scenario.obstacles_at_start()
        kw: Dict[str, Any] = {}
    else:
        xs, _ = warm_from.evaluate(np.array([SHIFT]))
        x0, t0 = np.asarray(xs[0]), SHIFT
        obstacles = [ob.shape(SHIFT) for ob in scenario.obstacles]
        kw = {"warm": warm_from, "shift": SHIFT}
    t_start = time.perf_counter()
    sol = opt.solve(x0, scenario.goal, obstacles, scenario.workspace, **kw)
    ms = (time.perf_counter() - t_start) * 1e3
    dense = np.linspace(0.0, sol.tf, 400)
    _, us = sol.evaluate(dense)
    return {"ok": bool(sol.success), "ms": ms, "iterations": int(sol.iterations),
            "tf": float(sol.tf), "times": dense, "u": np.asarray(us), "x0": np.asarray(x0),
            "t0": t0, "solution": sol}


def main() -> None:
    """Run the peers on every layout and write bench/results/<name>.{md,json}."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--name", default="peers")
    parser.add_argument("--objective", choices=("time", "time_effort"), default="time_effort",
                        help="the same objective for every solver (time_effort: the PS "
                             "planner's default, J = integral of 1 + w |u|^2)")
    args = parser.parse_args()
    rows: List[Dict[str, Any]] = []
    for sc in layouts():
        config = sc.problem_config(nodes=20, objective=args.objective, margin=MARGIN,
                                   slots=max(8, len(sc.obstacles)))
        opt = UGVTrajectoryOptimizer(sc.vehicle, config)
        w = config.w_effort if args.objective == "time_effort" else 0.0
        peers = {f"opti_ms_{n}": OptiPeer(sc, n, w) for n in (20, 40)}
        results: Dict[str, Dict[str, List[Any]]] = {}
        for _ in range(args.repeat):  # interleaved: one of each, then again
            cold = run_ps(sc, opt, None)
            warm = run_ps(sc, opt, cold["solution"]) if cold["ok"] else None
            results.setdefault("ps", {}).setdefault("cold", []).append(cold)
            results["ps"].setdefault("warm", []).append(warm)
            for name, peer in peers.items():
                c = peer.solve(np.asarray(sc.start, dtype=float), 0.0, warm=False)
                w = None
                if c["ok"]:
                    x_shift, _ = integrate(sc, c["x0"], c["times"], c["u"])[1], None
                    idx = int(round(SHIFT / 1e-3))
                    w = peer.solve(x_shift[min(idx, len(x_shift) - 1)], SHIFT, warm=True)
                results.setdefault(name, {}).setdefault("cold", []).append(c)
                results[name].setdefault("warm", []).append(w)
        for name, res in results.items():
            cold = res["cold"][0]
            end, clear = verify(sc, cold["x0"], 0.0, cold["times"], cold["u"],
                                piecewise_constant=name != "ps")
            warm_ms = [w["ms"] for w in res["warm"] if w is not None]
            warm_it = [w["iterations"] for w in res["warm"] if w is not None]
            rows.append({
                "layout": sc.name, "solver": name, "success": bool(cold["ok"]),
                "tf": cold["tf"], "cold_ms": float(np.median([c["ms"] for c in res["cold"]])),
                "warm_ms": float(np.median(warm_ms)) if warm_ms else None,
                "cold_iterations": int(cold["iterations"]),
                "warm_iterations": int(np.median(warm_it)) if warm_it else None,
                "end_error": end, "min_clearance": clear,
            })
            print(rows[-1]["layout"], name, rows[-1]["success"], round(rows[-1]["tf"], 2),
                  round(rows[-1]["cold_ms"], 1), rows[-1]["warm_ms"], round(clear, 3),
                  flush=True)
    summary = []
    for name in ("ps", "opti_ms_20", "opti_ms_40"):
        mine = [r for r in rows if r["solver"] == name]
        ok = [r for r in mine if r["success"]]
        ratios_w = [r["warm_ms"] / p["warm_ms"] for r in mine for p in rows
                    if p["solver"] == "ps" and p["layout"] == r["layout"] and r["warm_ms"]
                    and p["warm_ms"]]
        summary.append({
            "solver": name, "success": f"{len(ok)}/{len(mine)}",
            "cuts": sum(1 for r in ok if r["min_clearance"] < 0.0),
            "worst_clearance": min((r["min_clearance"] for r in ok), default=math.nan),
            "cold_ms_median": float(np.median([r["cold_ms"] for r in mine])),
            "warm_ms_median": float(np.median([r["warm_ms"] for r in mine if r["warm_ms"]]))
            if any(r["warm_ms"] for r in mine) else None,
            "warm_vs_ps_geomean": float(np.exp(np.mean(np.log(ratios_w)))) if ratios_w else None,
        })
    table = markdown_table(
        ["solver", "success", "runs cutting an obstacle", "worst true clearance m",
         "cold ms median", "warm ms median", "warm time / ps (geometric mean)"],
        [[s["solver"], s["success"], s["cuts"], f"{s['worst_clearance']:.3f}",
          f"{s['cold_ms_median']:.1f}", "-" if s["warm_ms_median"] is None
          else f"{s['warm_ms_median']:.1f}", "-" if s["warm_vs_ps_geomean"] is None
          else f"{s['warm_vs_ps_geomean']:.2f}"] for s in summary])
    per = markdown_table(
        ["layout", "solver", "success", "tf s", "cold ms", "warm ms", "iterations cold / warm",
         "end error m", "true min clearance m"],
        [[r["layout"], r["solver"], "yes" if r["success"] else "no", f"{r['tf']:.2f}",
          f"{r['cold_ms']:.1f}", "-" if r["warm_ms"] is None else f"{r['warm_ms']:.1f}",
          f"{r['cold_iterations']} / {r['warm_iterations']}", f"{r['end_error']:.3f}",
          f"{r['min_clearance']:.3f}"] for r in rows])
    text = "\n".join([
        "# Peer benchmark", "", f"Machine: {machine()}", "",
        f"Same problems (objective {args.objective}, margin {MARGIN} m, IPOPT + MUMPS), timed "
        "interleaved in "
        f"one process, medians of {args.repeat}. Warm: start moved {SHIFT} s along the previous "
        "solution. True clearance: controls re-integrated (RK4, 1 ms; zero-order hold for the "
        "shooting peers), against the true obstacle motion. ps times include its dense "
        "verification. Times depend on the machine's load; the ratios in one run do less.", "",
        f"Command: `python bench/peers.py --repeat {args.repeat} --objective {args.objective}`",
        "",
        "## Summary", "", table, "", "## Per layout", "", per, ""])
    write_results(args.name, text, {"machine": machine(), "rows": rows, "summary": summary})


if __name__ == "__main__":
    main()
