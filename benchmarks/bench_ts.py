"""Time the designs and analyses of tspaper.ts on a 4-rule, 4-state example, and its import.

The plant: two pendulums θ_k'' = −9.81 sin θ_k − c (θ_k − θ_other) + u_k
coupled by a spring, exact as a sector model with the premises
sin θ_k / θ_k on |θ_k| <= 2.5 (4 rules, state (θ1, θ2, θ1', θ2')). Each
line is the best of three wall times (compilation and solve), and the
import of tspaper.ts.lmi is timed in a fresh interpreter.

Run: python benchmarks/bench_ts.py
"""

import subprocess
import sys
import warnings

import numpy as np
from _timing import best_time as timed

from tspaper.ts import Region, lmi, sector_model

warnings.filterwarnings("ignore", message="Solution may be inaccurate")

COUPLING = 0.5


def coupled_pendulums():
    """Return the 4-rule, 4-state sector model of the two coupled pendulums."""

    def matrices(z):
        A = np.zeros((4, 4))
        A[0, 2] = A[1, 3] = 1.0
        A[2, 0], A[3, 1] = -9.81 * z[0] - COUPLING, -9.81 * z[1] - COUPLING
        A[2, 1] = A[3, 0] = COUPLING
        B = np.zeros((4, 2))
        B[2, 0] = B[3, 1] = 1.0
        return A, B

    lo = np.sin(2.5) / 2.5
    return sector_model(
        premises=lambda x: np.sinc(np.asarray(x)[:2] / np.pi),
        bounds=[[lo, 1.0], [lo, 1.0]],
        matrices=matrices,
        region=Region([[-2.5, 2.5], [-2.5, 2.5], [-np.inf, np.inf], [-np.inf, np.inf]]),
    )


def import_seconds(repeat=3):
    """Best cumulative import time of tspaper.ts.lmi (python -X importtime), in s."""
    best = float("inf")
    for _ in range(repeat):
        err = subprocess.run(
            [sys.executable, "-X", "importtime", "-c", "import tspaper.ts.lmi"],
            capture_output=True,
            text=True,
            check=True,
        ).stderr
        line = next(
            x for x in err.splitlines() if x.rstrip().endswith("| tspaper.ts.lmi")
        )
        best = min(best, int(line.split("|")[1]) / 1e6)
    return best


def main():
    model = coupled_pendulums()
    base = lmi.design_pdc(model, 0.5, gain_bound=50.0)
    Bw, C = np.array([[0, 0], [0, 0], [1, 0], [0, 1.0]]), np.eye(2, 4)
    x0 = np.array([1.0, -1.0, 0.0, 0.0])
    cases = {
        "design_pdc wtg, α = 0.5, ‖F‖ <= 50": lambda: lmi.design_pdc(
            model, 0.5, gain_bound=50.0
        ),
        "design_pdc fang": lambda: lmi.design_pdc(
            model, 0.5, gain_bound=50.0, relaxation="fang"
        ),
        "design_pdc polya-2 (Sala & Ariño)": lambda: lmi.design_pdc(
            model, 0.5, gain_bound=50.0, relaxation=lmi.polya(2)
        ),
        "common_lyapunov, closed loop": lambda: lmi.common_lyapunov(
            model, base.F, alpha=0.25
        ),
        "common_lyapunov, open loop (4 A_i)": lambda: lmi.common_lyapunov(
            [A + np.diag([-1, -1, -1, -1.0]) for A, _ in model.vertices()]
        ),
        "fuzzy_lyapunov (Mozelli), given gains, φ = 0.5": lambda: lmi.fuzzy_lyapunov(
            model.vertices(), 0.5, base.F
        ),
        "H∞ design (L2Gain, min γ)": lambda: lmi.design_pdc(
            model,
            0.0,
            constraints=(lmi.L2Gain(Bw, C), lmi.GainBound(50.0)),
            objective="l2_gain",
        ),
        "l2_gain analysis, given gains": lambda: lmi.l2_gain(model, base.F, Bw, C),
        "guaranteed cost (min bound)": lambda: lmi.design_pdc(
            model,
            0.0,
            constraints=(lmi.GuaranteedCost(np.eye(4), np.eye(2), x0),),
            objective="cost",
        ),
        "design_observer, y = (θ1, θ2), α = 1": lambda: lmi.design_observer(
            [(A, np.eye(2, 4)) for A, _ in model.vertices()], 1.0
        ),
        "max_decay_rate, ‖F‖ <= 50, tol 1e-2": lambda: lmi.max_decay_rate(
            model, gain_bound=50.0, tol=1e-2, alpha_max=20.0
        ),
    }
    print(f"{'case':42s} {'s':>7s}  result")
    for name, fn in cases.items():
        t, out = timed(fn)
        design = getattr(out, "design", out)
        if isinstance(design, lmi.FuzzyLyapunov | lmi.ObserverDesign):
            print(f"{name:42s} {t:7.3f}  worst block {design.worst:.3g}")
            continue
        extra = {
            "l2": out.gamma if isinstance(out, lmi.L2GainBound) else design.l2_gain,
            "cost": design.cost_bound,
            "alpha": design.alpha,
        }
        shown = ", ".join(f"{k} {v:.4g}" for k, v in extra.items() if v is not None)
        print(f"{name:42s} {t:7.3f}  {shown}")
    print(f"{'import tspaper.ts.lmi (fresh interpreter)':42s} {import_seconds():7.3f}")


if __name__ == "__main__":
    main()
