"""Performance constraints for PDC: the L2 gain (H∞) and the guaranteed cost.

Holds :class:`L2Gain` (the bounded real lemma per rule pair) and
:class:`GuaranteedCost` (the quadratic cost with weights Q and R). Both are
:class:`~tspaper.ts.lmi.constraints.Constraint` subclasses, so they compose
with the decay rate, the pole regions and the bounds of
:mod:`.constraints`, in synthesis (free gains) and in analysis (given gains,
:mod:`.analysis`). The objectives ``"l2_gain"`` and ``"cost"`` of
:class:`~tspaper.ts.lmi.synthesis.PDCProblem` minimise their bounds.

The plant is x' = A(h) x + B(h) u + Bw(h) w (or x⁺ in discrete time) with
the output z = C(h) x + D(h) u + Dw w, A(h) = Σ h_i A_i and likewise, and
the PDC law u = −Σ h_j F_j x. With G_ij = A_i X − B_i M_j and
H_ij = C_i X − D_i M_j, each condition is a double sum Σ h_i h_j Υ_ij ≺ 0
(a term that depends on i alone is Σ_j h_j times itself), relaxed by the
problem's relaxation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .constraints import Constraint

__all__ = ["L2Gain", "GuaranteedCost"]


def _per_rule(M: ArrayLike, r: int, rows: int | None, cols: int | None, name: str):
    """Return ``M`` as a list of r real matrices (one given matrix is shared)."""
    a = np.asarray(M)
    if np.iscomplexobj(a):
        raise ValueError(f"{name} must be real")
    a = np.asarray(a, float)
    if a.ndim == 1 and rows is not None and cols == 1:
        a = a[:, None]
    if a.ndim == 1 and cols is not None and rows == 1:
        a = a[None, :]
    if a.ndim == 2:
        a = np.broadcast_to(a, (r,) + a.shape)
    if a.ndim != 3 or a.shape[0] != r:
        raise ValueError(
            f"{name} must be one matrix or one per rule ({r}), got shape {a.shape}"
        )
    if rows is not None and a.shape[1] != rows:
        raise ValueError(f"{name} must have {rows} rows, got {a.shape[1]}")
    if cols is not None and a.shape[2] != cols:
        raise ValueError(f"{name} must have {cols} columns, got {a.shape[2]}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} has a non-finite entry (NaN or inf)")
    return list(a)


def _positive_bound(value, name: str):
    if value is None:
        return None
    v = np.asarray(value)
    if np.iscomplexobj(v) or v.ndim != 0 or not np.isfinite(v) or float(v) <= 0:
        raise ValueError(
            f"{name} must be a positive finite number or None, got {value!r}"
        )
    return float(v)


@dataclass(frozen=True)
class L2Gain(Constraint):
    """‖z‖₂ < γ ‖w‖₂ from x(0) = 0: the bounded real lemma per rule pair.

    Continuous time (V = xᵀ X⁻¹ x, V' + zᵀz/γ − γ wᵀw < 0):

        [[G_ij + G_ijᵀ, Bw_i, H_ijᵀ], [Bw_iᵀ, −γI, Dwᵀ], [H_ij, Dw, −γI]] ≺ 0.

    Discrete time (V(x⁺) − V(x) + zᵀz/γ − γ wᵀw < 0):

        [[−X, G_ij, Bw_i, 0], [G_ijᵀ, −X, 0, H_ijᵀ], [Bw_iᵀ, 0, −γI, Dwᵀ],
         [0, H_ij, Dw, −γI]] ≺ 0.

    For one rule these are the bounded real lemma (Boyd et al. 1994, §7.5;
    Gahinet & Apkarian 1994), which is exact: the least γ is the H∞ norm.
    For PDC they are the conditions of Tanaka & Wang (2001), ch. 8, relaxed
    as the decay-rate blocks. The same bound holds with x(0) ≠ 0 up to the
    term x(0)ᵀ X⁻¹ x(0) γ.

    Parameters
    ----------
    Bw : array_like (n, q) or (r, n, q)
        Disturbance input matrix, shared or one per rule.
    C : array_like (p, n) or (r, p, n)
        Output matrix.
    D : array_like (p, m) or (r, p, m), optional
        Feedthrough of the input u to z (zero by default).
    Dw : array_like (p, q), optional
        Feedthrough of w to z (zero by default).
    gamma : float or None
        The bound; None makes γ a decision variable (``slack["l2_gain"]``)
        for the objective ``"l2_gain"``.

    Raises
    ------
    ValueError
        A non-positive γ, complex or non-finite matrices, mismatched shapes.
    """

    Bw: Any
    C: Any
    D: Any = None
    Dw: Any = None
    gamma: float | None = None
    homogeneous = False
    strict = True

    def __post_init__(self):
        object.__setattr__(self, "gamma", _positive_bound(self.gamma, "gamma"))

    def _matrices(self, ctx):
        r, n, m = len(ctx.A), ctx.n, ctx.m
        Bw = _per_rule(self.Bw, r, n, None, "Bw")
        q = Bw[0].shape[1]
        C = _per_rule(self.C, r, None, n, "C")
        p = C[0].shape[0]
        D = (
            [np.zeros((p, m))] * r
            if self.D is None
            else _per_rule(self.D, r, p, m, "D")
        )
        Dw = (
            np.zeros((p, q))
            if self.Dw is None
            else _per_rule(self.Dw, 1, p, q, "Dw")[0]
        )
        return Bw, C, D, Dw, p, q

    def blocks(self, ctx):
        """Return the relaxed bounded-real blocks, named "l2 …"."""
        Bw, C, D, Dw, p, q = self._matrices(ctx)
        X, M, ops = ctx.vars.X, ctx.vars.M, ctx.ops
        n = ctx.n
        g = ctx.variable("l2_gain") if self.gamma is None else self.gamma
        Iq, Ip = g * np.eye(q), g * np.eye(p)
        Z = np.zeros

        def family(i, j):
            G = ctx.A[i] @ X - ctx.B[i] @ M[j]
            H = C[i] @ X - D[i] @ M[j]
            if ctx.time == "continuous":
                return ops.bmat(
                    [[G + G.T, Bw[i], H.T], [Bw[i].T, -Iq, Dw.T], [H, Dw, -Ip]]
                )
            return ops.bmat(
                [
                    [-X, G, Bw[i], Z((n, p))],
                    [G.T, -X, Z((n, q)), H.T],
                    [Bw[i].T, Z((q, n)), -Iq, Dw.T],
                    [Z((p, n)), H, Dw, -Ip],
                ]
            )

        return ctx.relax(family, "l2")


@dataclass(frozen=True)
class GuaranteedCost(Constraint):
    """J = ∫ (xᵀQx + uᵀRu) dt (a sum in discrete time) <= x0ᵀ X⁻¹ x0.

    With Q = LᵀL and z = [L x; R^{1/2} u], the condition V' + zᵀz < 0 (or
    V(x⁺) − V(x) + zᵀz < 0) integrated along the closed loop gives
    J < V(x0). Per rule pair, continuous time:

        [[G_ij + G_ijᵀ, (L X)ᵀ, (R½ M_j)ᵀ], [L X, −I, 0], [R½ M_j, 0, −I]] ≺ 0,

    discrete time: [[−X, G_ij, 0, 0], [G_ijᵀ, −X, (L X)ᵀ, (R½ M_j)ᵀ],
    [0, L X, −I, 0], [0, R½ M_j, 0, −I]] ≺ 0 (Tanaka & Wang 2001, ch. 8;
    for one rule, the LMI form of LQR, whose least bound is x0ᵀ P x0 with P
    the Riccati solution).

    Parameters
    ----------
    Q : array_like (n, n)
        Positive semidefinite state weight.
    R : array_like (m, m)
        Positive definite input weight.
    x0 : array_like (n,), optional
        An initial state: adds the bound block [[t, x0ᵀ], [x0, X]] ⪰ 0,
        so that t >= x0ᵀ X⁻¹ x0 (``slack["cost"]``), for the objective
        ``"cost"``.

    Raises
    ------
    ValueError
        Q not symmetric positive semidefinite, R not positive definite,
        complex or mismatched shapes.
    """

    Q: Any
    R: Any
    x0: Any = None
    homogeneous = False
    strict = True

    def _weights(self, n, m):
        Q, R = np.asarray(self.Q), np.asarray(self.R)
        if np.iscomplexobj(Q) or np.iscomplexobj(R):
            raise ValueError("Q and R must be real")
        Q, R = np.atleast_2d(np.asarray(Q, float)), np.atleast_2d(np.asarray(R, float))
        if Q.shape != (n, n) or R.shape != (m, m):
            raise ValueError(
                f"Q must be ({n}, {n}) and R ({m}, {m}), got {Q.shape} and {R.shape}"
            )
        if not (np.allclose(Q, Q.T) and np.allclose(R, R.T)):
            raise ValueError("Q and R must be symmetric")
        wq, vq = np.linalg.eigh(Q)
        wr, vr = np.linalg.eigh(R)
        if wq.min() < -1e-12 * max(1.0, abs(wq).max()) or wr.min() <= 0:
            raise ValueError("Q must be positive semidefinite and R positive definite")
        L = (vq * np.sqrt(np.clip(wq, 0, None))).T  # Q = LᵀL
        Rh = (vr * np.sqrt(wr)) @ vr.T
        return L, Rh

    def blocks(self, ctx):
        """Return the relaxed cost blocks ("cost …") and, with x0, its bound block."""
        n, m = ctx.n, ctx.m
        L, Rh = self._weights(n, m)
        X, M, ops = ctx.vars.X, ctx.vars.M, ctx.ops
        Z = np.zeros

        def family(i, j):
            G = ctx.A[i] @ X - ctx.B[i] @ M[j]
            LX, RM = L @ X, Rh @ M[j]
            if ctx.time == "continuous":
                return ops.bmat(
                    [
                        [G + G.T, LX.T, RM.T],
                        [LX, -np.eye(n), Z((n, m))],
                        [RM, Z((m, n)), -np.eye(m)],
                    ]
                )
            return ops.bmat(
                [
                    [-X, G, Z((n, n)), Z((n, m))],
                    [G.T, -X, LX.T, RM.T],
                    [Z((n, n)), LX, -np.eye(n), Z((n, m))],
                    [Z((m, n)), RM, Z((m, n)), -np.eye(m)],
                ]
            )

        return ctx.relax(family, "cost")

    def bound_blocks(self, ctx):
        """Return −[[t, x0ᵀ], [x0, X]] ("cost bound"), t the variable "cost"."""
        if self.x0 is None:
            return {}
        x0 = np.asarray(self.x0, float).reshape(-1)
        if x0.shape != (ctx.n,) or not np.all(np.isfinite(x0)):
            raise ValueError(f"x0 must be {ctx.n} finite numbers")
        t = ctx.variable("cost")
        return {
            "cost bound": -ctx.ops.bmat(
                [[t * np.ones((1, 1)), x0[None, :]], [x0[:, None], ctx.vars.X]]
            )
        }
