"""CommonRoad input: limits checked before commonroad-io reads, bounds, threads, requests."""

import io
import re
import threading
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip(
    "commonroad_dc", reason="install the 'commonroad' extra: pip install -e '.[test]'"
)

import escs.planning.commonroad as cr
from commonroad_files import CIRCLE, RECTANGLE, as_protobuf
from commonroad_files import lanelet as _lanelet
from commonroad_files import moving as _moving
from commonroad_files import parked as _parked
from commonroad_files import planning_problem as _problem
from commonroad_files import state as _state
from commonroad_files import write as _write
from escs import InputError
from escs._validation import MAX_OBSTACLES
from escs.cli import main
from escs.planning.commonroad import load_commonroad

SCENARIOS = sorted((Path(__file__).resolve().parents[2] / "examples" / "commonroad").glob("*.xml"))
LANKER = next(p for p in SCENARIOS if "Lanker" in p.name)


def _one_line(path, capsys, *arguments):
    """Run ``escs plan`` on a file; its one-line error."""
    assert main(["plan", str(path), *arguments], stdout=io.StringIO()) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


@pytest.fixture
def unread(monkeypatch):
    """Fail if commonroad-io's reader is reached."""

    def refuse(*_):
        raise AssertionError("commonroad-io's reader ran")

    monkeypatch.setattr(cr, "_read", refuse)


def test_a_small_generated_scenario_loads(tmp_path):
    body = (
        _lanelet() + _moving(5, 30.0, 2.0, 20) + _moving(6, 30.0, -3.0, 20, CIRCLE, "pedestrian")
    )
    road = load_commonroad(_write(tmp_path, body + _parked(7, 60.0, 2.0)))
    assert {o.label for o in road.scenario.obstacles} >= {5, 6, 7}


# 1. Limits, checked on the raw document before commonroad-io builds anything.


def test_too_many_obstacles_are_refused_before_reading(tmp_path, unread):
    body = _lanelet() + "".join(_parked(1000 + k, 100.0, 30.0) for k in range(MAX_OBSTACLES + 1))
    path = _write(tmp_path, body, name="many.xml")
    with pytest.raises(InputError) as caught:
        load_commonroad(path)  # the fixture unread: refused before commonroad-io reads it
    assert str(caught.value) == (
        "Invalid staticObstacle 11000 in many.xml: number 10,001 of the file's obstacles "
        "(static, dynamic, environment and phantom together); must be <= 10,000 (the "
        "documented limit)."
    )


@pytest.mark.parametrize(
    ("limit", "value", "body", "message"),
    [
        (
            "MAX_KNOTS",
            50,
            _lanelet() + _moving(42, 30.0, 2.0, 51),
            "Invalid dynamicObstacle 42 in t.xml: its trajectory has 51 states; must be <= 50 "
            "(the documented limit).",
        ),
        (
            "MAX_LANELETS",
            3,
            "".join(_lanelet(100 + k, y=-5.25 + 10.5 * k) for k in range(4)),
            "Invalid lanelet 103 in t.xml: number 4 of the file's lanelets; must be <= 3 (the "
            "documented limit).",
        ),
        (
            "MAX_BOUND_POINTS",
            10,
            _lanelet(points=11),
            "Invalid lanelet 100 in t.xml: its leftBound has 11 points; must be <= 10 (the "
            "documented limit).",
        ),
        (
            "MAX_LANELET_POINTS",
            30,
            _lanelet(100, points=10) + _lanelet(101, points=10, y=5.25),
            "Invalid lanelet 101 in t.xml: its rightBound brings the points of the file's "
            "lanelet bounds to 40; must be <= 30 in all (the documented limit).",
        ),
        (
            "MAX_PLANNING_PROBLEMS",
            1,
            _lanelet() + _problem(2),
            "Invalid planningProblem 1 in t.xml: number 2 of the file's planning problems; must "
            "be <= 1 (the documented limit).",
        ),
    ],
    ids=["states", "lanelets", "bound", "points", "problems"],
)
def test_counts_are_refused_before_reading(
    tmp_path, monkeypatch, unread, limit, value, body, message
):
    monkeypatch.setattr(cr, limit, value)
    path = _write(tmp_path, body)
    with pytest.raises(InputError) as caught:
        load_commonroad(path)
    assert str(caught.value) == message


def test_the_documented_limits_themselves(tmp_path, unread):
    points = "".join(f"<point><x>{k % 10}</x><y>1</y></point>" for k in range(100_001))
    body = f'<lanelet id="100"><leftBound>{points}</leftBound></lanelet>'
    with pytest.raises(InputError, match=r"leftBound has 100,001 points; must be <= 100,000"):
        load_commonroad(_write(tmp_path, body))
    body = _lanelet() + "".join(_problem(2 + k) for k in range(cr.MAX_PLANNING_PROBLEMS))
    with pytest.raises(InputError, match=r"number 1,001 of the file's planning problems"):
        load_commonroad(_write(tmp_path, body))


def test_files_above_the_byte_limit_are_refused_unread(tmp_path, monkeypatch, unread):
    path = _write(tmp_path, _lanelet(), name="big.xml")
    monkeypatch.setattr(cr, "MAX_COMMONROAD_BYTES", 500)
    with pytest.raises(
        InputError, match=r"^Invalid scenario big\.xml: [\d,]+ bytes; must be <= 500"
    ):
        load_commonroad(path)
    assert cr.MAX_COMMONROAD_BYTES < 64 << 20


def test_a_long_pedestrian_is_refused_without_a_quadratic_read(tmp_path):
    # 20,001 states of a circle: one plan obstacle per step, counted before they are built.
    path = _write(tmp_path, _lanelet() + _moving(5, 30.0, 10.0, 20_000, CIRCLE, "pedestrian"))
    with pytest.raises(InputError) as caught:
        load_commonroad(path)
    assert str(caught.value) == (
        "Invalid obstacle 5 in t.xml: its 20,001 occupancies from step 0, each an obstacle of "
        "the plan (it is not a rectangle following exact states), bring the plan to 20,001 "
        "obstacles; must be <= 10,000 (the documented limit)."
    )


def test_occupancies_are_read_in_one_pass(tmp_path, monkeypatch):
    from commonroad.prediction.prediction import Prediction

    def scan(*_):
        raise AssertionError("occupancy_at_time_step scans every occupancy")

    monkeypatch.setattr(Prediction, "occupancy_at_time_step", scan)
    body = _lanelet() + _moving(5, 30.0, 10.0, 300, CIRCLE, "pedestrian")
    road = load_commonroad(_write(tmp_path, body))
    steps = [o for o in road.scenario.obstacles if o.label == 5]
    assert len(steps) == 301
    assert [o.trajectory[0][0] for o in steps[:3]] == pytest.approx([0.0, 0.1, 0.2])


def test_occupancies_over_intervals_and_phantom_and_environment_obstacles(tmp_path):
    box = (
        "<shape><rectangle><length>2</length><width>2</width><orientation>0</orientation>"
        "<center><x>40</x><y>10</y></center></rectangle></shape>"
    )
    body = (
        _lanelet()
        + f'<dynamicObstacle id="8"><type>car</type><shape>{RECTANGLE}</shape>'
        + _state(0, 40.0, 10.0, tag="initialState")
        + f"<occupancySet><occupancy>{box}<time><intervalStart>1</intervalStart><intervalEnd>3"
        "</intervalEnd></time></occupancy></occupancySet></dynamicObstacle>\n"
        '<environmentObstacle id="9"><type>building</type><shape><polygon><point><x>20</x>'
        "<y>20</y></point><point><x>30</x><y>20</y></point><point><x>30</x><y>30</y></point>"
        "</polygon></shape></environmentObstacle>\n"
        f'<phantomObstacle id="10"><occupancySet><occupancy>{box}<time><exact>2</exact></time>'
        "</occupancy></occupancySet></phantomObstacle>\n"
    )
    road = load_commonroad(_write(tmp_path, body))
    spans = [
        (o.label, o.trajectory[0][0], o.trajectory[-1][0])
        for o in road.scenario.obstacles
        if o.label in (8, 10)
    ]
    assert spans == [(8, 0.0, 0.1), (8, 0.1, pytest.approx(0.4)), (10, 0.2, pytest.approx(0.3))]
    building = next(o for o in road.scenario.obstacles if o.label == 9)
    assert building.kind == "barrier"
    assert building.trajectory is None
    phantom = next(o for o in road.scenario.obstacles if o.label == 10)
    assert phantom.kind == "unknown"


def _set_based(ident, x, y, steps, pace):
    """A car known by its occupancy at each step: a box that moves ``pace`` m a step."""
    occupancies = "".join(
        "<occupancy><shape><rectangle><length>4.5</length><width>1.8</width><orientation>0"
        f"</orientation><center><x>{x + pace * k}</x><y>{y}</y></center></rectangle></shape>"
        f"<time><exact>{k}</exact></time></occupancy>"
        for k in range(1, steps + 1)
    )
    return (
        f'<dynamicObstacle id="{ident}"><type>car</type><shape>{RECTANGLE}</shape>'
        + _state(0, x, y, tag="initialState")
        + f"<occupancySet>{occupancies}</occupancySet></dynamicObstacle>\n"
    )


def test_a_road_user_known_by_its_occupancies_is_hit_once(tmp_path):
    # Found in the shipped set-based file: a path met the next step's occupancy of the car it
    # had just hit, step after step, and each was costed as another collision (eight with one
    # car, each with its occupant).  Its occupancies are one road user, hit once, as a body
    # that follows a recorded trajectory is.
    from escs.planning.planner import plan

    body = _lanelet() + _set_based(8, 40.0, 0.0, 40, -1.0) + _set_based(9, 60.0, 3.0, 40, -1.0)
    road = load_commonroad(_write(tmp_path, body))
    assert len([o for o in road.scenario.obstacles if o.label == 8]) == 41
    candidates = plan(road.scenario).to_dict()["candidates"]
    hit = [[contact["obstacle"] for contact in c["contacts"]] for c in candidates]
    assert all(len(set(labels)) == len(labels) for labels in hit)
    assert any(8 in labels for labels in hit)


@pytest.mark.parametrize(
    ("speed", "pace"),
    [
        (20.0, -1.0),  # head-on
        (20.0, -3.0),  # head-on, a car faster than its own length a step
        (5.0, -1.0),  # the car drives into the stopped vehicle
    ],
)
def test_a_road_user_known_by_its_occupancies_crashes_as_the_same_recorded_car(
    tmp_path, speed, pace
):
    # Found by two reviews: each occupancy stood, so a contact with it had none of the car's
    # speed (head-on at 20 m/s against 10 m/s a closing speed of 13.2 m/s, not 23.4; a car
    # that drove into the stopped vehicle no collision at all), and one that appeared
    # already overlapping the vehicle was met on its side.  Each occupancy now moves on
    # towards the next step's as the car does.
    from dataclasses import replace

    from escs.planning.planner import plan

    def contact(body, name):
        road = load_commonroad(_write(tmp_path, _lanelet() + body, name=name))
        candidates = plan(replace(road.scenario, speed=speed)).to_dict()["candidates"]
        (met,) = candidates[len(candidates) // 2]["contacts"]  # straight on
        return met

    known = contact(_set_based(8, 40.0, 0.0, 100, pace), "set.xml")
    recorded = contact(_moving(8, 40.0, 0.0, 100, pace=pace), "recorded.xml")
    assert known["closing_speed"] == pytest.approx(recorded["closing_speed"], rel=1e-4)
    assert known["closing_speed"] > speed  # the car's own speed in it
    assert known["time"] == pytest.approx(recorded["time"], abs=1e-4)
    assert known["people"] == recorded["people"] == 2
    assert known["cost"] == pytest.approx(recorded["cost"], rel=1e-4)


def test_an_occupancys_velocity_is_its_centroids_step_to_the_next():
    square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 2.0], [0.0, 2.0]])  # a 5-gon
    about = np.concatenate([square] * 7)
    sizes = np.full(7, 5)
    centres = np.array([[0, 0], [1, 0], [3, 0], [5, 5], [9, 9], [0, 0], [4, 0]], dtype=float)
    lows = np.array([0, 1, 2, 0, 4, 0, 1])
    highs = np.array([0, 1, 2, 0, 4, 3, 1])  # the sixth over an interval of steps
    owner = np.array([0, 0, 0, 1, 1, 2, 3])
    velocity = cr._velocities(about, sizes, centres, lows, highs, owner, 0.1)
    np.testing.assert_allclose(
        velocity,  # the first moves as the second; the last stands; so do an interval, one alone
        [[20, 0], [20, 0], [0, 0], [10, 10], [0, 0], [0, 0], [0, 0]],
        rtol=1e-12,
        atol=1e-12,
    )
    # An occupancy over an interval of steps among them is passed over.
    between = cr._velocities(
        np.concatenate([square] * 4), np.full(4, 5), np.array([[0, 0], [50, 50], [1, 0], [3, 0]],
        dtype=float), np.array([0, 0, 1, 2]), np.array([0, 60, 1, 2]), np.zeros(4, dtype=int), 0.1,
    )  # fmt: skip
    np.testing.assert_allclose(between, [[20, 0], [0, 0], [20, 0], [0, 0]], rtol=1e-12, atol=1e-12)
    # The area centroid, not the vertices' mean: (1, 1), where the mean is (1, 1.2).
    np.testing.assert_allclose(cr._centroids(square, np.array([5])), [[1.0, 1.0]], rtol=1e-12)
    two = np.concatenate([square] * 2)
    far = cr._velocities(
        two, np.array([5, 5]), np.array([[0.0, 0.0], [1e6, 0.0]]), np.array([0, 1]),
        np.array([0, 1]), np.array([0, 0]), 0.1,
    )  # fmt: skip
    assert far[0, 0] < cr.MAX_BODY_SPEED  # bounded
    assert far[0, 0] == pytest.approx(cr.MAX_BODY_SPEED)


def test_the_occupancies_of_one_road_user_share_its_group():
    from escs.planning.sequences import _groups
    from escs.planning.world import Obstacle, standing_pieces

    seven, three = (Obstacle(kind="car", centre=(0.0, 0.0), label=k) for k in (7, 3))
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]] * 3)
    windows = np.array([[0.0, 0.1, 5.0, 0.0], [0.1, 0.2, 6.0, 0.0], [0.0, 0.1, 9.0, 0.0]])
    pieces = standing_pieces([seven, seven, three], square, np.array([4, 4, 4]), windows)
    wall = Obstacle(kind="barrier", x=20.0, y_min=-1.0, y_max=1.0)
    assert _groups([wall, *pieces, wall]).tolist() == [0, 1, 1, 3, 4]


def test_a_file_just_inside_the_limits_loads(tmp_path):
    body = _lanelet(points=2_000) + "".join(
        _moving(1000 + k, 20.0 + 8 * (k % 20), 12.0 + 4 * (k // 20), 100) for k in range(100)
    )
    road = load_commonroad(_write(tmp_path, body))  # its time is measured in docs/limits.md
    assert len({o.label for o in road.scenario.obstacles if o.kind == "car"}) == 100


# 2. Concurrent reads: commonroad-io's class-level state is behind a lock.


def test_concurrent_loads_of_every_shipped_example_never_fail():
    expected = {path: _fingerprint(load_commonroad(path)) for path in SCENARIOS}
    failures: list[str] = []
    start = threading.Barrier(8)

    def work(k):
        start.wait()
        for j in range(3):  # 24 loads: the unserialised read failed about one in five
            path = SCENARIOS[(k + j) % len(SCENARIOS)]
            try:
                got = _fingerprint(load_commonroad(path))
            except Exception as error:  # any failure is the finding
                failures.append(f"{path.name}: {type(error).__name__}: {error}")
                continue
            if got != expected[path]:
                failures.append(f"{path.name}: read differently")

    threads = [threading.Thread(target=work, args=(k,)) for k in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not failures, failures[:3]


def _fingerprint(road):
    network = road.commonroad.lanelet_network
    signs = sorted(
        (sign.traffic_sign_id, tuple(sorted(sign.first_occurrence)))
        for sign in network.traffic_signs
    )
    return road.scenario, signs


# 3. Coordinates, sizes and orientations: finite and within the documented bounds.


@pytest.mark.parametrize("value", ["1e308", "inf", "-inf", "1e400", "nan", "1e7.5", "10000000.5"])
def test_absurd_lanelet_vertices_are_refused_in_one_line(tmp_path, capsys, value):
    path = _write(tmp_path, _lanelet(x1=value), name="road.xml")
    err = _one_line(path, capsys)
    assert err.startswith(
        f"escs: error: Invalid lanelet 100 in road.xml: leftBound/point[2]/x '{value}'; must be "
    ), err


@pytest.mark.parametrize(
    ("body", "message"),
    [
        (
            _moving(42, 30.0, 2.0, 3).replace("<x>30.0</x>", "<x>1e308</x>", 1),
            r"Invalid dynamicObstacle 42 in t\.xml: initialState/position/point/x '1e308'; must "
            r"be finite and within \[-10,000,000, 10,000,000\] \[m\]",
        ),
        (
            _moving(42, 30.0, 2.0, 3).replace(
                "<y>2.0</y></point></position><orientation><exact>"
                "0.0</exact></orientation><time><exact>2<",
                "<y>inf</y></point></position><orientation><exact>"
                "0.0</exact></orientation><time><exact>2<",
            ),
            r"Invalid dynamicObstacle 42 in t\.xml: trajectory/state\[2\]/position/point/y 'inf'",
        ),
        (
            _parked(7, 60.0, 2.0, length="1e400"),
            r"Invalid staticObstacle 7 in t\.xml: shape/rectangle/length '1e400'",
        ),
        (
            _moving(5, 30.0, 2.0, 3, "<circle><radius>nan</radius></circle>", "pedestrian"),
            r"Invalid dynamicObstacle 5 in t\.xml: shape/circle/radius 'nan'",
        ),
        (
            _moving(42, 30.0, 2.0, 3).replace(
                "<exact>0.0</exact></orientation><time><exact>3<",
                "<exact>1e9</exact></orientation><time><exact>3<",
            ),
            r"Invalid dynamicObstacle 42 in t\.xml: trajectory/state\[3\]/orientation/exact "
            r"'1e9'; must be finite and within \[-500, 500\] \[rad\]",
        ),
        (
            _moving(42, 30.0, 2.0, 3).replace(
                "<time><exact>2</exact>", "<time><exact>2.5</exact>"
            ),
            r"Invalid dynamicObstacle 42 in t\.xml: trajectory/state\[2\]/time/exact '2\.5'; must "
            r"be a whole time step in 0\.\.10,000,000",
        ),
        (
            _moving(42, 30.0, 2.0, 3).replace(
                "<time><exact>2</exact>",
                "<time><intervalStart>2</intervalStart><intervalEnd>3</intervalEnd>",
            ),
            r"Invalid dynamicObstacle 42 in t\.xml: trajectory/state\[2\]/time/intervalStart is "
            r"an interval; an obstacle's states need whole time steps",
        ),
    ],
    ids=["position", "trajectory", "size", "radius", "orientation", "fraction", "interval"],
)
def test_absurd_obstacle_numbers_are_refused_in_one_line(tmp_path, capsys, body, message):
    err = _one_line(_write(tmp_path, _lanelet() + body), capsys)
    assert re.search(message, err), err


@pytest.mark.parametrize(
    ("problem", "message"),
    [
        (
            _problem(3, x="1e308"),
            r"^escs: error: Invalid planningProblem 3 in t\.xml: initialState/position/point/x "
            r"'1e308'; must be finite and within \[-10,000,000, 10,000,000\] \[m\]",
        ),
        (
            _problem(3, heading="inf"),
            r"^escs: error: Invalid planningProblem 3 in t\.xml: initialState/orientation/exact "
            r"'inf'; must be finite and within \[-500, 500\] \[rad\]",
        ),
        (
            _problem(3, heading="abc"),
            r"^escs: error: Invalid planningProblem 3 in t\.xml: initialState/orientation/exact "
            r"'abc'; must be a number \[rad\]\.$",
        ),
        (
            _problem(3, speed="inf"),
            r"^escs: error: Invalid velocity inf of the vehicle at step 0 in t\.xml: must be > 0",
        ),
        (
            _problem(3).replace(
                "<velocity><exact>20.0</exact>",
                "<velocity><intervalStart>1</intervalStart><intervalEnd>2</intervalEnd>",
            ),
            r"^escs: error: Invalid velocity \[1, 2\] of the vehicle at step 0 in t\.xml: an "
            r"interval; the ESCS needs one speed \[m/s\]\.$",
        ),
    ],
    ids=["position", "orientation", "text", "speed", "speeds"],
)
def test_bad_planning_problems_are_named(tmp_path, capsys, problem, message):
    err = _one_line(_write(tmp_path, _lanelet() + _parked(7, 60.0, 2.0), problem=problem), capsys)
    assert re.search(message, err), err


# 4. Obstacles are named by their id and the file where the error is raised.


def test_obstacle_errors_name_the_obstacle_and_the_file(tmp_path, capsys):
    far = _parked(7, 12_000.0, 0.0)
    err = _one_line(_write(tmp_path, _lanelet() + far, name="far.xml"), capsys)
    assert err == (
        "escs: error: Invalid obstacle 7 in far.xml: at step 0 it lies 11,998 m from the "
        "vehicle's start along an axis of the vehicle's frame; must be <= 10,000 (the planner's "
        "world)."
    )
    fast = _moving(8, 30.0, 2.0, 3, pace=200.0)
    err = _one_line(_write(tmp_path, _lanelet() + fast, name="fast.xml"), capsys)
    assert err.startswith("escs: error: Invalid obstacle 8 in fast.xml: trajectory[1]: moves "), (
        err
    )
    assert "faster than 1000 m/s" in err


def test_the_obstacle_touching_the_vehicle_at_the_start_is_named(tmp_path, capsys):
    clear = "".join(_parked(1000 + k, 40.0 + 6 * k, 2.0) for k in range(60))
    body = _lanelet() + clear + _parked(77, 0.5, 0.0) + _parked(78, 80.0, -2.0)
    err = _one_line(_write(tmp_path, body, name="touch.xml"), capsys)
    assert err == (
        "escs: error: Invalid ego start in touch.xml: obstacle 77 already touches the vehicle "
        "at step 0; the ESCS starts clear of every obstacle."
    )


def test_a_long_straight_road_edge_is_cut_to_what_the_vehicle_can_reach(tmp_path):
    road = load_commonroad(_write(tmp_path, _lanelet(x0="-20000", x1="20000")))
    edges = [o for o in road.scenario.obstacles if o.kind == "road_boundary"]
    assert len(edges) == 2
    assert all(max(abs(x) for x, _ in o.outline) < 2_000 for o in edges)


# 5. File names and the time step.


def test_any_case_of_the_suffix_is_read(tmp_path):
    upper = tmp_path / "LANKER.XML"
    upper.write_bytes(LANKER.read_bytes())
    assert load_commonroad(upper).scenario == load_commonroad(LANKER).scenario


@pytest.mark.parametrize(
    "dt", ["1" * 100_000, "inf", "nan", "0", "-0.1", "10.5", "0x1p-3", "", "1e-400"]
)
def test_absurd_time_steps_are_refused_in_one_line(tmp_path, capsys, dt):
    path = _write(tmp_path, _lanelet(), dt=dt, name="dt.xml")
    with pytest.raises(InputError) as caught:
        load_commonroad(path)
    message = str(caught.value)
    assert message.startswith("Invalid timeStepSize "), message
    assert message.endswith(" in dt.xml: must be finite and within (0, 10] [s].")
    assert len(message) < 200


def test_the_longest_time_step_loads(tmp_path):
    assert load_commonroad(_write(tmp_path, _lanelet(), dt="10")).dt == 10.0


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            '<!DOCTYPE commonRoad [<!ENTITY e "1">]>',
            r"it has a document type declaration \(<!DOCTYPE>\)",
        ),
        ('<!DOCTYPE commonRoad SYSTEM "file:///etc/passwd">', "document type declaration"),
        ("&undefined;", r"not well-formed XML: undefined entity"),
    ],
    ids=["entity", "external", "undefined"],
)
def test_document_types_and_entities_are_refused(tmp_path, unread, text, message):
    document = _write(tmp_path, _lanelet()).read_text(encoding="utf-8")
    if text.startswith("<!"):
        document = document.replace("?>\n", "?>\n" + text + "\n", 1)
    else:
        document = document.replace("<x>-50</x>", f"<x>{text}</x>", 1)
    path = tmp_path / "entity.xml"
    path.write_text(document, encoding="utf-8")
    with pytest.raises(InputError, match=rf"^Invalid scenario entity\.xml: .*{message}"):
        load_commonroad(path)


def test_xinclude_is_refused(tmp_path, unread):
    body = (
        '<include xmlns="http://www.w3.org/2001/XInclude" href="/etc/passwd" parse="text"/>'
        + _lanelet()
    )
    with pytest.raises(InputError, match="XInclude is refused"):
        load_commonroad(_write(tmp_path, body))


def test_other_files_are_refused_in_one_line(tmp_path, capsys):
    folder = tmp_path / "folder.xml"
    folder.mkdir()
    with pytest.raises(InputError, match=r"^Invalid scenario folder\.xml: a directory"):
        load_commonroad(folder)
    version = _write(tmp_path, _lanelet()).read_text(encoding="utf-8").replace("2020a", "2031z")
    (tmp_path / "v.xml").write_text(version, encoding="utf-8")
    err = _one_line(tmp_path / "v.xml", capsys)
    assert err == (
        "escs: error: Invalid commonRoadVersion '2031z' in v.xml: must be one of 2018b, 2020a "
        "(those commonroad-io reads)."
    )


# 6. The request: whole numbers, checked at the boundary.


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--ego", "1239", "--at", "1.5"], "Invalid at 1.5 in {name}: must be a whole time step"),
        (["--ego", "1239", "--at", "inf"], "Invalid at inf in {name}: must be a whole time step"),
        (["--ego", "1239", "--at", "nan"], "Invalid at nan in {name}: must be a whole time step"),
        (["--ego", "1239", "--at", "-1"], "Invalid at -1 in {name}: must be a whole time step"),
        (["--ego", "1239.5"], "Invalid ego 1239.5 in {name}: must be a whole number >= 0"),
        (["--ego", "424242"], "Invalid ego 424242 in {name}: no dynamic obstacle has that id"),
        (["--planning-problem", "0.5"], "Invalid planning problem 0.5 in {name}: must be a"),
        (["--ego", "1239", "--at", "100000"], "Invalid at 100000 in {name}: obstacle 1239 is"),
    ],
)
def test_bad_requests_are_one_line(capsys, arguments, message):
    err = _one_line(LANKER, capsys, *arguments)
    assert err.startswith("escs: error: " + message.format(name=LANKER.name)), err


def test_a_whole_float_step_is_a_step():
    assert load_commonroad(LANKER, ego=1239, at=5.0).start_step == 5


def test_a_set_based_ego_is_refused_after_its_first_step(capsys):
    path = next(p for p in SCENARIOS if p.stem.endswith("_S-1"))
    road = load_commonroad(path)
    ego = road.commonroad.dynamic_obstacles[0].obstacle_id
    err = _one_line(path, capsys, "--ego", str(ego), "--at", "1")
    assert f"obstacle {ego} has no state at that step" in err


def test_a_lanelet_with_bounds_of_unequal_length_is_named(tmp_path, capsys):
    lanelet = _lanelet(ident=100, points=3)
    left, right = lanelet.split("<rightBound>")
    lanelet = left.replace("</leftBound>", "<point><x>300</x><y>5.25</y></point></leftBound>")
    err = _one_line(_write(tmp_path, lanelet + "<rightBound>" + right), capsys)
    assert err == (
        "escs: error: Invalid lanelet 100 in t.xml: its leftBound has 4 points and its "
        "rightBound 3; a lanelet's bounds must have as many."
    )


def test_a_2020a_file_commonroad_io_cannot_read_is_named_by_its_schema(tmp_path, capsys):
    body = _lanelet().replace("<point><x>-50</x>", "<point>", 1)  # a point without its x
    err = _one_line(_write(tmp_path, body), capsys)
    assert err.startswith("escs: error: Invalid scenario t.xml: line ")
    assert "Element 'y': This element is not expected" in err


def test_a_vehicle_starting_across_the_road_edge_is_refused(tmp_path, capsys):
    """A corner 15 cm over the right edge: refused, not planned without that edge."""
    problem = _problem(y="-4.55")  # the centre 0.70 m inside a 10.5 m road; half width 0.845
    err = _one_line(_write(tmp_path, _lanelet(), problem=problem), capsys)
    assert err.startswith("escs: error: Invalid ego start in t.xml: the vehicle starts across ")
    assert "the road's edge (the boundary of the lanelets, from (" in err
    problem = _problem(y="-4.3")  # clear of the edge by 5 cm: planned, the edge kept
    road = load_commonroad(_write(tmp_path, _lanelet(), problem=problem))
    edges = [o.outline for o in road.scenario.obstacles if o.kind == "road_boundary"]
    assert any(max(a[1], b[1]) < -0.845 for a, b in edges)  # the right edge, beside the car


@pytest.mark.parametrize("name", ["FORD_ESCORT", "BMW_320i", "VW_VANAGON", "TRUCK"])
def test_the_vehicle_is_the_declared_commonroad_type(tmp_path, name):
    from vehiclemodels import (
        parameters_vehicle1,
        parameters_vehicle2,
        parameters_vehicle3,
        parameters_vehicle4,
    )

    from escs.cli import main
    from escs.planning.commonroad import VEHICLE_TYPES

    given = [
        parameters_vehicle1.parameters_vehicle1, parameters_vehicle2.parameters_vehicle2,
        parameters_vehicle3.parameters_vehicle3, parameters_vehicle4.parameters_vehicle4,
    ][VEHICLE_TYPES.index(name)]()  # fmt: skip
    path = _write(tmp_path, _lanelet())
    vehicle = load_commonroad(path, vehicle_type=name).scenario.vehicle
    assert (vehicle.length, vehicle.width) == (given.l, given.w)
    assert vehicle.wheelbase == pytest.approx(given.a + given.b, rel=1e-12)
    assert vehicle.front_overhang == pytest.approx(given.l / 2 - given.a, rel=1e-12)
    solution = tmp_path / "solution.xml"
    argv = ["plan", str(path), "--vehicle-type", name, "--write-solution", str(solution)]
    assert main(argv, stdout=io.StringIO()) == 0
    number = VEHICLE_TYPES.index(name) + 1  # CommonRoad's VehicleType id, in the benchmark id
    assert f'benchmark_id="KS{number}:SM1:' in solution.read_text()


def test_the_default_type_is_the_one_the_solution_declares(tmp_path):
    from escs.cli import main

    path = _write(tmp_path, _lanelet())
    vehicle = load_commonroad(path).scenario.vehicle
    assert (vehicle.length, vehicle.width) == (4.508, 1.61)  # BMW 320i
    solution = tmp_path / "solution.xml"
    assert main(["plan", str(path), "--write-solution", str(solution)], stdout=io.StringIO()) == 0
    assert 'benchmark_id="KS2:SM1:' in solution.read_text()  # VehicleType.BMW_320i is 2


def test_of_two_bad_obstacles_the_first_in_the_files_order_is_named():
    # Found by a review: the obstacles made all at once were checked rule by rule, so a
    # later obstacle beyond the planner's world was named before an earlier one too fast.
    from dataclasses import replace

    path = Path(__file__).resolve().parents[2] / "examples" / "commonroad"
    document = cr.read_commonroad(path / "USA_US101-3_3_T-1.xml")
    records = document.records
    moving = [o for o in records.obstacles if o.trajectory is not None]
    ego, step = moving[0], moving[0].trajectory[0].time
    first, then = [
        o for o in moving[1:]
        if o.trajectory[0].time <= step + 2 and o.trajectory[-1].time > step + 5
    ][:2]  # fmt: skip
    order = [o.label for o in records.obstacles]
    assert order.index(first.label) < order.index(then.label)
    jumps = {first.label: 500.0, then.label: 20_000.0}  # too fast; beyond the world

    def jumped(obstacle):
        if obstacle.label not in jumps:
            return obstacle
        k = next(k for k, s in enumerate(obstacle.trajectory) if s.time > step + 2)
        state = obstacle.trajectory[k]
        x, y = state.position
        moved = replace(state, position=(x + jumps[obstacle.label], y))
        states = (*obstacle.trajectory[:k], moved, *obstacle.trajectory[k + 1 :])
        return replace(obstacle, trajectory=states)

    changed = cr.CommonRoadDocument(
        document.name,
        replace(records, obstacles=tuple(jumped(o) for o in records.obstacles)),
        document.digest,
    )
    with pytest.raises(InputError, match=rf"^Invalid obstacle {first.label} in .*faster"):
        cr.situation_of(changed, ego=ego.label, at=step)


# 7. CommonRoad's protobuf format (.pb), told apart from XML by suffix and content.


@pytest.mark.parametrize("name", ["USA_Lanker-1_1_T-1.xml", "USA_US101-3_3_S-1.xml"])
def test_a_protobuf_scenario_plans_as_its_xml_does(tmp_path, name):
    from commonroad.common.writer.file_writer_interface import precision

    from escs.planning.planner import plan

    xml = next(p for p in SCENARIOS if p.name == name)
    pb = as_protobuf(xml, tmp_path / (xml.stem + ".PB"))  # any case of the suffix
    before = precision.decimals
    situation = load_commonroad(pb, ego=None)
    assert precision.decimals == before  # commonroad-io's writers keep their precision
    assert situation.source == pb.name
    assert plan(situation.scenario).to_dict() == plan(load_commonroad(xml).scenario).to_dict()
    document = cr.read_commonroad(pb)
    import hashlib

    assert document.digest == hashlib.sha256(pb.read_bytes()).hexdigest()  # the file's own


def test_a_protobuf_scenario_plans_from_the_command_line(tmp_path, capsys):
    pb = as_protobuf(LANKER, tmp_path / "lanker.pb")
    assert main(["plan", str(pb), "--json"]) == 0
    assert '"file": "lanker.pb"' in capsys.readouterr().out


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("x.pb", b"", "Invalid scenario x.pb: empty; a .pb file must hold a CommonRoad scenario "
         "in protobuf format."),
        ("x.pb", b'\xef\xbb\xbf <?xml version="1.0"?><commonRoad/>', "Invalid scenario x.pb: XML "
         "text; a .pb file must hold a CommonRoad scenario in protobuf format (name an XML "
         "scenario .xml)."),
        ("x.pb", b"\xff\xfe\x00garbage\x01", "Invalid scenario x.pb: not a CommonRoad scenario in "
         "protobuf format"),
        ("x.pb", b"\x08\x01", "Invalid scenario x.pb: not a CommonRoad scenario in protobuf "
         "format"),
        ("x.xml", b"\x0a\x02\x08\x01", "Invalid scenario x.xml: not a CommonRoad scenario (not "
         "XML text; one in protobuf format is read from a .pb file)."),
    ],
)  # fmt: skip
def test_a_file_of_the_wrong_kind_says_what_was_expected(tmp_path, capsys, name, content, message):
    path = tmp_path / name
    path.write_bytes(content)
    assert _one_line(path, capsys).startswith(f"escs: error: {message}")


def test_a_protobuf_scenario_is_counted_before_it_is_built(tmp_path, monkeypatch, capsys):
    pb = as_protobuf(LANKER, tmp_path / "lanker.pb")
    built = []
    from commonroad.common.reader import file_reader_protobuf

    def spy(*args, **kwargs):
        built.append(1)
        raise AssertionError("built before it was counted")

    monkeypatch.setattr(file_reader_protobuf.CommonRoadFactory, "create_from_message", spy)
    for limit, value, what in [
        ("MAX_LANELETS", 1, "lanelets; must be <= 1 (the documented limit)."),
        ("MAX_OBSTACLES", 2, "obstacles (static, dynamic, environment and phantom together); "
         "must be <= 2"),
        ("MAX_KNOTS", 3, "states of dynamic obstacle"),
        ("MAX_BOUND_POINTS", 2, "points of lanelet"),
    ]:  # fmt: skip
        with monkeypatch.context() as patch:
            patch.setattr(cr, limit, value)
            with pytest.raises(InputError, match=re.escape(what)):
                load_commonroad(pb)
    assert not built


def test_a_protobuf_scenario_meets_the_xml_surveys_bounds(tmp_path):
    from commonroad.scenario_definition.protobuf_format.generated_scripts import commonroad_pb2

    message = commonroad_pb2.CommonRoad()
    message.ParseFromString(as_protobuf(LANKER, tmp_path / "a.pb").read_bytes())
    message.lanelets[0].left_bound.points[0].x = 1e300  # beyond MAX_COORDINATE
    (tmp_path / "far.pb").write_bytes(message.SerializeToString())
    with pytest.raises(InputError, match=r"^Invalid lanelet \d+ in far\.pb: leftBound/point"):
        load_commonroad(tmp_path / "far.pb")


def test_a_protobuf_scenario_is_bounded_in_bytes_and_as_xml(tmp_path, monkeypatch):
    pb = as_protobuf(LANKER, tmp_path / "lanker.pb")
    size = pb.stat().st_size
    with monkeypatch.context() as patch:
        patch.setattr(cr, "MAX_PROTOBUF_BYTES", size - 1)
        with pytest.raises(InputError, match=rf"{size:,} bytes; a CommonRoad file in protobuf"):
            load_commonroad(pb)
    with monkeypatch.context() as patch:  # what it becomes meets the XML's limit
        patch.setattr(cr, "MAX_COMMONROAD_BYTES", 2 * size)
        with pytest.raises(InputError, match=r"bytes as XML; must be <= "):
            load_commonroad(pb)


def test_a_protobuf_scenario_is_read_as_a_regular_file_only(tmp_path):
    import os

    pb = as_protobuf(LANKER, tmp_path / "real.pb")
    os.mkfifo(tmp_path / "fifo.pb")  # never waited on
    with pytest.raises(InputError, match=r"^Invalid scenario fifo\.pb: not a regular file"):
        load_commonroad(tmp_path / "fifo.pb")
    (tmp_path / "link.pb").symlink_to(pb)  # read, as an XML file's link is; nothing is written
    os.link(pb, tmp_path / "hard.pb")
    assert load_commonroad(tmp_path / "link.pb").scenario == load_commonroad(pb).scenario
    assert load_commonroad(tmp_path / "hard.pb").source == "hard.pb"


# 8. A file already in memory (an upload): parse_commonroad, the checks of read_commonroad.


def test_bytes_in_memory_read_as_their_file_does(tmp_path):
    import numpy as np

    data = LANKER.read_bytes()
    document = cr.parse_commonroad(data, source="lanker.xml")
    assert document.name == "lanker.xml"
    assert document.digest == cr.read_commonroad(LANKER).digest
    for given in (bytearray(data), memoryview(data)):
        assert cr.parse_commonroad(given, source="lanker.xml").digest == document.digest
    # The suffix says the format, as a file's does: these bytes are no protobuf.
    with pytest.raises(InputError, match=r"^Invalid scenario x\.pb: XML text; a \.pb file must"):
        cr.parse_commonroad(data, source="x.pb")
    pb = as_protobuf(LANKER, tmp_path / "lanker.pb").read_bytes()
    assert cr.parse_commonroad(pb, source="upload.pb").name == "upload.pb"
    limit = cr.MAX_COMMONROAD_BYTES
    for too_large in (b" " * (limit + 1), memoryview(np.zeros(limit // 8 + 1))):  # in bytes
        size = memoryview(too_large).nbytes
        with pytest.raises(InputError) as refused:
            cr.parse_commonroad(too_large, source="big.xml")
        assert str(refused.value) == (
            f"Invalid scenario big.xml: {size:,} bytes; must be <= {limit:,} (the documented "
            "limit)."
        )
    for wrong in ("<commonRoad/>", None, 3):
        with pytest.raises(InputError, match=r"^Invalid scenario big\.xml: \w+; must be bytes\.$"):
            cr.parse_commonroad(wrong, source="big.xml")
