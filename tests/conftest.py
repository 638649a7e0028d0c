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
    from .book_build import build_or_read

    return build_or_read(tmp_path_factory.mktemp("book"))
