"""The disk cache: one entry per source version and arguments."""

import shutil
from pathlib import Path

import pytest

from tspaper import cache


@pytest.fixture
def store(tmp_path, monkeypatch):
    monkeypatch.setenv("TSPAPER_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("TSPAPER_CACHE", raising=False)
    return tmp_path


def _counting():
    calls = []

    @cache.cached
    def square(x, offset=0):
        calls.append(x)
        return x * x + offset

    return square, calls


def test_a_second_call_with_the_same_arguments_is_read_from_disk(store):
    square, calls = _counting()
    assert square(3) == 9 and square(3) == 9
    assert calls == [3]
    assert list(cache.cache_dir().rglob("*.pkl"))


def test_other_arguments_are_other_entries(store):
    square, calls = _counting()
    square(3), square(4), square(3, offset=1)
    assert calls == [3, 4, 3]


def test_disabled_computes_afresh_and_writes_nothing(store):
    square, calls = _counting()
    with cache.disabled():
        square(5), square(5)
    assert calls == [5, 5]
    assert not list(store.rglob("*.pkl"))


def test_the_environment_switch_turns_the_cache_off(store, monkeypatch):
    monkeypatch.setenv("TSPAPER_CACHE", "off")
    square, calls = _counting()
    square(2), square(2)
    assert calls == [2, 2]


def test_a_closure_result_is_stored_and_read_back(store):
    @cache.cached
    def make(k):
        return lambda v: k * v  # a premise function, say

    make(2)
    assert make(2)(5) == 10


def test_a_changed_source_file_gives_another_cache_folder(tmp_path):
    package = tmp_path / "pkg"
    shutil.copytree(Path(cache.__file__).parent, package)
    before = cache.package_hash(package)
    (package / "notes.txt").write_text("not a source")
    cache._hash_of.cache_clear()
    assert cache.package_hash(package) == before
    with (package / "arm" / "dynamics.py").open("a") as fh:
        fh.write("\n# edited\n")
    cache._hash_of.cache_clear()
    assert cache.package_hash(package) != before


def test_a_changed_source_file_invalidates_the_entries(store, monkeypatch):
    square, calls = _counting()
    square(6)
    monkeypatch.setattr(cache, "package_hash", lambda root=None: "another-version")
    square(6)
    assert calls == [6, 6]


def test_an_unreadable_entry_is_recomputed_with_a_warning(store):
    square, calls = _counting()
    square(7)
    for path in store.rglob("*.pkl"):
        path.write_bytes(b"truncated")
    with pytest.warns(cache.CacheWarning, match="unreadable"):
        assert square(7) == 49
    assert calls == [7, 7]


def test_a_dataclass_argument_counts_by_its_fields_not_its_cached_values(store):
    from dataclasses import dataclass
    from functools import cached_property

    @dataclass(frozen=True)
    class Arm:
        mass: float

        @cached_property
        def doubled(self):
            return 2 * self.mass

    calls = []

    @cache.cached
    def weight(arm):
        calls.append(arm.mass)
        return arm.mass

    fresh, used = Arm(1.5), Arm(1.5)
    used.doubled  # fills the instance's __dict__, as a computation may
    weight(fresh), weight(used)
    assert calls == [1.5]
