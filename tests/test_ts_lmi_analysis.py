"""Stability analysis: common_lyapunov against the Shorten–Narendra closed form."""

import numpy as np
import pytest

from tspaper.ts import lmi
from tspaper.ts.lmi.analysis import common_lyapunov

from .systems import TWO

pytestmark = pytest.mark.filterwarnings("ignore:Solution may be inaccurate")


def pair(k):
    """A1 = [[-1, k], [0, -1]], A2 = A1 rotated: a CQLF exists iff |k| < 2.

    Shorten & Narendra (2003): two Hurwitz 2 × 2 matrices have a common
    quadratic Lyapunov function iff A1 A2 and A1 A2⁻¹ have no negative real
    eigenvalue. Here det(A1 A2) = 1 and tr(A1 A2) = 2 − k², so A1 A2 has a
    negative real eigenvalue iff 2 − k² <= −2, i.e. |k| >= 2; A1 A2⁻¹ has
    trace 2 + k² > 0. With the decay rate α, A_i + αI = (1 − α)·(the pair
    with k/(1 − α)), so the largest α is 1 − |k|/2.
    """
    return [np.array([[-1.0, k], [0.0, -1.0]]), np.array([[-1.0, 0.0], [-k, -1.0]])]


def shorten_narendra(A1, A2):
    """Return the closed-form test: no negative real eigenvalue in A1A2, A1A2⁻¹."""
    for Mx in (A1 @ A2, A1 @ np.linalg.inv(A2)):
        ev = np.linalg.eigvals(Mx)
        if np.any((np.abs(ev.imag) < 1e-12) & (ev.real < 0)):
            return False
    return True


@pytest.mark.parametrize("k", [0.5, 1.5, 1.9, 1.98, 2.02, 2.1, 3.0])
def test_common_lyapunov_agrees_with_shorten_narendra(k):
    # Within 1 % of the boundary |k| = 2 on both sides.
    expected = shorten_narendra(*pair(k))
    assert expected == (abs(k) < 2)
    if expected:
        d = common_lyapunov(pair(k))
        P = d.lyapunov
        for A in pair(k):
            assert np.linalg.eigvalsh(A.T @ P + P @ A).max() < 0
    else:
        with pytest.raises(lmi.InfeasibleLMI):
            common_lyapunov(pair(k))


@pytest.mark.parametrize("k", [0.6, 1.0, 1.4])
def test_decay_rate_of_the_pair_matches_its_closed_form(k):
    # α* = 1 − k/2: certified 0.01 below, infeasible 0.01 above.
    star = 1 - k / 2
    d = common_lyapunov(pair(k), alpha=star - 0.01)
    assert d.report.certified and d.alpha == pytest.approx(star - 0.01)
    with pytest.raises(lmi.InfeasibleLMI):
        common_lyapunov(pair(k), alpha=star + 0.01)


def test_max_decay_rate_of_the_open_loop_with_given_zero_gains():
    # The bisection runs on an analysis problem too (gains fixed): α* = 0.5.
    pairs = [(A, np.zeros((2, 1))) for A in pair(1.0)]
    res = lmi.max_decay_rate(pairs, gains=np.zeros((2, 1, 2)), tol=1e-3, alpha_max=5.0)
    assert res.alpha == pytest.approx(0.5, abs=3e-3) and not res.failed


def test_closed_loop_analysis_certifies_a_synthesised_design():
    # The gains of a design at α = 0.5 (Tuan) are certified by the analysis at
    # the same α and relaxation, and not at a much larger α.
    d = lmi.design_pdc(TWO, 0.5, relaxation="tuan", gain_bound=10.0)
    again = common_lyapunov(TWO, d.F, alpha=0.5, relaxation="tuan")
    assert again.report.certified and np.allclose(again.F, d.F)
    with pytest.raises(lmi.InfeasibleLMI):
        common_lyapunov(TWO, d.F, alpha=20.0, relaxation="tuan")


def test_discrete_open_loop_common_lyapunov():
    # Schur matrices with a common P: A1 = 0.5 R(θ), A2 = 0.5 R(−θ) share P = I.
    c, s = np.cos(0.7), np.sin(0.7)
    A1 = 0.5 * np.array([[c, -s], [s, c]])
    d = common_lyapunov([A1, A1.T], time="discrete", alpha=0.6)
    # ρ = 0.5 gives the rate −ln 0.5 = 0.693 per step > 0.6.
    P = d.lyapunov
    for A in (A1, A1.T):
        assert np.linalg.eigvalsh(A.T @ P @ A - np.exp(-1.2) * P).max() < 0


def test_gains_without_input_matrices_raise():
    with pytest.raises(ValueError, match="input matrices"):
        common_lyapunov(pair(1.0), np.zeros((2, 1, 2)))
