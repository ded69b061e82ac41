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
    (box,) = contacts._arc_boxes(np.array([gamma]), wheelbase, start, stop, reach)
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


def _unbounded(gammas, wheelbase, start, stop, reach):
    return np.tile([-np.inf, np.inf, -np.inf, np.inf], (len(gammas), 1))


KINDS = ["car", "truck", "bicycle", "pedestrians", "barrier", "unknown"]
BODY = st.tuples(
    st.sampled_from(KINDS),
    st.floats(-60.0, 120.0),
    st.floats(-40.0, 40.0),
    st.floats(-math.pi, math.pi),
    st.floats(0.0, 20.0),
)


@settings(
    max_examples=int(os.environ.get("ESCS_FUZZ_EXAMPLES", "40")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    speed=st.floats(3.0, 35.0),
    bodies=st.lists(BODY, min_size=1, max_size=6),
    angles=st.lists(st.floats(-0.1745, 0.1745), min_size=1, max_size=9, unique=True),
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

    def counted(scenario, ego, bodies, skip=None, budget=None):
        budget = np.array([MAX_STEPS], dtype=np.int64) if budget is None else budget
        before = int(budget[0])
        found = search(scenario, ego, bodies, skip, budget)
        steps.append(before - int(budget[0]))
        return found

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


def test_the_order_of_the_bodies_never_decides_a_pass_within_the_resolution():
    # Found by a review: a pass closer than the search's resolution counts as a contact
    # while the gap is still positive (5 um here), and a box test cut at the candidate's
    # earliest contact so far dropped it when another body had been searched first.
    from escs.kernel.contact import Bodies, Ego, Found, moving_contacts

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
    firsts = []
    for order in ([0, 1], [1, 0]):
        found = Found(
            np.empty(2), np.empty(2, dtype=np.int64), np.empty((2, 2)), np.empty((2, 2)),
            np.empty((2, 3)), np.empty(2), np.empty((2, 2)), np.empty((2, 3)),
        )  # fmt: skip
        moving_contacts(
            ego, bodies, np.zeros((2, 2), dtype=np.bool_), formulas.CONTACT_TIME_TOLERANCE,
            np.array([10**8]), found, np.array(order),
        )  # fmt: skip
        firsts.append([(float(t), int(b)) for t, b in zip(found.time, found.body, strict=True)])
    assert firsts[0] == firsts[1]
    assert firsts[0][1] == (0.5, 0)  # the pass within the resolution, at 0.5 s, is first
