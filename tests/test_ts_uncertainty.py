import numpy as np
import pytest

from tspaper.ts import NormBounded, frozen_premise_uncertainty


def test_matrix_and_fit_are_inverse_for_representable_perturbations():
    rng = np.random.default_rng(1)
    u = NormBounded(rng.normal(size=(3, 2)), rng.normal(size=(2, 3)), ("a", "b"))
    delta = rng.uniform(-1, 1, (50, 2))
    fit, residual = u.fit(u.matrix(delta))
    # Least squares on a well-conditioned 2-column basis: rounding only.
    assert np.allclose(fit, delta, atol=1e-12) and residual.max() < 1e-12


def test_fit_reports_the_unrepresentable_part():
    u = NormBounded(np.eye(2)[:, :1], np.array([[1.0, 0.0]]))
    _, residual = u.fit(np.array([[0.0, 0.0], [0.0, 3.0]]))
    assert np.isclose(residual, 3.0)


def test_mismatched_shapes_are_rejected():
    with pytest.raises(ValueError, match="match"):
        NormBounded(np.ones((3, 2)), np.ones((3, 3)))


def test_frozen_premise_bound_splits_each_term_into_rank_one_channels():
    E = np.diag([1.0, 2.0])  # rank two: two channels, both labelled "z"
    u = frozen_premise_uncertainty(E[None], [0.5], ["z"])
    assert u.channels == 2 and u.labels == ("z", "z")
    # δ = ±1 on every channel of a premise reproduces ±radius · ∂A/∂z.
    assert np.allclose(u.matrix([1.0, 1.0]), 0.5 * E)


def test_premises_that_do_not_enter_a_get_no_channel():
    u = frozen_premise_uncertainty(np.zeros((1, 2, 2)), [1.0], ["z"])
    assert u.channels == 0
