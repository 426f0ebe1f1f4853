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

"""Matplotlib figures: open-loop solutions, closed-loop runs and their animation (Agg backend)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional, Sequence, TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
from matplotlib.patches import Circle, Polygon as PolygonPatch  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..core.datatypes import Workspace  # noqa: E402
from ..models.vehicle import OMEGA, V  # noqa: E402
from ..obstacles.base import Obstacle  # noqa: E402
from ..obstacles.points import PointSetObstacle  # noqa: E402
from ..planning.verification import UGVSolution  # noqa: E402

if TYPE_CHECKING:  # pragma: no cover
    from .scenario import Scenario
    from .simulate import SimResult
    from ..perception.occupancy import OccupancyGrid


def draw_static(ax: plt.Axes, obstacle: Obstacle, **style: object) -> None:
    """Draw a static obstacle of any shape: filled from its outline, a point set as dots."""
    style = {"color": "0.35", "alpha": 0.8, "zorder": 2, **style}
    if isinstance(obstacle, PointSetObstacle):
        pts = np.asarray(obstacle.points, dtype=float).reshape(-1, 2)
        ax.scatter(pts[:, 0], pts[:, 1], s=2.0, marker="s", linewidths=0, **style)
        return
    ax.add_patch(PolygonPatch(obstacle.outline(), closed=True, **style))


def draw_map(ax: plt.Axes, grid: "OccupancyGrid") -> None:
    """Draw an occupancy grid: occupied cells dark, unknown ones light (map frame = world)."""
    cells = np.asarray(grid.data).reshape(grid.height, grid.width).astype(float)
    shade = np.where(cells < 0, 0.25, np.clip(cells / 100.0, 0.0, 1.0))
    x0, y0 = grid.origin[0], grid.origin[1]
    extent = (x0, x0 + grid.width * grid.resolution, y0, y0 + grid.height * grid.resolution)
    ax.imshow(shade, origin="lower", extent=extent, cmap="Greys", vmin=0.0, vmax=1.0,
              interpolation="nearest", zorder=1, alpha=0.85)


def draw_obstacles(
    ax: plt.Axes, obstacles: Sequence[Obstacle], times: np.ndarray, label_moving: bool = True
) -> None:
    """
    Draw static obstacles solid and moving ones as a swept sequence of faded circles.

    ``times`` are the instants at which moving obstacles are drawn; the last is drawn solid and
    an arrow shows the velocity.
    """
    for ob in obstacles:
        if not ob.moving:
            draw_static(ax, ob)
            continue
        centres = ob.position(times)
        for k, (cx, cy) in enumerate(centres):
            alpha = 0.08 + 0.5 * k / max(len(times) - 1, 1)
            ax.add_patch(
                Circle(
                    (cx, cy),
                    ob.radius,
                    facecolor="tab:red",
                    edgecolor="none",
                    alpha=alpha,
                    zorder=2,
                )
            )
        ax.plot(centres[:, 0], centres[:, 1], color="tab:red", lw=0.8, ls=":", zorder=2)
        ax.annotate(
            "",
            xy=(ob.x + ob.vx, ob.y + ob.vy),
            xytext=(ob.x, ob.y),
            arrowprops={"arrowstyle": "->", "color": "tab:red"},
            zorder=3,
        )


def plot_solution(
    solution: UGVSolution,
    path: str,
    title: str = "",
    workspace: Optional[Workspace] = None,
    goal_xy: Optional[Sequence[float]] = None,
) -> str:
    """Write a figure: XY path with obstacles and nodes, speeds, controls, and clearance."""
    times, xs, us = solution.result.sample(400)
    fig = plt.figure(figsize=(13, 7.5))
    grid = fig.add_gridspec(3, 2, width_ratios=[1.35, 1.0])
    ax = fig.add_subplot(grid[:, 0])
    snapshots = np.linspace(0.0, solution.tf, 8)
    draw_obstacles(ax, solution.obstacles, snapshots)
    ax.plot(
        xs[:, 0], xs[:, 1], color="tab:blue", lw=2, label="trajectory (interpolated)", zorder=4
    )
    ax.plot(
        solution.x[:, 0],
        solution.x[:, 1],
        "o",
        color="tab:orange",
        ms=4,
        label=f"CGL nodes (N = {solution.n})",
        zorder=5,
    )
    # Vehicle footprint at the snapshot times, matching the obstacle snapshots.
    for k, p in enumerate(solution.state(snapshots)):
        alpha = 0.1 + 0.5 * k / (len(snapshots) - 1)
        ax.add_patch(
            Circle(
                (p[0], p[1]),
                solution.vehicle_radius,
                fill=False,
                ec="tab:blue",
                alpha=alpha,
                zorder=4,
            )
        )
    ax.plot(*xs[0, :2], "s", color="tab:green", ms=8, label="start", zorder=6)
    if goal_xy is not None:
        ax.plot(goal_xy[0], goal_xy[1], "*", color="tab:green", ms=14, label="goal", zorder=6)
    ax.set_aspect("equal")
    pad = 3.0
    lo = np.minimum(xs[:, :2].min(axis=0), xs[-1, :2]) - pad
    hi = np.maximum(xs[:, :2].max(axis=0), xs[-1, :2]) + pad
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    verdict = "ok" if solution.success else "FAILED"
    clearance = (
        "n/a" if not np.isfinite(solution.min_clearance) else f"{solution.min_clearance:.3f} m"
    )
    ax.set_title(
        f"{title}\n{verdict} ({solution.status}), tf = {solution.tf:.3f} s, J = "
        f"{solution.cost:.3f}, "
        f"min clearance {clearance}, {solution.solve_time * 1e3:.1f} ms",
        fontsize=9,
    )

    ax_v = fig.add_subplot(grid[0, 1])
    ax_v.plot(times, xs[:, V], label="v [m/s]")
    ax_v.plot(times, xs[:, OMEGA], label="omega [rad/s]")
    ax_v.plot(solution.t, solution.x[:, V], ".", color="tab:blue")
    ax_v.plot(solution.t, solution.x[:, OMEGA], ".", color="tab:orange")
    ax_v.legend(fontsize=8)
    ax_v.grid(alpha=0.3)
    ax_v.set_ylabel("speeds")

    ax_u = fig.add_subplot(grid[1, 1], sharex=ax_v)
    ax_u.plot(times, us[:, 0], label="u1 = dv/dt [m/s^2]")
    ax_u.plot(times, us[:, 1], label="u2 = domega/dt [rad/s^2]")
    ax_u.plot(solution.t, solution.u[:, 0], ".", color="tab:blue")
    ax_u.plot(solution.t, solution.u[:, 1], ".", color="tab:orange")
    ax_u.legend(fontsize=8)
    ax_u.grid(alpha=0.3)
    ax_u.set_ylabel("controls")

    ax_c = fig.add_subplot(grid[2, 1], sharex=ax_v)
    if solution.obstacles:
        from ..obstacles.queries import surface_clearance

        clear = surface_clearance(xs, times, solution.obstacles, solution.vehicle_radius).min(
            axis=1
        )
        ax_c.plot(times, clear, color="tab:purple", label="min surface clearance [m]")
        ax_c.axhline(0.0, color="k", lw=0.8)
        ax_c.set_ylim(
            min(-0.1, float(clear.min()) - 0.1),
            max(1.0, min(float(np.percentile(clear, 60)), 10.0)),
        )
        ax_c.legend(fontsize=8)
    else:
        ax_c.text(0.5, 0.5, "no obstacles", ha="center", va="center", transform=ax_c.transAxes)
    ax_c.grid(alpha=0.3)
    ax_c.set_xlabel("t [s]")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_run(result: "SimResult", scenario: "Scenario", path: str) -> str:
    """Closed-loop figure: executed path with obstacle tracks, clearance, speeds and commands."""
    times, states = result.times, result.states
    fig = plt.figure(figsize=(13, 7.5))
    grid = fig.add_gridspec(3, 2, width_ratios=[1.35, 1.0])
    ax = fig.add_subplot(grid[:, 0])
    veh = scenario.vehicle
    snaps = np.linspace(0, len(times) - 1, 7).astype(int)
    cmap = plt.get_cmap("viridis")
    for j, ob in enumerate(scenario.obstacles):
        track = result.obstacle_centres[:, j, :]
        alive = result.obstacle_present[:, j]
        if not alive.any():
            continue
        if ob.moving:
            ax.plot(track[alive, 0], track[alive, 1], color="tab:red", lw=0.8, ls=":")
        else:
            draw_static(ax, ob.shape())
    if scenario.map_grid is not None:
        draw_map(ax, scenario.map_grid)
    if result.perceived is not None and len(result.perceived):
        ax.scatter(result.perceived[:, 0], result.perceived[:, 1], s=1.5, color="tab:orange",
                   zorder=3, label="scan memory at the end (what the planner saw)")
    for n, k in enumerate(snaps):
        colour = cmap(n / max(len(snaps) - 1, 1))
        for j, ob in enumerate(scenario.obstacles):
            if ob.moving and result.obstacle_present[k, j]:
                ax.add_patch(
                    Circle(
                        result.obstacle_centres[k, j],
                        ob.radius,
                        fc=colour,
                        ec="k",
                        lw=0.5,
                        alpha=0.45,
                        zorder=3,
                    )
                )
        ax.add_patch(Circle(states[k, :2], veh.radius, fc="none", ec=colour, lw=1.5, zorder=5))
        ax.annotate(
            f"{times[k]:.1f}s",
            states[k, :2],
            fontsize=7,
            xytext=(4, 4),
            textcoords="offset points",
            zorder=6,
        )
    ax.plot(
        states[:, 0],
        states[:, 1],
        color="tab:blue",
        lw=2,
        label=f"executed ({result.metrics['planner']})",
        zorder=4,
    )
    for t_goal, (gx, gy, _) in result.goals:
        ax.plot(
            gx,
            gy,
            "*",
            color="tab:green",
            ms=14,
            zorder=6,
            label="goal" if t_goal == 0 else f"goal from {t_goal:.1f}s",
        )
    ax.plot(*states[0, :2], "s", color="tab:green", ms=8, label="start", zorder=6)
    if math.isfinite(scenario.sensing_range):
        ax.add_patch(
            Circle(states[0, :2], scenario.sensing_range, fill=False, ls="--", ec="0.6", lw=0.8)
        )
    ax.set_aspect("equal")
    everything = [states[:, :2], np.array([[g[0], g[1]] for _, g in result.goals])]
    for j in range(result.obstacle_centres.shape[1]):
        alive = result.obstacle_present[:, j]
        if alive.any():
            everything.append(result.obstacle_centres[alive, j, :])
    pts = np.vstack(everything)
    lo, hi = pts.min(axis=0) - 3, pts.max(axis=0) + 3
    lo = np.maximum(lo, [scenario.workspace.x_min, scenario.workspace.y_min])
    hi = np.minimum(hi, [scenario.workspace.x_max, scenario.workspace.y_max])
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    m = result.metrics
    ttg = f"{m['time_to_goal']:.2f} s" if m["time_to_goal"] is not None else "not reached"
    clear = "n/a" if m["min_clearance"] is None else f"{m['min_clearance']:.3f} m"
    ax.set_title(
        f"{scenario.name}: {'reached' if m['reached'] else 'NOT reached'} in {ttg}, "
        f"collisions {m['collisions']}, min clearance {clear}\n"
        f"replans {m['replans']}, failures {m['solver_failures']}, fallbacks {m['fallbacks']} "
        "(circles: vehicle and movers at the same instants)",
        fontsize=9,
    )
    ax_c = fig.add_subplot(grid[0, 1])
    clearance = np.where(np.isfinite(result.clearance), result.clearance, np.nan)
    ax_c.plot(times, clearance, color="tab:purple")
    ax_c.axhline(0.0, color="k", lw=0.8)
    if np.isfinite(clearance).any():
        ax_c.set_ylim(min(-0.2, np.nanmin(clearance) - 0.1), min(np.nanmax(clearance), 10.0) + 0.2)
    ax_c.set_ylabel("clearance [m]")
    ax_c.grid(alpha=0.3)
    ax_v = fig.add_subplot(grid[1, 1], sharex=ax_c)
    ax_v.plot(times, states[:, V], label="v")
    ax_v.plot(times, result.commands[:, 0], "--", lw=0.8, label="v command")
    ax_v.set_ylabel("m/s")
    ax_v.legend(fontsize=8)
    ax_v.grid(alpha=0.3)
    ax_w = fig.add_subplot(grid[2, 1], sharex=ax_c)
    ax_w.plot(times, states[:, OMEGA], label="omega")
    ax_w.plot(times, result.commands[:, 1], "--", lw=0.8, label="omega command")
    ax_w.set_ylabel("rad/s")
    ax_w.set_xlabel("t [s]")
    ax_w.legend(fontsize=8)
    ax_w.grid(alpha=0.3)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def animate_run(
    result: "SimResult", scenario: "Scenario", path: str, fps: int = 10, max_frames: int = 160
) -> str:
    """Animated GIF: the vehicle, the obstacles and the current plan as it evolves."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    times, states = result.times, result.states
    frames = np.linspace(0, len(times) - 1, min(max_frames, len(times))).astype(int)
    plan_times = np.array([p[0] for p in result.plans]) if result.plans else np.zeros(0)
    fig, ax = plt.subplots(figsize=(7, 7))
    pts = np.vstack(
        [states[:, :2]]
        + [result.obstacle_centres[:, j, :] for j in range(result.obstacle_centres.shape[1])]
    )
    lo, hi = pts.min(axis=0) - 3, pts.max(axis=0) + 3
    veh = scenario.vehicle

    def draw(frame: int) -> None:
        ax.clear()
        k = frames[frame]
        t = times[k]
        for j, ob in enumerate(scenario.obstacles):
            if not result.obstacle_present[k, j]:
                continue
            if ob.moving:
                ax.add_patch(
                    Circle(result.obstacle_centres[k, j], ob.radius, color="tab:red", alpha=0.6)
                )
            else:
                draw_static(ax, ob.shape(), alpha=0.6)
        if math.isfinite(scenario.sensing_range):
            ax.add_patch(
                Circle(states[k, :2], scenario.sensing_range, fill=False, ls="--", ec="0.7")
            )
        ax.plot(states[: k + 1, 0], states[: k + 1, 1], color="tab:blue", lw=1.5)
        if plan_times.size:
            i = int(np.searchsorted(plan_times, t, side="right")) - 1
            if i >= 0:
                ax.plot(
                    result.plans[i][1][:, 1],
                    result.plans[i][1][:, 2],
                    color="tab:orange",
                    lw=1.5,
                    label="current plan",
                )
        ax.add_patch(Circle(states[k, :2], veh.radius, fc="tab:blue", alpha=0.8))
        yaw = states[k, 2]
        ax.arrow(
            states[k, 0],
            states[k, 1],
            1.2 * math.cos(yaw),
            1.2 * math.sin(yaw),
            width=0.05,
            color="k",
        )
        active_goal = [g for g in result.goals if g[0] <= t][-1][1]
        ax.plot(active_goal[0], active_goal[1], "*", color="tab:green", ms=14)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.set_title(f"{scenario.name}  t = {t:.1f} s  v = {states[k, 3]:.2f} m/s")

    anim = FuncAnimation(fig, draw, frames=len(frames))
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    anim.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path
