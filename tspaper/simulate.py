"""Closed-loop simulation of the arm.

:func:`regulate` integrates a continuous state feedback u(x) with an
adaptive integrator, for the regulation checks of the LMI chapter. Models
and controllers are in :mod:`tspaper.dynamics` and :mod:`tspaper.lmi`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from . import dynamics

__all__ = ["Response", "regulate"]


@dataclass(frozen=True)
class Response:
    """A simulated closed-loop response: times (N,), states (N, 4), inputs (N, 2)."""

    t: NDArray
    x: NDArray
    u: NDArray


def regulate(control: Callable[[NDArray], NDArray], x0: ArrayLike, t_final: float,
             params, n: int = 401, rtol: float = 1e-9) -> Response:
    """Integrate x' = f(x, control(x)) from ``x0`` (continuous feedback).

    LSODA switches to a stiff method when needed: high-gain LMI designs put a
    closed-loop mode thousands of rad/s deep.

    Raises
    ------
    RuntimeError
        If the integrator fails, or the state becomes non-finite.
    """
    t = np.linspace(0.0, t_final, n)
    sol = solve_ivp(lambda _, x: dynamics.forward_dynamics(x, control(x), params),
                    (0.0, t_final), np.asarray(x0, float), method="LSODA",
                    rtol=rtol, atol=rtol, t_eval=t)
    if not sol.success or not np.all(np.isfinite(sol.y)):
        raise RuntimeError(f"closed-loop integration failed: {sol.message}")
    x = sol.y.T
    return Response(sol.t, x, np.array([control(xi) for xi in x]))
