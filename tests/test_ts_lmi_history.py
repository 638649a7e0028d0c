"""A compiled PDC problem does not depend on its history; bisections retry failures."""

import numpy as np
import pytest

from tests.systems import TWO, UNSTABLE
from tspaper.ts import lmi
from tspaper.ts.examples import simple_pendulum

#: Trial decay rates replayed after an infeasible solve at a large α.
REPLAY = (0.0, 0.1, 0.25, 0.4, 0.5, 1.3, 0.3, 0.05)


@pytest.mark.parametrize(
    "system, relaxation, bound",
    [
        ([UNSTABLE], "wtg", 3.0),
        (TWO, "tuan", 4.0),
        (simple_pendulum(), "fang", 4.0),
    ],
    ids=["unstable", "two-rule", "simple-pendulum"],
)
def test_outcome_after_an_infeasible_solve_equals_a_fresh_problems(
    system, relaxation, bound
):
    # History that broke the warm-started solver: infeasible at α = 100, then
    # smaller α. Each re-solve must give a fresh problem's status and, when
    # certified, its X to 1e-9 (both start cold from the same data).
    def problem():
        return lmi.PDCProblem(
            system, relaxation=relaxation, constraints=(lmi.GainBound(bound),)
        )

    used = problem()
    assert used.try_solve(100.0).status == "infeasible"
    for alpha in REPLAY:
        again, fresh = used.try_solve(alpha), problem().try_solve(alpha)
        assert again.status == fresh.status, alpha
        if fresh.certified:
            np.testing.assert_allclose(again.design.X, fresh.design.X, atol=1e-9)


def test_a_cold_retry_after_a_failure_equals_a_fresh_solve():
    # A failure forced by an iteration limit, then the same α with the default
    # options: the outcome is that of a fresh problem.
    prob = lmi.PDCProblem(TWO, constraints=(lmi.GainBound(5.0),))
    failed = prob.try_solve(0.5, solver_options={"max_iter": 2})
    assert failed.status == "numerical failure"
    again = prob.try_solve(0.5)
    fresh = lmi.PDCProblem(TWO, constraints=(lmi.GainBound(5.0),)).try_solve(0.5)
    assert again.certified and fresh.certified
    np.testing.assert_allclose(again.design.X, fresh.design.X, atol=1e-9)


def test_fallback_solver_certifies_after_a_numerical_failure():
    # Clarabel stopped after two iterations cannot certify; the fallback (SCS)
    # can, and the design's status names it.
    prob = lmi.PDCProblem(
        [UNSTABLE], constraints=(lmi.GainBound(20.0),), solver_options={"max_iter": 2}
    )
    assert prob.try_solve(0.5).status == "numerical failure"
    out = prob.try_solve(0.5, fallback=True)
    assert out.certified and "SCS" in out.design.status


def test_max_decay_rate_reports_points_rescued_by_the_fallback():
    # Every trial of the crippled primary solver fails; the bisection must still
    # find the decay rate of the unhampered problem (to the tolerance), and
    # list the trials the fallback rescued.
    tol = 1e-2
    crippled = lmi.max_decay_rate(
        [UNSTABLE],
        gain_bound=5.0,
        tol=tol,
        alpha_max=10.0,
        solver_options={"max_iter": 2},
    )
    plain = lmi.max_decay_rate([UNSTABLE], gain_bound=5.0, tol=tol, alpha_max=10.0)
    assert crippled.rescued and crippled.design.report.certified
    assert abs(crippled.alpha - plain.alpha) <= 2 * tol
    design, history = crippled  # still unpacks as (design, history)
    assert design is crippled.design and len(history) >= 3


def test_unknown_solve_keyword_raises_type_error():
    with pytest.raises(TypeError):
        lmi.design_pdc([UNSTABLE], 0.1, relaxtion="tuan")
