"""The compiled convex hulls, held to a plain monotone chain and to Qhull."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from brute import monotone_chain
from escs.kernel.hulls import convex_hulls_of

coordinate = st.one_of(
    st.floats(-1e3, 1e3, allow_nan=False),
    st.sampled_from([0.0, -0.0, 1.0, -1.0, 2.0]),  # ties, zeros of both signs, collinear runs
)
point_sets = st.lists(
    st.lists(st.tuples(coordinate, coordinate), min_size=1, max_size=16), min_size=1, max_size=8
)


@settings(max_examples=400, deadline=None)
@given(point_sets)
def test_each_hull_is_the_plain_monotone_chains_to_the_bit(sets):
    points = np.array([p for s in sets for p in s], dtype=np.float64)
    hulls, counts = convex_hulls_of(points, [len(s) for s in sets])
    assert counts.sum() == len(hulls)
    at = 0
    for each, count in zip(sets, counts.tolist(), strict=True):
        expected = np.array(monotone_chain(each), dtype=np.float64).reshape(-1, 2)
        assert hulls[at : at + count].tobytes() == expected.tobytes()  # the sign of zeros too
        at += count


def test_large_sets_with_many_ties_are_the_plain_monotone_chains():
    rng = np.random.default_rng(7)
    sets = [rng.integers(-5, 6, (size, 2)).astype(np.float64) for size in (1000, 333, 2, 1)]
    sets[0][::3] *= -1.0  # zeros of both signs among the ties
    hulls, counts = convex_hulls_of(np.concatenate(sets), [len(s) for s in sets])
    expected = [np.array(monotone_chain(list(map(tuple, s.tolist()))), dtype=float) for s in sets]
    assert counts.tolist() == [len(e) for e in expected]
    assert hulls.tobytes() == np.concatenate(expected).tobytes()


def test_the_hull_of_points_in_general_position_is_qhulls():
    rng = np.random.default_rng(7)
    sets = [rng.normal(size=(int(n), 2)) for n in rng.integers(3, 60, 200)]
    hulls, counts = convex_hulls_of(np.concatenate(sets), [len(s) for s in sets])
    ends = np.cumsum(counts)
    for points, end, count in zip(sets, ends, counts, strict=True):
        hull = hulls[end - count : end]
        expected = points[ConvexHull(points).vertices]  # counter-clockwise, in 2-D
        assert sorted(map(tuple, hull.tolist())) == sorted(map(tuple, expected.tolist()))
        # counter-clockwise from the lowest point by x, then y
        assert tuple(hull[0]) == min(map(tuple, points.tolist()))
        x, y = hull[:, 0], hull[:, 1]
        assert np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)) > 0


def test_few_distinct_points_are_kept_sorted():
    hulls, counts = convex_hulls_of(
        np.array([[1.0, 0.0], [0.0, 0.0], [1.0, 0.0], [-0.0, 0.0], [2.0, 2.0], [2.0, 2.0]]),
        [4, 2],
    )
    assert counts.tolist() == [2, 1]
    assert hulls.tolist() == [[0.0, 0.0], [1.0, 0.0], [2.0, 2.0]]
    assert not math.copysign(1.0, hulls[0, 0]) < 0  # 0.0 came first, and is kept
