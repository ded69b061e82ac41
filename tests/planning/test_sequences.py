"""Every contact until rest: impulses, the motion after them, sequences, standstill."""

import dataclasses
import io
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from brute import gaps, polygons
from escs import InputError, Obstacle, PlanScenario, Road, plan
from escs.cli import main
from escs.kernel import formulas as f
from escs.kernel.after import run_out
from escs.parameters import PAPER, ROAD_USERS
from escs.planning.planner import figure_1_scenario
from escs.planning.sequences import _grip_law
from escs.planning.trajectory import Trajectory

VEHICLE = PAPER.vehicle
CENTRE_X = VEHICLE.start[0] + VEHICLE.middle  # the vehicle's centre at the start
LIMITS = np.array([1_000, 2_000_000])
HALF = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [VEHICLE.length / 2, VEHICLE.width / 2]


def _walled(**kwargs):
    """Figure 1 with walls along both edges of the road."""
    kwargs.setdefault("friction", math.inf)
    return dataclasses.replace(
        figure_1_scenario(), road=Road(left="barrier", right="barrier"), **kwargs
    )


def _at(result, degrees):
    (candidate,) = [
        c
        for c in result.candidates
        if c.steering_angle is not None and abs(math.degrees(c.steering_angle) - degrees) < 1e-9
    ]
    return candidate


# --- the motion after an impulse -------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(
    vx=st.floats(-30, 30),
    vy=st.floats(-30, 30),
    heading=st.floats(-3.0, 3.0),
    friction=st.sampled_from([0.3, 0.7, 1.0, math.inf]),
    horizon=st.floats(0.0, 20.0),
)
def test_the_motion_after_an_impulse_slides_straight_to_rest(vx, vy, heading, friction, horizon):
    scenario = figure_1_scenario(friction=friction)
    law = _grip_law(scenario)
    start = np.array([[0.7, 3.0, -1.0, heading]])
    knots, offsets = run_out(start, np.array([[vx, vy]]), law, 0.05, horizon, LIMITS)
    assert offsets.tolist() == [0, len(knots)]
    assert len(knots) >= 2
    speed = math.hypot(vx, vy)
    moving = speed if speed > f.STANDSTILL_SPEED else 0.0  # slower stands
    assert knots[0].tolist() == pytest.approx([0.7, 3.0, -1.0, heading, moving])
    assert np.all(np.diff(knots[:, 0]) > 0)
    assert np.all(knots[:, 3] == heading)  # rotation is not modelled
    assert np.all(np.diff(knots[:, 4]) <= 1e-12)  # it only slows
    assert knots[-1, 4] == 0.0
    moved = knots[:, 1:3] - [3.0, -1.0]
    if speed > 0:  # along the velocity after the impulse, never back
        cross = moved[:, 0] * vy - moved[:, 1] * vx
        assert np.all(np.abs(cross) <= 1e-9 * speed * (1 + np.abs(moved).max()))
        assert np.all(moved @ [vx, vy] >= -1e-12)
    # As far as the braking law stops from that speed, with the grip's deceleration.
    longitudinal = scenario.parameters.longitudinal
    cap = min(longitudinal.max_deceleration, friction * f.STANDARD_GRAVITY)
    if speed > f.STANDSTILL_SPEED:
        far = f.braking(
            speed, 1.0, scenario.mass, longitudinal.force, longitudinal.drag_coefficient,
            longitudinal.gain, cap,
        )[3]  # fmt: skip
        assert math.hypot(*moved[-1]) == pytest.approx(far, rel=1e-6, abs=1e-5)  # to 1 mm/s
    rest = int(np.argmax(knots[:, 4] == 0.0))
    if horizon > knots[rest, 0]:  # then it stands there until the horizon
        assert knots[-1, 0] >= horizon
        assert (knots[rest:, 1:3] == knots[rest, 1:3]).all()
        assert (knots[rest:, 4] == 0.0).all()


def test_a_long_slide_takes_a_longer_step_and_too_many_samples_none():
    law = _grip_law(figure_1_scenario(friction=0.05))
    start = np.zeros((2, 4))
    velocity = np.array([[60.0, 0.0], [0.0, 1.0]])
    knots, offsets = run_out(start, velocity, law, 0.05, 0.0, np.array([100, 1_000]))
    assert np.diff(offsets).tolist()[0] <= 100
    assert knots[offsets[1] - 1, 4] == 0.0
    nothing, _ = run_out(start, velocity, law, 0.05, 0.0, np.array([100, 50]))
    assert nothing.shape == (0, 5)


def test_the_grip_caps_the_braking_after_an_impact():
    law = _grip_law(figure_1_scenario(friction=0.3))
    assert law[3] == pytest.approx(0.3 * f.STANDARD_GRAVITY)
    assert _grip_law(figure_1_scenario(friction=math.inf))[3] == (
        PAPER.longitudinal.max_deceleration
    )


# --- a graze, then the barrier ---------------------------------------------------------


def test_a_graze_is_followed_to_the_barrier_behind_it():
    first = plan(_walled(contacts="first"))
    assert first.chosen_candidate.name == "-2.00 deg"  # the graze looks cheap alone
    graze = first.chosen_candidate
    assert graze.contact_kind == "road_boundary"
    assert graze.closing_speed == pytest.approx(2.09, abs=0.01)
    for restitution, friction in ((0.0, 0.0), (0.0, 0.6), (0.4, 0.6)):
        result = plan(_walled(restitution=restitution, contact_friction=friction))
        candidate = _at(result, -2.0)
        kinds = [c.kind for c in candidate.contacts]
        assert kinds == ["road_boundary", "barrier"]
        wall, barrier = candidate.contacts
        assert wall.cost == pytest.approx(graze.cost)  # the first contact is unchanged
        assert barrier.time > wall.time
        # The impulse takes at most friction (1 + e) v_n of the tangential speed.
        lost = friction * (1 + restitution) * wall.closing_speed
        assert barrier.impact_speed <= wall.impact_speed + 1e-9
        assert barrier.impact_speed >= wall.impact_speed * 0.97 - lost - 0.5
        assert 15.0 <= barrier.impact_speed <= 17.3
        assert candidate.cost == pytest.approx(wall.cost + barrier.cost)
        assert candidate.cost > 100 * graze.cost  # the barrier behind the graze dominates
        assert candidate.worst_off == max(wall.worst_off, barrier.worst_off)
        assert result.chosen_candidate.name != "-2.00 deg"


def test_without_friction_or_restitution_a_graze_keeps_its_tangential_speed():
    result = plan(_walled(restitution=0.0, contact_friction=0.0))
    wall, barrier = _at(result, -2.0).contacts
    heading = math.tan(math.radians(-2.0)) / VEHICLE.wheelbase * wall.path_length
    # Along the wall (the x axis) the speed stays; braking slows it 1.3 m later.
    along = wall.impact_speed * math.cos(heading)
    assert barrier.impact_speed < along
    assert barrier.impact_speed == pytest.approx(along, abs=0.6)


# --- what hits the stopped vehicle -----------------------------------------------------


def _behind(**kwargs):
    car = Obstacle(kind="car", centre=(CENTRE_X - 25.0, 0.0), heading=0.0, speed=15.0)
    return PlanScenario(
        speed=20.0, occupants=1, obstacles=(car,), steering_angles=(0.0,), road=Road(),
        friction=math.inf, **kwargs,
    )  # fmt: skip


def test_a_car_that_runs_into_the_stopped_vehicle_is_a_contact():
    scenario = _behind()
    (candidate,) = plan(scenario).candidates
    (contact,) = candidate.contacts
    assert candidate.outcome == "contact"
    assert contact.kind == "car"
    # Independent kinematics: the car's front reaches the standing vehicle's rear.
    stop = candidate.stop_length
    rear = CENTRE_X + stop - VEHICLE.length / 2
    front = CENTRE_X - 25.0 + ROAD_USERS["car"].length / 2
    assert scenario.stop_time < contact.time
    assert contact.time == pytest.approx((rear - front) / 15.0, abs=1e-5)
    assert contact.impact_speed == pytest.approx(0.0, abs=1e-3)
    assert contact.closing_speed == pytest.approx(15.0, abs=1e-3)
    # Both vehicles' occupants, costed by escs's formulas at a 15 m/s closing speed.
    car = ROAD_USERS["car"]
    universe = PAPER.deformation_universe
    ego, other, *_ = f.two_vehicle_crash(
        15.0, scenario.mass, PAPER.crash.stiffness, car.mass, car.stiffness, 0.0
    )
    exchange = f.exchanged_segment(False, True)
    expected = f.fuzzy_cost(ego, 1, universe.peaks, universe.spacing, True, exchange)[6]
    expected += f.fuzzy_cost(other, car.people, universe.peaks, universe.spacing, True, exchange)[
        6
    ]
    assert contact.cost == pytest.approx(expected, rel=1e-3)
    assert contact.people == 1 + car.people
    first = plan(dataclasses.replace(scenario, contacts="first")).candidates[0]
    assert (first.outcome, first.cost) == ("stops", 0.0)


def test_the_horizon_ends_the_search():
    scenario = _behind()
    hit = plan(scenario).candidates[0].contacts[0].time
    early = plan(dataclasses.replace(scenario, horizon=hit - 0.01)).candidates[0]
    assert early.outcome == "stops"
    assert plan(dataclasses.replace(scenario, horizon=hit + 0.01)).candidates[0].contacts
    # By default it covers the car until it has passed every place the vehicle reaches.
    assert scenario.end > hit
    with pytest.raises(InputError, match="horizon"):
        dataclasses.replace(scenario, horizon=-1.0)
    with pytest.raises(InputError, match="horizon"):
        dataclasses.replace(scenario, horizon=1e4)


def test_a_vehicle_stopped_in_the_oncoming_lane_is_hit_by_the_truck():
    scenario = PlanScenario(
        speed=14.0,
        occupants=1,
        obstacles=(
            Obstacle(kind="barrier", x=12.0, depth=0.5, y_min=-1.75, y_max=1.75),
            Obstacle(kind="truck", centre=(60.0, 3.5), heading=math.pi, speed=15.0),
        ),
        steering_angles=(0.0, math.radians(3.0)),
        road=Road(),
        friction=math.inf,
    )
    straight, left = plan(scenario).candidates
    assert [c.kind for c in left.contacts] == ["barrier", "truck"]
    truck = left.contacts[1]
    assert truck.impact_speed == pytest.approx(0.0, abs=1e-3)  # it stands when hit
    assert truck.closing_speed == pytest.approx(15.0, rel=0.05)
    assert left.cost > 10 * straight.cost
    first = plan(dataclasses.replace(scenario, contacts="first")).candidates[1]
    assert [c.kind for c in first.contacts] == ["barrier"]


# --- sequences held to brute force -----------------------------------------------------


def _random_scenario(rng):
    bodies = [
        Obstacle(kind="barrier", x=float(rng.uniform(8, 20)), depth=0.5, y_min=-2.5, y_max=0.2),
        Obstacle(
            kind="car",
            centre=(float(rng.uniform(12, 30)), float(rng.uniform(-3, 5))),
            heading=float(rng.uniform(-math.pi, math.pi)),
            speed=float(rng.choice([0.0, rng.uniform(0, 10)])),
        ),
        Obstacle(
            kind="pedestrians",
            centre=(float(rng.uniform(6, 25)), float(rng.uniform(-2, 4))),
            heading=float(rng.uniform(-math.pi, math.pi)),
            count=1,
        ),
        Obstacle(
            kind="car",
            centre=(float(rng.uniform(-30, -15)), float(rng.uniform(-1, 1))),
            heading=0.0,
            speed=float(rng.uniform(10, 20)),
        ),  # from behind
    ]
    kept = []
    for body in bodies:
        try:
            PlanScenario(speed=15.0, occupants=1, obstacles=(*kept, body), road=Road())
        except InputError:
            continue
        kept.append(body)
    return PlanScenario(
        speed=float(rng.uniform(8, 20)),
        occupants=1,
        obstacles=tuple(kept),
        steering_angles=tuple(np.radians(np.arange(-10.0, 10.1, 2.5))),
        road=Road(left="barrier", right="barrier"),
        friction=math.inf,
        restitution=float(rng.choice([0.0, 0.3])),
        contact_friction=float(rng.choice([0.0, 0.6])),
    )


def _body_index(scenario, contact):
    """The body a contact names (the road walls by the side of the point)."""
    if contact.obstacle is not None:
        return contact.obstacle
    walls = range(len(scenario.obstacles), len(scenario.bodies))
    return min(walls, key=lambda k: abs(np.mean(scenario.bodies[k].box[2:]) - contact.point[1]))


def _brute_touches(scenario, knots, excluded, start, end, step=2e-4):
    """First sampled time in ``(start, end]`` the vehicle touches each body not excluded."""
    times = np.arange(start + 1e-5, end, step)
    if not times.size:
        return {}
    x, y, h = (np.interp(times, knots[:, 0], knots[:, k]) for k in (1, 2, 3))
    ego = polygons(HALF, x, y, h)
    out = {}
    for k, body in enumerate(scenario.bodies):
        if k in excluded:
            continue
        poses = body.knots(max(end, 1.0))
        there = np.ones(times.size, dtype=bool)
        if len(poses) > 1:
            there = (times >= poses[0, 0]) & (times <= poses[-1, 0])
        place = [np.interp(times, poses[:, 0], poses[:, j]) for j in (1, 2, 3)]
        touching = (gaps(ego, polygons(body.local_outline(), *place)) <= 0.0) & there
        if touching.any():
            out[k] = float(times[np.argmax(touching)])
    return out


@pytest.mark.parametrize("seed", range(12))
def test_sequences_never_miss_a_contact(seed):
    scenario = _random_scenario(np.random.default_rng(seed))
    result = plan(scenario)
    for candidate, after in zip(result.candidates, result.after, strict=True):
        contacts = candidate.contacts
        if after is None or not contacts:
            continue
        excluded = {_body_index(scenario, contacts[0])}
        times = [c.time for c in contacts]
        assert times == sorted(times)
        for k, contact in enumerate(contacts[1:], start=1):
            firsts = _brute_touches(scenario, after, excluded, times[k - 1], contact.time + 1e-3)
            body = _body_index(scenario, contact)
            # Nothing not yet hit is touched before escs's next contact, and that one is.
            assert all(t >= contact.time - 1e-4 for t in firsts.values()), (k, firsts)
            assert body in firsts or contact.kind == "road_boundary"
            excluded.add(body)
        # After the last contact nothing more is touched.
        end = float(after[-1, 0])
        assert not _brute_touches(scenario, after, excluded, times[-1], min(end, times[-1] + 4))


# --- the paper, first contacts and the output ------------------------------------------


def test_the_paper_is_unchanged():
    from escs.planning.scenario_file import load_scenario

    paper = load_scenario("examples/figure-1-paper.toml")
    every, first = plan(paper), plan(dataclasses.replace(paper, contacts="first"))
    assert [c.cost for c in every.candidates] == [c.cost for c in first.candidates]
    assert [round(c.cost, 1) for c in every.candidates] == [389.8, 476.4]
    # A frontal plastic crash into the rigid barrier ends the motion.
    assert every.after[0][0, 4] == 0.0
    assert np.all(every.after[0][:, 1:3] == every.after[0][0, 1:3])


def test_json_lists_every_contact_and_the_table_counts_them(tmp_path):
    out = io.StringIO()
    path = tmp_path / "walled.toml"
    path.write_text(
        "\n".join(
            [
                'name = "walled"',
                "[vehicle]",
                "speed = 20.0",
                "occupants = 2",
                "[road]",
                'left = "barrier"',
                'right = "barrier"',
                "[planner]",
                'friction = "unlimited"',
                "[[obstacles]]",
                'kind = "barrier"',
                "x = 10.0",
                "lane = 0",
                "[[obstacles]]",
                'kind = "pedestrians"',
                "count = 2",
                "x = 10.0",
                "lane = 1",
            ]
        )
    )
    assert main(["plan", str(path), "--json"], stdout=out) == 0
    data = json.loads(out.getvalue())
    row = next(r for r in data["candidates"] if r["name"] == "-2.00 deg")
    assert [c["kind"] for c in row["contacts"]] == ["road_boundary", "barrier"]
    assert row["contact"] == row["contacts"][0]
    assert row["cost"] == pytest.approx(sum(c["cost"] for c in row["contacts"]))
    # The trajectory is the predicted one, the plan beside it.
    assert row["trajectory"]["x"][-1] < row["planned"]["x"][-1]
    out = io.StringIO()
    assert main(["plan", str(path)], stdout=out) == 0
    table = out.getvalue()
    assert "contacts" in table.splitlines()[4]
    line = next(s for s in table.splitlines() if s.split()[1:2] == ["-2.00"])
    assert "road boundary" in line
    assert " 2 " in line
    path.write_text(path.read_text().replace("[planner]", '[planner]\ncontacts = "first"'))
    out = io.StringIO()
    assert main(["plan", str(path), "--json"], stdout=out) == 0
    row = next(r for r in json.loads(out.getvalue())["candidates"] if r["name"] == "-2.00 deg")
    assert [c["kind"] for c in row["contacts"]] == ["road_boundary"]


@pytest.mark.parametrize(
    ("line", "rule"),
    [
        ('contacts = "sometimes"', "contacts"),
        ("horizon = -1.0", "horizon"),
        ("horizon = 1e9", "horizon"),
        ("contact_friction = -0.1", "contact_friction"),
        ("contact_friction = 3.0", "contact_friction"),
    ],
)
def test_bad_contact_options_exit_2(tmp_path, capsys, line, rule):
    path = tmp_path / "bad.toml"
    path.write_text(f"[vehicle]\nspeed = 20.0\noccupants = 1\n[planner]\n{line}\n")
    assert main(["plan", str(path)], stdout=io.StringIO()) == 2
    err = capsys.readouterr().err
    assert rule in err, err
    assert err.count("\n") == 1, err


def test_a_face_to_face_contact_touches_at_the_middle_of_the_shared_segment():
    wall = Obstacle(kind="barrier", outline=((15.0, -8.0), (15.5, -8.0), (15.5, 8.0), (15.0, 8.0)))
    straight = Trajectory(
        time=[0, 1], x=[CENTRE_X, CENTRE_X + 20.0], y=[0, 0], orientation=[0, 0], velocity=[20, 20]
    )
    scenario = PlanScenario(
        speed=20.0, occupants=1, obstacles=(wall,), candidates=(straight,), road=None,
        severity="harm", friction=math.inf,
    )  # fmt: skip
    (candidate,) = plan(scenario).candidates
    x, y = candidate.contact_point
    assert x == pytest.approx(15.0, abs=1e-3)
    assert y == pytest.approx(0.0, abs=1e-9)  # on both bodies, not a corner of the wall
    # The harm model bins it as a frontal impact on the vehicle.
    expected = f.occupant_harm(candidate.delta_v[0], 0)
    assert candidate.cost == pytest.approx(expected)


def test_a_commonroad_solution_of_the_motion_through_contacts_reads_back(tmp_path):
    pytest.importorskip("commonroad")
    import warnings

    example = "examples/commonroad/USA_Lanker-1_1_T-1.xml"
    solution = tmp_path / "solution.xml"
    out = io.StringIO()
    assert main(["plan", example, "--json", "--write-solution", str(solution)], stdout=out) == 0
    data = json.loads(out.getvalue())
    chosen = data["decision"]
    assert chosen["contacts"]  # stopped, it is run into by a recorded car
    assert "planned" in chosen  # so the motion escs predicts is not the plan
    predicted = chosen["trajectory"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from commonroad.common.solution import CommonRoadSolutionReader

    states = CommonRoadSolutionReader.open(str(solution)).planning_problem_solutions[0]
    states = states.trajectory.state_list
    dt = data["scenario"]["dt"]
    on_grid = [k for k, t in enumerate(predicted["time"]) if abs(t / dt - round(t / dt)) < 1e-6]
    assert len(states) == len(on_grid)
    for state, k in zip(states, on_grid, strict=True):
        assert state.position[0] == pytest.approx(predicted["x"][k], abs=1e-3)
        assert state.position[1] == pytest.approx(predicted["y"][k], abs=1e-3)
        assert state.velocity == pytest.approx(predicted["velocity"][k], abs=1e-3)
    # After the first contact it moves as the impulse pushed it, not as planned.
    hit = chosen["contacts"][0]["time"]
    after = [k for k in on_grid if predicted["time"][k] > hit + 0.2]
    planned = chosen["planned"]
    assert any(
        abs(predicted["x"][k] - planned["x"][min(k, len(planned["x"]) - 1)]) > 1e-3 for k in after
    )


def test_a_hit_near_a_corner_on_the_side_is_binned_by_the_impulse():
    from escs.planning.scenario_file import load_scenario

    scenario = dataclasses.replace(load_scenario("examples/gap.toml"), severity="harm")
    candidate = plan(scenario).candidates[0]  # -10 deg: its front corner meets the side wall
    first = candidate.contacts[0]
    assert first.kind == "barrier"
    # The corner lies within 45 degrees of the heading seen from the centre, but the
    # impulse is across the side: the side's coefficient, not the front's.
    side = scenario.occupants * f.occupant_harm(first.delta_v[0], 1)
    assert first.cost == pytest.approx(side)
    assert first.cost > scenario.occupants * f.occupant_harm(first.delta_v[0], 0)


# --- found by review: the joint of flush boxes, and the searches past the end ----------


def test_a_wall_of_flush_boxes_is_grazed_like_one_wall():
    xs = np.arange(-4.0, 80.0, 2.0)
    boxes = tuple(
        Obstacle(kind="barrier", x=float(x), depth=2.0, y_min=-3.0, y_max=-1.75) for x in xs
    )
    outlines = tuple(
        Obstacle(kind="barrier", outline=((x, -3.0), (x + 2, -3.0), (x + 2, -1.75), (x, -1.75)))
        for x in map(float, xs)
    )
    results = []
    for bodies in (boxes, outlines):
        scenario = PlanScenario(
            speed=20.0, occupants=2, obstacles=bodies, steering_angles=(math.radians(-3.0),),
            road=None, friction=math.inf,
        )  # fmt: skip
        result = plan(scenario)
        results.append((result.candidates[0], result.after[0]))
    (box, box_after), (outline, outline_after) = results
    # One graze each: the corner sliding onto the next box's flush face is no crash.
    assert [c.closing_speed for c in box.contacts] == pytest.approx([2.49], abs=0.01)
    assert box.cost == pytest.approx(outline.cost)
    assert box_after[-1, 1] == pytest.approx(outline_after[-1, 1], abs=0.05)  # same rest


def test_after_the_horizon_a_sliding_vehicle_still_meets_a_recorded_car():
    base = PlanScenario(
        speed=20.0, occupants=1, obstacles=(), steering_angles=(math.radians(-2.0),),
        road=Road(left="barrier", right="barrier"), friction=0.2,
    )  # fmt: skip
    after = plan(base).after[0]
    x, y = (float(np.interp(6.0, after[:, 0], after[:, k])) for k in (1, 2))
    # Parked far off until 5.5 s, then fast into the sliding vehicle's way.
    car = Obstacle(
        kind="car",
        trajectory=(
            (0.0, x + 1.0, 12.0, -math.pi / 2),
            (5.5, x + 1.0, 12.0, -math.pi / 2),
            (6.0, x + 1.0, y + 0.5, -math.pi / 2),
            (10.0, x + 1.0, y + 0.5, -math.pi / 2),
        ),
    )
    for horizon in (None, 5.0):  # the vehicle slides to rest past a horizon of 5 s
        scenario = dataclasses.replace(base, obstacles=(car,), horizon=horizon)
        kinds = [c.kind for c in plan(scenario).candidates[0].contacts]
        assert kinds == ["road_boundary", "car"], horizon


def test_a_pushed_vehicle_meets_a_slow_car_beyond_the_default_end():
    truck = Obstacle(kind="truck", centre=(CENTRE_X - 40.0, 0.0), heading=0.0, speed=20.0)
    slow = Obstacle(kind="car", centre=(CENTRE_X + 30.0, 0.0), heading=0.0, speed=0.5)
    scenario = PlanScenario(
        speed=10.0, occupants=1, obstacles=(truck, slow), steering_angles=(0.0,), road=None,
        friction=math.inf,
    )  # fmt: skip
    (candidate,) = plan(scenario).candidates
    assert [c.kind for c in candidate.contacts] == ["truck", "car"]
    assert candidate.contacts[1].time > scenario.end  # pushed on past the end, followed


def test_a_stand_ends_at_the_horizon():
    law = _grip_law(figure_1_scenario())
    knots, _ = run_out(np.array([[1.0, 0, 0, 0]]), np.zeros((1, 2)), law, 0.05, 1.01, LIMITS)
    assert knots[:, 0].tolist() == [1.0, 1.01]
