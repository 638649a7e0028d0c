"""Make the execution cache depend on the tspaper sources.

jupyter-cache keys a notebook by its own cells only, so a change to the
package would ship stale outputs. This extension points myst-nb's cache at
a folder named after a hash of every file of the package: change the code
and the notebooks run again.
"""

import hashlib
from pathlib import Path

import tspaper


def package_hash() -> str:
    """Return a hash of the package sources: 16 hex digits of a SHA-256.

    The digest covers the relative path and the bytes of every ``.py``,
    ``.yaml`` and ``.json`` file of the installed ``tspaper`` package, in
    sorted order, so that a change to any of them gives another cache folder.
    """
    root = Path(tspaper.__file__).parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*")):
        if path.is_file() and path.suffix in {".py", ".yaml", ".json"}:
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _set_cache(app, config):
    build = Path(app.outdir).parent
    config.nb_execution_cache_path = str(
        build / ".jupyter_cache" / package_hash()
    )


def setup(app):
    """Register the hook that sets the cache path once the config is read."""
    app.connect("config-inited", _set_cache, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
