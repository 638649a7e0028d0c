"""PDC synthesis: the basic contract, bad input, and the three outcomes."""

from dataclasses import replace

import numpy as np
import pytest

from tspaper.ts import lmi

from .systems import TWO, UNSTABLE, pendulum

pytestmark = pytest.mark.filterwarnings("ignore:Solution may be inaccurate:UserWarning")


def test_design_places_closed_loop_eigenvalues_left_of_minus_alpha():
    d = lmi.design_pdc([UNSTABLE], alpha=2.0)
    A, B = UNSTABLE
    assert d.report.certified
    assert np.linalg.eigvals(A - B @ d.F[0]).real.max() < -2.0


def test_design_remembers_its_vertices_and_options():
    d = lmi.design_pdc(TWO, 0.5, relaxation="tuan")
    assert d.rules == 2 and d.relaxation == "tuan" and d.time == "continuous"
    assert np.array_equal(d.A, np.array([a for a, _ in TWO]))
    assert np.allclose(
        d.F, np.linalg.solve(d.X, d.M.transpose(0, 2, 1)).transpose(0, 2, 1)
    )
    assert np.allclose(d.lyapunov, np.linalg.inv(d.X))


def test_uncontrollable_unstable_system_raises_infeasible_with_diagnosis():
    A = np.array([[1.0, 0.0], [0.0, -1.0]])
    B = np.array([[0.0], [1.0]])
    with pytest.raises(lmi.InfeasibleLMI) as err:
        lmi.design_pdc([(A, B)], alpha=0.1)
    assert err.value.violated == ["ii 1"]
    assert err.value.worst > 0 and err.value.hint
    assert "infeasible" in err.value.status


def test_verify_rejects_a_perturbed_design():
    d = lmi.design_pdc([UNSTABLE], alpha=1.0)
    bad = replace(d, M=-d.M, F=-d.F)
    assert d.report.certified and not lmi.verify(bad).certified


def test_tuan_relaxation_accepts_what_wtg_accepts():
    # Tuan's blocks are WTG's plus a positive multiple of Υ_ii ≺ 0, so a WTG
    # solution satisfies them; the check is on the same numbers.
    d = lmi.design_pdc(TWO, 0.5, relaxation="wtg")
    assert lmi.verify(
        replace(d, relaxation="tuan"), margin=lmi.MARGIN * lmi.EPS
    ).certified


def test_negative_alpha_is_rejected():
    with pytest.raises(ValueError, match="alpha"):
        lmi.design_pdc([UNSTABLE], alpha=-1.0)


def test_problem_is_compiled_once_with_the_decay_and_user_values_as_parameters():
    import cvxpy as cp

    k = cp.Parameter(name="k")
    A = UNSTABLE[0] + k * np.array([[0.0, 0.0], [1.0, 0.0]])
    prob = lmi.PDCProblem([(A, UNSTABLE[1])])
    assert prob.problem.is_dpp() and set(prob.parameters) == {"k"}
    compiled = prob.problem
    for value in (0.0, 3.0):
        d = prob.solve(0.5, values={"k": value})
        assert d.report.certified and np.isclose(d.A[0, 1, 0], 2.0 + value)
    assert prob.problem is compiled


# --------------------------------------------------------------------------
# Bad input: ValueError before any solve, naming the problem
# --------------------------------------------------------------------------
@pytest.fixture
def no_solve(monkeypatch):
    """Fail the test if any cvxpy problem is solved."""
    import cvxpy as cp

    def refuse(self, *args, **kwargs):
        raise AssertionError("a solve was attempted on invalid input")

    monkeypatch.setattr(cp.Problem, "solve", refuse)


def test_empty_vertex_list_is_rejected(no_solve):
    with pytest.raises(ValueError, match="no vertex"):
        lmi.design_pdc([])


def test_mismatched_shapes_name_the_vertex(no_solve):
    A = np.zeros((2, 2))
    with pytest.raises(ValueError, match=r"vertex 2.*\(3, 1\)"):
        lmi.design_pdc([(A, np.ones((2, 1))), (A, np.ones((3, 1)))])
    with pytest.raises(ValueError, match="vertex 1"):
        lmi.design_pdc([(A, np.ones((3, 1)))])


def test_nan_entry_names_the_vertex(no_solve):
    A, B = UNSTABLE
    bad = A.copy()
    bad[1, 0] = np.nan
    with pytest.raises(ValueError, match="vertex 2: A has a non-finite entry"):
        lmi.design_pdc([(A, B), (bad, B)])


def test_missing_solver_names_the_installed_ones(no_solve):
    import cvxpy as cp

    if "MOSEK" in cp.installed_solvers():
        pytest.skip("MOSEK is installed here")
    with pytest.raises(ValueError, match="not installed") as err:
        lmi.design_pdc([UNSTABLE], solver="MOSEK")
    assert "CLARABEL" in str(err.value)


def test_unknown_relaxation_lists_the_registered_ones(no_solve):
    with pytest.raises(ValueError, match="unknown relaxation 'polya'") as err:
        lmi.design_pdc([UNSTABLE], relaxation="polya")
    assert all(name in str(err.value) for name in lmi.RELAXATIONS)


@pytest.mark.parametrize(
    "option, value",
    [("time", "sampled"), ("objective", "volume"), ("multiplier", "full")],
)
def test_unknown_options_are_rejected_by_name(no_solve, option, value):
    with pytest.raises(ValueError, match=option):
        lmi.design_pdc([UNSTABLE], **{option: value})


# --------------------------------------------------------------------------
# The three outcomes are distinct
# --------------------------------------------------------------------------
UNSTABLE_NO_INPUT = [(np.array([[1.0]]), np.array([[0.0]]))]


@pytest.mark.parametrize("diagnose", [False, True])
def test_infeasible_problem_is_infeasible(diagnose):
    out = lmi.try_design(UNSTABLE_NO_INPUT, 0.0, diagnose=diagnose)
    assert out.status == "infeasible" and isinstance(out.error, lmi.InfeasibleLMI)
    assert out.design is None and not out.certified


def test_solver_error_is_a_numerical_failure_not_infeasible(monkeypatch):
    import cvxpy as cp

    prob = lmi.PDCProblem([UNSTABLE])

    def crash(*args, **kwargs):
        raise cp.error.SolverError("simulated crash")

    monkeypatch.setattr(prob.problem, "solve", crash)
    out = prob.try_solve(0.5)  # no diagnosis: solver error only
    assert out.status == "numerical failure"
    assert (
        isinstance(out.error, lmi.LMINumericalError)
        and "solver_error" in out.error.status
    )


def test_solver_error_stays_a_numerical_failure_when_phase_one_fails_too(monkeypatch):
    import cvxpy as cp

    prob = lmi.PDCProblem([UNSTABLE])

    def crash(self, *args, **kwargs):
        raise cp.error.SolverError("simulated crash")

    monkeypatch.setattr(cp.Problem, "solve", crash)  # the phase-one problem crashes too
    out = prob.try_solve(0.5, diagnose=True)
    assert out.status == "numerical failure"
    assert "phase-one problem failed too" in str(out.error)


def test_a_point_failing_the_recheck_is_not_reported_as_certified(monkeypatch):
    # The solver says "optimal" but the numpy re-check rejects its point
    # (simulated by a re-check that always fails); phase one shows the
    # problem is feasible, so the outcome is a numerical failure: neither a
    # design nor "infeasible".
    import importlib
    from dataclasses import replace as dc_replace

    verify_module = importlib.import_module("tspaper.ts.lmi.verify")  # not the function
    real = verify_module.verify
    monkeypatch.setattr(
        importlib.import_module("tspaper.ts.lmi.synthesis"),  # where it is called
        "verify",
        lambda d, margin=1e-6: dc_replace(real(d, margin), certified=False),
    )
    out = lmi.PDCProblem([UNSTABLE]).try_solve(0.5, diagnose=True)
    assert out.status == "numerical failure" and "re-check" in str(out.error)


# --------------------------------------------------------------------------
# Decay-rate bisection
# --------------------------------------------------------------------------
def test_max_decay_rate_brackets_feasibility():
    d, history = lmi.max_decay_rate([UNSTABLE], gain_bound=20.0, tol=1e-3, alpha_max=50)
    assert {s for _, s in history} <= {"certified", "infeasible"}
    infeasible = [a for a, s in history if s == "infeasible"]
    assert d.report.certified and min(infeasible) - d.alpha <= 2e-3
    assert np.all(np.linalg.norm(d.F, 2, axis=(1, 2)) <= 20.0 * (1 + 1e-6))


def test_decay_rate_of_the_pendulum_is_unbounded_without_an_input_bound():
    # Without a bound on the gains, V' <= -2 alpha V is feasible for every
    # alpha on the WTG pendulum (both vertices are controllable).
    with pytest.raises(lmi.DecayRateUnbounded) as err:
        lmi.max_decay_rate(pendulum(), alpha_max=50.0)
    assert err.value.alpha_max == 50.0 and err.value.design.report.certified


@pytest.mark.parametrize(
    "bound",
    [lmi.GainBound(5000.0), lmi.InputBound(5000.0, x0=[[0.5, 0.0]])],
    ids=["gain", "input"],
)
def test_decay_rate_of_the_pendulum_is_finite_with_a_bound(bound):
    d, history = lmi.max_decay_rate(pendulum(), alpha_max=50.0, constraints=(bound,))
    assert 0 < d.alpha < 50.0 and d.report.certified
    assert history[1] == (50.0, "infeasible")
