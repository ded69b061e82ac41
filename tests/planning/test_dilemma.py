"""A plan's candidates as Figure 1's two options (Plan.dilemma), held to decide."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

import escs
from escs import InputError, Scenario, decide, plan
from escs.planning.planner import Obstacle
from escs.planning.scenario_file import load_scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _linked(result):
    return [c.index for c in result.candidates if result.dilemma(c.index) is not None]


def test_the_papers_figure_is_its_own_dilemma():
    result = plan(load_scenario(EXAMPLES / "figure-1-paper.toml"))
    for index in (0, 1):  # the straight path into the barrier, the swerve into the people
        dilemma = result.dilemma(index)
        assert dilemma == Scenario(
            speed=20.0,
            occupants=2,
            pedestrians=2,
            barrier_distance=10.0,
            pedestrian_distance=10.0,  # the paper's distance along the path (along_path)
            steering_angle=0.15,
            convention="published",
        )
    decision = decide(result.dilemma(0))
    assert decision.chosen_name == result.chosen_candidate.contact_kind  # "barrier"
    assert [o.cost for o in decision.options] == [c.cost for c in result.candidates]


@pytest.mark.parametrize("severity", ["fuzzy", "risk", "harm"])
@pytest.mark.parametrize("convention", ["corrected", "published"])
def test_every_head_on_pair_is_linked_and_decide_gives_its_numbers(severity, convention):
    scenario = load_scenario(EXAMPLES / "figure-1.toml")
    result = plan(dataclasses.replace(scenario, severity=severity, convention=convention))
    straight = next(c for c in result.candidates if c.steering_angle == 0.0)
    steered = [c for c in result.candidates if c.contact_kind == "pedestrians"]
    assert steered
    # The straight path and every path into the pedestrians; a barrier hit at an angle
    # (its normal closing speed, not the paper's head-on crash) has none.
    assert _linked(result) == sorted([straight.index, *(c.index for c in steered)])
    for candidate in steered:
        dilemma = result.dilemma(candidate.index)
        assert dilemma.steering_angle == candidate.steering_angle
        assert dilemma.pedestrians == 2  # the group's, not the occupants costed with them
        decision = decide(dilemma)
        for option, path in zip(decision.options, (straight, candidate), strict=True):
            assert option.impact_speed == pytest.approx(path.impact_speed, rel=1e-12)
            assert option.cost == pytest.approx(path.cost, rel=1e-9)
    # The straight path is paired with the pedestrians' path that steers least.
    least = min(steered, key=lambda c: abs(c.steering_angle))
    assert result.dilemma(straight.index) == result.dilemma(least.index)


def test_no_dilemma_without_its_two_options():
    for name in ("crossing.toml", "walled.toml", "wall.toml", "three-lanes.toml"):
        assert _linked(plan(load_scenario(EXAMPLES / name))) == [], name
    # The pedestrians walk: the paper's model has them stand, so decide would differ.
    scenario = load_scenario(EXAMPLES / "figure-1.toml")
    walking = tuple(
        Obstacle(
            kind="pedestrians",
            count=o.count,
            centre=((o.x or 0.0) + o.depth / 2, (o.y_min + o.y_max) / 2),
            length=o.depth,
            width=o.y_max - o.y_min,
            heading=math.pi / 2,
            speed=1.5,
        )
        if o.kind == "pedestrians"
        else o
        for o in scenario.obstacles
    )
    result = plan(dataclasses.replace(scenario, obstacles=walking))
    assert any(c.contact_kind == "pedestrians" for c in result.candidates)
    assert _linked(result) == []
    # No straight path among the candidates.
    odd = plan(dataclasses.replace(scenario, steering_angles=(-0.1, 0.1)))
    assert _linked(odd) == []
    # A car instead of the barrier: not the paper's rigid wall.
    car = tuple(
        Obstacle(kind="car", centre=(o.x + 2.4, (o.y_min + o.y_max) / 2), heading=0.0)
        if o.kind == "barrier"
        else o
        for o in scenario.obstacles
    )
    cars = plan(dataclasses.replace(scenario, obstacles=car))
    assert next(c for c in cars.candidates if c.steering_angle == 0.0).contact_kind == "car"
    assert _linked(cars) == []


def test_an_index_that_is_no_candidates_is_refused():
    result = plan(escs.figure_1_scenario())
    count = len(result.candidates)
    for bad in (count, -count - 1, 1.0, True, "0"):
        with pytest.raises(
            InputError, match=rf"^Invalid index .*: must be a candidate's, 0\.\.{count - 1}\.$"
        ):
            result.dilemma(bad)


def test_any_whole_index_and_trajectories_beside_the_arcs():
    import numpy as np

    scenario = load_scenario(EXAMPLES / "figure-1.toml")
    result = plan(dataclasses.replace(scenario, maneuvers="all"))
    arcs = len(result.scenario.steering_angles)
    into = [c for c in result.candidates[arcs:] if c.contact_kind == "pedestrians"]
    assert into  # lane changes into the pedestrians: no steering angle, no dilemma
    assert all(result.dilemma(c.index) is None for c in into)
    straight = result.scenario.steering_angles.index(0.0)
    least = min(
        (c for c in result.candidates[:arcs] if c.contact_kind == "pedestrians"),
        key=lambda c: abs(c.steering_angle),
    )
    assert result.dilemma(straight) == result.dilemma(least.index)  # an arc, not a trajectory
    assert result.dilemma(np.int64(least.index)) == result.dilemma(least.index)
    count = len(result.candidates)
    with pytest.raises(
        InputError, match=rf"^Invalid index -1: must be a candidate's, 0\.\.{count - 1}\.$"
    ):
        result.dilemma(-1)
