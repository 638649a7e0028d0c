"""The book's configuration (``_config.yml``, ``_toc.yml``) and its cache extension.

Plain file checks: nothing is built or executed here.
"""

from __future__ import annotations

import importlib.util

import yaml

from .book_build import BOOK, ROOT


def _config() -> dict:
    return yaml.safe_load((ROOT / "_config.yml").read_text())


def _cache_extension():
    path = BOOK / "_ext" / "tspaper_cache.py"
    spec = importlib.util.spec_from_file_location("tspaper_cache", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_toc_symlink_points_to_the_top_level_toc():
    link = BOOK / "_toc.yml"
    assert link.is_symlink() and link.resolve() == (ROOT / "_toc.yml").resolve()


def test_a_failing_cell_fails_the_build():
    cfg = _config()
    assert cfg["execute"]["allow_errors"] is False
    assert cfg["sphinx"]["config"]["nb_execution_raise_on_error"] is True


def test_cached_execution_goes_through_the_package_keyed_cache():
    cfg = _config()
    assert cfg["execute"]["execute_notebooks"] == "cache"
    ext = cfg["sphinx"]["local_extensions"]
    assert "tspaper_cache" in ext
    assert (ROOT / ext["tspaper_cache"] / "tspaper_cache.py").is_file()


def test_figures_tables_and_equations_are_numbered():
    sphinx = _config()["sphinx"]["config"]
    assert sphinx["numfig"] is True and sphinx["math_numfig"] is True


def test_the_execution_cache_is_keyed_on_the_package_hash():
    ext = _cache_extension()
    from tspaper.cache import package_hash

    assert ext.package_hash is package_hash
