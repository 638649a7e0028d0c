"""Glue helpers for the book's chapters (needs myst-nb, imported lazily).

Numbers in the prose are glued from the computation, never typed by hand.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["glue", "broken_latex"]


def glue(name: str, value: Any) -> None:
    """Glue ``value`` under ``name`` without displaying it.

    NumPy scalars become Python numbers, so that ``{glue:text}`name:.3f```
    formats them.
    """
    from myst_nb import glue as _glue

    if isinstance(value, np.generic):
        value = value.item()
    _glue(name, value, display=False)


def broken_latex(lhs: str, expr, width: int = 90) -> str:
    r"""Return ``lhs = expr`` as LaTeX, broken into lines that fit a column.

    A sum is broken between its terms, so that no line holds more than
    about ``width`` characters of LaTeX; a fraction whose numerator and
    denominator are too long is written as N/D with N and D broken the same
    way, and a product too long for a line is expanded into a sum first.
    Shorter expressions stay on one line. The display is equal to ``expr``
    term for term; only its layout changes.

    Parameters
    ----------
    lhs : str
        The left-hand side, in LaTeX.
    expr : sympy.Expr
        The right-hand side.
    width : int
        The longest line, in characters of LaTeX.

    Returns
    -------
    str
        LaTeX for a display equation (an ``aligned`` block when broken).

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.symbols("x")
    >>> broken_latex("y", x + 1)
    'y = x + 1'
    >>> print(broken_latex("y", sum(x**k for k in range(8)), width=20))
    \begin{aligned} y &= x^{7} + x^{6}\\ &\quad + x^{5} + x^{4}\\ &\quad + x^{3} + x^{2} + x\\ &\quad + 1 \end{aligned}
    """
    import sympy as sp

    whole = sp.latex(expr)
    if len(whole) <= width:
        return f"{lhs} = {whole}"
    numer, denom = sp.fraction(expr)
    if denom != 1 and len(sp.latex(numer)) + len(sp.latex(denom)) > width:
        rows = [rf"{lhs} &= \frac{{N}}{{D}}"]
        rows += _term_rows("N", numer, width) + _term_rows("D", denom, width)
    else:
        rows = _term_rows(lhs, expr, width)
    return r"\begin{aligned} " + r"\\ ".join(rows) + r" \end{aligned}"


def _term_rows(lhs: str, expr, width: int) -> list[str]:
    r"""Return aligned rows ``lhs &= t1 + t2 \\ &\quad + t3 …`` of a sum."""
    import sympy as sp

    terms = []
    for term in expr.as_ordered_terms() if isinstance(expr, sp.Add) else (expr,):
        if len(sp.latex(term)) > width:
            term = sp.expand(term)  # a long product: break its expanded sum
        terms += term.as_ordered_terms() if isinstance(term, sp.Add) else [term]
    rows, line = [], ""
    for term in terms:
        text = sp.latex(term)
        if not line:
            piece = text
        elif text.startswith("-"):
            piece = " - " + text[1:].lstrip()
        else:
            piece = " + " + text
        if line and len(line) + len(piece) > width:
            rows.append(line)
            line = piece.lstrip()
            if not line.startswith("-"):
                line = "+ " + line.lstrip("+ ")
        else:
            line += piece
    rows.append(line)
    return [rf"{lhs} &= {rows[0]}"] + [rf"&\quad {r}" for r in rows[1:]]
