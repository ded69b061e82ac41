"""The broad phase: pruning what can never meet changes no result."""

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from escs import InputError, Obstacle, PlanScenario, Road, plan
from escs.kernel import formulas
from escs.planning import contacts


@pytest.mark.parametrize("degrees", [-10.0, -3.0, -0.01, 0.0, 0.01, 2.5, 10.0])
@pytest.mark.parametrize("stop", [0.0, 1.0, 30.0, 140.0])
def test_an_arcs_box_holds_every_point_of_its_path(degrees, stop):
    wheelbase, reach, start = 2.7, 3.1, (-3.8, 0.2)
    gamma = math.radians(degrees)
    kappa = np.array([formulas.curvature(gamma, wheelbase)])
    (box,) = contacts._arc_boxes(kappa, start, stop, reach)
    s = np.linspace(0.0, stop, 20_001)
    points = np.array([formulas.path_point(float(d), gamma, wheelbase)[:2] for d in s])
    x, y = start[0] + points[:, 0], start[1] + points[:, 1]
    assert box[0] <= x.min() - reach
    assert box[1] >= x.max() + reach
    assert box[2] <= y.min() - reach
    assert box[3] >= y.max() + reach
    # and no looser than the path's own extremes (the sampling's spacing aside)
    spacing = stop / 20_000 + 1e-6
    assert box[0] >= x.min() - reach - spacing
    assert box[1] <= x.max() + reach + spacing
    assert box[2] >= y.min() - reach - spacing
    assert box[3] <= y.max() + reach + spacing


def _unbounded(kappa, start, stop, reach):
    return np.tile([-np.inf, np.inf, -np.inf, np.inf], (len(kappa), 1))


FUZZ = settings(
    max_examples=int(os.environ.get("ESCS_FUZZ_EXAMPLES", "40")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
ANGLES = st.lists(st.floats(-0.1745, 0.1745), min_size=1, max_size=9, unique=True)
KINDS = ["car", "truck", "bicycle", "pedestrians", "barrier", "unknown"]
BODY = st.tuples(
    st.sampled_from(KINDS),
    st.floats(-60.0, 120.0),
    st.floats(-40.0, 40.0),
    st.floats(-math.pi, math.pi),
    st.floats(0.0, 20.0),
)


@FUZZ
@given(
    speed=st.floats(3.0, 35.0),
    bodies=st.lists(BODY, min_size=1, max_size=6),
    angles=ANGLES,
    walled=st.booleans(),
)
def test_pruning_changes_no_result(speed, bodies, angles, walled):
    obstacles = []
    for kind, x, y, heading, moving in bodies:
        if kind == "barrier":
            obstacles.append(Obstacle(kind=kind, x=x, depth=1.0, y_min=y, y_max=y + 3.0))
        else:
            go = (
                0.0
                if kind in ("unknown",)
                else (min(moving, 2.0) if kind == "pedestrians" else moving)
            )
            obstacles.append(Obstacle(kind=kind, centre=(x, y), heading=heading, speed=go))
    try:
        scenario = PlanScenario(
            speed=speed,
            occupants=1,
            obstacles=tuple(obstacles),
            steering_angles=tuple(sorted(angles)),
            road=Road(left="barrier", right="barrier") if walled else Road(),
            friction=math.inf,
        )
    except InputError as error:  # a body that touches the vehicle at the start
        assume("touches the vehicle at the start" not in str(error))
        raise
    pruned = plan(scenario)
    original = contacts._arc_boxes
    contacts._arc_boxes = _unbounded
    try:
        whole = plan(PlanScenario(**{f: getattr(scenario, f) for f in _FIELDS}))
    finally:
        contacts._arc_boxes = original
    assert pruned.chosen == whole.chosen
    for a, b in zip(pruned.candidates, whole.candidates, strict=True):
        assert (a.outcome, a.obstacle, a.cost, a.worst_off) == (
            b.outcome,
            b.obstacle,
            b.cost,
            b.worst_off,
        )
        assert a.path_length == b.path_length
        assert [(c.kind, c.obstacle, c.time) for c in a.contacts] == [
            (c.kind, c.obstacle, c.time) for c in b.contacts
        ]


_FIELDS = ("speed", "occupants", "obstacles", "steering_angles", "road", "friction")


def test_bodies_no_candidate_comes_near_change_nothing_and_are_never_searched(monkeypatch):
    from escs.kernel.contact import MAX_STEPS

    rng = np.random.default_rng(7)
    near = [
        Obstacle(kind="car", centre=(float(x), float(y)), heading=float(h), speed=float(v))
        for x, y, h, v in zip(
            rng.uniform(12, 60, 8), rng.uniform(-6, 6, 8), rng.uniform(-1, 1, 8),
            rng.uniform(0, 10, 8), strict=True,
        )
    ]  # fmt: skip
    far = [  # ahead beyond every path's reach, driving on away from it
        Obstacle(kind="truck", centre=(float(x), float(y)), heading=0.0, speed=5.0)
        for x, y in zip(rng.uniform(400, 900, 200), rng.uniform(-20, 20, 200), strict=True)
    ]
    steps = []
    search = contacts._search

    def counted(scenario, ego, bodies, skip=None, budget=None, grid=None):
        budget = np.array([MAX_STEPS], dtype=np.int64) if budget is None else budget
        before = int(budget[0])
        found = search(scenario, ego, bodies, skip, budget, grid)
        steps.append(before - int(budget[0]))
        return found

    # The first searches are counted. The rounds after contacts (escs.planning.sequences)
    # bind the search as they are imported: imported first, they never bind this wrapper,
    # whichever test of the worker plans first.
    import escs.planning.sequences  # noqa: F401

    monkeypatch.setattr(contacts, "_search", counted)
    angles = tuple(np.radians(np.linspace(-10, 10, 41)))
    plans, spent = [], []
    for bodies in (near, near + far):
        steps.clear()
        plans.append(
            plan(PlanScenario(speed=20.0, occupants=1, obstacles=tuple(bodies),
                              steering_angles=angles, road=None, friction=math.inf))
        )  # fmt: skip
        spent.append(list(steps))
    assert spent[0] == spent[1]  # the far ones cost no step of any search
    assert sum(spent[0]) > 0
    for a, b in zip(*(p.candidates for p in plans), strict=True):
        assert (a.outcome, a.obstacle, a.cost, a.path_length) == (
            b.outcome, b.obstacle, b.cost, b.path_length,
        )  # fmt: skip


def _first_contacts(ego, bodies, order, grid=0.0, windows=0):
    """The kernel's first contact of each candidate, bodies searched in ``order``."""
    from escs.kernel.contact import Found, moving_contacts

    count = ego.horizon.size
    found = Found.empty(count)
    skip = np.zeros((count, bodies.sizes.size), dtype=np.bool_)
    moving_contacts(
        ego, bodies, skip, formulas.CONTACT_TIME_TOLERANCE, np.array([10**8]), found,
        np.array(order), grid, windows,
    )  # fmt: skip
    return tuple((float(t), int(b)) for t, b in zip(found.time, found.body, strict=True))


def test_the_order_of_the_bodies_never_decides_a_pass_within_the_resolution():
    # Found by a review: a pass closer than the search's resolution counts as a contact
    # while the gap is still positive (5 um here), and a box test cut at the candidate's
    # earliest contact so far dropped it when another body had been searched first.
    from escs.kernel.contact import Bodies, Ego

    def standing(x, y):
        return [[0.0, x, y, 0.0, 0.0], [2.0, x, y, 0.0, 0.0]]

    body = np.array([[-1.0, -0.5], [1.0, -0.5], [1.0, 0.5], [-1.0, 0.5]])
    ego = Ego(
        False, np.zeros(2), np.array(standing(0.0, -0.3) + standing(0.0, 0.0)),
        np.array([0, 2, 4]), body, float(np.hypot(1.0, 0.5)), np.zeros(2), np.zeros((2, 3)),
        np.array([2.0, 2.0]), np.array([[-1.0, 1.0, -0.8, 0.2], [-1.0, 1.0, -0.5, 0.5]]),
        np.zeros(3), np.zeros(8), 2.7, np.ones(2, dtype=np.bool_),
    )  # fmt: skip
    s, over = 0.3, 0.5 + 0.3 + 5e-6  # a diamond whose lowest vertex stops 5 um above
    near = [[0.0, 0.0, over + 5.0, 0.0], [0.5, 0.0, over, 0.0], [0.7, 0.0, over, 0.0],
            [1.0, 10.0, 5.0, 0.0], [3.0, 10.0, -20.0, 0.0]]  # fmt: skip
    late = [[0.0, -5.2, 0.0, 0.0], [1.0, -0.2, 0.0, 0.0]]  # a square, touching at 0.8 s
    diamond = [[0.0, -s], [s, 0.0], [0.0, s], [-s, 0.0]]
    square = [[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]
    outlines = np.array([diamond, square])
    knots = np.array(near + late)
    speeds = []
    for k in (np.array(near), np.array(late)):
        step = np.diff(k, axis=0)
        speeds.append(float((np.hypot(step[:, 1], step[:, 2]) / step[:, 0]).max()))
    boxes = [
        [k[:, 1].min() - r, k[:, 1].max() + r, k[:, 2].min() - r, k[:, 2].max() + r]
        for k, r in ((np.array(near), s), (np.array(late), math.hypot(0.2, 0.2)))
    ]
    bodies = Bodies(
        outlines, np.array([4, 4]), knots, np.array([0, len(near), len(near) + len(late)]),
        np.array(speeds) * 1.01, np.array(boxes),
    )  # fmt: skip
    firsts = [_first_contacts(ego, bodies, order) for order in ([0, 1], [1, 0])]
    assert firsts[0] == firsts[1]
    assert firsts[0][1] == (0.5, 0)  # the pass within the resolution, at 0.5 s, is first


# The broad phase's windows of time: each motion's box within each window, and the plans
# with and without them.


def _arc_ego(gammas, speed=20.0, start=(-3.8, 0.2, 0.0)):
    from escs.kernel.contact import Ego

    scenario = PlanScenario(speed=speed, occupants=1, obstacles=(), steering_angles=(0.0,))
    law = contacts._braking_law(scenario)
    n = len(gammas)
    return Ego(
        True, np.asarray(gammas, dtype=np.float64), np.zeros((1, 5)),
        np.zeros(n + 1, dtype=np.int64), np.zeros((4, 2)), 3.1, np.zeros(n), np.zeros((n, 3)),
        np.full(n, 60.0), np.zeros((n, 4)), np.array(start), np.concatenate([[speed], law]),
        scenario.vehicle.wheelbase, np.zeros(n, dtype=np.bool_),
    )  # fmt: skip


@pytest.mark.parametrize("heading", [0.0, 0.7, -2.9])
def test_an_arcs_windows_hold_every_point_it_reaches_in_them(heading):
    from escs.kernel.contact import _ego_pose, arc_windows

    gammas = np.radians([-10.0, -2.0, -0.01, 0.0, 0.3, 4.0, 10.0])
    ego = _arc_ego(gammas, speed=30.0, start=(-3.8, 0.2, heading))
    stop = formulas.stop_time(*ego.law.tolist())
    windows = 8
    grid = stop / windows
    boxes = np.empty((len(gammas), windows + 1, 4))
    arc_windows(ego, grid, boxes)
    for c, gamma in enumerate(gammas):
        for k in range(windows + 1):
            end = (k + 1) * grid if k < windows else stop * 3
            times = np.linspace(k * grid, end, 2_001)
            points = np.array(
                [_ego_pose(t, gamma, ego.wheelbase, ego.start, ego.law) for t in times]
            )
            x, y = points[:, 0], points[:, 1]
            box = boxes[c, k]
            assert box[0] <= x.min() - ego.reach
            assert box[1] >= x.max() + ego.reach
            assert box[2] <= y.min() - ego.reach
            assert box[3] >= y.max() + ego.reach
            # no looser than the path within the window, the sampling's spacing aside
            spacing = 30.0 * (end - k * grid) / 2_000 + 1e-6
            assert box[0] >= x.min() - ego.reach - spacing
            assert box[3] <= y.max() + ego.reach + spacing


def test_a_recorded_bodys_windows_hold_it_where_it_is_and_nothing_where_it_is_not():
    from escs.kernel.contact import knot_windows

    rng = np.random.default_rng(3)
    tables = [
        np.array([[0.0, 5.0, 1.0, 0.0]]),  # stands for ever
        np.column_stack([np.sort(rng.uniform(1.3, 2.9, 6)), *rng.uniform(-9, 9, (3, 6))]),
        np.column_stack([np.linspace(0.0, 9.0, 40), *rng.uniform(-30, 30, (3, 40))]),
        np.array([[0.41, 2.0, 2.0, 0.0], [0.52, 2.0, 2.0, 0.0]]),  # an occupancy
    ]
    knots = np.concatenate(tables)
    offsets = np.cumsum([0] + [len(t) for t in tables])
    radius = np.array([0.5, 1.0, 2.0, 0.0])
    windows, grid = 10, 0.5
    boxes = np.empty((len(tables), windows + 1, 4))
    boxes[2] = np.nan  # a body not listed is not written
    knot_windows(knots, offsets, radius, grid, boxes, np.array([0, 1, 3]))
    assert np.isnan(boxes[2]).all()
    knot_windows(knots, offsets, radius, grid, boxes, np.array([2]))
    for b, table in enumerate(tables):
        for k in range(windows + 1):
            lo, hi = k * grid, ((k + 1) * grid if k < windows else 20.0)
            times = np.linspace(lo, hi, 501)
            if len(table) > 1:
                times = times[(times >= table[0, 0]) & (times <= table[-1, 0])]
            box = boxes[b, k]
            if not len(times):
                assert box[0] > box[1]
                assert box[2] > box[3]
                continue
            x = np.interp(times, table[:, 0], table[:, 1])
            y = np.interp(times, table[:, 0], table[:, 2])
            assert box[0] <= x.min() - radius[b]
            assert box[1] >= x.max() + radius[b]
            assert box[2] <= y.min() - radius[b]
            assert box[3] >= y.max() + radius[b]


MOVER = st.tuples(
    st.sampled_from(["car", "truck", "bicycle", "pedestrians"]),
    st.floats(-20.0, 90.0),
    st.floats(-15.0, 15.0),
    st.floats(-math.pi, math.pi),
    st.floats(0.0, 15.0),
    st.floats(0.0, 4.0),  # appears
    st.floats(0.1, 6.0),  # for so long
)


@FUZZ
@given(
    speed=st.floats(3.0, 35.0),
    movers=st.lists(MOVER, min_size=1, max_size=8),
    angles=ANGLES,
    supplied=st.booleans(),
    every=st.booleans(),
)
def test_windows_of_time_change_no_result(speed, movers, angles, supplied, every):
    from escs.planning.trajectory import Trajectory

    obstacles = []
    for kind, x, y, heading, moving, appears, lasting in movers:
        go = min(moving, 2.0) if kind == "pedestrians" else moving
        times = np.linspace(appears, appears + lasting, 6)
        track = [
            (float(t), x + go * math.cos(heading) * t, y + go * math.sin(heading) * t, heading)
            for t in times
        ]
        if kind == "pedestrians":  # an occupancy, standing for a while
            obstacles.append(
                Obstacle(kind=kind, outline=((-1, -1), (1, -1), (0, 1)), trajectory=track[:2])
            )
        else:
            obstacles.append(Obstacle(kind=kind, trajectory=track))
    candidates = ()
    if supplied:
        t = np.linspace(0.0, 3.0, 31)
        draft = PlanScenario(speed=speed, occupants=1, obstacles=(), steering_angles=(0.0,))
        x0 = draft.vehicle.start[0] + draft.vehicle.middle
        candidates = (
            Trajectory(
                time=t, x=x0 + speed * t * (1.0 - t / 6.0), y=0.4 * t**2, orientation=0.27 * t,
                velocity=speed * (1.0 - t / 3.0),
            ),
        )  # fmt: skip
    try:
        scenario = PlanScenario(
            speed=speed,
            occupants=1,
            obstacles=tuple(obstacles),
            steering_angles=tuple(sorted(angles)),
            candidates=candidates,
            road=None,
            friction=math.inf,
            contacts="all" if every else "first",
        )
    except InputError as error:  # a body that touches the vehicle at the start
        assume("touches" not in str(error))
        raise
    windowed = plan(scenario)
    whole_ = contacts.WINDOWS
    contacts.WINDOWS = 0
    try:
        whole = plan(scenario)
    finally:
        contacts.WINDOWS = whole_
    assert windowed.to_dict() == whole.to_dict()


def test_a_corner_pass_the_search_counts_as_touching_survives_every_box_test():
    # Found by a review: where a corner passes a corner, the separating-axis gap the search
    # compares with its resolution is shorter than the boxes' distance (by cos 22 degrees
    # here), so box tests that allowed only the resolution dropped a pass it counts as a
    # contact: the windows of time, and the box cut at the candidate's earliest contact
    # (which then depended on the order of the bodies).
    from escs.kernel.contact import Bodies, Ego

    length, width = 4.5, 1.8
    body = np.array([[-2.25, -0.9], [2.25, -0.9], [2.25, 0.9], [-2.25, 0.9]])
    reach = math.hypot(length / 2, width / 2)
    corner = math.atan2(width, length)  # turned so that a corner points along +x
    stands = np.array([[0.0, 0.0, 0.0, -corner, 0.0], [10.0, 0.0, 0.0, -corner, 0.0]])
    ego = Ego(
        False, np.zeros(1), stands, np.array([0, 2]), body, reach, np.zeros(1),
        np.zeros((1, 3)), np.array([10.0]), np.array([[-reach, reach, -reach, reach]]),
        np.zeros(3), np.zeros(8), 2.7, np.zeros(1, dtype=np.bool_),
    )  # fmt: skip
    tip = 0.3  # a diamond, its tip towards the vehicle's corner, a pass 0.166 mm away
    x = reach + 1.66e-4 + tip
    passing = [[0.0, x, -30.0, 0.0], [4.9, x, 0.0, 0.0], [5.0, x, 0.0, 0.0],
               [5.3125, x, 50.0, 0.0], [8.0, 0.0, 50.0, 0.0]]  # fmt: skip
    coming = [[0.0, -30.0, 0.0, 0.0], [5.2, -1.4, 0.0, 0.0]]  # a square that hits at 4.98 s
    square = [[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]
    outlines = np.array([[[0.0, -tip], [tip, 0.0], [0.0, tip], [-tip, 0.0]], square])
    knots = np.array(passing + coming)
    bounds, boxes = [], []
    for k, r in ((np.array(passing), tip), (np.array(coming), math.hypot(0.2, 0.2))):
        step = np.diff(k, axis=0)
        bounds.append(float((np.hypot(step[:, 1], step[:, 2]) / step[:, 0]).max()) * 1.000001)
        boxes.append([k[:, 1].min() - r, k[:, 1].max() + r, k[:, 2].min() - r, k[:, 2].max() + r])
    bodies = Bodies(outlines, np.array([4, 4]), knots, np.array([0, 5, 7]), np.array(bounds),
                    np.array(boxes))  # fmt: skip
    firsts = {
        _first_contacts(ego, bodies, order, grid, windows)
        for order in ([0, 1], [1, 0])
        for grid, windows in ((0.0, 0), (10.0 / 32, 32))
    }
    assert firsts == {((4.9, 0),)}  # the pass, counted as touching at 4.9 s, whatever the order


@pytest.mark.parametrize("seed", range(12))
def test_a_scenario_plans_the_same_every_time(seed):
    # Found by a review: the rounds after contacts reused the bodies the plan before had
    # built for a later horizon, whose moving bodies' knots round otherwise.
    from escs.kernel.contact import _ego_pose

    rng = np.random.default_rng(seed)
    speed = float(rng.uniform(8.0, 30.0))
    angles = tuple(np.radians(np.linspace(-10.0, 10.0, 9)).tolist())
    draft = PlanScenario(speed=speed, occupants=1, obstacles=(), steering_angles=(0.0,))
    law = np.concatenate([[speed], contacts._braking_law(draft)])
    stop = formulas.stop_time(*law.tolist())
    vehicle = draft.vehicle
    obstacles = []
    for _ in range(8):  # each through a path at some moment, at a constant speed
        at, gamma = float(rng.uniform(0.0, stop * 1.3)), float(rng.choice(angles))
        x, y, h, _ = _ego_pose(at, gamma, vehicle.wheelbase, np.array([*vehicle.start, 0.0]), law)
        moving, heading = float(rng.uniform(0.0, 15.0)), float(rng.uniform(-math.pi, math.pi))
        x += vehicle.middle * math.cos(h) - moving * math.cos(heading) * at + rng.normal(0, 2)
        y += vehicle.middle * math.sin(h) - moving * math.sin(heading) * at + rng.normal(0, 2)
        obstacles.append(Obstacle(kind="car", centre=(x, y), heading=heading, speed=moving))
    try:
        scenario = PlanScenario(
            speed=speed, occupants=1, obstacles=tuple(obstacles), steering_angles=angles,
            road=None, friction=math.inf, horizon=0.5 * stop,  # the slides run past the end
        )  # fmt: skip
    except InputError as error:
        assert "touches the vehicle at the start" in str(error)  # noqa: PT017
        return
    first = plan(scenario).to_dict()
    assert plan(scenario).to_dict() == first


def _numpy_order(ego, bodies):
    """The search's order of bodies as NumPy wrote it before it was compiled."""
    from escs.kernel.contact import _near_pass, fastest_points

    n = ego.horizon.size
    where = ego.start[:2] if ego.arcs else ego.knots[ego.offsets[:-1], 1:3].mean(axis=0)
    box, reach = bodies.box, ego.box
    dx = np.maximum(np.maximum(box[:, 0] - where[0], where[0] - box[:, 1]), 0.0)
    dy = np.maximum(np.maximum(box[:, 2] - where[1], where[1] - box[:, 3]), 0.0)
    order = np.argsort(np.hypot(dx, dy), kind="stable").astype(np.int64)
    speeds = np.empty(n)
    fastest_points(ego, speeds)
    grow = _near_pass(
        formulas.CONTACT_TIME_TOLERANCE, float(speeds.max()), float(bodies.bound.max())
    )
    apart = (
        (box[:, 0] - grow > reach[:, 1].max())
        | (box[:, 1] + grow < reach[:, 0].min())
        | (box[:, 2] - grow > reach[:, 3].max())
        | (box[:, 3] + grow < reach[:, 2].min())
    )
    return order[~apart[order]]


@pytest.mark.parametrize("seed", range(6))
def test_the_compiled_order_of_bodies_is_numpys(seed, monkeypatch):
    # escs.kernel.contact.search_order: nearest first, ties in the bodies' order, far
    # ones left out; for arcs, for trajectories and for the rounds after contacts.
    from escs.kernel import contact
    from escs.planning.trajectory import Trajectory

    rng = np.random.default_rng(seed)
    seen = []
    search = contact.moving_contacts

    def recorded(ego, bodies, skip, tolerance, budget, found, order, grid, windows):
        seen.append((ego, bodies, np.array(order)))
        search(ego, bodies, skip, tolerance, budget, found, order, grid, windows)

    monkeypatch.setattr(contact, "moving_contacts", recorded)
    movers = tuple(
        Obstacle(kind=str(kind), centre=(float(x), float(y)), heading=float(h), speed=float(v))
        for kind, x, y, h, v in zip(
            rng.choice(["car", "truck", "bicycle", "pedestrians"], 12),
            np.round(rng.uniform(8, 400, 12)), np.round(rng.uniform(-9, 9, 12)),
            rng.uniform(-3, 3, 12), rng.uniform(0, 12, 12), strict=True,
        )
    )  # fmt: skip
    t = np.linspace(0.0, 2.5, 26)
    swerve = Trajectory(
        time=t, x=-2.15 + 15.0 * t, y=0.5 * t**2, orientation=0.3 * t, velocity=15.0 - 2.0 * t
    )
    scenario = PlanScenario(
        speed=15.0, occupants=1, obstacles=movers, steering_angles=(-0.1, 0.0, 0.12),
        candidates=(swerve,), road=Road(left="barrier", right="barrier"),
    )  # fmt: skip
    plan(scenario)
    assert len(seen) >= 2  # the arcs, the trajectory, and the rounds after contacts
    for ego, bodies, order in seen:
        np.testing.assert_array_equal(order, _numpy_order(ego, bodies))


def test_what_a_scenario_keeps_is_never_written_and_plans_alike_in_threads():
    # A scenario keeps its search records (bodies, a trajectory's motion to rest) for its
    # later plans: planned again, in threads at once, or anew, it plans the same.
    import hashlib
    from concurrent.futures import ThreadPoolExecutor
    from dataclasses import replace

    from escs.planning.planner import expanded

    rng = np.random.default_rng(21)
    movers = tuple(
        Obstacle(kind="car", centre=(float(x), float(y)), heading=math.pi, speed=float(v))
        for x, y, v in zip(
            rng.uniform(15, 60, 6),
            rng.choice([0.0, 3.5, 7.0], 6),
            rng.uniform(0, 12, 6),
            strict=True,
        )
    )
    base = PlanScenario(
        speed=20.0, occupants=1, obstacles=movers, steering_angles=(-0.1, 0.0, 0.1),
        road=Road(lanes=4), lane=1, maneuvers="all",
    )  # fmt: skip
    scenario = expanded(base)  # arcs among movers and lane changes together

    def kept():
        return {
            key: hashlib.sha256(
                b"".join(a.tobytes() for a in value if isinstance(a, np.ndarray))
            ).hexdigest()
            for key, value in scenario._cache.items()
            if isinstance(value, tuple)
        }

    first = plan(scenario).to_dict()
    before = kept()
    assert "trajectories" in before
    assert sum(isinstance(key, tuple) and key[0] == "bodies" for key in before) >= 2
    with ThreadPoolExecutor(4) as pool:
        for result in pool.map(lambda _: plan(scenario).to_dict(), range(8)):
            assert result == first
    assert kept() == before
    assert plan(replace(scenario)).to_dict() == first


def test_the_search_bodies_of_every_horizon_share_their_parts():
    # A body's outline and recorded knots are read once for every horizon; a body moving
    # at a constant velocity is placed at each horizon as Obstacle.knots places it.
    recorded = Obstacle(
        kind="car", trajectory=((0.0, 30.0, 3.5, math.pi), (1.0, 22.0, 3.5, -math.pi + 0.1))
    )
    bodies = (
        Obstacle(kind="car", centre=(40.0, 0.0), heading=math.pi, speed=7.3),
        Obstacle(kind="barrier", centre=(25.0, -3.0), length=1.0, width=2.0),
        recorded,
        Obstacle(kind="bicycle", centre=(18.0, 5.0), heading=-1.2, speed=4.1),
    )
    scenario = PlanScenario(
        speed=15.0, occupants=1, obstacles=bodies, steering_angles=(0.0,), clearance=0.1
    )
    for horizon in (0.3, 2.0, 7.25):
        searched = contacts._search_bodies(scenario, None, horizon)
        knots = [o.knots(horizon) for o in scenario.bodies]
        assert np.array_equal(searched.knots, np.concatenate(knots))
        assert searched.offsets.tolist() == np.cumsum([0] + [len(k) for k in knots]).tolist()
    some = np.array([0, 3])
    first, later = (contacts._search_bodies(scenario, some, h) for h in (1.0, 4.0))
    assert first.outlines is later.outlines  # one reading for both horizons
    assert np.array_equal(first.knots[1], bodies[0].knots(1.0)[1])
    assert np.array_equal(later.knots[3], bodies[3].knots(4.0)[1])
    # Whole recordings, nothing to place at a horizon: one record for every horizon.
    recorded_only = PlanScenario(
        speed=15.0, occupants=1, obstacles=bodies[1:3], steering_angles=(0.0,)
    )
    whole = [contacts._search_bodies(recorded_only, None, h, whole=True) for h in (1.0, 4.0)]
    assert whole[0] is whole[1]
    assert contacts._search_bodies(scenario, None, 1.0, whole=True) is not (
        contacts._search_bodies(scenario, None, 4.0, whole=True)
    )
