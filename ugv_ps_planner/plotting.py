"""Matplotlib figures for open-loop solutions (headless, Agg backend)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from .obstacles import CircleObstacle  # noqa: E402
from .ugv_problem import UGVSolution, Workspace  # noqa: E402


def draw_obstacles(ax: plt.Axes, obstacles: Sequence[CircleObstacle], times: np.ndarray, label_moving: bool = True) -> None:
    """Draw static obstacles solid and moving ones as a swept sequence of faded circles.

    ``times`` are the instants at which moving obstacles are drawn; the last is drawn solid and
    an arrow shows the velocity.
    """
    for ob in obstacles:
        if not ob.moving:
            ax.add_patch(Circle((ob.x, ob.y), ob.radius, color="0.35", alpha=0.8, zorder=2))
            continue
        centres = ob.position(times)
        for k, (cx, cy) in enumerate(centres):
            alpha = 0.08 + 0.5 * k / max(len(times) - 1, 1)
            ax.add_patch(Circle((cx, cy), ob.radius, facecolor="tab:red", edgecolor="none", alpha=alpha, zorder=2))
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
    ax.plot(xs[:, 0], xs[:, 1], color="tab:blue", lw=2, label="trajectory (interpolated)", zorder=4)
    ax.plot(solution.x[:, 0], solution.x[:, 1], "o", color="tab:orange", ms=4, label=f"CGL nodes (N = {solution.n})", zorder=5)
    # Vehicle footprint at the snapshot times, matching the obstacle snapshots.
    for k, p in enumerate(solution.state(snapshots)):
        alpha = 0.1 + 0.5 * k / (len(snapshots) - 1)
        ax.add_patch(Circle((p[0], p[1]), solution.vehicle_radius, fill=False, ec="tab:blue", alpha=alpha, zorder=4))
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
    clearance = "n/a" if not np.isfinite(solution.min_clearance) else f"{solution.min_clearance:.3f} m"
    ax.set_title(
        f"{title}\n{verdict} ({solution.status}), tf = {solution.tf:.3f} s, J = {solution.cost:.3f}, "
        f"min clearance {clearance}, {solution.solve_time * 1e3:.1f} ms",
        fontsize=9,
    )

    ax_v = fig.add_subplot(grid[0, 1])
    ax_v.plot(times, xs[:, 3], label="v [m/s]")
    ax_v.plot(times, xs[:, 4], label="omega [rad/s]")
    ax_v.plot(solution.t, solution.x[:, 3], ".", color="tab:blue")
    ax_v.plot(solution.t, solution.x[:, 4], ".", color="tab:orange")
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
        from .obstacles import surface_clearance

        clear = surface_clearance(xs, times, solution.obstacles, solution.vehicle_radius).min(axis=1)
        ax_c.plot(times, clear, color="tab:purple", label="min surface clearance [m]")
        ax_c.axhline(0.0, color="k", lw=0.8)
        ax_c.set_ylim(min(-0.1, float(clear.min()) - 0.1), max(1.0, min(float(np.percentile(clear, 60)), 10.0)))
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
