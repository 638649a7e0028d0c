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

from dataclasses import dataclass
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
def certified_design(params=PAPER_PARAMS) -> RegulatorDesign:
    """Design the regulator to the origin (arm hanging down) that the arm can run.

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
):
    """Design the descriptor regulator: decay rate, torque bound, largest ellipsoid.

    No pole-region constraint: the descriptor LMIs of
    :mod:`tspaper.ts.lmi.descriptor` do not have one yet.
    """
    from ..ts.lmi import design_descriptor_pdc
    from .models import descriptor_model

    return design_descriptor_pdc(
        descriptor_model(params, region),
        alpha,
        input_bound=torque_limits(params),
        inside=region.box[:, 1],
        shape=REGULATOR_SHAPE,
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
#: Decay rates (1/s) tried for the tracking designs' range (see the tests).
TRACKING_ALPHA_GRID = (0.2, 0.5, 1.0, 2.0, 3.0, 5.0, 7.0, 10.0, 15.0, 20.0)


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
    (:class:`tspaper.arm.models.TrackingErrorModel`).

    Attributes
    ----------
    pdc : PDCDesign
        The LMI certificate on ξ.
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

    F = property(lambda self: self.pdc.F, doc="Gains F_i, shape (r, 2, n).")
    X = property(lambda self: self.pdc.X, doc="LMI variable; V = ξᵀ X⁻¹ ξ.")
    model = property(lambda self: self.pdc.model, doc="The tracking-error model.")
    alpha = RegulatorDesign.alpha
    integral = property(lambda self: self.pdc.model.integral, doc="With ∫e.")

    def gain(self, x: ArrayLike) -> NDArray:
        """Blended gain Σ h_i F_i at the MEASURED arm state x (..., 4), shape (..., 2, n)."""
        return self.pdc.gain(x)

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
        shape=TRACKING_SHAPE[6 - n :],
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
    P = solve_continuous_are(model.A.mean(0), model.B.mean(0), Q, R)
    extent2 = np.diag(np.linalg.inv(P))[2:]
    c = float(np.max(extent2 / model.limits[2:] ** 2))
    cost = GuaranteedCost(c * Q, c * R)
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
    guaranteed cost :class:`tspaper.ts.lmi.GuaranteedCost` with the LQI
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
    """Random s = (ξ, q_d, q̇_d, q̈_d) for :func:`frozen_check`: (e, ė) in the region, t on the path.

    The integral states (which the model does not depend on) are normal with
    the ellipsoid's extents.
    """
    model = design.model
    rng = np.random.default_rng(seed)
    lim = model.error_region.box[:, 1]
    e = rng.uniform(-lim, lim, (n, 4))
    parts = [e]
    if model.integral:
        parts.insert(0, rng.normal(size=(n, 2)) * design.extents()[:2])
    t = rng.uniform(0.0, model.path.duration, n)
    ref = model.path.reference(t, model.params)
    return np.concatenate(parts + [ref.q, ref.dq, ref.ddq], -1)


def tracking_frozen_check(design: TrackingDesign, n: int = 4000, seed: int = 0):
    """:func:`tspaper.ts.lmi.frozen_check` of the design on the true error dynamics.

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
    :func:`tspaper.ts.augment_matrices`. Weights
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
