"""A new user's first calls: clear errors, unbounded regions, unbatched callables."""

import numpy as np
import pytest

from tspaper.ts import Region, lmi, sector_model

from .systems import TWO, UNSTABLE

A2 = np.array([[0.0, 1.0], [2.0, 0.0]])


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: lmi.GainBound(-1.0), "positive"),
        (lambda: lmi.GainBound(np.nan), "positive"),
        (lambda: lmi.InputBound(0.0), "positive"),
        (lambda: lmi.OutputBound(np.eye(2), -2.0), "positive"),
        (lambda: lmi.design_pdc([A2, A2]), "expected a pair"),
        (lambda: lmi.design_pdc([(A2 * 1j, np.ones((2, 1)))]), "complex"),
        (
            lambda: lmi.design_pdc(TWO, gains=np.zeros((2, 1, 3))),
            "gains must have shape",
        ),
        (lambda: Region([[0.0, np.nan]]), "NaN"),
        (lambda: Region([[-1.0, 1.0], [0.0, np.inf]]).corners(), "finite box"),
    ],
    ids=[
        "negative gain bound",
        "NaN gain bound",
        "zero input bound",
        "negative output bound",
        "A without B",
        "complex A",
        "gains of the wrong shape",
        "NaN bound",
        "corners of an unbounded box",
    ],
)
def test_bad_input_raises_value_error_before_any_solve(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_a_solver_option_outside_solver_options_is_a_type_error():
    with pytest.raises(TypeError):
        lmi.design_pdc([UNSTABLE], 0.1, max_iter=5)
    d = lmi.design_pdc([UNSTABLE], 0.1, solver_options={"max_iter": 200})
    assert d.report.certified


def test_region_with_an_infinite_bound_contains_every_value_there():
    r = Region([[-1.0, 1.0], [-np.inf, np.inf]])
    assert r.contains([[0.5, 1e12], [0.5, -1e12]]).all()
    assert not r.contains([1.5, 0.0]) and not r.is_finite


def pendulum_one_state():
    """θ'' = −9.81 sin θ + u with callables written for one state only."""
    return sector_model(
        premises=lambda x: np.sinc(x[0] / np.pi),
        bounds=[[np.sin(2.5) / 2.5, 1.0]],
        matrices=lambda z: (
            np.array([[0.0, 1.0], [-9.81 * z[0], 0.0]]),
            np.array([[0.0], [1.0]]),
        ),
        region=Region([[-2.5, 2.5], [-np.inf, np.inf]]),
    )


def test_sector_model_accepts_callables_of_one_state():
    # The lifted model evaluates batches and reproduces the dynamics exactly:
    # A(z) x = (θ', −9.81 sin θ) at every state of the batch.
    m = pendulum_one_state()
    x = np.array([[1.0, 3.0], [-2.0, 0.5], [0.1, -7.0]])
    A, _ = m.blend(x)
    f = np.einsum("kij,kj->ki", A, x)
    np.testing.assert_allclose(f, np.c_[x[:, 1], -9.81 * np.sin(x[:, 0])], atol=1e-12)


def test_design_from_a_vertex_list_controls_with_given_memberships():
    d = lmi.design_pdc(TWO, 0.3)
    x, h = np.array([0.2, -0.1]), np.array([0.25, 0.75])
    expected = -(h[0] * d.F[0] + h[1] * d.F[1]) @ x
    np.testing.assert_allclose(d.control(x, memberships=h), expected, atol=1e-12)
    with pytest.raises(ValueError, match="memberships"):
        d.control(x)
    with pytest.raises(ValueError, match="sum to 1"):
        d.control(x, memberships=[0.5, 0.6])
