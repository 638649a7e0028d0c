"""Build the book once per test session (forced execution, warnings as errors).

With TSPAPER_MATHJAX_DIR set, the book's own extension (book/_ext/
tspaper_mathjax.py) serves that MathJax from the build, as the browser
tests need on a machine without the CDN.
"""

from __future__ import annotations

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
    # Force execution: never trust a cache in a test.
    cfg["execute"]["execute_notebooks"] = "force"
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
