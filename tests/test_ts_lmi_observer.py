"""T-S observer and observer-based PDC, checked by simulating the exact pendulum."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tspaper.ts import lmi
from tspaper.ts.examples import simple_pendulum
from tspaper.ts.lmi.observer import design_observer, observer_based_pdc

pytestmark = pytest.mark.filterwarnings("ignore:Solution may be inaccurate")


@pytest.fixture(scope="module")
def loop():
    # θ'' = −9.81 sin θ + u is exactly its two-rule sector model; only θ is
    # measured, and the premise sin θ / θ depends on θ alone.
    pend = simple_pendulum(rate=8.0)
    ctrl = lmi.design_pdc(pend, 0.5, gain_bound=30.0)
    return pend, observer_based_pdc(ctrl, [[1.0, 0.0]], alpha=1.0)


def simulate(pend, obp, x0, t_end=8.0):
    def f(t, s):
        x, xh = s[:2], s[2:]
        h = pend.memberships(x)
        u = obp.control(xh, h)
        dx = np.array([x[1], -9.81 * np.sin(x[0]) + u[0]])
        return np.r_[dx, obp.observer_rate(xh, u, x[:1], h)]

    return solve_ivp(
        f, (0, t_end), np.r_[x0, 0, 0], max_step=0.005, rtol=1e-9, atol=1e-12
    )


def test_estimation_error_decays_at_the_certified_rate(loop):
    # V(e(t)) <= e^{−2αt} V(e(0)) with α = 1, along the nonlinear loop (the
    # simulation shares no code with the LMIs); tolerance 1e-6 relative.
    pend, obp = loop
    sol = simulate(pend, obp, [1.0, 0.5])
    e = sol.y[:2] - sol.y[2:]
    V = np.einsum("it,ij,jt->t", e, obp.observer.P, e)
    assert np.all(V <= V[0] * np.exp(-2.0 * sol.t) * (1 + 1e-6) + 1e-12)


def test_output_feedback_loop_regulates_the_pendulum(loop):
    pend, obp = loop
    sol = simulate(pend, obp, [1.0, 0.5])
    assert np.abs(sol.y[:2, -1]).max() < 1e-2 and np.abs(sol.y[:2]).max() < 2.5


def test_observer_is_infeasible_without_a_measurement():
    # C = 0: the error follows the open-loop pendulum, whose vertices have
    # eigenvalues on the imaginary axis: no decay rate 0.5 is possible.
    pend = simple_pendulum()
    with pytest.raises(lmi.InfeasibleLMI):
        design_observer([(A, np.zeros((1, 2))) for A, _ in pend.vertices()], 0.5)


def test_observer_rejects_bad_vertices():
    with pytest.raises(ValueError, match="pair"):
        design_observer([np.eye(2)])
