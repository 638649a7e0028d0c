"""The scorecard registry, the regression values, and the reproduce command.

Expected values live in ``tests/expected.json``. After an intended change,
regenerate them with ``TSPAPER_UPDATE_EXPECTED=1 pytest tests/test_claims.py``
and review the diff.
"""

import json
import os
from pathlib import Path

import numpy as np
import pytest

from tspaper import PAPER_PARAMS as P
from tspaper import claims, lmi

pytestmark = pytest.mark.filterwarnings("ignore:Solution may be inaccurate:UserWarning")

EXPECTED = Path(__file__).with_name("expected.json")

# Relative tolerances. Deterministic numpy code is repeatable to rounding;
# interior-point LMI solutions vary more with the BLAS and solver build.
TOLERANCES = {"table1": 1e-8, "table4": 1e-6, "tracking_gain_norm": 1e-3,
              "certified_gain_norm": 1e-3, "certified_alpha": 0.0}


@pytest.fixture(scope="module")
def computed():
    return claims.compute()


def _key_results(computed):
    from tspaper.controllers import tracking_design

    cert = lmi.certified_design(P)
    track = tracking_design(P)
    return {
        "table1": computed["table1"],
        "table4": computed["table4"],
        "certified_alpha": cert.alpha,
        "certified_gain_norm": max(float(np.linalg.norm(F, 2)) for F in cert.F),
        "tracking_gain_norm": max(float(np.linalg.norm(F, 2)) for F in track.F),
        "verdicts": {r.id: r.verdict for r in claims.scorecard(computed)},
    }


def test_every_registry_claim_has_a_computed_value(computed):
    missing = [e["id"] for e in claims.load_registry() if e["id"] not in computed]
    assert not missing


def test_every_claim_links_to_a_labelled_cell_of_its_chapter():
    book = Path(__file__).resolve().parents[1] / "book"
    for e in claims.load_registry():
        assert f"({e['cell']})=" in (book / f"{e['chapter']}.md").read_text(), e["id"]


def test_scorecard_refuses_a_claim_without_value(computed):
    partial = dict(computed)
    partial.pop("table4")
    with pytest.raises(KeyError, match="table4"):
        claims.scorecard(partial)


def test_every_verdict_is_one_of_the_five(computed):
    assert {r.verdict for r in claims.scorecard(computed)} <= set(claims.VERDICTS)


def test_key_results_match_the_stored_expected_values(computed):
    fresh = _key_results(computed)
    if os.environ.get("TSPAPER_UPDATE_EXPECTED") == "1":
        EXPECTED.write_text(json.dumps(fresh, indent=1))
    expected = json.loads(EXPECTED.read_text())
    problems = []
    for key, want in expected.items():
        got = fresh[key]
        if key == "verdicts":
            problems += [f"verdict {k}: expected {v!r}, got {got.get(k)!r}"
                         for k, v in want.items() if got.get(k) != v]
            continue
        a, b = np.asarray(got, float), np.asarray(want, float)
        # Relative to each value, but no finer than 1e-9 of the largest
        # (a bound that is zero up to rounding, like max z2, stays comparable).
        rel = np.abs(a - b) / np.maximum(np.abs(b), 1e-9 * np.abs(b).max())
        if a.shape != b.shape or np.any(rel > TOLERANCES[key]):
            problems.append(f"{key}: expected {want}, got {got} "
                            f"(largest relative change {rel.max():.3g}, "
                            f"tolerance {TOLERANCES[key]})")
    assert not problems, "\n".join(problems)


def test_reproduce_command_writes_results_and_figures(tmp_path):
    from tspaper.__main__ import main

    assert main(["reproduce", "--out", str(tmp_path)]) == 0
    results = json.loads((tmp_path / "results.json").read_text())
    assert len(results["claims"]) == len(claims.load_registry())
    assert all((tmp_path / f).stat().st_size > 10_000 for f in results["figures"])
