"""Composable constraints of a PDC design: pole regions, input and output bounds, ellipsoids.

Each constraint turns into blocks that must be negative (semi)definite,
given the decision variables; :mod:`tspaper.ts.lmi.synthesis` adds them to
the decay-rate conditions. With X the LMI variable, the guaranteed set is
the ellipsoid E = {x : xᵀ X⁻¹ x <= 1}.

Adding a constraint means adding one class with ``blocks(ctx)``; nothing
else changes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..region import Region
from .blocks import cone_family, disk_family

__all__ = [
    "Constraint",
    "DiskPoles",
    "ConicSector",
    "InputBound",
    "GainBound",
    "OutputBound",
    "ContainsPoints",
    "ContainsBox",
    "InsideBox",
]


class Constraint:
    """Base class. Subclasses set ``homogeneous`` and implement ``blocks``.

    ``homogeneous`` is True when the constraint is invariant under scaling
    (X, M, Γ) by t > 0; only then may the synthesis normalise X ⪰ I.
    ``strict`` says whether its blocks need a strict margin (stability-type
    conditions) or may touch zero (bounds).
    """

    homogeneous: bool = False
    strict: bool = False

    def blocks(self, ctx: Any) -> dict[str, Any]:  # pragma: no cover - interface
        """Return the constraint's blocks, by name, in the variables of ``ctx``.

        Parameters
        ----------
        ctx : object
            The context of :func:`tspaper.ts.lmi.synthesis.constraint_blocks`:
            the vertex systems ``A`` and ``B``, the decision variables
            ``vars`` (:class:`~tspaper.ts.lmi.blocks.Vars`), the backend
            ``ops``, the ``relaxation``, ``time`` and the sizes ``n`` and ``m``.

        Returns
        -------
        dict of str to matrix expression
            Blocks whose symmetric parts must be negative definite if
            ``strict`` is True, negative semidefinite otherwise.
        """
        raise NotImplementedError

    def bind(self, values: dict) -> Constraint:
        """Return the constraint with the values of its parameters substituted."""
        return self

    def bound_blocks(self, ctx: Any) -> dict[str, Any]:
        """Return blocks that must be negative semidefinite whatever ``strict`` is.

        None by default; a strict constraint with a bound (as
        :class:`~tspaper.ts.lmi.performance.GuaranteedCost` with ``x0``)
        returns it here.
        """
        return {}


@dataclass(frozen=True)
class DiskPoles(Constraint):
    """Poles of every blended closed loop in the disk |λ − centre| < radius.

    Chilali & Gahinet (1996), IEEE TAC 41(3):358-367: the LMI region
    {λ : [[−ρ, λ − c], [λ̄ − c, −ρ]] ≺ 0}. For PDC, the pair blocks
    [[−ρX, G_ij − cX], [(G_ij − cX)ᵀ, −ρX]], G_ij = A_i X − B_i M_j, are
    relaxed as the Lyapunov ones, which places the poles of
    Σ h_i h_j (A_i − B_i F_j) in the disk for every fixed h. In continuous
    time, a disk of centre −ρ and radius ρ bounds |λ| <= 2ρ, which keeps
    ω h small at a sampling period h. It constrains the nominal vertices;
    the uncertainty is not included.
    """

    centre: float
    radius: float
    homogeneous = True
    strict = True

    def __post_init__(self):
        if not self.radius > 0:
            raise ValueError(f"disk radius must be positive, got {self.radius}")

    def blocks(self, ctx):
        """Return the disk's pair blocks, relaxed, named "disk …".

        The pair blocks [[−ρX, G_ij − cX], [(G_ij − cX)ᵀ, −ρX]], with c the
        centre, ρ the radius and G_ij = A_i X − B_i M_j on the nominal
        vertices, relaxed as ``ctx.relaxation``.
        """
        fam = disk_family(ctx.A, ctx.B, ctx.vars, ctx.ops, self.centre, self.radius)
        return ctx.relax(fam, "disk")


@dataclass(frozen=True)
class ConicSector(Constraint):
    """Poles in the sector |arg(−λ)| < angle (damping ratio ≥ cos angle).

    Chilali & Gahinet (1996), the conic sector LMI region, relaxed as the
    Lyapunov blocks. Continuous time only.
    """

    angle: float
    homogeneous = True
    strict = True

    def __post_init__(self):
        if not 0 < self.angle < np.pi / 2:
            raise ValueError("the sector half-angle must lie in (0, pi/2)")

    def blocks(self, ctx):
        """Return the sector's pair blocks, relaxed, named "cone …".

        With θ the angle and G_ij = A_i X − B_i M_j, the pair blocks
        [[sin θ (G_ij + G_ijᵀ), cos θ (G_ij − G_ijᵀ)], [cos θ (G_ijᵀ − G_ij),
        sin θ (G_ij + G_ijᵀ)]], relaxed as ``ctx.relaxation``. Raises
        ValueError in discrete time.
        """
        if ctx.time != "continuous":
            raise ValueError("ConicSector is a continuous-time pole region")
        fam = cone_family(ctx.A, ctx.B, ctx.vars, ctx.ops, self.angle)
        return ctx.relax(fam, "cone")


def _check_positive(value, what: str) -> None:
    """Raise ValueError unless ``value`` is a real, finite, positive number."""
    v = np.asarray(value)
    if np.iscomplexobj(v) or v.ndim != 0 or not np.isfinite(v) or not float(v) > 0:
        raise ValueError(f"{what} must be a positive finite real number, got {value!r}")


def _as_points(points: ArrayLike, n: int) -> np.ndarray:
    pts = np.atleast_2d(np.asarray(points, float))
    if pts.shape[1] != n or not np.all(np.isfinite(pts)):
        raise ValueError(
            f"points must be finite with {n} components, got shape {pts.shape}"
        )
    return pts


def _containment(ctx, points) -> dict[str, Any]:
    """x0ᵀ X⁻¹ x0 <= 1  <=>  [[1, x0ᵀ], [x0, X]] ⪰ 0."""
    pts = _as_points(points, ctx.n)
    return {
        f"contains {k + 1}": -ctx.ops.bmat(
            [[np.ones((1, 1)), p[None, :]], [p[:, None], ctx.vars.X]]
        )
        for k, p in enumerate(pts)
    }


@dataclass(frozen=True)
class InputBound(Constraint):
    """‖u‖ <= μ (or |u_k| <= μ_k per input) on the ellipsoid E.

    Tanaka & Wang (2001), Theorem 2.1 ("constraint on the control input"):
    [[X, M_iᵀ], [M_i, μ² I]] ⪰ 0 for every rule gives ‖F_i x‖ <= μ on E,
    hence ‖Σ h_i F_i x‖ <= μ. With a vector μ, one LMI per input row k,
    [[X, M_iᵀ e_k], [e_kᵀ M_i, μ_k²]] ⪰ 0, bounds each |u_k|. Since E is
    invariant, the bound holds along every trajectory that starts in E; give
    ``x0`` (one or more states, or use :class:`ContainsPoints`) to put the
    initial states in E.

    Parameters
    ----------
    mu : float, array_like (m,), or None
        The bound; None makes μ² a decision variable, for the objective
        ``"input_bound"`` (minimise μ²).
    x0 : array_like (k, n), optional
    weights : array_like (m,), optional
        With ``mu=None``: bound each input by |u_k| <= μ w_k, so that μ is a
        dimensionless scale of the limits w (better conditioned than a
        bound in N m).
    scale : str, optional
        Name of a non-negative cvxpy parameter θ: the bound becomes
        μ √θ (μ² θ in the LMIs), so that a family of bounds is compiled
        once; give θ with ``values={scale: θ}`` at the solve. The design
        records the bound with θ substituted (:meth:`bind`).
    """

    mu: Any = None
    x0: Any = None
    weights: Any = None
    scale: str | None = None

    def __post_init__(self):
        if self.mu is not None:
            for v in np.ravel(np.asarray(self.mu)):
                _check_positive(v, "InputBound: mu")

    def bind(self, values: dict) -> InputBound:
        """Return the bound with θ = ``values[scale]`` folded into μ."""
        if self.scale is None:
            return self
        from dataclasses import replace

        theta = float(values[self.scale])
        mu = np.sqrt(theta) * np.asarray(self.mu, float)
        return replace(self, mu=mu if mu.ndim else float(mu), scale=None)

    def _bound(self, ctx, value):
        return value if self.scale is None else ctx.scaled(value, self.scale)

    def blocks(self, ctx):
        """Return the input-bound blocks −[[X, M_iᵀ], [M_i, μ² I]], one per rule.

        Named "input rule i". With a vector μ, one block per input row k and
        rule, −[[X, M_iᵀ e_k], [e_kᵀ M_i, μ_k²]] ("input k rule i"); with
        ``weights`` (μ a variable), the same with w_k² μ². With ``scale``,
        μ² is multiplied by θ. Given ``x0``, the containment blocks of
        :class:`ContainsPoints` ("contains k") come first.
        """
        X, ops = ctx.vars.X, ctx.ops
        if self.scale is not None and self.mu is None:
            raise ValueError("InputBound: a scale parameter needs a given mu")
        out = {} if self.x0 is None else _containment(ctx, self.x0)
        per_input = self.mu is not None and np.ndim(self.mu) == 1
        if self.mu is None and self.weights is not None:
            w = np.asarray(self.weights, float)
            if w.shape != (ctx.m,) or np.any(w <= 0):
                raise ValueError(f"weights must be {ctx.m} positive numbers")
            mu2 = ctx.variable("mu2")
            for i, Mi in enumerate(ctx.vars.M):
                for k in range(ctx.m):
                    row = Mi[k : k + 1, :]
                    out[f"input {k + 1} rule {i + 1}"] = -ops.bmat(
                        [[X, row.T], [row, (w[k] ** 2) * mu2 * np.ones((1, 1))]]
                    )
            return out
        if self.mu is None:
            mu2 = ctx.variable("mu2")
        elif per_input:
            mu2 = np.asarray(self.mu, float) ** 2
            if mu2.shape != (ctx.m,):
                raise ValueError(f"mu must have one entry per input ({ctx.m})")
        else:
            mu2 = float(self.mu) ** 2
        for i, Mi in enumerate(ctx.vars.M):
            if per_input:
                for k in range(ctx.m):
                    row = Mi[k : k + 1, :]
                    out[f"input {k + 1} rule {i + 1}"] = -ops.bmat(
                        [[X, row.T], [row, self._bound(ctx, mu2[k] * np.ones((1, 1)))]]
                    )
            else:
                out[f"input rule {i + 1}"] = -ops.bmat(
                    [[X, Mi.T], [Mi, self._bound(ctx, mu2 * np.eye(ctx.m))]]
                )
        return out


@dataclass(frozen=True)
class GainBound(Constraint):
    """‖F_i‖₂ <= μ for every rule: X ⪰ I and [[X, M_iᵀ], [M_i, μ² I]] ⪰ 0.

    F_i X F_iᵀ ⪯ μ² I with X ⪰ I gives F_i F_iᵀ ⪯ μ² I. Equivalently the
    input bound of :class:`InputBound` on an ellipsoid that contains the
    unit ball.
    """

    mu: float

    def __post_init__(self):
        _check_positive(self.mu, "GainBound: mu")

    def blocks(self, ctx):
        """Return I − X ("X >= I") and −[[X, M_iᵀ], [M_i, μ² I]] ("gain rule i")."""
        X, ops = ctx.vars.X, ctx.ops
        out = {"X >= I": np.eye(ctx.n) - X}
        mu2 = float(self.mu) ** 2
        for i, Mi in enumerate(ctx.vars.M):
            out[f"gain rule {i + 1}"] = -ops.bmat(
                [[X, Mi.T], [Mi, mu2 * np.eye(ctx.m)]]
            )
        return out


@dataclass(frozen=True)
class OutputBound(Constraint):
    """‖C x‖ <= μ on the ellipsoid E: [[X, X Cᵀ], [C X, μ² I]] ⪰ 0 (Tanaka & Wang 2001)."""

    C: Any
    mu: float

    def __post_init__(self):
        _check_positive(self.mu, "OutputBound: mu")

    def blocks(self, ctx):
        """Return the one block −[[X, X Cᵀ], [C X, μ² I]], named "output"."""
        C = np.atleast_2d(np.asarray(self.C, float))
        if C.shape[1] != ctx.n:
            raise ValueError(f"C must have {ctx.n} columns")
        X = ctx.vars.X
        XC = X @ C.T
        return {
            "output": -ctx.ops.bmat(
                [[X, XC], [XC.T, float(self.mu) ** 2 * np.eye(len(C))]]
            )
        }


@dataclass(frozen=True)
class ContainsPoints(Constraint):
    """The ellipsoid E contains the given states: [[1, x0ᵀ], [x0, X]] ⪰ 0."""

    points: Any

    def blocks(self, ctx):
        """Return −[[1, x0ᵀ], [x0, X]] for each point x0, named "contains k"."""
        return _containment(ctx, self.points)


@dataclass(frozen=True)
class ContainsBox(Constraint):
    """E contains a box of initial states (all its corners, hence the box, E being convex)."""

    box: Region

    def blocks(self, ctx):
        """Return −[[1, x0ᵀ], [x0, X]] for each box corner x0, named "contains k"."""
        return _containment(ctx, self.box.corners())


@dataclass(frozen=True)
class InsideBox(Constraint):
    """E = {xᵀX⁻¹x <= 1} lies in a box centred at the origin: X_kk <= l_k².

    The extent of E along x_k is sqrt(X_kk). Use the validity region of the
    T-S model, so that E is an invariant set where the certificate holds.
    Components with ``limits[k] = inf`` are left free.
    """

    limits: Sequence[float] | Region

    def _limits(self, n):
        if isinstance(self.limits, Region):
            if not self.limits.is_centred:
                raise ValueError("InsideBox needs a box centred at the origin")
            return self.limits.box[:, 1]
        lim = np.asarray(self.limits, float)
        if lim.shape != (n,) or np.any(lim <= 0):
            raise ValueError(f"limits must be {n} positive numbers")
        return lim

    def blocks(self, ctx):
        """Return X_kk − l_k² (1 × 1) for each finite limit l_k, named "inside xk"."""
        lim = self._limits(ctx.n)
        X = ctx.vars.X
        return {
            f"inside x{k + 1}": X[k : k + 1, k : k + 1] - lim[k] ** 2 * np.ones((1, 1))
            for k in range(ctx.n)
            if np.isfinite(lim[k])
        }
