import math

import pytest

from tspaper.arm import PAPER_PARAMS, RobotParams


def test_paper_values_are_the_printed_ones():
    p = PAPER_PARAMS
    assert (p.m1, p.m2, p.L1, p.L2, p.r1, p.r2) == (15.0, 9.0, 0.5, 0.5, 0.25, 0.25)
    assert (p.I1, p.I2, p.g) == (0.3130, 0.1878, 9.81)


def test_lumped_coefficients_match_their_definitions():
    p = PAPER_PARAMS
    assert math.isclose(p.a1, 15 * 0.25**2 + 0.313 + 9 * 0.25 + 9 * 0.25**2 + 0.1878)
    assert math.isclose(p.a2, 9 * 0.5 * 0.25)
    assert math.isclose(p.a3, 9 * 0.25**2 + 0.1878)
    assert math.isclose(p.a4, (15 * 0.25 + 9 * 0.5) * 9.81)
    assert math.isclose(p.a5, 9 * 0.25 * 9.81)


@pytest.mark.parametrize(
    "name, value",
    [
        ("m1", 0.0),
        ("m2", -1.0),
        ("L1", 0.0),
        ("L2", -0.5),
        ("r1", 0.0),
        ("r1", 0.6),
        ("r2", -0.1),
        ("I1", -0.01),
        ("k2", -1.0),
        ("g", float("nan")),
        ("m1", float("inf")),
        ("I2", "heavy"),
    ],
)
def test_invalid_parameter_raises_value_error_naming_it(name, value):
    with pytest.raises(ValueError, match=name):
        PAPER_PARAMS.replace(**{name: value})


def test_r_equal_to_link_length_is_allowed():
    assert PAPER_PARAMS.replace(r2=0.5).r2 == 0.5


def test_params_are_frozen():
    with pytest.raises(AttributeError):
        PAPER_PARAMS.m1 = 3.0  # type: ignore[misc]


def test_mass_matrix_determinant_bound_is_positive_without_inertia():
    p = RobotParams(m1=1, m2=1, L1=1, L2=1, r1=0.5, r2=0.5, I1=0, I2=0)
    assert p.min_det_mass_matrix > 0
