"""A fair comparison of tracking controllers: equal knowledge, equal effort, many arms.

Each controller *family* is a law with one tuning knob (a gain scale or a
bandwidth). :func:`frontiers` sweeps every knob on the nominal arm and
:func:`pareto_front` keeps the non-dominated points of tracking error
against effort; :func:`fair_comparison` takes the effort of the certified
T-S design as the budget and picks each family's best point within it; :func:`monte_carlo` runs those operating points on the same
seeded sample of perturbed arms (:func:`sample_arms`). Everything runs on
the batched simulator, :mod:`tspaper.arm.batch`, with all families stacked
in one batch (:class:`Stack`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields, replace
from functools import cached_property, lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..cache import cached
from ..ts.region import Region
from . import designs
from .batch import ArmBatch, BatchResult, simulate_batch
from .controllers import (
    PID,
    ComputedTorque,
    LQRTracking,
    PDCTracking,
    clipped_memberships,
    lqr_schedule,
    pid_gains,
    unchecked_memberships,
)
from .friction import DEFAULT_FRICTION, Stribeck
from .kernel import KernelLaw
from .params import PAPER_PARAMS, RobotParams
from .simulate import SensorNoise, kernel_law
from .trajectory import DEFAULT_PATH, LPath

__all__ = [
    "Setup",
    "Family",
    "FAMILIES",
    "Stack",
    "Frontier",
    "frontiers",
    "pareto_front",
    "FairComparison",
    "fair_comparison",
    "run_families",
    "tile_arms",
    "with_tip_payload",
    "ArmSample",
    "sample_arms",
    "monte_carlo",
    "CONDITIONS",
    "TOLERANCE",
    "REFERENCE_FAMILY",
    "tracking_error",
    "SENSOR_NOISE",
    "PLANT_STEP",
    "fair_summary",
    "available_families",
    "BASELINE_FAMILY",
    "COSTS",
    "TS_TRACKING_FAMILIES",
    "frontier_ratios",
    "best_ts_family",
    "refined_grid",
    "GridCheck",
    "grid_check",
    "gap_decomposition",
    "tracking_design_of",
    "SchedulingCheck",
    "scheduling_check",
    "frontier_curve",
    "frontier_error",
    "FrontierRatio",
    "frontier_ratio",
    "monte_carlo_summary",
    "operating_points",
    "ref_times",
]

#: The family whose designed operating point sets the effort level.
REFERENCE_FAMILY = "ts"
#: RMSE tolerance (rad) on each joint angle for a run to count as tracking.
TOLERANCE = 1e-2
#: Monte Carlo conditions: (controller rate in Hz, saturate at the torque limits).
CONDITIONS = {
    "1 kHz, saturated": (1000.0, True),
    "1 kHz, unsaturated": (1000.0, False),
    "500 Hz, saturated": (500.0, True),
    "250 Hz, saturated": (250.0, True),
}
#: Plant step (s) in every condition: the RK4 step does not change with the rate. With
#: sensor noise the torque jumps at every sample and joints stick and slip more often.
#: Halving 0.5 ms moves the operating points' tracking errors by at most a few per
#: cent, most for the smallest errors (the comparison chapter's convergence check).
PLANT_STEP = 5e-4
#: Measurement noise of the comparison: the quantisation noise of a 16-bit encoder
#: (2π/2¹⁶/√12 rad) on the angles, and 0.01 rad/s on a filtered velocity estimate.
SENSOR_NOISE = SensorNoise(sigma=(2.8e-5, 2.8e-5, 1e-2, 1e-2), seed=11)


def tracking_error(rmse: ArrayLike) -> NDArray:
    """Joint-angle tracking error sqrt(RMSE_q1² + RMSE_q2²) from (..., 4) RMSE rows."""
    rmse = np.asarray(rmse, float)
    return np.hypot(rmse[..., 0], rmse[..., 1])


@dataclass(frozen=True)
class Setup:
    """What every controller may know, and the nominal test conditions.

    Attributes
    ----------
    params : RobotParams
        The nominal model (the plant of the frontiers, the controllers' model always).
    path : LPath
    noise : SensorNoise or None
        Measurement noise, the same sequence for every controller.
    friction : Stribeck
        Friction of the nominal arm (the Monte Carlo draws its own).
    plant_step : float
        RK4 step of the plant (s), the same at every controller rate.
    printed_pid : tuple of 3 floats, optional
        Gains (k_P, k_I, k_D) of a given PID, in the sign convention of
        :class:`~tspaper.arm.controllers.PID`: the family ``"pid"`` scales
        them. The article's are passed in by
        :func:`tspaper.paper.audit.comparison_setup`; without them the family
        is left out.
    new : RegulatorDesign
        The certified regulator at the path start
        (:func:`~tspaper.arm.designs.path_design`).
    old : PDCDesign
        The first version's tracking gains
        (:func:`~tspaper.arm.designs.tracking_design`).
    """

    params: RobotParams = PAPER_PARAMS
    path: LPath = DEFAULT_PATH
    noise: SensorNoise | None = SENSOR_NOISE
    friction: Stribeck = DEFAULT_FRICTION
    plant_step: float = PLANT_STEP
    printed_pid: tuple | None = None

    def __getstate__(self) -> dict:
        # The fields only: the designs cached on the instance are rebuilt on
        # demand, and the disk cache keys a Setup by what it states.
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def __setstate__(self, state: dict) -> None:
        for name, value in state.items():
            object.__setattr__(self, name, value)

    @cached_property
    def new(self):
        """The certified regulator at the path start."""
        return designs.path_design(self.params, self.path)

    def designs(self, alphas: tuple) -> dict:
        """Certified T-S designs at the path start for several decay rates."""
        return designs.path_designs(self.params, self.path, alphas)

    @cached_property
    def old(self):
        """The first version's tracking gains."""
        return designs.tracking_design(self.params)

    @cached_property
    def start(self) -> NDArray:
        """Joint angles at the start of the path."""
        return self.path.reference(np.array([0.0]), self.params).q[0]

    @cached_property
    def certified_region(self) -> Region:
        """The new design's region, in absolute states: |q − q*| <= 1.5 rad, |q̇| <= 3 rad/s."""
        box = self.new.region.box + self.new.set_point[:, None]
        return Region(box, name="certified (path start)")

    @property
    def torque_limit(self) -> NDArray:
        """Torque limits (N m) of the certified regulator, per joint."""
        return self.new.torque_limit

    def substeps(self, rate: float = 1000.0) -> int:
        """RK4 plant steps per controller sample at ``rate``."""
        return max(1, int(round(1.0 / (rate * self.plant_step))))

    def single_run(self, controller, rate: float = 1000.0, **options):
        """Run the single-run loop once on the nominal arm.

        The loop is :func:`tspaper.arm.simulate.simulate`, with this setup's
        path, friction, noise and plant step.
        """
        from .simulate import simulate

        return simulate(
            controller,
            params=self.params,
            path=self.path,
            friction=self.friction,
            rate=rate,
            substeps=self.substeps(rate),
            noise=self.noise,
            **options,
        )


def _pid_family(compensation):
    def build(setup: Setup, knob: NDArray):
        kp, ki, kd = pid_gains(setup.params, knob, setup.start)
        return PID(
            kp,
            ki,
            kd,
            params=setup.params,
            compensation=compensation,
            name=f"pid+{compensation}",
        )

    return build


def _printed_pid(setup: Setup, knob: NDArray):
    if setup.printed_pid is None:
        raise ValueError(
            "the family 'pid' scales given gains: set Setup.printed_pid "
            "(tspaper.paper.audit.comparison_setup passes the article's)"
        )
    kp, ki, kd = (float(g) for g in setup.printed_pid)
    s = np.asarray(knob, float)[:, None]
    return PID(s * kp, s * ki, s * kd, name="pid")


def _ct(setup: Setup, knob: NDArray):
    return ComputedTorque(setup.params, omega=np.asarray(knob, float)[:, None])


@lru_cache(maxsize=64)
def _lqr_gains(
    params: RobotParams, path: LPath, omega: float
) -> tuple[NDArray, NDArray]:
    t = np.arange(int(round(path.duration / PLANT_STEP)) + 1) * PLANT_STEP
    return lqr_schedule(params, path.reference(t, params), omega, every=100)


def _lqr(setup: Setup, knob: NDArray):
    schedules = [
        _lqr_gains(setup.params, setup.path, float(w)) for w in np.atleast_1d(knob)
    ]
    return LQRTracking(
        setup.params, schedules[0][0], np.stack([g for _, g in schedules])
    )


def _ts(setup: Setup, knob: NDArray):
    found = setup.designs(tuple(float(a) for a in np.atleast_1d(knob)))
    bad = {a: d for a, d in found.items() if isinstance(d, Exception)}
    if bad:
        raise ValueError(f"no certified T-S design at alpha = {sorted(bad)}")
    d = found[float(np.atleast_1d(knob)[0])]
    gains = np.stack([found[a].F for a in found])
    return PDCTracking(
        setup.params,
        gains,
        clipped_memberships(d.model),
        name="ts",
        set_point=d.set_point,
    )


def _certified_law(setup: Setup, found: dict, knobs: tuple, name: str):
    """Return a PDC tracking law with one certified design per knob value (gains on ξ)."""
    bad = sorted(k for k, d in found.items() if isinstance(d, Exception))
    if bad:
        raise ValueError(f"no certified {name} design at knob = {bad}")
    gains = np.stack([found[k].F for k in knobs])
    return PDCTracking(
        setup.params, gains, clipped_memberships(found[knobs[0]].model), name=name
    )


def _tracking(integral: bool, name: str):
    def build(setup: Setup, knob: NDArray):
        alphas = tuple(float(a) for a in np.atleast_1d(knob))
        found = designs.tracking_error_designs(
            setup.params, setup.path, alphas, integral
        )
        return _certified_law(setup, found, alphas, name)

    return build


def _tracking_cost(setup: Setup, knob: NDArray):
    omegas = tuple(float(w) for w in np.atleast_1d(knob))
    found = designs.tracking_cost_designs(setup.params, setup.path, omegas)
    return _certified_law(setup, found, omegas, "ts+I LQ")


def _ct_pid(setup: Setup, knob: NDArray):
    return ComputedTorque.with_pid(setup.params, np.asarray(knob, float)[:, None])


@lru_cache(maxsize=64)
def _lqi_gains(
    params: RobotParams, path: LPath, omega: float
) -> tuple[NDArray, NDArray]:
    t = np.arange(int(round(path.duration / PLANT_STEP)) + 1) * PLANT_STEP
    return designs.lqi_schedule(params, path.reference(t, params), omega, every=100)


def _lqi(setup: Setup, knob: NDArray):
    schedules = [
        _lqi_gains(setup.params, setup.path, float(w)) for w in np.atleast_1d(knob)
    ]
    return LQRTracking(
        setup.params, schedules[0][0], np.stack([g for _, g in schedules]), name="lqi"
    )


def _ts_old(setup: Setup, knob: NDArray):
    d = setup.old
    return PDCTracking(
        setup.params,
        d.F,
        unchecked_memberships(d.model),
        name="ts-old",
        scale=np.asarray(knob, float)[:, None, None],
    )


@dataclass(frozen=True)
class Family:
    """A controller law with one tuning knob.

    Attributes
    ----------
    name, label : str
    knowledge : str
        The model knowledge the law uses.
    knob : str
        What is swept: a gain scale or a bandwidth.
    grid : tuple of float
        The swept values.
    fixed : float or None
        A value given from outside (printed or designed gains), or None when
        the operating point is the best swept point within the effort budget.
    build : callable
        ``build(setup, knob_values) -> controller`` with one set of gains per arm.
    """

    name: str
    label: str
    knowledge: str
    knob: str
    grid: tuple
    fixed: float | None
    build: Callable = field(repr=False)


_SCALES = tuple(np.round(np.geomspace(0.25, 4.0, 9), 6))
_BANDWIDTHS = tuple(np.round(np.geomspace(2.0, 128.0, 13), 6))
#: Decay rates of the certified T-S family; each point is its own certified design.
_ALPHAS = (0.2, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0)
#: Decay rates of the tracking-error designs, up to the largest certified one
#: (16 1/s with the integral, 36 1/s without; tests/test_arm_tracking.py).
_TRACKING_ALPHAS_I = tuple(np.round(np.geomspace(0.2, 12.0, 13), 6))
_TRACKING_ALPHAS = tuple(np.round(np.geomspace(0.2, 32.0, 12), 6))

FAMILIES: dict[str, Family] = {
    f.name: f
    for f in (
        Family(
            "pid", "PID as printed", "none", "gain scale s", _SCALES, 1.0, _printed_pid
        ),
        Family(
            "pid+G",
            "PID + gravity compensation",
            "G(q)",
            "bandwidth ω (rad/s)",
            _BANDWIDTHS,
            None,
            _pid_family("gravity"),
        ),
        Family(
            "pid+FF",
            "PID + the T-S feedforward",
            "τ_d, G(q)",
            "bandwidth ω (rad/s)",
            _BANDWIDTHS,
            None,
            _pid_family("feedforward"),
        ),
        Family(
            "ct",
            "computed torque",
            "M, C, K, G",
            "bandwidth ω (rad/s)",
            _BANDWIDTHS,
            None,
            _ct,
        ),
        Family(
            "lqr",
            "gain-scheduled LQR",
            "τ_d, G(q), linearisation",
            "bandwidth ω (rad/s)",
            _BANDWIDTHS,
            None,
            _lqr,
        ),
        Family(
            "ct+pid",
            "computed torque + PID outer loop",
            "M, C, K, G",
            "bandwidth ω (rad/s)",
            _BANDWIDTHS,
            None,
            _ct_pid,
        ),
        Family(
            "lqi",
            "gain-scheduled LQR + integral (LQI)",
            "τ_d, G(q), linearisation",
            "bandwidth ω (rad/s)",
            _BANDWIDTHS,
            None,
            _lqi,
        ),
        Family(
            "ts+I",
            "T-S PDC + integral, certified on the tracking error",
            "τ_d, G(q), T-S error model",
            "decay rate α (1/s)",
            _TRACKING_ALPHAS_I,
            None,
            _tracking(True, "ts+I"),
        ),
        Family(
            "ts+I LQ",
            "T-S PDC + integral, guaranteed cost, certified on the tracking error",
            "τ_d, G(q), T-S error model",
            "bandwidth ω (rad/s)",
            designs.TRACKING_COST_OMEGAS,
            None,
            _tracking_cost,
        ),
        Family(
            "ts-err",
            "T-S PDC, certified on the tracking error, no integral",
            "τ_d, G(q), T-S error model",
            "decay rate α (1/s)",
            _TRACKING_ALPHAS,
            None,
            _tracking(False, "ts-err"),
        ),
        Family(
            "ts",
            "T-S PDC, certified gains",
            "τ_d, G(q), T-S model",
            "decay rate α (1/s)",
            _ALPHAS,
            designs.REGULATOR_ALPHA,
            _ts,
        ),
        Family(
            "ts-old",
            "T-S PDC, first version's gains",
            "τ_d, G(q), T-S model",
            "gain scale s",
            _SCALES,
            1.0,
            _ts_old,
        ),
    )
}


class Stack:
    """Several batched controllers side by side: each drives its own slice of the batch.

    Parameters
    ----------
    parts : sequence of (controller, size)
    """

    def __init__(self, parts) -> None:
        self.parts = [c for c, _ in parts]
        edges = np.cumsum([0] + [int(n) for _, n in parts])
        self.slices = [slice(a, b) for a, b in zip(edges[:-1], edges[1:])]
        self.size = int(edges[-1])

    def prepare(self, ref) -> None:
        """Prepare every part for the reference ``ref``."""
        for c in self.parts:
            c.prepare(ref)

    def __call__(self, k, x, ref, dt) -> NDArray:
        """Return the (B, 2) torques, each part on its own slice of ``x``."""
        u = np.empty((len(x), 2))
        for c, sl in zip(self.parts, self.slices):
            u[sl] = c(k, x[sl], ref, dt)
        return u

    def kernel_law(self, ref, dt: float, size: int):
        """Return the parts' kernel laws side by side, or None if a part has none."""
        if size != self.size:
            raise ValueError(f"the stack drives {self.size} arms, not {size}")
        laws = [
            kernel_law(c, ref, dt, sl.stop - sl.start)
            for c, sl in zip(self.parts, self.slices)
        ]
        return None if any(law is None for law in laws) else KernelLaw.concatenate(laws)

    def split(self, result: BatchResult) -> list[BatchResult]:
        """Cut a batch result into one per part."""
        return [result.take(sl) for sl in self.slices]


def pareto_front(cost: ArrayLike, error: ArrayLike) -> NDArray:
    """Return the indices of the non-dominated points (lower cost and error are better).

    A point is dominated if another has cost <= and error <= with one strict.
    Non-finite points are never on the front. The indices come sorted by cost.

    Examples
    --------
    >>> pareto_front([1, 2, 3, 4], [4, 2, 3, 1]).tolist()
    [0, 1, 3]
    """
    c, e = np.asarray(cost, float), np.asarray(error, float)
    ok = np.isfinite(c) & np.isfinite(e)
    keep = []
    for i in np.flatnonzero(ok):
        dominated = ok & (c <= c[i]) & (e <= e[i]) & ((c < c[i]) | (e < e[i]))
        if not dominated.any():
            keep.append(i)
    keep = np.array(keep, int)
    return keep[np.lexsort((e[keep], c[keep]))] if len(keep) else keep


@dataclass(frozen=True)
class Frontier:
    """One family's sweep on the nominal arm: knob values and outcomes."""

    family: str
    knob: NDArray
    result: BatchResult

    def cost(self, kind: str = "corrective_effort") -> NDArray:
        """``"corrective_effort"``, ``"effort"`` or ``"peak_torque"`` of each point."""
        return getattr(self.result, kind)

    @property
    def error(self) -> NDArray:
        """Joint-angle tracking error of each point (:func:`tracking_error`)."""
        return tracking_error(self.result.rmse)

    def front(self, kind: str = "corrective_effort") -> NDArray:
        """Return the indices of the Pareto-optimal points, sorted by cost."""
        return pareto_front(self.cost(kind), self.error)

    def point(self, j: int) -> BatchResult:
        """Return the run of swept point ``j`` alone (a batch of one)."""
        return self.result.take(slice(j, j + 1))

    def best_within(self, budget: float, kind: str = "corrective_effort") -> int | None:
        """Index of the swept point with the least error among those costing <= ``budget``.

        Of equal errors the cheapest is taken, so the point is on the Pareto
        front. None if no point is within the budget.
        """
        cost, err = self.cost(kind), self.error
        ok = np.flatnonzero((cost <= budget) & np.isfinite(err))
        if len(ok) == 0:
            return None
        return int(ok[np.lexsort((cost[ok], err[ok]))[0]])


def run_families(
    setup: Setup,
    picks: Mapping[str, ArrayLike],
    arms: ArmBatch | None = None,
    *,
    rate: float = 1000.0,
    torque_limit=None,
    keep: bool = False,
) -> dict[str, BatchResult]:
    """Run each family at its knob values, all in one stacked batch.

    Without ``arms``, every run is on the nominal arm; with ``arms``, each
    family runs one controller (a single knob value) on every arm.
    """
    parts, names = [], []
    for name, knob in picks.items():
        knob = np.atleast_1d(np.asarray(knob, float))
        n = len(knob) if arms is None else arms.size
        parts.append((FAMILIES[name].build(setup, knob), n))
        names.append(name)
    stack = Stack(parts)
    if arms is None:
        plants, period = ArmBatch.of(setup.params, setup.friction, size=stack.size), 1
    else:
        plants, period = tile_arms(arms, len(parts)), arms.size
    res = simulate_batch(
        stack,
        plants,
        model=setup.params,
        path=setup.path,
        rate=rate,
        substeps=setup.substeps(rate),
        torque_limit=torque_limit,
        region=setup.certified_region,
        noise=setup.noise,
        noise_period=period,
        keep=keep,
    )
    return dict(zip(names, stack.split(res)))


def tile_arms(arms: ArmBatch, times: int) -> ArmBatch:
    """Return ``arms`` repeated ``times`` times, as one batch (one copy per family)."""

    def rep(v):
        return np.tile(v, times)

    return ArmBatch(
        arms.params * times,
        tuple(rep(c) for c in arms.coeffs),
        rep(arms.k1),
        rep(arms.k2),
        rep(arms.tau_s),
        rep(arms.tau_c),
        rep(arms.v_s),
        rep(arms.v_stick),
    )


def available_families(setup: Setup) -> list[str]:
    """Return the families the setup can build: all, but "pid" only with given gains."""
    return [n for n in FAMILIES if n != "pid" or setup.printed_pid is not None]


def frontiers(
    setup: Setup | None = None,
    families=None,
    grids: Mapping[str, tuple] | None = None,
    **options,
) -> dict[str, Frontier]:
    """Sweep every family's knob over its grid on the nominal arm (one stacked batch).

    ``grids`` replaces the grids of the families it names (on another path,
    say, where a certified family certifies a smaller range).
    """
    setup = Setup() if setup is None else setup
    names = available_families(setup) if families is None else list(families)
    grids = {} if grids is None else dict(grids)
    picks = {n: tuple(grids.get(n, FAMILIES[n].grid)) for n in names}
    runs = run_families(setup, picks, **options)
    return {n: Frontier(n, np.asarray(picks[n], float), runs[n]) for n in names}


@dataclass(frozen=True)
class FairComparison:
    """Families compared within the effort budget of the certified T-S design.

    Attributes
    ----------
    level : float
        The budget: the corrective effort ∫‖u − τ_d‖² dt of the reference
        family's designed gains on the nominal arm.
    frontiers : dict
        family -> :class:`Frontier`.
    knob : dict
        Each family's operating point: its best Pareto point within the budget.
    runs : dict
        The runs of the operating points on the nominal arm, with trajectories.
    reference : Reference
        The sampled reference of the runs.
    given : dict
        family -> (knob, run) at the family's given value (printed gains,
        the designed decay rate), for the families that have one.
    """

    level: float
    frontiers: dict
    knob: dict
    runs: dict
    reference: object = None
    given: dict = field(default_factory=dict)

    def tip_deviation(
        self, family: str, params: RobotParams = PAPER_PARAMS, run=None
    ) -> float:
        """Largest distance (m) between the tip and the reference tip.

        At the family's operating point, or along ``run`` (a batch of one
        with its trajectory, such as :meth:`Frontier.point`).
        """
        from .kinematics import tip_position

        x = (self.runs[family] if run is None else run).x[:, 0]
        return float(
            np.linalg.norm(
                tip_position(x[:, :2], params) - tip_position(self.reference.q, params),
                axis=1,
            ).max()
        )

    def error(self, family: str) -> float:
        """Tracking error of a family at its operating point."""
        return float(tracking_error(self.runs[family].rmse[0]))

    def ratio(self, family: str) -> float:
        """Error of ``family`` at its operating point over the reference family's."""
        return self.error(family) / self.error(REFERENCE_FAMILY)


@cached
def fair_comparison(setup: Setup | None = None, **options) -> FairComparison:
    """Frontiers of every family, and their operating points within one effort budget.

    The budget is the corrective effort of the reference family
    (:data:`REFERENCE_FAMILY`) at its given decay rate. Every family
    operates at its best Pareto point within it (:meth:`Frontier.best_within`),
    never at a point its own family dominates; the given points (printed
    gains, the designed rate) stay in ``FairComparison.given``. A family
    whose every swept point costs more than the budget operates at its
    cheapest point (marked by ``cost > level``). Computed once per source
    version and setup (:func:`tspaper.cache.cached`).
    """
    setup = Setup() if setup is None else setup
    fronts = frontiers(setup, keep=True, **options)
    ref = fronts[REFERENCE_FAMILY]
    i = int(np.argmin(np.abs(ref.knob - FAMILIES[REFERENCE_FAMILY].fixed)))
    level = float(ref.cost()[i])
    knob, runs, given = {}, {}, {}
    for n, fr in fronts.items():
        fixed = FAMILIES[n].fixed
        if fixed is not None:
            g = int(np.argmin(np.abs(fr.knob - fixed)))
            given[n] = (float(fr.knob[g]), fr.point(g))
        j = fr.best_within(level)
        j = int(np.nanargmin(fr.cost())) if j is None else j
        knob[n] = float(fr.knob[j])
        runs[n] = fr.point(j)
    ref = setup.path.reference(ref_times(setup), setup.params)
    return FairComparison(level, fronts, knob, runs, ref, given)


def ref_times(setup: Setup, rate: float = 1000.0) -> NDArray:
    """Return the sampling instants of a run at ``rate`` along the setup's path."""
    return np.arange(int(round(setup.path.duration * rate)) + 1) / rate


def operating_points(setup: Setup, knob: Mapping[str, float], **options) -> dict:
    """Each family at one knob value on the nominal arm (one stacked batch)."""
    return run_families(setup, knob, **options)


def with_tip_payload(params: RobotParams, mass: float) -> RobotParams:
    """Return the arm carrying a point mass ``mass`` (kg) at the tip of link 2.

    Link 2's mass, centre of mass and inertia about it are replaced by those
    of the link and the payload together (parallel-axis theorem).
    """
    if mass < 0:
        raise ValueError(f"payload mass must be non-negative, got {mass}")
    m2 = params.m2 + mass
    r2 = (params.m2 * params.r2 + mass * params.L2) / m2
    I2 = params.I2 + params.m2 * (params.r2 - r2) ** 2 + mass * (params.L2 - r2) ** 2
    return params.replace(m2=m2, r2=r2, I2=I2)


@dataclass(frozen=True)
class ArmSample:
    """A seeded sample of perturbed arms and the ranges it was drawn from."""

    arms: ArmBatch
    draws: dict
    ranges: dict
    seed: int


def sample_arms(
    n: int = 1000,
    seed: int = 2026,
    params: RobotParams = PAPER_PARAMS,
    *,
    spread: float = 0.2,
    payload=(0.0, 2.0),
    tau_s=(1.0, 3.0),
    tau_c_ratio=(0.5, 0.9),
    v_s=(0.02, 0.2),
    k=(0.5, 1.5),
) -> ArmSample:
    """``n`` arms drawn uniformly and independently (deterministic in ``seed``).

    Masses, lengths and inertias of both links vary by ±``spread`` about
    ``params``; each centre of mass stays at the same fraction of its link.
    A payload mass in ``payload`` (kg) sits at the tip. The Stribeck τs
    (N m), τc = ratio × τs, vs (rad/s) and the viscous k1 = k2 (N m s/rad)
    are drawn from the given ranges.
    """
    if n < 1:
        raise ValueError("n must be at least 1")
    rng = np.random.default_rng(seed)

    def u(lo, hi):
        return rng.uniform(lo, hi, n)

    f = {
        name: u(1 - spread, 1 + spread) for name in ("m1", "m2", "L1", "L2", "I1", "I2")
    }
    draws = {
        "payload": u(*payload),
        "tau_s": u(*tau_s),
        "tau_c_ratio": u(*tau_c_ratio),
        "v_s": u(*v_s),
        "k": u(*k),
        **{f"{k_} factor": v for k_, v in f.items()},
    }
    ps, fs = [], []
    for j in range(n):
        L1, L2 = params.L1 * f["L1"][j], params.L2 * f["L2"][j]
        p = params.replace(
            m1=params.m1 * f["m1"][j],
            m2=params.m2 * f["m2"][j],
            L1=L1,
            L2=L2,
            r1=params.r1 / params.L1 * L1,
            r2=params.r2 / params.L2 * L2,
            I1=params.I1 * f["I1"][j],
            I2=params.I2 * f["I2"][j],
            k1=draws["k"][j],
            k2=draws["k"][j],
        )
        ps.append(with_tip_payload(p, draws["payload"][j]))
        ts = draws["tau_s"][j]
        fs.append(
            Stribeck(tau_s=ts, tau_c=draws["tau_c_ratio"][j] * ts, v_s=draws["v_s"][j])
        )
    ranges = {
        "masses, lengths, inertias": f"±{spread:.0%}",
        "payload (kg)": payload,
        "τs (N m)": tau_s,
        "τc / τs": tau_c_ratio,
        "vs (rad/s)": v_s,
        "k1 = k2 (N m s/rad)": k,
    }
    return ArmSample(ArmBatch.of(ps, fs), draws, ranges, seed)


@cached
def monte_carlo(
    setup: Setup,
    knob: Mapping[str, float],
    sample: ArmSample,
    conditions: Mapping[str, tuple] = CONDITIONS,
) -> dict[str, dict[str, BatchResult]]:
    """Every family at its operating point on every arm of the sample, per condition.

    Returns ``{condition: {family: BatchResult}}``; the same arms and the
    same noise in every run. Each condition is one stacked batch
    (:func:`run_families`) whose arms the compiled kernel spreads over
    numba's threads (``NUMBA_NUM_THREADS``, by default one per core).

    An unsaturated condition reuses the saturated run at the same rate for
    every family none of whose arms ever asked for more than a limit there:
    the clipping then never acted, so both runs are the same bit for bit
    (tested). The other families run again without the limits. Computed
    once per source version and arguments (:func:`tspaper.cache.cached`).
    """
    out: dict[str, dict[str, BatchResult]] = {}
    saturated_at: dict[float, dict[str, BatchResult]] = {}
    order = sorted(conditions, key=lambda c: not conditions[c][1])
    for cond in order:
        rate, saturate = conditions[cond]
        if saturate:
            out[cond] = run_families(
                setup, knob, sample.arms, rate=rate, torque_limit=setup.torque_limit
            )
            saturated_at.setdefault(float(rate), out[cond])
            continue
        done = saturated_at.get(float(rate), {})
        reuse = {n: r for n, r in done.items() if n in knob and not r.saturated.any()}
        rest = {n: knob[n] for n in knob if n not in reuse}
        runs = run_families(setup, rest, sample.arms, rate=rate) if rest else {}
        out[cond] = {
            n: replace(reuse[n], saturated=np.zeros_like(reuse[n].saturated))
            if n in reuse
            else runs[n]
            for n in knob
        }
    return {cond: out[cond] for cond in conditions}


def fair_summary(fc: FairComparison) -> dict:
    """JSON-ready digest of a :class:`FairComparison` (``results.json``, the book's tables).

    Per family: its label, knowledge, knob, operating point (the best
    Pareto point within the budget) with its RMSEs and costs, every frontier
    point, and its frontier ratio to :data:`BASELINE_FAMILY` against each
    cost (:func:`frontier_ratios`: the budget range and the min, median and
    max ratio).
    """
    fams = {}
    for n, r in fc.runs.items():
        fr = fc.frontiers[n]
        on_front = np.zeros(len(fr.knob), bool)
        on_front[fr.front()] = True
        fams[n] = {
            "label": FAMILIES[n].label,
            "knowledge": FAMILIES[n].knowledge,
            "knob": FAMILIES[n].knob,
            "operating_point": fc.knob[n],
            "rmse_q1": float(r.rmse[0, 0]),
            "rmse_q2": float(r.rmse[0, 1]),
            "rmse_dq1": float(r.rmse[0, 2]),
            "rmse_dq2": float(r.rmse[0, 3]),
            "tracking_error": fc.error(n),
            "ratio_to_ts": fc.ratio(n),
            "effort": float(r.effort[0]),
            "corrective_effort": float(r.corrective_effort[0]),
            "peak_torque": float(r.peak_torque[0]),
            "within_budget": bool(r.corrective_effort[0] <= fc.level * (1 + 1e-9)),
            "frontier": {
                "knob": fr.knob.tolist(),
                "tracking_error": fr.error.tolist(),
                "corrective_effort": fr.cost().tolist(),
                "effort": fr.cost("effort").tolist(),
                "peak_torque": fr.cost("peak_torque").tolist(),
                "pareto": on_front.tolist(),
            },
        }
    ratios = frontier_ratios(fc)
    for n, per in ratios.items():
        fams[n]["frontier_ratio"] = {k: r.summary() for k, r in per.items()}
    return {
        "effort_level": fc.level,
        "reference": REFERENCE_FAMILY,
        "baseline": BASELINE_FAMILY,
        "best_ts_family": best_ts_family(ratios)
        if any(n in ratios for n in TS_TRACKING_FAMILIES)
        else None,
        "families": fams,
    }


def monte_carlo_summary(
    mc: Mapping[str, Mapping[str, BatchResult]], tolerance: float = TOLERANCE
) -> dict:
    """Per condition and family: runs, median and 90th-percentile RMSE, fractions.

    "within_tolerance": both joint-angle RMSEs <= ``tolerance``;
    "left_region": the state left the certified region (or diverged);
    "saturated": the torque limit was reached at some sample.
    """
    out = {}
    for cond, runs in mc.items():
        out[cond] = {}
        for n, r in runs.items():
            err = tracking_error(r.rmse)
            out[cond][n] = {
                "runs": int(r.size),
                "median_rmse_q1": float(np.median(r.rmse[:, 0])),
                "median_rmse_q2": float(np.median(r.rmse[:, 1])),
                "p90_rmse_q1": float(np.percentile(r.rmse[:, 0], 90)),
                "p90_rmse_q2": float(np.percentile(r.rmse[:, 1], 90)),
                "median_tracking_error": float(np.median(err)),
                "p90_tracking_error": float(np.percentile(err, 90)),
                "median_peak_torque": float(np.median(r.peak_torque)),
                "within_tolerance": float(np.mean(r.rmse[:, :2].max(1) <= tolerance)),
                "left_region": float(np.mean(r.left_region)),
                "diverged": float(np.mean(r.diverged)),
                "saturated": float(np.mean(r.saturated)),
            }
    return out


def frontier_curve(cost: ArrayLike, error: ArrayLike) -> tuple[NDArray, NDArray]:
    """Return the Pareto points of (cost, error), sorted by cost: costs and errors.

    Examples
    --------
    >>> c, e = frontier_curve([1, 2, 3, 4], [4, 2, 3, 1])
    >>> c.tolist(), e.tolist()
    ([1.0, 2.0, 4.0], [4.0, 2.0, 1.0])
    """
    c, e = np.asarray(cost, float), np.asarray(error, float)
    keep = pareto_front(c, e)
    return c[keep], e[keep]


def frontier_error(cost: ArrayLike, error: ArrayLike, budgets: ArrayLike) -> NDArray:
    """Return the frontier's error at each budget, interpolated in log–log.

    The frontier is the least error the family reaches within a budget.
    Between two Pareto points it is the straight line of log error against
    log cost (a continuous knob between the swept values); beyond the most
    expensive Pareto point it stays at that point's error, since a larger
    budget may always be left unspent. Below the cheapest point it is not
    defined (nan): nothing is extrapolated.

    Parameters
    ----------
    cost, error : array_like (P,)
        The swept points (dominated ones are dropped here).
    budgets : array_like
        Costs at which to read the frontier.

    Examples
    --------
    >>> round(float(frontier_error([1.0, 100.0], [1.0, 0.01], 10.0)), 12)
    0.1
    """
    c, e = frontier_curve(cost, error)
    b = np.asarray(budgets, float)
    out = np.full(b.shape, np.nan)
    if len(c) == 0:
        return out
    inside = b >= c[0]
    if len(c) == 1:
        out[inside] = e[0]
        return out
    # np.interp holds the end values beyond the last point: the flat extension.
    out[inside] = np.exp(np.interp(np.log(b[inside]), np.log(c), np.log(e)))
    return out


@dataclass(frozen=True)
class FrontierRatio:
    """The error of one family's frontier over another's, across a range of budgets.

    Attributes
    ----------
    family, baseline : str
    kind : str
        The cost: ``"corrective_effort"``, ``"effort"`` or ``"peak_torque"``.
    budgets : ndarray (K,)
        Budgets, log-spaced over the range where both frontiers exist.
    ratio : ndarray (K,)
        family error / baseline error at each budget (below 1: the family
        tracks better).
    """

    family: str
    baseline: str
    kind: str
    budgets: NDArray
    ratio: NDArray

    @property
    def low(self) -> float:
        """Smallest budget of the range (nan if the frontiers do not overlap)."""
        return float(self.budgets[0]) if len(self.budgets) else float("nan")

    @property
    def high(self) -> float:
        """Largest budget of the range."""
        return float(self.budgets[-1]) if len(self.budgets) else float("nan")

    @property
    def minimum(self) -> float:
        """Smallest ratio over the range."""
        return float(np.min(self.ratio)) if len(self.ratio) else float("nan")

    @property
    def median(self) -> float:
        """Median ratio over the log-spaced budgets."""
        return float(np.median(self.ratio)) if len(self.ratio) else float("nan")

    @property
    def maximum(self) -> float:
        """Largest ratio over the range."""
        return float(np.max(self.ratio)) if len(self.ratio) else float("nan")

    def summary(self) -> dict:
        """JSON-ready digest: the range of budgets and the min, median, max ratio."""
        return {
            "baseline": self.baseline,
            "cost": self.kind,
            "budget_range": [self.low, self.high],
            "min": self.minimum,
            "median": self.median,
            "max": self.maximum,
        }


def frontier_ratio(
    front: Frontier,
    baseline: Frontier,
    kind: str = "corrective_effort",
    budgets: int = 41,
    budget_range: tuple[float, float] | None = None,
) -> FrontierRatio:
    """Compare two frontiers over every budget where both are defined.

    The ratio front error / baseline error is read at ``budgets`` budgets,
    log-spaced over ``budget_range``, each frontier interpolated in log–log
    (:func:`frontier_error`). The default range runs from the larger of the
    two cheapest Pareto costs to the smaller of the two largest swept costs:
    the budgets at which both families were actually tried. Budgets where
    either frontier is not defined are dropped, so the range reported is
    the one compared.

    Raises
    ------
    ValueError
        If ``budgets`` < 2 or the range is not positive and increasing.
    """
    if budgets < 2:
        raise ValueError(f"need at least 2 budgets, got {budgets}")
    ca, ea = frontier_curve(front.cost(kind), front.error)
    cb, eb = frontier_curve(baseline.cost(kind), baseline.error)
    if budget_range is None:
        if len(ca) == 0 or len(cb) == 0:
            lo, hi = np.nan, np.nan
        else:
            swept = [
                c[np.isfinite(c)].max() for c in (front.cost(kind), baseline.cost(kind))
            ]
            lo, hi = max(ca[0], cb[0]), min(swept)
    else:
        lo, hi = (float(v) for v in budget_range)
        if not 0 < lo < hi:
            raise ValueError(f"budget range must be 0 < low < high, got {budget_range}")
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo <= hi):
        grid = np.empty(0)
    elif lo == hi:
        grid = np.array([lo])
    else:
        grid = np.geomspace(lo, hi, budgets)
    ra = frontier_error(ca, ea, grid)
    rb = frontier_error(cb, eb, grid)
    ok = np.isfinite(ra) & np.isfinite(rb)
    return FrontierRatio(front.family, baseline.family, kind, grid[ok], ra[ok] / rb[ok])


#: The baseline of the verdicts: the PID with the T-S law's own feedforward.
BASELINE_FAMILY = "pid+FF"
#: The costs against which frontiers are compared.
COSTS = ("corrective_effort", "peak_torque")
#: The certified T-S families on the tracking error, from which the best is judged.
TS_TRACKING_FAMILIES = ("ts+I", "ts+I LQ", "ts-err")


def frontier_ratios(
    fair: FairComparison, baseline: str = BASELINE_FAMILY, costs=COSTS
) -> dict[str, dict[str, FrontierRatio]]:
    """Every family's frontier over the baseline's, against each cost.

    Returns ``{family: {cost: FrontierRatio}}`` for every family but the
    baseline (:func:`frontier_ratio`, default ranges).
    """
    base = fair.frontiers[baseline]
    return {
        n: {k: frontier_ratio(fr, base, k) for k in costs}
        for n, fr in fair.frontiers.items()
        if n != baseline
    }


def best_ts_family(
    ratios: Mapping[str, Mapping[str, FrontierRatio]],
    candidates=TS_TRACKING_FAMILIES,
    cost: str = "corrective_effort",
) -> str:
    """Return the T-S family whose frontier is closest to the baseline's (least median ratio)."""
    found = [n for n in candidates if n in ratios and len(ratios[n][cost].ratio)]
    if not found:
        raise ValueError(f"no frontier ratio for any of {candidates}")
    return min(found, key=lambda n: ratios[n][cost].median)


def refined_grid(grid) -> tuple:
    """Return the grid with the geometric midpoint of each pair of neighbours added."""
    g = np.sort(np.asarray(grid, float))
    mid = np.sqrt(g[:-1] * g[1:])
    return tuple(np.round(np.sort(np.r_[g, mid]), 6))


@dataclass(frozen=True)
class GridCheck:
    """How much the frontier ratios move when every knob grid is refined.

    Attributes
    ----------
    change : dict
        family -> cost -> largest relative change of the min, median and
        max ratio between the grid and the refined grid.
    refined : dict
        family -> cost -> :class:`FrontierRatio` on the refined grids.
    """

    change: dict
    refined: dict

    @property
    def largest(self) -> float:
        """The largest change over every family and cost."""
        return max(v for per in self.change.values() for v in per.values())


@cached
def grid_check(setup: Setup, fair: FairComparison, families=None) -> GridCheck:
    """Refine every family's grid (:func:`refined_grid`) and compare the ratios.

    The baseline is refined too; each family's ratio range is recomputed on
    the refined frontiers and compared with ``fair``'s
    (:func:`frontier_ratios`).
    """
    names = list(fair.frontiers) if families is None else list(families)
    if BASELINE_FAMILY not in names:
        names.append(BASELINE_FAMILY)
    picks = {n: refined_grid(FAMILIES[n].grid) for n in names}
    runs = run_families(setup, picks)
    fronts = {n: Frontier(n, np.asarray(picks[n], float), runs[n]) for n in names}
    before = frontier_ratios(fair)
    refined, change = {}, {}
    for n in names:
        if n == BASELINE_FAMILY:
            continue
        refined[n] = {
            k: frontier_ratio(fronts[n], fronts[BASELINE_FAMILY], k) for k in COSTS
        }
        change[n] = {}
        for k in COSTS:
            a, b = before[n][k], refined[n][k]
            pairs = [
                (a.minimum, b.minimum),
                (a.median, b.median),
                (a.maximum, b.maximum),
            ]
            change[n][k] = float(
                max(abs(y - x) / abs(x) for x, y in pairs if np.isfinite(x) and x != 0)
                if any(np.isfinite(x) and x != 0 for x, _ in pairs)
                else np.nan
            )
    return GridCheck(change, refined)


def gap_decomposition(fair: FairComparison, integral: str = "ts+I") -> list[dict]:
    """Decompose the old gap between the certified T-S law and PID + feedforward.

    From the first answer (the regulator's gains at their designed decay
    rate) to T-S + integral: each step changes one thing and its factor is
    the ratio of the tracking errors before and after it, all at the budget.

    1. operating point: the same family at its best Pareto point within the budget;
    2. design model: gains designed on the tracking error ("ts-err");
    3. integral action: the same with ∫e (``integral``).

    Returns one dict per row: ``step``, ``family``, ``knob``, ``error`` (rad)
    and ``factor`` (error before / error after; the first row's is nan), then
    the baseline's row, whose factor is the remaining ratio.
    """
    old_knob, old_run = fair.given[REFERENCE_FAMILY]
    rows = [
        {
            "step": "first answer: the regulator's gains at the designed rate",
            "family": REFERENCE_FAMILY,
            "knob": old_knob,
            "error": float(tracking_error(old_run.rmse[0])),
            "factor": float("nan"),
        }
    ]
    for step, family in (
        ("operating point: best Pareto point within the budget", REFERENCE_FAMILY),
        ("design model: the tracking-error model", "ts-err"),
        ("integral action", integral),
    ):
        err = fair.error(family)
        rows.append(
            {
                "step": step,
                "family": family,
                "knob": fair.knob[family],
                "error": err,
                "factor": rows[-1]["error"] / err,
            }
        )
    base = fair.error(BASELINE_FAMILY)
    rows.append(
        {
            "step": "remaining: T-S + integral over PID + feedforward",
            "family": BASELINE_FAMILY,
            "knob": fair.knob[BASELINE_FAMILY],
            "error": base,
            "factor": rows[-1]["error"] / base,
        }
    )
    return rows


def tracking_design_of(setup: Setup, family: str, knob: float):
    """Return the certified design behind one point of a T-S tracking family."""
    if family == "ts+I LQ":
        return designs.tracking_cost_design(setup.params, setup.path, knob)
    if family in ("ts+I", "ts-err"):
        return designs.tracking_error_design(
            setup.params, setup.path, knob, integral=family == "ts+I"
        )
    raise ValueError(f"{family!r} is not a T-S tracking family")


@dataclass(frozen=True)
class SchedulingCheck:
    """One T-S design run three ways: scheduled, frozen, and as a decoupled PID.

    Attributes
    ----------
    family : str
    knob : float
    frozen_gain : ndarray (2, n)
        Σ h_i(x_start) F_i, the blended gain at the path start.
    runs : dict
        ``"scheduled"``, ``"frozen"``, ``"decoupled PID+FF"`` ->
        :class:`~tspaper.arm.batch.BatchResult` on the nominal arm.
    certified : dict
        The same keys -> True if the law has a quadratic Lyapunov function
        on the design's T-S model with its mismatch at the design's decay
        rate, False if the LMIs are infeasible, None if the solver could
        not tell.
    """

    family: str
    knob: float
    frozen_gain: NDArray
    runs: dict
    certified: dict

    def error(self, law: str) -> float:
        """Tracking error (rad) of one of the three laws."""
        return float(tracking_error(self.runs[law].rmse[0]))


@cached
def scheduling_check(setup: Setup, family: str, knob: float) -> SchedulingCheck:
    """Compare a T-S design's scheduled gains with the same gains frozen, and a PID.

    The frozen law is u = τ_d + G(q) − G(q_d) − K₀ ξ with K₀ the blend at
    the path start; the decoupled PID + feedforward takes the diagonal of
    K₀ (k_I, k_P, k_D of each joint on its own error). Each law runs on the
    nominal arm with the comparison's noise, and each is checked for a
    decay-rate certificate on the design's model
    (:func:`tspaper.ts.lmi.analysis.common_lyapunov`).
    """
    from ..ts.lmi import InfeasibleLMI, LMINumericalError, common_lyapunov

    design = tracking_design_of(setup, family, knob)
    model = design.model
    x0 = setup.path.reference(np.array([0.0]), setup.params).x[0]
    h0 = model.memberships(x0)
    K0 = np.einsum("r,rij->ij", h0, design.F)
    if K0.shape[1] != 6:
        raise ValueError("the scheduling check needs a design with integral action")
    diag = np.zeros_like(K0)
    for j in range(2):
        for block in range(3):
            diag[j, 2 * block + j] = K0[j, 2 * block + j]
    t_end = setup.path.duration
    laws = {
        "scheduled": FAMILIES[family].build(setup, np.array([knob])),
        "frozen": LQRTracking(
            setup.params, np.array([0.0, t_end]), np.stack([K0, K0]), name="frozen"
        ),
        "decoupled PID+FF": PID(
            np.diagonal(diag[:, 2:4]),
            np.diagonal(diag[:, 0:2]),
            np.diagonal(diag[:, 4:6]),
            params=setup.params,
            compensation="feedforward",
            name="decoupled",
        ),
    }
    stack = Stack([(c, 1) for c in laws.values()])
    res = simulate_batch(
        stack,
        ArmBatch.of(setup.params, setup.friction, size=stack.size),
        model=setup.params,
        path=setup.path,
        substeps=setup.substeps(1000.0),
        noise=setup.noise,
        noise_period=1,
    )
    runs = dict(zip(laws, stack.split(res)))
    certified = {"scheduled": True}
    r = len(design.F)
    for name, K in (("frozen", K0), ("decoupled PID+FF", diag)):
        try:
            common_lyapunov(
                model,
                np.repeat(K[None], r, 0),
                alpha=design.alpha,
                uncertainty=model.uncertainty,
            )
            certified[name] = True
        except InfeasibleLMI:
            certified[name] = False
        except LMINumericalError:
            certified[name] = None
    return SchedulingCheck(family, float(knob), K0, runs, certified)
