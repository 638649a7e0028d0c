"""Execute every chapter of the book, and build the book.

Stored outputs are never trusted: each chapter is converted from its MyST
source and executed afresh. Marked ``notebooks``; ``pytest -m "not
notebooks"`` runs the fast suite alone.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"

pytestmark = pytest.mark.notebooks


def _chapters() -> list[str]:
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [toc["root"]]
    for entry in toc.get("chapters", []):
        files.append(entry["file"])
    return files


def test_toc_symlink_points_to_the_top_level_toc():
    link = BOOK / "_toc.yml"
    assert link.is_symlink() and link.resolve() == (ROOT / "_toc.yml").resolve()


@pytest.mark.parametrize("chapter", _chapters())
def test_chapter_executes_without_error(chapter, tmp_path):
    import jupytext
    from nbclient import NotebookClient

    nb = jupytext.read(BOOK / f"{chapter}.md")
    client = NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(BOOK)}})
    client.execute()  # raises CellExecutionError on the first failing cell


def test_book_builds(tmp_path):
    """``jupyter-book build book/`` from the repository root, forced execution."""
    exe = shutil.which("jupyter-book") or str(Path(sys.executable).with_name("jupyter-book"))
    out = tmp_path / "build"
    cmd = [exe, "build", "book/", "--path-output", str(out), "--all"]
    env = dict(os.environ)
    # Force execution: the jupyter-cache key ignores the package sources.
    cmd += ["--config", str(_forced_config(tmp_path))]
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    assert (out / "_build" / "html" / "model.html").exists()


def _forced_config(tmp_path: Path) -> Path:
    cfg = yaml.safe_load((ROOT / "_config.yml").read_text())
    cfg["execute"]["execute_notebooks"] = "force"
    cfg["bibtex_bibfiles"] = [str(BOOK / f) for f in cfg["bibtex_bibfiles"]]
    path = tmp_path / "_config.yml"
    path.write_text(yaml.safe_dump(cfg))
    return path
