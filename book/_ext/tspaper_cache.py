"""Make the execution cache depend on the tspaper sources.

jupyter-cache keys a notebook by its own cells only, so a change to the
package would ship stale outputs. This extension points myst-nb's cache at
a folder named after a hash of every file of the package: change the code
and the notebooks run again.
"""

from pathlib import Path

from tspaper.cache import package_hash


def _set_cache(app, config):
    build = Path(app.outdir).parent
    config.nb_execution_cache_path = str(
        build / ".jupyter_cache" / package_hash()
    )


def setup(app):
    """Register the hook that sets the cache path once the config is read."""
    app.connect("config-inited", _set_cache, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
