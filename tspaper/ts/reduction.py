"""Reduced T-S models: some premises kept, the others frozen with a rigorous bound.

Holds :class:`ReducedModel` and :func:`reduce_premises`; the frozen
premises become the norm-bounded uncertainty of
:func:`tspaper.ts.uncertainty.frozen_premise_uncertainty`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .region import Region
from .sector import SectorModel, affine_coefficients, sector_model
from .uncertainty import frozen_premise_uncertainty

__all__ = [
    "ReducedModel",
    "reduce_premises",
    "attach_frozen_uncertainty",
    "centre_radius",
]

Matrices = Callable[[NDArray], tuple[NDArray, NDArray]]


def centre_radius(bounds: ArrayLike) -> tuple[NDArray, NDArray]:
    """Midpoints z_m and radii z_r of premise bounds, shape (p,) each."""
    bounds = np.asarray(bounds, float)
    return bounds.mean(1), (bounds[:, 1] - bounds[:, 0]) / 2


@dataclass(frozen=True, kw_only=True)
class ReducedModel(SectorModel):
    """A :class:`~tspaper.ts.sector.SectorModel` on a subset of premises, plus what it leaves out.

    Attributes
    ----------
    exact : callable
        x (..., n) -> (A(x), B(x)), the system the model approximates; used
        by :func:`tspaper.ts.uncertainty.coverage` and the frozen-matrix check.
    all_names : tuple of str
        Names of every premise of the exact model.
    full_bounds : ndarray (p, 2)
        Bounds of every premise.
    midpoints, radii : ndarray (p,)
        Centre and half-width of every premise's bounds.
    kept : tuple of str
        Premises represented exactly (kept as premises or substituted).
    frozen : tuple of str
        Premises frozen at their midpoints and covered by ``uncertainty``.
    """

    exact: Matrices
    all_names: tuple
    full_bounds: NDArray
    midpoints: NDArray
    radii: NDArray
    kept: tuple
    frozen: tuple


def _indices(names: Sequence[str], wanted: Sequence[str], what: str) -> list[int]:
    unknown = [w for w in wanted if w not in names]
    if unknown:
        raise ValueError(
            f"{what}: unknown premise name(s) {unknown}; known: {list(names)}"
        )
    return [list(names).index(w) for w in wanted]


def attach_frozen_uncertainty(
    model: SectorModel,
    *,
    matrices: Matrices,
    bounds: ArrayLike,
    names: Sequence[str],
    kept: Sequence[str],
    exact: Matrices | None = None,
    premises: Callable[[NDArray], NDArray] | None = None,
) -> ReducedModel:
    """Turn ``model`` into a :class:`ReducedModel` whose uncertainty covers the frozen premises.

    ``model`` must freeze every premise not in ``kept`` at its midpoint, and
    ``matrices`` (the full z -> (A, B)) must be affine in those premises
    and leave B independent of them; both are checked.

    Parameters
    ----------
    model : SectorModel
        Built on the kept premises (or on functions of them).
    matrices : callable
        The exact model's z (..., p) -> (A, B).
    bounds : array_like (p, 2)
        Bounds of every premise.
    names : sequence of str
        Names of every premise.
    kept : sequence of str
        Premises the model represents exactly.
    exact : callable, optional
        x -> (A(x), B(x)); by default ``matrices(premises(x))``.
    premises : callable, optional
        x -> z, all p premises; needed when ``exact`` is omitted.

    Raises
    ------
    ValueError
        If a name is unknown, A is not affine in the frozen premises, or B
        depends on one of them.
    """
    bounds = np.asarray(bounds, float)
    names = tuple(names)
    kept_idx = _indices(names, kept, "kept")
    frozen_idx = [k for k in range(len(names)) if k not in kept_idx]
    mid, rad = centre_radius(bounds)
    A0, dA, _, dB = affine_coefficients(matrices, len(names))
    if np.any(dB[frozen_idx] != 0):
        bad = [names[k] for k in frozen_idx if np.any(dB[k] != 0)]
        raise ValueError(
            f"B(z) depends on the frozen premise(s) {bad}; freeze only "
            "premises that enter A (uncertainty in A only)"
        )
    _check_affine_in(matrices, bounds, frozen_idx, A0, dA, names)
    if exact is None:
        if premises is None:
            raise ValueError("give exact, or premises to build it")
        exact = lambda x: matrices(premises(x))  # noqa: E731
    unc = frozen_premise_uncertainty(
        dA[frozen_idx], rad[frozen_idx], [names[k] for k in frozen_idx]
    )
    return ReducedModel(
        model.A,
        model.B,
        model.bounds,
        model.premises,
        model.names,
        model.region,
        unc,
        exact=exact,
        all_names=names,
        full_bounds=bounds,
        midpoints=mid,
        radii=rad,
        kept=tuple(kept),
        frozen=tuple(names[k] for k in frozen_idx),
    )


def _check_affine_in(
    matrices, bounds, frozen_idx, A0, dA, names, trials: int = 4
) -> None:
    """A(z) − A(z') = Σ_k (z_k − z'_k) ∂A/∂z_k when z, z' differ in frozen premises."""
    rng = np.random.default_rng(2024)
    lo, hi = bounds[:, 0], bounds[:, 1]
    for _ in range(trials):
        z = rng.uniform(lo, hi)
        z2 = z.copy()
        z2[frozen_idx] = rng.uniform(lo[frozen_idx], hi[frozen_idx])
        lhs = matrices(z2)[0] - matrices(z)[0]
        rhs = np.tensordot(z2 - z, dA, axes=(0, 0))
        if np.abs(lhs - rhs).max() > 1e-9 * (1 + np.abs(A0).max() + np.abs(lhs).max()):
            raise ValueError(
                "A(z) is not affine in the frozen premises "
                f"{[names[k] for k in frozen_idx]}; the frozen-premise "
                "bound would not cover the model"
            )


def reduce_premises(
    premises: Callable[[NDArray], NDArray],
    bounds: ArrayLike,
    matrices: Matrices,
    names: Sequence[str],
    kept: Sequence[str],
    *,
    dependent: Mapping[str, Mapping[str, float]] | None = None,
    region: Region | None = None,
    exact: Matrices | None = None,
) -> ReducedModel:
    """Return a T-S model on the premises ``kept``; the others at midpoint ± radius.

    Parameters
    ----------
    premises : callable
        x (..., n) -> z (..., p), every premise.
    bounds : array_like (p, 2)
    matrices : callable
        z (..., p) -> (A, B), multi-affine in z and affine in the frozen premises.
    names : sequence of str
        The p premise names.
    kept : sequence of str
        Premises kept as premises: the model has 2^len(kept) rules.
    dependent : mapping, optional
        Premises that are exact linear functions of the kept ones,
        ``{"z5": {"z10": a, "z11": b}}`` meaning z5 = a z10 + b z11; they are
        substituted exactly, not frozen.
    region : Region, optional
    exact : callable, optional
        x -> (A(x), B(x)); by default ``matrices(premises(x))``.

    Returns
    -------
    ReducedModel

    Examples
    --------
    x' = −(1 + z1) x + z2 x with z1 = sin² x, z2 = cos x / 10 on |x| <= 1,
    keeping z1 and freezing z2:

    >>> import numpy as np
    >>> prem = lambda x: np.stack([np.sin(x[..., 0])**2, np.cos(x[..., 0]) / 10], -1)
    >>> mats = lambda z: ((-1 - z[..., :1] + z[..., 1:])[..., None],
    ...                   np.ones(z.shape[:-1] + (1, 1)))
    >>> red = reduce_premises(prem, [[0, np.sin(1)**2], [np.cos(1) / 10, 0.1]], mats,
    ...                       ("z1", "z2"), kept=("z1",))
    >>> red.rules, red.frozen, red.uncertainty.channels
    (2, ('z2',), 1)
    """
    bounds = np.asarray(bounds, float)
    names = tuple(names)
    kept = tuple(kept)
    dependent = {k: dict(v) for k, v in (dependent or {}).items()}
    kept_idx = _indices(names, kept, "kept")
    dep_idx = _indices(names, list(dependent), "dependent")
    for k, coef in dependent.items():
        _indices(kept, list(coef), f"dependent[{k!r}] (must use kept premises)")
    if set(kept_idx) & set(dep_idx):
        raise ValueError("a premise cannot be both kept and dependent")
    mid, _ = centre_radius(bounds)

    def kept_matrices(zk):
        zk = np.asarray(zk, float)
        z = np.broadcast_to(mid, zk.shape[:-1] + (len(names),)).copy()
        z[..., kept_idx] = zk
        for k, coef in dependent.items():
            z[..., names.index(k)] = sum(
                c * zk[..., kept.index(j)] for j, c in coef.items()
            )
        return matrices(z)

    model = sector_model(
        lambda x: premises(x)[..., kept_idx],
        bounds[kept_idx],
        kept_matrices,
        kept,
        region,
    )
    return attach_frozen_uncertainty(
        model,
        matrices=matrices,
        bounds=bounds,
        names=names,
        kept=kept + tuple(dependent),
        exact=exact,
        premises=premises,
    )
