import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tspaper import PAPER_PARAMS as P
from tspaper import dynamics as d
from tspaper import tsmodel as t


@pytest.fixture(scope="module")
def bounds():
    return t.premise_bounds(P, t.PAPER_REGION)


@pytest.fixture(scope="module")
def full(bounds):
    return t.full_model(P, t.PAPER_REGION, bounds)


def test_region_box_has_the_paper_limits():
    assert t.PAPER_REGION.box.shape == (4, 2)
    assert np.allclose(t.PAPER_REGION.box[:, 1], [np.pi, np.pi, 15, 15])


def test_analytic_bounds_agree_with_global_search(bounds):
    search = t.search_bounds(lambda x: d.premise_variables(x, P), t.PAPER_REGION.box,
                             grid=21, starts=3)
    scale = np.abs(bounds).max(1, keepdims=True)
    # Both are converged optimisations of the same smooth functions.
    assert np.allclose(search, bounds, atol=1e-7 * scale)


def test_bounds_enclose_premises_at_random_states(bounds):
    z = d.premise_variables(t.PAPER_REGION.sample(200_000, seed=1), P)
    assert np.all(z >= bounds[:, 0] - 1e-12) and np.all(z <= bounds[:, 1] + 1e-12)
    # ... and are nearly attained: sampling gets within 2 % of each range.
    width = bounds[:, 1] - bounds[:, 0]
    assert np.all(z.min(0) - bounds[:, 0] < 0.02 * width)
    assert np.all(bounds[:, 1] - z.max(0) < 0.02 * width)


def test_z11_is_positive_because_det_m_is(bounds):
    assert bounds[10, 0] > 0
    assert np.isclose(bounds[10, 0], 1 / (P.a3 * (P.a1 - P.a3)))
    assert np.isclose(bounds[10, 1], 1 / P.min_det_mass_matrix)


def test_sinc_range_matches_dense_sampling():
    for lo, hi in [(-1.0, 2.0), (3.0, 9.0), (-7.0, -4.0), (0.5, 0.6)]:
        x = np.linspace(lo, hi, 200001)
        v = np.sinc(x / np.pi)
        got = t.sinc_range(lo, hi)
        assert np.isclose(got[0], v.min(), atol=1e-9) and np.isclose(got[1], v.max(), atol=1e-9)


def test_full_model_has_2048_rules(full):
    assert full.A.shape == (2048, 4, 4) and full.B.shape == (2048, 4, 2)


def test_full_model_reproduces_state_matrices_at_random_states(full):
    x = t.PAPER_REGION.sample(10_000, seed=2)
    A, B = full.blend(x)
    At, Bt = d.state_matrices(x, P)
    # Rounding of a convex combination of entries up to ~1e2.
    assert np.abs(A - At).max() < 1e-11 and np.abs(B - Bt).max() < 1e-12


def test_full_model_is_exact_at_region_corners(full):
    x = t.PAPER_REGION.corners()
    A, _ = full.blend(x)
    assert np.abs(A - d.state_matrices(x, P)[0]).max() < 1e-11


@given(st.lists(st.floats(0, 1), min_size=4, max_size=4))
def test_memberships_are_a_partition_of_unity(full, u):
    box = t.PAPER_REGION.box
    x = box[:, 0] + np.array(u) * (box[:, 1] - box[:, 0])
    h = full.memberships(x)
    assert np.all(h >= 0) and np.isclose(h.sum(), 1.0, atol=1e-12)
    assert np.allclose(h @ full.vertex_premises, d.premise_variables(x, P), atol=1e-10)


def test_state_outside_region_raises(full):
    with pytest.raises(t.OutsideRegionError):
        full.memberships([0.0, 0.0, 16.0, 0.0])


def test_premise_outside_bounds_raises_even_without_region(bounds):
    m = t.sector_model(lambda x: d.premise_variables(x, P), bounds,
                       lambda z: d.state_matrices_from_premises(z, P))
    with pytest.raises(t.OutsideRegionError, match="z3"):
        m.memberships([0.0, 1.0, 40.0, 0.0])


def test_degenerate_bounds_make_a_constant_premise():
    m = t.sector_model(lambda x: np.asarray(x)[..., :1] * 0 + 2.0, [[2.0, 2.0]],
                       lambda z: (z[..., None] * np.ones((1, 1)), np.ones(z.shape[:-1] + (1, 1))))
    h = m.memberships(np.array([[0.3], [5.0]]))
    assert np.allclose(h, 0.5)
    assert np.allclose(m.blend(np.array([0.3]))[0], 2.0)


def test_non_affine_matrices_are_rejected():
    with pytest.raises(ValueError, match="affine"):
        t.sector_model(lambda x: x, [[0.0, 1.0]],
                       lambda z: (z[..., None] ** 2, np.ones(z.shape[:-1] + (1, 1))))


def test_pendulum_in_ten_lines():
    g_l = 9.81
    model = t.sector_model(
        premises=lambda x: np.sinc(np.asarray(x)[..., :1] / np.pi),
        bounds=[[t.sinc_range(-np.pi, np.pi)[0], 1.0]],
        matrices=lambda z: (np.einsum("...k,kij->...ij", np.concatenate([np.ones_like(z), z], -1),
                                      np.array([[[0, 1], [0, 0]], [[0, 0], [-g_l, 0]]])),
                            np.broadcast_to([[0.0], [1.0]], z.shape[:-1] + (2, 1))),
        region=t.Region.symmetric([np.pi, 5.0]))
    x = np.array([2.0, -1.0])
    A, _ = model.blend(x)
    assert np.isclose((A @ x)[1], -g_l * np.sin(2.0))


@pytest.fixture(scope="module")
def paper(bounds):
    return t.paper_reduced_model(P, t.PAPER_REGION, "paper", bounds)


@pytest.fixture(scope="module")
def rigorous(bounds):
    return t.paper_reduced_model(P, t.PAPER_REGION, "rigorous", bounds)


class TestReducedModel:
    def test_shapes_and_table2_order(self, paper):
        assert paper.A.shape == (8, 4, 4) and paper.B.shape == (8, 4, 2)
        assert paper.H.shape == (4, 2) and paper.W.shape == (2, 4)
        lo, hi = paper.bounds[:, 0], paper.bounds[:, 1]
        assert np.allclose(paper.vertex_premises[0], lo)       # A1: min, min, min
        assert np.allclose(paper.vertex_premises[1], [lo[0], lo[1], hi[2]])
        assert np.allclose(paper.vertex_premises[4], [hi[0], lo[1], lo[2]])
        assert np.allclose(paper.vertex_premises[7], hi)       # A8: max, max, max

    def test_b_is_exact_in_the_reduced_model(self, paper):
        x = t.PAPER_REGION.sample(2000, seed=3)
        _, B = paper.blend(x)
        assert np.abs(B - d.state_matrices(x, P)[1]).max() < 1e-12

    def test_rigorous_uncertainty_covers_true_delta_a(self, rigorous):
        x = np.concatenate([t.PAPER_REGION.sample(20_000, seed=4), t.PAPER_REGION.corners()])
        c = t.coverage(rigorous, x)
        assert np.all(c["covered"])

    def test_paper_uncertainty_misses_true_delta_a(self, paper):
        c = t.coverage(paper, t.PAPER_REGION.sample(2000, seed=5))
        # Counterexamples exist: ΔA(x) is not of the form H_a diag(f) W_a.
        assert not np.all(c["covered"])
        assert c["residual"].max() > 1.0


def test_single_state_memberships_equal_batch_memberships(paper, rng):
    x = t.PAPER_REGION.sample(50, seed=9)
    batch = paper.memberships(x)
    single = np.array([paper.memberships(xi) for xi in x])
    assert np.allclose(batch, single, rtol=1e-13, atol=1e-15)
    with pytest.raises(t.OutsideRegionError, match="z11"):
        paper.memberships_from_premises([0.5, 0.0, 5.0])


def test_vertex_controllability_agrees_with_python_control(paper):
    import control

    for props, (A, B) in zip(t.vertex_properties(paper), paper.vertices()):
        assert props["ctrb_rank"] == np.linalg.matrix_rank(control.ctrb(A, B))
