"""Bodies grown by the clearance: the polygons the contact search meets."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from brute import grown  # the tests' own construction, independent of the kernel's
from escs.kernel.contact import grown_outlines


def _grow(polygon, clearance):
    out, sizes = grown_outlines(polygon[None], np.array([len(polygon)]), clearance)
    return out[0, : sizes[0]]


def _distance(point, polygon):
    """Euclidean distance of a point outside a convex polygon to it (0 inside)."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    rel = point - polygon
    t = np.clip(np.einsum("ij,ij->i", rel, edges) / np.einsum("ij,ij->i", edges, edges), 0, 1)
    nearest = polygon + t[:, None] * edges
    outside = (edges[:, 0] * rel[:, 1] - edges[:, 1] * rel[:, 0] < 0).any()
    return float(np.hypot(*(point - nearest).T).min()) if outside else 0.0


def test_a_box_grows_into_the_box_larger_on_every_side():
    box = np.array([[-2.0, -1.0], [2.0, -1.0], [2.0, 1.0], [-2.0, 1.0]])
    assert _grow(box, 0.5).tolist() == [[-2.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-2.5, 1.5]]


def test_a_segment_grows_into_a_rectangle_with_square_ends():
    segment = np.array([[0.0, 0.0], [3.0, 0.0]])
    corners = _grow(segment, 0.5)
    expected = [(-0.5, -0.5), (-0.5, 0.5), (3.5, -0.5), (3.5, 0.5)]
    found = sorted(map(tuple, corners.tolist()))
    np.testing.assert_allclose(found, expected, rtol=0, atol=1e-15)
    x, y = corners.T
    area = 0.5 * float((x * np.roll(y, -1) - np.roll(x, -1) * y).sum())
    assert area == pytest.approx(4.0)  # counter-clockwise, not crossed


def test_no_clearance_returns_the_same_polygons():
    polygons = np.array([[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]])
    out, sizes = grown_outlines(polygons, np.array([3]), 0.0)
    assert out.tolist() == polygons.tolist()
    assert sizes.tolist() == [3]


@settings(max_examples=200, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    points=st.integers(2, 9),
    clearance=st.floats(1e-3, 50.0),
)
def test_grown_polygons_match_an_independent_half_space_intersection(seed, points, clearance):
    rng = np.random.default_rng(seed)
    cloud = rng.normal(size=(points, 2)) * rng.uniform(0.1, 5.0)
    polygon = cloud if points == 2 else cloud[ConvexHull(cloud).vertices]
    mine, theirs = _grow(polygon, clearance), grown(polygon, clearance)
    apart = np.abs(mine[:, None, :] - theirs[None, :, :]).max(axis=-1)
    scale = clearance + float(np.abs(polygon).max())
    assert apart.min(axis=1).max() <= 1e-9 * scale  # every vertex is one of theirs
    assert apart.min(axis=0).max() <= 1e-9 * scale  # and each of theirs is one of mine
    # Every point within the clearance lies inside; no vertex is farther than c * sqrt(2).
    for angle in np.linspace(0.0, 2 * math.pi, 37):
        for vertex in polygon:
            probe = vertex + clearance * (1 - 1e-9) * np.array([math.cos(angle), math.sin(angle)])
            assert _distance(probe, mine) <= 1e-9 * scale
    farthest = max(_distance(v, polygon) for v in mine)
    assert farthest <= clearance * math.sqrt(2) * (1 + 1e-9)


def test_a_point_grows_into_the_square_around_it():
    # A body of zero size (denormal length and width) must not vanish (found by a review).
    point = np.array([[1.0, 2.0], [1.0, 2.0], [1.0, 2.0], [1.0, 2.0]])
    assert _grow(point, 0.5).tolist() == [[0.5, 1.5], [1.5, 1.5], [1.5, 2.5], [0.5, 2.5]]


@pytest.mark.parametrize(
    "polygon",
    [
        [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]],  # clockwise
        [[math.cos(a), math.sin(a)] for a in np.radians([90, 234, 18, 162, 306])],  # a star
        [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]],  # a clockwise right triangle (a review's find)
        [[0.0, 0.0], [0.5, 0.866], [2.5, 0.866], [2.0, 0.0]],  # a clockwise parallelogram
    ],
)
def test_polygons_that_are_not_convex_and_counter_clockwise_are_refused(polygon):
    with pytest.raises(ValueError, match="convex polygon, counter-clockwise"):
        _grow(np.array(polygon), 0.5)
