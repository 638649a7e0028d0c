"""Shared fixtures and hypothesis settings."""

import numpy as np
import pytest
from hypothesis import settings

# Deterministic property tests: the same examples on every run.
settings.register_profile("repro", derandomize=True, deadline=None, max_examples=200)
settings.load_profile("repro")


@pytest.fixture(scope="session")
def params():
    from tspaper.arm import PAPER_PARAMS

    return PAPER_PARAMS


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(20261213)


@pytest.fixture(scope="session")
def built_book(tmp_path_factory):
    """Build the book afresh, or return the build TSPAPER_BUILT_BOOK names (its html).

    TSPAPER_BUILT_BOOK lets the browser checks run on a book built once
    (``jupyter-book build book/`` writes ``_build/html``) instead of
    building it again.
    """
    import os
    from pathlib import Path

    from .book_build import Build, build_or_read

    if os.environ.get("TSPAPER_BUILT_BOOK"):
        html = Path(os.environ["TSPAPER_BUILT_BOOK"])
        if not (html / "index.html").is_file() and not (html / "intro.html").is_file():
            pytest.fail(f"TSPAPER_BUILT_BOOK={html} holds no built book")
        return Build(0, "", html)
    return build_or_read(tmp_path_factory.mktemp("book"))
