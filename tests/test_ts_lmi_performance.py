"""H∞ (L2 gain) and guaranteed-cost PDC against closed forms and Riccati solutions."""

import numpy as np
import pytest
from scipy.linalg import solve_continuous_are, solve_discrete_are

from tspaper.ts import lmi
from tspaper.ts.lmi.analysis import l2_gain
from tspaper.ts.lmi.performance import GuaranteedCost, L2Gain

from .systems import TWO

pytestmark = pytest.mark.filterwarnings("ignore:Solution may be inaccurate")


def hinf_norm(A, Bw, C, Dw=None, time="continuous", n=4000):
    """sup_ω σ_max of the transfer matrix on a dense grid (no LMI code)."""
    Dw = np.zeros((C.shape[0], Bw.shape[1])) if Dw is None else Dw
    if time == "continuous":
        s = 1j * np.concatenate([[0.0], np.logspace(-3, 3, n)])
    else:
        s = np.exp(1j * np.linspace(0, np.pi, n))
    I = np.eye(len(A))
    return max(np.linalg.norm(C @ np.linalg.solve(si * I - A, Bw) + Dw, 2) for si in s)


@pytest.mark.parametrize("a, b", [(-1.0, 2.0), (-0.5, 1.0), (-2.0, 0.5)])
def test_hinf_state_feedback_reaches_its_closed_form(a, b):
    # x' = a x + b u + w, z = (x, u), a < 0: inf over f of ‖z/w‖∞ is
    # min_f √(1 + f²)/(b f − a) = 1/√(a² + b²) at f = −b/a (Cauchy–Schwarz).
    cons = (L2Gain(Bw=[[1.0]], C=[[1.0], [0.0]], D=[[0.0], [1.0]]),)
    d = lmi.design_pdc(
        [(np.array([[a]]), np.array([[b]]))], 0.0, constraints=cons, objective="l2_gain"
    )
    assert d.l2_gain == pytest.approx(1 / np.hypot(a, b), rel=1e-3)
    assert d.F[0, 0, 0] == pytest.approx(-b / a, rel=2e-2)


def test_l2_gain_of_one_rule_is_its_hinf_norm():
    # Bounded real lemma, exact for one rule: against a frequency sweep.
    A = np.array([[0.0, 1.0], [-2.0, -0.3]])
    B, Bw, C = (
        np.array([[0.0], [1.0]]),
        np.array([[0.0], [1.0]]),
        np.array([[1.0, 0.0]]),
    )
    F = np.array([[[1.0, 0.5]]])
    g = l2_gain([(A, B)], F, Bw, C).gamma
    assert g == pytest.approx(hinf_norm(A - B @ F[0], Bw, C), rel=1e-3)


def test_discrete_l2_gain_of_one_rule_is_its_hinf_norm():
    # x⁺ = 0.5 x + w, z = x: ‖1/(z − 0.5)‖∞ = 2.
    A = np.array([[0.5]])
    g = l2_gain([A], None, [[1.0]], [[1.0]], time="discrete").gamma
    assert g == pytest.approx(2.0, rel=1e-3)


def test_l2_gain_of_two_rules_bounds_every_frozen_vertex():
    # The PDC bound holds for every membership history, so it is at least the
    # H∞ norm of each frozen closed loop A_i − B_i F_i.
    d = lmi.design_pdc(TWO, 0.2, gain_bound=10.0)
    Bw, C = np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]])
    g = l2_gain(TWO, d.F, Bw, C).gamma
    frozen = [hinf_norm(A - B @ F, Bw, C) for (A, B), F in zip(TWO, d.F)]
    assert np.isfinite(g) and g >= max(frozen) * (1 - 1e-3)


def test_l2_gain_composes_with_a_decay_rate_and_a_gain_bound():
    cons = (L2Gain(Bw=[[0.0], [1.0]], C=[[1.0, 0.0]]), lmi.GainBound(10.0))
    d = lmi.design_pdc(TWO, 0.3, constraints=cons, objective="l2_gain")
    assert d.report.certified and d.gain_norm <= 10.0 * (1 + 1e-6)
    assert "l2 ii 1" in d.report.block_max_eig and "ii 1" in d.report.block_max_eig


@pytest.mark.parametrize("time", ["continuous", "discrete"])
def test_guaranteed_cost_of_one_rule_is_the_lqr_cost(time):
    # min x0ᵀ X⁻¹ x0 subject to the cost LMI is x0ᵀ P x0, P the Riccati solution
    # (the infimum: the strict margin 1e-5 costs 0.2 % in discrete time, so the
    # margin here is 1e-7).
    if time == "continuous":
        A = np.array([[0.0, 1.0], [2.0, 0.0]])
    else:
        A = np.array([[1.0, 0.1], [0.2, 1.0]])
    B = np.array([[0.0], [1.0]])
    Q, R, x0 = np.diag([1.0, 2.0]), np.array([[0.5]]), np.array([1.0, -0.5])
    P = (solve_continuous_are if time == "continuous" else solve_discrete_are)(
        A, B, Q, R
    )
    d = lmi.design_pdc(
        [(A, B)],
        0.0,
        constraints=(GuaranteedCost(Q, R, x0),),
        objective="cost",
        time=time,
        margin=1e-7,
    )
    assert d.cost_bound == pytest.approx(x0 @ P @ x0, rel=1e-3)


@pytest.mark.parametrize(
    "make",
    [
        lambda: L2Gain([[1.0]], [[1.0]], gamma=-1.0),
        lambda: GuaranteedCost(np.eye(2), -np.eye(1))._weights(2, 1),
        lambda: L2Gain([[1j]], [[1.0]])._matrices(None),
    ],
    ids=["negative gamma", "R not positive", "complex Bw"],
)
def test_bad_performance_input_raises(make):
    with pytest.raises((ValueError, AttributeError)):
        make()


def test_objective_without_its_constraint_raises():
    with pytest.raises(ValueError, match="L2Gain"):
        lmi.PDCProblem(TWO, objective="l2_gain")
