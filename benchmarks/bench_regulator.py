"""Print the regulator's targets and time its design and trade-off curves.

Run: python benchmarks/bench_regulator.py
"""

import time
import warnings

import numpy as np
from _timing import best_time

from tspaper.arm import PAPER_PARAMS as P
from tspaper.arm import designs
from tspaper.ts import lmi

warnings.filterwarnings("ignore", message="Solution may be inaccurate")


def main():
    t, d = best_time(lambda: designs.certified_design(P), 3)
    pdc = d.pdc
    r = pdc.rules
    poles = lmi.closed_loop_eigenvalues(pdc)[np.arange(r), np.arange(r)]
    prob, _, _ = designs.regulator_problem(P)
    t_compile = prob.compile()
    t0 = time.perf_counter()
    prob.solve(designs.REGULATOR_ALPHA)
    t_solve = time.perf_counter() - t0
    legacy = designs.legacy_design(P)
    ext = designs.ellipsoid_extents(d.X, d.ellipsoid_level)
    old = designs.ellipsoid_extents(legacy.X, lmi.invariant_level(legacy))
    worst = lmi.sampled_certificate(pdc, d.sample_period).worst
    print(
        f"fastest vertex mode:        {np.abs(poles).max():8.1f} 1/s   (target <= 200)"
    )
    print(f"max_j ||F_j||_2:            {pdc.gain_norm:8.1f} N m/rad (target <= 300)")
    print(
        f"1 kHz ZOH vertex spectral radius: "
        f"{lmi.sampled_data_check(pdc, d.sample_period).spectral_radius.diagonal().max():.6f}"
    )
    print(
        f"1 kHz sampled certificate at alpha = {d.alpha}: worst block {worst:.3g} "
        f"({'certified' if worst < 0 else 'not certified'})"
    )
    print(
        f"guaranteed |q1|, |q2|: {ext[0]:.3f}, {ext[1]:.3f} rad "
        f"(legacy {old[0]:.3f}, {old[1]:.3f})"
    )
    print(
        f"design (best of 3, compile included): {t:6.2f} s; "
        f"compile {t_compile:5.2f} s + solve {t_solve:5.2f} s  (target <= 1 s)"
    )
    t, _ = best_time(lambda: designs.tradeoff_curves(P), 1)
    print(f"trade-off curves:                    {t:6.2f} s (target <= 20 s)")


if __name__ == "__main__":
    main()
