"""Tests of the arm's sampled-data proof (tspaper.arm.sampling)."""

import numpy as np

from tspaper.arm import designs, sampling
from tspaper.ts.lmi import zoh_vertices
from tspaper.ts.lmi.sampled import one_step_residual


def test_arm_remainder_bound_holds_against_the_true_one_step_map():
    """‖S(x(T) − model)‖ <= ρ‖S x0‖ at 40 states of the set, at 1 kHz, for the best δ."""
    d = designs.largest_set_design()
    proof = sampling.sampled_proof(d, alpha=0.0)
    rem = proof.remainder
    pdc = d.pdc
    T = d.sample_period
    Phi, Gam = zoh_vertices(pdc.A, pdc.B, T)
    P = pdc.lyapunov
    w, V = np.linalg.eigh(P)
    S = (V * np.sqrt(w)) @ V.T
    f = sampling.error_dynamics(d)
    rng = np.random.default_rng(1)
    dirs = rng.normal(size=(40, 4))
    scale = rem.radius * rng.uniform(0.2, 1.0, 40)
    x0s = dirs * (scale / np.sqrt(np.einsum("ni,ij,nj->n", dirs, P, dirs)))[:, None]
    unc = pdc.uncertainty
    for x0 in x0s:
        h = pdc.model.memberships(x0)
        u = -pdc.gain(x0) @ x0
        nominal = np.einsum("i,imn,n->m", h, Phi, x0) + np.einsum(
            "i,imn,n->m", h, Gam, u
        )
        channels = T * unc.H.T * (unc.W @ x0)[:, None]
        res = one_step_residual(f, x0, u, T, nominal, channels, weight=S)
        assert res <= rem.rho * np.linalg.norm(S @ x0)


def test_arm_lipschitz_constants_bound_finite_differences():
    """The proven constants exceed ‖A(x) − A(x')‖/‖x − x'‖ at 200 random pairs."""
    from tspaper.arm import dynamics
    from tspaper.arm.params import PAPER_PARAMS

    lip = sampling.matrix_lipschitz()
    rng = np.random.default_rng(2)
    box = designs.REGULATOR_REGION.box[:, 1]
    x = rng.uniform(-box, box, (200, 4))
    y = np.clip(x + rng.normal(scale=0.05, size=x.shape), -box, box)

    def mats(e):
        return dynamics.state_matrices_from_premises(
            dynamics.error_premise_variables(e, PAPER_PARAMS, np.zeros(4)), PAPER_PARAMS
        )

    (Ax, Bx), (Ay, By) = mats(x), mats(y)
    dist = np.linalg.norm(x - y, axis=1)
    assert np.all(np.linalg.norm(Ax - Ay, 2, axis=(1, 2)) <= lip.lipschitz_A * dist)
    assert np.all(np.linalg.norm(Bx - By, 2, axis=(1, 2)) <= lip.lipschitz_B * dist)


def test_arm_at_one_kilohertz_is_not_proven():
    """The proven remainder at 1 kHz exceeds the per-sample decay margin: refused."""
    proof = sampling.sampled_proof(designs.largest_set_design())
    assert not proof.proven
