"""Tests of the proven sampled-data certificate (tspaper.ts.lmi.sampled)."""

import numpy as np

from tspaper.ts.lmi import zoh_vertices
from tspaper.ts.lmi.sampled import (
    PlantLipschitz,
    discrete_lyapunov_search,
    maximal_period,
    one_step_residual,
    remainder_bound,
)

# Fridman (2010), Seuret (2012): x' = [[0, 1], [0, -0.1]] x + [0; 0.1] u,
# u = -[3.75, 11.5] x; the loop sampled with a constant period is stable up to
# h = 1.729 (input-delay bounds: 0.869, Fridman 2004; 1.72, Seuret 2012).
A = np.array([[[0.0, 1.0], [0.0, -0.1]]])
B = np.array([[[0.0], [0.1]]])
F = np.array([[[3.75, 11.5]]])
PUBLISHED_MAXIMAL_PERIOD = 1.729


def _spectral_radius(T):
    Phi, Gam = zoh_vertices(A, B, T)
    return np.abs(np.linalg.eigvals(Phi[0] - Gam[0] @ F[0])).max()


def test_literature_maximal_period_is_reproduced():
    """The largest period with a discrete Lyapunov matrix is 1.729 (to 1e-3)."""
    h = maximal_period(
        lambda T: discrete_lyapunov_search(A, B, F, T).feasible, 0.5, 3.0, 1e-4
    )
    assert abs(h - PUBLISHED_MAXIMAL_PERIOD) < 1e-3


def test_period_known_to_fail_is_refused():
    """At h = 1.8 (spectral radius above one) no Lyapunov matrix is found."""
    assert _spectral_radius(1.8) > 1
    assert not discrete_lyapunov_search(A, B, F, 1.8).feasible


def test_delay_of_one_sample_matches_the_spectral_radius():
    """With one sample of delay the bound is where the augmented loop's radius is one."""
    h = maximal_period(
        lambda T: discrete_lyapunov_search(A, B, F, T, delay=True).feasible,
        0.1,
        3.0,
        1e-4,
    )

    def radius(T):
        Phi, Gam = zoh_vertices(A, B, T)
        M = np.block([[Phi[0], Gam[0]], [-F[0], np.zeros((1, 1))]])
        return np.abs(np.linalg.eigvals(M)).max()

    assert radius(h - 2e-3) < 1 < radius(h + 2e-3)


def test_remainder_vanishes_for_a_linear_plant():
    """One vertex, no uncertainty, zero Lipschitz constants: the ZOH model is exact."""
    rem = remainder_bound(
        A,
        B,
        F,
        0.5,
        lyapunov=np.eye(2),
        level=1.0,
        box=[10.0, 10.0],
        lipschitz=PlantLipschitz(0.0, 0.0),
    )
    assert rem.rho == 0.0


def test_remainder_bound_holds_on_a_pendulum():
    """X' = [q̇, −sin q − 0.1 q̇ + u]: ‖x(T) − model‖ <= ρ‖x0‖ at 300 sampled states.

    Two-vertex sector model of sin q / q on |q| <= 1; ‖A(x) − A(x')‖ <=
    max |d(sin q / q)/dq| |q − q'| <= 0.44 |q − q'| there (|d sinc| < 0.44).
    """
    lo = np.sin(1.0)
    Av = np.array([[[0.0, 1.0], [-lo, -0.1]], [[0.0, 1.0], [-1.0, -0.1]]])
    Bv = np.array([[[0.0], [1.0]]] * 2)
    Fv = np.array([[[2.0, 1.5]], [[2.5, 1.5]]])
    T = 0.05
    rem = remainder_bound(
        Av,
        Bv,
        Fv,
        T,
        lyapunov=np.eye(2),
        level=0.64,
        box=[1.0, 2.0],
        lipschitz=PlantLipschitz(0.44, 0.0),
    )
    Phi, Gam = zoh_vertices(Av, Bv, T)
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(300):
        x0 = rng.uniform(-1, 1, 2)
        x0 *= 0.8 * rng.uniform() / np.linalg.norm(x0)
        s = np.sinc(x0[0] / np.pi)
        h = np.array([(1 - s) / (1 - lo), (s - lo) / (1 - lo)])
        u = -np.einsum("i,imn,n->m", h, Fv, x0)
        nominal = np.einsum("i,imn,n->m", h, Phi, x0) + np.einsum(
            "i,imn,n->m", h, Gam, u
        )

        def f(x, v):
            return np.array([x[1], -np.sin(x[0]) - 0.1 * x[1] + v[0]])

        res = one_step_residual(f, x0, u, T, nominal)
        worst = max(worst, res / np.linalg.norm(x0) / rem.rho)
    assert worst <= 1.0
