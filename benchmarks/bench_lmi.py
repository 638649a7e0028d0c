"""Time the LMI synthesis: one design, a bisection, solvers, rules.

Run: python benchmarks/bench_lmi.py
"""

import warnings

from _timing import best_time as timed
from tspaper import PAPER_PARAMS as P
from tspaper import lmi, tsmodel

warnings.filterwarnings("ignore", message="Solution may be inaccurate")


def attempt(model, alpha=0.0, **kw):
    try:
        lmi.design_pdc(model.vertices(), alpha, uncertainty=model.uncertainty,
                       diagnose=False, **kw)
        return "feasible"
    except lmi.InfeasibleLMI:
        return "infeasible"


def main():
    trap = tsmodel.trapezoid_model(P, lmi.CERTIFIED_REGION)
    mu = lmi.CERTIFIED_GAIN_BOUND
    t, _ = timed(lambda: lmi.certified_design(P))
    print(f"certified design (4 rules, robust):      {t:7.3f} s")
    m8 = tsmodel.paper_reduced_model(P, tsmodel.PAPER_REGION, "rigorous")
    t, v = timed(lambda: attempt(m8))
    print(f"8-rule robust design attempt ({v}):  {t:7.3f} s")
    t, (d, hist) = timed(lambda: lmi.max_decay_rate(trap.vertices(), uncertainty=trap.uncertainty,
                                                    gain_bound=mu, tol=1e-2, alpha_max=50), 1)
    print(f"alpha bisection ({len(hist)} solves, alpha={d.alpha:.3f}): {t:7.3f} s")
    for solver, opts in (("CLARABEL", {}), ("CVXOPT", {}), ("SCS", {"max_iters": 20000})):
        t, v = timed(lambda: attempt(trap, 1.0, gain_bound=mu, solver=solver, **opts), 1)
        print(f"solver {solver:9s} ({v}):            {t:7.3f} s")
    region = tsmodel.PAPER_REGION
    for kept in ((9, 10), (4, 9, 10), (4, 9, 10, 1), (4, 9, 10, 1, 0), (4, 9, 10, 1, 0, 5)):
        dep = {4: {9: P.a2, 10: P.a3}} if kept == (9, 10) else None
        m = tsmodel.reduced_model(P, region, kept=kept, dependent=dep)
        t, v = timed(lambda: attempt(m), 1)
        r = m.rules
        print(f"r = {r:3d} rules, {r * (r + 1) // 2:5d} LMIs ({v}): {t:8.3f} s")


if __name__ == "__main__":
    main()
