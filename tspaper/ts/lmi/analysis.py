"""Stability and performance analysis of a T-S system with given gains.

Holds :func:`common_lyapunov` (a common quadratic Lyapunov function of the
open loop, or of the PDC closed loop with given gains, with a decay rate
and any relaxation and constraint) and :func:`l2_gain` (the least L2 gain
from a disturbance to an output it certifies). Both compile a
:class:`~tspaper.ts.lmi.synthesis.PDCProblem` with ``gains=`` fixed, so the
re-check, the diagnosis and the solver fallback are those of synthesis.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..sector import SectorModel
from .performance import L2Gain
from .synthesis import PDCDesign, PDCProblem

__all__ = ["common_lyapunov", "l2_gain", "L2GainBound"]


def _closed_loop_system(system, gains):
    """Return (vertex pairs or model, gains) for PDCProblem; open loop gets B = 0."""
    if isinstance(system, SectorModel):
        if gains is None:
            raise ValueError(
                "a SectorModel needs its gains; for the open loop give the "
                "matrices A_i (model.vertices() pairs' first entries)"
            )
        return system, gains
    items = list(system)
    if not items:
        raise ValueError("no vertex systems: give at least one A_i or (A_i, B_i)")
    first = items[0]
    if isinstance(first, tuple | list) and len(first) == 2 and np.ndim(first[0]) == 2:
        pairs = [tuple(p) for p in items]
    else:
        if gains is not None:
            raise ValueError(
                "gains need the input matrices: give pairs (A_i, B_i), not A_i alone"
            )
        pairs = []
        for i, A in enumerate(items, start=1):
            a = np.asarray(A)
            if a.ndim != 2:
                raise ValueError(
                    f"vertex {i}: expected a square matrix A_i or a pair "
                    f"(A_i, B_i), got shape {a.shape}"
                )
            pairs.append((A, np.zeros((a.shape[0], 1))))
    if gains is None:  # open loop: u has no effect
        n = np.shape(pairs[0][0])[0]
        pairs = [(A, np.zeros((n, 1))) for A, _ in pairs]
        gains = np.zeros((len(pairs), 1, n))
    return pairs, gains


def common_lyapunov(
    system,
    gains: ArrayLike | None = None,
    *,
    alpha: float = 0.0,
    relaxation: str = "wtg",
    constraints: Sequence = (),
    uncertainty=None,
    time: str = "continuous",
    solver: str = "CLARABEL",
    solver_options: Mapping[str, Any] | None = None,
    fallback: bool = True,
    diagnose: bool = True,
) -> PDCDesign:
    """Find P = X⁻¹ ≻ 0 with V = xᵀPx decaying at rate α along the T-S system.

    Open loop (``gains`` None): A_iᵀP + PA_i + 2αP ≺ 0 for every rule (in
    discrete time A_iᵀPA_i ≺ e^{−2α}P), the classic common quadratic
    Lyapunov function. Closed loop: the PDC double sum with
    A_i − B_i F_j, relaxed by ``relaxation``. X ⪰ I normalises the scale.

    Parameters
    ----------
    system : sequence of A_i, sequence of (A_i, B_i), or SectorModel
    gains : array_like (r, m, n), optional
        The PDC gains F_j; needs the input matrices.
    alpha : float
    relaxation, constraints, uncertainty, time, solver, solver_options
        As for :class:`~tspaper.ts.lmi.synthesis.PDCProblem`.
    fallback : bool
        Retry a numerical failure with the other installed solver.
    diagnose : bool
        On failure, tell infeasibility from a numerical failure (phase one).

    Returns
    -------
    PDCDesign
        ``lyapunov`` is P, ``F`` the gains (zero for the open loop).

    Raises
    ------
    InfeasibleLMI
        No common quadratic Lyapunov function (for this relaxation).
    LMINumericalError

    Examples
    --------
    >>> import numpy as np
    >>> A1 = np.array([[-1.0, 1.0], [0.0, -1.0]]); A2 = A1.T
    >>> d = common_lyapunov([A1, A2], alpha=0.1)
    >>> bool(np.all(np.linalg.eigvalsh(A1.T @ d.lyapunov + d.lyapunov @ A1) < 0))
    True
    """
    pairs, gains = _closed_loop_system(system, gains)
    prob = PDCProblem(
        pairs,
        gains=gains,
        relaxation=relaxation,
        constraints=constraints,
        uncertainty=uncertainty,
        time=time,
        solver=solver,
        solver_options=solver_options,
        objective="feasibility",
    )
    return prob.solve(alpha, diagnose=diagnose, fallback=fallback)


@dataclass(frozen=True)
class L2GainBound:
    """Result of :func:`l2_gain`: ‖z‖₂ <= gamma ‖w‖₂ from x(0) = 0.

    Attributes
    ----------
    gamma : float
        The certified bound (the least the LMIs allow, to the solver's
        accuracy and the strict margin).
    design : PDCDesign
        The certificate; ``lyapunov`` is P of V = xᵀPx.
    """

    gamma: float
    design: PDCDesign


def l2_gain(
    system,
    gains: ArrayLike | None,
    Bw: ArrayLike,
    C: ArrayLike,
    *,
    D: ArrayLike | None = None,
    Dw: ArrayLike | None = None,
    alpha: float = 0.0,
    relaxation: str = "wtg",
    constraints: Sequence = (),
    uncertainty=None,
    time: str = "continuous",
    solver: str = "CLARABEL",
    solver_options: Mapping[str, Any] | None = None,
) -> L2GainBound:
    """Least certified L2 gain from w to z = C x + D u + Dw w of the closed loop.

    The closed loop x' = Σ h_i h_j (A_i − B_i F_j) x + Σ h_i Bw_i w with the
    given gains (or the open loop with ``gains=None``). The bound is that of
    :class:`~tspaper.ts.lmi.performance.L2Gain` with γ minimised: exact (the
    H∞ norm) for one rule, an upper bound of the worst case over every
    membership history for several. For a disturbance with ‖w(t)‖ <= w̄ the
    ISS-type bound on the peak of z follows from the invariant ellipsoid
    instead; this is the energy-to-energy gain.

    Parameters
    ----------
    system : sequence of (A_i, B_i), sequence of A_i, or SectorModel
    gains : array_like (r, m, n) or None
    Bw, C, D, Dw
        As for :class:`~tspaper.ts.lmi.performance.L2Gain` (one matrix, or
        one per rule).

    Returns
    -------
    L2GainBound

    Raises
    ------
    InfeasibleLMI
        The closed loop has no common quadratic certificate of a finite gain.

    Examples
    --------
    >>> import numpy as np
    >>> A = np.array([[-1.0]]); B = np.array([[1.0]])
    >>> round(l2_gain([(A, B)], [[[0.0]]], Bw=[[1.0]], C=[[1.0]]).gamma, 3)
    1.0
    """
    pairs, gains = _closed_loop_system(system, gains)
    prob = PDCProblem(
        pairs,
        gains=gains,
        relaxation=relaxation,
        constraints=tuple(constraints) + (L2Gain(Bw, C, D, Dw, None),),
        uncertainty=uncertainty,
        time=time,
        solver=solver,
        solver_options=solver_options,
        objective="l2_gain",
    )
    design = prob.solve(alpha, fallback=True)
    return L2GainBound(float(design.slack["l2_gain"]), design)
