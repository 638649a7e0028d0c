"""Drawing helpers shared by the chapters: the arm and its frame.

Only matplotlib code lives here; every number drawn comes from the other
modules.
"""

from __future__ import annotations

import numpy as np

from .kinematics import elbow_position, tip_position

__all__ = ["draw_arm", "ellipse_projection", "animate_arms"]


def draw_arm(ax, q, params, *, color="C0", label=None, frame=True):
    """Draw the two links at joint angles ``q`` on a matplotlib axis.

    The paper's y axis points along gravity; the plot shows it pointing down.
    Returns the line artist.
    """
    q = np.asarray(q, dtype=float)
    pts = np.array([[0.0, 0.0], elbow_position(q, params), tip_position(q, params)])
    (line,) = ax.plot(pts[:, 0], pts[:, 1], "-o", color=color, lw=4, ms=8, label=label,
                      solid_capstyle="round")
    if frame:
        reach = params.L1 + params.L2
        ax.axhline(0, color="0.8", lw=0.8)
        ax.axvline(0, color="0.8", lw=0.8)
        ax.set_xlim(-reach, reach)
        ax.set_ylim(reach, -0.3 * reach)  # y (gravity) pointing down
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m), along gravity")
    return line


def ellipse_projection(X, level: float, idx=(0, 1), n: int = 200):
    """Boundary of the projection of {x : xᵀ X⁻¹ x <= level} on two axes.

    The projection of that ellipsoid on coordinates ``idx`` is
    {y : yᵀ X_s⁻¹ y <= level} with X_s the matching 2×2 block of X.
    Returns an (n, 2) array of boundary points.
    """
    Xs = np.asarray(X, float)[np.ix_(idx, idx)]
    L = np.linalg.cholesky(Xs)
    t = np.linspace(0, 2 * np.pi, n)
    return np.sqrt(level) * (L @ np.stack([np.cos(t), np.sin(t)])).T


def animate_arms(results: dict, params, path_xy, frames: int = 60, dpi: int = 60):
    """An HTML5/JS animation of the arm under each controller.

    ``results`` maps names to :class:`tspaper.simulate.SimResult`;
    ``path_xy`` (N, 2) is the desired tip path. Returns a matplotlib
    ``FuncAnimation``; embed it with ``.to_jshtml()``.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    names = list(results)
    fig, axes = plt.subplots(1, len(names), figsize=(2.6 * len(names), 2.8), dpi=dpi)
    idx = np.linspace(0, len(next(iter(results.values())).t) - 1, frames).astype(int)
    lines, traces = [], []
    for ax, name in zip(np.atleast_1d(axes), names):
        ax.plot(path_xy[:, 0], path_xy[:, 1], "k--", lw=1)
        (arm,) = ax.plot([], [], "-o", lw=3, ms=4, color="C0")
        (trace,) = ax.plot([], [], "-", lw=1.5, color="C3")
        ax.set_xlim(-0.1, 0.6)
        ax.set_ylim(0.8, -0.05)
        ax.set_aspect("equal")
        ax.set_title(name, fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
        lines.append(arm)
        traces.append(trace)
    tips = {n: tip_position(r.x[:, :2], params) for n, r in results.items()}

    def update(f):
        k = idx[f]
        for arm, trace, name in zip(lines, traces, names):
            q = results[name].x[k, :2]
            pts = np.array([[0.0, 0.0], elbow_position(q, params), tip_position(q, params)])
            arm.set_data(pts[:, 0], pts[:, 1])
            trace.set_data(tips[name][: k + 1, 0], tips[name][: k + 1, 1])
        return lines + traces

    anim = FuncAnimation(fig, update, frames=frames, interval=100, blit=True)
    plt.close(fig)
    return anim
