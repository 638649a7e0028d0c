"""Build the book once per test session (forced execution, warnings as errors).

``python -m tests.book_build DIR`` builds it outside pytest, into DIR, and
stores the log and the return code there; with ``TSPAPER_BOOK_BUILD=DIR``
the tests read that build instead of building again (CI builds once, first,
so that the disk cache of results it fills serves the tests that follow).

With TSPAPER_MATHJAX_DIR set, the book's own extension (book/_ext/
tspaper_mathjax.py) serves that MathJax from the build, as the browser
tests need on a machine without the CDN.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"


def _toc() -> dict:
    return yaml.safe_load((ROOT / "_toc.yml").read_text())


def parts() -> list[tuple[str | None, list[str]]]:
    """Return the parts of ``_toc.yml`` as (caption, files); one untitled part if none."""
    toc = _toc()
    if "parts" in toc:
        return [
            (p.get("caption"), [e["file"] for e in p.get("chapters", [])])
            for p in toc["parts"]
        ]
    return [(None, [e["file"] for e in toc.get("chapters", [])])]


#: The caption of the API reference's part of the table of contents.
API_PART = "API reference"


def chapters() -> list[str]:
    """Return every page of the table of contents, the root first, in order."""
    return [_toc()["root"]] + [f for _, files in parts() for f in files]


def reading_path() -> list[str]:
    """Return the pages a reader walks with "Next": all but the API part."""
    return [_toc()["root"]] + [
        f for caption, files in parts() if caption != API_PART for f in files
    ]


@dataclass
class Build:
    returncode: int
    log: str
    html: Path


def _config(tmp: Path) -> Path:
    cfg = yaml.safe_load((ROOT / "_config.yml").read_text())
    # Every chapter is executed: the execution cache lives inside the output
    # folder, which build() empties first, so nothing stored is trusted. The
    # cache mode lets book/_ext/tspaper_parallel.py run two chapters at once.
    cfg["execute"]["execute_notebooks"] = "cache"
    cfg["bibtex_bibfiles"] = [str(BOOK / f) for f in cfg["bibtex_bibfiles"]]
    cfg["sphinx"]["local_extensions"] = {
        k: str(ROOT / v) for k, v in cfg["sphinx"]["local_extensions"].items()
    }
    path = tmp / "_config.yml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def build(tmp: Path) -> Build:
    exe = shutil.which("jupyter-book") or str(
        Path(sys.executable).with_name("jupyter-book")
    )
    out = tmp / "out"
    shutil.rmtree(out / "_build" / ".jupyter_cache", ignore_errors=True)
    cmd = [
        exe,
        "build",
        "book/",
        "--path-output",
        str(out),
        "--all",
        "-W",
        "-n",
        "--keep-going",
        "--config",
        str(_config(tmp)),
    ]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    return Build(proc.returncode, proc.stdout + proc.stderr, out / "_build" / "html")


def stored(path: Path) -> Build:
    """Read a build made by ``python -m tests.book_build DIR``."""
    meta = json.loads((path / "build.json").read_text())
    return Build(
        meta["returncode"], (path / "build.log").read_text(), Path(meta["html"])
    )


def build_or_read(tmp: Path) -> Build:
    """Return the build named by ``$TSPAPER_BOOK_BUILD``, or a new one in ``tmp``."""
    given = os.environ.get("TSPAPER_BOOK_BUILD")
    return stored(Path(given)) if given else build(tmp)


if __name__ == "__main__":
    target = Path(sys.argv[1]).resolve()
    target.mkdir(parents=True, exist_ok=True)
    result = build(target)
    (target / "build.log").write_text(result.log)
    (target / "build.json").write_text(
        json.dumps({"returncode": result.returncode, "html": str(result.html)})
    )
    print(f"book built into {result.html} (return code {result.returncode})")
