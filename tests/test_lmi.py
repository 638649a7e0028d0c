import numpy as np
import pytest

from tspaper import PAPER_PARAMS as P
from tspaper import dynamics, lmi, paper, tsmodel

pytestmark = pytest.mark.filterwarnings("ignore:Solution may be inaccurate:UserWarning")

UNSTABLE = (np.array([[0.0, 1.0], [2.0, 0.0]]), np.array([[0.0], [1.0]]))


@pytest.fixture(scope="module")
def certified():
    return lmi.certified_design(P)


@pytest.fixture(scope="module")
def paper8():
    return {u: tsmodel.paper_reduced_model(P, tsmodel.PAPER_REGION, u) for u in ("paper", "rigorous")}


def test_design_places_closed_loop_eigenvalues_left_of_minus_alpha():
    d = lmi.design_pdc([UNSTABLE], alpha=2.0)
    A, B = UNSTABLE
    assert d.report.certified
    assert np.linalg.eigvals(A - B @ d.F[0]).real.max() < -2.0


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
    bad = lmi.PDCDesign(d.X, -d.M, -d.F, d.gamma, d.alpha, d.status, d.relaxation)
    assert not lmi.verify(bad, [UNSTABLE]).certified


def test_negative_alpha_is_rejected():
    with pytest.raises(ValueError, match="alpha"):
        lmi.design_pdc([UNSTABLE], alpha=-1.0)


def test_max_decay_rate_brackets_feasibility():
    A, B = UNSTABLE
    d, history = lmi.max_decay_rate([UNSTABLE], gain_bound=20.0, tol=1e-3, alpha_max=50)
    infeasible = [a for a, ok in history if not ok]
    assert d.report.certified and min(infeasible) - d.alpha <= 2e-3
    assert np.all(np.linalg.norm(d.F, 2, axis=(1, 2)) <= 20.0 * (1 + 1e-6))


def test_tuan_relaxation_accepts_what_wtg_accepts(certified):
    # Tuan's blocks are WTG's plus negative multiples of Ξ_ii, so a WTG
    # solution satisfies them; the check is on the same numbers.
    model = certified.model
    tuan = lmi.PDCDesign(certified.X, certified.M, certified.F, certified.gamma,
                         certified.alpha, certified.status, "tuan")
    assert lmi.verify(tuan, model.vertices(), model.uncertainty).certified


@pytest.mark.parametrize("form", ["paper", "rigorous"])
def test_paper_8_rule_model_is_infeasible_even_at_zero_decay(paper8, form):
    m = paper8[form]
    with pytest.raises(lmi.InfeasibleLMI):
        lmi.design_pdc(m.vertices(), 0.0, uncertainty=m.uncertainty)


def test_vertex_input_blocks_of_the_paper_box_have_a_singular_combination(paper8):
    det_min, _ = lmi.input_singularity(paper8["rigorous"])
    assert det_min < 0
    det_trap, _ = lmi.input_singularity(tsmodel.trapezoid_model(P))
    assert det_trap > 0


def test_certified_design_passes_the_numpy_check(certified):
    rep = lmi.verify(certified, certified.model.vertices(), certified.model.uncertainty)
    assert rep.certified and rep.x_min_eig >= 1 - 1e-6


def test_certificate_holds_for_the_nonlinear_arm(certified):
    xs = lmi.CERTIFIED_REGION.sample(20_000, seed=11)
    v = lmi.lyapunov_derivative_check(
        certified, lambda x: dynamics.forward_dynamics(x, certified.control(x), P), xs)
    V = np.einsum("ni,ij,nj->n", xs, certified.lyapunov, xs)
    assert np.all(v / V < 0)


def test_gain_of_certified_design_is_a_convex_blend(certified):
    x = lmi.CERTIFIED_REGION.sample(5, seed=12)
    K = certified.gain(x)
    h = certified.model.memberships(x)
    assert np.allclose(K, np.einsum("ni,ijk->njk", h, certified.F))


def test_scs_gives_the_same_verdicts_as_clarabel():
    model = tsmodel.trapezoid_model(P, lmi.CERTIFIED_REGION)
    for solver in ("CLARABEL", "SCS"):
        with pytest.raises(lmi.InfeasibleLMI):
            lmi.design_pdc(model.vertices(), 0.0, uncertainty=model.uncertainty,
                           gain_bound=300.0, solver=solver)
    a = lmi.design_pdc([UNSTABLE], 1.0, solver="CLARABEL")
    b = lmi.design_pdc([UNSTABLE], 1.0, solver="SCS", eps=1e-9, max_iters=200_000)
    assert a.report.certified and b.report.certified
    # The objective trace(X) fixes X (strictly convex in this case); the M_i,
    # and so the gains, are not unique, so only X is compared.
    assert np.allclose(a.X, b.X, rtol=1e-4, atol=1e-4)


def test_printed_gains_violate_the_lmis_on_our_model(paper8):
    m = paper8["paper"]
    worst, violated = lmi.best_margin(m.vertices(), paper.P_PRINTED, paper.F_PRINTED, 0.0,
                                      m.uncertainty)
    assert worst > 0 and violated
    assert np.all(np.linalg.eigvalsh(paper.P_PRINTED) > 0)


def test_bisection_problem_is_compiled_once_with_alpha_as_parameter():
    model = tsmodel.trapezoid_model(P, lmi.CERTIFIED_REGION)
    prob = lmi._Problem(model.vertices(), model.uncertainty, "wtg", "diagonal")
    assert prob.problem.is_dpp() and prob.alpha.name() == "alpha"
