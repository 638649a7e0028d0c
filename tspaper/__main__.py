"""Command line: ``python -m tspaper reproduce --out DIR``.

Recomputes every item of the reproduction scorecard outside the book, with
the same code the book runs (:mod:`tspaper.paper.claims`), and writes
``DIR/results.json`` and the figures.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np


def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (np.floating, np.integer, np.bool_)):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v


class _Progress:
    """A text progress bar on stderr."""

    def __init__(self, stages: int):
        self.stages, self.done, self.t0 = stages, 0, time.perf_counter()

    def __call__(self, label: str) -> None:
        width = 30
        filled = width * self.done // self.stages
        bar = "#" * filled + "-" * (width - filled)
        print(
            f"\r[{bar}] {self.done}/{self.stages} {label:<34}",
            end="",
            file=sys.stderr,
            flush=True,
        )
        self.done += 1

    def finish(self) -> None:
        print(
            f"\r[{'#' * 30}] {self.stages}/{self.stages} done in "
            f"{time.perf_counter() - self.t0:.1f} s{' ' * 20}",
            file=sys.stderr,
        )


def reproduce(out: Path, *, fresh: bool = False, arms: int = 1000) -> dict:
    """Recompute every scorecard item and write the results and figures to ``out``.

    Results the book (or an earlier run) computed from the same sources are
    read from the disk cache (:mod:`tspaper.cache`) unless ``fresh``.

    Parameters
    ----------
    out : Path
        Output directory (created if missing); receives ``results.json`` and
        the figures.
    fresh : bool
        Ignore the cache: compute everything afresh and write nothing to it.
    arms : int
        Size of the Monte Carlo sample (the book's is 1000).

    Returns
    -------
    dict
        The results as written to ``results.json``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .arm import comparison
    from .arm.params import PAPER_PARAMS
    from .cache import disabled
    from .paper import claims
    from .paper.audit import comparison_setup

    out.mkdir(parents=True, exist_ok=True)
    progress = _Progress(len(claims.claim_functions()) + 1)
    with disabled() if fresh else _no_context():
        computed = claims.compute(PAPER_PARAMS, progress)
        progress(f"Monte Carlo, {arms} arms")
        setup = comparison_setup(PAPER_PARAMS)
        mc = comparison.monte_carlo(
            setup, computed.fair.knob, comparison.sample_arms(arms)
        )
    files = []
    for name, fig in computed.figures.items():
        path = out / f"{name}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        files.append(path.name)
    rows = claims.scorecard(computed)
    progress.finish()
    results = {
        "claims": [vars(r) for r in rows],
        "values": _jsonable(computed.values),
        "details": _jsonable(computed.details),
        "figures": files,
        "fair_comparison": _jsonable(comparison.fair_summary(computed.fair)),
        "monte_carlo_arms": arms,
        "monte_carlo": _jsonable(comparison.monte_carlo_summary(mc)),
    }
    (out / "results.json").write_text(json.dumps(results, indent=2))
    counts = Counter(r.verdict for r in rows)
    print(
        f"{len(rows)} published items: "
        + ", ".join(f"{n} {v}" for v, n in counts.items())
    )
    for r in rows:
        print(f"  {r.verdict:28s} {r.item}")
    print(f"wrote {out / 'results.json'} and {len(files)} figures")
    return results


def _no_context():
    import contextlib

    return contextlib.nullcontext()


def main(argv=None) -> int:
    """Run the command line ``python -m tspaper``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments, without the program name; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        The exit status.
    """
    parser = argparse.ArgumentParser(prog="python -m tspaper")
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser(
        "reproduce", help="recompute every table and figure of the scorecard"
    )
    rep.add_argument("--out", type=Path, required=True, help="output directory")
    rep.add_argument(
        "--fresh",
        action="store_true",
        help="ignore the cache of results computed from the same sources",
    )
    rep.add_argument(
        "--arms",
        type=int,
        default=1000,
        help="arms in the Monte Carlo sample (default 1000, as in the book)",
    )
    args = parser.parse_args(argv)
    if args.command == "reproduce":
        if args.arms < 1:
            parser.error("--arms must be at least 1")
        reproduce(args.out, fresh=args.fresh, arms=args.arms)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
