"""Tests of the arm's sampled-data proof (tspaper.arm.sampling)."""

import numpy as np

from tspaper.arm import designs, sampling


def test_arm_remainder_bound_holds_against_the_true_one_step_map():
    """‖S(x(T) − model)‖ <= ρ‖S x0‖ at 60 states of the set, at 1 kHz, for the best δ."""
    ratios = sampling.remainder_ratios(designs.largest_set_design(), n=60)
    assert np.all(ratios <= 1.0)


def test_arm_remainder_bound_holds_at_the_proven_period():
    """The same at PROVEN_PERIOD, for the chosen design."""
    ratios = sampling.remainder_ratios(
        designs.certified_design(), sampling.PROVEN_PERIOD, n=30, seed=3
    )
    assert np.all(ratios <= 1.0)


def test_arm_is_proven_at_the_proven_period():
    """At PROVEN_PERIOD both regulators decay at half their continuous-time rate."""
    for d in (designs.largest_set_design(), designs.certified_design()):
        proof = sampling.sampled_proof(d, sampling.PROVEN_PERIOD, d.pdc.alpha / 2)
        assert proof.proven, proof.reason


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


def test_set_point_on_the_path_carries_the_same_proof():
    """The set point at the path's start: refused at 1 kHz, proven at PROVEN_PERIOD."""
    from tspaper.arm import trajectory
    from tspaper.arm.params import PAPER_PARAMS

    q = trajectory.DEFAULT_PATH.reference(np.array([0.0]), PAPER_PARAMS).q[0]
    d = designs.set_point_design(PAPER_PARAMS, q)
    assert not sampling.sampled_proof(d, alpha=0.0).proven
    proof = sampling.sampled_proof(d, sampling.PROVEN_PERIOD, d.pdc.alpha / 2)
    assert proof.proven, proof.reason
