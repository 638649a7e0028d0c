"""PDC synthesis for T-S descriptor systems (Taniguchi, Tanaka & Wang 2000).

Holds :class:`DescriptorModel` (Σ_k v_k E_k ẋ = Σ_i h_i (A_i x + B_i u) + ΔA x)
and :func:`design_descriptor_pdc`. The blocks reuse the relaxations of
:mod:`.relaxations` (one double sum over the A-rules for each E-rule) and
the sparse backend of :mod:`.affine`.

Derivation. With x* = (x, ẋ), E* = diag(I, 0) and the law
u = −Σ_j Σ_k h_j v_k F_jk x, the closed loop is E* ẋ* = Ā x*,
Ā = Σ_{i,j,k} h_i h_j v_k [[0, I], [A_i − B_i F_jk, −E_k]] (+ ΔA in the lower
left). Take V = x*ᵀ E*ᵀ P x* = xᵀ P1 x with P = [[P1, 0], [P3, P4]]; with
X = P⁻¹ = [[X1, 0], [X3, X4]] and M_jk = F_jk X1, V̇ + 2αV < 0 follows from

    Υ_ijk = He([[X3, X4], [A_i X1 − B_i M_jk − E_k X3, −E_k X4]]) + diag(2α X1, 0) ≺ 0

summed with h_i h_j v_k. For ΔA = H Δ W, the S-procedure adds
diag(0, H Γ Hᵀ) and the border [X1 Wᵀ; 0] with −Γ, as in the standard form.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..region import Region
from ..uncertainty import NormBounded
from .affine import AffineOps
from .blocks import NumpyOps
from .relaxations import relax_family

__all__ = [
    "DescriptorModel",
    "DescriptorDesign",
    "design_descriptor_pdc",
    "descriptor_frozen_check",
    "descriptor_vertex_loops",
]


@dataclass(frozen=True)
class DescriptorModel:
    """Σ_k v_k(x) E_k ẋ = Σ_i h_i(x) (A_i x + B_i u) + H Δ W x.

    Attributes
    ----------
    E : ndarray (s, n, n)
        Vertices of the left-hand matrix (invertible on the region).
    A : ndarray (r, n, n)
    B : ndarray (r, n, m)
    h, v : callable
        x (N, n) -> memberships (N, r) and (N, s).
    region : Region or None
    uncertainty : NormBounded or None
    """

    E: NDArray
    A: NDArray
    B: NDArray
    h: Callable[[NDArray], NDArray]
    v: Callable[[NDArray], NDArray]
    region: Region | None = None
    uncertainty: NormBounded | None = None


@dataclass(frozen=True)
class DescriptorDesign:
    """A descriptor PDC law u = −Σ_j Σ_k h_j v_k F_jk x and its certificate.

    Attributes
    ----------
    X1 : ndarray (n, n)
        V = xᵀ X1⁻¹ x.
    F : ndarray (r, s, m, n)
    alpha : float
    block_max_eig : dict
        Largest eigenvalue of every block, re-checked in numpy.
    certified : bool
    solve_time : float
    model : DescriptorModel
    scale : float or None
        The least torque scale, with ``least_scale_from``.
    """

    X1: NDArray
    F: NDArray
    alpha: float
    block_max_eig: dict
    certified: bool
    solve_time: float
    model: DescriptorModel
    scale: float | None = None

    @property
    def lyapunov(self) -> NDArray:
        """The Lyapunov matrix P = X1⁻¹ (V = xᵀ P x)."""
        return np.linalg.inv(self.X1)

    @property
    def gain_norm(self) -> float:
        """Largest spectral norm ‖F_jk‖₂ over the gains."""
        return float(
            max(np.linalg.norm(F, 2) for F in self.F.reshape(-1, *self.F.shape[2:]))
        )

    def gain(self, x: ArrayLike) -> NDArray:
        """Σ_j Σ_k h_j v_k F_jk at x, shape (..., m, n)."""
        x = np.asarray(x, float)
        h, v = self.model.h(x), self.model.v(x)
        return np.einsum("...j,...k,jkab->...ab", h, v, self.F)


def _blocks(
    model,
    V,
    ops,
    alpha,
    relaxation,
    input_bound,
    inside,
    contains=None,
    mu2=None,
    disk=None,
):
    """Every block that must be ≺ 0 (strict) or ⪯ 0 (bounds).

    With ``mu2`` (a variable), the input bound is |u_a| <= sqrt(mu2)·input_bound[a].
    With ``disk`` = (c, ρ), the pole-disk blocks of :func:`disk_blocks`.
    """
    A, B, E = model.A, model.B, model.E
    r, n, m = B.shape
    X1, X3, X4, M, gamma = V
    unc = model.uncertainty
    strict, bounds = {}, {}
    for k in range(len(E)):

        def Y(i, j, k=k):
            g = A[i] @ X1 - B[i] @ M[j][k] - E[k] @ X3
            top = X3 + X3.T + 2 * alpha * X1
            off = X4.T + g
            low = -(E[k] @ X4) - (E[k] @ X4).T
            if unc is None:
                return ops.bmat([[top, off.T], [off, low]])
            H, W = unc.H, unc.W
            G = ops.diag(gamma)
            q = H.shape[1]
            WX = W @ X1
            return ops.bmat(
                [
                    [top, off.T, WX.T],
                    [off, low + H @ G @ H.T, np.zeros((n, q))],
                    [WX, np.zeros((q, n)), -G],
                ]
            )

        strict.update(relax_family(Y, r, relaxation, ops, f"E{k + 1}"))
        if input_bound is not None:
            mu = np.asarray(input_bound, float)
            for j in range(r):
                for a in range(m):
                    row = M[j][k][a : a + 1, :]
                    corner = (
                        mu[a] ** 2 * np.ones((1, 1))
                        if mu2 is None
                        else (mu[a] ** 2) * mu2 * np.ones((1, 1))
                    )
                    bounds[f"input {a + 1} rule {j + 1},{k + 1}"] = -ops.bmat(
                        [[X1, row.T], [row, corner]]
                    )
    if disk is not None:
        c, rho = disk
        for k in range(len(E)):
            for q in range(k, len(E)):

                def D(i, j, k=k, q=q):
                    # Z_kq + Z_qk of Σ_k Σ_q v_k v_q Z_kq, divided by ρ, with
                    # Z_kq = [[−ρ E_k X1 E_qᵀ, G_ijk − c E_k X1], [·, −ρ X1]].
                    w = 0.5 if k == q else 1.0
                    EXE = E[k] @ X1 @ E[q].T
                    top = -w * (EXE + EXE.T)
                    off = (
                        A[i] @ X1
                        - B[i] @ M[j][k]
                        - c * (E[k] @ X1)
                        + A[i] @ X1
                        - B[i] @ M[j][q]
                        - c * (E[q] @ X1)
                    ) * (w / rho)
                    return ops.bmat([[top, off], [off.T, (-2.0 * w) * X1]])

                strict.update(
                    relax_family(D, r, relaxation, ops, f"disk E{k + 1}E{q + 1}")
                )
    if inside is not None:
        for a, lim in enumerate(inside):
            bounds[f"inside x{a + 1}"] = X1[a : a + 1, a : a + 1] - lim**2 * np.ones(
                (1, 1)
            )
    if contains is not None:
        for c, p in enumerate(np.atleast_2d(np.asarray(contains, float))):
            bounds[f"contains {c + 1}"] = -ops.bmat(
                [[np.ones((1, 1)), p[None, :]], [p[:, None], X1]]
            )
    return strict, bounds


def design_descriptor_pdc(
    model: DescriptorModel,
    alpha: float = 0.0,
    *,
    relaxation: str = "wtg",
    input_bound: Sequence[float] | None = None,
    inside: Sequence[float] | None = None,
    shape: Sequence[float] | None = None,
    margin: float = 1e-5,
    least_scale_from: ArrayLike | None = None,
    disk: tuple[float, float] | None = None,
    solver: str = "CLARABEL",
) -> DescriptorDesign:
    """Solve the descriptor PDC LMIs (module docstring) and re-check them in numpy.

    Parameters
    ----------
    model : DescriptorModel
    alpha : float
        Decay rate (1/s).
    relaxation : str
        Applied to the double sum over the A-rules, for each E-rule.
    input_bound : sequence of float, optional
        |u_a| <= input_bound[a] on {xᵀX1⁻¹x <= 1}.
    inside : sequence of float, optional
        The ellipsoid inside |x_a| <= inside[a]; with ``shape`` (default:
        ``inside``), maximise s with X1 ⪰ s·diag(shape²).
    margin : float
        Strict blocks ⪯ −margin·I.
    least_scale_from : array_like (k, n), optional
        Instead of the largest ellipsoid, the least scale s of
        ``input_bound`` (|u_a| <= s·input_bound[a]) on an ellipsoid that
        contains these states; the design's ``scale`` is s.
    disk : (float, float), optional
        (c, ρ): the poles of every frozen nominal closed loop
        E(v)⁻¹ (A(h) − B(h) F(h, v)) in the disk |λ − c| < ρ. The block
        [[−ρ E X1 Eᵀ, (G − cE) X1], [·, −ρ X1]] ≺ 0, G = A − B F (Chilali &
        Gahinet 1996, after the congruence diag(E⁻¹, I)), is quadratic in
        the E-memberships v and linear in X1: one block per pair k <= q of
        E-rules (v_k v_q >= 0), each relaxed over the A-rules as the decay
        blocks. The uncertainty is not included.

    Raises
    ------
    RuntimeError
        If the solver does not return a point that passes the re-check
        (:class:`~tspaper.ts.lmi.problem.InfeasibleLMI` on a certificate of
        infeasibility).
    """
    import cvxpy as cp

    from .problem import InfeasibleLMI, LMINumericalError

    E, A, B = (np.asarray(a, float) for a in (model.E, model.A, model.B))
    r, n, m = B.shape
    s = len(E)
    ops = AffineOps()
    X1 = ops.variable("X1", (n, n), symmetric=True)
    X3 = ops.variable("X3", (n, n))
    X4 = ops.variable("X4", (n, n))
    M = [
        [ops.variable(f"M{j + 1},{k + 1}", (m, n)) for k in range(s)] for j in range(r)
    ]
    gamma = None
    if model.uncertainty is not None:
        gamma = ops.variable("gamma", (model.uncertainty.channels, 1), nonneg=True)
    mu2 = None
    if least_scale_from is not None:
        if input_bound is None:
            raise ValueError("least_scale_from needs input_bound (the limits to scale)")
        mu2 = ops.variable("mu2", (1, 1), nonneg=True)
    strict, bounds = _blocks(
        model,
        (X1, X3, X4, M, gamma),
        ops,
        alpha,
        relaxation,
        input_bound,
        inside,
        least_scale_from,
        mu2,
        disk,
    )
    cons = [
        ops.expr((b + b.T) / 2) << -margin * np.eye(b.shape[0]) for b in strict.values()
    ]
    cons += [ops.expr((b + b.T) / 2) << 0 for b in bounds.values()]
    X1e = ops.expr(X1)
    cons.append(X1e >> margin * np.eye(n))
    cons += ops.nonneg_constraints()
    if mu2 is not None:
        goal = cp.Minimize(cp.sum(ops.expr(mu2)))
    elif inside is not None:
        shp = np.asarray(inside if shape is None else shape, float)
        scale = cp.Variable(nonneg=True)
        cons.append(X1e - scale * np.diag(shp**2) >> 0)
        goal = cp.Maximize(scale)
    else:
        cons.append(X1e >> np.eye(n))
        goal = cp.Minimize(cp.trace(X1e))
    prob = cp.Problem(goal, cons)
    t0 = _time.perf_counter()
    try:
        prob.solve(solver=solver)
        status = prob.status
    except cp.error.SolverError as err:
        raise LMINumericalError(
            f"solver_error: {err}", "the descriptor solve failed"
        ) from None
    elapsed = _time.perf_counter() - t0
    if status == "infeasible":
        raise InfeasibleLMI(
            status, [], float("nan"), "not diagnosed for descriptor problems"
        )
    if status not in ("optimal", "optimal_inaccurate"):
        raise LMINumericalError(status, "the descriptor solve did not converge")
    val = {k: np.asarray(v.value, float) for k, v in ops.variables.items()}
    Xv = (val["X1"] + val["X1"].T) / 2
    Mv = [[val[f"M{j + 1},{k + 1}"] for k in range(s)] for j in range(r)]
    g = None if gamma is None else np.ravel(val["gamma"])
    mu2v = None if mu2 is None else float(np.ravel(val["mu2"])[0])
    nstrict, nbounds = _blocks(
        model,
        (Xv, val["X3"], val["X4"], Mv, g),
        NumpyOps({k: np.asarray(v.value, float) for k, v in ops.slack.items()}),
        alpha,
        relaxation,
        input_bound,
        inside,
        least_scale_from,
        mu2v,
        disk,
    )
    lam = {
        k: float(np.linalg.eigvalsh((b + b.T) / 2).max()) for k, b in nstrict.items()
    }
    lam_b = {
        k: float(np.linalg.eigvalsh((b + b.T) / 2).max()) for k, b in nbounds.items()
    }
    ok = (
        max(lam.values()) < -1e-2 * margin
        and np.linalg.eigvalsh(Xv).min() > 0
        and all(v <= 1e-7 * (1 + np.abs(nbounds[k]).max()) for k, v in lam_b.items())
    )
    F = np.array(
        [[np.linalg.solve(Xv, Mv[j][k].T).T for k in range(s)] for j in range(r)]
    )
    scale = None if mu2v is None else float(np.sqrt(max(mu2v, 0.0)))
    design = DescriptorDesign(
        Xv, F, float(alpha), {**lam, **lam_b}, bool(ok), elapsed, model, scale
    )
    if not ok:
        raise LMINumericalError(status, "the solver's point fails the numpy re-check")
    return design


def descriptor_frozen_check(
    design: DescriptorDesign, exact: Callable, states: ArrayLike
):
    """A_cl(x)ᵀP + P A_cl(x) + 2αP at each state, A_cl = A(x) − B(x) K(x), P = X1⁻¹.

    ``exact`` gives the standard form x' = A(x) x + B(x) u of the true system
    (E⁻¹A and E⁻¹B); K(x) is the blended descriptor gain. Shares no code
    with the LMI blocks.

    Returns
    -------
    tspaper.ts.lmi.verify.WorstCase
    """
    from .verify import WorstCase, _lyapunov_value

    x = np.atleast_2d(np.asarray(states, float))
    A, B = exact(x)
    vals = _lyapunov_value(
        A - B @ design.gain(x), design.lyapunov, design.alpha, "continuous"
    )
    k = int(np.argmax(vals))
    return WorstCase(float(vals[k]), x[k], vals)


def descriptor_vertex_loops(
    design: DescriptorDesign, period: float | None = None
) -> tuple[float, float]:
    """Return the fastest mode and the sampled spectral radius of the vertex loops.

    The loops are E_k⁻¹(A_i − B_i F_ik); the first value is their largest
    |λ|, the second their largest zero-order-hold spectral radius at
    ``period`` (nan if not given).
    """
    import control

    m = design.model
    fastest, radius = 0.0, float("nan") if period is None else 0.0
    for i in range(len(m.A)):
        for k in range(len(m.E)):
            A = np.linalg.solve(m.E[k], m.A[i])
            B = np.linalg.solve(m.E[k], m.B[i])
            fastest = max(
                fastest, float(np.abs(np.linalg.eigvals(A - B @ design.F[i, k])).max())
            )
            if period is not None:
                n, mm = B.shape
                sysd = control.sample_system(
                    control.ss(A, B, np.eye(n), np.zeros((n, mm))), period, method="zoh"
                )
                Acl = np.asarray(sysd.A) - np.asarray(sysd.B) @ design.F[i, k]
                radius = max(radius, float(np.abs(np.linalg.eigvals(Acl)).max()))
    return fastest, radius
