"""Compare the glued numbers of two builds of the book.

Usage: python benchmarks/glue_diff.py HTML_A HTML_B
where HTML_* are built ``_build/html`` folders. Every ``{glue:text}`` value
renders as ``<span class="pasted-text">``; glued tables as HTML tables
inside pasted outputs. The solver-timing table and the status page are excluded: they are timings.
"""

import re
import sys
from pathlib import Path

TEXT = re.compile(r'<span class="pasted-text">(.*?)</span>', re.S)
TABLE = re.compile(r"<table.*?</table>", re.S)
TIMING_HINT = "time (s)"  # the solver table
# The status page lists execution times per chapter: timings by design.
SKIP_PAGES = {"status"}


def glued(html: Path) -> dict:
    out = {}
    for page in sorted(html.glob("*.html")):
        if page.stem in SKIP_PAGES:
            continue
        text = page.read_text()
        for i, v in enumerate(TEXT.findall(text)):
            out[f"{page.stem}:text{i}"] = v
        for i, v in enumerate(TABLE.findall(text)):
            if TIMING_HINT not in v:
                out[f"{page.stem}:table{i}"] = v
    return out


def main(a: str, b: str) -> int:
    ga, gb = glued(Path(a)), glued(Path(b))
    keys = sorted(set(ga) | set(gb))
    differ = [k for k in keys if ga.get(k) != gb.get(k)]
    print(
        f"{len(keys)} glued values and tables; {len(differ)} differ (timing table excluded)"
    )
    for k in differ:
        print(f"  {k}: {ga.get(k)!r:.100} != {gb.get(k)!r:.100}")
    return 1 if differ else 0


if __name__ == "__main__":
    raise SystemExit(main(*sys.argv[1:3]))
