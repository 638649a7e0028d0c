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
    """

    lipschitz_A: float
    lipschitz_B: float
    how: str = ""

    def __post_init__(self) -> None:
        if not (self.lipschitz_A >= 0 and self.lipschitz_B >= 0):
            raise ValueError("Lipschitz constants must be non-negative")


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
    else:
        E = np.zeros((0, n, n))
    deltas = np.array(list(itertools.product([-1.0, 1.0], repeat=len(E))))
    dA = np.einsum("dk,kij->dij", deltas, E) if len(E) else np.zeros((1, n, n))
    # Augmented vertices Ā_i = [[A_i, B_i], [0, 0]] on (x, u); only top rows act.
    Ab = np.zeros((r, n + m, n + m))
    Ab[:, :n, :n], Ab[:, :n, n:] = At, Bt
    dAb = np.zeros((len(dA), n + m, n + m))
    dAb[:, :n, :n] = dA
    kappa = float(_norm(Ft).max())  # ‖u‖ <= κ ‖S x0‖
    a = float(_norm(At[:, None] + dA[None]).max())  # ‖S A(x) S⁻¹‖ on R
    b = float(_norm(Bt).max())
    abar = float(_norm(Ab[:, None] + dAb[None]).max())
    dbar = float(_norm(dA).max())
    cols = {"x": slice(0, n), "u": slice(n, n + m)}
    weight = {"x": 1.0, "u": kappa}
    # T² term: Ā*² − Σ h Ā_i² = −Σ h_i (Ā_i − Ā0)² + Ā0 ΔĀ + ΔĀ Ā0 + ΔĀ².
    D = Ab[:, None] - Ab[None]  # (i, j)
    blend = 0.0
    for key, c in cols.items():
        trip = np.einsum("ijab,ikbc->ijkac", D[..., :n, :], D[..., c])
        second = float(_norm(trip).max())
        cross = np.einsum("iab,dbc->idac", Ab[..., :n, :], dAb[..., c]) + np.einsum(
            "dab,ibc->idac", dAb[..., :n, :], Ab[..., c]
        )
        second += float(_norm(cross).max())
        if len(E):
            Eb = np.zeros((len(E), n + m, n + m))
            Eb[:, :n, :n] = E
            second += float(
                sum(
                    np.linalg.norm(Eb[k, :n] @ Eb[l][:, c], 2)
                    for k in range(len(E))
                    for l in range(len(E))
                )
            )
        # Tail k >= 3: ‖(Ā*^k − Ā_i^k) P_c‖ <= k ā^{k−1} ‖Ā* − Ā_i‖.
        spread = float(_norm(D).max()) + dbar
        tail = T * spread * (np.expm1(abar * T) - abar * T) if abar else 0.0
        # The whole difference at once: ‖∫ e^{Ā*(T−s)} Y e^{Ā_i s} − Y ds‖.
        whole = T * np.expm1(abar * T) * spread
        blend += weight[key] * min(T**2 / 2 * second + tail, whole)
    # Drift within the sample (Grönwall), relative to ‖S x0‖ at radius sqrt(c).
    R = float(np.sqrt(level))
    nS, nSi = float(np.linalg.norm(S, 2)), float(np.linalg.norm(Si, 2))
    lA = lipschitz.lipschitz_A * nS * nSi**2
    lB = lipschitz.lipschitz_B * nS * nSi
    w = a + b * kappa  # ‖ẋ‖ <= w ‖S x0‖ at the sample
    phi = np.expm1(a * T) / a if a else T
    psi = (np.expm1(a * T) - a * T) / a**2 if a else T**2 / 2
    drift = float(np.exp(a * T) * psi * w * (lA * R * (1 + phi * w) + lB * kappa * R))
    excursion = nSi * phi * w * R * np.ones(n)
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
    box, lipschitz, uncertainty
        As in :func:`remainder_bound`.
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
    fit = lsq_linear(C, S @ res, bounds=(-1.0, 1.0))
    return float(np.linalg.norm(S @ res - C @ fit.x))
