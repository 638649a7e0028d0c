"""Takagi–Sugeno models by sector nonlinearity, generic and for the arm.

The generic part (:class:`Region`, :func:`sector_model`, :class:`SectorModel`,
:class:`NormBounded`, :func:`search_bounds`) knows nothing about robots. The
arm's part computes the premise bounds of Table 1, the exact 2048-rule model
and the paper's 8-rule reduction with norm-bounded uncertainty. LMI design
is left to :mod:`tspaper.lmi`.

Vertex order. Rule ``i`` (0-based) takes premise ``j`` at its maximum when
bit ``p - 1 - j`` of ``i`` is set, at its minimum otherwise: the first
premise is the most significant bit, "min" before "max", as in Table 2.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq, minimize, minimize_scalar

from . import dynamics
from .params import lumped_coefficients

__all__ = [
    "Region",
    "PAPER_REGION",
    "OutsideRegionError",
    "SectorModel",
    "NormBounded",
    "sector_model",
    "search_bounds",
    "premise_bounds",
    "full_model",
    "paper_reduced_model",
    "reduced_model",
    "coupled_reduced_model",
    "trapezoid_model",
    "KEPT_PREMISES",
    "APPROXIMATED_PREMISES",
    "sinc_range",
    "uncertainty_residual",
    "coverage",
    "affine_coefficients",
    "grid_bounds",
    "membership_pairing",
    "vertex_properties",
]


class OutsideRegionError(ValueError):
    """A state or premise lies outside the region where a T-S model is exact."""


# --------------------------------------------------------------------------
# Regions
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class Region:
    """An axis-aligned box of states, where a T-S model is valid.

    Parameters
    ----------
    box : array_like, shape (n, 2)
        Lower and upper bound of each state component.
    name : str
        Label used in reports.

    Examples
    --------
    >>> r = Region.symmetric([1.0, 2.0])
    >>> r.box.tolist()
    [[-1.0, 1.0], [-2.0, 2.0]]
    >>> bool(r.contains([0.5, -2.0]))
    True
    """

    box: NDArray
    name: str = "region"

    def __post_init__(self) -> None:
        box = np.array(self.box, dtype=float)
        if box.ndim != 2 or box.shape[1] != 2:
            raise ValueError(f"box must have shape (n, 2), got {box.shape}")
        if not np.all(np.isfinite(box)):
            raise ValueError("box bounds must be finite")
        if np.any(box[:, 0] > box[:, 1]):
            raise ValueError("box lower bounds must not exceed upper bounds")
        box.setflags(write=False)
        object.__setattr__(self, "box", box)

    @classmethod
    def symmetric(cls, limits: Sequence[float], name: str = "region") -> "Region":
        """The box |x_k| <= limits[k]."""
        lim = np.asarray(limits, dtype=float)
        if np.any(lim < 0):
            raise ValueError("limits must be non-negative")
        return cls(np.stack([-lim, lim], -1), name)

    def contains(self, x: ArrayLike, rtol: float = 1e-12) -> NDArray:
        """Boolean mask: which states lie in the box (to a relative ``rtol``)."""
        x = np.asarray(x, dtype=float)
        slack = rtol * np.maximum(1.0, np.abs(self.box).max(axis=1))
        return np.all((x >= self.box[:, 0] - slack) & (x <= self.box[:, 1] + slack), -1)

    def sample(self, n: int, seed: int = 0) -> NDArray:
        """``n`` states drawn uniformly from the box (deterministic in ``seed``)."""
        rng = np.random.default_rng(seed)
        return rng.uniform(self.box[:, 0], self.box[:, 1], size=(n, len(self.box)))

    def corners(self) -> NDArray:
        """All 2^n corners of the box, shape (2^n, n)."""
        n = len(self.box)
        bits = (np.arange(2**n)[:, None] >> np.arange(n - 1, -1, -1)) & 1
        return np.where(bits == 1, self.box[:, 1], self.box[:, 0])


#: The paper's section 4 workspace. We read the OCR's "|q1| <= w0" as pi.
PAPER_REGION = Region.symmetric([np.pi, np.pi, 15.0, 15.0], name="paper")


# --------------------------------------------------------------------------
# Generic sector nonlinearity
# --------------------------------------------------------------------------
def _vertex_bits(p: int) -> NDArray:
    return (np.arange(2**p)[:, None] >> np.arange(p - 1, -1, -1)) & 1


@dataclass(frozen=True)
class NormBounded:
    """Norm-bounded uncertainty ΔA = H diag(δ) W with |δ_k| <= 1.

    Each column ``H[:, k]`` and row ``W[k]`` form one scalar channel.

    Attributes
    ----------
    H : ndarray, shape (n, q)
    W : ndarray, shape (q, n)
    labels : tuple of str
        One name per channel.
    """

    H: NDArray
    W: NDArray
    labels: tuple = ()

    def __post_init__(self) -> None:
        H, W = np.asarray(self.H, float), np.asarray(self.W, float)
        if H.ndim != 2 or W.ndim != 2 or H.shape[1] != W.shape[0] or H.shape[0] != W.shape[1]:
            raise ValueError(f"H (n, q) and W (q, n) do not match: {H.shape}, {W.shape}")
        object.__setattr__(self, "H", H)
        object.__setattr__(self, "W", W)

    @property
    def channels(self) -> int:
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
            Frobenius norm of ΔA − H diag(δ) W. ΔA is covered iff the
            residual vanishes and every |δ_k| <= 1.
        """
        dA = np.asarray(dA, dtype=float)
        basis = np.einsum("ik,kj->kij", self.H, self.W).reshape(self.channels, -1).T
        flat = dA.reshape(dA.shape[:-2] + (-1,))
        delta, *_ = np.linalg.lstsq(basis, flat.reshape(-1, flat.shape[-1]).T, rcond=None)
        delta = delta.T.reshape(flat.shape[:-1] + (self.channels,))
        residual = np.linalg.norm(flat - delta @ basis.T, axis=-1)
        return delta, residual


@dataclass(frozen=True)
class SectorModel:
    """A T-S model x' = Σ h_i(z) (A_i x + B_i u) built by sector nonlinearity.

    Attributes
    ----------
    A : ndarray, shape (r, n, n)
    B : ndarray, shape (r, n, m)
    bounds : ndarray, shape (p, 2)
        [min, max] of each premise; r = 2^p.
    premises : callable
        Maps states (..., n) to premises (..., p).
    names : tuple of str
        Premise names.
    region : Region or None
        States where the bounds hold; memberships refuse states outside it.
    uncertainty : NormBounded or None
        Bound on A(x) − Σ h_i A_i for reduced models; None if exact.
    """

    A: NDArray
    B: NDArray
    bounds: NDArray
    premises: Callable[[NDArray], NDArray]
    names: tuple
    region: Region | None = None
    uncertainty: NormBounded | None = None
    extra: dict = field(default_factory=dict)

    @property
    def rules(self) -> int:
        return self.A.shape[0]

    @property
    def H(self) -> NDArray:
        """H of the uncertainty description (requires ``uncertainty``)."""
        return self._unc().H

    @property
    def W(self) -> NDArray:
        """W of the uncertainty description (requires ``uncertainty``)."""
        return self._unc().W

    def _unc(self) -> NormBounded:
        if self.uncertainty is None:
            raise AttributeError("this model is exact and has no uncertainty")
        return self.uncertainty

    @cached_property
    def vertex_premises(self) -> NDArray:
        """Premise values at each vertex, shape (r, p)."""
        bits = _vertex_bits(len(self.bounds))
        return np.where(bits == 1, self.bounds[:, 1], self.bounds[:, 0])

    def vertices(self) -> list[tuple[NDArray, NDArray]]:
        """The list of (A_i, B_i), as :func:`tspaper.lmi.design_pdc` takes it."""
        return list(zip(self.A, self.B))

    def weights(self, z: ArrayLike, rtol: float = 1e-9) -> NDArray:
        """Per-premise grades [w_min, w_max] of eq. (6), shape (..., p, 2).

        Raises
        ------
        OutsideRegionError
            If a premise lies outside its bounds by more than ``rtol`` of its
            range: the weights would be negative and the model invalid.
        """
        z = np.asarray(z, dtype=float)
        lo, hi = self.bounds[:, 0], self.bounds[:, 1]
        width = hi - lo
        slack = rtol * np.maximum(width, np.abs(self.bounds).max(axis=1) + 1e-300)
        bad = (z < lo - slack) | (z > hi + slack) | ~np.isfinite(z)
        if np.any(bad):
            k = np.nonzero(bad.reshape(-1, len(lo)).any(0))[0]
            names = ", ".join(self.names[i] for i in k)
            raise OutsideRegionError(
                f"premise(s) {names} outside the bounds of the T-S model; "
                "the state has left the region where the model is exact")
        safe = np.where(width > 0, width, 1.0)
        w_max = np.where(width > 0, np.clip((z - lo) / safe, 0.0, 1.0), 0.5)
        return np.stack([1.0 - w_max, w_max], -1)

    def memberships_from_premises(self, z: ArrayLike) -> NDArray:
        """Normalised memberships h_i for premise values ``z``, shape (..., r)."""
        if np.ndim(z) == 1 and len(self.bounds) <= 4:
            return self._memberships_single([float(v) for v in z])
        w = self.weights(z)
        h = w[..., 0, :]
        for j in range(1, w.shape[-2]):
            h = (h[..., :, None] * w[..., j, None, :]).reshape(w.shape[:-2] + (-1,))
        return h

    @cached_property
    def _bounds_list(self) -> list:
        """Bounds as (lo, hi, width, slack) floats, for the single-state path."""
        return [(lo, hi, hi - lo, 1e-9 * max(hi - lo, abs(lo), abs(hi), 1e-300))
                for lo, hi in self.bounds.tolist()]

    def _memberships_single(self, z: list) -> NDArray:
        """Float fast path of :meth:`memberships_from_premises` for one state."""
        h = [1.0]
        for (lo, hi, width, slack), v in zip(self._bounds_list, z):
            if not (lo - slack <= v <= hi + slack):
                self.weights(np.asarray(z))  # raises with the premise names
            w1 = min(max((v - lo) / width, 0.0), 1.0) if width > 0 else 0.5
            w0 = 1.0 - w1
            h = [a * b for a in h for b in (w0, w1)]
        return np.array(h)

    def memberships(self, x: ArrayLike) -> NDArray:
        """Memberships h_i(x) >= 0 with Σ h_i = 1, shape (..., r).

        Raises
        ------
        OutsideRegionError
            If ``x`` is outside :attr:`region` or its premises are outside
            their bounds.
        """
        x = np.asarray(x, dtype=float)
        if self.region is not None and not np.all(self.region.contains(x)):
            raise OutsideRegionError(
                f"state outside the region {self.region.name!r} of the T-S model")
        return self.memberships_from_premises(self.premises(x))

    def blend(self, x: ArrayLike) -> tuple[NDArray, NDArray]:
        """Σ h_i(x) A_i and Σ h_i(x) B_i, shapes (..., n, n) and (..., n, m)."""
        h = self.memberships(x)
        return (np.tensordot(h, self.A, axes=(-1, 0)),
                np.tensordot(h, self.B, axes=(-1, 0)))


def sector_model(
    premises: Callable[[NDArray], NDArray],
    bounds: ArrayLike,
    matrices: Callable[[NDArray], tuple[NDArray, NDArray]],
    names: Sequence[str] | None = None,
    region: Region | None = None,
) -> SectorModel:
    """Build the exact T-S model of x' = A(z) x + B(z) u by sector nonlinearity.

    Parameters
    ----------
    premises : callable
        x (..., n) -> z (..., p).
    bounds : array_like, shape (p, 2)
        [min, max] of each premise over the region of interest.
    matrices : callable
        z (..., p) -> (A (..., n, n), B (..., n, m)); must be affine in each
        premise separately (multi-affine), which product memberships
        interpolate exactly.
    names : sequence of str, optional
    region : Region, optional

    Returns
    -------
    SectorModel
        With 2^p rules; A_i = A(z_i) at the i-th vertex of the premise box.

    Raises
    ------
    ValueError
        If ``matrices`` is not multi-affine in z (checked at random points).

    Examples
    --------
    A pendulum θ'' = −(g/l) sin θ as x' = A(z) x with z = sin(θ)/θ:

    >>> import numpy as np
    >>> pend = sector_model(
    ...     premises=lambda x: np.sinc(np.asarray(x)[..., :1] / np.pi),
    ...     bounds=[[-0.2173, 1.0]],
    ...     matrices=lambda z: (np.stack([np.stack([0 * z[..., 0], 1 + 0 * z[..., 0]], -1),
    ...                                   np.stack([-9.81 * z[..., 0], 0 * z[..., 0]], -1)], -2),
    ...                         np.zeros(z.shape[:-1] + (2, 1)) + [[0.0], [1.0]]))
    >>> pend.rules
    2
    >>> x = np.array([1.0, 0.3])
    >>> A, _ = pend.blend(x)
    >>> bool(np.isclose((A @ x)[1], -9.81 * np.sin(1.0)))
    True
    """
    bounds = np.array(bounds, dtype=float)
    if bounds.ndim != 2 or bounds.shape[1] != 2:
        raise ValueError(f"bounds must have shape (p, 2), got {bounds.shape}")
    if np.any(bounds[:, 0] > bounds[:, 1]) or not np.all(np.isfinite(bounds)):
        raise ValueError("bounds must be finite with min <= max")
    p = len(bounds)
    names = tuple(names) if names is not None else tuple(f"z{j + 1}" for j in range(p))
    _check_affine(matrices, bounds)
    bits = _vertex_bits(p)
    zv = np.where(bits == 1, bounds[:, 1], bounds[:, 0])
    A, B = matrices(zv)
    return SectorModel(np.asarray(A, float), np.asarray(B, float), bounds,
                       premises, names, region)


def _check_affine(matrices, bounds, trials: int = 3) -> None:
    """Reject maps that are not affine in each premise (multi-affine).

    Product memberships interpolate a multi-affine map exactly, so affinity
    along each premise, the others fixed, is what sector nonlinearity needs.
    """
    rng = np.random.default_rng(12345)
    lo, hi = bounds[:, 0], bounds[:, 1]
    for _ in range(trials):
        base = rng.uniform(lo, hi)
        t = rng.uniform()
        for j in range(len(bounds)):
            za, zb = base.copy(), base.copy()
            za[j], zb[j] = rng.uniform(lo[j], hi[j]), rng.uniform(lo[j], hi[j])
            mid = [t * a + (1 - t) * b for a, b in zip(matrices(za), matrices(zb))]
            at = matrices(t * za + (1 - t) * zb)
            for m_mid, m_at in zip(mid, at):
                scale = 1.0 + np.abs(m_mid).max()
                if np.abs(np.asarray(m_mid) - np.asarray(m_at)).max() > 1e-9 * scale:
                    raise ValueError(
                        "matrices(z) is not affine in each premise; sector "
                        "nonlinearity needs A(z), B(z) multi-affine in the premises")


def affine_coefficients(matrices, p: int) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """(A0, dA/dz_k, B0, dB/dz_k) of an affine map z -> (A(z), B(z))."""
    A0, B0 = matrices(np.zeros(p))
    Ae, Be = matrices(np.eye(p))
    return A0, Ae - A0, B0, Be - B0


# --------------------------------------------------------------------------
# Bounds by global search (generic)
# --------------------------------------------------------------------------
def search_bounds(
    premises: Callable[[NDArray], NDArray],
    box: ArrayLike,
    grid: int = 21,
    starts: int = 4,
) -> NDArray:
    """Min and max of each premise over a box: dense grid, then local search.

    Parameters
    ----------
    premises : callable
        x (..., n) -> z (..., p), vectorised.
    box : array_like, shape (n, 2)
    grid : int
        Points per axis of the grid (odd counts include the centre).
    starts : int
        Best grid points refined by L-BFGS-B, per premise and direction.

    Returns
    -------
    ndarray, shape (p, 2)
    """
    box = np.asarray(box, dtype=float)
    axes = [np.linspace(lo, hi, grid) for lo, hi in box]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, len(box))
    z = premises(pts)
    out = np.stack([z.min(0), z.max(0)], -1)
    for j in range(z.shape[1]):
        for col, sign in ((0, 1.0), (1, -1.0)):
            order = np.argsort(sign * z[:, j])[:starts]
            for x0 in pts[order]:
                res = minimize(lambda x: sign * premises(x)[j], x0,
                               method="L-BFGS-B", bounds=box)
                value = premises(res.x)[j]
                out[j, col] = min(out[j, col], value) if col == 0 else max(out[j, col], value)
    return out


def grid_bounds(premises: Callable[[NDArray], NDArray], box: ArrayLike,
                grid: int | Sequence[int] = 21) -> NDArray:
    """Min and max of each premise over a plain grid of the box, shape (p, 2).

    A grid alone under-estimates bounds, and across a singularity it returns
    whatever the nearest grid point gives; see :func:`search_bounds`.
    """
    box = np.asarray(box, dtype=float)
    counts = [grid] * len(box) if np.isscalar(grid) else list(grid)
    axes = [np.linspace(lo, hi, n) for (lo, hi), n in zip(box, counts)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, len(box))
    z = premises(pts)
    return np.stack([z.min(0), z.max(0)], -1)


# --------------------------------------------------------------------------
# The arm: premise bounds by analysis
# --------------------------------------------------------------------------
def _tan_roots(limit: float) -> NDArray:
    """Positive stationary points of sin(x)/x (tan x = x) below ``limit``."""
    roots = []
    k = 1
    while k * np.pi < limit:
        roots.append(brentq(lambda v: np.tan(v) - v, k * np.pi + 1e-9, k * np.pi + np.pi / 2 - 1e-9))
        k += 1
    return np.array(roots)


def sinc_range(lo: ArrayLike, hi: ArrayLike) -> tuple[NDArray, NDArray]:
    """Exact [min, max] of sin(x)/x over [lo, hi] (vectorised).

    The extremes lie at an end point or at a stationary point inside: x = 0
    or a root of tan x = x.

    Examples
    --------
    >>> [round(float(v), 4) for v in sinc_range(-2 * np.pi, 2 * np.pi)]
    [-0.2172, 1.0]
    """
    lo, hi = np.broadcast_arrays(np.asarray(lo, float), np.asarray(hi, float))
    roots = _tan_roots(max(np.abs(lo).max(initial=0), np.abs(hi).max(initial=0)))
    cand = np.concatenate([[0.0], roots, -roots])
    sinc = dynamics.NUMPY_BACKEND.sinc
    inside = (cand >= lo[..., None]) & (cand <= hi[..., None])
    vals = np.where(inside, sinc(cand), np.nan)
    ends = np.stack([sinc(lo), sinc(hi)], -1)
    allv = np.concatenate([vals, ends], -1)
    return np.nanmin(allv, -1), np.nanmax(allv, -1)


def _product_range(a: tuple, b: tuple) -> tuple[NDArray, NDArray]:
    """Range of u v for independent u in [a0, a1], v in [b0, b1]."""
    prods = np.stack([a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]], -1)
    return prods.min(-1), prods.max(-1)


def _q2_profiles(q2: NDArray, params) -> dict[str, NDArray]:
    """Factors of z1…z11 that depend on q2 only."""
    a1, a2, a3, a4, a5 = lumped_coefficients(params)
    c, s = np.cos(q2), np.sin(q2)
    m11, m12 = a1 + 2 * a2 * c, a3 + a2 * c
    z11 = 1.0 / (m11 * a3 - m12 * m12)
    return {
        "z11": z11, "z10": c * z11, "z5": m12 * z11,
        "g1": a5 * (m12 - a3) * z11,          # z1 = g1 · sinc(q1 + q2)
        "g2": -a3 * a4 * z11,                 # z2 = g2 · sinc(q1)
        "g3": a2 * s * m12 * z11,             # z3 = g3 · dq1
        "g4": a2 * s * a3 * z11,              # z4 = g4 · dq2
        "g6": a5 * (m12 - m11) * z11,         # z6 = g6 · sinc(q1 + q2)
        "g7": a4 * m12 * z11,                 # z7 = g7 · sinc(q1)
        "g8": -m11 * a2 * s * z11,            # z8 = g8 · dq1
        "g9": a2 * s * m12 * z11,             # z9 = g9 · dq2
    }


def _refined_extremes(fun: Callable[[NDArray], NDArray], lo: float, hi: float,
                      n: int) -> tuple[float, float]:
    """Min and max of a 1-D function: dense grid, then bounded Brent search."""
    if hi == lo:
        v = float(fun(np.array([lo]))[0])
        return v, v
    t = np.linspace(lo, hi, n)
    f = fun(t)
    out = []
    for sign in (1.0, -1.0):
        k = int(np.argmin(sign * f))
        best = sign * f[k]
        a, b = t[max(k - 1, 0)], t[min(k + 1, n - 1)]
        if b > a:
            res = minimize_scalar(lambda v: sign * float(fun(np.array([v]))[0]),
                                  bounds=(a, b), method="bounded",
                                  options={"xatol": 1e-12})
            best = min(best, res.fun)
        out.append(sign * best)
    return out[0], out[1]


def premise_bounds(params, region: Region = PAPER_REGION, n: int = 20001) -> NDArray:
    """[min, max] of z1…z11 over ``region``, shape (11, 2), by analysis.

    Every premise is a function of q2 alone, or such a function times a
    factor that is independent of q2 given q1 (a rate, sinc q1) or whose
    range is known exactly at fixed q2 (sinc(q1 + q2), see
    :func:`sinc_range`). Each bound thus reduces to extremes of a function of
    q2, found on a grid of ``n`` points and refined by bounded Brent search.
    :func:`search_bounds` gives an independent 4-D cross-check.
    """
    box = region.box
    (q1lo, q1hi), (q2lo, q2hi), v1, v2 = box
    s1 = sinc_range(q1lo, q1hi)

    def prof(name):
        return lambda q2: _q2_profiles(q2, params)[name]

    def ext(fun):
        return _refined_extremes(fun, q2lo, q2hi, n)

    def times_sinc12(name, pick):
        def fun(q2):
            g = _q2_profiles(q2, params)[name]
            r = sinc_range(q1lo + q2, q1hi + q2)
            return _product_range((g, g), r)[pick]
        return fun

    out = np.empty((11, 2))
    for k, name in ((4, "z5"), (9, "z10"), (10, "z11")):
        out[k] = ext(prof(name))
    for k, name in ((0, "g1"), (5, "g6")):
        out[k] = (ext(times_sinc12(name, 0))[0], ext(times_sinc12(name, 1))[1])
    for k, name, other in ((1, "g2", s1), (6, "g7", s1), (2, "g3", v1),
                           (3, "g4", v2), (7, "g8", v1), (8, "g9", v2)):
        g = ext(prof(name))
        out[k] = _product_range(g, tuple(other))
    return out


# --------------------------------------------------------------------------
# The arm: exact and reduced T-S models
# --------------------------------------------------------------------------
#: 0-based indices of the premises kept by the paper (z5, z10, z11).
KEPT_PREMISES = (4, 9, 10)
#: 0-based indices of the premises the paper replaces by midpoint ± radius.
APPROXIMATED_PREMISES = (0, 1, 2, 3, 5, 6, 7, 8)


def _arm_functions(params):
    def premises(x):
        return dynamics.premise_variables(x, params)

    def matrices(z):
        return dynamics.state_matrices_from_premises(z, params)
    return premises, matrices


def full_model(params, region: Region = PAPER_REGION,
               bounds: ArrayLike | None = None) -> SectorModel:
    """The exact 2^11 = 2048-rule T-S model of the arm over ``region``."""
    premises, matrices = _arm_functions(params)
    bounds = premise_bounds(params, region) if bounds is None else bounds
    return sector_model(premises, bounds, matrices, dynamics.PREMISE_NAMES, region)


def reduced_model(params, region: Region = PAPER_REGION,
                  kept: Sequence[int] = KEPT_PREMISES,
                  uncertainty: str = "rigorous",
                  bounds: ArrayLike | None = None,
                  dependent: dict[int, dict[int, float]] | None = None) -> SectorModel:
    """A T-S model on the premises ``kept``; the others at midpoint ± radius.

    Parameters
    ----------
    params : RobotParams
    region : Region
    kept : sequence of int
        0-based premise indices kept as premises; the rest are frozen at the
        midpoints of their bounds (eq. 7).
    uncertainty : {"rigorous", "paper"}
        "rigorous": one channel per approximated premise,
        ΔA = Σ_k δ_k z_k,r ∂A/∂z_k, which covers A(x) − Σ h_i A_i exactly.
        "paper": eq. (21), H_a = [e3 e4], one scalar per row of W_a
        (only for the paper's choice of kept premises).
    bounds : array_like, optional
        Premise bounds; computed by :func:`premise_bounds` if omitted.
    dependent : dict, optional
        Premises that are exact linear functions of the kept ones,
        ``{k: {j: c_j}}`` meaning z_k = Σ_j c_j z_j; they are substituted
        exactly rather than approximated.

    Returns
    -------
    SectorModel
        With ``2^len(kept)`` rules, ``uncertainty`` set, and ``extra``
        holding ``midpoints`` and ``radii`` (11,).
    """
    premises, matrices = _arm_functions(params)
    bounds = premise_bounds(params, region) if bounds is None else np.asarray(bounds, float)
    kept = tuple(kept)
    dependent = dict(dependent or {})
    approx = tuple(k for k in range(11) if k not in kept and k not in dependent)
    mid, rad = _centre_radius(bounds)

    def kept_matrices(zk):
        zk = np.asarray(zk, float)
        z = np.broadcast_to(mid, zk.shape[:-1] + (11,)).copy()
        z[..., list(kept)] = zk
        for k, coef in dependent.items():
            z[..., k] = sum(c * zk[..., kept.index(j)] for j, c in coef.items())
        return matrices(z)

    model = sector_model(lambda x: premises(x)[..., list(kept)], bounds[list(kept)],
                         kept_matrices, [dynamics.PREMISE_NAMES[k] for k in kept], region)
    _, dA, _, dB = affine_coefficients(matrices, 11)
    if np.any(dB[list(approx)] != 0):
        raise ValueError("B(z) depends on an approximated premise; "
                         "this reduction supports uncertainty in A only")
    if uncertainty == "rigorous":
        unc = _rigorous_uncertainty(dA, rad, approx)
    elif uncertainty == "paper":
        if kept != KEPT_PREMISES:
            raise ValueError("the paper's eq. (21) form needs kept = (z5, z10, z11)")
        unc = _paper_uncertainty(rad)
    else:
        raise ValueError(f"uncertainty must be 'rigorous' or 'paper', got {uncertainty!r}")
    return _with_uncertainty(model, params, bounds, kept, approx, unc)


def coupled_reduced_model(params, region: Region = PAPER_REGION,
                          bounds: ArrayLike | None = None) -> SectorModel:
    """A 4-rule model on (z10, z11), with z5 = a3 z11 + a2 z10 substituted.

    z5 is an exact linear function of z10 and z11, so keeping it as a third
    premise only adds vertices the arm cannot reach. B stays exact; the
    other eight premises carry the rigorous uncertainty.
    """
    _, a2, a3, _, _ = lumped_coefficients(params)
    return reduced_model(params, region, kept=(9, 10), uncertainty="rigorous",
                         bounds=bounds, dependent={4: {9: a2, 10: a3}})


def trapezoid_model(params, region: Region = PAPER_REGION,
                    bounds: ArrayLike | None = None) -> SectorModel:
    """A 4-rule model whose (z10, z11) polytope hugs the reachable curve.

    On the arm, z5 = a3 z11 + a2 z10 and (z10, z11) lies on the convex curve
    z11 = (1 + sqrt(1 + 4 D a2² z10²)) / (2 D), D = a3 (a1 − a3). The curve
    lies in the trapezoid bounded by z11 = z11,min (its tangent at q2 = 0),
    the chord z11 = z11,max and the tangents at its two ends. With the
    premises ζ1 = z11 and ζ2 = z10 / w(z11) ∈ [−1, 1], w the trapezoid's
    half-width, A and B are bilinear in (ζ1, ζ2), and the four vertices all
    have positive definite input blocks (|z10| < z11 √D / a2 there).

    Requires the region's q2 range to be [−π, π], so that the curve runs
    from cos q2 = −1 to 1. The other eight premises carry the rigorous
    uncertainty.
    """
    box = region.box
    if not np.allclose(box[1], [-np.pi, np.pi]):
        raise ValueError("trapezoid_model needs the q2 range [-pi, pi]")
    a1, a2, a3, _, _ = lumped_coefficients(params)
    premises, matrices = _arm_functions(params)
    bounds = premise_bounds(params, region) if bounds is None else np.asarray(bounds, float)
    z11lo, z11hi = bounds[10]
    z10hi = bounds[9, 1]
    D = a3 * (a1 - a3)
    k = 4 * D * a2**2
    slope = k * z10hi / (2 * D * np.sqrt(1 + k * z10hi**2))   # dz11/dz10 at the end
    base = z10hi - (z11hi - z11lo) / slope                   # half-width at z11,min
    if not 0 < base < z11lo * np.sqrt(D) / a2:
        raise ValueError("trapezoid construction failed for these parameters")

    def half_width(z11):
        return base + (z11 - z11lo) * (z10hi - base) / (z11hi - z11lo)

    mid, rad = _centre_radius(bounds)

    def zeta(x):
        z = premises(x)
        if z.ndim == 1:
            return np.array([z[10], z[9] / half_width(z[10])])
        return np.stack([z[..., 10], z[..., 9] / half_width(z[..., 10])], -1)

    def zeta_matrices(zt):
        zt = np.asarray(zt, float)
        z = np.broadcast_to(mid, zt.shape[:-1] + (11,)).copy()
        z[..., 10] = zt[..., 0]
        z[..., 9] = zt[..., 1] * half_width(zt[..., 0])
        z[..., 4] = a3 * z[..., 10] + a2 * z[..., 9]
        return matrices(z)

    model = sector_model(zeta, [[z11lo, z11hi], [-1.0, 1.0]], zeta_matrices,
                         ("z11", "zeta"), region)
    approx = tuple(k for k in range(11) if k not in (4, 9, 10))
    _, dA, _, _ = affine_coefficients(matrices, 11)
    unc = _rigorous_uncertainty(dA, rad, approx)
    return _with_uncertainty(model, params, bounds, (9, 10), approx, unc,
                             half_width=half_width)


def paper_reduced_model(params, region: Region = PAPER_REGION,
                        uncertainty: str = "paper",
                        bounds: ArrayLike | None = None) -> SectorModel:
    """The paper's 8-rule model: premises z5, z10, z11, Table 2 vertex order."""
    return reduced_model(params, region, KEPT_PREMISES, uncertainty, bounds)


def _centre_radius(bounds: NDArray) -> tuple[NDArray, NDArray]:
    """Midpoints z_m and radii z_r of the premise bounds (eq. 7)."""
    return bounds.mean(1), (bounds[:, 1] - bounds[:, 0]) / 2


def _with_uncertainty(model: SectorModel, params, bounds, kept, approx, unc,
                      **more) -> SectorModel:
    """``model`` with its uncertainty and the data :func:`coverage` needs."""
    mid, rad = _centre_radius(bounds)
    extra = {"midpoints": mid, "radii": rad, "kept": tuple(kept), "approximated": approx,
             "full_bounds": bounds, "exact": lambda x: dynamics.state_matrices(x, params),
             **more}
    return SectorModel(model.A, model.B, model.bounds, model.premises, model.names,
                       model.region, unc, extra)


def _rigorous_uncertainty(dA: NDArray, rad: NDArray, approx: Sequence[int]) -> NormBounded:
    cols, rows, labels = [], [], []
    for k in approx:
        E = dA[k] * rad[k]
        if not np.any(E):
            continue
        U, sv, Vt = np.linalg.svd(E)
        for i in np.nonzero(sv > 1e-14 * sv[0])[0]:
            cols.append(U[:, i])
            rows.append(sv[i] * Vt[i])
            labels.append(dynamics.PREMISE_NAMES[k])
    return NormBounded(np.array(cols).T, np.array(rows), tuple(labels))


def _paper_uncertainty(rad: NDArray) -> NormBounded:
    z1r, z2r, z3r, z4r, _, z6r, z7r, z8r, z9r, _, _ = rad
    H = np.zeros((4, 2))
    H[2, 0] = H[3, 1] = 1.0
    W = np.array([[z1r + z2r, z1r, z3r + 2 * z4r, z4r],
                  [z6r + z7r, z6r, z8r - 2 * z9r, -z9r]])
    return NormBounded(H, W, ("row 3", "row 4"))


def uncertainty_residual(model: SectorModel, x: ArrayLike) -> NDArray:
    """The true ΔA(x) = A(x) − Σ h_i(x) A_i of a reduced model, shape (..., n, n)."""
    A_true, _ = model.extra["exact"](x)
    A_blend, _ = model.blend(x)
    return A_true - A_blend


def coverage(model: SectorModel, x: ArrayLike, tol: float = 1e-9) -> dict[str, NDArray]:
    """Does the model's uncertainty description cover ΔA(x)?

    Returns
    -------
    dict
        ``delta`` (..., q): the least-squares channel values; ``residual``
        (...,): the part of ΔA(x) the description cannot represent;
        ``covered`` (...,): residual <= tol·(1 + |ΔA|) and max |δ| <= 1 + tol.
    """
    dA = uncertainty_residual(model, x)
    delta, residual = model._unc().fit(dA)
    scale = 1.0 + np.linalg.norm(dA.reshape(dA.shape[:-2] + (-1,)), axis=-1)
    covered = (residual <= tol * scale) & (np.abs(delta).max(-1) <= 1 + tol)
    return {"delta": delta, "residual": residual, "covered": covered}


def membership_pairing(model: SectorModel, table: Sequence[Sequence[int]],
                       weight_of_min: Sequence[int]) -> dict[str, object]:
    """Check a printed membership table against the model's vertex order.

    Parameters
    ----------
    model : SectorModel
    table : sequence of r tuples
        For rule i, the printed weight index of each premise (Table 3 gives
        h1 = w50 w101 w111 as (0, 1, 1)).
    weight_of_min : sequence of int
        For each premise, which printed index (0 or 1) is the grade of its
        minimum, i.e. (z_max − z)/(z_max − z_min).

    Returns
    -------
    dict
        ``pairs_with``: the 0-based vertex each printed h_i really weights;
        ``consistent``: whether h_i pairs with vertex i for every i, which is
        what Σ h_i z_vertex(i) = z needs.
    """
    table = np.asarray(table, int)
    w_min = np.asarray(weight_of_min, int)
    bits = np.where(table == w_min, 0, 1)            # 0 -> min, 1 -> max
    p = table.shape[1]
    index = bits @ (2 ** np.arange(p - 1, -1, -1))
    return {"pairs_with": index, "consistent": bool(np.all(index == np.arange(len(table))))}


def vertex_properties(model: SectorModel) -> list[dict[str, object]]:
    """Controllability and input-matrix properties of each vertex system.

    For each (A_i, B_i): the rank of [B, AB, …, A^{n-1}B], and the
    eigenvalues of the lower 2×2 block of B_i, which for the arm should be
    M(q)^-1 and hence symmetric positive definite.
    """
    out = []
    n = model.A.shape[1]
    for i, (A, B) in enumerate(zip(model.A, model.B), start=1):
        blocks = [B]
        for _ in range(n - 1):
            blocks.append(A @ blocks[-1])
        ctrb = np.hstack(blocks)
        lower = B[-B.shape[1]:, :]
        eig = np.linalg.eigvals(lower)
        out.append({
            "rule": i,
            "premises": dict(zip(model.names, model.vertex_premises[i - 1])),
            "ctrb_rank": int(np.linalg.matrix_rank(ctrb)),
            "ctrb_cond": float(np.linalg.cond(ctrb)),
            "b_eigenvalues": eig,
            "b_symmetric": bool(np.allclose(lower, lower.T)),
            "b_positive_definite": bool(np.allclose(lower, lower.T)
                                        and np.all(np.linalg.eigvalsh(lower) > 0)),
        })
    return out
