"""Small benchmark systems from the T-S literature, shared by the LMI tests."""

import numpy as np

from tspaper.ts.examples import (
    FANG2006_A_GRID,
    FANG2006_B_GRID,
    CartPendulum,
    fang2006_vertices,
)

#: x'' = 2x + u: one unstable vertex.
UNSTABLE = (np.array([[0.0, 1.0], [2.0, 0.0]]), np.array([[0.0], [1.0]]))

#: Two vertices with different input gains (one stable open loop).
TWO = [UNSTABLE, (np.array([[0.0, 1.0], [-1.0, 0.5]]), np.array([[0.0], [3.0]]))]


def pendulum():
    """Wang, Tanaka & Griffin (1996): the two-rule inverted pendulum on a cart."""
    return CartPendulum().vertices()


#: Fang, Liu, Kau, Hong & Lee (2006), Example 1: its grid and its vertices.
FANG_A, FANG_B = FANG2006_A_GRID, FANG2006_B_GRID
fang_system = fang2006_vertices


def blended_loops(design, samples=500, seed=0, vertices=None):
    """Return the blended closed loops Σ h_i A_i − (Σ h_i B_i)(Σ h_j F_j).

    The memberships h are the vertices, the edge midpoints and ``samples``
    Dirichlet samples of the simplex.
    """
    A, B = (design.A, design.B) if vertices is None else vertices
    r = len(A)
    rng = np.random.default_rng(seed)
    mids = [
        (np.eye(r)[i] + np.eye(r)[j]) / 2 for i in range(r) for j in range(i + 1, r)
    ]
    h = np.concatenate(
        [np.eye(r), np.reshape(mids, (-1, r)), rng.dirichlet(np.ones(r), samples)]
    )
    return np.tensordot(h, A, axes=(1, 0)) - np.tensordot(
        h, B, axes=(1, 0)
    ) @ np.tensordot(h, design.F, axes=(1, 0))
