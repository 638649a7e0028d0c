"""The article's items are "paper Table 1", never bare (.ci/paper_numbering.py)."""

import importlib.util
import subprocess
import sys

import pytest

from .book_build import ROOT

SCRIPT = ROOT / ".ci" / "paper_numbering.py"


@pytest.fixture(scope="module")
def numbering():
    spec = importlib.util.spec_from_file_location("paper_numbering", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize(
    "line, fixed",
    [
        (
            "Table 3 does not pair with Table 2",
            "Paper Table 3 does not pair with paper Table 2",
        ),
        ("proves the article's eq. (2) and", "proves paper eq. (2) and"),
        ("the uncertainty (eq. 21) is", "the uncertainty (paper eq. (21)) is"),
        ("### Theorem 1 has no solution", "### Paper Theorem 1 has no solution"),
        ("The paper's Fig. 2 shows", "Paper Fig. 2 shows"),
        ("paper Table 1 stays", "paper Table 1 stays"),
    ],
)
def test_bare_article_items_are_named_paper_items(numbering, line, fixed):
    assert numbering.fix_text(line) == fixed


def test_code_roles_math_and_labels_are_left_alone(numbering):
    line = "{numref}`tab-table1` with `Table 1` and $Table 1$"
    assert numbering.fix_text(line) == line
    chapter = "```{code-cell} ipython3\nx = 'Table 1'\n```\n(fig-1)=\n:name: Table 1\n"
    assert numbering.fix_markdown(chapter) == chapter


def test_a_wrapped_line_does_not_start_a_sentence(numbering):
    text = "The bounds of\nTable 1 are wrong."
    assert numbering.fix_markdown(text) == "The bounds of\npaper Table 1 are wrong."


def test_the_pass_is_idempotent(numbering):
    once = numbering.fix_text(
        "Table 3 does not pair with the article's Table 2 (eq. 7)"
    )
    assert numbering.fix_text(once) == once


def test_the_chapters_and_the_scorecard_name_no_bare_article_item():
    result = subprocess.run(
        [sys.executable, str(SCRIPT), "--check"], capture_output=True, text=True
    )
    assert result.returncode == 0, (
        "run .ci/paper_numbering.py:\n" + result.stdout[:2000]
    )
