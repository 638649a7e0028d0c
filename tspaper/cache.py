"""Expensive results computed once per source version and kept on disk.

:func:`cached` wraps a function so that its result is stored under a key
made of the function's name and its arguments (hashed by
``joblib.hash``), in a folder named after :func:`package_hash`, the
hash of every source file of ``tspaper`` and of the versions of the
numerical packages (:func:`environment_hash`). The chapters, the scorecard,
``python -m tspaper reproduce`` and the tests call the same functions, so
they read the same entries; a change to any source file gives a new folder
and everything is computed again.

The folder is ``$TSPAPER_CACHE_DIR`` if set, else ``_build/tspaper-cache``
at the root of the source checkout, else ``~/.cache/tspaper`` for an
installed package. ``TSPAPER_CACHE=off`` (or :func:`disabled`) turns the
cache off: every call computes afresh and nothing is written.

Values are stored with cloudpickle, which also stores the closures of the
T-S models (their premise functions).
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import os
import tempfile
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

__all__ = [
    "cached",
    "cache_dir",
    "package_hash",
    "environment_hash",
    "KEYED_PACKAGES",
    "disabled",
    "clear",
    "CacheWarning",
]

_SOURCE_SUFFIXES = {".py", ".yaml", ".json"}
_state = {"off": False}


class CacheWarning(UserWarning):
    """A result could not be stored or read back; it was computed afresh."""


@functools.lru_cache(maxsize=8)
def _hash_of(root: str) -> str:
    digest = hashlib.sha256()
    base = Path(root)
    for path in sorted(base.rglob("*")):
        if path.is_file() and path.suffix in _SOURCE_SUFFIXES:
            digest.update(path.relative_to(base).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def package_hash(root: str | None = None) -> str:
    """Return 16 hex digits of a SHA-256 over the package sources.

    The digest covers the relative path and the bytes of every ``.py``,
    ``.yaml`` and ``.json`` file under ``root`` (the installed ``tspaper``
    package by default), in sorted order. It is computed once per process.
    """
    if root is None:
        root = Path(__file__).parent
    return _hash_of(str(Path(root).resolve()))


#: Installed packages whose versions are part of the cache key: a new solver
#: or numpy release may change the numbers as much as a source change does.
KEYED_PACKAGES = ("numpy", "scipy", "sympy", "cvxpy", "clarabel", "scs", "numba")


@functools.lru_cache(maxsize=1)
def environment_hash() -> str:
    """Return 8 hex digits over the Python version and :data:`KEYED_PACKAGES`' versions."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    parts = [platform.python_version()]
    for name in KEYED_PACKAGES:
        try:
            parts.append(f"{name}=={version(name)}")
        except PackageNotFoundError:
            parts.append(f"{name} missing")
    return hashlib.sha256(";".join(parts).encode()).hexdigest()[:8]


def cache_dir():
    """Return the folder of this source version's cache entries.

    Its name joins :func:`package_hash` and :func:`environment_hash`.
    """
    env = os.environ.get("TSPAPER_CACHE_DIR")
    if env:
        base = Path(env)
    else:
        checkout = Path(__file__).resolve().parent.parent
        if (checkout / "_config.yml").is_file():
            base = checkout / "_build" / "tspaper-cache"
        else:
            base = Path.home() / ".cache" / "tspaper"
    return base / f"{package_hash()}-{environment_hash()}"


def _off() -> bool:
    return _state["off"] or os.environ.get("TSPAPER_CACHE", "").lower() in {
        "off",
        "0",
        "no",
    }


@contextlib.contextmanager
def disabled() -> Iterator[None]:
    """Compute afresh inside the block: read nothing from the cache, write nothing."""
    old = _state["off"]
    _state["off"] = True
    try:
        yield
    finally:
        _state["off"] = old


def clear() -> None:
    """Delete this source version's cache entries."""
    import shutil

    shutil.rmtree(cache_dir(), ignore_errors=True)


def _key_of(value):
    """Return ``value`` as what it states: a dataclass by its fields, recursively.

    A dataclass may carry values cached on the instance (a ``cached_property``
    filled by an earlier computation); its fields alone say what it is, so
    that equal arguments hash alike in every process.
    """
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (
            type(value).__module__,
            type(value).__qualname__,
            tuple(
                (f.name, _key_of(getattr(value, f.name)))
                for f in dataclasses.fields(value)
            ),
        )
    if isinstance(value, (list, tuple)):
        return (type(value).__name__, tuple(_key_of(v) for v in value))
    if isinstance(value, dict):
        return ("dict", tuple((k, _key_of(v)) for k, v in value.items()))
    return value


def cached(func: Callable[..., Any]) -> Callable[..., Any]:
    """Store ``func``'s results on disk, keyed on the sources and the arguments.

    The arguments must be hashable by ``joblib.hash`` (numbers, arrays,
    dataclasses of them, a dataclass counted by its fields only); if they
    are not, the call computes without the
    cache and a :class:`CacheWarning` says why. The wrapped function keeps
    ``func``'s name, docstring and signature; ``wrapper.uncached`` calls
    ``func`` directly.

    Examples
    --------
    >>> @cached
    ... def square(x):
    ...     return x * x
    >>> with disabled():
    ...     square(3)
    9
    """
    name = f"{func.__module__}.{func.__qualname__}"

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        if _off():
            return func(*args, **kwargs)
        import cloudpickle
        import joblib

        try:
            key = joblib.hash((name, _key_of(args), _key_of(sorted(kwargs.items()))))
        except Exception as exc:  # closures or open handles among the arguments
            warnings.warn(
                f"{name}: arguments cannot be hashed ({exc}); not cached",
                CacheWarning,
                stacklevel=2,
            )
            return func(*args, **kwargs)
        path = cache_dir() / name / f"{key}.pkl"
        if path.is_file():
            try:
                with path.open("rb") as fh:
                    return cloudpickle.load(fh)
            except Exception as exc:  # a truncated or stale entry
                warnings.warn(
                    f"{name}: cache entry unreadable ({exc}); recomputed",
                    CacheWarning,
                    stacklevel=2,
                )
        value = func(*args, **kwargs)
        try:
            data = cloudpickle.dumps(value)
        except Exception as exc:
            warnings.warn(
                f"{name}: result cannot be stored ({exc}); not cached",
                CacheWarning,
                stacklevel=2,
            )
            return value
        path.parent.mkdir(parents=True, exist_ok=True)
        # Write then rename, so that a parallel reader never sees half a file.
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
        return value

    wrapper.uncached = func  # type: ignore[attr-defined]
    return wrapper
