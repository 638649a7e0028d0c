"""Serve MathJax from the book itself when a local copy is installed.

If the environment variable ``TSPAPER_MATHJAX_DIR`` names a MathJax 3
``es5`` directory (e.g. ``npm install --prefix /tmp/mj mathjax@3.2.2``
gives ``/tmp/mj/node_modules/mathjax/es5``) when the book is built, that
directory is copied to ``_static/mathjax`` of the HTML and the pages load
MathJax from there, so the book reads offline. Without the variable the
pages use Sphinx's default (a CDN).
"""

import os
import shutil
from pathlib import Path

from sphinx.errors import ConfigError

ENV = "TSPAPER_MATHJAX_DIR"
ENTRY = "tex-mml-chtml.js"
TARGET = "mathjax"


def local_mathjax() -> Path | None:
    """Return the MathJax ``es5`` directory named by ``$TSPAPER_MATHJAX_DIR``."""
    value = os.environ.get(ENV)
    if not value:
        return None
    path = Path(value).expanduser().resolve()
    if not (path / ENTRY).is_file():
        raise ConfigError(
            f"{ENV}={value} has no {ENTRY}: expected MathJax 3 es5"
        )
    return path


def _set_path(app, config):
    if local_mathjax() is not None:
        # Relative to _static (Sphinx's add_js_file rule).
        config.mathjax_path = f"{TARGET}/{ENTRY}"


def _copy(app, exception):
    source = local_mathjax()
    if (
        exception is None
        and source is not None
        and app.builder.format == "html"
    ):
        target = Path(app.outdir) / "_static" / TARGET
        shutil.copytree(source, target, dirs_exist_ok=True)


def setup(app):
    """Register the extension with Sphinx."""
    app.connect("config-inited", _set_path, priority=900)
    app.connect("build-finished", _copy)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
