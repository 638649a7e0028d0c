"""The reproduction scorecard: published items, our values, verdicts.

The registry ``data/claims.yaml`` lists every published item with where it
is and how to compare it; :func:`compute` recomputes our value of each from
the package (the one code path shared by the book and ``python -m tspaper
reproduce``); :func:`scorecard` turns both into verdicts.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import resources

import numpy as np

from . import printed as paper

__all__ = [
    "load_registry",
    "compute",
    "scorecard",
    "Computed",
    "Verdict",
    "VERDICTS",
    "fair_items",
    "FAIR_BASELINE",
]

VERDICTS = (
    "reproduced",
    "reproduced within tolerance",
    "differs",
    "not reproducible",
    "paper inconsistent",
    "by construction",
)


def load_registry() -> list[dict]:
    """The claims registry, as a list of dicts (see ``data/claims.yaml``)."""
    import yaml

    text = resources.files("tspaper.paper").joinpath("claims.yaml").read_text()
    return yaml.safe_load(text)


def _lookup(ref: str):
    """A printed value by name: ``"TABLE4.pid.q1"`` is ``printed.TABLE4["pid"]["q1"]``."""
    name, *keys = ref.split(".")
    value = getattr(paper, name)
    for k in keys:
        value = value[k]
    return value


def _published(entry: dict):
    """The published value of an entry: from :mod:`tspaper.paper.printed`, or the
    registry's description of a statement.
    """
    if "published_from" in entry:
        table = _lookup(entry["published_from"])
        if isinstance(table, dict):  # a table's rows, or one row of labelled values
            return [
                list(v.values()) if isinstance(v, dict) else v for v in table.values()
            ]
        return np.asarray(table).tolist()
    return entry.get("published")


def _also(entry: dict):
    """The second printed version of a "consistent" entry."""
    return [_lookup(r) for r in entry["also_from"]]


@dataclass(frozen=True)
class Computed:
    """What :func:`compute` returns.

    Attributes
    ----------
    values : dict
        Our value of every claim, keyed by claim id; plain floats, lists,
        booleans and strings (JSON-ready).
    details : dict
        Supporting numbers (JSON-ready).
    runs : dict
        The section-5 simulation runs (:class:`tspaper.arm.simulate.SimResult`).
    fair : FairComparison
        The fair comparison of :mod:`tspaper.arm.comparison`.

    ``computed[claim_id]`` and ``claim_id in computed`` read :attr:`values`.
    """

    values: dict
    details: dict
    runs: dict
    fair: object

    def __getitem__(self, claim_id: str):
        return self.values[claim_id]

    def __contains__(self, claim_id: str) -> bool:
        return claim_id in self.values


def compute(progress: Callable[[str], None] | None = None) -> Computed:
    """Our value of every claim in the registry, and what supports it.

    ``progress`` is called with a label before each stage. Clarabel's
    "Solution may be inaccurate" warnings are silenced inside this call
    only: every design is re-checked in numpy anyway.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Solution may be inaccurate")
        return _compute(progress)


def _compute(progress):
    from ..arm import comparison, dynamics, models, premises, symbolic
    from ..arm.designs import tracking_design
    from ..arm.params import PAPER_PARAMS as P
    from ..ts import lmi
    from ..ts.uncertainty import coverage
    from . import audit

    step = progress or (lambda _label: None)
    out: dict[str, object] = {}

    step("symbolic proofs")
    out["eq2"] = bool(symbolic.prove_eq2())
    rows = symbolic.corrections_table()
    out["state_space"] = not any(r["printed_residual"] > 1e-3 for r in rows)

    step("premise bounds and T-S models")
    region = premises.PAPER_REGION
    bounds = premises.premise_bounds(P, region)
    out["table1"] = bounds[:, ::-1].tolist()  # printed order: max, min
    m_paper = audit.paper_reduced_model(P, region, "paper", bounds)
    lo, hi = m_paper.bounds[:, 0], m_paper.bounds[:, 1]
    order = [
        (lo, lo, lo),
        (lo, lo, hi),
        (lo, hi, lo),
        (lo, hi, hi),
        (hi, lo, lo),
        (hi, lo, hi),
        (hi, hi, lo),
        (hi, hi, hi),
    ]
    expect = np.array([[o[j][j] for j in range(3)] for o in order])
    out["table2"] = bool(np.allclose(m_paper.vertex_premises, expect))
    out["table3"] = any(
        audit.membership_pairing(m_paper, paper.TABLE3, (c,) * 3)["consistent"]
        for c in (0, 1)
    )
    full = models.full_model(P, region, bounds)
    xs = region.sample(10_000, seed=7)
    err = np.abs(full.blend(xs)[0] - dynamics.state_matrices(xs, P)[0]).max()
    out["exact_ts"] = bool(err < 1e-10)
    out["eq21_covers"] = bool(np.all(coverage(m_paper, xs[:2000]).covered))

    step("Theorem 1 and the printed gains")
    solvable = False
    for form in ("paper", "rigorous"):
        m = audit.paper_reduced_model(P, region, form, bounds)
        solvable = solvable or lmi.try_design(m, 0.0).certified
    out["theorem1"] = solvable
    out["P_posdef"] = bool(np.all(np.linalg.eigvalsh(paper.P_PRINTED) > 0))
    worst = lmi.best_margin(
        m_paper.vertices(),
        paper.P_PRINTED,
        paper.F_PRINTED,
        0.0,
        uncertainty=m_paper.uncertainty,
    ).worst
    out["PF_satisfy"] = bool(worst < 0)
    out["stability_disturbed"] = _certificate_survives_friction(P)

    step("tracking simulations")
    design = tracking_design(P)
    runs = audit.paper_comparison(P, design)
    out["table4"] = [
        [runs[c].rmse[q] for q in ("q1", "q2", "dq1", "dq2")] for c in ("ts", "pid")
    ]
    out["text_pid_q1"] = None  # the paper's two versions are compared
    out["fig4_labels"] = None

    step("fair comparison")
    fair = comparison.fair_comparison(comparison.Setup(P))
    judged = fair_items(fair, P)
    for k, v in judged.items():
        out[k] = v["fair"]
    details = {
        "fair_items": judged,
        "printed_gains_worst_eig": worst,
        "full_model_error": float(err),
        "rmse": {k: r.rmse for k, r in runs.items()},
    }
    for e in load_registry():
        if e["kind"] == "figure":
            out[e["id"]] = f"reproduced twin in {e['chapter']}"
    return Computed(out, details, runs, fair)


#: The baseline the section-5 claims are judged against (see the comparison chapter).
FAIR_BASELINE = "pid+FF"


def fair_items(fair, params) -> dict[str, dict]:
    """The three section-5 claims, judged at the operating points of a fair comparison.

    Each item holds ``fair`` (the claim holds for the certified T-S law
    against the PID with the same feedforward, :data:`FAIR_BASELINE`),
    ``plain`` (the same against the article's plain PID, a side note) and
    ``detail``. ``fair`` is a :class:`tspaper.arm.comparison.FairComparison`.
    """
    ts = fair.runs["ts"].rmse[0]
    dev_ts = fair.tip_deviation("ts", params)
    out = {}
    for key, base in (("fair", FAIR_BASELINE), ("plain", "pid")):
        b = fair.runs[base].rmse[0]
        dev_b = fair.tip_deviation(base, params)
        ratios = [float(b[k] / ts[k]) for k in (2, 3)]
        out[key] = {
            "ts_beats_pid": (
                bool(ts[0] < b[0] and ts[1] < b[1]),
                f"RMSE q1, q2: T-S {ts[0]:.3g}, {ts[1]:.3g}; {base} "
                f"{b[0]:.3g}, {b[1]:.3g} rad",
            ),
            "path_coincides": (
                bool(dev_ts < 0.1 * dev_b),
                f"largest tip deviation: T-S {dev_ts:.3g} m, {base} {dev_b:.3g} m",
            ),
            "velocity_similar": (
                bool(all(0.5 <= r <= 2.0 for r in ratios)),
                f"velocity RMSE {base}/T-S: " + ", ".join(f"{r:.3g}" for r in ratios),
            ),
        }
    return {
        k: {
            "fair": out["fair"][k][0],
            "plain": out["plain"][k][0],
            "detail": out["fair"][k][1] + " (plain PID: " + out["plain"][k][1] + ")",
        }
        for k in out["fair"]
    }


def _certificate_survives_friction(params) -> bool:
    """Is a bound with the paper's friction disturbance certified for the regulator?

    The regulator's certificate excludes dry friction; its input-to-state
    bound (:func:`tspaper.arm.designs.friction_ultimate_bound`) is certified
    only if it lies inside the guaranteed ellipsoid.
    """
    from ..arm import designs
    from ..arm.friction import DEFAULT_FRICTION

    return designs.friction_ultimate_bound(
        designs.certified_design(params), DEFAULT_FRICTION
    ).fits


@dataclass(frozen=True)
class Verdict:
    id: str
    item: str
    where: str
    published: str
    ours: str
    verdict: str
    reason: str
    chapter: str
    cell: str

    @property
    def link(self) -> str:
        """Relative URL of the cell that computes the item in the book."""
        return f"{self.chapter}.html#{self.cell}"


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, (list, tuple, np.ndarray)):
        arr = np.atleast_2d(np.asarray(v, dtype=float))
        return "; ".join("[" + ", ".join(f"{x:.4g}" for x in row) + "]" for row in arr)
    return "—" if v is None else str(v)


def _verdict_of(entry: dict, ours, done: dict[str, str]) -> tuple[str, str]:
    kind = entry["kind"]
    pub = _published(entry)
    if kind == "value":
        a, b = np.asarray(ours, float), np.asarray(pub, float)
        rel = float(np.max(np.abs(a - b) / np.abs(b)))
        v = (
            "reproduced"
            if rel <= 1e-3
            else "reproduced within tolerance"
            if rel <= entry["tol"]
            else "differs"
        )
        return v, f"largest relative difference {rel:.3g}"
    if kind == "mantissa":
        a, m = np.asarray(ours, float), np.asarray(pub, float)
        with np.errstate(divide="ignore"):
            k = np.round(np.log10(np.abs(a) / np.abs(m)))
        factor = np.where(np.isfinite(k), a / (m * 10.0 ** np.nan_to_num(k)), 0.0)
        ok = np.abs(factor - 1) <= entry["tol"]
        v = "reproduced within tolerance" if ok.all() else "differs"
        return (
            v,
            f"{int(ok.sum())} of {ok.size} within {entry['tol']:.0%} for any power of ten",
        )
    if kind == "consistent":
        a, b = np.asarray(pub, float).ravel(), np.asarray(_also(entry), float)
        rel = float(np.max(np.abs(a - b) / np.abs(b)))
        return (
            "reproduced" if rel <= entry["tol"] else "paper inconsistent",
            f"the two printed versions differ by {rel:.3g} (relative)",
        )
    if kind == "solvable":
        return (
            "reproduced" if ours else "not reproducible",
            "feasible" if ours else "LMIs infeasible on the paper's model at alpha = 0",
        )
    if kind == "by construction":
        return (
            "by construction",
            "holds" if ours else "FAILS: our code breaks its own rule",
        )
    if kind == "claim":
        return ("reproduced", "") if ours else (entry.get("if_false", "differs"), "")
    if kind == "figure":
        return done[entry["depends_on"]], f"follows {entry['depends_on']}"
    raise ValueError(f"unknown claim kind {kind!r} in {entry['id']}")


def scorecard(computed: Computed | Mapping | None = None) -> list[Verdict]:
    """Verdicts for every registry entry (computing our values if not given).

    ``computed`` is a :class:`Computed`, or any mapping from claim id to value.

    Raises
    ------
    KeyError
        If a claim in the registry has no computed value.
    """
    computed = compute() if computed is None else computed
    done: dict[str, str] = {}
    rows = []
    for e in load_registry():
        if e["id"] not in computed:
            raise KeyError(f"claim {e['id']!r} has no computed value")
        ours = computed[e["id"]]
        verdict, detail = _verdict_of(e, ours, done)
        done[e["id"]] = verdict
        pub = _published(e)
        if e["kind"] == "consistent":
            pub = f"{_fmt(pub)} vs {_fmt(_also(e))}"
        rows.append(
            Verdict(
                e["id"],
                e["item"],
                e["where"],
                _fmt(pub),
                _fmt(ours),
                verdict,
                f"{e.get('why', '')}; {detail}".strip("; "),
                e["chapter"],
                e["cell"],
            )
        )
    return rows
