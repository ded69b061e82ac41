"""The road edge's index: the segments near a point, found without measuring them all."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("commonroad")

from escs.planning.commonroad import EDGE_SPACING, EdgeIndex, _boundary


def _distances(edges, centre):
    """Each segment's distance from a point, afresh: the nearest of many points along it."""
    u = np.linspace(0.0, 1.0, 2_001)[:, None, None]
    points = edges[None, :, 0] + u * (edges[None, :, 1] - edges[None, :, 0])
    return np.hypot(*(points - centre).transpose(2, 0, 1)).min(axis=0)


def _edges(seed, count=400):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-600, 600, (count, 2))
    length = rng.choice([0.0, 0.5, 4.0, 30.0, 400.0], count)
    turn = rng.uniform(-math.pi, math.pi, count)
    b = a + length[:, None] * np.column_stack([np.cos(turn), np.sin(turn)])
    return np.stack([a, b], axis=1)


@pytest.mark.parametrize("seed", range(4))
def test_every_segment_within_reach_is_found(seed):
    edges = _edges(seed)
    index = EdgeIndex(edges, smallest=0)
    rng = np.random.default_rng(100 + seed)
    for centre, reach in zip(
        rng.uniform(-700, 700, (30, 2)), rng.uniform(0, 150, 30), strict=True
    ):
        found = index.near(centre, float(reach))
        within = np.flatnonzero(_distances(edges, centre) <= reach - 1e-6)
        assert set(within) <= set(found.tolist())
        assert found.tolist() == sorted(set(found.tolist()))  # in the file's order


@settings(max_examples=60, deadline=None)
@given(
    st.integers(0, 10**6),
    st.floats(-800, 800),
    st.floats(-800, 800),
    st.floats(-math.pi, math.pi),
    st.floats(0.5, 300.0),
)
def test_the_boundary_is_the_same_with_the_index_and_without(seed, x, y, heading, reach):
    edges = _edges(seed, 120)
    origin = (x, y, heading)
    alone = _boundary(edges, origin, 4.5, reach)
    indexed = _boundary(edges, origin, 4.5, reach, EdgeIndex(edges, smallest=0))
    assert indexed == alone
    assert [o.outline for o in indexed] == [o.outline for o in alone]


def test_a_long_edge_is_indexed_by_points_at_most_the_spacing_apart():
    edges = np.array([[[0.0, 0.0], [1_000.0, 0.0]], [[0.0, 5.0], [0.0, 5.0]]])
    index = EdgeIndex(edges, smallest=0)
    assert index.spacing == EDGE_SPACING
    points = index.tree.data[index.owner == 0]
    assert np.diff(points[:, 0]).max() <= EDGE_SPACING
    assert index.near(np.array([503.0, 9.0]), 9.5).tolist() == [0]  # its middle, far from ends
    assert index.near(np.array([0.0, 5.0]), 0.1).tolist() == [0, 1]
    assert EdgeIndex(np.zeros((0, 2, 2)), smallest=0).near(np.zeros(2), 10.0).tolist() == []
    assert EdgeIndex(edges).near(np.zeros(2), 1.0).tolist() == [0, 1]  # too few to index
