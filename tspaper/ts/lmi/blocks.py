"""The matrix blocks of PDC conditions, for cvxpy (synthesis) or numpy (re-check).

Holds the pair families Υ_ij (Lyapunov decrease, continuous or discrete
time, with or without norm-bounded uncertainty, pole regions) and the two
backends that evaluate them; how a family is relaxed into finitely many
LMIs is in :mod:`tspaper.ts.lmi.relaxations`.

Convention: every block returned here must be negative definite (strict
families) or negative semidefinite (bounds). With G_ij = A_i X − B_i M_j:

- continuous Lyapunov, Ξ_ij = [[He G_ij + 2αX + HΓHᵀ, XWᵀ], [WX, −Γ]];
- discrete Lyapunov, −[[ρ²X, G_ijᵀ, XWᵀ], [G_ij, X − HΓHᵀ, 0], [WX, 0, Γ]];
- disk of centre c, radius ρ (Chilali & Gahinet 1996), [[−ρX, G_ij − cX], [⋅ᵀ, −ρX]];
- conic sector of half-angle θ about the negative real axis,
  [[sin θ He G_ij, cos θ (G_ij − G_ijᵀ)], [cos θ (G_ijᵀ − G_ij), sin θ He G_ij]].
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "Vars",
    "NumpyOps",
    "CvxpyOps",
    "lyapunov_family",
    "disk_family",
    "cone_family",
]


@dataclass
class Vars:
    """The decision variables, as cvxpy expressions or numpy arrays.

    Attributes
    ----------
    X : (n, n)
    M : list of r (m, n)
    gamma : (q,) or None
        Multipliers of the uncertainty channels.
    decay : scalar
        2α in continuous time, ρ² = e^{−2α} in discrete time (a cvxpy
        parameter during synthesis).
    """

    X: Any
    M: list
    gamma: Any = None
    decay: Any = 0.0


class NumpyOps:
    """Evaluate blocks with numpy; slack variables are looked up by name."""

    def __init__(self, slack: dict | None = None):
        self.slack = {} if slack is None else slack

    @staticmethod
    def bmat(rows):
        """Assemble a block matrix from a list of rows of blocks."""
        return np.block([[np.asarray(b, float) for b in row] for row in rows])

    @staticmethod
    def diag(v):
        """Return the diagonal matrix with diagonal ``v``."""
        return np.diag(np.asarray(v, float))

    def sym(self, name: str, k: int):
        """Return the slack matrix ``name`` (k × k) from the given values."""
        return self.slack[name]

    full = sym


@dataclass
class CvxpyOps:
    """Build blocks as cvxpy expressions; slack variables are created on demand."""

    slack: dict = field(default_factory=dict)

    @staticmethod
    def bmat(rows):
        """Assemble a block matrix from a list of rows of blocks."""
        import cvxpy as cp

        return cp.bmat(rows)

    @staticmethod
    def diag(v):
        """Return the diagonal matrix with diagonal ``v``."""
        import cvxpy as cp

        return cp.diag(v)

    def sym(self, name: str, k: int):
        """Create the symmetric k × k slack variable ``name`` and record it."""
        import cvxpy as cp

        var = cp.Variable((k, k), symmetric=True, name=name)
        self.slack[name] = var
        return var

    def full(self, name: str, k: int):
        """Create the k × k slack variable ``name`` (not symmetric) and record it."""
        import cvxpy as cp

        var = cp.Variable((k, k), name=name)
        self.slack[name] = var
        return var


def _zeros(a: int, b: int):
    return np.zeros((a, b))


def lyapunov_family(A, B, v: Vars, ops, uncertainty=None, time: str = "continuous"):
    """Υ_ij of the decay-rate Lyapunov condition, as a function of (i, j)."""
    X = v.X
    n = X.shape[0]
    if uncertainty is not None and uncertainty.channels:
        H, W = uncertainty.H, uncertainty.W
        G = ops.diag(v.gamma)
        q = H.shape[1]
    else:
        H = None

    def G_(i, j):
        return A[i] @ X - B[i] @ v.M[j]

    if time == "continuous":

        def block(i, j):
            g = G_(i, j)
            upper = g + g.T + v.decay * X
            if H is None:
                return upper
            WX = W @ X
            return ops.bmat([[upper + H @ G @ H.T, WX.T], [WX, -G]])
    else:

        def block(i, j):
            g = G_(i, j)
            if H is None:
                return ops.bmat([[-(v.decay * X), -g.T], [-g, -X]])
            WX = W @ X
            return ops.bmat(
                [
                    [-(v.decay * X), -g.T, -WX.T],
                    [-g, -X + H @ G @ H.T, _zeros(n, q)],
                    [-WX, _zeros(q, n), -G],
                ]
            )

    return block


def disk_family(A, B, v: Vars, ops, centre: float, radius: float):
    """Pair blocks placing the poles of every blend in the disk |λ − c| < ρ."""
    X = v.X

    def block(i, j):
        g = A[i] @ X - B[i] @ v.M[j] - centre * X
        return ops.bmat([[-radius * X, g], [g.T, -radius * X]])

    return block


def cone_family(A, B, v: Vars, ops, angle: float):
    """Pair blocks placing the poles in the sector |arg(−λ)| < θ (damping ≥ cos θ)."""
    X = v.X
    s, c = np.sin(angle), np.cos(angle)

    def block(i, j):
        g = A[i] @ X - B[i] @ v.M[j]
        return ops.bmat(
            [[s * (g + g.T), c * (g - g.T)], [c * (g.T - g), s * (g + g.T)]]
        )

    return block
