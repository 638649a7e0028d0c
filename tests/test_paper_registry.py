"""One claim, one function: the registry against claims.yaml and the chapters."""

import re
from pathlib import Path

import pytest

from tspaper.paper import claims

BOOK = Path(__file__).resolve().parents[1] / "book"


def _labelled_code_cell(chapter: str, label: str) -> str:
    """Return the source of the code cell that follows ``(label)=`` in a chapter."""
    text = (BOOK / f"{chapter}.md").read_text()
    match = re.search(
        rf"^\({re.escape(label)}\)=\n```{{code-cell}}[^\n]*\n(.*?)^```",
        text,
        flags=re.MULTILINE | re.DOTALL,
    )
    assert match, f"{chapter}: no code cell right after ({label})="
    return match.group(1)


def test_every_published_item_has_exactly_one_registered_function():
    ids = [e["id"] for e in claims.load_registry()]
    assert len(ids) == len(set(ids))
    assert set(claims.REGISTRY) == set(ids)


def test_each_function_lists_the_claims_it_is_registered_for():
    for func in claims.claim_functions():
        assert {i for i, f in claims.REGISTRY.items() if f is func} == set(
            func.claim_ids
        )


def test_registering_a_claim_twice_is_refused_and_registers_nothing():
    with pytest.raises(ValueError, match="table1"):
        claims.claim("new_item", "table1")(lambda params: None)
    assert claims.REGISTRY["table1"] is claims.table1
    assert "new_item" not in claims.REGISTRY


@pytest.mark.parametrize("func", claims.claim_functions(), ids=lambda f: f.__name__)
def test_each_function_is_called_by_the_cell_its_claims_link_to(func):
    entries = [e for e in claims.load_registry() if e["id"] in func.claim_ids]
    cells = {(e["chapter"], e["cell"]) for e in entries}
    calls = [
        (chapter, cell)
        for chapter, cell in cells
        if re.search(
            rf"\bclaims\.{func.__name__}\(", _labelled_code_cell(chapter, cell)
        )
    ]
    assert calls, f"no cell of {sorted(cells)} calls claims.{func.__name__}()"


def test_every_claim_function_is_public_and_documented():
    for func in claims.claim_functions():
        assert func.__name__ in claims.__all__
        assert func.__doc__ and func.__doc__.strip()


def test_compute_refuses_a_function_that_leaves_out_one_of_its_claims(monkeypatch):
    def partial(params):
        return claims.Evidence({"a": 1.0})

    partial.claim_ids = ("a", "b")
    monkeypatch.setattr(claims, "REGISTRY", {"a": partial, "b": partial})
    with pytest.raises(ValueError, match="registered for"):
        claims.compute()


def test_compute_reads_a_claim_the_chapter_computed_instead_of_recomputing(
    tmp_path, monkeypatch
):
    monkeypatch.setenv("TSPAPER_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("TSPAPER_CACHE", raising=False)
    calls = []

    @claims.claim("cache_probe")
    def probe(params=None, runs=None):
        calls.append(runs)
        return claims.Evidence({"cache_probe": 1.0})

    try:
        monkeypatch.setattr(claims, "REGISTRY", {"cache_probe": probe})
        probe("arm")  # the chapter's call, parameters alone: fills the entry
        computed = claims.compute("arm")
        assert calls == [None] and computed["cache_probe"] == 1.0
        probe("arm", runs="given")  # inputs given: computed with them
        assert calls == [None, "given"]
    finally:
        monkeypatch.undo()
        claims.REGISTRY.pop("cache_probe", None)
