"""Integral augmentation of T-S models (tspaper.ts.augment)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tspaper.ts import (
    OutsideRegionError,
    augment_integral,
    augment_matrices,
    reduce_premises,
)
from tspaper.ts.examples import CartPendulum, simple_pendulum
from tspaper.ts.lmi import GainBound, design_pdc, simplex_check

pytestmark = pytest.mark.filterwarnings("ignore:Solution may be inaccurate:UserWarning")


def _reduced():
    """Build the reduce_premises docstring's model: z1 kept, z2 frozen, |x| <= 1."""
    from tspaper.ts import Region

    def prem(x):
        return np.stack([np.sin(x[..., 0]) ** 2, np.cos(x[..., 0]) / 10], -1)

    def mats(z):
        return (
            (-1 - z[..., :1] + z[..., 1:])[..., None],
            np.ones(z.shape[:-1] + (1, 1)),
        )

    return reduce_premises(
        prem,
        [[0, np.sin(1) ** 2], [np.cos(1) / 10, 0.1]],
        mats,
        ("z1", "z2"),
        kept=("z1",),
        region=Region.symmetric([1.0]),
    )


def test_augmented_vertices_have_the_integral_block_structure():
    pend = simple_pendulum()
    aug = augment_integral(pend, [0])
    C = np.array([[1.0, 0.0]])
    for Ai, Bi, Aa, Ba in zip(pend.A, pend.B, aug.A, aug.B):
        assert np.array_equal(Aa[:1, :1], np.zeros((1, 1)))
        assert np.array_equal(Aa[:1, 1:], C)
        assert np.array_equal(Aa[1:, :1], np.zeros((2, 1)))
        assert np.array_equal(Aa[1:, 1:], Ai)
        assert np.array_equal(Ba, np.r_[np.zeros((1, 1)), Bi])


def test_augmented_memberships_read_the_premises_from_the_x_part():
    pend = simple_pendulum()
    aug = augment_integral(pend, np.array([[1.0, 0.0]]))
    x = pend.region.sample(50, seed=1)
    xi = np.c_[np.random.default_rng(2).normal(size=(50, 1)) * 100, x]
    assert np.array_equal(aug.memberships(xi), pend.memberships(x))


def test_augmented_model_refuses_states_outside_the_original_region():
    aug = augment_integral(simple_pendulum(angle=1.0), [0])
    with pytest.raises(OutsideRegionError):
        aug.memberships([0.0, 1.5, 0.0])


def test_integral_limits_give_a_finite_augmented_region():
    aug = augment_integral(simple_pendulum(angle=1.0), [0], integral_limits=[2.0])
    assert aug.region.box.tolist() == [[-2.0, 2.0], [-1.0, 1.0], [-5.0, 5.0]]


def test_uncertainty_and_exact_map_are_padded_with_zeros():
    red = _reduced()
    aug = augment_integral(red, [0])
    assert np.array_equal(aug.uncertainty.H, np.r_[np.zeros((1, 1)), red.uncertainty.H])
    assert np.array_equal(aug.uncertainty.W, np.c_[np.zeros((1, 1)), red.uncertainty.W])
    x = np.array([[0.4], [-0.9]])
    Ax, Bx = red.exact(x)
    Aa, Ba = aug.exact(np.c_[[3.0, -1.0], x])
    assert np.array_equal(Aa, augment_matrices(Ax, Bx, [[1.0]])[0])
    assert np.array_equal(Ba, augment_matrices(Ax, Bx, [[1.0]])[1])


@pytest.mark.parametrize("outputs", [[], [2], [[1.0, 0.0, 0.0]], [0.5]])
def test_bad_outputs_are_refused(outputs):
    with pytest.raises(ValueError):
        augment_integral(simple_pendulum(), outputs)


def test_one_rule_augmentation_reproduces_python_control_lqi():
    # A 1-rule system: python-control's lqr(..., integral_action=C) augments
    # the state as (x, ∫Cx); ours is (∫Cx, x). The Riccati gains must agree
    # up to that permutation (to solver precision, 1e-8 relative).
    import control

    A = np.array([[0.0, 1.0], [-2.0, -0.5]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[1.0, 0.0]])
    Q = np.diag([5.0, 2.0, 3.0])  # on (∫y, x1, x2)
    R = np.eye(1)
    Aa, Ba = augment_matrices(A, B, C)
    ours = control.lqr(Aa, Ba, Q, R)[0]
    perm = [1, 2, 0]
    theirs = control.lqr(A, B, Q[np.ix_(perm, perm)], R, integral_action=C)[0]
    np.testing.assert_allclose(ours[:, perm], theirs, rtol=1e-8)


def _cart_pendulum_run(integral: bool, disturbance: float = 20.0):
    """Nonlinear WTG cart pendulum under PDC, with a constant force added to u."""
    cart = CartPendulum()
    C = np.array([[1.0, 0.0]])
    verts = cart.vertices()
    if integral:
        verts = [augment_matrices(A, B, C) for A, B in verts]
    # The gain bound keeps the loop away from the huge gains of the plain
    # trace objective (B2 is tiny at 88°), so that the integration is cheap.
    design = design_pdc(verts, alpha=0.5, constraints=(GainBound(5000.0),))
    assert simplex_check(design).passed

    def rhs(_, s):
        x = s[1:] if integral else s
        xi = s if integral else x
        h = cart.memberships(x)
        u = -float(np.tensordot(h, design.F, axes=(0, 0))[0] @ xi)
        dx = cart.dynamics(x, u + disturbance)
        return np.r_[x[0], dx] if integral else dx

    s0 = np.r_[0.0, 0.2, 0.0] if integral else np.r_[0.2, 0.0]
    sol = solve_ivp(rhs, (0, 30), s0, method="LSODA", rtol=1e-10, atol=1e-12)
    assert sol.success
    return sol.y[-2, -1]  # θ at the end


def test_pdc_with_integral_rejects_a_constant_disturbance_on_the_cart_pendulum():
    # Wang, Tanaka & Griffin (1996): two rules; a constant 20 N force on the
    # cart. With the integral of θ, θ returns to 0 (1e-6 rad: after 30 s the
    # decay rate 0.5 1/s leaves e^{-15} of the initial offset); without it, a
    # steady offset a d/(g + a F) of several mrad remains (checked, so that
    # the test can fail).
    assert abs(_cart_pendulum_run(integral=True)) < 1e-6
    assert abs(_cart_pendulum_run(integral=False)) > 1e-3
