"""The chapters' display helpers (tspaper.book)."""

import re

import pytest
import sympy as sp

from tspaper.arm import symbolic
from tspaper.book import broken_latex

x, y = sp.symbols("x y")


def _lines(latex: str) -> list[str]:
    body = re.sub(r"\\(begin|end)\{aligned\}", "", latex)
    return [line.strip() for line in body.split(r"\\")]


def test_a_short_expression_stays_on_one_line():
    assert broken_latex("y", x + 1) == "y = x + 1"


def test_a_long_sum_is_broken_between_its_terms_and_keeps_each_term():
    expr = sum(sp.Symbol(f"a_{k}") * x**k for k in range(30))
    latex = broken_latex("p", expr, width=40)
    lines = _lines(latex)
    assert len(lines) > 1 and latex.startswith(r"\begin{aligned}")
    # Each line holds at most the width, plus its "&\quad + " prefix.
    assert all(len(line) <= 40 + len(r"&\quad + ") for line in lines)
    for term in expr.as_ordered_terms():
        assert sp.latex(term) in latex


def test_a_long_fraction_is_written_as_numerator_over_denominator():
    expr = sum(x**k for k in range(20)) / sum(y**k for k in range(20))
    lines = _lines(broken_latex("r", expr, width=40))
    assert lines[0] == r"r &= \frac{N}{D}"
    assert any(line.startswith("N &=") for line in lines)
    assert any(line.startswith("D &=") for line in lines)


@pytest.mark.symbolic
def test_the_arm_premises_fit_the_column():
    # 110 characters of LaTeX, aligned markup included, render narrower
    # than the book's column (tests/test_browser.py measures the pages).
    for k, z in enumerate(symbolic.premise_expressions(), start=1):
        latex = broken_latex(f"z_{{{k}}}", sp.simplify(z))
        assert max(len(line) for line in _lines(latex)) <= 110, k
