"""Candidates that are any trajectory: contacts, impact speed, grip, ties, round trips."""

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from brute import assert_never_later, darting, first_touch, polygons
from escs import InputError, Obstacle, PlanScenario, Road, plan
from escs.parameters import PAPER
from escs.planning.planner import figure_1_scenario
from escs.planning.trajectory import Trajectory, parse_candidates

VEHICLE = PAPER.vehicle
CENTRE = (VEHICLE.start[0] + VEHICLE.middle, 0.0)  # the vehicle's centre at the start


def _straight(speed=20.0, duration=2.0, deceleration=0.0, samples=21, lateral=None):
    """A trajectory along +x from the vehicle's start, optionally drifting sideways."""
    t = np.linspace(0.0, duration, samples)
    v = np.maximum(speed - deceleration * t, 0.0)
    x = CENTRE[0] + np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    y = np.zeros_like(t) if lateral is None else lateral(t)
    heading = np.arctan2(np.gradient(y, x), 1.0) if lateral is not None else np.zeros_like(t)
    heading[0] = 0.0
    return Trajectory(time=t, x=x, y=y, orientation=heading, velocity=v)


def _scenario(obstacles=(), **kwargs):
    kwargs.setdefault("friction", math.inf)
    kwargs.setdefault("steering_angles", (0.0,))  # plan(..., candidates=) replaces it
    return PlanScenario(speed=20.0, occupants=1, obstacles=tuple(obstacles), **kwargs)


# --- brute force, written independently of escs.kernel.contact -------------------------


def _brute_first(trajectory, obstacle, step=1e-4, clearance=0.0):
    """First sampled time at which the vehicle on ``trajectory`` overlaps ``obstacle``."""
    times = np.arange(0.0, trajectory.duration, step)
    heading = np.unwrap(trajectory.orientation)
    x = np.interp(times, trajectory.time, trajectory.x)
    y = np.interp(times, trajectory.time, trajectory.y)
    h = np.interp(times, trajectory.time, heading)
    half = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [VEHICLE.length / 2, VEHICLE.width / 2]
    ego = polygons(half, x, y, h)
    return first_touch(ego, obstacle, times, trajectory.duration, clearance)


def _random_trajectory(rng):
    """A wandering, braking trajectory from the vehicle's start (0.1 s samples)."""
    n = int(rng.integers(5, 40))
    t = np.arange(n) * 0.1
    v = np.maximum(20.0 - rng.uniform(0, 9) * t, 0.0)
    yaw = np.cumsum(rng.normal(0.0, 0.08, n))
    yaw[0] = 0.0
    x, y = np.empty(n), np.empty(n)
    x[0], y[0] = CENTRE
    for k in range(1, n):
        d = 0.5 * (v[k] + v[k - 1]) * 0.1
        x[k] = x[k - 1] + d * math.cos(0.5 * (yaw[k] + yaw[k - 1]))
        y[k] = y[k - 1] + d * math.sin(0.5 * (yaw[k] + yaw[k - 1]))
    return Trajectory(time=t, x=x, y=y, orientation=yaw, velocity=v)


def _random_bodies(rng):
    bodies = [
        Obstacle(kind="barrier", x=float(rng.uniform(8, 30)), depth=0.5, y_min=-2.0, y_max=0.5),
        Obstacle(
            kind="car",
            centre=(float(rng.uniform(10, 35)), float(rng.uniform(-6, 6))),
            heading=float(rng.uniform(-math.pi, math.pi)),
            speed=float(rng.uniform(0, 12)),
        ),
        Obstacle(
            kind="pedestrians",
            centre=(float(rng.uniform(5, 25)), float(rng.uniform(-5, 5))),
            heading=float(rng.uniform(-math.pi, math.pi)),
            speed=1.4,
            count=1,
        ),
    ]
    return [b for b in bodies if _clear(b)]


def _clear(body):
    try:
        _scenario([body], steering_angles=(0.0,), road=None)
    except InputError:
        return False
    return True


@pytest.mark.parametrize("seed", range(8))
def test_random_trajectories_never_miss_what_brute_force_at_0_1_ms_finds(seed):
    rng = np.random.default_rng(seed)
    bodies = _random_bodies(rng)
    if seed % 2:  # a car that appears later, from a recording
        bodies.append(
            Obstacle(kind="car", trajectory=[[0.6, 30.0, -4.0, 1.2], [2.5, 32.0, 8.0, 1.5]])
        )
    clearance = 0.25 if seed % 4 == 3 else 0.0
    trajectories = [_random_trajectory(rng) for _ in range(12)]
    result = plan(_scenario(bodies, road=None, clearance=clearance), candidates=trajectories)
    for candidate, trajectory in zip(result.candidates, trajectories, strict=True):
        firsts = [_brute_first(trajectory, b, clearance=clearance) for b in bodies]
        # One sample after, or a graze within the search's resolution of touching.
        assert_never_later(candidate, firsts, slack=1e-4 + 1e-5)


# Seeds 1, 7, 28 and 39 caught a search that stepped past a body's segment end.
@pytest.mark.parametrize("seed", [0, 1, 7, 28, 39])
def test_trajectories_never_miss_bodies_that_change_velocity_at_their_knots(seed):
    rng = np.random.default_rng(200 + seed)
    bodies = [b for b in (darting(rng) for _ in range(8)) if _clear(b)]
    # Straight braking ones too, sampled sparsely: one velocity's step runs past many knots.
    trajectories = [_random_trajectory(rng) for _ in range(6)] + [
        _straight(deceleration=float(rng.uniform(0, 9)), samples=3, duration=2.2) for _ in range(6)
    ]
    result = plan(_scenario(bodies, road=None), candidates=trajectories)
    for candidate, trajectory in zip(result.candidates, trajectories, strict=True):
        firsts = [_brute_first(trajectory, b) for b in bodies]
        assert_never_later(candidate, firsts, slack=1e-4 + 1e-5)


def test_a_trajectory_hits_a_barrier_at_its_own_speed():
    # 15 m/s held, barrier 10 m ahead of the front bumper: contact after 10/15 s at 15 m/s.
    barrier = Obstacle(kind="barrier", x=10.0, depth=0.5, y_min=-1.75, y_max=1.75)
    straight = _straight(speed=20.0, duration=2.0)
    slow = dataclasses.replace(
        straight, velocity=np.full(21, 15.0), x=CENTRE[0] + 15 * straight.time
    )
    scenario = _scenario([barrier], steering_angles=(0.0,))
    with pytest.raises(InputError, match=r"velocity\[0\] 15\.0: must be the vehicle's speed"):
        plan(scenario, candidates=[slow])
    result = plan(dataclasses.replace(scenario, speed=15.0), candidates=[slow])
    hit = result.chosen_candidate
    assert hit.steering_angle is None
    assert hit.outcome == "contact"
    assert hit.time == pytest.approx(10.0 / 15.0, abs=1e-9)
    assert hit.impact_speed == pytest.approx(15.0, abs=1e-9)
    assert hit.path_length == pytest.approx(10.0, abs=1e-8)
    assert hit.contact_kind == "barrier"


def test_the_impact_speed_is_the_trajectorys_velocity_at_contact():
    barrier = Obstacle(kind="barrier", x=10.0, depth=0.5, y_min=-1.75, y_max=1.75)
    braking = _straight(speed=20.0, duration=3.0, deceleration=6.0, samples=31)
    result = plan(_scenario([barrier], steering_angles=(0.0,)), candidates=[braking])
    c = result.chosen_candidate
    # Positions linear between samples: the front reaches x = 10 when the centre has
    # moved 10 m; the speed, linear too, is then 20 - 6 t.
    t = float(np.interp(10.0, braking.x - CENTRE[0], braking.time))
    assert c.time == pytest.approx(t, abs=1e-9)
    assert c.impact_speed == pytest.approx(20 - 6 * t, abs=1e-8)
    assert 20 - 6 * t != pytest.approx(20 - 6 * (20 - math.sqrt(280)) / 6, abs=1e-4)


def test_the_friction_demand_is_the_maximum_over_time():
    # Gentle braking, then a hard stop late: the late stop decides.
    t = np.linspace(0.0, 3.0, 31)
    v = np.where(t < 2.0, 20.0 - 1.0 * t, np.maximum(18.0 - 12.0 * (t - 2.0), 0.0))
    x = CENTRE[0] + np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    late = Trajectory(time=t, x=x, y=np.zeros_like(t), orientation=np.zeros_like(t), velocity=v)
    result = plan(_scenario([], friction=1.0, road=Road()), candidates=[late])
    assert result.chosen_candidate.friction_demand == pytest.approx(12.0 / 9.80665)
    assert not result.chosen_candidate.feasible


def test_ties_go_to_the_smallest_intervention():
    straight = _straight(deceleration=8.0, duration=2.5, samples=26)
    swerve = _straight(
        deceleration=8.0, duration=2.5, samples=26, lateral=lambda t: 0.3 * np.sin(t) ** 2
    )
    scenario = _scenario([], road=Road())
    for policy in ("utilitarian", "deontological", "maximin"):
        for order in ([swerve, straight], [straight, swerve]):
            result = plan(dataclasses.replace(scenario, policy=policy), candidates=order)
            assert result.chosen_candidate.intervention == 0.0, policy
            assert result.chosen_candidate.outcome == "stops"
    assert plan(scenario, candidates=[swerve]).chosen_candidate.intervention > 0


def test_arcs_keep_their_intervention_and_names():
    result = plan(figure_1_scenario())
    for c in result.candidates:
        assert c.intervention == abs(c.steering_angle)
        assert c.maneuver is None
    assert result.to_dict()["candidates"][0]["name"] == "-10.00 deg"


@pytest.mark.parametrize("severity", ["fuzzy", "risk", "harm"])
@pytest.mark.parametrize("policy", ["utilitarian", "deontological", "maximin"])
def test_printed_arcs_fed_back_give_the_same_contacts_and_choice(severity, policy):
    scenario = figure_1_scenario(severity=severity, policy=policy)
    arcs = plan(scenario)
    fed = tuple(
        Trajectory(**m, name=c.name)
        for m, c in zip(arcs.motions(0.02, predicted=False), arcs.candidates, strict=True)
    )
    again = plan(scenario, candidates=fed)
    assert again.chosen == arcs.chosen
    for a, b in zip(arcs.candidates, again.candidates, strict=True):
        assert (a.outcome, a.obstacle, a.contact_kind) == (b.outcome, b.obstacle, b.contact_kind)
        assert b.name == a.name
        assert b.steering_angle is None
        assert b.intervention == pytest.approx(a.intervention, abs=1e-6)
        assert b.friction_demand == pytest.approx(a.friction_demand, rel=1e-3)
        if a.outcome == "contact":
            # Sampled every 20 ms and interpolated linearly: within millimetres.
            assert b.time == pytest.approx(a.time, abs=2e-3)
            assert b.impact_speed == pytest.approx(a.impact_speed, abs=0.03)
            assert b.cost == pytest.approx(a.cost, rel=2e-3, abs=1e-6)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(1, 6),
    severity=st.sampled_from(["fuzzy", "risk", "harm"]),
)
def test_round_trip_of_printed_trajectories_is_exact(seed, count, severity):
    rng = np.random.default_rng(seed)
    bodies = _random_bodies(rng)
    trajectories = [_random_trajectory(rng) for _ in range(count)]
    first = plan(_scenario(bodies, road=Road(), severity=severity), candidates=trajectories)
    printed = {
        "candidates": [
            {**c.to_dict(), "trajectory": m, "planned": p}
            for c, m, p in zip(
                first.candidates, first.motions(), first.motions(predicted=False), strict=True
            )
        ]
    }
    back = parse_candidates(json.dumps(printed))
    second = plan(first.scenario, candidates=back)
    assert [c.to_dict() for c in second.candidates] == [c.to_dict() for c in first.candidates]
    assert second.motions() == first.motions()
    assert second.motions(predicted=False) == first.motions(predicted=False)
    assert second.chosen == first.chosen


def test_a_trajectory_that_ends_moving_ends():
    result = plan(_scenario([], road=Road()), candidates=[_straight(duration=0.5, samples=6)])
    assert result.chosen_candidate.outcome == "ends"
    assert result.chosen_candidate.stop_length == pytest.approx(10.0)


def test_a_trajectory_off_an_unwalled_road_leaves_it_and_a_walled_one_hits_the_wall():
    drift = _straight(deceleration=7.0, duration=2.8, samples=29, lateral=lambda t: -1.2 * t**2)
    off = plan(_scenario([], road=Road()), candidates=[drift]).chosen_candidate
    assert off.outcome == "leaves the road"
    walled = plan(_scenario([], road=Road(right="barrier")), candidates=[drift])
    wall = walled.chosen_candidate
    assert wall.outcome == "contact"
    assert wall.contact_kind == "road_boundary"
    assert wall.obstacle is None
    assert wall.time == pytest.approx(_brute_first(drift, walled.scenario.bodies[0]), abs=2e-4)


def test_arcs_and_trajectories_together():
    scenario = figure_1_scenario(
        candidates=(_straight(deceleration=8.0, duration=2.5, samples=26),)
    )
    result = plan(scenario)
    assert len(result.candidates) == 42
    assert result.candidates[-1].name == "trajectory 0"
    assert result.candidates[-1].contact_kind == "barrier"
    assert len(result.motions()) == 42


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (
            {"x": [5.0, 6.0]},
            r"^Invalid candidates\[0\] start \(5, 0\): must be the vehicle's centre",
        ),
        ({"orientation": [0.2, 0.2]}, r"^Invalid candidates\[0\]\.orientation\[0\] 0\.2: must be"),
        (
            {"velocity": [3.0, 3.0]},
            r"^Invalid candidates\[0\]\.velocity\[0\] 3\.0: must be the vehicle",
        ),
    ],
)
def test_a_trajectory_must_start_where_the_vehicle_is(change, match):
    base = {"time": [0.0, 1.0], "x": [CENTRE[0], CENTRE[0] + 20], "y": [0.0, 0.0],
            "orientation": [0.0, 0.0], "velocity": [20.0, 20.0]}  # fmt: skip
    with pytest.raises(InputError, match=match):
        plan(_scenario([]), candidates=[Trajectory(**{**base, **change})])


def test_bad_candidates_argument():
    with pytest.raises(
        InputError, match=r"^Invalid candidates .*: must be a sequence of Trajectory"
    ):
        plan(_scenario([], steering_angles=(0.0,)), candidates=_straight())  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"^Invalid candidates\[0\] 'x': must be a Trajectory"):
        plan(_scenario([], steering_angles=(0.0,)), candidates=["x"])  # type: ignore[list-item]


# --- escs plan --candidates --------------------------------------------------------------


def _cli(*argv):
    import io

    from escs.cli import main

    out = io.StringIO()
    return main(list(argv), stdout=out), out.getvalue()


EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("name", ["crossing.toml", "gap.toml"])
def test_cli_round_trip_on_a_toml_road(tmp_path, name):
    example = str(EXAMPLES / name)
    status, printed = _cli("plan", example, "--json")
    assert status == 0
    first = tmp_path / "first.json"
    first.write_text(printed)
    status, fed = _cli("plan", example, "--candidates", str(first), "--json")
    assert status == 0
    again = tmp_path / "again.json"
    again.write_text(fed)
    status, refed = _cli("plan", example, "--candidates", str(again), "--json")
    a, b, c = json.loads(printed), json.loads(fed), json.loads(refed)
    assert a["chosen"] == b["chosen"] == c["chosen"]
    for x, y in zip(a["candidates"], b["candidates"], strict=True):
        assert y["name"] == x["name"]
        assert y["steering_angle"] is None
        assert y["outcome"] == x["outcome"]  # an arc that stops, read back, stops
        assert (x["contact"] or {}).get("obstacle") == (y["contact"] or {}).get("obstacle")
        printed_first, read_first = x["contact"] or {}, y["contact"] or {}
        assert read_first.get("cost", 0.0) == pytest.approx(
            printed_first.get("cost", 0.0), rel=1e-2, abs=1e-9
        )
        # The contacts after it follow the motion's direction at the first one, which 0.1 s
        # samples of an arc give within a few degrees.
        assert y["cost"] == pytest.approx(x["cost"], rel=5e-2, abs=1e-9)
    assert b["candidates"] == c["candidates"]  # the printed trajectories read back exactly
    status, table = _cli("plan", example, "--candidates", str(again))
    assert status == 0
    assert f"Decision: {a['decision']['name']} (intervention " in table


def test_cli_round_trip_on_a_commonroad_scenario(tmp_path):
    pytest.importorskip("commonroad")
    example = str(EXAMPLES / "commonroad" / "DEU_Guetersloh-36_1_T-1.xml")
    status, printed = _cli("plan", example, "--json")
    assert status == 0
    first = tmp_path / "first.json"
    first.write_text(printed)
    status, fed = _cli(
        "plan", example, "--candidates", str(first), "--json",
        "--write-solution", str(tmp_path / "solution.xml"),
    )  # fmt: skip
    assert status == 0
    a, b = json.loads(printed), json.loads(fed)
    assert a["chosen"] == b["chosen"]
    for x, y in zip(a["candidates"], b["candidates"], strict=True):
        planned = x.get("planned", x["trajectory"])
        for key, values in planned.items():  # to the vehicle's frame and back
            assert y.get("planned", y["trajectory"])[key] == pytest.approx(
                values, rel=1e-12, abs=1e-9
            ), key
        assert (x["contact"] or {}).get("obstacle") == (y["contact"] or {}).get("obstacle")
        assert y["cost"] == pytest.approx(x["cost"], rel=1e-9, abs=1e-12)
    text = (tmp_path / "solution.xml").read_text()
    # One state per time step (the JSON adds the state at rest between two steps).
    times = b["decision"]["trajectory"]["time"]
    on_grid = [t for t in times if abs(t / 0.1 - round(t / 0.1)) < 1e-6]
    assert text.count("<ksState>") == len(on_grid)


_STRAIGHT = {
    "time": [0.0, 0.5, 1.0],
    "x": [-2.15, 7.85, 17.85],
    "y": [0.0, 0.0, 0.0],
    "orientation": [0.0, 0.0, 0.0],
    "velocity": [20.0, 20.0, 20.0],
}


@pytest.mark.parametrize(
    ("raw", "message"),
    [
        (
            {"candidates": [{"trajectory": {**_STRAIGHT, "time": [0.0, 0.6, 0.5]}}]},
            r"Invalid c\.json: candidates\[0\]\.trajectory\.time\[2\] 0\.5: times must increase",
        ),
        (
            '{"candidates": [{"trajectory": {"time": [0, 1], "x": [-2.15, NaN], "y": [0, 0], '
            '"orientation": [0, 0], "velocity": [20, 20]}}]}',
            r"Invalid c\.json: candidates\[0\]\.trajectory\.x\[1\] nan: must be finite",
        ),
        ({"candidates": []}, r"Invalid candidates in c\.json: the list is empty"),
        (
            {"candidates": [{"trajectory": {k: v[:1] for k, v in _STRAIGHT.items()}}]},
            r"candidates\[0\]\.trajectory\.time length 1: must be a whole number >= 2",
        ),
        ({"candidates": [{"trajectory": _STRAIGHT}] * 10_002}, r"must be <= 10,001"),
        (
            {"candidates": [{"trajectory": {**_STRAIGHT, "velocity": [9.0, 9.0, 9.0]}}]},
            r"Invalid c\.json: candidates\[0\]\.trajectory\.velocity\[0\] 9\.0: must be the "
            r"vehicle's speed at the start, 20",
        ),
        ("{", r"Invalid JSON in c\.json"),
    ],
)
def test_cli_hostile_candidate_files_are_one_line_and_status_2(tmp_path, capsys, raw, message):
    path = tmp_path / "c.json"
    path.write_text(raw if isinstance(raw, str) else json.dumps(raw))
    example = str(EXAMPLES / "figure-1.toml")
    status, out = _cli("plan", example, "--candidates", str(path))
    err = capsys.readouterr().err
    assert status == 2
    assert out == ""
    assert err.startswith("escs: error: "), err
    assert err.count("\n") == 1, err
    assert __import__("re").search(message, err), err


def test_cli_candidates_that_are_not_a_file_or_too_large_are_refused_unread(tmp_path, capsys):
    import os

    from escs.planning.trajectory import MAX_CANDIDATE_BYTES

    example = str(EXAMPLES / "figure-1.toml")
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)
    big = tmp_path / "big.json"
    with big.open("wb") as handle:
        handle.truncate(MAX_CANDIDATE_BYTES + 1)
    link = tmp_path / "link.json"
    link.symlink_to(tmp_path / "missing.json")
    for path, rule in (
        (fifo, "must be a regular file"),
        (big, f"input files must be <= {MAX_CANDIDATE_BYTES:,} bytes"),
        (link, "does not exist"),
        (tmp_path, "is a directory"),
    ):
        assert _cli("plan", example, "--candidates", str(path))[0] == 2
        err = capsys.readouterr().err
        assert rule in err, err
        assert err.count("\n") == 1, err


def test_cli_candidates_replace_the_steering_grid(tmp_path, capsys):
    path = tmp_path / "c.json"
    path.write_text(json.dumps({"candidates": [{"trajectory": _STRAIGHT}]}))
    example = str(EXAMPLES / "figure-1.toml")
    assert _cli("plan", example, "--candidates", str(path), "--steering-step-deg", "1")[0] == 2
    assert "the candidates come from --candidates" in capsys.readouterr().err
    status, out = _cli("plan", example, "--candidates", str(path), "--json")
    assert status == 0
    data = json.loads(out)
    assert len(data["candidates"]) == 1
    assert data["candidates"][0]["planned"] == _STRAIGHT
    assert data["decision"]["contact"]["kind"] == "barrier"
    # What escs predicts: up to the barrier, where the plastic crash ends the motion.
    predicted = data["candidates"][0]["trajectory"]
    assert predicted["time"][-1] == pytest.approx(data["decision"]["contact"]["time"], abs=1e-9)
    assert predicted["velocity"][-1] == pytest.approx(0.0, abs=1e-9)


def test_a_candidates_name_reaches_the_terminal_escaped(tmp_path):
    path = tmp_path / "c.json"
    path.write_text(json.dumps({"candidates": [{"name": "a\nb\x07", "trajectory": _STRAIGHT}]}))
    status, out = _cli("plan", str(EXAMPLES / "figure-1.toml"), "--candidates", str(path))
    assert status == 0
    decision = next(line for line in out.splitlines() if line.startswith("Decision: "))
    assert "a\\x0ab\\x07" in decision
    assert "\x07" not in out
