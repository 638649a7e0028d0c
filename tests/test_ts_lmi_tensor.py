"""The relaxation for product memberships ("tensor"): its identity, its guard, its checks."""

import itertools

import numpy as np
import pytest

from tspaper.ts import lmi
from tspaper.ts.lmi.blocks import NumpyOps
from tspaper.ts.lmi.relaxations import get_relaxation, tensor, wtg


def _random_family(r, k, seed):
    rng = np.random.default_rng(seed)
    Y = rng.normal(size=(r, r, k, k))
    return Y, (lambda i, j: Y[i, j])


def _product_memberships(w):
    """h_i = Π_k w_k(bit p − 1 − k of i), the order of SectorModel."""
    h = np.ones(1)
    for wk in w:
        h = (h[:, None] * np.array([1 - wk, wk])[None, :]).ravel()
    return h


@pytest.mark.parametrize("p", [1, 2, 3, 4])
def test_tensor_blocks_rebuild_the_double_sum_for_product_memberships(p):
    r, k = 2**p, 3
    Y, fam = _random_family(r, k, p)
    blocks = tensor(fam, r, k, NumpyOps())
    assert len(blocks) == 3**p
    # Σ_ij h_i h_j Υ_ij = Σ_t ω_t c_t B_t, with B_t the block of type t, c_t its
    # normalisation 2^(c−1) (c mixed premises, c_0 = 1) and ω_t = Π_k grades.
    rng = np.random.default_rng(10 + p)
    for _ in range(5):
        w = rng.uniform(size=p)
        h = _product_memberships(w)
        lhs = np.einsum("i,j,ijab->ab", h, h, Y)
        rhs = np.zeros((k, k))
        for t in itertools.product((0, 1, 2), repeat=p):
            c = sum(v == 1 for v in t)
            omega = np.prod(
                [
                    (1 - wk) ** 2 if v == 0 else wk**2 if v == 2 else wk * (1 - wk)
                    for wk, v in zip(w, t)
                ]
            )
            base = sum(1 << (p - 1 - q) for q in range(p) if t[q] == 2)
            name = f"ii {base + 1}" if c == 0 else "pair type " + "".join(map(str, t))
            rhs += omega * (2 ** (c - 1) if c else 1) * blocks[name]
        assert np.abs(lhs - rhs).max() < 1e-12


def test_tensor_blocks_are_averages_of_wtg_blocks():
    # Each block is a mean of WTG blocks, so its largest eigenvalue is at most
    # the largest eigenvalue of the WTG blocks: WTG feasible implies tensor feasible.
    r, k = 16, 4
    for seed in range(3):
        Y, fam = _random_family(r, k, 20 + seed)
        sym = lambda i, j: (Y[i, j] + Y[i, j].T) / 2  # noqa: E731
        worst_wtg = max(
            np.linalg.eigvalsh(b).max() for b in wtg(sym, r, k, NumpyOps()).values()
        )
        worst = max(
            np.linalg.eigvalsh(b).max() for b in tensor(sym, r, k, NumpyOps()).values()
        )
        assert worst <= worst_wtg + 1e-12
    assert get_relaxation("tensor").products
    assert "tensor" not in lmi.RELAXATIONS and "tensor" in lmi.PRODUCT_RELAXATIONS


def test_tensor_relaxation_refuses_a_system_without_product_memberships():
    A = np.array([[0.0, 1.0], [2.0, 0.0]]), np.array([[0.0], [1.0]])
    with pytest.raises(ValueError, match="product memberships"):
        lmi.PDCProblem([A, A], relaxation="tensor")
    with pytest.raises(ValueError, match="2\\^p rules"):
        tensor(lambda i, j: np.eye(1), 3, 1, NumpyOps())


def _two_premise_model():
    from tspaper.ts.region import Region
    from tspaper.ts.sector import sector_model

    def matrices(z):
        z = np.asarray(z, float)
        A = np.zeros(z.shape[:-1] + (2, 2))
        A[..., 0, 1] = 1.0
        A[..., 1, 0] = 1.0 + z[..., 0]
        A[..., 1, 1] = z[..., 1]
        B = np.zeros(z.shape[:-1] + (2, 1))
        B[..., 1, 0] = 1.0 + 0.5 * z[..., 0]
        return A, B

    region = Region.symmetric([1.0, 1.0])
    return sector_model(lambda x: x, [[-1.0, 1.0], [-1.0, 1.0]], matrices, None, region)


def test_tensor_design_passes_the_product_simplex_check():
    model = _two_premise_model()
    d = lmi.design_pdc(model, 0.1, relaxation="tensor")
    assert d.report.certified and d.relaxation == "tensor"
    check = lmi.simplex_check(d)
    assert check.passed
    # The samples are product memberships (each row sums to one, 2^p entries).
    assert np.allclose(check.where.sum(), 1.0)
