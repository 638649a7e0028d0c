"""Reduced models on a toy plant: kept premises by name, the rest frozen."""

import numpy as np
import pytest

from tspaper.ts import Region, centre_radius, coverage, reduce_premises

# x1' = (−1 − z1 + z3) x1 + 2 z2 x2 + (1 + z1) u,  x2' = (−2 + z3) x2 + u,
# z1 = sin² x1, z2 = cos x1 / 10, z3 = x1 x2 / 4, on |x| <= 1.
NAMES = ("z1", "z2", "z3")
REGION = Region.symmetric([1.0, 1.0])


def premises(x):
    x = np.asarray(x, float)
    return np.stack(
        [np.sin(x[..., 0]) ** 2, np.cos(x[..., 0]) / 10, x[..., 0] * x[..., 1] / 4], -1
    )


def matrices(z, overlap=False):
    z = np.asarray(z, float)
    A = np.zeros(z.shape[:-1] + (2, 2))
    A[..., 0, 0] = -1 - z[..., 0] + z[..., 2]
    A[..., 0, 0 if overlap else 1] += 2 * z[..., 1]
    A[..., 1, 1] = -2 + z[..., 2]
    B = np.zeros(z.shape[:-1] + (2, 1))
    B[..., 0, 0] = 1 + z[..., 0]
    B[..., 1, 0] = 1.0
    return A, B


BOUNDS = np.array([[0.0, np.sin(1) ** 2], [np.cos(1) / 10, 0.1], [-0.25, 0.25]])


@pytest.fixture(scope="module")
def reduced():
    return reduce_premises(
        premises, BOUNDS, matrices, NAMES, kept=("z1",), region=REGION
    )


def test_kept_and_frozen_premises_are_named(reduced):
    assert (
        reduced.rules == 2
        and reduced.kept == ("z1",)
        and reduced.frozen == ("z2", "z3")
    )
    assert reduced.all_names == NAMES and np.array_equal(reduced.full_bounds, BOUNDS)
    mid, rad = centre_radius(BOUNDS)
    assert np.allclose(reduced.midpoints, mid) and np.allclose(reduced.radii, rad)


def test_vertices_freeze_the_other_premises_at_their_midpoints(reduced):
    z = np.array([BOUNDS[0, 0], *reduced.midpoints[1:]])
    assert np.allclose(reduced.A[0], matrices(z)[0])


def test_frozen_premise_uncertainty_covers_the_residual_exactly(reduced):
    # z2 enters one entry (one channel), z3 two entries on the diagonal
    # (a rank-two term: two channels sharing δ3). By construction every
    # residual is Σ_k δ_k r_k ∂A/∂z_k with |δ_k| <= 1.
    assert reduced.uncertainty.channels == 3
    x = np.concatenate([REGION.sample(3000, seed=1), REGION.corners()])
    c = coverage(reduced, x)
    assert c.covered.all() and c.counterexample() is None
    assert c.size.max() <= 1 + 1e-9


def test_coverage_is_exact_when_channels_share_a_matrix_entry():
    red = reduce_premises(
        premises,
        BOUNDS,
        lambda z: matrices(z, overlap=True),
        NAMES,
        kept=("z1",),
        region=REGION,
    )
    assert coverage(red, REGION.sample(3000, seed=1)).covered.all()


def test_b_is_exact_because_it_depends_on_kept_premises_only(reduced):
    x = REGION.sample(200, seed=2)
    assert np.allclose(reduced.blend(x)[1], reduced.exact(x)[1], atol=1e-14)


def test_freezing_a_premise_that_enters_b_is_rejected():
    with pytest.raises(ValueError, match="B.*z1"):
        reduce_premises(premises, BOUNDS, matrices, NAMES, kept=("z2",))


@pytest.mark.parametrize("kept", [("z4",), ("z1", "speed")])
def test_unknown_premise_names_are_rejected_by_name(kept):
    with pytest.raises(ValueError, match="unknown premise"):
        reduce_premises(premises, BOUNDS, matrices, NAMES, kept=kept)


def test_dependent_premises_are_substituted_not_frozen():
    # z3 = 2 z1 exactly: substituting it leaves only z2 frozen.
    prem = lambda x: np.stack([x[..., 0], np.cos(x[..., 0]) / 10, 2 * x[..., 0]], -1)  # noqa: E731
    bounds = np.array([[-1.0, 1.0], [np.cos(1) / 10, 0.1], [-2.0, 2.0]])
    red = reduce_premises(
        prem,
        bounds,
        matrices,
        NAMES,
        kept=("z1",),
        dependent={"z3": {"z1": 2.0}},
        region=REGION,
    )
    assert red.frozen == ("z2",) and red.uncertainty.channels == 1
    assert coverage(red, REGION.sample(500, seed=3)).covered.all()
