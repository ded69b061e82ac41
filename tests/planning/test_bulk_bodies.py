"""Many obstacles made at once: the same bodies, and the same refusals, as one at a time.

A CommonRoad file's road users are placed again in every situation of a survey;
`escs.planning.world`'s builders check the new places of all of them at once. Each
must give what `Obstacle(...)` gives for each body alone, and refuse what it refuses,
naming the body.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from brute import monotone_chain
from escs import InputError
from escs.planning.world import (
    MAX_OUTLINE,
    WORLD,
    Obstacle,
    _BodyError,
    convex_hulls,
    recorded_rectangles,
    road_segments,
    standing_pieces,
)

finite = st.floats(-50.0, 50.0, allow_nan=False)


def _tables(seed, count):
    rng = np.random.default_rng(seed)
    templates, tables = [], []
    for k in range(count):
        n = int(rng.integers(2, 25))
        times = np.cumsum(rng.uniform(0.05, 0.2, n)) - rng.uniform(0.0, 0.05)
        x = rng.uniform(-500, 500) + np.cumsum(rng.uniform(0.0, 2.0, n))
        y = rng.uniform(-50, 50) + np.cumsum(rng.uniform(-0.2, 0.2, n))
        heading = rng.uniform(-4, 4) + np.cumsum(rng.uniform(-0.05, 0.05, n))
        length, width = float(rng.uniform(1, 12)), float(rng.uniform(0.5, 3))
        kind = ("car", "truck", "bicycle", "pedestrians")[k % 4]
        count_ = 1 if kind == "pedestrians" else None
        templates.append(
            Obstacle(
                kind=kind, centre=(0.0, 0.0), length=length, width=width, label=k, count=count_
            )
        )
        tables.append(np.column_stack([np.maximum(times, 0.0), x, y, heading]))
    return templates, tables


def _one_by_one(templates, tables):
    return [
        Obstacle(
            kind=t.kind,
            trajectory=table,
            length=t.length,
            width=t.width,
            label=t.label,
            count=t.count,
        )
        for t, table in zip(templates, tables, strict=True)
    ]


@pytest.mark.parametrize("seed", range(5))
def test_recorded_rectangles_are_the_obstacles_made_one_by_one(seed):
    templates, tables = _tables(seed, 40)
    built = recorded_rectangles(templates, tables)
    alone = _one_by_one(templates, tables)
    assert built == alone
    for b, a in zip(built, alone, strict=True):
        assert b.trajectory == a.trajectory
        np.testing.assert_array_equal(b.poses(), a.poses())
        np.testing.assert_array_equal(b.local_outline(), a.local_outline())
        np.testing.assert_array_equal(b.world_outline(), a.world_outline())
        for array in (b.poses(), b.local_outline(), b.world_outline()):
            assert not array.flags.writeable


def _refusal(make):
    with pytest.raises(InputError) as caught:
        make()
    return str(caught.value)


@pytest.mark.parametrize(
    "spoil",
    [
        lambda t: t.__setitem__((3, 0), t[2, 0]),  # times must increase
        lambda t: t.__setitem__((0, 0), -0.5),  # from 0 on
        lambda t: t.__setitem__((4, 1), t[3, 1] + 1000.0),  # too fast
        lambda t: t.__setitem__(5, t[4] + [1e-4, 0.0, 0.0, 3.1]),  # turns too fast
        lambda t: t.__setitem__((2, 2), WORLD * 2),  # beyond the world
        lambda t: t.__setitem__((2, 2), math.nan),
    ],
)
def test_a_bad_recorded_rectangle_is_refused_as_alone_and_named(spoil):
    templates, tables = _tables(7, 12)
    tables = [t for t in tables if len(t) >= 6][:8]
    templates = templates[: len(tables)]
    spoil(tables[5])
    alone = _refusal(lambda: _one_by_one(templates[5:6], tables[5:6]))
    with pytest.raises(_BodyError) as caught:
        recorded_rectangles(templates, tables)
    assert caught.value.index == 5
    assert str(caught.value) == alone


def test_a_turn_by_pi_is_unwrapped_as_alone():
    templates, tables = _tables(3, 6)
    for table in tables:
        table[1:, 3] = np.where(np.arange(1, len(table)) % 2, math.pi - 0.01, -math.pi + 0.01)
        table[:, 1] = np.arange(len(table)) * 0.1
    built = recorded_rectangles(templates, tables)
    assert built == _one_by_one(templates, tables)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(
        st.lists(st.tuples(finite, finite), min_size=1, max_size=12), min_size=1, max_size=12
    ),
    st.floats(-math.pi, math.pi),
)
def test_convex_hulls_are_the_hulls_of_each_polygon(polygons, turn):
    # Some polygons given as their own hull, turned and started anywhere (the short way).
    given_ = []
    for k, polygon in enumerate(polygons):
        points = np.array(polygon, dtype=np.float64)
        if k % 2:
            hull = np.array(monotone_chain(list(map(tuple, points.tolist())))).reshape(-1, 2)
            c, s = math.cos(turn), math.sin(turn)
            points = np.roll(hull @ np.array([[c, s], [-s, c]]), k, axis=0)
        given_.append(points)
    sizes = np.array([len(p) for p in given_])
    hulls, counts = convex_hulls(np.concatenate(given_), sizes)
    at = 0
    for points, count in zip(given_, counts.tolist(), strict=True):
        expected = monotone_chain(list(map(tuple, points.tolist())))
        assert hulls[at : at + count].tolist() == [list(p) for p in expected]
        at += count


def test_a_star_whose_corners_all_turn_left_is_not_taken_for_convex():
    k = np.arange(5) * 4 * math.pi / 5  # a pentagram: every corner turns left, twice round
    star = np.column_stack([np.cos(k), np.sin(k)])
    hulls, counts = convex_hulls(star, np.array([5]))
    expected = ConvexHull(star).vertices
    assert counts.tolist() == [5]
    assert sorted(map(tuple, hulls.round(12).tolist())) == sorted(
        map(tuple, star[expected].round(12).tolist())
    )
    assert hulls.tolist() == [list(p) for p in monotone_chain(list(map(tuple, star.tolist())))]


def _pieces(seed, count):
    rng = np.random.default_rng(seed)
    templates, outlines, windows = [], [], []
    for k in range(count):
        n = int(rng.integers(1, 14))
        outlines.append(rng.normal(size=(n, 2)) * rng.uniform(0.1, 5))
        t0 = float(rng.uniform(0, 5))
        windows.append((t0, t0 + float(rng.uniform(0.05, 2)), *rng.uniform(-300, 300, 2)))
        templates.append(Obstacle(kind="pedestrians", centre=(0.0, 0.0), label=k, count=2))
    return templates, outlines, np.array(windows)


def _piece(template, outline, window, velocity=(0.0, 0.0)):
    t0, t1, x, y = window
    vx, vy = velocity
    return Obstacle(
        kind=template.kind,
        outline=outline,
        trajectory=((t0, x, y, 0.0), (t1, x + vx * (t1 - t0), y + vy * (t1 - t0), 0.0)),
        label=template.label,
        count=template.count,
    )


@pytest.mark.parametrize("seed", range(5))
def test_standing_pieces_are_the_obstacles_made_one_by_one(seed):
    templates, outlines, windows = _pieces(seed, 60)
    kept = [k for k, o in enumerate(outlines) if len({tuple(p) for p in o.tolist()}) >= 2]
    templates = [templates[k] for k in kept]
    outlines = [outlines[k] for k in kept]
    windows = windows[kept]
    built = standing_pieces(
        templates, np.concatenate(outlines), np.array([len(o) for o in outlines]), windows
    )
    alone = [_piece(*args) for args in zip(templates, outlines, windows, strict=True)]
    assert built == alone
    assert [b._group for b in built] == [t.label for t in templates]  # its road user, kept
    assert all(a._group is None for a in alone)
    # moving on at a velocity each
    velocities = np.random.default_rng(seed).uniform(-30, 30, (len(templates), 2))
    built = standing_pieces(
        templates,
        np.concatenate(outlines),
        np.array([len(o) for o in outlines]),
        windows,
        velocities,
    )
    alone = [_piece(*args) for args in zip(templates, outlines, windows, velocities, strict=True)]
    assert built == alone
    for b, a in zip(built, alone, strict=True):
        np.testing.assert_array_equal(b.poses(), a.poses())
    for b, a in zip(built, alone, strict=True):
        np.testing.assert_array_equal(b.poses(), a.poses())
        np.testing.assert_array_equal(b.local_outline(), a.local_outline())
        np.testing.assert_array_equal(b.world_outline(), a.world_outline())


@pytest.mark.parametrize(
    "spoil",
    [
        lambda o, w: (np.zeros((3, 2)), w),  # one point thrice
        lambda o, w: (o, np.array([w[0], w[0], w[2], w[3]])),  # a window of no time
        lambda o, w: (o, np.array([-1.0, w[1], w[2], w[3]])),  # before the start
        lambda o, w: (o + WORLD, w),  # beyond the world
        lambda o, w: (np.zeros((MAX_OUTLINE + 1, 2)), w),  # too many corners
    ],
)
def test_a_bad_piece_is_refused_as_alone_and_named(spoil):
    templates, outlines, windows = _pieces(11, 8)
    outlines[4], windows[4] = spoil(outlines[4], windows[4])
    alone = _refusal(lambda: _piece(templates[4], outlines[4], windows[4]))
    with pytest.raises(_BodyError) as caught:
        standing_pieces(
            templates,
            np.concatenate(outlines),
            np.array([len(o) for o in outlines]),
            windows,
        )
    assert caught.value.index == 4
    assert str(caught.value) == alone


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(finite, finite, finite, finite), min_size=1, max_size=30))
def test_road_segments_are_the_obstacles_made_one_by_one(ends):
    array = np.array(ends, dtype=np.float64).reshape(-1, 2, 2)
    array = array[~(array[:, 0] == array[:, 1]).all(axis=1)]
    built = road_segments(array)
    alone = [Obstacle(kind="road_boundary", outline=tuple(map(tuple, e))) for e in array.tolist()]
    assert built == alone
    for b, a in zip(built, alone, strict=True):
        np.testing.assert_array_equal(b.local_outline(), a.local_outline())
        np.testing.assert_array_equal(b.world_outline(), a.world_outline())


def test_a_segment_of_one_point_or_beyond_the_world_is_refused_and_named():
    ends = np.array([[[0.0, 0.0], [1.0, 0.0]], [[2.0, 2.0], [2.0, 2.0]]])
    with pytest.raises(_BodyError, match="two distinct points") as caught:
        road_segments(ends)
    assert caught.value.index == 1
    ends[1, 1, 0] = WORLD * 1.5
    with pytest.raises(_BodyError, match=r"outline\[1\]") as caught:
        road_segments(ends)
    assert caught.value.index == 1


# Found by a review: a builder checked each rule over every body before the next rule, so it
# named a later body, or a later rule of one body, than the constructor one at a time does.


def test_the_first_bad_body_in_order_is_named_with_its_first_broken_rule():
    templates, tables = _tables(5, 3)
    tables = [t.copy() for t in tables]
    tables[1][1, 1] = tables[1][0, 1] + 500.0  # too fast
    tables[2][1, 2] = WORLD * 2  # beyond the world: a rule checked before the speed
    alone = _refusal(lambda: _one_by_one(templates[1:2], tables[1:2]))
    with pytest.raises(_BodyError) as caught:
        recorded_rectangles(templates, tables)
    assert (caught.value.index, str(caught.value)) == (1, alone)
    # one piece with a window before the start and an outline of one point: the window first
    pieces, outlines, windows = _pieces(2, 3)
    outlines[0], windows[0] = np.zeros((3, 2)), np.array([-1.0, 0.5, 3.0, 4.0])
    alone = _refusal(lambda: _piece(pieces[0], outlines[0], windows[0]))
    sizes = np.array([len(o) for o in outlines])
    with pytest.raises(_BodyError) as caught:
        standing_pieces(pieces, np.concatenate(outlines), sizes, windows)
    assert (caught.value.index, str(caught.value)) == (0, alone)


def test_no_field_of_a_template_but_its_kind_size_and_people_is_copied():
    turned = Obstacle(kind="car", centre=(0.0, 0.0), heading=0.5, speed=3.0, length=4.0, width=2.0)
    table = np.array([[0.0, 1.0, 2.0, 0.0], [1.0, 2.0, 2.0, 0.0]])
    (built,) = recorded_rectangles([turned], [table])
    assert built == Obstacle(kind="car", trajectory=table, length=4.0, width=2.0)
    assert (built.heading, built.speed, built.centre) == (0.0, 0.0, None)


def test_empty_tables_and_outlines_are_refused_as_alone():
    template = Obstacle(kind="car", centre=(0.0, 0.0), length=4.0, width=2.0)
    alone = _refusal(lambda: Obstacle(kind="car", trajectory=np.zeros((0, 4)), length=4, width=2))
    with pytest.raises(_BodyError) as caught:
        recorded_rectangles([template], [np.zeros((0, 4))])
    assert str(caught.value) == alone
    people = Obstacle(kind="pedestrians", centre=(0.0, 0.0), count=1)
    for sizes in ([0, 3], [3, 0]):
        points = np.ones((3, 2)) * [[0.0], [1.0], [2.0]]
        windows = np.array([[0.0, 0.1, 1.0, 1.0], [0.0, 0.1, 5.0, 5.0]])
        with pytest.raises(_BodyError, match="outline length 0") as caught:
            standing_pieces([people, people], points, np.array(sizes), windows)
        assert caught.value.index == sizes.index(0)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.tuples(finite, finite), min_size=1, max_size=12),
    st.booleans(),
    st.booleans(),
)
def test_an_occupancys_hull_is_the_hull_of_its_points(polygon, closed, twice):
    # The CommonRoad reader turns each occupancy open and counter-clockwise so that
    # convex_hulls takes it its short way: the hull is still the monotone chain's, to the sign of
    # a zero (which of two equal points it keeps).
    from escs.planning.commonroad import _counter_clockwise, _open

    points = np.array(polygon, dtype=np.float64)
    if twice:
        points = np.vstack([points, -points[::-1] * 0.0 + points[::-1]])
    if closed:
        points = np.vstack([points, points[:1]])
    (ring,) = _counter_clockwise([_open(points)])
    hulls, counts = convex_hulls(ring, np.array([len(ring)]))
    expected = monotone_chain(list(map(tuple, points.tolist())))
    assert hulls.tobytes() == np.array(expected, dtype=np.float64).reshape(-1, 2).tobytes()
    assert counts.tolist() == [len(expected)]


headings = st.one_of(
    st.floats(-10.0, 10.0),
    st.sampled_from([0.0, -0.0, math.pi, -math.pi, 1.0 + math.pi, 3.0, -3.0]),
)


@given(st.lists(headings, min_size=2, max_size=4))
def test_a_bodys_knots_unwrap_its_headings_as_numpy_does(turns):
    poses = [(float(k), 0.0, 0.0, h) for k, h in enumerate(turns)]
    body = Obstacle(kind="car", length=4.0, width=2.0, trajectory=tuple(poses))
    assert body.knots(10.0)[:, 3].tobytes() == np.unwrap(np.array(turns)).tobytes()
