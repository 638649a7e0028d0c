"""Integral action for T-S models: augment the state with integrals of outputs.

Holds :func:`augment_integral`. The augmented model is an ordinary
:class:`~tspaper.ts.sector.SectorModel` (or
:class:`~tspaper.ts.reduction.ReducedModel`), so the PDC synthesis of
:mod:`tspaper.ts.lmi` designs integral action without knowing about it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import fields, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .region import OutsideRegionError, Region
from .sector import SectorModel
from .uncertainty import NormBounded

__all__ = ["augment_integral", "output_matrix", "augment_matrices"]


def output_matrix(outputs: ArrayLike | Sequence[int], n: int) -> NDArray:
    """Return the output matrix C (p, n) of ``outputs``: a matrix, or state indices.

    Raises
    ------
    ValueError
        If the matrix has the wrong width, an index is out of range, or no
        output is given.
    """
    arr = np.asarray(outputs)
    if arr.ndim == 2:
        C = np.asarray(outputs, float)
        if C.shape[1] != n or C.shape[0] == 0:
            raise ValueError(f"output matrix must have shape (p, {n}), got {C.shape}")
        if not np.all(np.isfinite(C)):
            raise ValueError("output matrix must be finite")
        return C
    idx = np.atleast_1d(arr)
    if idx.size == 0 or idx.ndim != 1 or not np.issubdtype(idx.dtype, np.integer):
        raise ValueError("outputs must be a (p, n) matrix or a sequence of indices")
    if np.any((idx < 0) | (idx >= n)):
        raise ValueError(f"output indices must lie in [0, {n}), got {idx.tolist()}")
    return np.eye(n)[idx]


def augment_matrices(
    A: ArrayLike, B: ArrayLike, C: ArrayLike
) -> tuple[NDArray, NDArray]:
    """A_aug = [[0, C], [0, A]] and B_aug = [0; B] on the state (∫y, x), batched.

    Parameters
    ----------
    A : array_like (..., n, n)
    B : array_like (..., n, m)
    C : array_like (p, n)

    Examples
    --------
    >>> Aa, Ba = augment_matrices([[[-1.0]]], [[[2.0]]], [[1.0]])
    >>> Aa[0].tolist(), Ba[0].tolist()
    ([[0.0, 1.0], [0.0, -1.0]], [[0.0], [2.0]])
    """
    A, B, C = (np.asarray(v, float) for v in (A, B, C))
    p, n = C.shape
    lead = A.shape[:-2]
    Aa = np.zeros(lead + (p + n, p + n))
    Aa[..., :p, p:] = C
    Aa[..., p:, p:] = A
    Ba = np.zeros(lead + (p + n, B.shape[-1]))
    Ba[..., p:, :] = B
    return Aa, Ba


def _augment_uncertainty(unc: NormBounded | None, p: int) -> NormBounded | None:
    """H_aug = [0; H], W_aug = [0, W]: the uncertainty acts on the x part only."""
    if unc is None:
        return None
    q = unc.channels
    H = np.vstack([np.zeros((p, q)), unc.H])
    W = np.hstack([np.zeros((q, p)), unc.W])
    return NormBounded(H, W, unc.labels)


def augment_integral(
    model: SectorModel,
    outputs: ArrayLike | Sequence[int],
    integral_limits: ArrayLike | None = None,
) -> SectorModel:
    r"""Augment a T-S model with the integrals of the outputs y = C x.

    The augmented state is ξ = (∫y, x), with

    .. math::

        \dot\xi = \sum_i h_i(x) \left(
        \begin{bmatrix} 0 & C \\ 0 & A_i \end{bmatrix} \xi
        + \begin{bmatrix} 0 \\ B_i \end{bmatrix} u \right)
        + \begin{bmatrix} 0 \\ H \end{bmatrix} \Delta
        \begin{bmatrix} 0 & W \end{bmatrix} \xi .

    The premises are read from the x part, so the memberships are those of
    the original model; a PDC law u = −Σ h_i F_i ξ then has integral action
    on y, and any constant disturbance that enters through the B_i and
    leaves an equilibrium is rejected at the output (ẏ-integral at rest
    means y = 0). The uncertainty (H, W) is padded with zeros.

    Parameters
    ----------
    model : SectorModel
        Also a :class:`~tspaper.ts.reduction.ReducedModel`: its ``exact``
        map is augmented likewise, and its other fields are kept.
    outputs : array_like (p, n) or sequence of int
        The output matrix C, or the indices of the states integrated.
    integral_limits : array_like (p,), optional
        Bounds |∫y_k| <= l_k for the augmented region. Without them the
        augmented model has no region, but its memberships still refuse
        states whose x part lies outside the original region (the premises
        never depend on the integrals).

    Returns
    -------
    SectorModel
        Of the same class as ``model``, with n + p states.

    Raises
    ------
    ValueError
        On a bad output matrix or bad limits.

    Examples
    --------
    A first-order plant x' = −x + u, integrating y = x:

    >>> import numpy as np
    >>> from tspaper.ts import sector_model
    >>> plant = sector_model(lambda x: np.zeros(np.shape(x)[:-1] + (1,)), [[0, 1]],
    ...                      lambda z: (-np.ones(z.shape[:-1] + (1, 1)),
    ...                                 np.ones(z.shape[:-1] + (1, 1))))
    >>> aug = augment_integral(plant, [0])
    >>> aug.states, aug.A[0].tolist()
    (2, [[0.0, 1.0], [0.0, -1.0]])
    """
    n = model.states
    C = output_matrix(outputs, n)
    p = len(C)
    A, B = augment_matrices(model.A, model.B, C)
    base_region = model.region
    if integral_limits is not None:
        lim = np.asarray(integral_limits, float)
        if lim.shape != (p,) or np.any(lim <= 0) or not np.all(np.isfinite(lim)):
            raise ValueError(f"integral_limits must be {p} positive finite numbers")
        if base_region is None:
            raise ValueError("integral_limits need a model with a region")
        box = np.vstack([np.stack([-lim, lim], -1), base_region.box])
        region = Region(box, name=f"{base_region.name} + integral")
    else:
        region = None
    inner = model.premises

    def premises(xi):
        x = np.asarray(xi, float)[..., p:]
        if (
            region is None
            and base_region is not None
            and not np.all(base_region.contains(x))
        ):
            raise OutsideRegionError(
                f"state outside the region {base_region.name!r} of the T-S model"
            )
        return inner(x)

    changes = {
        "A": A,
        "B": B,
        "premises": premises,
        "region": region,
        "uncertainty": _augment_uncertainty(model.uncertainty, p),
    }
    if "exact" in {f.name for f in fields(model)}:
        exact = model.exact

        def exact_aug(xi):
            Ax, Bx = exact(np.asarray(xi, float)[..., p:])
            return augment_matrices(Ax, Bx, C)

        changes["exact"] = exact_aug
    return replace(model, **changes)
