"""Lane changes with braking: the quintic, the motion, the options, the checker."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from escs import InputError, Obstacle, Road, plan
from escs.kernel import formulas as f
from escs.kernel.compiled import braking_at_times
from escs.planning.maneuvers import (
    BRAKING_LEVELS,
    LANE_CHANGE_DURATIONS,
    SAMPLE_STEP,
    braking_profile,
    lane_changes,
)
from escs.planning.planner import expanded, figure_1_scenario
from escs.planning.scenario import _braking_law
from escs.planning.scenario_file import parse_scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize(("offset", "slope", "target"), [(0.0, 0.0, 3.5), (0.4, -0.05, -3.0)])
def test_the_quintic_meets_its_ends_and_its_derivatives_are_its_own(offset, slope, target):
    length = 30.0
    u = np.linspace(0.0, length, 30_001)
    d, first, second = np.array([f.quintic(x, length, offset, slope, target) for x in u]).T
    assert (d[0], first[0], second[0]) == pytest.approx((offset, slope, 0.0), abs=1e-12)
    assert (d[-1], first[-1], second[-1]) == (target, 0.0, 0.0)
    # The derivatives agree with finite differences of the offset itself.
    assert np.gradient(d, u)[1:-1] == pytest.approx(first[1:-1], abs=1e-6)
    assert np.gradient(first, u)[1:-1] == pytest.approx(second[1:-1], abs=1e-6)
    # The minimum-jerk form for no initial slope: 10 s^3 - 15 s^4 + 6 s^5.
    if slope == 0.0:
        s = u / length
        assert d == pytest.approx(offset + (target - offset) * (10 * s**3 - 15 * s**4 + 6 * s**5))


def test_full_braking_is_the_papers_law():
    scenario = figure_1_scenario()
    profile = braking_profile(scenario)
    distance, speed = np.empty(profile.time.size), np.empty(profile.time.size)
    braking_at_times(20.0, profile.time, _braking_law(scenario), distance, speed)
    assert profile.distance == pytest.approx(distance, abs=1e-12)
    assert profile.speed[:-1] == pytest.approx(speed[:-1], abs=1e-12)
    assert profile.time[-1] == pytest.approx(scenario.stop_time)
    assert np.diff(profile.time)[:-1] == pytest.approx(SAMPLE_STEP)
    # The stated acceleration is the law's, and the speed's own rate of change.
    rates = np.diff(profile.speed) / np.diff(profile.time)
    assert rates[1:-2] == pytest.approx(
        0.5 * (profile.acceleration[1:-3] + profile.acceleration[2:-2]), rel=0.02
    )
    half = braking_profile(scenario, 0.5)
    assert half.time[-1] > profile.time[-1]


def test_a_lane_change_starts_at_the_vehicle_and_ends_parallel_in_the_other_lane():
    scenario = figure_1_scenario()
    changes = lane_changes(scenario)
    assert len(changes) == len(LANE_CHANGE_DURATIONS) * len(BRAKING_LEVELS)
    centre = scenario.vehicle.start[0] + scenario.vehicle.middle
    for t in changes:
        assert (t.x[0], t.y[0], t.orientation[0], t.velocity[0]) == (centre, 0.0, 0.0, 20.0)
        assert t.y[-1] == pytest.approx(3.5, abs=1e-9)
        assert t.orientation[-1] == pytest.approx(0.0, abs=1e-9)
        assert t.velocity[-1] == 0.0
        assert t.name.startswith("lane change to lane 1 (+3.50 m) in ")


def test_a_lane_changes_stated_curvature_and_friction_are_its_motions():
    # Independent of the stated values: the positions' own derivatives.
    scenario = figure_1_scenario()
    t = next(c for c in lane_changes(scenario) if "2 s, full" in c.name)
    step = np.hypot(np.diff(t.x), np.diff(t.y))
    heading = np.arctan2(np.diff(t.y), np.diff(t.x))
    # Curvature from the turn of the chords over the distance between their midpoints.
    turn = np.diff(heading) / (0.5 * (step[1:] + step[:-1]))
    moving = step[1:] > 0.05
    assert turn[moving] == pytest.approx(t.curvature[1:-1][moving], abs=2e-3)
    # The most friction: lateral v^2 kappa with the braking, against the positions'
    # second derivative in time.
    vx, vy = np.gradient(t.x, t.time), np.gradient(t.y, t.time)
    ax, ay = np.gradient(vx, t.time), np.gradient(vy, t.time)
    measured = np.hypot(ax, ay)[2:-3].max() / f.STANDARD_GRAVITY
    assert t.friction_demand() == pytest.approx(measured, rel=0.03)


def test_steeper_than_45_degrees_is_left_out():
    slow = figure_1_scenario(speed=3.0)
    for t in lane_changes(slow):
        assert np.abs(np.diff(t.y) / np.diff(t.x)).max() <= 1.0 + 1e-6
    assert len(lane_changes(slow)) < len(LANE_CHANGE_DURATIONS) * len(BRAKING_LEVELS)


@pytest.mark.parametrize(
    ("maneuvers", "arcs", "changes"), [("arcs", 41, 0), ("lane-change", 1, 9), ("all", 41, 9)]
)
def test_maneuvers_choose_the_candidates(maneuvers, arcs, changes):
    scenario = figure_1_scenario(maneuvers=maneuvers)
    result = plan(scenario)
    assert len(result.candidates) == arcs + changes
    assert sum(c.steering_angle is None for c in result.candidates) == changes
    assert result.scenario.maneuvers == "arcs"  # expanded into explicit candidates
    if maneuvers == "lane-change":
        assert result.candidates[0].steering_angle == 0.0


def test_the_papers_numbers_stay_with_the_default():
    assert plan(figure_1_scenario()).to_dict() == plan(expanded(figure_1_scenario())).to_dict()


def test_a_lane_change_avoids_the_barrier_the_arcs_hit():
    # A barrier in the vehicle's lane 25 m ahead; the left lane is free.
    scenario = replace(
        figure_1_scenario(
            barrier_ahead=25.0, pedestrians=0, pedestrians_ahead=60.0, maneuvers="all",
            friction=1.0,
        ),
        road=Road(left="barrier", right="barrier"),
    )  # fmt: skip
    result = plan(scenario)
    chosen = result.chosen_candidate
    assert chosen.steering_angle is None
    assert chosen.outcome == "stops"
    assert chosen.feasible
    assert result.candidates[20].contact_kind == "barrier"  # straight on


def test_maneuvers_from_a_scenario_file_and_the_command_line(capsys):
    text = (EXAMPLES / "three-lanes.toml").read_text()
    scenario = parse_scenario(text + '\n[planner]\nmaneuvers = "all"\n')
    assert scenario.maneuvers == "all"
    with pytest.raises(
        InputError,
        match=r"planner\.maneuvers 'some' in <string>: must be one of arcs, lane-change",
    ):
        parse_scenario(text + '\n[planner]\nmaneuvers = "some"\n')
    from escs.cli import main

    assert main(["plan", str(EXAMPLES / "three-lanes.toml"), "--maneuvers", "lane-change"]) == 0
    out = capsys.readouterr().out
    assert "lane change to lane 0 (-3.50 m) in 2 s, full braking" in out
    assert "manoeuvre" in out
    assert main(["plan", str(EXAMPLES / "three-lanes.toml"), "--maneuvers", "x"]) == 2
    assert "Invalid maneuvers 'x'" in capsys.readouterr().err


def test_lane_changes_need_a_road():
    scenario = replace(figure_1_scenario(), road=None, maneuvers="lane-change")
    with pytest.raises(InputError, match=r"^Invalid maneuvers for 'Figure 1': lane changes need"):
        plan(scenario)


def test_walls_and_moving_users_are_met_by_lane_changes():
    truck = Obstacle(kind="truck", centre=(60.0, 3.5), heading=math.pi, speed=15.0)
    scenario = replace(
        figure_1_scenario(maneuvers="lane-change"), obstacles=(truck,), road=Road(left="barrier")
    )
    result = plan(scenario)
    kinds = {c.contact_kind for c in result.candidates if c.steering_angle is None}
    assert "truck" in kinds


@pytest.mark.parametrize(
    "path",
    sorted((EXAMPLES / "commonroad").glob("*.xml")),
    ids=lambda p: p.stem,
)
def test_lane_changes_agree_with_the_drivability_checker(path):
    pytest.importorskip("commonroad_dc")
    from test_commonroad import _agree  # escs's contact never later than the checker's

    from escs.planning.commonroad import load_commonroad

    same, total = _agree(load_commonroad(path, options={"maneuvers": "lane-change"}))
    assert same >= 0.8 * total  # escs may also find grazes between the checker's samples


def test_the_explorer_plans_lane_changes():
    pytest.importorskip("starlette")
    from escs.explore.app import plan_json

    out = plan_json({"example": "three-lanes.toml", "maneuvers": "lane-change"})
    assert len(out["candidates"]) == 19
    assert out["decision"]["steering_deg"] is None
    assert out["decision"]["name"].startswith("lane change to lane ")
    assert all(len(row["path"]["x"]) >= 2 for row in out["candidates"])


def test_a_crawl_has_no_lane_change():
    # At 0.5 m/s the vehicle stops within 3 cm: a 3.5 m change would be a sideways crab.
    assert lane_changes(figure_1_scenario(speed=0.5)) == ()


def test_lane_changes_of_a_recorded_vehicle_on_a_short_lanelet(capsys):
    pytest.importorskip("commonroad_dc")
    from escs.cli import main

    path = EXAMPLES / "commonroad" / "USA_US101-3_3_S-1.xml"
    argv = ["plan", str(path), "--ego", "298", "--at", "0", "--maneuvers", "all"]
    assert main(argv) == 0  # the lanelets end before the vehicle stops: straight on beyond
    assert "lane change to lanelet " in capsys.readouterr().out


def test_the_explorer_plans_lane_changes_on_commonroad():
    pytest.importorskip("starlette")
    pytest.importorskip("commonroad_dc")
    from escs.explore.app import plan_json

    out = plan_json({"example": "USA_Lanker-1_1_T-1.xml", "maneuvers": "all"})
    assert any(row["steering_deg"] is None for row in out["candidates"])
