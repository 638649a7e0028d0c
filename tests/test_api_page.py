"""The API reference page (book/api.md) covers the whole package."""

from __future__ import annotations

import importlib
import pkgutil
import re
import sys
from pathlib import Path

import tspaper

ROOT = Path(__file__).resolve().parents[1]
API = ROOT / "book" / "api.md"


def documented_names() -> set[str]:
    """Return the full names of the entries of the page's autosummary tables."""
    names, current, in_table = set(), "", False
    for line in API.read_text().splitlines():
        if m := re.match(r"\.\. (?:current)?module:: (\S+)", line):
            current, in_table = m.group(1), False
        elif line.startswith(".. autosummary::"):
            in_table = True
        elif in_table and (m := re.match(r"   ([A-Za-z_][\w.]*)$", line)):
            names.add(f"{current}.{m.group(1)}" if current else m.group(1))
        elif line.startswith("```"):
            in_table = False
    return names


def leaf_modules() -> list[str]:
    return [
        info.name
        for info in pkgutil.walk_packages(tspaper.__path__, "tspaper.")
        if not info.ispkg and info.name != "tspaper.__main__"
    ]


def test_every_module_is_on_the_api_page():
    names = documented_names()
    missing = []
    for module in leaf_modules():
        if module in names:
            continue
        # A module hidden by a package attribute of the same name
        # (tspaper.ts.lmi.verify) is documented name by name.
        public = importlib.import_module(module).__all__
        if not all(f"{module}.{n}" in names for n in public):
            missing.append(module)
    assert missing == []


def test_the_page_lists_nothing_that_does_not_exist():
    for name in documented_names():
        module, _, attr = name.rpartition(".")
        try:
            importlib.import_module(name)
        except ModuleNotFoundError:
            assert attr in importlib.import_module(module).__all__, name


def test_docstring_pipes_are_escaped_outside_literals():
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        from api_reference import escape_pipes
    finally:
        sys.path.pop(0)
    assert escape_pipes("|λ| <= r") == r"\|λ\| <= r"
    assert escape_pipes("``|x|`` and :math:`|x|`") == "``|x|`` and :math:`|x|`"
    assert escape_pipes("a `link <u>`_ |b|") == r"a `link <u>`_ \|b\|"
