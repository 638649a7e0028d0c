import numpy as np
import pytest

from tspaper.ts import OutsideRegionError, Region, vertex_bits


def test_vertex_bits_put_the_first_premise_in_the_most_significant_bit():
    bits = vertex_bits(3)
    assert bits.shape == (8, 3)
    assert np.array_equal(bits @ [4, 2, 1], np.arange(8))


def test_corners_follow_the_vertex_order():
    r = Region(np.array([[0.0, 1.0], [-2.0, 3.0]]))
    assert r.corners().tolist() == [[0, -2], [0, 3], [1, -2], [1, 3]]


def test_samples_are_inside_and_deterministic():
    r = Region.symmetric([1.0, 2.0, 0.5])
    x = r.sample(1000, seed=4)
    assert np.all(r.contains(x)) and np.array_equal(x, r.sample(1000, seed=4))
    assert not r.contains([0.0, 0.0, 0.6])


@pytest.mark.parametrize(
    "box", [[[1.0, 0.0]], [[0.0, np.nan]], [[np.inf, np.inf]], [0.0, 1.0]]
)
def test_invalid_boxes_are_rejected(box):
    with pytest.raises(ValueError):
        Region(np.array(box))


def test_outside_region_error_is_a_value_error():
    assert issubclass(OutsideRegionError, ValueError)
