"""The scorecard as HTML: a summary strip, one compact row per item, details on demand.

Presentation only: the verdicts come from :func:`tspaper.paper.claims.scorecard`.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from html import escape

from .claims import VERDICTS, Verdict

__all__ = ["scorecard_html", "VERDICT_COLOURS", "SHORT"]

#: Background colour of each verdict's chip.
VERDICT_COLOURS = {
    "reproduced": "#2e7d32",
    "reproduced within tolerance": "#689f38",
    "differs": "#ef6c00",
    "not reproducible": "#c62828",
    "paper inconsistent": "#6a1b9a",
    "by construction": "#546e7a",
}
#: Longest "published" or "ours" text shown in the row; longer ones link to the chapter.
SHORT = 36

_CSS = """
<style>
.sc-summary { display: flex; flex-wrap: wrap; gap: .4em; margin: .5em 0 1em; }
.sc-chip { display: inline-block; color: #fff; border-radius: 1em; padding: .1em .7em;
           font-size: .85em; white-space: nowrap; }
.sc-wrap { width: 100%; overflow-x: auto; }
table.scorecard { width: 100%; border-collapse: collapse; font-size: .85em; }
table.scorecard th, table.scorecard td { padding: .3em .5em; border-bottom: 1px solid #ddd;
                                         vertical-align: top; text-align: left; }
table.scorecard td.sc-item { min-width: 14em; }
table.scorecard .sc-where { color: #666; font-size: .9em; }
table.scorecard details { max-width: 28em; }
table.scorecard details p { margin: .3em 0; overflow-wrap: anywhere; }
</style>
"""


def _slug(verdict: str) -> str:
    return verdict.replace(" ", "-")


def _chip(verdict: str, text: str | None = None) -> str:
    colour = VERDICT_COLOURS[verdict]
    return (
        f'<span class="sc-chip sc-{_slug(verdict)}" style="background:{colour}">'
        f"{escape(text or verdict)}</span>"
    )


def _short(text: str, row: Verdict) -> str:
    """Return the text itself if short, else a link to the cell that shows it."""
    if len(text) <= SHORT:
        return escape(text)
    label = row.item.split(",")[0]
    return f'<a href="{row.link}">see {escape(label)}</a>'


def scorecard_html(rows: Sequence[Verdict]) -> str:
    """HTML of the scorecard: a strip of verdict counts, then the compact table."""
    counts = Counter(r.verdict for r in rows)
    strip = "".join(_chip(v, f"{counts[v]} {v}") for v in VERDICTS if counts[v])
    body = []
    for r in rows:
        details = (
            f"<details><summary>why</summary><p>{escape(r.reason or '—')}</p>"
            f"<p><b>published:</b> {escape(r.published)}</p>"
            f"<p><b>ours:</b> {escape(r.ours)}</p></details>"
        )
        body.append(
            f'<tr id="sc-{escape(r.id)}"><td class="sc-item">{escape(r.item)}<br>'
            f'<span class="sc-where">{escape(r.where)}</span></td>'
            f"<td>{_short(r.published, r)}</td><td>{_short(r.ours, r)}</td>"
            f"<td>{_chip(r.verdict)}</td>"
            f'<td><a href="{r.link}">{escape(r.chapter)}</a></td><td>{details}</td></tr>'
        )
    head = (
        "<tr><th>item</th><th>published</th><th>ours</th><th>verdict</th>"
        "<th>computed in</th><th>details</th></tr>"
    )
    return (
        f'{_CSS}<div class="sc-summary">{strip}</div><div class="sc-wrap">'
        f'<table class="scorecard"><thead>{head}</thead><tbody>{"".join(body)}</tbody>'
        f"</table></div>"
    )
