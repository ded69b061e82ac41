"""Real roads: moving road users, two-vehicle crashes, oblique impacts, grip, road edges."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from brute import assert_never_later, darting, first_touch
from brute import polygons as _polygons
from escs import InputError, Obstacle, PlanScenario, Road, plan
from escs.kernel import formulas as f
from escs.parameters import PAPER
from escs.planning.scenario_file import parse_scenario

VEHICLE = PAPER.vehicle
LAW = PAPER.longitudinal


def _scenario(obstacles, speed=20.0, occupants=1, angles=None, **kwargs):
    return PlanScenario(
        speed=speed,
        occupants=occupants,
        obstacles=tuple(obstacles),
        steering_angles=tuple(np.radians(np.arange(-10, 10.01, 2.5)))
        if angles is None
        else angles,
        friction=kwargs.pop("friction", math.inf),
        **kwargs,
    )


# --- brute force, written independently of escs.kernel.contact -------------------------


def _gap(a, b):
    """Separating-axis gap of two convex counter-clockwise polygons."""
    best = -np.inf
    for p, q in ((a, b), (b, a)):
        edges = np.roll(p, -1, axis=0) - p
        normals = np.stack([edges[:, 1], -edges[:, 0]], -1)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        gaps = (q @ normals.T).min(axis=0) - np.einsum("ij,ij->i", p, normals)
        best = max(best, gaps.max())
    return best


def _law(scenario):
    rate, saturated, linear, _ = f.braking_regime(
        scenario.mass, LAW.force, LAW.drag_coefficient, LAW.gain, LAW.max_deceleration
    )
    return (scenario.mass, LAW.force, LAW.drag_coefficient, LAW.max_deceleration, rate,
            saturated, linear)  # fmt: skip


def _brute_first(scenario, gamma, obstacle, step=1e-4, window=None):
    """First sampled time at which the two overlap, ``inf`` if none.

    Overlap with the obstacle grown by the scenario's clearance.
    """
    from escs.kernel.compiled import braking_at_times

    law = _law(scenario)
    horizon = f.stop_time(scenario.speed, *law)
    times = np.arange(*(window or (0.0, horizon)), step)
    ds = np.empty(times.size)
    braking_at_times(scenario.speed, times, np.array(law), ds, np.empty(times.size))
    kappa = math.tan(gamma) / VEHICLE.wheelbase
    h = kappa * ds
    if kappa == 0.0:
        x, y = ds, np.zeros_like(ds)
    else:
        x, y = np.sin(h) / kappa, (1 - np.cos(h)) / kappa
    x0, y0 = VEHICLE.start
    body = np.array(
        [[-VEHICLE.rear_overhang, -VEHICLE.width / 2], [VEHICLE.front, -VEHICLE.width / 2],
         [VEHICLE.front, VEHICLE.width / 2], [-VEHICLE.rear_overhang, VEHICLE.width / 2]]
    )  # fmt: skip
    ego = _polygons(body, x0 + x, y0 + y, h)
    return first_touch(ego, obstacle, times, horizon, scenario.clearance)


def _random_users(rng, n):
    users = []
    for _ in range(n):
        kind = rng.choice(["car", "truck", "bicycle", "pedestrians", "motorcycle"])
        heading = rng.uniform(-math.pi, math.pi)
        users.append(
            Obstacle(
                kind=str(kind),
                centre=(rng.uniform(6, 35), rng.uniform(-9, 9)),
                heading=heading,
                speed=rng.uniform(0, 14),
                count=1,
            )
        )
    return users


@pytest.mark.parametrize("seed", range(3))
def test_first_contacts_never_miss_what_brute_force_at_0_1_ms_finds(seed):
    rng = np.random.default_rng(seed)
    users = []
    while len(users) < 6:  # clear of the vehicle at the start
        candidate = _random_users(rng, 1)[0]
        try:
            _scenario([candidate])
        except InputError:
            continue
        users.append(candidate)
    angles = tuple(np.radians([-10.0, -4.0, 0.0, 3.0, 10.0]))
    result = plan(_scenario(users, angles=angles))
    for candidate in result.candidates:
        firsts = [_brute_first(result.scenario, candidate.steering_angle, o) for o in users]
        # A real contact: brute force finds it within one sample after.
        assert_never_later(candidate, firsts, slack=1e-4 + 1e-6)


def test_a_large_clearance_never_lets_the_search_step_over_an_earlier_contact():
    # Found by a review: the search compared face gaps with the clearance while its
    # steps only kept the Euclidean distance above it, so turning faces closed the gap
    # faster than the steps allowed, and the first contact (with the second car, at
    # 0.111 s) came out at 0.267 s with the first car.
    cars = [
        Obstacle(kind="car", centre=(27.96, 0.0), heading=0.3),
        Obstacle(kind="car", centre=(20.0, 23.0), heading=0.05),
    ]
    scenario = _scenario(cars, angles=(math.radians(5.0),), clearance=20.0, contacts="first")
    candidate = plan(scenario).candidates[0]
    firsts = [_brute_first(scenario, candidate.steering_angle, o) for o in cars]
    assert candidate.obstacle == int(np.argmin(firsts))
    assert_never_later(candidate, firsts, slack=1e-4 + 1e-6)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("clearance", [0.4, 3.0, 12.0])
def test_turning_bodies_within_a_clearance_are_found_as_brute_force_finds_them(seed, clearance):
    rng = np.random.default_rng(300 + seed)
    users = []
    while len(users) < 4:
        candidate = darting(rng, kind=str(rng.choice(["car", "truck", "bicycle"])))
        try:
            _scenario([candidate], clearance=clearance)
        except InputError:
            continue
        users.append(candidate)
    angles = tuple(np.radians([-10.0, -3.0, 0.0, 4.0, 10.0]))
    result = plan(_scenario(users, angles=angles, clearance=clearance, contacts="first"))
    for candidate in result.candidates:
        firsts = [_brute_first(result.scenario, candidate.steering_angle, o) for o in users]
        # A grown body's corners swing fast: the pass within the search's resolution of
        # touching (the closing-rate bound times 1 us) is a few microseconds before it.
        assert_never_later(candidate, firsts, slack=1e-4 + 1e-5)


# Seed 3 caught a search that stepped past a body's segment end.
@pytest.mark.parametrize("seed", range(4))
def test_bodies_that_change_velocity_at_their_knots_are_never_missed(seed):
    # The search steps by a body's velocity on its segment until that segment ends: a body
    # that crawls, then darts at the path, is found as brute force finds it.
    rng = np.random.default_rng(100 + seed)
    users = []
    while len(users) < 6:
        candidate = darting(rng, kind=str(rng.choice(["car", "bicycle", "pedestrians"])))
        try:
            _scenario([candidate])
        except InputError:
            continue
        users.append(candidate)
    angles = tuple(np.radians([-10.0, -5.0, -2.0, 0.0, 2.0, 5.0, 10.0]))
    result = plan(_scenario(users, angles=angles))
    hits = 0
    for candidate in result.candidates:
        firsts = [_brute_first(result.scenario, candidate.steering_angle, o) for o in users]
        assert_never_later(candidate, firsts, slack=1e-4 + 1e-6)
        hits += candidate.outcome == "contact"
    assert hits  # the scenes do test contacts


def test_a_graze_shorter_than_a_tenth_of_a_millisecond_is_found():
    # A fast car leaves to the left; its rear-right corner clips the vehicle's front-left
    # corner by 3 mm: the overlap lasts 3 mm / 60 m/s = 50 us.
    scenario = _scenario([], angles=(0.0,))
    t_pass, speed, clip = 0.25, 60.0, 0.003
    front = VEHICLE.start[0] + VEHICLE.front + f.braking_at_time(20.0, t_pass, *_law(scenario))[0]
    x = front + 0.5  # its right face (x - 0.5) meets the vehicle's front at t_pass
    y = VEHICLE.width / 2 + 0.5 - clip  # its rear face is 3 mm inside the vehicle's left side
    car = Obstacle(
        kind="car",
        trajectory=(
            (0.0, x, y - speed * t_pass, math.pi / 2),
            (1.0, x, y + speed * (1 - t_pass), math.pi / 2),
        ),
        length=1.0,
        width=1.0,
    )  # fmt: skip
    result = plan(_scenario([car], angles=(0.0,)))
    (candidate,) = result.candidates
    assert candidate.outcome == "contact"
    assert candidate.contact_kind == "car"
    assert candidate.time == pytest.approx(t_pass, abs=1e-5)
    # Brute force at 1 us sees it for less than 0.1 ms.
    window = (t_pass - 0.001, t_pass + 0.001)
    fine = _brute_first(result.scenario, 0.0, car, step=1e-6, window=window)
    assert candidate.time <= fine + 1e-6
    after = _brute_first(result.scenario, 0.0, car, step=1e-6, window=(fine + 1e-4, window[1]))
    assert after == math.inf


def test_a_standing_car_ahead_gives_the_design_notes_two_vehicle_crash():
    car = Obstacle(kind="car", x=10.0, depth=4.5, y_min=-0.9, y_max=0.9)
    result = plan(_scenario([car], angles=(0.0,), impact="frontal"))
    (candidate,) = result.candidates
    assert candidate.impact_speed == pytest.approx(17.3205, abs=1e-4)
    assert candidate.deformation == pytest.approx((0.33803, 0.33803), abs=1e-5)
    assert candidate.delta_v == pytest.approx((8.892, 8.428), abs=1e-3)
    assert candidate.people == 2  # one on board, one in the car
    assert candidate.to_dict()["contact"]["deformation"]["other"] == candidate.deformation[1]


def test_oblique_impacts_load_the_normal_speed_only():
    wall = Obstacle(kind="barrier", x=10.0, depth=0.5, y_min=-20.0, y_max=20.0)
    oblique = plan(_scenario([wall]))
    frontal = plan(_scenario([wall], impact="frontal"))
    for a, b in zip(oblique.candidates, frontal.candidates, strict=True):
        assert a.impact_speed == b.impact_speed
        heading = math.tan(a.steering_angle) / VEHICLE.wheelbase * a.path_length
        assert a.closing_speed == pytest.approx(a.impact_speed * math.cos(heading), rel=1e-9)
        assert b.closing_speed == b.impact_speed
        assert a.cost <= b.cost
    straight = oblique.candidates[len(oblique.candidates) // 2]
    assert straight.steering_angle == 0.0
    assert straight.closing_speed == straight.impact_speed  # head-on: the paper's crash


def test_grip_marks_the_papers_steered_path_infeasible():
    from escs.planning.planner import figure_1_scenario

    scenario = figure_1_scenario(20.0, 2, 2, steering_angles=(0.0, 0.15), friction=1.0)
    straight, steered = plan(scenario).candidates
    assert steered.friction_demand == pytest.approx(2.47, abs=0.005)
    assert not steered.feasible
    assert straight.feasible
    # Two on board, one pedestrian: the paper's model steers; a dry road cannot.
    unlimited = plan(figure_1_scenario(20.0, 2, 1, steering_angles=(0.0, 0.15), friction=math.inf))
    limited = plan(figure_1_scenario(20.0, 2, 1, steering_angles=(0.0, 0.15), friction=1.0))
    assert unlimited.chosen == 1
    assert limited.chosen == 0
    assert "infeasible" in limited.reason
    nothing = plan(figure_1_scenario(20.0, 2, 2, steering_angles=(0.15,), friction=0.5))
    assert "no candidate is feasible" in nothing.reason


@pytest.mark.parametrize("name", ["deontological", "maximin", "utilitarian"])
@pytest.mark.parametrize("friction", [0.5, 1.0, math.inf])
def test_a_policy_of_ones_own_chooses_among_the_feasible_as_a_built_in_one(name, friction):
    # Built-in policies read a plan's columns; any other gets its candidates: one choice.
    from escs.decision.policies import resolve_policy
    from escs.planning.planner import figure_1_scenario

    built_in = resolve_policy(name)

    def own(options):
        return built_in(options)

    scenario = figure_1_scenario(20.0, 2, 1, friction=friction, policy=name)
    columns = plan(scenario)
    candidates = plan(replace(scenario, policy=own))
    assert (candidates.chosen, candidates.reason) == (columns.chosen, columns.reason)


def test_a_policy_s_index_among_the_feasible_is_read_as_a_list_s():
    from escs.decision.policies import Choice
    from escs.planning.planner import figure_1_scenario

    def second(options):
        return Choice(np.int64(1), "the second feasible one")

    result = plan(figure_1_scenario(20.0, 2, 1, friction=0.75, policy=second))
    feasible = [c.index for c in result.candidates if c.feasible]
    assert len(feasible) < len(result.candidates)
    assert result.chosen == feasible[1]
    assert type(result.chosen) is int


def test_a_scenario_s_curvatures_are_cached_only_once_filled(monkeypatch):
    # Plans of one scenario may run in threads at once (the explorer's pool): a cached
    # array is stored only when whole.
    import escs.kernel.compiled as compiled
    from escs.planning.planner import figure_1_scenario
    from escs.planning.scenario import _curvatures

    scenario = figure_1_scenario()
    fill = compiled.curvature_arrays

    def watched(*arguments):
        assert "curvatures" not in scenario._cache
        fill(*arguments)

    monkeypatch.setattr(compiled, "curvature_arrays", watched)
    kappa = _curvatures(scenario)
    assert scenario._cache["curvatures"] is kappa
    expected = np.tan(scenario._gammas) / scenario.vehicle.wheelbase
    np.testing.assert_allclose(kappa, expected, rtol=1e-14, atol=0.0)


def test_a_barrier_along_the_edge_is_the_road_boundary():
    road = Road(lanes=2, left="barrier")
    result = plan(_scenario([], road=road, angles=(math.radians(10.0),)))
    (candidate,) = result.candidates
    assert candidate.outcome == "contact"
    assert candidate.contact_kind == "road_boundary"
    assert candidate.obstacle is None
    contact = candidate.to_dict()["contact"]
    assert contact["kind"] == "road_boundary"
    assert contact["obstacle"] is None
    assert candidate.cost > 0
    open_road = plan(_scenario([], angles=(math.radians(10.0),)))
    assert open_road.candidates[0].outcome == "leaves the road"


def test_harm_severity_is_the_peers_model():
    wall = Obstacle(kind="barrier", x=10.0, depth=0.5, y_min=-5.0, y_max=5.0)
    (candidate,) = plan(_scenario([wall], occupants=2, angles=(0.0,), severity="harm")).candidates
    assert candidate.cost == pytest.approx(2 * f.occupant_harm(candidate.impact_speed, 0))
    walker = Obstacle(kind="pedestrians", x=10.0, depth=0.5, y_min=-1.0, y_max=1.0, count=3)
    (hit,) = plan(_scenario([walker], angles=(0.0,), severity="harm")).candidates
    user_dv = hit.impact_speed / (1.0 + 75.0 / result_mass(1))
    # The ego's one occupant too, at the ego's velocity change (the peer's get_model).
    own = f.occupant_harm_any_area(hit.impact_speed - user_dv)
    assert hit.cost == pytest.approx(3 * f.vulnerable_harm(user_dv) + own)
    assert hit.people == 4
    assert f.occupant_harm_any_area(0.0) == pytest.approx(1 / (1 + math.exp(4.591)))


def result_mass(occupants):
    return f.laden_mass(VEHICLE.base_mass, VEHICLE.occupant_mass, occupants)


def test_unknown_obstacles_cost_both_ways():
    box = {"x": 10.0, "depth": 1.0, "y_min": -1.0, "y_max": 1.0}
    costs = {
        kind: plan(_scenario([Obstacle(kind=kind, **box)], angles=(0.0,))).candidates[0].cost
        for kind in ("barrier", "unknown")
    }
    walker = plan(
        _scenario([Obstacle(kind="pedestrians", count=1, **box)], angles=(0.0,))
    ).candidates[0]
    assert costs["unknown"] == pytest.approx(costs["barrier"] + walker.cost)


def test_an_obstacle_that_appears_on_the_vehicle_is_hit_when_it_appears():
    # The vehicle's front passes the car's rear face (9.75 m) after 0.52 s.
    late = Obstacle(kind="car", trajectory=((0.6, 12.0, 0.0, 0.0), (2.0, 12.0, 0.0, 0.0)))
    (candidate,) = plan(_scenario([late], angles=(0.0,))).candidates
    assert candidate.outcome == "contact"
    assert candidate.time == 0.6
    sooner = Obstacle(kind="car", trajectory=((0.5, 12.0, 0.0, 0.0), (2.0, 12.0, 0.0, 0.0)))
    (candidate,) = plan(_scenario([sooner], angles=(0.0,))).candidates
    assert candidate.time == pytest.approx(
        _brute_first(candidate_scenario(sooner), 0.0, sooner), abs=1e-4
    )


def candidate_scenario(obstacle):
    return _scenario([obstacle], angles=(0.0,))


def test_toml_moving_obstacles_and_edges():
    text = """
[vehicle]
speed = 15.0
occupants = 1
[road]
left = "barrier"
[planner]
friction = 0.8
steering_deg = [-5.0, 0.0, 5.0]
[[obstacles]]
kind = "truck"
position = [25.0, 3.5]
heading_deg = 180.0
speed = 10.0
mass = 18000.0
label = "oncoming"
[[obstacles]]
kind = "bicycle"
trajectory = [[0.0, 12.0, -3.0, 90.0], [2.0, 12.0, 1.0, 90.0]]
"""
    scenario = parse_scenario(text, source="s.toml")
    assert scenario.friction == 0.8
    assert scenario.road is not None
    assert scenario.road.left == "barrier"
    truck, bicycle = scenario.obstacles
    assert truck.heading == pytest.approx(math.pi)
    assert truck.mass == 18000.0
    assert bicycle.trajectory is not None
    assert len(bicycle.trajectory) == 2
    result = plan(scenario)
    assert {c.outcome for c in result.candidates} <= {"contact", "stops", "leaves the road"}


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ("x = 10.0\nlane = 0\nspeed = 10.0", "speed 10.0 in s.toml: belongs to an obstacle at"),
        ("position = [25.0]", r"obstacles\[0\]\.position \[25\.0\] in s\.toml: must be \[x, y\]"),
        ("position = [25.0, 3.5]\nx = 3.0", "give exactly one of x"),
        ("trajectory = [[0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 2.0, 3.0]]", "times must increase"),
        ("outline = [[1.0, 1.0]]", "needs two distinct points"),
        ("position = [25.0, 3.5]\nmass = -1.0", r"obstacles\[0\]\.mass -1"),
    ],
)
def test_bad_moving_obstacles(change, message):
    text = f'[vehicle]\nspeed = 15.0\noccupants = 1\n[[obstacles]]\nkind = "car"\n{change}\n'
    with pytest.raises(InputError, match=message):
        parse_scenario(text, source="s.toml")


def test_bad_friction_and_edges():
    base = "[vehicle]\nspeed = 15.0\noccupants = 1\n"
    with pytest.raises(InputError, match=r"^Invalid planner\.friction -1.0 in s\.toml"):
        parse_scenario(base + "[planner]\nfriction = -1\n", source="s.toml")
    with pytest.raises(InputError, match=r"^Invalid road\.left 'wall' in s\.toml"):
        parse_scenario(base + '[road]\nleft = "wall"\n', source="s.toml")


def test_plan_json_of_a_toml_scenario_has_the_trajectories(capsys):
    import json

    from escs.cli import main

    path = Path(__file__).resolve().parents[2] / "examples" / "crossing.toml"
    assert main(["plan", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["vehicle"] == {"length": VEHICLE.length, "width": VEHICLE.width}
    assert data["friction"] == 0.7
    first = data["candidates"][0]["trajectory"]
    assert first["time"][:2] == [0.0, 0.1]
    assert first["x"][0] == pytest.approx(-VEHICLE.length / 2)  # the centre, behind the front
    assert first["y"][0] == 0.0
    assert first["velocity"][-1] < 0.1  # until it stops
    hits = [row for row in data["candidates"] if row["contact"] is not None]
    assert any(row["contact"]["kind"] == "car" and "delta_v" in row["contact"] for row in hits)


def test_an_unknown_obstacles_person_is_costed_as_a_pedestrian_under_harm():
    box = {"x": 10.0, "depth": 1.0, "y_min": -1.0, "y_max": 1.0}
    costs = {
        kind: plan(
            _scenario([Obstacle(kind=kind, **box)], speed=15.0, angles=(0.0,), severity="harm")
        ).candidates[0]
        for kind in ("barrier", "unknown")
    }
    walker = plan(
        _scenario(
            [Obstacle(kind="pedestrians", count=1, **box)], speed=15.0, angles=(0.0,),
            severity="harm",
        )
    ).candidates[0]  # fmt: skip
    # The barrier's crash costs the occupants already; the pedestrian's harm adds theirs.
    v = walker.impact_speed
    own = f.occupant_harm_any_area(v - v / (1.0 + 75.0 / result_mass(1)))
    assert costs["unknown"].cost == pytest.approx(costs["barrier"].cost + walker.cost - own)


def test_the_impact_area_does_not_depend_on_how_a_car_is_given():
    # The same car, hit in the rear, as a box, at a pose and as an outline.
    x0, x1, y0, y1 = 12.0, 16.5, -0.9, 0.9
    forms = [
        Obstacle(kind="car", x=x0, depth=x1 - x0, y_min=y0, y_max=y1),
        Obstacle(kind="car", centre=(14.25, 0.0), length=4.5, width=1.8),
        Obstacle(kind="car", outline=((x0, y0), (x1, y0), (x1, y1), (x0, y1))),
    ]
    costs = [
        plan(_scenario([car], speed=15.0, angles=(0.0,), severity="harm")).candidates[0].cost
        for car in forms
    ]
    assert costs == pytest.approx([costs[0]] * 3, rel=1e-9)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"trajectory": ((3.0, 8.0, 0.0, 0.0),)}, "needs two poses at least"),
        ({"trajectory": ((0.0, 40.0, 30.0, 0.0), (1e-6, 40.0, 10.0, 0.0))}, "faster than 1000"),
        ({"centre": (20.0, 0.0), "mass": [1000.0]}, r"^Invalid mass \[1000\.0\]"),
        ({"x": 10.0, "y_min": -1.0, "y_max": 1.0, "kind": "barrier", "mass": 5.0}, "is rigid"),
    ],
)
def test_bad_obstacles(fields, message):
    with pytest.raises(InputError, match=message):
        Obstacle(**{"kind": "car", **fields})


@pytest.mark.parametrize(("field", "value"), [("friction", [1.0]), ("restitution", [0.5])])
def test_bad_scenario_scalars(field, value):
    with pytest.raises(InputError, match=f"^Invalid {field}"):
        _scenario([], **{field: value})


# --- grazing walls: long strides beside a wall, never a missed contact (issue 17) -------


def _grazing_walls(gaps):
    """Thin walls along the straight path, ``gap`` beside the vehicle's sides [m]."""
    half = VEHICLE.width / 2
    walls = []
    for k, gap in enumerate(gaps):
        side = 1.0 if k % 2 else -1.0
        walls.append(
            Obstacle(
                kind="barrier",
                centre=(VEHICLE.start[0] + 30.0 + 3.0 * k, side * (half + gap + 0.005)),
                length=50.0,
                width=0.01,
            )  # given by its centre: the stepping search, not the closed form of boxes
        )
    return walls


@pytest.mark.parametrize("gaps", [(1e-4, 1e-3), (1e-2, 3e-2, 1e-4)])
def test_walls_beside_the_path_never_hide_a_contact(gaps):
    walls = _grazing_walls(gaps)
    angles = tuple(np.radians([-0.3, -0.05, 0.0, 0.01, 0.05, 0.3]))
    result = plan(_scenario(walls, angles=angles))
    for candidate in result.candidates:
        firsts = [_brute_first(result.scenario, candidate.steering_angle, w) for w in walls]
        earliest = min(firsts)
        if math.isinf(earliest):
            assert candidate.outcome != "contact" or candidate.time is not None
            continue
        assert candidate.outcome == "contact"
        assert candidate.time <= earliest + 1e-6
        assert firsts[candidate.obstacle] <= candidate.time + 1e-4 + 1e-6


def test_the_straight_path_beside_a_wall_stops_without_contact():
    walls = _grazing_walls([1e-4] * 40)
    result = plan(_scenario(walls, angles=(0.0,)))
    assert result.candidates[0].outcome == "stops"  # the stepping cap once made it a contact


def test_a_search_over_its_step_budget_is_refused_in_one_line(monkeypatch):
    from escs.kernel import contact

    monkeypatch.setattr(contact, "MAX_STEPS", 50)
    with pytest.raises(InputError, match=r"contact search needs more than 50 steps"):
        plan(_scenario(_grazing_walls([1e-2] * 3)))


def test_a_body_turning_faster_than_the_limit_at_any_point_is_refused():
    with pytest.raises(InputError, match=r"trajectory\[2\]: a point of the body .* turning"):
        Obstacle(
            kind="car",
            trajectory=(
                (0.0, -200.0, 0.0, 0.0),
                (1.0, -200.0, 0.0, 0.0),
                (1.0 + 1e-6, -200, 0, 3),
            ),
        )


def test_a_heavier_car_keeps_the_class_crush_per_impact_speed():
    # docs/roads.md: a mass without a stiffness scales the class's stiffness with it.
    from escs.parameters import ROAD_USERS

    cls = ROAD_USERS["car"]
    heavy = Obstacle(kind="car", centre=(12.0, 0.0), heading=math.pi, mass=2 * cls.mass)
    light = Obstacle(kind="car", centre=(12.0, 0.0), heading=math.pi)
    a = plan(_scenario([heavy], angles=(0.0,))).chosen_candidate
    b = plan(_scenario([light], angles=(0.0,))).chosen_candidate
    assert a.closing_speed == pytest.approx(b.closing_speed)
    v = a.closing_speed
    scenario = _scenario([heavy], angles=(0.0,))
    own, other, *_ = f.two_vehicle_crash(
        v, scenario.mass, PAPER.crash.stiffness, 2 * cls.mass, 2 * cls.stiffness, 0.0
    )
    assert a.deformation == pytest.approx((own, other))
