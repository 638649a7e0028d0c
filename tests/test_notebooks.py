"""Build the book with every chapter executed afresh, and check the result.

One forced build (``jupyter-book build -W -n --keep-going book/``) executes
every chapter; a failing cell or any Sphinx warning fails it. Stored outputs
are never trusted. Marked ``notebooks``; ``pytest -m "not notebooks"`` runs
the fast suite alone.
"""

from __future__ import annotations

import json

import pytest

from .book_build import BOOK, chapters

pytestmark = [pytest.mark.notebooks, pytest.mark.xdist_group("book")]


# ipykernel 7 logs this for every kernel it starts on a local TCP socket; it
# is the kernel's own message, not the book's, and harmless on localhost.
KERNEL_NOTICE = "Kernel is running over TCP without encryption"


def test_book_builds_without_warnings(built_book):
    assert built_book.returncode == 0, built_book.log[-6000:]
    warnings = [
        line
        for line in built_book.log.splitlines()
        if "WARNING" in line and KERNEL_NOTICE not in line
    ]
    assert not warnings, "\n".join(warnings[:20])


@pytest.mark.parametrize("chapter", chapters())
def test_chapter_was_executed_without_error(built_book, chapter):
    source = (BOOK / f"{chapter}.md").read_text()
    if "code-cell" not in source:
        pytest.skip(f"{chapter} has no code cells: nothing to execute")
    nb = json.loads(
        (built_book.html.parent / "jupyter_execute" / f"{chapter}.ipynb").read_text()
    )
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert code, f"{chapter}: no code cells in the executed notebook"
    errors = [
        o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"
    ]
    assert not errors
    assert all(c.get("execution_count") for c in code), f"{chapter}: a cell did not run"
