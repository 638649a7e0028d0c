"""Drawing helpers shared by the chapters: the arm and its frame.

Only matplotlib code lives here; every number drawn comes from the other
modules.
"""

from __future__ import annotations

import numpy as np

from .kinematics import elbow_position, tip_position

__all__ = [
    "draw_arm",
    "ellipse_projection",
    "animate_arms",
    "figure_path",
    "figure_rmse",
    "figure_joints",
    "paper_figures",
    "JOINT_FIGURES",
    "figure_frontiers",
    "figure_monte_carlo",
]


def draw_arm(ax, q, params, *, color="C0", label=None, frame=True):
    """Draw the two links at joint angles ``q`` on a matplotlib axis.

    The paper's y axis points along gravity; the plot shows it pointing down.
    Returns the line artist.
    """
    q = np.asarray(q, dtype=float)
    pts = np.array([[0.0, 0.0], elbow_position(q, params), tip_position(q, params)])
    (line,) = ax.plot(
        pts[:, 0],
        pts[:, 1],
        "-o",
        color=color,
        lw=4,
        ms=8,
        label=label,
        solid_capstyle="round",
    )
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
    """Animate the arm under each controller (HTML5/JS).

    ``results`` maps names to :class:`tspaper.arm.simulate.SimResult`;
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
            pts = np.array(
                [[0.0, 0.0], elbow_position(q, params), tip_position(q, params)]
            )
            arm.set_data(pts[:, 0], pts[:, 1])
            trace.set_data(tips[name][: k + 1, 0], tips[name][: k + 1, 1])
        return lines + traces

    anim = FuncAnimation(fig, update, frames=frames, interval=100, blit=True)
    plt.close(fig)
    return anim


def figure_path(runs: dict, params):
    """Twin of the paper's Fig. 2: the tip path, desired and per controller."""
    import matplotlib.pyplot as plt

    first = next(iter(runs.values()))
    ref = tip_position(first.x_d[:, :2], params)
    fig, ax = plt.subplots(figsize=(5, 4.5))
    ax.plot(ref[:, 0], ref[:, 1], "k--", lw=2, label="desired")
    for name, r in runs.items():
        xy = tip_position(r.x[:, :2], params)
        ax.plot(xy[:, 0], xy[:, 1], label=name)
    ax.set_xlim(0.2, 0.5)
    ax.set_ylim(0.7, 0.45)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m), along gravity")
    ax.legend(fontsize=8)
    return fig


def figure_rmse(runs: dict, published: dict):
    """Twins of Figs. 3 and 4: RMSE bars per controller, the paper's T-S in grey."""
    import matplotlib.pyplot as plt

    names = list(runs)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    width = 0.8 / (len(names) + 1)
    for ax, keys, unit, title in (
        (axes[0], ("q1", "q2"), "rad", "Fig. 3: joint angles"),
        (axes[1], ("dq1", "dq2"), "rad/s", "Fig. 4: joint velocities"),
    ):
        for j, k in enumerate(keys):
            ax.bar(
                j - 0.4 + width / 2,
                published["ts"][k],
                width,
                color="k",
                alpha=0.35,
                label="paper T-S" if j == 0 else None,
            )
            for i, n in enumerate(names):
                ax.bar(
                    j - 0.4 + width * (i + 1.5),
                    runs[n].rmse[k],
                    width,
                    color=f"C{i}",
                    label=n if j == 0 else None,
                )
        ax.set_xticks([0, 1], keys)
        ax.set_yscale("log")
        ax.set_ylabel(f"RMSE ({unit})")
        ax.set_title(title)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def figure_joints(runs: dict, col: int, error: bool, ylabel: str, fig_numbers):
    """Twins of Figs. 5–12: joints ``col``, ``col + 1`` (or their errors) over time."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    first = next(iter(runs.values()))
    for j, ax in enumerate(axes):
        k = col + j
        if not error:
            ax.plot(first.t, first.x_d[:, k], "k--", lw=2, label="reference")
        for name, r in runs.items():
            ax.plot(r.t, (r.x - r.x_d)[:, k] if error else r.x[:, k], label=name)
        ax.set_ylabel(ylabel.format(j + 1))
        ax.set_title(f"Fig. {fig_numbers[j]}", fontsize=9)
    axes[0].legend(fontsize=7, ncol=3)
    axes[1].set_xlabel("t (s)")
    fig.tight_layout()
    return fig


#: The joint figures of the paper: (glue name, (col, error, ylabel, numbers)).
JOINT_FIGURES = (
    ("fig56", (0, False, "$q_{}$ (rad)", (5, 6))),
    ("fig78", (0, True, "error $q_{}$ (rad)", (7, 8))),
    ("fig910", (2, False, "$\\dot q_{}$ (rad/s)", (9, 10))),
    ("fig1112", (2, True, "error $\\dot q_{}$ (rad/s)", (11, 12))),
)


def paper_figures(runs: dict, params, published: dict) -> dict:
    """Draw every reproduced figure of section 5, keyed fig2, fig34, fig56, and so on."""
    figs = {"fig2": figure_path(runs, params), "fig34": figure_rmse(runs, published)}
    for name, args in JOINT_FIGURES:
        figs[name] = figure_joints(runs, *args)
    return figs


def figure_frontiers(fc, families=None):
    """Tracking error against corrective effort and against peak torque, per family.

    Every swept point is drawn faintly; the Pareto front is the line; each
    family's operating point is a large marker; the dashed line is the
    effort budget. ``fc`` is a :class:`tspaper.arm.comparison.FairComparison`.
    """
    import matplotlib.pyplot as plt

    names = list(fc.frontiers) if families is None else list(families)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    for ax, kind, xlabel in (
        (axes[0], "corrective_effort", r"$\int\|u-\tau_d\|^2 dt$ (N² m² s)"),
        (axes[1], "peak_torque", r"peak $|u_i|$ (N m)"),
    ):
        for c, n in enumerate(names):
            fr = fc.frontiers[n]
            color = f"C{c}"
            x, y = fr.cost(kind), fr.error
            ax.plot(x, y, "o", color=color, alpha=0.3, ms=4)
            i = fr.front(kind)
            ax.plot(x[i], y[i], "-", color=color, label=n)
            j = int(np.argmin(np.abs(fr.knob - fc.knob[n])))
            ax.plot(x[j], y[j], "*", color=color, ms=13, mec="k")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].axvline(fc.level, color="k", ls="--", lw=1)
    axes[0].set_ylabel(
        r"tracking error $\sqrt{\mathrm{RMSE}_{q_1}^2+\mathrm{RMSE}_{q_2}^2}$ (rad)"
    )
    axes[1].legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    return fig


def figure_monte_carlo(mc):
    """Violin plots per family (rows of conditions): tracking error and peak torque.

    ``mc`` is ``{condition: {family: BatchResult}}`` from
    :func:`tspaper.arm.comparison.monte_carlo`; diverged arms are left out
    of the violins (their share is in the table).
    """
    import matplotlib.pyplot as plt

    from .comparison import tracking_error

    conds = list(mc)
    names = list(mc[conds[0]])
    fig, axes = plt.subplots(
        len(conds), 2, figsize=(10, 2.4 * len(conds)), sharex=True, squeeze=False
    )
    for row, cond in enumerate(conds):
        for col, (label, get) in enumerate(
            (
                ("tracking error (rad)", lambda r: tracking_error(r.rmse)),
                ("peak |u_i| (N m)", lambda r: r.peak_torque),
            )
        ):
            ax = axes[row, col]
            data = [
                np.log10(v[np.isfinite(v)]) if np.isfinite(v).any() else [np.nan]
                for v in (get(mc[cond][n]) for n in names)
            ]
            ax.violinplot(data, showmedians=True)
            ax.set_ylabel(f"log10 {label}", fontsize=8)
            ax.set_title(cond, fontsize=9, loc="left")
            ax.grid(True, axis="y", alpha=0.3)
    for ax in axes[-1]:
        ax.set_xticks(range(1, len(names) + 1), names, rotation=30, fontsize=8)
    fig.tight_layout()
    return fig
