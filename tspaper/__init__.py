"""Reproduction of a Takagi–Sugeno fuzzy PDC design for a two-link arm.

Importing the package is cheap: it exposes the parameters only. Submodules
(:mod:`tspaper.dynamics`, :mod:`tspaper.tsmodel`, :mod:`tspaper.lmi`, …)
are imported on demand; :mod:`tspaper.symbolic` needs sympy and is never
imported by the others.
"""

from .params import K_DEFAULT, PAPER_PARAMS, RobotParams

__all__ = ["RobotParams", "PAPER_PARAMS", "K_DEFAULT"]
__version__ = "0.1.0"
