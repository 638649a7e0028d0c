"""Compare the glued values of two builds of the book.

Usage: python benchmarks/glue_diff.py BUILD_A BUILD_B
where BUILD_* are ``_build`` folders (with ``jupyter_execute/``). Values
that are timings by design (solver times, design-time plots, and figures,
whose PNG bytes embed nothing numeric we glue) are reported apart.
"""

import json
import sys
from pathlib import Path

TIMING = {"tab_solvers", "fig_scaling"}


def glued(build: Path) -> dict:
    out = {}
    for nb in sorted((build / "jupyter_execute").glob("*.ipynb")):
        for cell in json.loads(nb.read_text())["cells"]:
            for o in cell.get("outputs", []):
                meta = o.get("metadata", {}).get("scrapbook")
                if meta:
                    data = o.get("data", {})
                    value = data.get("text/plain") or data.get("text/html") or ""
                    out[f"{nb.stem}:{meta['name']}"] = "".join(value)
    return out


def main(a: str, b: str) -> int:
    ga, gb = glued(Path(a)), glued(Path(b))
    keys = sorted(set(ga) | set(gb))
    differ = [k for k in keys if ga.get(k) != gb.get(k) and k.split(":")[1] not in TIMING
              and not k.split(":")[1].startswith("fig")]
    print(f"{len(keys)} glued values; {len(differ)} differ (timings and figures excluded)")
    for k in differ:
        print(f"  {k}: {ga.get(k)!r:.80} != {gb.get(k)!r:.80}")
    return 1 if differ else 0


if __name__ == "__main__":
    raise SystemExit(main(*sys.argv[1:3]))
