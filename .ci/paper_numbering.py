#!/usr/bin/env python
"""Name the article's items "paper Table 1", "paper Fig. 2", "paper eq. (21)".

The book numbers its own tables, figures and equations (Sphinx's numfig);
the article's items must never be confused with them. This pass rewrites,
in the prose of the chapters (``book/*.md``) and in the scorecard's
``item`` fields (``tspaper/paper/claims.yaml``), every bare "Table N",
"Fig. N", "Figure N", "eq. N", "Eq. (N)", "Theorem N" (and plurals) into
"paper Table N" and so on, "eq. N" into "eq. (N)", "the article's Table N"
and "the paper's Table N" into "paper Table N". Code cells, inline code,
math, roles ({numref} and the like), labels and directive options are left
alone; so are the lines of ``KEEP`` (items of other articles).

    python .ci/paper_numbering.py          # rewrite in place, list the changes
    python .ci/paper_numbering.py --check  # exit 1 if anything would change

Idempotent: a second run changes nothing. Run it again after merging
chapter edits.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

ITEM = r"(?:Tables?|Figs?\.|Figures?|[Ee]qs?\.|Theorem)"
#: A bare item: not already "paper", with what may stand before it.
BARE = re.compile(
    r"(?P<pre>\b(?:[Tt]he (?:article|paper)'s|(?:article|paper)'s|[Ii]ts own|[Ii]ts"
    r"|[Tt]he paper|[Pp]aper)\s+)?"
    r"(?P<item>" + ITEM + r")\s*(?P<num>\(\d+\)|\d+(?:[–-]\d+)?)"
)
#: Spans left untouched: inline code, roles with their argument, math.
PROTECTED = re.compile(r"\{[\w:-]+\}`[^`]*`|``[^`]*``|`[^`]*`|\$\$.*?\$\$|\$[^$]*\$")
#: Lines (substrings) that name other articles' items and stay as they are.
KEEP = (
    "Theorem 5",  # Fang et al.'s theorem (other_systems)
)
#: Fences whose body is code, not prose.
CODE_FENCE = re.compile(
    r"^(`{3,}|~{3,})\s*(\{code-cell\}|\{eval-rst\}|[a-z]+\s*$|\{math\})"
)


#: What ends a sentence (or opens a heading, a list item, bold) before an item.
_SENTENCE_START = re.compile(r"([.!?]\s+|^#+\s+|^\s*[-*]\s+|^\*\*|^\s*\d+\.\s+)$")


def _fix(match: re.Match, before: str, starts: bool) -> str:
    pre, item, num = match.group("pre") or "", match.group("item"), match.group("num")
    if item.lower().startswith("eq") and num.isdigit():
        num = f"({num})"
    words = pre.split()
    if words and words[-1].lower() == "paper":
        return f"{pre}{item} {num}"  # already "paper Table 1" / "the paper Table 1"
    item = item[0].lower() + item[1:] if item.startswith("Eq") else item
    if pre:
        capital = pre[:1].isupper()
    else:
        head = before + match.string[: match.start()]
        capital = bool(_SENTENCE_START.search(head)) or (starts and not head.strip())
    return f"{'Paper' if capital else 'paper'} {item} {num}"


def fix_text(text: str, starts: bool = True) -> str:
    """Return one line of prose with the article's items named "paper …".

    ``starts``: whether the line begins a sentence (a wrapped line does not).
    """
    if any(k in text for k in KEEP):
        return text
    out, pos = [], 0
    for m in PROTECTED.finditer(text):
        out.append(_fix_plain(text[pos : m.start()], "".join(out), starts))
        out.append(m.group(0))
        pos = m.end()
    out.append(_fix_plain(text[pos:], "".join(out), starts))
    return "".join(out)


def _fix_plain(piece: str, before: str, starts: bool) -> str:
    return BARE.sub(lambda m: _fix(m, before, starts), piece)


def fix_markdown(source: str) -> str:
    """Return a MyST chapter with its prose fixed; code, labels and options untouched."""
    lines = source.split("\n")
    out, fence, code, front = [], None, False, False
    previous = ""
    for i, line in enumerate(lines):
        if i == 0 and line == "---":
            front = True
            out.append(line)
            continue
        if front:
            front = line != "---"
            out.append(line)
            continue
        stripped = line.strip()
        m = re.match(r"^(`{3,}|~{3,}|:{3,})", stripped)
        if fence is None and m:
            fence = m.group(1)
            code = bool(CODE_FENCE.match(stripped))
            # A directive's title ({admonition} Departures from Theorem 1) is prose.
            title = re.match(r"^(\s*[`~:]{3,}\s*\{[\w:-]+\}\s+)(.+)$", line)
            out.append(title.group(1) + fix_text(title.group(2)) if title else line)
            continue
        if fence is not None and stripped == fence:
            fence, code = None, False
            out.append(line)
            continue
        if code or re.match(r"^:[\w-]+:", stripped) or re.match(r"^\(.*\)=$", stripped):
            out.append(line)
            continue
        starts = not previous.strip() or bool(
            re.search(r"[.!?:]\**\s*$|^#+ ", previous.strip())
        )
        out.append(fix_text(line, starts))
        previous = line
    return "\n".join(out)


def fix_claims(source: str) -> str:
    """Return claims.yaml with its ``item:`` fields fixed."""
    return "\n".join(
        re.sub(
            r"^(\s*-?\s*item:\s*)(.*)$",
            lambda m: m.group(1) + fix_text(m.group(2), starts=False),
            line,
        )
        for line in source.split("\n")
    )


def main(argv: list[str]) -> int:
    """Rewrite (or with --check, only list) the lines that name bare items."""
    check = "--check" in argv
    changed = []
    targets = [(p, fix_markdown) for p in sorted((ROOT / "book").glob("*.md"))]
    targets.append((ROOT / "tspaper" / "paper" / "claims.yaml", fix_claims))
    for path, fix in targets:
        old = path.read_text()
        new = fix(old)
        if new == old:
            continue
        for a, b in zip(old.split("\n"), new.split("\n")):
            if a != b:
                changed.append(f"{path.relative_to(ROOT)}: {b.strip()}")
        if not check:
            path.write_text(new)
    print("\n".join(changed))
    return 1 if check and changed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
