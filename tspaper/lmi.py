"""PDC synthesis by LMIs with a decay rate and norm-bounded uncertainty.

Generic: works on any list of vertex systems (A_i, B_i) with an optional
uncertainty ΔA = H diag(δ) W, |δ_k| <= 1, common to all rules. Holds the
synthesis (:func:`design_pdc`), the solver-independent certificate check
(:func:`verify`), the decay-rate bisection (:func:`max_decay_rate`) and the
audit of given gains (:func:`best_margin`). The arm's certified design is
:func:`certified_design`.

Conditions solved (X = Xᵀ ≻ 0, M_j, multipliers Γ = diag(γ_k) ≻ 0), for the
closed loop x' = Σ_i Σ_j h_i h_j (A_i − B_i F_j + ΔA) x, V = xᵀ X⁻¹ x::

    Ξ_ij = [[ A_i X − B_i M_j + (⋅)ᵀ + 2αX + H Γ Hᵀ ,  X Wᵀ ],
            [ W X                                 ,  −Γ   ]]

    "wtg":  Ξ_ii ≺ 0,  Ξ_ij + Ξ_ji ≺ 0 (i < j)                 (Tanaka, Wang)
    "tuan": Ξ_ii ≺ 0,  2/(r−1) Ξ_ii + Ξ_ij + Ξ_ji ≺ 0 (i ≠ j)   (Tuan et al. 2001)

and F_j = M_j X⁻¹. Strict inequalities: the conditions are homogeneous in
(X, M, Γ), so strict feasibility is equivalent to X ⪰ I with every block
⪯ −εI; we solve that and then re-check every block in numpy.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .tsmodel import NormBounded, SectorModel

__all__ = [
    "InfeasibleLMI",
    "PDCDesign",
    "VerificationReport",
    "design_pdc",
    "verify",
    "max_decay_rate",
    "best_margin",
    "block_matrices",
    "closed_loop_eigenvalues",
    "certified_design",
    "CERTIFIED_REGION",
    "CERTIFIED_GAIN_BOUND",
    "CERTIFIED_ALPHA",
    "pairwise_feasibility",
    "input_singularity",
    "lyapunov_derivative_check",
    "invariant_level",
]

#: Margin of the solver constraints: every block ⪯ −EPS·I, with X ⪰ I.
EPS = 1e-4
#: Margin of the numpy certificate: every block's largest eigenvalue below −MARGIN.
MARGIN = 1e-6


class InfeasibleLMI(RuntimeError):
    """The PDC conditions have no solution, or the solver did not find one.

    Attributes
    ----------
    status : str
        The solver's status.
    violated : list of str
        Constraint groups violated at the best point found (a phase-one
        problem minimising the largest eigenvalue over all blocks).
    worst : float
        Largest block eigenvalue at that point (≥ 0 means infeasible).
    hint : str
        What to try.
    """

    def __init__(self, status: str, violated: Sequence[str], worst: float, hint: str):
        self.status, self.violated, self.worst, self.hint = status, list(violated), worst, hint
        shown = ", ".join(self.violated[:8]) + (" …" if len(self.violated) > 8 else "")
        super().__init__(f"PDC LMIs not satisfied (solver status: {status}); "
                         f"violated at the best point: {shown or 'none found'} "
                         f"(largest eigenvalue {worst:.3g}). Hint: {hint}")


@dataclass(frozen=True)
class VerificationReport:
    """Result of :func:`verify`: every block rebuilt and checked in numpy."""

    block_max_eig: dict
    x_min_eig: float
    margin: float
    certified: bool

    @property
    def worst(self) -> tuple:
        """(name, largest eigenvalue) of the least negative block."""
        name = max(self.block_max_eig, key=self.block_max_eig.get)
        return name, self.block_max_eig[name]


@dataclass(frozen=True)
class PDCDesign:
    """A PDC controller u = −Σ h_i(x) F_i x with its LMI certificate.

    Attributes
    ----------
    X : ndarray (n, n)
        The LMI variable; the Lyapunov matrix is X⁻¹.
    M, F : ndarray (r, m, n)
        M_i and the gains F_i = M_i X⁻¹.
    gamma : ndarray (q,)
        Multipliers of the uncertainty channels (empty without uncertainty).
    alpha : float
        Decay rate certified: V̇ ≤ −2αV wherever the model holds.
    status : str
        Solver status.
    relaxation : str
    model : SectorModel or None
        Model whose memberships blend the gains.
    report : VerificationReport
    solve_time : float
        Seconds spent in the solver.
    """

    X: NDArray
    M: NDArray
    F: NDArray
    gamma: NDArray
    alpha: float
    status: str
    relaxation: str
    model: SectorModel | None = None
    report: VerificationReport | None = None
    solve_time: float = 0.0
    info: dict = field(default_factory=dict)

    @property
    def region(self):
        """Region where the certificate holds (that of the model)."""
        return None if self.model is None else self.model.region

    @property
    def lyapunov(self) -> NDArray:
        """P = X⁻¹, so that V(x) = xᵀ P x."""
        return np.linalg.inv(self.X)

    def gain(self, x: ArrayLike) -> NDArray:
        """Blended gain Σ h_i(x) F_i, shape (..., m, n)."""
        if self.model is None:
            raise ValueError("this design has no model to compute memberships")
        return np.tensordot(self.model.memberships(x), self.F, axes=(-1, 0))

    def control(self, x: ArrayLike) -> NDArray:
        """u = −Σ h_i(x) F_i x."""
        x = np.asarray(x, float)
        return -np.einsum("...ij,...j->...i", self.gain(x), x)


# --------------------------------------------------------------------------
# Blocks, shared by the cvxpy problem and the numpy check
# --------------------------------------------------------------------------
def _pairs(r: int, relaxation: str) -> list[tuple[int, int]]:
    if relaxation == "wtg":
        return [(i, j) for i in range(r) for j in range(i + 1, r)]
    if relaxation == "tuan":
        return [(i, j) for i in range(r) for j in range(r) if i != j]
    raise ValueError(f"relaxation must be 'wtg' or 'tuan', got {relaxation!r}")


def _xi(A, B, X, Mj, alpha, H, W, G, ops):
    """Ξ_ij of the module docstring, for numpy (ops=None) or cvxpy."""
    AX = A @ X - B @ Mj
    upper = AX + AX.T + 2 * alpha * X
    if H is None:
        return upper
    upper = upper + H @ G @ H.T
    WX = W @ X
    return ops.bmat([[upper, WX.T], [WX, -G]]) if ops else np.block([[upper, WX.T], [WX, -G]])


def block_matrices(vertices, X, M, alpha, uncertainty: NormBounded | None = None,
                   gamma: ArrayLike | None = None, relaxation: str = "wtg",
                   ops=None) -> dict[str, object]:
    """Every constraint block, keyed "ii i" or "pair i,j" (1-based)."""
    r = len(vertices)
    H = W = G = None
    if uncertainty is not None:
        H, W = uncertainty.H, uncertainty.W
        G = ops.diag(gamma) if ops else np.diag(np.asarray(gamma, float))
    xi = {}

    def get(i, j):
        if (i, j) not in xi:
            A, B = vertices[i]
            xi[i, j] = _xi(A, B, X, M[j], alpha, H, W, G, ops)
        return xi[i, j]

    blocks = {f"ii {i + 1}": get(i, i) for i in range(r)}
    for i, j in _pairs(r, relaxation):
        blk = get(i, j) + get(j, i)
        if relaxation == "tuan":
            blk = blk + (2.0 / (r - 1)) * get(i, i)
        blocks[f"pair {i + 1},{j + 1}"] = blk
    return blocks


def _largest_eigenvalues(blocks: dict) -> dict[str, float]:
    """λ_max of the symmetric part of each block, computed in numpy."""
    return {k: float(np.linalg.eigvalsh((b + b.T) / 2).max()) for k, b in blocks.items()}


def verify(design: PDCDesign, vertices, uncertainty: NormBounded | None = None,
           margin: float = MARGIN) -> VerificationReport:
    """Rebuild every LMI block in numpy and check it, independently of cvxpy.

    A design is certified iff λ_min(X) > margin and every block has
    λ_max < −margin.
    """
    blocks = block_matrices(vertices, design.X, design.M, design.alpha, uncertainty,
                            design.gamma if uncertainty is not None else None,
                            design.relaxation)
    lam = _largest_eigenvalues(blocks)
    x_min = float(np.linalg.eigvalsh(design.X).min())
    ok = x_min > margin and max(lam.values()) < -margin
    return VerificationReport(lam, x_min, margin, bool(ok))


def closed_loop_eigenvalues(vertices, F: ArrayLike) -> NDArray:
    """Eigenvalues of A_i − B_i F_j for every pair, shape (r, r, n)."""
    F = np.asarray(F, float)
    return np.array([[np.linalg.eigvals(A - B @ Fj) for Fj in F] for A, B in vertices])


# --------------------------------------------------------------------------
# Synthesis
# --------------------------------------------------------------------------
class _Problem:
    """The cvxpy problem, compiled once with α as a DPP parameter."""

    def __init__(self, vertices, uncertainty, relaxation, multiplier, phase_one=False,
                 fixed=None, gain_bound=None):
        import cvxpy as cp

        self.cp = cp
        r = len(vertices)
        n, m = vertices[0][1].shape
        self.alpha = cp.Parameter(nonneg=True, name="alpha")
        if fixed is None:
            self.X = cp.Variable((n, n), symmetric=True, name="X")
            self.M = [cp.Variable((m, n), name=f"M{i + 1}") for i in range(r)]
            X, M = self.X, self.M
        else:
            X, M = fixed
            self.X, self.M = X, list(M)
        q = 0 if uncertainty is None else uncertainty.channels
        if uncertainty is None:
            self.g = None
        elif multiplier == "scalar":
            self.g = cp.Variable(nonneg=True, name="gamma") * np.ones(q)
        elif multiplier == "diagonal":
            self.g = cp.Variable(q, nonneg=True, name="gamma")
        else:
            raise ValueError(f"multiplier must be 'scalar' or 'diagonal', got {multiplier!r}")
        blocks = block_matrices(vertices, X, M, self.alpha, uncertainty, self.g,
                                relaxation, ops=cp)
        t = cp.Variable(name="t") if phase_one else None
        bound = t if phase_one else -EPS
        cons = [(blk + blk.T) / 2 << bound * np.eye(blk.shape[0]) for blk in blocks.values()]
        if fixed is None:
            cons.append(X >> np.eye(n))
            if gain_bound is not None:
                # [[X, M_iᵀ], [M_i, μ² I]] ⪰ 0  <=>  F_i X F_iᵀ ⪯ μ² I; with X ⪰ I
                # this gives ‖F_i‖₂ <= μ, and ‖u‖ <= μ on the ellipsoid xᵀX⁻¹x <= 1.
                cons += [cp.bmat([[X, Mi.T], [Mi, gain_bound**2 * np.eye(m)]]) >> 0
                         for Mi in M]
            if phase_one:
                cons.append(X << 1e6 * np.eye(n))
                cons += [cp.norm(Mi, "fro") <= 1e6 for Mi in M]
        if self.g is not None:
            cons.append(self.g >= 1e-8)
            if phase_one:
                cons.append(self.g <= 1e6)
        if phase_one:
            objective = cp.Minimize(t)
        else:
            objective = cp.Minimize(cp.trace(X) if fixed is None else 0)
        self.problem = cp.Problem(objective, cons)

    def solve(self, alpha, solver, **kwargs):
        self.alpha.value = float(alpha)
        t0 = time.perf_counter()
        try:
            self.problem.solve(solver=solver, **kwargs)
            status = self.problem.status
        except self.cp.error.SolverError as err:
            status = f"solver_error: {err}"
        return status, time.perf_counter() - t0


def _hint(violated: list[str], r: int, relaxation: str) -> str:
    ii = [v for v in violated if v.startswith("ii")]
    if not violated:
        return "the solver failed; try another solver (solver='SCS') or rescale the model"
    if ii and len(ii) == r:
        return ("no common certificate (every block is active at the best point): lower "
                "alpha, shrink the region, tighten the uncertainty, or look for vertex input "
                "matrices that make a blend singular (lmi.input_singularity, "
                "lmi.pairwise_feasibility)")
    if ii:
        return (f"vertices {', '.join(v[3:] for v in ii)} cannot be stabilised together "
                "with the others at this alpha: check their input matrices B_i")
    if relaxation == "wtg":
        return "only pair conditions fail: try relaxation='tuan' or fewer rules"
    return "only pair conditions fail: use fewer or tighter vertices"


def design_pdc(vertices, alpha: float, *, uncertainty: NormBounded | None = None,
               relaxation: str = "wtg", multiplier: str = "diagonal",
               solver: str = "CLARABEL", model: SectorModel | None = None,
               gain_bound: float | None = None, diagnose: bool = True,
               **solver_options) -> PDCDesign:
    """Solve the decay-rate PDC LMIs and return a verified design.

    Parameters
    ----------
    vertices : list of (A_i, B_i)
    alpha : float
        Decay rate (1/s), non-negative.
    uncertainty : NormBounded, optional
        ΔA = H diag(δ) W common to all rules.
    relaxation : {"wtg", "tuan"}
    multiplier : {"diagonal", "scalar"}
        One multiplier per uncertainty channel, or the single γ of the paper.
    solver : str
        A cvxpy solver name: "CLARABEL" (default), "SCS", "CVXOPT", …
    model : SectorModel, optional
        Attached to the design so that :meth:`PDCDesign.gain` works.
    gain_bound : float, optional
        Impose F_i X F_iᵀ ⪯ μ² I, μ = gain_bound, as the LMI
        [[X, M_iᵀ], [M_i, μ² I]] ⪰ 0; with X ⪰ I it bounds ‖F_i‖₂ <= μ.
        Without it, matched uncertainty can be beaten by arbitrarily high
        gains and α is unbounded.
    diagnose : bool
        On failure, solve a phase-one problem to name the violated blocks
        (one more solve). Off in bisections and pairwise scans.

    Returns
    -------
    PDCDesign
        Certified by :func:`verify`.

    Raises
    ------
    InfeasibleLMI
        If the solver reports infeasibility, fails, or returns a point that
        does not pass :func:`verify`.

    Examples
    --------
    >>> import numpy as np
    >>> A = np.array([[0.0, 1.0], [2.0, 0.0]]); B = np.array([[0.0], [1.0]])
    >>> d = design_pdc([(A, B)], alpha=0.5)
    >>> d.report.certified, bool(np.all(np.linalg.eigvals(A - B @ d.F[0]).real < -0.5))
    (True, True)
    """
    if alpha < 0 or not np.isfinite(alpha):
        raise ValueError(f"alpha must be finite and non-negative, got {alpha}")
    vertices = [(np.asarray(A, float), np.asarray(B, float)) for A, B in vertices]
    prob = _Problem(vertices, uncertainty, relaxation, multiplier, gain_bound=gain_bound)
    return _solve(prob, vertices, alpha, uncertainty, relaxation, multiplier, solver,
                  model, solver_options, gain_bound, diagnose)


def _solve(prob, vertices, alpha, uncertainty, relaxation, multiplier, solver, model,
           solver_options, gain_bound=None, diagnose=True) -> PDCDesign:
    status, elapsed = prob.solve(alpha, solver, **solver_options)
    if status in ("optimal", "optimal_inaccurate"):
        design = _extract(prob, vertices, alpha, status, relaxation, uncertainty, model,
                          elapsed)
        gains_ok = gain_bound is None or all(
            np.linalg.norm(Fi, 2) <= gain_bound * (1 + 1e-6) for Fi in design.F)
        if design.report.certified and gains_ok:
            return design
        status = f"{status}, but the numpy check fails"
    if not diagnose:
        raise InfeasibleLMI(status, [], float("nan"), "not diagnosed (diagnose=False)")
    violated, worst = _phase_one(vertices, alpha, uncertainty, relaxation, multiplier, solver,
                                 gain_bound=gain_bound)
    raise InfeasibleLMI(status, violated, worst, _hint(violated, len(vertices), relaxation))


def _extract(prob, vertices, alpha, status, relaxation, uncertainty, model, elapsed):
    X = np.asarray(prob.X.value, float)
    X = (X + X.T) / 2
    M = np.array([np.asarray(Mi.value, float) for Mi in prob.M])
    F = np.array([Mi @ np.linalg.inv(X) for Mi in M])
    gamma = np.zeros(0) if prob.g is None else np.atleast_1d(np.asarray(prob.g.value, float))
    d = PDCDesign(X, M, F, gamma, float(alpha), status, relaxation, model, None, elapsed)
    report = verify(d, vertices, uncertainty)
    return PDCDesign(X, M, F, gamma, float(alpha), status, relaxation, model, report, elapsed)


def _phase_one(vertices, alpha, uncertainty, relaxation, multiplier, solver,
               fixed=None, gain_bound=None) -> tuple[list[str], float]:
    """Minimise the largest block eigenvalue; report the blocks that stay ≥ −MARGIN."""
    prob = _Problem(vertices, uncertainty, relaxation, multiplier, phase_one=True, fixed=fixed,
                    gain_bound=gain_bound)
    status, _ = prob.solve(alpha, solver)
    if status not in ("optimal", "optimal_inaccurate"):
        return [], float("nan")
    X = np.asarray(prob.X.value if fixed is None else fixed[0], float)
    M = [np.asarray(Mi.value, float) for Mi in prob.M] if fixed is None else fixed[1]
    gamma = None if prob.g is None else np.atleast_1d(np.asarray(prob.g.value, float))
    lam = _largest_eigenvalues(block_matrices(vertices, X, M, alpha, uncertainty, gamma,
                                              relaxation))
    violated = [k for k, v in lam.items() if v >= -MARGIN]
    return violated, max(lam.values())


def best_margin(vertices, X: ArrayLike, F: ArrayLike, alpha: float,
                uncertainty: NormBounded | None = None, relaxation: str = "wtg",
                multiplier: str = "diagonal", solver: str = "CLARABEL"
                ) -> tuple[float, list[str]]:
    """Audit given X and gains F: the best largest block eigenvalue over γ.

    With X and M_i = F_i X fixed, only the multipliers are free; a negative
    result means the given design satisfies the LMIs at this α.

    Returns
    -------
    worst : float
        min over γ of the largest block eigenvalue (scale: as given X).
    violated : list of str
        Blocks that stay ≥ −MARGIN at the best γ.
    """
    X = np.asarray(X, float)
    M = [np.asarray(Fi, float) @ X for Fi in F]
    vertices = [(np.asarray(A, float), np.asarray(B, float)) for A, B in vertices]
    if uncertainty is None:
        lam = _largest_eigenvalues(block_matrices(vertices, X, M, alpha, None, None, relaxation))
        return max(lam.values()), [k for k, v in lam.items() if v >= -MARGIN]
    violated, worst = _phase_one(vertices, alpha, uncertainty, relaxation, multiplier,
                                 solver, fixed=(X, M))
    return worst, violated


def max_decay_rate(vertices, *, uncertainty: NormBounded | None = None,
                   relaxation: str = "wtg", multiplier: str = "diagonal",
                   solver: str = "CLARABEL", alpha_max: float = 100.0,
                   tol: float = 1e-3, model: SectorModel | None = None,
                   gain_bound: float | None = None
                   ) -> tuple[PDCDesign, list[tuple[float, bool]]]:
    """Largest certified decay rate, by bisection on α to ``tol``.

    The cvxpy problem is compiled once with α as a parameter and re-solved.

    Returns
    -------
    design : PDCDesign
        The certified design at the largest feasible α found.
    history : list of (alpha, feasible)

    Raises
    ------
    InfeasibleLMI
        If even α = 0 is infeasible.
    """
    vertices = [(np.asarray(A, float), np.asarray(B, float)) for A, B in vertices]
    prob = _Problem(vertices, uncertainty, relaxation, multiplier, gain_bound=gain_bound)
    history = []

    def attempt(a):
        try:
            d = _solve(prob, vertices, a, uncertainty, relaxation, multiplier, solver,
                       model, {}, gain_bound, diagnose=False)
            history.append((a, True))
            return d
        except InfeasibleLMI:
            history.append((a, False))
            return None

    best = attempt(0.0)
    if best is None:  # raise with the diagnosis at alpha = 0
        _solve(prob, vertices, 0.0, uncertainty, relaxation, multiplier, solver, model, {},
               gain_bound)
    lo, hi = 0.0, alpha_max
    top = attempt(hi)
    if top is not None:
        return top, history
    while hi - lo > tol:
        mid = (lo + hi) / 2
        d = attempt(mid)
        if d is None:
            hi = mid
        else:
            lo, best = mid, d
    return best, history


def pairwise_feasibility(vertices, alpha: float, **kwargs) -> NDArray:
    """Which pairs of vertices admit a common PDC certificate on their own.

    Entry (i, j) is True when the two-rule problem {(A_i, B_i), (A_j, B_j)}
    is feasible (the diagonal holds single vertices). Keyword arguments go
    to :func:`design_pdc`.
    """
    r = len(vertices)
    ok = np.zeros((r, r), bool)
    for i in range(r):
        for j in range(i, r):
            subset = [vertices[i]] if i == j else [vertices[i], vertices[j]]
            try:
                design_pdc(subset, alpha, diagnose=False, **kwargs)
                ok[i, j] = ok[j, i] = True
            except InfeasibleLMI:
                pass
    return ok


def input_singularity(model: SectorModel, samples: int = 20000, seed: int = 0
                      ) -> tuple[float, NDArray]:
    """Smallest det of the blended input block Σ h_i B_i over the simplex.

    A negative value, with positive determinants at some vertices, proves that
    some convex combination of the vertex input matrices is singular, where
    no control can act against uncertainty in that direction.

    Returns
    -------
    det_min : float
    h : ndarray (r,)
        Weights where it occurs (vertices, edge midpoints and random samples).
    """
    r = model.rules
    m = model.B.shape[2]
    rng = np.random.default_rng(seed)
    cand = np.concatenate([np.eye(r),
                           [(np.eye(r)[i] + np.eye(r)[j]) / 2
                            for i, j in itertools.combinations(range(r), 2)],
                           rng.dirichlet(np.ones(r), samples)])
    lower = np.tensordot(cand, model.B[:, -m:, :], axes=(1, 0))
    det = np.linalg.det(lower)
    k = int(np.argmin(det))
    return float(det[k]), cand[k]


def lyapunov_derivative_check(design: PDCDesign, closed_loop, states: ArrayLike
                              ) -> NDArray:
    """V̇ + 2αV at each state, for a closed-loop right-hand side f(x).

    With V = xᵀ P x and P = X⁻¹, the certificate claims a negative value at
    every non-zero state of the region.
    """
    x = np.asarray(states, float)
    P = design.lyapunov
    fx = closed_loop(x)
    return 2 * np.einsum("...i,ij,...j->...", x, P, fx) \
        + 2 * design.alpha * np.einsum("...i,ij,...j->...", x, P, x)


def invariant_level(design: PDCDesign, region=None) -> float:
    """Largest c with {x : xᵀ X⁻¹ x <= c} inside the (symmetric) region box.

    For a centred box |x_k| <= l_k, the ellipsoid's extent along x_k is
    sqrt(c X_kk), so c = min_k l_k² / X_kk.
    """
    region = design.region if region is None else region
    box = region.box
    if not np.allclose(box[:, 0], -box[:, 1]):
        raise ValueError("invariant_level needs a box centred at the origin")
    return float(np.min(box[:, 1] ** 2 / np.diag(design.X)))


# --------------------------------------------------------------------------
# The arm's certified design
# --------------------------------------------------------------------------
def _certified_region():
    from .tsmodel import Region
    # |q| <= pi as in the paper; rates limited to 3 rad/s, which the L-shaped
    # path needs with room to spare (see the LMI chapter).
    return Region.symmetric([np.pi, np.pi, 3.0, 3.0], name="certified")


#: Region of :func:`certified_design`.
CERTIFIED_REGION = _certified_region()
#: Gain bound μ of the certified design (N m/rad and N m s/rad).
CERTIFIED_GAIN_BOUND = 3000.0
#: Decay rate of the certified design (1/s).
CERTIFIED_ALPHA = 1.0


def certified_design(params=None, alpha: float = CERTIFIED_ALPHA,
                     region=None, gain_bound: float = CERTIFIED_GAIN_BOUND) -> PDCDesign:
    """The book's PDC design, certified for the true arm in its region.

    Built on :func:`tspaper.tsmodel.trapezoid_model`: four rules on
    (z11, ζ), whose polytope contains every reachable (z10, z11) and whose
    vertex input blocks are all positive definite, plus the rigorous
    uncertainty for the other eight premises. Every (A(x), B(x)) of the
    region is therefore covered, and the certificate V̇ <= −2αV holds for
    the nonlinear arm wherever the state stays in the region.
    """
    from . import tsmodel
    from .params import PAPER_PARAMS

    params = PAPER_PARAMS if params is None else params
    region = CERTIFIED_REGION if region is None else region
    model = tsmodel.trapezoid_model(params, region)
    return design_pdc(model.vertices(), alpha, uncertainty=model.uncertainty, model=model,
                      gain_bound=gain_bound)
