"""Generic sector-nonlinearity models, on plants that are not the arm."""

import numpy as np
import pytest

from tspaper.ts import (
    OutsideRegionError,
    affine_coefficients,
    grid_bounds,
    search_bounds,
    sector_model,
    vertex_properties,
)
from tspaper.ts.examples import simple_pendulum


def _pendulum():
    return simple_pendulum(g_over_l=9.81, angle=np.pi, rate=5.0)


def _pendulum_matrices(z, g_l=9.81):
    """Return the pendulum's A(z) and B, written out by hand."""
    A = np.zeros(z.shape[:-1] + (2, 2))
    A[..., 0, 1], A[..., 1, 0] = 1.0, -g_l * z[..., 0]
    return A, np.broadcast_to([[0.0], [1.0]], z.shape[:-1] + (2, 1))


def test_pendulum_model_reproduces_the_nonlinear_vector_field():
    model = _pendulum()
    x = model.region.sample(500, seed=1)
    A, B = model.blend(x)
    f = np.stack([x[:, 1], -9.81 * np.sin(x[:, 0])], -1)
    # Rounding of a two-term convex combination of entries of size 10.
    assert np.abs(np.einsum("nij,nj->ni", A, x) - f).max() < 1e-12
    assert np.allclose(B, [[0.0], [1.0]])


def test_vertices_are_the_matrices_at_the_premise_extremes():
    model = _pendulum()
    assert model.rules == 2 and model.states == 2 and model.inputs == 1
    assert np.allclose(model.A[0], _pendulum_matrices(np.array([0.0]))[0])
    assert np.allclose(model.A[1], _pendulum_matrices(np.array([1.0]))[0])


def test_memberships_are_a_partition_of_unity_that_interpolates_the_premise():
    model = _pendulum()
    x = model.region.sample(1000, seed=2)
    h = model.memberships(x)
    assert np.all(h >= 0) and np.allclose(h.sum(-1), 1.0, atol=1e-14)
    assert np.allclose(h @ model.vertex_premises, model.premises(x), atol=1e-14)


def test_state_outside_region_raises():
    with pytest.raises(OutsideRegionError, match="region"):
        _pendulum().memberships([0.0, 6.0])


def test_premise_outside_bounds_raises_naming_it_even_without_region():
    model = sector_model(
        lambda x: np.asarray(x)[..., :1],
        [[-1.0, 1.0]],
        lambda z: (z[..., None], np.ones(z.shape[:-1] + (1, 1))),
        names=("speed",),
    )
    with pytest.raises(OutsideRegionError, match="speed"):
        model.memberships([1.5])


def test_degenerate_bounds_make_a_constant_premise():
    m = sector_model(
        lambda x: np.asarray(x)[..., :1] * 0 + 2.0,
        [[2.0, 2.0]],
        lambda z: (z[..., None] * np.ones((1, 1)), np.ones(z.shape[:-1] + (1, 1))),
    )
    h = m.memberships(np.array([[0.3], [5.0]]))
    assert np.allclose(h, 0.5)
    assert np.allclose(m.blend(np.array([0.3]))[0], 2.0)


def test_non_affine_matrices_are_rejected():
    with pytest.raises(ValueError, match="affine"):
        sector_model(
            lambda x: x,
            [[0.0, 1.0]],
            lambda z: (z[..., None] ** 2, np.ones(z.shape[:-1] + (1, 1))),
        )


def test_bilinear_matrices_are_accepted_and_interpolated_exactly():
    # A(z) = z1 z2 is affine in each premise: product memberships are exact.
    def mats(z):
        return (z[..., :1, None] * z[..., 1:, None], np.ones(z.shape[:-1] + (1, 1)))

    m = sector_model(lambda x: np.asarray(x), [[-1.0, 2.0], [0.5, 3.0]], mats)
    x = np.random.default_rng(3).uniform([-1, 0.5], [2, 3], (200, 2))
    assert np.allclose(m.blend(x)[0][:, 0, 0], x[:, 0] * x[:, 1], atol=1e-13)


def test_affine_coefficients_recover_an_affine_map():
    A0, dA = (
        np.array([[1.0, 2.0], [3.0, 4.0]]),
        np.array([[[0, 1], [0, 0]], [[2, 0], [0, -1]]]),
    )
    B0, dB = np.array([[0.0], [1.0]]), np.array([[[1.0], [0]], [[0], [0]]])

    def mats(z):
        return (A0 + np.tensordot(z, dA, (-1, 0)), B0 + np.tensordot(z, dB, (-1, 0)))

    a0, da, b0, db = affine_coefficients(mats, 2)
    assert np.allclose(a0, A0) and np.allclose(da, dA) and np.allclose(b0, B0)
    assert np.allclose(db, dB)


def test_search_bounds_find_interior_extremes_a_grid_misses():
    # z = sin(3x) on [0, 1]: max 1 at x = π/6 (between grid points), min 0 at x = 0.
    prem = lambda x: np.sin(3 * np.asarray(x)[..., :1])  # noqa: E731
    grid = grid_bounds(prem, [[0.0, 1.0]], grid=4)
    search = search_bounds(prem, [[0.0, 1.0]], grid=4, starts=2)
    assert grid[0, 1] < 1 - 1e-3
    # Converged L-BFGS-B on a smooth function: far below the grid's error.
    assert np.isclose(search[0, 1], 1.0, atol=1e-8) and search[0, 0] == 0.0


def test_vertex_controllability_agrees_with_python_control():
    import control

    model = _pendulum()
    for props, (A, B) in zip(vertex_properties(model), model.vertices()):
        assert props["ctrb_rank"] == np.linalg.matrix_rank(control.ctrb(A, B)) == 2
