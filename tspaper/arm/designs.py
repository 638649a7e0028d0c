"""The arm's PDC designs: the certified regulator, its legacy version, the tracking gains.

Holds :func:`certified_design` (the regulator the arm can run: gravity as
premises, bounded torques, a pole disk for 1 kHz sampling, the largest
guaranteed ellipsoid), :func:`set_point_design`, :func:`legacy_design` and
:func:`tracking_design`; the certified tracking law on the tracking-error
model (:func:`tracking_error_design`, with or without integral action) and
the LQI schedule (:func:`lqi_schedule`). The synthesis is :mod:`tspaper.ts.lmi`; the models
are in :mod:`tspaper.arm.models`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..ts.lmi import (
    DiskPoles,
    GainBound,
    InputBound,
    InsideBox,
    PDCDesign,
    PDCProblem,
    design_pdc,
)
from ..ts.region import Region
from . import dynamics
from .models import gravity_model, trapezoid_model
from .params import PAPER_PARAMS
from .trajectory import DEFAULT_PATH, LPath

__all__ = [
    "RegulatorDesign",
    "certified_design",
    "largest_set_design",
    "SETTLE_TOLERANCE",
    "SETTLE_TIME",
    "CHOICE_ALPHAS",
    "CHOSEN_ALPHA",
    "RestGuarantee",
    "rest_guarantee",
    "guaranteed_settle_time",
    "DesignChoice",
    "choose_design",
    "fastest_modes",
    "settle_runs",
    "DescriptorRegulator",
    "descriptor_choice",
    "form_comparison",
    "set_point_design",
    "regulator_problem",
    "legacy_design",
    "tracking_design",
    "path_design",
    "path_designs",
    "torque_limits",
    "REGULATOR_REGION",
    "REGULATOR_ALPHA",
    "POLE_DISK",
    "SAMPLE_PERIOD",
    "TORQUE_MARGIN",
    "REGULATOR_SHAPE",
    "REGULATOR_RELAXATION",
    "PATH_RELAXATION",
    "REGULATOR_SOLVER_OPTIONS",
    "SAMPLED_ALPHA_GRID",
    "sampled_rate",
    "design_times",
    "ellipsoid_extents",
    "boundary_states",
    "regulation_runs",
    "compare_model_forms",
    "tradeoff_curves",
    "INITIAL_ANGLES",
    "UltimateBound",
    "friction_ultimate_bound",
    "descriptor_design",
    "CERTIFIED_REGION",
    "CERTIFIED_GAIN_BOUND",
    "CERTIFIED_ALPHA",
    "TRACKING_ALPHA",
    "TRACKING_GAIN_BOUND",
    "TRACKING_COST_OMEGAS",
    "lq_weights",
    "tracking_cost_design",
    "tracking_cost_designs",
    "TrackingDesign",
    "tracking_problem",
    "tracking_error_design",
    "tracking_error_designs",
    "tracking_states",
    "tracking_frozen_check",
    "tracking_sampled_rate",
    "feedforward_bound",
    "lqi_schedule",
    "tracking_friction_bound",
    "tracking_certificates",
    "TRACKING_SHAPE",
    "TRACKING_ALPHA_GRID",
    "TRACKING_SAMPLED_FRACTIONS",
]

#: Errors the regulator's model covers: |q_i − q_i*| <= 1.5 rad, |q̇_i| <= 3 rad/s.
REGULATOR_REGION = Region.symmetric([1.5, 1.5, 3.0, 3.0], name="regulator")
#: Decay rate of the regulator (1/s).
REGULATOR_ALPHA = 0.2
#: Pole disk (centre, radius) in 1/s: |λ| <= 200 1/s, so |λ| h <= 0.2 at 1 kHz.
POLE_DISK = (-100.0, 100.0)
#: Sampling period of the digital controller (s).
SAMPLE_PERIOD = 1e-3
#: Torque limit of each joint, as a multiple of the largest gravity torque it must hold.
TORQUE_MARGIN = 1.5
#: Semi-axes of the ellipsoid shape the design enlarges (rad, rad, rad/s, rad/s): the
#: angles weigh more than the rates, since the domain of attraction in q is compared.
REGULATOR_SHAPE = (1.5, 1.5, 1.0, 1.0)
#: Relaxation of the regulator's double sums: one block per premise-wise pair type
#: (the ``"tensor"`` relaxation of :mod:`tspaper.ts.lmi.relaxations`), 81 blocks per family instead of
#: the 136 of "wtg", each an average of "wtg" blocks, so never more conservative.
REGULATOR_RELAXATION = "tensor"
#: The relaxation of the tracking gains (:func:`path_design`).
PATH_RELAXATION = "wtg"
#: Solver options of the regulator problems. Clarabel's chordal decomposition
#: splits each 8 × 8 block into two cliques; on these problems that costs more
#: time than it saves (measured in benchmarks/bench_regulator.py).
REGULATOR_SOLVER_OPTIONS = {"chordal_decomposition_enable": False}
#: Decay rates (1/s) at which the 1 kHz sampled loop is tried, from the synthesis
#: rate REGULATOR_ALPHA down in steps of 0.01; the delivered rate is the first
#: (largest) one certified.
SAMPLED_ALPHA_GRID = tuple(round(REGULATOR_ALPHA - 0.01 * k, 2) for k in range(20))

#: The legacy design's region, gain bound and decay rate.
CERTIFIED_REGION = Region.symmetric([np.pi, np.pi, 3.0, 3.0], name="certified")
CERTIFIED_GAIN_BOUND = 3000.0
CERTIFIED_ALPHA = 1.0
#: Decay rate and gain bound of the T-S tracking design (gravity compensated).
TRACKING_ALPHA = 0.5
TRACKING_GAIN_BOUND = 300.0


def torque_limits(params=PAPER_PARAMS, margin: float = TORQUE_MARGIN) -> NDArray:
    """Per-joint torque limits (N m): ``margin`` × the largest gravity torque of each joint.

    The largest gravity torques are a4 + a5 (joint 1, arm stretched
    horizontally) and a5 (joint 2); a motor must hold them with room left to
    accelerate.
    """
    return margin * np.array([params.a4 + params.a5, params.a5])


@dataclass(frozen=True)
class RegulatorDesign:
    """A certified PDC regulator u = G(q*) − Σ h_i(e) F_i e, e = x − x*.

    Attributes
    ----------
    pdc : PDCDesign
        The LMI certificate (in error coordinates).
    set_point : ndarray (4,)
    offset : ndarray (2,)
        The gravity torque G(q*) added to the feedback.
    torque_limit : ndarray (2,)
        |u_k| <= torque_limit[k]; the feedback is bounded by
        torque_limit − |offset| on the guaranteed ellipsoid.
    sample_period : float
        Period (s) the design is checked for.
    ellipsoid_level : float
        c of the guaranteed set {e : eᵀ X⁻¹ e <= c}: inside the region, and
        where the torque bound holds.
    sampled : PhaseOne or None
        The certificate of the loop sampled at ``sample_period``
        (:func:`tspaper.ts.lmi.verify.sampled_certificate`) at :attr:`alpha`, if
        the design carries one.
    sampled_alpha : float or None
        The decay rate that certificate is for.
    sampled_trials : tuple of (float, float)
        Every rate tried for the sampled loop and the worst block found there
        (negative: certified), largest rate first.
    """

    pdc: PDCDesign
    set_point: NDArray
    offset: NDArray
    torque_limit: NDArray
    sample_period: float
    ellipsoid_level: float
    sampled: object = None
    sampled_alpha: float | None = None
    sampled_trials: tuple = ()

    F = property(lambda self: self.pdc.F, doc="Gains F_i, shape (r, 2, 4).")
    X = property(lambda self: self.pdc.X, doc="LMI variable; V = eᵀ X⁻¹ e.")

    @property
    def alpha(self) -> float:
        """Certified decay rate (1/s).

        With a sampled-loop certificate, its rate: the continuous-time
        certificate holds at ``pdc.alpha`` >= this rate, hence at this rate
        too, and so does the loop sampled at ``sample_period``.
        """
        return self.pdc.alpha if self.sampled_alpha is None else self.sampled_alpha

    model = property(
        lambda self: self.pdc.model, doc="The T-S model (error coordinates)."
    )
    region = property(lambda self: self.pdc.region, doc="Region of errors.")

    def gain(self, e: ArrayLike) -> NDArray:
        """Blended gain Σ h_i(e) F_i at the error e, shape (..., 2, 4)."""
        return self.pdc.gain(e)

    def feedback(self, x: ArrayLike) -> NDArray:
        """Return the torque without saturation: G(q*) − Σ h_i(e) F_i e."""
        e = np.asarray(x, float) - self.set_point
        return self.offset - np.einsum("...ij,...j->...i", self.gain(e), e)

    def in_ellipsoid(self, x: ArrayLike) -> NDArray:
        """eᵀ X⁻¹ e / c: at most one inside the guaranteed set."""
        e = np.asarray(x, float) - self.set_point
        return (
            np.einsum("...i,ij,...j->...", e, self.pdc.lyapunov, e)
            / self.ellipsoid_level
        )


def _regulator_lmis(
    model,
    region: Region,
    mu,
    *,
    relaxation: str = REGULATOR_RELAXATION,
    disk=POLE_DISK,
    scale: str | None = None,
) -> PDCProblem:
    """Return the regulator's LMIs on ``model``: pole disk, torque bound, box.

    The torque bound |v_k| <= mu_k holds on the guaranteed ellipsoid (with
    the DPP parameter ``scale``, if given), the ellipsoid lies inside
    ``region``, and the objective is the largest ellipsoid of shape
    :data:`REGULATOR_SHAPE`.
    """
    return PDCProblem(
        model,
        relaxation=relaxation,
        constraints=[
            DiskPoles(*disk),
            InputBound(mu=mu, scale=scale),
            InsideBox(region),
        ],
        objective="ellipsoid",
        shape=REGULATOR_SHAPE,
        solver_options=REGULATOR_SOLVER_OPTIONS,
    )


def regulator_problem(
    params=PAPER_PARAMS,
    set_point: ArrayLike | None = None,
    region: Region = REGULATOR_REGION,
    torque_scale: float = 1.0,
    disk=POLE_DISK,
    relaxation: str = REGULATOR_RELAXATION,
) -> tuple[PDCProblem, NDArray, NDArray]:
    """Build the regulator's LMIs, compiled once with the decay rate as a parameter.

    Constraints: the pole disk, the torque bound on the guaranteed ellipsoid
    (``torque_scale`` × the limits minus the gravity offset), and the
    ellipsoid inside the region; objective: the largest ellipsoid.

    Returns
    -------
    problem : PDCProblem
    offset : ndarray (2,)
        G(q*).
    limit : ndarray (2,)
        The torque limits.
    """
    xs = (
        np.zeros(4)
        if set_point is None
        else np.r_[np.asarray(set_point, float)[:2], 0, 0]
    )
    model = gravity_model(params, region, xs)
    limit = torque_limits(params) * torque_scale
    offset = dynamics.gravity_torque(xs[:2], params)
    mu = limit - np.abs(offset)
    if np.any(mu <= 0):
        raise ValueError("the torque limits cannot hold the arm at this set point")
    prob = _regulator_lmis(model, region, mu, relaxation=relaxation, disk=disk)
    return prob, offset, limit


@lru_cache(maxsize=8)
def _set_point_problem(params, q_star: tuple) -> tuple:
    """:func:`regulator_problem` on REGULATOR_REGION, compiled once per (params, q*)."""
    prob, offset, limit = regulator_problem(params, q_star)
    prob.compile()
    return prob, offset, limit


def set_point_design(
    params=PAPER_PARAMS,
    set_point: ArrayLike = (0.0, 0.0),
    alpha: float = REGULATOR_ALPHA,
    region: Region = REGULATOR_REGION,
) -> RegulatorDesign:
    """Design the certified regulator for the rest point q* (:func:`regulator_problem`).

    On :data:`REGULATOR_REGION` the compiled problem is kept, so that a
    second design for the same arm and set point is one solve.
    """
    xs = np.r_[np.asarray(set_point, float)[:2], 0, 0]
    if region is REGULATOR_REGION:
        prob, offset, limit = _set_point_problem(params, tuple(xs[:2].tolist()))
    else:
        prob, offset, limit = regulator_problem(params, set_point, region)
    pdc = prob.solve(alpha)
    return RegulatorDesign(pdc, xs, offset, limit, SAMPLE_PERIOD, 1.0)


def sampled_rate(
    design: RegulatorDesign, grid: tuple = SAMPLED_ALPHA_GRID
) -> RegulatorDesign:
    """Certify the sampled loop at the largest rate of ``grid`` where it holds.

    Tries :func:`tspaper.ts.lmi.verify.sampled_certificate` (the discrete-time PDC
    conditions on the zero-order-hold vertices at ``design.sample_period``,
    X and the gains fixed) at each rate of ``grid`` no larger than the
    continuous-time rate, from the largest down, and stops at the first
    certified one. The certificate is monotone in α (the decay e^{−2αh}
    multiplies X ≻ 0 in the blocks), so that rate is the largest of the grid.

    Raises
    ------
    ValueError
        If no rate of the grid is certified.
    """
    from dataclasses import replace

    from ..ts.lmi import sampled_certificate

    trials = []
    for a in sorted((a for a in grid if a <= design.pdc.alpha), reverse=True):
        cert = sampled_certificate(design.pdc, design.sample_period, alpha=a)
        trials.append((float(a), float(cert.worst)))
        if cert.worst < 0:
            return replace(
                design,
                sampled=cert,
                sampled_alpha=float(a),
                sampled_trials=tuple(trials),
            )
    raise ValueError(
        f"the loop sampled at {design.sample_period:g} s is not certified at any "
        f"rate of the grid {grid}"
    )


def design_times(params=PAPER_PARAMS, repeat: int = 1) -> dict:
    """Seconds to build and compile the regulator's LMIs, and to solve them once.

    A fresh :func:`regulator_problem` at the origin is built and compiled
    (``"compile"``: blocks, cvxpy canonicalisation), then solved at
    :data:`REGULATOR_ALPHA` ``repeat`` times (``"solve"``: the smallest wall
    time of one solve on the compiled problem, clarabel and the numpy
    re-check of every block included; ``"solver"``: the solver's part of it).
    """
    import time

    t0 = time.perf_counter()
    prob, _, _ = regulator_problem(params)
    prob.compile()
    compile_time = time.perf_counter() - t0
    best, solver = float("inf"), float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        pdc = prob.solve(REGULATOR_ALPHA)
        elapsed = time.perf_counter() - t0
        if elapsed < best:
            best, solver = elapsed, pdc.solve_time
    return {"compile": compile_time, "solve": best, "solver": solver}


@lru_cache(maxsize=4)
def largest_set_design(params=PAPER_PARAMS) -> RegulatorDesign:
    """Design the regulator to the origin with the largest guaranteed set (slow decay).

    The largest-set end of the trade-off (formerly ``certified_design``).

    Model: :func:`tspaper.arm.models.gravity_model` (16 rules, gravity as
    premises, Coriolis terms as rigorous uncertainty) on
    :data:`REGULATOR_REGION`. Constraints: decay rate
    :data:`REGULATOR_ALPHA`, poles in :data:`POLE_DISK`, |u_k| <= the
    torque limits of :func:`torque_limits` on the guaranteed ellipsoid, the
    ellipsoid inside the region and as large as these allow. Its
    :attr:`~RegulatorDesign.alpha` is the largest rate of
    :data:`SAMPLED_ALPHA_GRID` at which the loop sampled at
    :data:`SAMPLE_PERIOD` is certified (:func:`sampled_rate`). The result is
    cached per ``params``.
    """
    return sampled_rate(set_point_design(params, (0.0, 0.0)))


def path_design(
    params=PAPER_PARAMS, path: LPath = DEFAULT_PATH, alpha: float = REGULATOR_ALPHA
) -> RegulatorDesign:
    """Design the certified regulator for the start of ``path``: the T-S tracking gains.

    :func:`set_point_design` at the first reference point. Its region
    |q − q*| <= 1.5 rad, |q̇| <= 3 rad/s covers the whole L-path, whose
    angles stay within 0.3 rad of its start.

    Raises
    ------
    InfeasibleLMI, LMINumericalError
        If the design is not certified at ``alpha``.
    """
    design = _path_solve(params, path, alpha)
    if isinstance(design, Exception):
        raise design
    return design


def path_designs(
    params=PAPER_PARAMS, path: LPath = DEFAULT_PATH, alphas: tuple = (REGULATOR_ALPHA,)
) -> dict:
    """:func:`path_design` for several decay rates; the LMIs are compiled once per path.

    Returns
    -------
    dict
        alpha -> RegulatorDesign, or the exception (InfeasibleLMI or
        LMINumericalError) that the solve ended with.
    """
    return {a: _path_solve(params, path, a) for a in alphas}


@lru_cache(maxsize=8)
def _path_problem(params, path: LPath) -> tuple:
    """Compile the regulator LMIs at ``path``'s start: (problem, x*, G(q*), limits)."""
    xs = np.r_[path.reference(np.array([0.0]), params).q[0], 0.0, 0.0]
    # The tracking gains keep the WTG relaxation they were compared with:
    # with "tensor" the design at 0.2 1/s is another point of the solution
    # set, and it tracks the path far worse (see the comparison chapter).
    prob, offset, limit = regulator_problem(params, xs[:2], relaxation=PATH_RELAXATION)
    return prob, xs, offset, limit


@lru_cache(maxsize=64)
def _path_solve(params, path: LPath, alpha: float):
    """One solve of :func:`_path_problem` at ``alpha``: the design, or the exception."""
    from ..ts.lmi import InfeasibleLMI, LMINumericalError

    prob, xs, offset, limit = _path_problem(params, path)
    try:
        return RegulatorDesign(prob.solve(alpha), xs, offset, limit, SAMPLE_PERIOD, 1.0)
    except (InfeasibleLMI, LMINumericalError) as exc:
        return exc


def legacy_design(
    params=PAPER_PARAMS,
    alpha: float = CERTIFIED_ALPHA,
    region: Region = CERTIFIED_REGION,
    gain_bound: float = CERTIFIED_GAIN_BOUND,
) -> PDCDesign:
    """Design the legacy regulator: trapezoid model, gravity as uncertainty, ‖F_i‖ <= μ.

    Certified in continuous time on its region; its gains are too high for
    sampling at 1 kHz (see the regulator chapter).
    """
    model = trapezoid_model(params, region)
    return design_pdc(model, alpha, constraints=(GainBound(gain_bound),))


def tracking_design(
    params=PAPER_PARAMS,
    alpha: float = TRACKING_ALPHA,
    gain_bound: float = TRACKING_GAIN_BOUND,
) -> PDCDesign:
    """Certified PDC design for the gravity-compensated arm.

    With u = G(q) + v the arm is x' = A₀(x) x + B(x) v, where A₀ is A with
    g = 0: the gravity premises vanish and only the rate premises carry
    uncertainty, so much smaller gains certify a decay rate.
    """
    return legacy_design(params.replace(g=0.0), alpha=alpha, gain_bound=gain_bound)


def ellipsoid_extents(X: ArrayLike, level: float = 1.0) -> NDArray:
    """Half-widths sqrt(c X_kk) of {e : eᵀ X⁻¹ e <= c} along each state axis."""
    return np.sqrt(level * np.diag(np.asarray(X, float)))


def boundary_states(design: RegulatorDesign, n: int = 8, seed: int = 0) -> NDArray:
    """``n`` absolute states on the boundary of the guaranteed ellipsoid.

    The first four are the ends of its axes along q1 and q2; the others are
    random directions (deterministic in ``seed``).
    """
    rng = np.random.default_rng(seed)
    dirs = np.concatenate(
        [
            np.eye(4)[[0, 0, 1, 1]] * [[1], [-1], [1], [-1]],
            rng.normal(size=(max(n - 4, 0), 4)),
        ]
    )[:n]
    P = design.pdc.lyapunov
    scale = np.sqrt(design.ellipsoid_level / np.einsum("ni,ij,nj->n", dirs, P, dirs))
    return design.set_point + dirs * scale[:, None]


def regulation_runs(
    design: RegulatorDesign,
    starts: ArrayLike,
    t_final: float = 6.0,
    params=PAPER_PARAMS,
    friction=None,
    substeps: int = 1,
) -> list:
    """Sampled-data runs (ZOH at the design's period, torques saturated at its limits).

    One RK4 step per sample by default: the fastest closed-loop mode is
    below 200 1/s, so |λ| h <= 0.2 and RK4 is accurate to about 1e-5 per step.
    """
    from .simulate import regulate_sampled

    def law(x):
        e = x - design.set_point
        return -(design.gain(e) @ e)

    return [
        regulate_sampled(
            law,
            x0,
            t_final,
            params,
            rate=1.0 / design.sample_period,
            torque_limit=design.torque_limit,
            offset=design.offset,
            friction=friction,
            substeps=substeps,
        )
        for x0 in np.atleast_2d(starts)
    ]


#: Initial angles (rad) the ellipsoid must contain when the input bound is minimised.
INITIAL_ANGLES = 0.3


def _initial_set(n: int = 4) -> NDArray:
    """Corners of |q_i − q_i*| <= INITIAL_ANGLES at rest, as errors."""
    a = INITIAL_ANGLES
    return np.array([[s1 * a, s2 * a, 0.0, 0.0] for s1 in (-1, 1) for s2 in (-1, 1)])


def _least_scale_problem(
    model, region: Region, params=PAPER_PARAMS, disk=POLE_DISK
) -> PDCProblem:
    """Min s with |v_k| <= s·limit_k on an ellipsoid that contains the initial set.

    Compiled once with α as a parameter.
    """
    from ..ts.lmi import ContainsPoints

    cons = [
        DiskPoles(*disk),
        InputBound(mu=None, weights=torque_limits(params)),
        ContainsPoints(_initial_set()),
        InsideBox(region),
    ]
    return PDCProblem(
        model,
        relaxation=REGULATOR_RELAXATION,
        constraints=cons,
        objective="input_bound",
        solver_options=REGULATOR_SOLVER_OPTIONS,
    )


def compare_model_forms(params=PAPER_PARAMS, alpha: float = REGULATOR_ALPHA):
    """Compare the regulator's LMIs on the trapezoid, gravity and descriptor models.

    Returns
    -------
    pandas.DataFrame
        One row per model form: rules, uncertainty channels, LMI blocks, the
        outcome with the regulator's constraints and its time, the guaranteed
        angles, and the least scale s of the torque limits with |v_k| <=
        s·limit_k on an ellipsoid containing the initial angles
        ±INITIAL_ANGLES, at the same decay rate.
    """
    import time

    import pandas as pd

    limit = torque_limits(params)
    forms = {
        "(a) trapezoid, gravity as uncertainty": (
            trapezoid_model(params, CERTIFIED_REGION),
            CERTIFIED_REGION,
        ),
        "(b) gravity as premises": (
            gravity_model(params, REGULATOR_REGION),
            REGULATOR_REGION,
        ),
    }
    rows = {}
    for name, (model, region) in forms.items():
        t0 = time.perf_counter()
        prob = _regulator_lmis(model, region, limit)
        out = prob.try_solve(alpha)
        elapsed = time.perf_counter() - t0
        ext = (
            ellipsoid_extents(out.design.X)
            if out.design is not None
            else (float("nan"), float("nan"))
        )
        least = _least_scale_problem(model, region, params).try_solve(alpha)
        rows[name] = {
            "rules": str(model.rules),
            "uncertainty channels": model.uncertainty.channels,
            "LMI blocks": len(prob.problem.constraints),
            "outcome": out.status,
            "time (s)": elapsed,
            "guaranteed |q1| (rad)": ext[0],
            "guaranteed |q2| (rad)": ext[1],
            "least torque scale": (
                least.design.input_bound if least.design is not None else float("nan")
            ),
            "least scale outcome": least.status,
        }
    from ..ts.lmi import design_descriptor_pdc
    from ..ts.lmi.synthesis import InfeasibleLMI, LMINumericalError
    from .models import descriptor_model

    dm = descriptor_model(params, REGULATOR_REGION)
    t0 = time.perf_counter()
    try:
        dd = design_descriptor_pdc(
            dm,
            alpha,
            input_bound=limit,
            inside=REGULATOR_REGION.box[:, 1],
            shape=REGULATOR_SHAPE,
        )
        outcome, ext = "certified", ellipsoid_extents(dd.X1)
        blocks = len(dd.block_max_eig)
    except (InfeasibleLMI, LMINumericalError) as err:
        outcome = (
            "infeasible" if isinstance(err, InfeasibleLMI) else "numerical failure"
        )
        ext, blocks = (float("nan"), float("nan")), float("nan")
    try:
        least_d = design_descriptor_pdc(
            dm,
            alpha,
            input_bound=limit,
            inside=REGULATOR_REGION.box[:, 1],
            least_scale_from=_initial_set(),
        )
        least_scale, least_status = least_d.scale, "certified"
    except (InfeasibleLMI, LMINumericalError) as err:
        least_scale = float("nan")
        least_status = (
            "infeasible" if isinstance(err, InfeasibleLMI) else "numerical failure"
        )
    rows["(c) descriptor, no pole disk"] = {
        "rules": f"{len(dm.A)} A × {len(dm.E)} E",
        "uncertainty channels": dm.uncertainty.channels,
        "LMI blocks": blocks,
        "outcome": outcome,
        "time (s)": time.perf_counter() - t0,
        "guaranteed |q1| (rad)": float(ext[0]),
        "guaranteed |q2| (rad)": float(ext[1]),
        "least torque scale": least_scale,
        "least scale outcome": least_status,
    }
    return pd.DataFrame(rows).T


def descriptor_design(
    params=PAPER_PARAMS,
    alpha: float = REGULATOR_ALPHA,
    region: Region = REGULATOR_REGION,
    disk=None,
):
    """Design the descriptor regulator: decay rate, torque bound, largest ellipsoid.

    With ``disk`` = (c, ρ) (e.g. :data:`POLE_DISK`), the poles of every frozen
    nominal closed loop lie in that disk
    (:func:`tspaper.ts.lmi.descriptor.design_descriptor_pdc`).
    """
    from ..ts.lmi import design_descriptor_pdc
    from .models import descriptor_model

    return design_descriptor_pdc(
        descriptor_model(params, region),
        alpha,
        input_bound=torque_limits(params),
        inside=region.box[:, 1],
        shape=REGULATOR_SHAPE,
        disk=disk,
    )


def _tradeoff_problem(params=PAPER_PARAMS) -> PDCProblem:
    """:func:`regulator_problem` at the origin with the torque scale s as a parameter.

    |v_k| <= s·limit_k enters the LMIs as limit_k² θ with the DPP parameter
    θ = s² ("torque_scale2"); at the origin G(q*) = 0, so this is the bound
    of ``regulator_problem(params, torque_scale=s)``.
    """
    model = gravity_model(params, REGULATOR_REGION)
    return _regulator_lmis(
        model, REGULATOR_REGION, torque_limits(params), scale="torque_scale2"
    )


def tradeoff_curves(
    params=PAPER_PARAMS, scales=(0.5, 1.0, 1.5, 2.0), alphas=(0.0, 0.2, 0.5, 1.0)
) -> dict:
    """Guaranteed angles against the torque limits, and the least torque scale against α.

    Each curve is one problem compiled once: the first has the torque scale
    as a DPP parameter (``_tradeoff_problem``, solved at
    REGULATOR_ALPHA), the second the decay rate (the least-input-bound
    problem).

    Returns
    -------
    dict
        "ellipsoid": {"torque scale", "q1 extent", "q2 extent"};
        "decay": {"alpha", "least scale"} (nan where not certified).
    """
    q1, q2 = [], []
    prob = _tradeoff_problem(params)
    for s in scales:
        out = prob.try_solve(REGULATOR_ALPHA, values={"torque_scale2": float(s) ** 2})
        e = (
            ellipsoid_extents(out.design.X)
            if out.design is not None
            else (np.nan, np.nan)
        )
        q1.append(e[0])
        q2.append(e[1])
    prob = _least_scale_problem(
        gravity_model(params, REGULATOR_REGION), REGULATOR_REGION, params
    )
    mus = []
    for a in alphas:
        out = prob.try_solve(a)
        mus.append(out.design.input_bound if out.design is not None else np.nan)
    return {
        "ellipsoid": {
            "torque scale": np.array(scales),
            "q1 extent": np.array(q1),
            "q2 extent": np.array(q2),
        },
        "decay": {"alpha": np.array(alphas), "least scale": np.array(mus)},
    }


@dataclass(frozen=True)
class UltimateBound:
    """Input-to-state bound of a regulator against a bounded torque disturbance w.

    With V = eᵀPe and the certificate V̇ <= −2αV, a disturbance enters as
    2 eᵀ P B(e) w <= 2 β √V ‖w‖, β = max_i ‖P^{1/2} B_i‖ (rigorous: the norm
    is convex and B(e) is a blend of the vertex B_i). Then
    d√V/dt <= −α √V + β w̄, so √V ends below ``level`` = β w̄ / α, if the
    state stays where the certificate holds.

    Attributes
    ----------
    beta, disturbance, level : float
    fits : bool
        level <= sqrt(ellipsoid_level): the bound lies in the guaranteed set.
    extents : ndarray (4,)
        Half-widths of {√V <= level} along each error axis.
    """

    beta: float
    disturbance: float
    level: float
    fits: bool
    extents: NDArray


def friction_ultimate_bound(design: RegulatorDesign, friction) -> UltimateBound:
    """:class:`UltimateBound` for a dry friction of static level τs on each joint.

    The Karnopp friction torque never exceeds τs per joint, so ‖w‖ <= √2 τs.
    """
    from scipy.linalg import sqrtm

    S = np.real(sqrtm(design.pdc.lyapunov))
    beta = float(max(np.linalg.norm(S @ B, 2) for B in design.pdc.B))
    w = float(np.sqrt(2.0) * friction.tau_s)
    level = beta * w / design.alpha
    return UltimateBound(
        beta,
        w,
        level,
        bool(level <= np.sqrt(design.ellipsoid_level)),
        ellipsoid_extents(design.X, level**2),
    )


# --------------------------------------------------------------------------
# Certified tracking designs on the tracking-error model
# --------------------------------------------------------------------------
#: Semi-axes of the ellipsoid shape the tracking design enlarges, on
#: ξ = (∫e1, ∫e2, e1, e2, ė1, ė2) (rad s, rad, rad/s): the error region's
#: half-widths, and 0.1 rad s for the integrals.
TRACKING_SHAPE = (0.1, 0.1, 0.1, 0.1, 0.5, 0.5)
#: Decay rates (1/s) inside the certified range of both tracking designs (with
#: the integral the solver fails from about 16 1/s; without it the LMIs are
#: infeasible from about 36 1/s): a knob grid for the comparison (tested).
TRACKING_ALPHA_GRID = (
    0.2,
    0.3,
    0.5,
    0.7,
    1.0,
    1.5,
    2.0,
    3.0,
    4.0,
    6.0,
    8.0,
    10.0,
    12.0,
)


def feedforward_bound(params, model) -> NDArray:
    """Proven bound of |τ_d + G(q) − G(q_d)| per joint over the path and the error region.

    τ_d = M(q_d) q̈_d + C(q_d, q̇_d) q̇_d + K q̇_d + G(q_d). Each term is bounded
    with the proven path bounds of ``model.reference``: |M(q_d)| entry by
    entry over the cos q_d2 range, C(q_d, q̇_d) q̇_d = a2 sin q_d2
    (−(2 q̇1 q̇2 + q̇2²), q̇1²), G(q_d) = (a4 sin q1 + a5 sin q12, a5 sin q12)
    over the angle intervals (exact ranges of sin), and
    |G(q) − G(q_d)| <= (a4 ē1 + a5 (ē1 + ē2), a5 (ē1 + ē2)) since sin is
    1-Lipschitz.
    """
    from .params import lumped_coefficients
    from .trajectory import abs_max, cos_range, sin_range

    a1, a2, a3, a4, a5 = lumped_coefficients(params)
    ref = model.reference
    (q1lo, q1hi), (q2lo, q2hi) = ref.q
    c = cos_range(q2lo, q2hi)
    m11 = abs_max((a1 + 2 * a2 * c[0], a1 + 2 * a2 * c[1]))
    m12 = abs_max((a3 + a2 * c[0], a3 + a2 * c[1]))
    Mbar = np.array([[m11, m12], [m12, a3]])
    sd = abs_max(sin_range(q2lo, q2hi))
    v1, v2 = ref.dq
    coriolis = a2 * sd * np.array([2 * v1 * v2 + v2**2, v1**2])
    s1 = sin_range(q1lo, q1hi)
    s12 = sin_range(q1lo + q2lo, q1hi + q2hi)
    # a4 sin q1 + a5 sin q12 is affine in (sin q1, sin q12): extreme at a corner.
    g1 = max(abs(a4 * s + a5 * t) for s in s1 for t in s12)
    g2 = a5 * abs_max(s12)
    e1, e2 = model.error_region.box[:2, 1]
    dG = np.array([a4 * e1 + a5 * (e1 + e2), a5 * (e1 + e2)])
    K = np.array([params.k1, params.k2])
    return (Mbar @ ref.ddq + coriolis + K * ref.dq + np.array([g1, g2]) + dG) * (
        1 + 1e-9
    )


@dataclass(frozen=True)
class TrackingDesign:
    """A certified PDC tracking law u = τ_d + G(q) − G(q_d) − Σ h_i(q2) F_i ξ.

    ξ = (∫e, e, ė) (or (e, ė) without the integral), e = q − q_d; the
    memberships are those of the measured q2
    (:class:`tspaper.arm.models.TrackingErrorModel`). :attr:`F`, :attr:`X`,
    :meth:`gain` and :meth:`extents` are on this physical ξ; ``pdc`` is
    on the model's state (κ∫e, e, ė), κ = ``model.integral_scale``, and so
    are the checks run on it (they do not depend on the coordinates).

    Attributes
    ----------
    pdc : PDCDesign
        The LMI certificate on the model's state.
    torque_limit : ndarray (2,)
        |u_k| <= torque_limit[k] while ξ stays in the guaranteed ellipsoid.
    feedforward : ndarray (2,)
        Proven bound of |τ_d + G(q) − G(q_d)| (:func:`feedforward_bound`).
    budget : ndarray (2,)
        torque_limit − feedforward: the bound |v_k| imposed on the ellipsoid.
    sample_period : float
    ellipsoid_level : float
        c of the guaranteed set {ξ : ξᵀ X⁻¹ ξ <= c}.
    sampled, sampled_alpha, sampled_trials
        As in :class:`RegulatorDesign` (:func:`sampled_rate`).
    """

    pdc: PDCDesign
    torque_limit: NDArray
    feedforward: NDArray
    budget: NDArray
    sample_period: float
    ellipsoid_level: float
    sampled: object = None
    sampled_alpha: float | None = None
    sampled_trials: tuple = ()

    model = property(lambda self: self.pdc.model, doc="The tracking-error model.")
    alpha = RegulatorDesign.alpha
    integral = property(lambda self: self.pdc.model.integral, doc="With ∫e.")

    @property
    def scaling(self) -> NDArray:
        """S (n,): the model's state is S ξ, ξ the physical (∫e, e, ė)."""
        m = self.model
        return np.r_[np.full(m.offset, m.integral_scale), np.ones(4)]

    @property
    def F(self) -> NDArray:
        """Gains F_i on the physical ξ, shape (r, 2, n): v = −Σ h_i F_i ξ."""
        return self.pdc.F * self.scaling

    @property
    def X(self) -> NDArray:
        """The LMI variable on the physical ξ: V = ξᵀ X⁻¹ ξ."""
        s = self.scaling
        return self.pdc.X / np.outer(s, s)

    def gain(self, x: ArrayLike) -> NDArray:
        """Blended gain Σ h_i F_i at the MEASURED arm state x (..., 4), shape (..., 2, n)."""
        return np.tensordot(self.model.memberships(x), self.F, axes=(-1, 0))

    def extents(self) -> NDArray:
        """Half-widths of the guaranteed ellipsoid along each component of ξ."""
        return ellipsoid_extents(self.X, self.ellipsoid_level)

    def in_region(self) -> bool:
        """Whether the guaranteed ellipsoid lies in the model's error region."""
        return bool(np.all(self.extents() <= self.model.limits * (1 + 1e-9)))


def _tracking_lmis(model, budget, extra: tuple = ()) -> PDCProblem:
    """Build the tracking LMIs: pole disk, |v_k| <= budget_k and inside the region on E."""
    n = model.states
    return PDCProblem(
        model,
        relaxation=REGULATOR_RELAXATION,
        constraints=[
            DiskPoles(*POLE_DISK),
            InputBound(mu=np.asarray(budget, float)),
            InsideBox(model.limits),
            *extra,
        ],
        objective="ellipsoid",
        shape=np.r_[np.full(n - 4, model.integral_scale), np.ones(4)]
        * TRACKING_SHAPE[6 - n :],
        solver_options=REGULATOR_SOLVER_OPTIONS,
    )


def tracking_problem(
    params=PAPER_PARAMS, path: LPath = DEFAULT_PATH, integral: bool = True
) -> tuple:
    """Build the tracking LMIs on :func:`tspaper.arm.models.tracking_error_model`.

    Constraints: the pole disk :data:`POLE_DISK`; |v_k| <= budget_k on the
    guaranteed ellipsoid, budget = :func:`torque_limits` −
    :func:`feedforward_bound` (so |u_k| <= the limits there); the ellipsoid
    inside the error region (the integral states free); objective: the
    largest ellipsoid of shape :data:`TRACKING_SHAPE`. Relaxation: the
    regulator's (:data:`REGULATOR_RELAXATION`). The decay rate is the DPP
    parameter.

    Returns
    -------
    problem : PDCProblem
    limit, feedforward, budget : ndarray (2,)

    Raises
    ------
    ValueError
        If the feedforward bound exceeds a torque limit.
    """
    from .models import tracking_error_model

    model = tracking_error_model(params, path, integral=integral)
    limit = torque_limits(params)
    ff = feedforward_bound(params, model)
    budget = limit - ff
    if np.any(budget <= 0):
        raise ValueError("the feedforward alone can exceed the torque limits")
    return _tracking_lmis(model, budget), limit, ff, budget


@lru_cache(maxsize=8)
def _tracking_compiled(params, path: LPath, integral: bool) -> tuple:
    """:func:`tracking_problem`, compiled once per (params, path, integral)."""
    out = tracking_problem(params, path, integral)
    out[0].compile()
    return out


@lru_cache(maxsize=128)
def _tracking_solve(params, path: LPath, alpha: float, integral: bool):
    """One solve at ``alpha``: the :class:`TrackingDesign`, or the exception."""
    from ..ts.lmi import InfeasibleLMI, LMINumericalError

    prob, limit, ff, budget = _tracking_compiled(params, path, integral)
    try:
        pdc = prob.solve(alpha)
    except (InfeasibleLMI, LMINumericalError) as exc:
        return exc
    return TrackingDesign(pdc, limit, ff, budget, SAMPLE_PERIOD, 1.0)


def tracking_error_design(
    params=PAPER_PARAMS,
    path: LPath = DEFAULT_PATH,
    alpha: float = REGULATOR_ALPHA,
    integral: bool = True,
) -> TrackingDesign:
    """Design the certified T-S tracking law on the tracking-error model.

    The book's LMI recipe (:func:`tracking_problem`) at decay rate
    ``alpha``; the LMIs are compiled once per (params, path, integral) and
    each solve is cached, so a sweep over α is one compile and one solve per
    α. The design is certified by the solver and the numpy re-check of every
    block; it is continuous-time: its 1 kHz check is :func:`sampled_rate`.

    Raises
    ------
    InfeasibleLMI, LMINumericalError
        If the LMIs are not certified at ``alpha``.
    """
    design = _tracking_solve(params, path, float(alpha), bool(integral))
    if isinstance(design, Exception):
        raise design
    return design


def tracking_error_designs(
    params=PAPER_PARAMS,
    path: LPath = DEFAULT_PATH,
    alphas: tuple = TRACKING_ALPHA_GRID,
    integral: bool = True,
) -> dict:
    """:func:`tracking_error_design` for several α: α -> design, or the exception."""
    return {a: _tracking_solve(params, path, float(a), bool(integral)) for a in alphas}


#: Bandwidths (rad/s) of the guaranteed-cost tracking designs; the largest
#: are where the LMIs stop being certified (tests/test_arm_tracking.py).
TRACKING_COST_OMEGAS = tuple(np.round(np.geomspace(1.5, 7.5, 9), 6))


def lq_weights(params, path: LPath, omega: float) -> tuple[NDArray, NDArray]:
    """Return the LQI family's weights on ξ = (∫e, e, ė), divided by ω⁶.

    Q = diag(1, 1, ω⁻², ω⁻², ω⁻⁴, ω⁻⁴), R = diag(m̄)⁻² / ω⁶, with m̄ the
    diagonal of M at the path start: the weights of :func:`lqi_schedule`
    over ω⁶, which give the same LQR gains.
    """
    if not omega > 0:
        raise ValueError("omega must be positive")
    q0 = path.reference(np.array([0.0]), params).q[0]
    m = np.diagonal(dynamics.mass_matrix(q0, params))
    Q = np.diag([1.0, 1.0, omega**-2, omega**-2, omega**-4, omega**-4])
    return Q, np.diag(1.0 / m**2) / omega**6


@lru_cache(maxsize=64)
def _cost_solve(params, path: LPath, omega: float):
    from scipy.linalg import solve_continuous_are

    from ..ts.lmi import GuaranteedCost, InfeasibleLMI, LMINumericalError

    prob, limit, ff, budget = _tracking_compiled(params, path, True)
    model = prob.model
    Q, R = lq_weights(params, path, omega)
    # Scale the weights so that the LQ ellipsoid of the mean vertex,
    # {ξ : c ξᵀ P ξ <= 1}, just reaches the error region: the cost blocks
    # then act on the same scale as the region and torque constraints.
    # The model's integral states are κ∫e: the weights in its coordinates.
    s = np.r_[np.full(model.offset, model.integral_scale), np.ones(4)]
    Q = Q / np.outer(s, s)
    P = solve_continuous_are(model.A.mean(0), model.B.mean(0), Q, R)
    extent2 = np.diag(np.linalg.inv(P))[2:]
    c = float(np.max(extent2 / model.limits[2:] ** 2))
    cost = GuaranteedCost(c * Q, c * R, nominal=True)
    problem = _tracking_lmis(model, budget, extra=(cost,))
    try:
        pdc = problem.solve(REGULATOR_ALPHA)
    except (InfeasibleLMI, LMINumericalError) as exc:
        return exc
    return TrackingDesign(pdc, limit, ff, budget, SAMPLE_PERIOD, 1.0)


def tracking_cost_design(
    params=PAPER_PARAMS, path: LPath = DEFAULT_PATH, omega: float = 4.0
) -> TrackingDesign:
    """Design a guaranteed-cost T-S tracking law with integral action, knob ω.

    The LMIs of :func:`tracking_problem` (decay rate
    :data:`REGULATOR_ALPHA`, pole disk, torque limits and the ellipsoid in
    the error region, all with the model's proven mismatch bound) plus the
    guaranteed cost :class:`tspaper.ts.lmi.performance.GuaranteedCost` with the LQI
    family's weights (:func:`lq_weights`, scaled to the region): the T-S
    analogue of the LQI, whose gains it approaches on one rule. The cost
    bound covers the nominal blends; the decay rate, the torque limits and
    the region are certified with the mismatch. Each design is compiled and
    solved once per (params, path, ω).

    Raises
    ------
    InfeasibleLMI, LMINumericalError
        If the LMIs are not certified at ``omega``.
    """
    design = _cost_solve(params, path, float(omega))
    if isinstance(design, Exception):
        raise design
    return design


def tracking_cost_designs(
    params=PAPER_PARAMS,
    path: LPath = DEFAULT_PATH,
    omegas: tuple = TRACKING_COST_OMEGAS,
) -> dict:
    """:func:`tracking_cost_design` for several ω: ω -> design, or the exception."""
    return {w: _cost_solve(params, path, float(w)) for w in omegas}


def tracking_states(design: TrackingDesign, n: int = 4000, seed: int = 0) -> NDArray:
    """Random s = (ξ, q_d, q̇_d, q̈_d) for :func:`tspaper.ts.lmi.verify.frozen_check`: (e, ė) in the region, t on the path.

    s is in the model's coordinates (κ∫e, e, ė). The integral states (which
    the model does not depend on) are normal with the ellipsoid's extents.
    """
    model = design.model
    rng = np.random.default_rng(seed)
    lim = model.error_region.box[:, 1]
    e = rng.uniform(-lim, lim, (n, 4))
    parts = [e]
    if model.integral:
        parts.insert(0, rng.normal(size=(n, 2)) * np.sqrt(np.diag(design.pdc.X))[:2])
    t = rng.uniform(0.0, model.path.duration, n)
    ref = model.path.reference(t, model.params)
    return np.concatenate(parts + [ref.q, ref.dq, ref.ddq], -1)


def tracking_frozen_check(design: TrackingDesign, n: int = 4000, seed: int = 0):
    """:func:`tspaper.ts.lmi.verify.frozen_check` of the design on the true error dynamics.

    At :func:`tracking_states`: A_cl = A(ξ, t) − B(q2) Σ h_j F_j with the
    true A (nominal part and the exact mismatch D) and the memberships of
    the measured q2.
    """
    from ..ts.lmi import frozen_check

    model = design.model
    return frozen_check(
        design.pdc,
        model.exact_matrices,
        model.extended_memberships,
        tracking_states(design, n, seed),
    )


#: Fractions of the synthesis rate at which the 1 kHz sampled loop of a tracking
#: design is tried (:func:`tracking_sampled_rate`), largest first.
TRACKING_SAMPLED_FRACTIONS = (1.0, 0.99, 0.95, 0.9, 0.8, 0.5)


def tracking_sampled_rate(
    design: TrackingDesign, fractions: tuple = TRACKING_SAMPLED_FRACTIONS
) -> TrackingDesign:
    """:func:`sampled_rate` of a tracking design, on the grid ``fractions`` × α.

    The same check as the regulator's: the zero-order-hold vertex model at
    :data:`SAMPLE_PERIOD`, memberships frozen over a sample, the uncertainty
    to first order in the period; checked, not proven (issue 20).

    Raises
    ------
    ValueError
        If no rate of the grid is certified.
    """
    a = design.pdc.alpha
    return sampled_rate(design, tuple(a * f for f in fractions))


def lqi_schedule(params, ref, omega: float, every: int = 50) -> tuple[NDArray, NDArray]:
    """LQR gains with integral action along the reference, on ξ = (∫e, e, ė).

    The linearisation of :func:`tspaper.arm.controllers.reference_linearisation`
    (u = τ_d + G(q) − G(q_d) + v, e = q − q_d), augmented with ∫e by
    :func:`tspaper.ts.augment.augment_matrices`. Weights
    Q = diag(ω⁶, ω⁶, ω⁴, ω⁴, ω², ω²), R = diag(m̄)⁻², m̄ the diagonal of M at
    the start: the LQR family's weights of
    :func:`tspaper.arm.controllers.lqr_schedule` with the next power of ω on
    ∫e. On a decoupled joint m q̈ = v, the closed-loop poles are the
    third-order Butterworth pattern −ω, ω e^{±3πj/4}, all of modulus ω, as
    the LQR's ω e^{±5πj/6} (ζ = √3/2) are: ω keeps the meaning of a
    bandwidth, as for the LQR, PID and computed-torque families (tested).
    The law is v = −K(t) ξ.

    Returns
    -------
    times : ndarray (S,)
    gains : ndarray (S, 2, 6)

    Raises
    ------
    ValueError
        If ``omega`` is not positive.
    """
    from ..ts.augment import augment_matrices
    from .controllers import lqr_gain, reference_linearisation, schedule_points

    if not omega > 0:
        raise ValueError("omega must be positive")
    index, points = schedule_points(ref, every)
    A, B = reference_linearisation(params, points)
    Aa, Ba = augment_matrices(A, B, np.eye(4)[:2])
    m = np.diagonal(dynamics.mass_matrix(ref.q[0], params))
    Q = np.diag([omega**6] * 2 + [omega**4] * 2 + [omega**2] * 2)
    R = np.diag(1.0 / m**2)
    gains = np.array([lqr_gain(Aa[i], Ba[i], Q, R) for i in range(len(index))])
    return ref.t[index], gains


def tracking_friction_bound(design: TrackingDesign, friction, lambdas=None):
    """Invariant level of the tracking design under dry friction (S-procedure).

    Dry friction of static level τs enters the error dynamics as
    −M(q)⁻¹ τ_f = B(q) (−τ_f), a matched disturbance with ‖τ_f‖ <= √2 τs
    (Karnopp: |τ_f,k| <= τs on each joint, stuck or sliding).
    :func:`tspaper.ts.lmi.disturbance.disturbance_level` finds the least c
    with V̇ < 0 wherever V > c for every such τ_f, at the design's P and
    gains. If c <= the ellipsoid level (``.fits()``), the guaranteed
    ellipsoid stays invariant with friction, and every trajectory in it
    ends in {ξᵀ X⁻¹ ξ <= c}: a proven ultimate bound. Sharper than
    :func:`friction_ultimate_bound`, which bounds V̇ with the certified
    decay rate alone.

    ``lambdas`` are the S-procedure's λ tried (by default those of
    :func:`~tspaper.ts.lmi.disturbance.disturbance_level`).

    Returns
    -------
    tspaper.ts.lmi.disturbance.DisturbanceLevel
    """
    from ..ts.lmi.disturbance import disturbance_level

    return disturbance_level(
        design.pdc, float(np.sqrt(2.0) * friction.tau_s), lambdas=lambdas
    )


def tracking_certificates(
    params=PAPER_PARAMS,
    path: LPath = DEFAULT_PATH,
    alphas: tuple = TRACKING_ALPHA_GRID,
    integral: bool = True,
    friction=None,
    states: int = 4000,
):
    """Tabulate every check of the tracking designs over decay rates.

    One row per α: the LMI outcome; for a certified design the largest gain
    ‖F_i‖ (physical ξ), the ellipsoid's extents along e1, e2 (and ∫e1), the
    worst values of :func:`tspaper.ts.lmi.verify.simplex_check` and of
    :func:`tracking_frozen_check` at ``states`` states (negative: passed),
    the 1 kHz rate of :func:`tracking_sampled_rate` (nan if none of its grid
    holds), and the dry-friction level of :func:`tracking_friction_bound`
    with whether it fits in the guaranteed set.

    Returns
    -------
    pandas.DataFrame
        Indexed by α.
    """
    import pandas as pd

    from ..ts.lmi import simplex_check
    from .friction import DEFAULT_FRICTION

    friction = DEFAULT_FRICTION if friction is None else friction
    rows = {}
    for a, d in tracking_error_designs(params, path, alphas, integral).items():
        if isinstance(d, Exception):
            status = (
                "infeasible"
                if type(d).__name__ == "InfeasibleLMI"
                else ("numerical failure")
            )
            rows[a] = {"outcome": status}
            continue
        try:
            sampled = tracking_sampled_rate(d).alpha
        except ValueError:
            sampled = float("nan")
        level = tracking_friction_bound(d, friction)
        ext = d.extents()
        o = d.model.offset
        rows[a] = {
            "outcome": "certified",
            "gain": float(max(np.linalg.norm(f, 2) for f in d.F)),
            "extent e1 (rad)": float(ext[o]),
            "extent e2 (rad)": float(ext[o + 1]),
            "extent ∫e1 (rad s)": float(ext[0]) if o else float("nan"),
            "simplex worst": simplex_check(d.pdc).worst,
            "frozen worst": tracking_frozen_check(d, states).worst,
            "sampled alpha (1 kHz)": float(sampled),
            "friction level": level.level,
            "friction fits": level.fits(d.ellipsoid_level),
        }
    return pd.DataFrame(rows).T.rename_axis("alpha")


#: The user's criteria: |q_i| <= SETTLE_TOLERANCE rad within SETTLE_TIME s from any
#: rest state of the guaranteed set, under the torque limits, at 1 kHz.
SETTLE_TOLERANCE = 0.01
SETTLE_TIME = 3.0
#: Decay rates (1/s) :func:`choose_design` tries.
CHOICE_ALPHAS = tuple(round(1.0 + 0.1 * k, 1) for k in range(11))
#: The rate :func:`choose_design` picks on the paper's arm (a test re-derives it).
CHOSEN_ALPHA = 1.4


@dataclass(frozen=True)
class RestGuarantee:
    """What the guaranteed ellipsoid {eᵀ P e <= c} says about rest states.

    Attributes
    ----------
    projections : ndarray (4,)
        sqrt(c X_kk): the largest |e_k| anywhere in the set.
    rest_extents : ndarray (2,)
        The largest |q_k − q_k*| at rest with the other angle at q*
        (the slice q̇ = 0).
    rest_box : float
        The largest β with every rest state |q_k − q_k*| <= β inside the set.
    """

    projections: NDArray
    rest_extents: NDArray
    rest_box: float


def rest_guarantee(design: RegulatorDesign) -> RestGuarantee:
    """:class:`RestGuarantee` of a design: a box lies in the ellipse iff its corners do."""
    c = design.ellipsoid_level
    P = design.pdc.lyapunov
    Pq = P[:2, :2]
    corners = np.array([[1.0, 1.0], [1.0, -1.0]])
    beta = float(np.sqrt(c / np.einsum("ni,ij,nj->n", corners, Pq, corners).max()))
    return RestGuarantee(
        ellipsoid_extents(design.X, c),
        np.sqrt(c / np.diag(Pq)),
        beta,
    )


def guaranteed_settle_time(
    design: RegulatorDesign, tolerance: float = SETTLE_TOLERANCE
) -> float:
    """Time after which |q_k − q_k*| <= tolerance from any start in the set (s).

    V(t) <= e^{−2αt} c, so |e_k(t)| <= e^{−αt} sqrt(c X_kk); α is
    :attr:`RegulatorDesign.alpha` (the continuous-time rate; the sampled loop
    is checked in simulation, see :mod:`tspaper.arm.sampling`).
    """
    ext = rest_guarantee(design).projections[:2].max()
    return float(max(np.log(ext / tolerance), 0.0) / design.alpha)


def fastest_modes(design: RegulatorDesign) -> dict:
    """Max |λ| of A_i − B_i F_j: diagonal pairs, all pairs, and diagonal with Δ at its vertices.

    The pole disk binds the blended nominal loops Σ h_i h_j (A_i − B_i F_j)
    for each fixed h (the diagonal pairs are the blends at the vertices); it
    does not bind the off-diagonal pairs alone nor the uncertainty.
    """
    import itertools

    from ..ts.lmi import closed_loop_eigenvalues

    pdc = design.pdc
    eig = np.abs(closed_loop_eigenvalues(pdc))
    r = pdc.rules
    unc = pdc.uncertainty
    worst_unc = 0.0
    if unc is not None:
        for d in itertools.product([-1.0, 1.0], repeat=unc.channels):
            dA = unc.matrix(np.array(d))
            for i in range(r):
                Acl = pdc.A[i] + dA - pdc.B[i] @ pdc.F[i]
                worst_unc = max(worst_unc, float(np.abs(np.linalg.eigvals(Acl)).max()))
    return {
        "diagonal pairs": float(eig[np.arange(r), np.arange(r)].max()),
        "all pairs": float(eig.max()),
        "diagonal, uncertainty at its vertices": worst_unc,
    }


@dataclass(frozen=True)
class DesignChoice:
    """:func:`choose_design`: the trade-off scanned and the design chosen.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per decay rate: outcome, rest box, projections, guaranteed
        settle time, gain norm, whether the criteria hold.
    alpha : float or None
        The chosen rate (None if no rate meets the criteria).
    design : RegulatorDesign or None
    """

    table: object
    alpha: float | None
    design: RegulatorDesign | None


def choose_design(
    params=PAPER_PARAMS,
    tolerance: float = SETTLE_TOLERANCE,
    settle_time: float = SETTLE_TIME,
    alphas: tuple = CHOICE_ALPHAS,
) -> DesignChoice:
    """Pick the design point by the criteria, from the decay-rate end of the trade-off.

    Criteria: |q − q*| <= ``tolerance`` within ``settle_time`` from any start
    in the guaranteed set (:func:`guaranteed_settle_time`), under the torque
    limits (the LMIs impose them on the set). Among the rates of ``alphas``
    that meet them, the one with the largest rest box
    (:func:`rest_guarantee`) is chosen.
    """
    import pandas as pd

    prob, offset, limit = _set_point_problem(params, (0.0, 0.0))
    rows, best = {}, (None, None, -1.0)
    for a in alphas:
        out = prob.try_solve(a)
        if out.design is None:
            rows[a] = {"outcome": out.status}
            continue
        d = RegulatorDesign(out.design, np.zeros(4), offset, limit, SAMPLE_PERIOD, 1.0)
        g = rest_guarantee(d)
        ts = guaranteed_settle_time(d, tolerance)
        meets = ts <= settle_time
        rows[a] = {
            "outcome": out.status,
            "rest box (rad)": g.rest_box,
            "|q1| projection (rad)": g.projections[0],
            "|q2| projection (rad)": g.projections[1],
            "guaranteed settle time (s)": ts,
            "gain norm (N m/rad)": out.design.gain_norm,
            "meets the criteria": bool(meets),
        }
        if meets and g.rest_box > best[2]:
            best = (a, d, g.rest_box)
    table = pd.DataFrame(rows).T
    table.index.name = "alpha (1/s)"
    return DesignChoice(table, best[0], best[1])


@lru_cache(maxsize=4)
def certified_design(params=PAPER_PARAMS) -> RegulatorDesign:
    """Design the regulator worth running: the point chosen by the stated criteria.

    :func:`set_point_design` at :data:`CHOSEN_ALPHA`, the rate
    :func:`choose_design` picks for |q| <= :data:`SETTLE_TOLERANCE` rad within
    :data:`SETTLE_TIME` s from any rest state of its guaranteed set, under
    the torque limits. Proven in continuous time on its set; the loop sampled
    at 1 kHz is checked in simulation (:func:`settle_runs`), not proven
    (:func:`tspaper.arm.sampling.sampled_proof` refuses it).
    """
    return set_point_design(params, (0.0, 0.0), CHOSEN_ALPHA)


def settle_runs(
    design: RegulatorDesign, t_final: float = SETTLE_TIME + 1.0, params=PAPER_PARAMS
):
    """Run the true arm from the corners of the rest box, at 1 kHz with saturation.

    Returns
    -------
    runs : list
    settle : ndarray
        Per run, the first time after which |q − q*| <= SETTLE_TOLERANCE stays.
    """
    beta = rest_guarantee(design).rest_box
    starts = design.set_point + np.array(
        [[s1 * beta, s2 * beta, 0.0, 0.0] for s1 in (-1, 1) for s2 in (-1, 1)]
    )
    runs = regulation_runs(design, starts, t_final, params)
    settle = []
    for r in runs:
        err = np.abs(r.x[:, :2] - design.set_point[:2]).max(axis=1)
        out = np.nonzero(err > SETTLE_TOLERANCE)[0]
        settle.append(
            0.0 if len(out) == 0 else float(r.t[min(out[-1] + 1, len(r.t) - 1)])
        )
    return runs, np.array(settle)


@dataclass(frozen=True)
class DescriptorRegulator:
    """A descriptor-form regulator to the origin, with the fields the regulator tools read.

    Attributes
    ----------
    pdc : tspaper.ts.lmi.DescriptorDesign
    torque_limit : ndarray (2,)
    sample_period : float
    """

    pdc: object
    torque_limit: NDArray
    sample_period: float = SAMPLE_PERIOD
    ellipsoid_level: float = 1.0
    set_point: NDArray = field(default_factory=lambda: np.zeros(4))
    offset: NDArray = field(default_factory=lambda: np.zeros(2))

    X = property(lambda self: self.pdc.X1, doc="LMI variable X1; V = eᵀ X1⁻¹ e.")
    F = property(lambda self: self.pdc.F, doc="Gains F_jk, shape (r, s, 2, 4).")
    alpha = property(lambda self: self.pdc.alpha, doc="Certified decay rate (1/s).")

    def gain(self, e: ArrayLike) -> NDArray:
        """Blended gain Σ_j Σ_k h_j v_k F_jk at the error e."""
        return self.pdc.gain(e)


def descriptor_choice(
    params=PAPER_PARAMS,
    tolerance: float = SETTLE_TOLERANCE,
    settle_time: float = SETTLE_TIME,
    alphas: tuple = CHOICE_ALPHAS,
) -> DescriptorRegulator | None:
    """Design the descriptor form with the pole disk at the smallest rate meeting the criteria.

    The rest box shrinks as the rate grows, so the smallest rate that meets
    :func:`guaranteed_settle_time` <= ``settle_time`` has the largest box.
    """
    from ..ts.lmi import InfeasibleLMI, LMINumericalError

    limit = torque_limits(params)
    for a in sorted(alphas):
        try:
            pdc = descriptor_design(params, a, disk=POLE_DISK)
        except (InfeasibleLMI, LMINumericalError):
            continue
        d = DescriptorRegulator(pdc, limit)
        if guaranteed_settle_time(d, tolerance) <= settle_time:
            return d
    return None


def form_comparison(params=PAPER_PARAMS):
    """Compare the two forms, each at its design point for the stated criteria.

    Returns
    -------
    pandas.DataFrame
        Per form: decay rate, rest box, projections, guaranteed and simulated
        (1 kHz, saturated, from the rest-box corners) settle times, peak
        torques, gain norm, fastest vertex mode, and what is known of the
        sampled loop.
    """
    import pandas as pd

    from ..ts.lmi import descriptor_vertex_loops
    from .sampling import PROVEN_PERIOD

    rows = {}
    forms = {
        "gravity as premises (certified_design)": certified_design(params),
        "descriptor, pole disk": descriptor_choice(params),
    }
    for name, d in forms.items():
        if d is None:
            rows[name] = {"decay rate (1/s)": float("nan")}
            continue
        g = rest_guarantee(d)
        runs, settle = settle_runs(d, params=params)
        peak = np.max([np.abs(r.u).max(axis=0) for r in runs], axis=0)
        if isinstance(d, RegulatorDesign):
            fastest = fastest_modes(d)["diagonal pairs"]
            sampled = f"proven at {1e-3 / PROVEN_PERIOD:g} kHz; 1 kHz checked"
        else:
            fastest = descriptor_vertex_loops(d.pdc)[0]
            sampled = "1 kHz checked in simulation; no proof"
        rows[name] = {
            "decay rate (1/s)": d.alpha,
            "rest box (rad)": g.rest_box,
            "|q1| projection (rad)": g.projections[0],
            "|q2| projection (rad)": g.projections[1],
            "guaranteed settle (s)": guaranteed_settle_time(d),
            "simulated settle (s)": float(settle.max()),
            "peak |tau1| (N m)": peak[0],
            "peak |tau2| (N m)": peak[1],
            "gain norm (N m/rad)": d.pdc.gain_norm,
            "fastest vertex mode (1/s)": fastest,
            "sampled loop": sampled,
        }
    return pd.DataFrame(rows).T
