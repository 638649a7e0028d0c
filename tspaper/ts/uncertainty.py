"""Norm-bounded uncertainty ΔA = H Δ W and the tests of whether it covers a model.

Holds :class:`NormBounded`, the rigorous construction from frozen premises
(:func:`frozen_premise_uncertainty`) and :func:`coverage`; which premises
are frozen is decided in :mod:`tspaper.ts.reduction`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "NormBounded",
    "Coverage",
    "frozen_premise_uncertainty",
    "coverage",
    "uncertainty_residual",
]


@dataclass(frozen=True)
class NormBounded:
    """Norm-bounded uncertainty ΔA = H Δ W with ‖Δ‖ <= 1.

    With a diagonal Δ = diag(δ), |δ_k| <= 1, each column ``H[:, k]`` and row
    ``W[k]`` form one scalar channel.

    Attributes
    ----------
    H : ndarray, shape (n, q)
    W : ndarray, shape (q, n)
    labels : tuple of str
        One name per channel.

    Examples
    --------
    >>> import numpy as np
    >>> u = NormBounded(np.eye(2)[:, :1], np.array([[0.0, 2.0]]))
    >>> u.matrix([0.5]).tolist()
    [[0.0, 1.0], [0.0, 0.0]]
    """

    H: NDArray
    W: NDArray
    labels: tuple = ()

    def __post_init__(self) -> None:
        H, W = np.asarray(self.H, float), np.asarray(self.W, float)
        if (
            H.ndim != 2
            or W.ndim != 2
            or H.shape[1] != W.shape[0]
            or H.shape[0] != W.shape[1]
        ):
            raise ValueError(
                f"H (n, q) and W (q, n) do not match: {H.shape}, {W.shape}"
            )
        if not (np.all(np.isfinite(H)) and np.all(np.isfinite(W))):
            raise ValueError("H and W must be finite")
        object.__setattr__(self, "H", H)
        object.__setattr__(self, "W", W)
        object.__setattr__(self, "labels", tuple(self.labels))

    @property
    def channels(self) -> int:
        """Number q of scalar channels."""
        return self.H.shape[1]

    def matrix(self, delta: ArrayLike) -> NDArray:
        """H diag(δ) W for the channel values ``delta``, shape (..., n, n)."""
        delta = np.asarray(delta, dtype=float)
        return np.einsum("ik,...k,kj->...ij", self.H, delta, self.W)

    def fit(self, dA: ArrayLike) -> tuple[NDArray, NDArray]:
        """Best δ for a given ΔA, and the residual, by least squares.

        Returns
        -------
        delta : ndarray, shape (..., q)
        residual : ndarray, shape (...,)
            Frobenius norm of ΔA − H diag(δ) W.
        """
        dA = np.asarray(dA, dtype=float)
        basis = np.einsum("ik,kj->kij", self.H, self.W).reshape(self.channels, -1).T
        flat = dA.reshape(dA.shape[:-2] + (-1,))
        delta, *_ = np.linalg.lstsq(
            basis, flat.reshape(-1, flat.shape[-1]).T, rcond=None
        )
        delta = delta.T.reshape(flat.shape[:-1] + (self.channels,))
        residual = np.linalg.norm(flat - delta @ basis.T, axis=-1)
        return delta, residual


def frozen_premise_uncertainty(
    dA: ArrayLike, radii: ArrayLike, names: Sequence[str]
) -> NormBounded:
    """Return the exact bound for premises frozen at their midpoints.

    If A(z) is affine in the frozen premises z_k ∈ [z_k,m − z_k,r, z_k,m + z_k,r],
    then A(z) − A(z_m) = Σ_k δ_k z_k,r ∂A/∂z_k with |δ_k| <= 1. Each term is
    split by its singular value decomposition into rank-one channels
    (u_i)(σ_i v_iᵀ), all sharing δ_k; treating them as independent channels
    can only enlarge the set, so the bound covers the model.

    Parameters
    ----------
    dA : array_like, shape (k, n, n)
        ∂A/∂z_k of each frozen premise.
    radii : array_like, shape (k,)
    names : sequence of str
        Premise names, used as channel labels.

    Returns
    -------
    NormBounded
    """
    dA = np.asarray(dA, float)
    radii = np.asarray(radii, float)
    if len(dA) != len(radii) or len(radii) != len(names):
        raise ValueError("dA, radii and names must have the same length")
    n = dA.shape[-1]
    cols, rows, labels = [], [], []
    for E, name in zip(dA * radii[:, None, None], names):
        if not np.any(E):
            continue
        U, sv, Vt = np.linalg.svd(E)
        for i in np.nonzero(sv > 1e-14 * sv[0])[0]:
            cols.append(U[:, i])
            rows.append(sv[i] * Vt[i])
            labels.append(name)
    if not cols:
        return NormBounded(np.zeros((n, 0)), np.zeros((0, n)), ())
    return NormBounded(np.array(cols).T, np.array(rows), tuple(labels))


@dataclass(frozen=True)
class Coverage:
    """Result of :func:`coverage`, per sampled state.

    Attributes
    ----------
    test : str
        "matrix" (ΔA(x) = H Δ W) or "state" (ΔA(x) x = H Δ(x) W x).
    block : str
        "diagonal" (Δ = diag(δ), |δ_k| <= 1) or "full" (‖Δ‖₂ <= 1).
    size : ndarray (N,)
        Smallest ‖Δ‖ (max |δ_k| or the spectral norm) that fits.
    residual : ndarray (N,)
        Part of ΔA(x) (or ΔA(x) x) that no Δ can represent.
    covered : ndarray of bool (N,)
    """

    test: str
    block: str
    size: NDArray
    residual: NDArray
    covered: NDArray

    @property
    def fraction(self) -> float:
        """Fraction of the sampled states that are covered."""
        return float(np.mean(self.covered))

    def counterexample(self) -> int | None:
        """Index of the worst uncovered state, or None if all are covered."""
        if np.all(self.covered):
            return None
        bad = np.where(self.covered, -np.inf, self.size + self.residual)
        return int(np.argmax(bad))


def uncertainty_residual(model: Any, x: ArrayLike) -> NDArray:
    """Return the true ΔA(x) = A(x) − Σ h_i(x) A_i of a reduced model, shape (..., n, n)."""
    A_true, _ = model.exact(x)
    A_blend, _ = model.blend(x)
    return A_true - A_blend


def coverage(
    model: Any,
    x: ArrayLike,
    *,
    test: str = "matrix",
    block: str = "diagonal",
    tol: float = 1e-9,
) -> Coverage:
    """Test whether the model's uncertainty description covers ΔA(x) at the states ``x``.

    Parameters
    ----------
    model : ReducedModel
        Needs ``exact`` (the true A(x), B(x)) and ``uncertainty``.
    x : array_like, shape (N, n)
    test : {"matrix", "state"}
        "matrix": ΔA(x) = H Δ W for some admissible Δ, the form that robust
        LMIs assume for every state. "state": ΔA(x) x = H Δ(x) W x, the
        weaker condition that the Lyapunov derivative actually needs.
    block : {"diagonal", "full"}
        The structure of Δ: the one the multipliers assume (diagonal, one
        γ_k per channel) or an unstructured block (a single γ).
    tol : float
        Relative tolerance on residuals and on ‖Δ‖ <= 1.

    Returns
    -------
    Coverage
    """
    if model.uncertainty is None:
        raise ValueError("the model has no uncertainty description")
    if test not in ("matrix", "state") or block not in ("diagonal", "full"):
        raise ValueError("test must be 'matrix' or 'state', block 'diagonal' or 'full'")
    x = np.atleast_2d(np.asarray(x, float))
    dA = uncertainty_residual(model, x)
    unc = model.uncertainty
    H, W = unc.H, unc.W
    if test == "matrix":
        if block == "diagonal":
            delta, residual = unc.fit(dA)
            size = np.abs(delta).max(-1) if unc.channels else np.zeros(len(x))
            basis = np.einsum("ik,kj->kij", H, W).reshape(unc.channels, -1).T
            if unc.channels and np.linalg.matrix_rank(basis) < unc.channels:
                # Channels share matrix entries: least squares is not the min-max δ.
                flat = dA.reshape(len(x), -1)
                size, _ = _minmax_fit(
                    np.broadcast_to(basis, (len(x),) + basis.shape), flat
                )
                size = np.where(np.isfinite(size), size, np.abs(delta).max(-1))
        else:
            # ΔA = H D W: D = H⁺ ΔA W⁺ is the only candidate if H, W have full rank.
            Hp, Wp = np.linalg.pinv(H), np.linalg.pinv(W)
            D = Hp @ dA @ Wp
            residual = np.linalg.norm(dA - H @ D @ W, axis=(-2, -1))
            size = np.linalg.norm(D, 2, axis=(-2, -1))
        scale = 1.0 + np.linalg.norm(dA, axis=(-2, -1))
    else:
        y = np.einsum("...ij,...j->...i", dA, x)
        v = x @ W.T
        scale = 1.0 + np.linalg.norm(y, axis=-1)
        if block == "full":
            # H w = y with ‖w‖ <= ‖v‖ (then Δ = w vᵀ/‖v‖² fits); w minimal by H⁺.
            w = y @ np.linalg.pinv(H).T
            residual = np.linalg.norm(y - w @ H.T, axis=-1)
            vn = np.linalg.norm(v, axis=-1)
            wn = np.linalg.norm(w, axis=-1)
            size = np.where(
                vn > 0, wn / np.where(vn > 0, vn, 1.0), np.where(wn > 0, np.inf, 0.0)
            )
        else:
            size, residual = _minmax_fit(H[None, :, :] * v[:, None, :], y)
    covered = (residual <= tol * scale) & (size <= 1 + tol)
    return Coverage(test, block, size, residual, covered)


def _minmax_fit(G: NDArray, y: NDArray) -> tuple[NDArray, NDArray]:
    """Min max|δ| with G_k δ = y_k for each k, by linear programming.

    Returns the optimal max|δ| (inf where no δ solves the equations) and the
    least-squares residual there.
    """
    from scipy.optimize import linprog

    N, rows, q = G.shape
    size = np.empty(N)
    residual = np.zeros(N)
    c = np.r_[np.zeros(q), 1.0]
    A_ub = np.block([[np.eye(q), -np.ones((q, 1))], [-np.eye(q), -np.ones((q, 1))]])
    for k in range(N):
        res = linprog(
            c,
            A_ub=A_ub,
            b_ub=np.zeros(2 * q),
            A_eq=np.c_[G[k], np.zeros(rows)],
            b_eq=y[k],
            bounds=[(None, None)] * q + [(0, None)],
            method="highs",
        )
        if res.status == 0:
            size[k] = res.x[-1]
        else:  # y not in the range of G: report the least-squares residual
            d, *_ = np.linalg.lstsq(G[k], y[k], rcond=None)
            size[k] = np.inf
            residual[k] = np.linalg.norm(G[k] @ d - y[k])
    return size, residual
