"""The scorecard's HTML (tspaper.paper.render), on hand-made rows."""

import re

from tspaper.paper.claims import VERDICTS, Verdict
from tspaper.paper.render import COLUMNS, scorecard_html


def _rows():
    verdicts = ["differs", "reproduced", "differs", "by construction", "reproduced"]
    return [
        Verdict(
            id=f"c{i}",
            item=f"paper Table {i}, thing",
            where="section 4",
            published="1.0",
            ours="1.1",
            verdict=v,
            reason=f"reason {i}",
            chapter="tsmodel",
            cell=f"cell-{i}",
        )
        for i, v in enumerate(verdicts)
    ]


def test_the_columns_are_item_verdict_published_ours_reason():
    html = scorecard_html(_rows())
    head = re.search(r"<thead>(.*?)</thead>", html).group(1)
    assert re.findall(r"<th>(.*?)</th>", head) == [h for h, _ in COLUMNS]
    assert [h for h, _ in COLUMNS] == ["item", "verdict", "published", "ours", "reason"]


def test_the_rows_are_grouped_by_verdict_in_the_order_of_the_verdicts():
    html = scorecard_html(_rows())
    groups = re.findall(r'<tbody class="sc-group-([a-z-]+)">', html)
    assert groups == [
        v.replace(" ", "-") for v in VERDICTS if v in {r.verdict for r in _rows()}
    ]
    order = re.findall(r'<tr id="sc-(c\d)">', html)
    assert order == ["c1", "c4", "c0", "c2", "c3"]


def test_the_reason_is_visible_outside_the_toggle():
    html = scorecard_html(_rows())
    cell = re.search(r'<td class="sc-reason"[^>]*>(.*?)<details>', html).group(1)
    assert cell == "reason 1"  # the first row shown: the first reproduced one


def test_every_cell_is_labelled_for_the_stacked_phone_layout():
    html = scorecard_html(_rows())
    cells = re.findall(r"<td ([^>]*)>", html)
    assert cells and all("data-label=" in c for c in cells)
