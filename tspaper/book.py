"""Glue helpers for the book's chapters (needs myst-nb, imported lazily).

Numbers in the prose are glued from the computation, never typed by hand.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["glue"]


def glue(name: str, value: Any) -> None:
    """Glue ``value`` under ``name`` without displaying it.

    NumPy scalars become Python numbers, so that ``{glue:text}`name:.3f```
    formats them.
    """
    from myst_nb import glue as _glue

    if isinstance(value, np.generic):
        value = value.item()
    _glue(name, value, display=False)
