"""The relaxation registry: nesting on a literature benchmark, and every certificate re-verified.

The relaxations are partially ordered: for each proved inclusion of
tspaper.ts.lmi.relaxations.INCLUSIONS the stronger one's conditions hold
whenever the weaker one's do, so its certified points contain the weaker
one's. Tuan and Kim–Lee are not nested (tests/test_ts_lmi_lattice.py).
"""

import warnings

import numpy as np
import pytest

from tspaper.ts import lmi

from .systems import FANG_A, FANG_B, TWO, fang_system, pendulum

pytestmark = [
    pytest.mark.filterwarnings("ignore:Solution may be inaccurate:UserWarning"),
    pytest.mark.xdist_group("fang-grid"),
]

ORDER = ("wtg", "tuan", "kim-lee", "liu-zhang", "fang")
NESTED = lmi.relaxations.INCLUSIONS
STATUSES = ("certified", "infeasible", "numerical failure")


def test_registry_lists_the_five_relaxations():
    assert tuple(lmi.RELAXATIONS) == ORDER
    assert all(r.citation for r in lmi.RELAXATIONS.values())


def _solve_grid(relaxation):
    """Outcome of every (a, b) of the Fang grid, alpha = 0, one compiled problem.

    A first pass without diagnosis; every "numerical failure" is then
    re-solved with the phase-one diagnosis, which either proves
    infeasibility or leaves it a numerical failure. Nothing is counted as
    infeasible without a solver certificate or a positive phase-one value.
    """
    import cvxpy as cp

    a, b = cp.Parameter(name="a"), cp.Parameter(name="b")
    prob = lmi.PDCProblem(
        fang_system(a, b), relaxation=relaxation, objective="feasibility"
    )
    first = np.empty((len(FANG_A), len(FANG_B)), dtype=object)
    final = first.copy()
    designs = {}
    for i, av in enumerate(FANG_A):
        for j, bv in enumerate(FANG_B):
            values = {"a": av, "b": bv}
            out = prob.try_solve(0.0, values=values)
            first[i, j] = out.status
            if out.status == "numerical failure":
                out = prob.try_solve(0.0, values=values, diagnose=True)
            final[i, j] = out.status
            if out.certified:
                designs[av, bv] = out.design
    return first, final, designs


# The whole grid (285 points x 5 relaxations, with phase-one diagnoses) takes
# 20 to 30 s (measured on the 2-core machine): its tests are marked slow.
@pytest.fixture(scope="module")
def grid():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return {name: _solve_grid(name) for name in ORDER}


def _counts(statuses):
    return {s: int(np.sum(statuses == s)) for s in STATUSES}


@pytest.mark.slow
def test_fang_grid_outcomes_are_classified(grid, record_property):
    report = {}
    for name, (first, final, _) in grid.items():
        assert set(first.ravel()) <= set(STATUSES) and set(final.ravel()) <= set(
            STATUSES
        )
        report[name] = {"first pass": _counts(first), "after diagnosis": _counts(final)}
        record_property(f"fang-grid {name}", report[name])
    print("\nFang et al. (2006) Example 1, 15 x 19 grid, alpha = 0:")
    for name, r in report.items():
        print(f"  {name:10s} {r}")
    # No numerical failure is left unexplained: each one is settled by the
    # phase-one problem (here, every one turns out infeasible).
    unresolved = {
        n: r["after diagnosis"]["numerical failure"] for n, r in report.items()
    }
    assert not any(unresolved.values()), unresolved


@pytest.mark.slow
@pytest.mark.parametrize("weaker, stronger", NESTED)
def test_certified_points_are_nested(grid, weaker, stronger):
    w, s = grid[weaker][1], grid[stronger][1]
    violations = [
        (FANG_A[i], FANG_B[j], s[i, j])
        for i, j in np.argwhere((w == "certified") & (s != "certified"))
    ]
    assert not violations, f"certified by {weaker}, not by {stronger}: {violations}"


@pytest.mark.slow
def test_the_most_general_relaxation_certifies_strictly_more(grid):
    # Not vacuous: the grid separates the relaxations (Fang et al.'s point).
    n = {name: int(np.sum(grid[name][1] == "certified")) for name in ORDER}
    assert n["fang"] > n["liu-zhang"] > n["kim-lee"] > n["wtg"]


@pytest.mark.slow
def test_every_certified_grid_point_re_verifies(grid):
    # The numpy re-check passed (report.certified) and, independently, the
    # blended closed loop Σ h_i h_j (A_i − B_i F_j) satisfies the Lyapunov
    # inequality at sampled memberships: sampling shares no code with the
    # relaxation that produced the certificate.
    bad = []
    for name, (_, _, designs) in grid.items():
        for (av, bv), d in designs.items():
            if not (d.report.certified and lmi.simplex_check(d, samples=500).worst < 0):
                bad.append((name, av, bv))
    assert not bad


@pytest.mark.parametrize("relaxation", ORDER)
@pytest.mark.parametrize(
    "system, alpha", [(TWO, 0.5), (pendulum(), 0.5)], ids=["two", "pendulum"]
)
def test_designs_of_every_relaxation_re_verify(relaxation, system, alpha):
    d = lmi.design_pdc(system, alpha, relaxation=relaxation)
    check = lmi.simplex_check(d)
    assert d.report.certified and d.relaxation == relaxation
    assert check.worst < 0, check.where


@pytest.mark.parametrize("weaker, stronger", NESTED)
def test_decay_rates_certified_on_the_pendulum_are_nested(weaker, stronger):
    # On the Fang grid WTG and Tuan certify nothing, so their nesting is
    # vacuous there; on the pendulum with a gain bound they certify a range
    # of decay rates, and every rate a weaker relaxation certifies must be
    # certified by the stronger one.
    alphas = np.linspace(0.0, 4.0, 9)
    out = {}
    for name in (weaker, stronger):
        prob = lmi.PDCProblem(
            pendulum(), relaxation=name, constraints=(lmi.GainBound(5000.0),)
        )
        out[name] = [prob.try_solve(a, diagnose=True).status for a in alphas]
    assert "certified" in out[weaker]
    bad = [
        a
        for a, w, s in zip(alphas, out[weaker], out[stronger])
        if w == "certified" and s != "certified"
    ]
    assert not bad, (out[weaker], out[stronger])
