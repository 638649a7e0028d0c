"""The book's Sphinx extensions (book/_ext), each on a tiny project.

``{glue:table}`` numbers a glued output as a table, ``{glue:figure}`` still
as a figure; ``tspaper_mathjax`` serves the MathJax named by
TSPAPER_MATHJAX_DIR from the build, and refuses a directory without it.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from .book_build import BOOK

# Three Sphinx builds of a few seconds each.
pytestmark = pytest.mark.slow

CONF = f"""
import sys
sys.path.insert(0, {str(BOOK / "_ext")!r})
extensions = ["myst_nb", "tspaper_tables", "tspaper_mathjax"]
nb_execution_mode = "off"
myst_enable_extensions = ["dollarmath"]
numfig = True
"""

MARKDOWN = """\
```{glue:figure} fig_x
:name: fig-x

A figure.
```

```{glue:table} tab_x
:name: tab-x

A table.
```

See {numref}`tab-x` and {numref}`fig-x`, and $x$ (MathJax is loaded on
pages with mathematics only).
"""


def _glued(name, data):
    from myst_nb.ext.glue import GLUE_PREFIX

    return nbformat.v4.new_output(
        "display_data",
        data={GLUE_PREFIX + k: v for k, v in data.items()},
        metadata={"scrapbook": {"name": name, "mime_prefix": GLUE_PREFIX}},
    )


def _project(tmp: Path) -> Path:
    src = tmp / "src"
    src.mkdir()
    (src / "conf.py").write_text(CONF)
    cell = nbformat.v4.new_code_cell("glue(...)")
    cell.outputs = [
        _glued("fig_x", {"text/plain": "a plot"}),
        _glued(
            "tab_x",
            {"text/plain": "x", "text/html": "<table class='dataframe'></table>"},
        ),
    ]
    nb = nbformat.v4.new_notebook(
        cells=[nbformat.v4.new_markdown_cell("# Title"), cell],
        metadata={
            "kernelspec": {"name": "python3", "display_name": "Python 3"},
            "language_info": {"name": "python", "pygments_lexer": "ipython3"},
        },
    )
    nb.cells.append(nbformat.v4.new_markdown_cell(MARKDOWN))
    nbformat.write(nb, src / "index.ipynb")
    return src


def _build(src: Path, out: Path, mathjax: str | None):
    env = {k: v for k, v in os.environ.items() if k != "TSPAPER_MATHJAX_DIR"}
    if mathjax is not None:
        env["TSPAPER_MATHJAX_DIR"] = mathjax
    cmd = [sys.executable, "-m", "sphinx", "-W", "-q", "-b", "html", src, out]
    return subprocess.run(cmd, env=env, capture_output=True, text=True)


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    return _project(tmp_path_factory.mktemp("ext"))


@pytest.fixture(scope="module")
def fake_mathjax(tmp_path_factory):
    es5 = tmp_path_factory.mktemp("mathjax") / "es5"
    (es5 / "output").mkdir(parents=True)
    (es5 / "tex-mml-chtml.js").write_text("/* MathJax */")
    (es5 / "output" / "font.woff").write_text("")
    return es5


def test_glued_table_is_numbered_as_a_table(project, fake_mathjax, tmp_path):
    proc = _build(project, tmp_path / "out", str(fake_mathjax))
    assert proc.returncode == 0, proc.stderr
    html = (tmp_path / "out" / "index.html").read_text()
    table = re.search(
        r'<figure class="[^"]*tspaper-table[^"]*" id="tab-x">(.*?)</figure>', html, re.S
    )
    assert table, "no table figure for tab-x"
    # Caption first, numbered as a table.
    assert table.group(1).lstrip().startswith("<figcaption>")
    assert '<span class="caption-number">Table 1 </span>' in table.group(1)
    assert '<span class="caption-number">Fig. 1 </span>' in html
    refs = re.findall(r'<span class="std std-numref">([^<]*)</span>', html)
    assert refs == ["Table 1", "Fig. 1"]
    # The local MathJax is copied and loaded.
    out = tmp_path / "out" / "_static" / "mathjax"
    assert (out / "tex-mml-chtml.js").is_file()
    assert (out / "output" / "font.woff").is_file()
    assert 'src="_static/mathjax/tex-mml-chtml.js"' in html


def test_without_a_local_mathjax_the_pages_use_the_default(project, tmp_path):
    proc = _build(project, tmp_path / "out", None)
    assert proc.returncode == 0, proc.stderr
    html = (tmp_path / "out" / "index.html").read_text()
    assert "_static/mathjax" not in html
    assert re.search(r'<script[^>]*src="https://[^"]*tex-mml-chtml\.js"', html)
    assert not (tmp_path / "out" / "_static" / "mathjax").exists()


def test_a_directory_without_mathjax_is_refused(project, tmp_path):
    proc = _build(project, tmp_path / "out", str(tmp_path))
    assert proc.returncode != 0
    assert "has no tex-mml-chtml.js" in proc.stderr


NAV_CONF = f"""
import sys
sys.path.insert(0, {str(BOOK / "_ext")!r})
extensions = ["myst_nb", "tspaper_navigation"]
html_theme = "sphinx_book_theme"
nb_execution_mode = "off"
"""

NAV_PAGES = {
    "index.md": "# Intro\n\n```{toctree}\n:caption: Audit\na\nb\n```\n\n"
    "```{toctree}\n:caption: API reference\napi\n```\n",
    "a.md": "# Chapter A\n\nText.\n",
    "b.md": "# Chapter B\n\nThe last chapter.\n",
    "api.md": "# API reference\n\n```{toctree}\n_autosummary/x\n```\n",
    "_autosummary/x.md": "# x\n\nA module page.\n",
}


@pytest.fixture(scope="module")
def navigation(tmp_path_factory):
    src = tmp_path_factory.mktemp("nav")
    (src / "conf.py").write_text(NAV_CONF)
    for name, text in NAV_PAGES.items():
        (src / name).parent.mkdir(parents=True, exist_ok=True)
        (src / name).write_text(text)
    proc = _build(src, src / "_out", None)
    assert proc.returncode == 0, proc.stderr
    return src / "_out"


def _nav(html: str, cls: str) -> str | None:
    m = re.search(rf'<a class="{cls}"\s+href="([^"]+)"', html)
    return m.group(1) if m else None


def test_next_from_the_last_chapter_does_not_enter_the_api(navigation):
    assert _nav((navigation / "a.html").read_text(), "right-next") == "b.html"
    assert _nav((navigation / "b.html").read_text(), "right-next") is None


def test_the_api_page_has_no_previous_link_into_the_chapters(navigation):
    html = (navigation / "api.html").read_text()
    assert _nav(html, "left-prev") is None
    assert _nav(html, "right-next") == "_autosummary/x.html"


def test_each_chapter_ends_with_a_link_to_the_next_and_the_last_with_none(navigation):
    link = re.compile(r'<p class="tspaper-next">Next: <a [^>]*href="([^"]+)"')
    assert link.findall((navigation / "index.html").read_text()) == ["a.html"]
    assert link.findall((navigation / "a.html").read_text()) == ["b.html"]
    assert link.findall((navigation / "b.html").read_text()) == []
    assert link.findall((navigation / "api.html").read_text()) == []
