"""A sampled-data certificate that is a proof: the zero-order-hold model plus a proven remainder.

Holds :func:`remainder_bound` (the true one-step map minus the vertex ZOH
model, bounded on the region), :func:`proven_sampled_certificate` (that
bound added to the discrete LMI audit of :func:`.diagnostics.best_margin`),
:func:`discrete_lyapunov_search` (a free Lyapunov matrix, with an optional
computation delay of one sample), :func:`maximal_period` and
:func:`one_step_residual` (the residual of the true map, for tests). The
plant's Lipschitz constants are proven by the caller (e.g. with
:mod:`tspaper.ts.interval`); nothing here knows a particular plant.

The argument (one sample, u held, x' = A(x) x + B(x) u on a box R, with
A(x) = Σ h_i(x) A_i + H Δ(x) W, |δ_k| <= 1, and B(x) = Σ h_i(x) B_i):

1. The linear system frozen at the sample, y' = A(x0) y + B(x0) u, ends at
   e^{A(x0)T} x0 + Γ(A(x0), B(x0)) u. Its difference from the vertex model
   Σ h_i (Φ_i x0 + Γ_i u) + T H Δ W x0 (the hold of the blend against the
   blend of the holds, and the second-order effect of Δ on Φ and Γ) is
   bounded from the series of the augmented exponential: the T² term
   exactly by vertex triples, the tail by telescoping.
2. The true state differs from the frozen system by
   ∫ e^{A(x0)(T−s)} d(s) ds, d = (A(x) − A(x0)) x + (B(x) − B(x0)) u
   (the drift of the memberships and of the uncertainty within the sample),
   bounded with the Lipschitz constants of x -> A(x), B(x) and the
   Grönwall bound ‖x(s) − x0‖ <= (a‖x0‖ + b‖u‖)(e^{as} − 1)/a.

Both bounds are in the norm ‖S x‖, S = P^{1/2}, of the Lyapunov function
V = xᵀ P x; their sum ρ gives ‖S r‖ <= ρ ‖S x0‖ on {V <= c}. The discrete
LMI audit then needs the contraction e^{−αT} − ρ instead of e^{−αT}
(the triangle inequality), which is what :func:`proven_sampled_certificate`
checks.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "PlantLipschitz",
    "RemainderBound",
    "remainder_bound",
    "SampledProof",
    "proven_sampled_certificate",
    "DiscreteLyapunov",
    "discrete_lyapunov_search",
    "maximal_period",
    "one_step_residual",
]


@dataclass(frozen=True)
class PlantLipschitz:
    """Lipschitz constants of the plant's matrices on the region, proven by the caller.

    ‖A(x) − A(x')‖ <= lipschitz_A ‖x − x'‖ and ‖B(x) − B(x')‖ <=
    lipschitz_B ‖x − x'‖ (spectral norms) for x, x' in the box where the
    T-S model holds.

    Attributes
    ----------
    lipschitz_A, lipschitz_B : float
    how : str
        How they were proven (shown in reports).
    coordinates_A, coordinates_B : tuple of float, optional
        Per-coordinate constants L_c: ‖A(x) − A(x')‖ <= Σ_c L_c |x_c − x'_c|.
    """

    lipschitz_A: float
    lipschitz_B: float
    how: str = ""
    coordinates_A: tuple | None = None
    coordinates_B: tuple | None = None

    def __post_init__(self) -> None:
        if not (self.lipschitz_A >= 0 and self.lipschitz_B >= 0):
            raise ValueError("Lipschitz constants must be non-negative")

    def groups(self, which: str, rows_I, rows_O) -> tuple[float, float]:
        """(L_I, L_O) with ‖M(x) − M(x')‖ <= L_I ‖Δx_I‖ + L_O ‖Δx_O‖ (M = A or B).

        From the per-coordinate constants, Σ_c L_c |Δ_c| <= ‖L_I‖ ‖Δ_I‖ +
        ‖L_O‖ ‖Δ_O‖ (Cauchy–Schwarz); without them both are the overall one.
        """
        per = self.coordinates_A if which == "A" else self.coordinates_B
        if per is None:
            lip = self.lipschitz_A if which == "A" else self.lipschitz_B
            return float(lip), float(lip)
        per = np.asarray(per, float)
        return float(np.linalg.norm(per[rows_I])), float(np.linalg.norm(per[rows_O]))


@dataclass(frozen=True)
class RemainderBound:
    """‖S r‖ <= rho ‖S x0‖ for the true one-step map minus the vertex ZOH model.

    Attributes
    ----------
    period : float
    blend : float
        Part from the frozen linear system against the vertex model
        (hold of the blend, Δ to second order).
    drift : float
        Part from the drift of A(x), B(x) within the sample.
    rho : float
        blend + drift.
    radius : float
        Largest ‖S x0‖ = sqrt(c) the bound is for.
    excursion : ndarray (n,)
        Bound on |x_k(s) − x0_k| within the sample, on the set.
    stays_in_region : bool
        The set widened by the excursion lies in the box (the bounds need it).
    """

    period: float
    blend: float
    drift: float
    rho: float
    radius: float
    excursion: NDArray
    stays_in_region: bool


def _sqrtm_pd(P: NDArray) -> tuple[NDArray, NDArray]:
    w, V = np.linalg.eigh((P + P.T) / 2)
    if w.min() <= 0:
        raise ValueError("the Lyapunov matrix must be positive definite")
    return (V * np.sqrt(w)) @ V.T, (V / np.sqrt(w)) @ V.T


def _norm(M: NDArray) -> NDArray:
    """Spectral norms over the leading axes."""
    return np.linalg.norm(M, 2, axis=(-2, -1))


def remainder_bound(
    A: ArrayLike,
    B: ArrayLike,
    F: ArrayLike,
    period: float,
    *,
    lyapunov: ArrayLike,
    level: float,
    box: ArrayLike,
    lipschitz: PlantLipschitz,
    uncertainty=None,
    input_bound: float | None = None,
) -> RemainderBound:
    """Bound the true one-step map minus the vertex ZOH model (see the module docstring).

    Parameters
    ----------
    A, B : array_like (r, n, n), (r, n, m)
        Vertices of the T-S model; B(x) must be their blend (no uncertainty
        on B).
    F : array_like (r, m, n)
        PDC gains, u = −Σ h_j(x0) F_j x0 held over the sample.
    period : float
    lyapunov : array_like (n, n)
        P of V = xᵀ P x; the bound is in the norm ‖P^{1/2} x‖.
    level : float
        c of the set {V <= c} the bound is claimed on.
    box : array_like (n,)
        Half-widths of the box (centred at 0) where the model and the
        Lipschitz constants hold.
    lipschitz : PlantLipschitz
    uncertainty : NormBounded, optional
        ΔA = H diag(δ) W.
    input_bound : float, optional
        A bound on ‖u‖ on the set (e.g. from the LMI torque bound).

    Returns
    -------
    RemainderBound

    Raises
    ------
    ValueError
        On shapes that do not match, a non-positive period or level.
    """
    A, B, F = (np.asarray(v, float) for v in (A, B, F))
    r, n = A.shape[0], A.shape[1]
    m = B.shape[2]
    if B.shape[:2] != (r, n) or F.shape != (r, m, n):
        raise ValueError("A (r, n, n), B (r, n, m) and F (r, m, n) do not match")
    if not (period > 0 and level > 0):
        raise ValueError("period and level must be positive")
    T = float(period)
    S, Si = _sqrtm_pd(np.asarray(lyapunov, float))
    At, Bt, Ft = S @ A @ Si, S @ B, F @ Si
    if uncertainty is not None:
        E = np.einsum("ik,kj->kij", S @ uncertainty.H, uncertainty.W @ Si)
        uncertainty_E = np.einsum("ik,kj->kij", uncertainty.H, uncertainty.W)
    else:
        E = np.zeros((0, n, n))
        uncertainty_E = E
    deltas = np.array(list(itertools.product([-1.0, 1.0], repeat=len(E))))
    dA = np.einsum("dk,kij->dij", deltas, E) if len(E) else np.zeros((1, n, n))
    # Augmented vertices Ā_i = [[A_i, B_i], [0, 0]] on (x, u); only top rows act.
    Ab = np.zeros((r, n + m, n + m))
    Ab[:, :n, :n], Ab[:, :n, n:] = At, Bt
    dAb = np.zeros((len(dA), n + m, n + m))
    dAb[:, :n, :n] = dA
    kappa = float(_norm(Ft).max())  # ‖u‖ <= κ ‖S x0‖
    abar = float(_norm(Ab[:, None] + dAb[None]).max())
    # Closed-loop directions C_l = [I; −F_l]: the model acts on (x0, u) = C(h) x0.
    C = np.zeros((r, n + m, n))
    C[:, :n, :] = np.eye(n)
    C[:, n:, :] = -Ft
    D = Ab[:, None] - Ab[None]  # Ā_i − Ā_j, (i, j)
    # T² term: (Ā*² − Σ h Ā_i²) C = (−Σ h_i (Ā_i − Ā0)² + Ā0ΔĀ + ΔĀĀ0 + ΔĀ²) C.
    DC = np.einsum("ikab,lbc->iklac", D, C)  # (Ā_i − Ā_k) C_l
    second = 0.0
    for i in range(r):
        trip = np.einsum("jab,klbc->jklac", D[i, :, :n, :], DC[i])
        second = max(second, float(_norm(trip).max()))
    AC = np.einsum("iab,lbc->ilac", Ab, C)  # Ā_i C_l (top rows: closed loops)
    cross = np.einsum("iab,dbc->idac", Ab[:, :n, :n], dA)[:, :, None] + np.einsum(
        "dab,ilbc->dilac", dA, AC[:, :, :n, :]
    ).transpose(1, 0, 2, 3, 4)
    second_total = second + float(_norm(cross).max())
    second_total += float(
        sum(
            np.linalg.norm(E[k] @ E[q], 2) for k in range(len(E)) for q in range(len(E))
        )
    )
    # Tail k >= 3, telescoping Ā*^k − Ā_i^k = Σ_p Ā*^p (Ā* − Ā_i) Ā_i^{k−1−p}:
    # the last factor's ‖(Ā* − Ā_i) C_l‖ <= s_c, the others ‖Ā_i^q C_l‖ <= ā^{q−1} c̄.
    top = D[..., :n, :]
    s_c = float(
        _norm(
            np.einsum("ijab,lbc->ijlac", top, C)[:, :, :, None]
            + np.einsum("dab,lbc->dlac", dAb[:, :n, :], C)[None, None].transpose(
                0, 1, 3, 2, 4, 5
            )
        ).max()
    )
    cbar = float(_norm(AC[:, :, :n, :]).max())
    spread = float(_norm(D).max()) + float(_norm(dA).max())
    x = abar * T
    e3 = np.expm1(x) - x - x**2 / 2  # Σ_{k>=3} x^k / k!
    if abar > 0:
        tail = s_c * e3 / abar + spread * cbar * (
            T / abar * (np.expm1(x) - x) - e3 / abar**2
        )
    else:
        tail = 0.0
    blend = T**2 / 2 * second_total + tail
    # Drift within the sample: rows that integrate (ẋ_c = a_cᵀ x exactly) move
    # slowly, the others by the closed-loop rate; a Metzler comparison system
    # ŷ' = G ŷ + w bounds (‖Δx_I‖, ‖Δx_O‖) per unit ‖S x0‖.
    lin = np.all(np.abs(A - A[:1]).max(axis=0) == 0, axis=1) & np.all(
        B == 0, axis=(0, 2)
    )
    if uncertainty is not None:
        lin &= np.all(uncertainty.H == 0, axis=1)
    I_, O_ = np.nonzero(lin)[0], np.nonzero(~lin)[0]
    R = float(np.sqrt(level))
    nS, nSi = float(np.linalg.norm(S, 2)), float(np.linalg.norm(Si, 2))
    xbar = nSi * R
    ubar = kappa * R if input_bound is None else min(kappa * R, float(input_bound))
    LAI, LAO = lipschitz.groups("A", I_, O_)
    LBI, LBO = lipschitz.groups("B", I_, O_)
    dA_o = (
        np.einsum("dk,kij->dij", deltas, uncertainty_E)
        if len(E)
        else np.zeros((1, n, n))
    )
    A_full = A[:, None] + dA_o[None]
    a_I = float(np.linalg.norm(A[0][I_], 2)) if len(I_) else 0.0
    a_O = float(_norm(A_full[..., O_, :]).max())
    w_I = float(np.linalg.norm(A[0][I_] @ Si, 2)) if len(I_) else 0.0
    closed = A_full[:, None] - np.einsum("iab,lbc->ilac", B, F)[:, :, None]
    w_O = float(_norm(closed[..., O_, :] @ Si).max())
    lam_I = LAI * xbar + LBI * ubar
    lam_O = LAO * xbar + LBO * ubar
    G = np.array([[a_I, a_I], [a_O + lam_I, a_O + lam_O]])
    from scipy.linalg import expm

    aug = np.zeros((3, 3))
    aug[:2, :2], aug[:2, 2] = G, [w_I, w_O]
    N = 64
    grid = np.linspace(0.0, T, N + 1)
    yhat = np.array([expm(aug * t)[:2, 2] for t in grid])  # increasing in s
    atil = float(_norm(At[:, None] + dA[None]).max())  # ‖S A(x) S⁻¹‖ on R
    integrand = (LAI * yhat[1:, 0] + LAO * yhat[1:, 1]) * (
        xbar + R * yhat[1:].sum(axis=1)
    ) + (LBI * yhat[1:, 0] + LBO * yhat[1:, 1]) * ubar
    weights = np.exp(atil * (T - grid[:-1])) * np.diff(grid)
    drift = float(nS * np.sum(weights * integrand))
    excursion = np.zeros(n)
    excursion[I_] = R * yhat[-1, 0]
    excursion[O_] = R * yhat[-1, 1]
    half = np.sqrt(level * np.diag(np.linalg.inv(np.asarray(lyapunov, float))))
    box = np.broadcast_to(np.asarray(box, float), (n,))
    return RemainderBound(
        T,
        float(blend),
        drift,
        float(blend + drift),
        R,
        excursion,
        bool(np.all(half + excursion <= box)),
    )


@dataclass(frozen=True)
class SampledProof:
    """:func:`proven_sampled_certificate` at one period and rate.

    Attributes
    ----------
    period, alpha : float
    remainder : RemainderBound
    contraction : float
        e^{−αT} − ρ: what the vertex model must achieve per sample.
    worst : float
        Largest block of the discrete LMI audit at that contraction (negative:
        holds); nan if not run.
    proven : bool
    reason : str
    """

    period: float
    alpha: float
    remainder: RemainderBound
    contraction: float
    worst: float
    proven: bool
    reason: str


def proven_sampled_certificate(
    A: ArrayLike,
    B: ArrayLike,
    F: ArrayLike,
    X: ArrayLike,
    period: float,
    *,
    alpha: float,
    level: float,
    box: ArrayLike,
    lipschitz: PlantLipschitz,
    uncertainty=None,
    input_bound: float | None = None,
    relaxation: str = "wtg",
    multiplier: str = "diagonal",
    solver: str = "CLARABEL",
) -> SampledProof:
    """Prove V(x_{k+1}) <= e^{−2αT} V(x_k) for the sampled nonlinear loop on {V <= c}.

    V = xᵀ X⁻¹ x. The vertex ZOH model with Δ carried as T·H Δ W must
    contract by e^{−αT} − ρ per sample (the discrete LMI audit of
    :func:`tspaper.ts.lmi.diagnostics.best_margin`, X and the gains fixed),
    ρ from :func:`remainder_bound`; the set widened by the excursion within a
    sample must lie in the box. Then, by the triangle inequality in the norm
    of V, the true sampled loop contracts by e^{−αT} on the set, which is
    therefore invariant.

    Parameters
    ----------
    A, B, F, X : array_like
        Vertices, gains and the LMI variable X (P = X⁻¹).
    period, alpha : float
        Sampling period (s) and decay rate (1/s) to prove.
    level : float
        c of the set; if the set widened by the excursion within a sample
        leaves the box, the largest level that fits is used instead
        (``remainder.radius`` squared is the level proven).
    box, lipschitz, uncertainty, input_bound
        As in :func:`remainder_bound` (``input_bound`` must hold on the set:
        the caller's LMI torque bound, with no saturation there).
    relaxation, multiplier, solver
        Of the discrete LMI audit (the relaxation must hold for the model's
        memberships).

    Returns
    -------
    SampledProof
    """
    from ..uncertainty import NormBounded
    from .diagnostics import best_margin
    from .verify import zoh_vertices

    X = np.asarray(X, float)
    P = np.linalg.inv(X)

    def bound(c):
        return remainder_bound(
            A,
            B,
            F,
            period,
            lyapunov=P,
            level=c,
            box=box,
            lipschitz=lipschitz,
            uncertainty=uncertainty,
            input_bound=input_bound,
        )

    rem = bound(level)
    if not rem.stays_in_region:
        # The largest level whose set, widened by the excursion at ``level``
        # (which only shrinks with the level), lies in the box.
        half = np.sqrt(np.diag(X))
        unit = rem.excursion / np.sqrt(level)
        fit = float(np.min((np.asarray(box, float) / (half + unit)) ** 2)) * (1 - 1e-9)
        if fit < level:
            rem = bound(fit)
    contraction = float(np.exp(-alpha * period) - rem.rho)
    if not rem.stays_in_region:
        return SampledProof(
            period, alpha, rem, contraction, np.nan, False, "leaves the region"
        )
    if contraction <= 0:
        return SampledProof(
            period, alpha, rem, contraction, np.nan, False, "remainder too large"
        )
    Phi, Gam = zoh_vertices(A, B, period)
    # Necessary: the LMI bounds ‖S (Φ_i − Γ_i F_i) S⁻¹‖, hence the spectral
    # radius, of every vertex loop by the contraction.
    Fa = np.asarray(F, float)
    radius = max(
        float(np.abs(np.linalg.eigvals(Phi[i] - Gam[i] @ Fa[i])).max())
        for i in range(len(Phi))
    )
    if radius >= contraction:
        return SampledProof(
            period,
            alpha,
            rem,
            contraction,
            np.nan,
            False,
            f"a vertex loop's spectral radius {radius:.6f} exceeds the needed "
            f"contraction",
        )
    unc = uncertainty
    if unc is not None:
        unc = NormBounded(unc.H, period * unc.W, unc.labels)
    cert = best_margin(
        list(zip(Phi, Gam)),
        X,
        np.asarray(F, float),
        -np.log(contraction),
        uncertainty=unc,
        relaxation=relaxation,
        multiplier=multiplier,
        time="discrete",
        solver=solver,
    )
    ok = bool(cert.worst < 0)
    return SampledProof(
        period,
        alpha,
        rem,
        contraction,
        float(cert.worst),
        ok,
        "proven" if ok else "discrete LMI fails at the needed contraction",
    )


@dataclass(frozen=True)
class DiscreteLyapunov:
    """:func:`discrete_lyapunov_search`: a common P for the sampled vertex pairs.

    Attributes
    ----------
    period : float
    feasible : bool
    P : ndarray or None
        On the state (x) or, with a delay, on (x, u_previous).
    status : str
    """

    period: float
    feasible: bool
    P: NDArray | None
    status: str


def _pair_matrices(
    A: NDArray, B: NDArray, F: NDArray, period: float, delay: bool
) -> list:
    from .verify import zoh_vertices

    Phi, Gam = zoh_vertices(A, B, period)
    r, n = A.shape[:2]
    m = B.shape[2]

    def M(i, j):
        if not delay:
            return Phi[i] - Gam[i] @ F[j]
        out = np.zeros((n + m, n + m))
        out[:n, :n], out[:n, n:], out[n:, :n] = Phi[i], Gam[i], -F[j]
        return out

    return [(M(i, j) + M(j, i)) / 2 for i in range(r) for j in range(i, r)]


def discrete_lyapunov_search(
    A: ArrayLike,
    B: ArrayLike,
    F: ArrayLike,
    period: float,
    *,
    alpha: float = 0.0,
    rho: float = 0.0,
    delay: bool = False,
    solver: str = "CLARABEL",
) -> DiscreteLyapunov:
    """Search P ≻ 0 with (M x + e)ᵀ P (M x + e) <= e^{−2αT} xᵀ P x, ‖e‖ <= ρ‖x‖.

    M runs over the symmetrised vertex pairs (M_ij + M_ji)/2 of the
    zero-order-hold loop M_ij = Φ_i − Γ_i F_j (each blend Σ h_i h_j M_ij is a
    convex combination of them). With ``delay=True`` the input computed at
    sample k is applied at sample k + 1 (one sample of computation delay):
    the state is (x_k, u_k) and M_ij = [[Φ_i, Γ_i], [−F_j, 0]]. The S-procedure
    gives one LMI per pair,
    [[e^{−2αT} P − τρ² I, 0, Mᵀ P], [0, τ I, P], [P M, P, P]] ⪰ 0, with P ⪰ I.
    For a linear plant (one vertex, ρ = 0) this is exact: feasible iff the
    spectral radius of M is below e^{−αT}.

    Returns
    -------
    DiscreteLyapunov
    """
    import cvxpy as cp

    A, B, F = (np.asarray(v, float) for v in (A, B, F))
    if period <= 0:
        raise ValueError("period must be positive")
    mats = _pair_matrices(A, B, F, period, delay)
    N = mats[0].shape[0]
    P = cp.Variable((N, N), symmetric=True)
    c = float(np.exp(-2 * alpha * period))
    cons = [P >> np.eye(N)]
    eps = 1e-7
    for M in mats:
        if rho > 0:
            tau = cp.Variable(nonneg=True)
            Z = np.zeros((N, N))
            blk = cp.bmat(
                [
                    [c * P - tau * rho**2 * np.eye(N), Z, M.T @ P],
                    [Z, tau * np.eye(N), P],
                    [P @ M, P, P],
                ]
            )
        else:
            blk = cp.bmat([[c * P, M.T @ P], [P @ M, P]])
        cons.append((blk + blk.T) / 2 >> eps * np.eye(blk.shape[0]))
    prob = cp.Problem(cp.Minimize(0), cons)
    try:
        prob.solve(solver=solver)
    except cp.SolverError as err:  # pragma: no cover - solver failure
        return DiscreteLyapunov(float(period), False, None, f"solver error: {err}")
    ok = prob.status in ("optimal", "optimal_inaccurate") and P.value is not None
    if ok:
        Pv = (P.value + P.value.T) / 2
        ok = all(
            np.linalg.eigvalsh(c * Pv - M.T @ Pv @ M).min() > -1e-9
            for M in mats
            if rho == 0
        ) and (np.linalg.eigvalsh(Pv).min() > 0)
        return DiscreteLyapunov(float(period), bool(ok), Pv, prob.status)
    return DiscreteLyapunov(float(period), False, None, prob.status)


def maximal_period(
    holds: Callable[[float], bool], lo: float, hi: float, tol: float = 1e-3
) -> float:
    """Largest period in [lo, hi] (to ``tol``) where ``holds(period)`` is true, by bisection.

    ``holds(lo)`` must be true; the check is assumed monotone in the period.

    Raises
    ------
    ValueError
        If it fails at ``lo``.
    """
    if not holds(lo):
        raise ValueError(f"the check fails already at the smallest period {lo:g}")
    if holds(hi):
        return float(hi)
    while hi - lo > tol:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if holds(mid) else (lo, mid)
    return float(lo)


def one_step_residual(
    f: Callable,
    x0: ArrayLike,
    u: ArrayLike,
    period: float,
    nominal: ArrayLike,
    channels: ArrayLike | None = None,
    weight: ArrayLike | None = None,
) -> float:
    """Min over |δ| <= 1 of ‖S (x(T) − nominal − Σ_k δ_k c_k)‖, x(T) of x' = f(x, u).

    ``x(T)`` is integrated with scipy (rtol 1e-12); ``channels`` (q, n) are
    the directions T·H_k (W_k x0) the model's uncertainty allows; S is
    ``weight`` (identity if omitted). Used to test :func:`remainder_bound`.
    """
    from scipy.integrate import solve_ivp
    from scipy.optimize import lsq_linear

    x0 = np.asarray(x0, float)
    sol = solve_ivp(
        lambda t, x: f(x, u), (0, period), x0, rtol=1e-12, atol=1e-14, method="DOP853"
    )
    res = sol.y[:, -1] - np.asarray(nominal, float)
    S = np.eye(len(x0)) if weight is None else np.asarray(weight, float)
    if channels is None or len(channels) == 0:
        return float(np.linalg.norm(S @ res))
    C = S @ np.asarray(channels, float).T
    scale = max(float(np.abs(C).max()), float(np.abs(S @ res).max()), 1e-300)
    fit = lsq_linear(
        C / scale, S @ res / scale, bounds=(-1.0, 1.0), tol=1e-14, method="bvls"
    )
    return float(np.linalg.norm(S @ res - C @ fit.x))
