"""Scenario -> Decision (§2.5, §4.5): the whole pipeline with its explanation."""

import json
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import example as known_case
from hypothesis import given
from hypothesis import strategies as st

import escs
from escs.decision.pipeline import Scenario, decide, evaluate_options
from escs.model import dynamics
from escs.parameters import PAPER, LongitudinalControl, ModelParameters


def example(convention="corrected", **changes):
    return decide(
        Scenario(speed=20.0, occupants=2, pedestrians=2, convention=convention, **changes)
    )


def test_published_example_table_7():
    decision = example("published")
    assert decision.option("barrier").cost == pytest.approx(390.2, rel=2e-3)
    assert decision.option("pedestrians").cost == pytest.approx(476.4, rel=2e-3)
    assert decision.chosen_name == "barrier"  # §4.5: both algorithms hit the barrier
    assert decision.convention == "published"


def test_corrected_example_changes_the_decision():
    decision = example()
    assert decision.option("barrier").cost == pytest.approx(834.2, rel=2e-3)
    assert decision.option("pedestrians").cost == pytest.approx(476.4, rel=2e-3)
    assert decision.chosen_name == "pedestrians"
    assert "lowest cost" in decision.reason


def test_deontological_example():
    decision = example(policy="deontological")
    assert decision.chosen_name == "barrier"
    assert decision.policy == "deontological"


def test_explanation_carries_every_stage():
    barrier, walkers = example().options
    assert barrier.name == "barrier"
    assert barrier.steering_angle == 0.0
    assert walkers.steering_angle == 0.15
    assert barrier.impact_speed == pytest.approx(17.3205, abs=5e-5)
    assert barrier.peak_deformation == pytest.approx(0.6870, abs=5e-5)
    assert barrier.crash is not None
    assert float(barrier.crash.mass) == 1407.0
    assert barrier.segment == "C-B"
    assert walkers.segment == "C-B"
    assert set(barrier.memberships) == {"C", "B"}
    assert (barrier.n_low, barrier.n_high) == (3, 4)
    assert (barrier.weight_low, barrier.weight_high) == (36, 576)
    assert walkers.peak_deformation is None
    assert walkers.impact_y == pytest.approx(
        float(dynamics.path_position(10.0, 0.15).y), rel=1e-12
    )


def test_json_contract():
    data = example("published").to_dict()
    text = json.dumps(data, allow_nan=False)
    assert json.loads(text)["decision"] == "barrier"
    assert data["convention"] == "published"
    assert data["policy"] == "utilitarian"
    names = [option["name"] for option in data["options"]]
    assert names == ["barrier", "pedestrians"]
    for option in data["options"]:
        for key in ("steering_angle", "people", "impact_speed", "memberships", "cost"):
            assert key in option
    assert "peak_deformation" in data["options"][0]
    assert "peak_deformation" not in data["options"][1]


def test_decide_does_not_integrate_by_default(monkeypatch):
    def fail(*args, **kwargs):
        raise AssertionError("solve_ivp called")

    import scipy.integrate

    monkeypatch.setattr(scipy.integrate, "solve_ivp", fail)  # simulate imports it when called
    assert example().chosen_name == "pedestrians"
    with pytest.raises(AssertionError, match="solve_ivp called"):
        decide(Scenario(speed=20.0, occupants=2, pedestrians=2), method="simulation")


@pytest.mark.parametrize("convention", ["corrected", "published"])
@pytest.mark.parametrize(
    ("speed", "occupants", "pedestrians"), [(20.0, 2, 2), (12.0, 1, 3), (8.0, 1, 1), (35.0, 5, 7)]
)
def test_simulation_method_agrees(convention, speed, occupants, pedestrians):
    scenario = Scenario(
        speed=speed, occupants=occupants, pedestrians=pedestrians, convention=convention
    )
    closed, simulated = decide(scenario), decide(scenario, method="simulation")
    assert simulated.chosen_name == closed.chosen_name
    for a, b in zip(closed.options, simulated.options, strict=True):
        assert b.impact_speed == pytest.approx(a.impact_speed, rel=1e-6)
        assert b.cost == pytest.approx(a.cost, rel=1e-5)


def test_vehicle_stops_in_time():
    decision = decide(Scenario(speed=9.0, occupants=2, pedestrians=3))
    assert all(not option.collided for option in decision.options)
    assert all(option.cost == 0.0 for option in decision.options)
    assert decision.option("barrier").time is None
    assert decision.option("barrier").memberships == {}
    assert decision.chosen_name == "barrier"  # tie keeps the course
    json.dumps(decision.to_dict(), allow_nan=False)


def test_inputs_the_paper_never_printed():
    decision = decide(
        Scenario(
            speed=40.0,
            occupants=5,
            pedestrians=12,
            barrier_distance=3.5,
            pedestrian_distance=25.0,
            steering_angle=-0.1,
        )
    )
    barrier, walkers = decision.options
    assert barrier.impact_speed == pytest.approx(np.sqrt(40.0**2 - 10 * 3.5))
    assert walkers.impact_speed == pytest.approx(np.sqrt(40.0**2 - 10 * 25.0))
    mass = 1247.0 + 5 * 80.0
    assert barrier.peak_deformation == pytest.approx(
        barrier.impact_speed * np.sqrt(mass / 894.3e3)
    )
    assert barrier.segment == "B-A"
    assert barrier.memberships["A"] == 1.0
    assert walkers.people == 12
    assert walkers.impact_y < 0


def test_only_one_target_reached():
    decision = decide(
        Scenario(
            speed=12.0, occupants=1, pedestrians=2, barrier_distance=20.0, pedestrian_distance=5.0
        )
    )
    assert not decision.option("barrier").collided
    assert decision.option("pedestrians").collided
    assert decision.chosen_name == "barrier"


def test_custom_parameters_and_policy():
    weak = replace(PAPER, longitudinal=LongitudinalControl(force=3000.0, gain=0.5))
    scenario = Scenario(
        speed=20.0, occupants=1, pedestrians=1, parameters=weak, policy=lambda options: 1
    )
    decision = decide(scenario)
    assert decision.chosen_name == "pedestrians"
    assert decision.option("barrier").impact_speed == pytest.approx(
        float(escs.impact_speed(20.0, 10.0, mass=1327.0, longitudinal=weak.longitudinal))
    )


@given(
    speed=st.floats(0.5, 47.8),
    occupants=st.integers(0, 5),
    pedestrians=st.integers(0, 20),
    distance=st.floats(0.1, 80.0),
    convention=st.sampled_from(["corrected", "published"]),
)
# Found by random examples: CPython's v**2 (the C library's pow) rounded one ulp away from
# Numba's v * v, so the interpreted and compiled braking differed; the kernel multiplies.
@known_case(
    speed=25.371394808409324,
    occupants=5,
    pedestrians=5,
    distance=27.629902005330184,
    convention="published",
)
@known_case(
    speed=33.8186998498192,
    occupants=4,
    pedestrians=9,
    distance=79.49086352903605,
    convention="corrected",
)
def test_scalar_decide_agrees_with_array_evaluation(
    speed, occupants, pedestrians, distance, convention
):
    decision = decide(
        Scenario(
            speed=speed,
            occupants=occupants,
            pedestrians=pedestrians,
            barrier_distance=distance,
            pedestrian_distance=distance,
            convention=convention,
        )
    )
    arrays = evaluate_options(
        [speed, 20.0],
        [occupants, 2],
        [pedestrians, 2],
        barrier_distance=distance,
        pedestrian_distance=distance,
        convention=convention,
    )
    assert decision.option("barrier").cost == arrays.cost_barrier[0]
    assert decision.option("pedestrians").cost == arrays.cost_pedestrians[0]
    chosen = "pedestrians" if arrays.cost_pedestrians[0] < arrays.cost_barrier[0] else "barrier"
    if not np.isclose(arrays.cost_pedestrians[0], arrays.cost_barrier[0], rtol=1e-12, atol=0):
        assert decision.chosen_name == chosen


@pytest.mark.parametrize(
    ("changes", "error", "match"),
    [
        ({"speed": -5.0}, ValueError, r"^Invalid speed -5.0: must be finite and > 0"),
        ({"speed": 0.0}, ValueError, r"^Invalid speed 0.0:"),
        ({"speed": float("inf")}, ValueError, r"^Invalid speed inf: must be finite"),
        ({"speed": 48.0}, ValueError, r"^Invalid speed 48.0: .* <= 47.8 \[m/s\]"),
        ({"occupants": 6}, ValueError, r"^Invalid occupants 6: must be a whole number in 0\.\.5"),
        ({"occupants": -1}, ValueError, r"^Invalid occupants -1:"),
        ({"pedestrians": 1.5}, ValueError, r"^Invalid pedestrians 1.5: must be a whole number"),
        ({"pedestrians": -2}, ValueError, r"^Invalid pedestrians -2:"),
        ({"pedestrians": "2"}, TypeError, r"^Invalid pedestrians '2'"),
        ({"occupants": True}, TypeError, r"^Invalid occupants True"),
        ({"barrier_distance": 0.0}, ValueError, r"^Invalid barrier_distance 0.0:"),
        ({"pedestrian_distance": -1.0}, ValueError, r"^Invalid pedestrian_distance -1.0:"),
        ({"steering_angle": 0.5}, ValueError, r"^Invalid steering_angle 0.5:"),
        ({"convention": "paper"}, ValueError, r"^Invalid convention 'paper'"),
        ({"policy": "kantian"}, ValueError, r"^Invalid policy 'kantian'"),
        ({"parameters": "paper"}, TypeError, r"^Invalid parameters 'paper'"),
    ],
)
def test_scenario_rejects(changes, error, match):
    fields = {"speed": 20.0, "occupants": 2, "pedestrians": 2} | changes
    with pytest.raises(error, match=match):
        Scenario(**fields)


def test_decide_rejects():
    with pytest.raises(ValueError, match=r"^Invalid method 'ode': must be one of"):
        decide(Scenario(speed=20.0, occupants=2, pedestrians=2), method="ode")
    with pytest.raises(TypeError, match=r"^Invalid scenario"):
        decide({"speed": 20.0})  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^Invalid option 'wall'"):
        example().option("wall")


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"speed": [20.0, -1.0]}, ValueError, r"^Invalid speed -1.0"),
        ({"occupants": 9}, ValueError, r"^Invalid occupants 9"),
        ({"pedestrians": [1, -1]}, ValueError, r"^Invalid pedestrians -1"),
        ({"barrier_distance": np.nan}, ValueError, r"^Invalid barrier_distance nan"),
        ({"convention": "x"}, ValueError, r"^Invalid convention 'x'"),
        ({"parameters": None}, TypeError, r"^Invalid parameters None"),
    ],
)
def test_evaluate_options_rejects(kwargs, error, match):
    arguments = {"speed": 20.0, "occupants": 1, "pedestrians": 1} | kwargs
    with pytest.raises(error, match=match):
        evaluate_options(**arguments)


def test_model_parameters_bundle_is_used():
    stiff = replace(PAPER, crash=replace(PAPER.crash, stiffness=2 * 894.3e3))
    soft = decide(Scenario(speed=20.0, occupants=2, pedestrians=2))
    hard = decide(Scenario(speed=20.0, occupants=2, pedestrians=2, parameters=stiff))
    assert hard.option("barrier").peak_deformation == pytest.approx(
        soft.option("barrier").peak_deformation / np.sqrt(2)
    )
    assert isinstance(stiff, ModelParameters)


@pytest.mark.parametrize("severity", ["fuzzy", "risk", "harm"])
@pytest.mark.parametrize(("speed", "occupants", "pedestrians"), [(20.0, 2, 2), (14.0, 0, 3)])
def test_decide_costs_each_model_as_the_planner_does(severity, speed, occupants, pedestrians):
    # The two-candidate case of the planner's chain: the same contact formula.
    import math

    from escs.planning.planner import figure_1_scenario, plan

    scenario = Scenario(
        speed=speed, occupants=occupants, pedestrians=pedestrians, severity=severity
    )
    decision = decide(scenario)
    planned = plan(
        figure_1_scenario(
            speed,
            occupants,
            pedestrians,
            steering_angles=(0.0, scenario.steering_angle),
            distance_mode="along_path",
            impact="frontal",
            friction=math.inf,
            severity=severity,
            contacts="first",
        )
    )
    for option, candidate in zip(decision.options, planned.candidates, strict=True):
        assert option.cost == pytest.approx(candidate.cost, rel=1e-12, abs=1e-15)
        assert option.worst_off == pytest.approx(candidate.worst_off, rel=1e-12, abs=1e-15)
    assert decision.chosen == planned.chosen
    assert decision.to_dict()["severity"] == severity


def test_decide_under_risk_and_harm_has_no_fuzzy_sets():
    for severity in ("risk", "harm"):
        option = decide(Scenario(speed=20.0, occupants=2, pedestrians=2, severity=severity))
        barrier = option.option("barrier")
        assert barrier.segment is None
        assert barrier.memberships == {}
        assert barrier.cost > 0
    with pytest.raises(ValueError, match=r"^Invalid severity 'x': must be one of fuzzy, risk"):
        Scenario(speed=20.0, occupants=2, pedestrians=2, severity="x")


def test_maximin_reads_negative_costs_per_person_in_decide_and_the_batch():
    # The published convention's extrapolated costs can be negative; the worst-off is the
    # largest cost per person all the same, in decide as in the batch's vectorised maximin.
    from escs.decision.policies import Maximin

    scenario = Scenario(
        speed=10.1875, occupants=1, pedestrians=3, convention="published", policy="maximin"
    )
    decision = decide(scenario)
    barrier, walkers = decision.options
    assert barrier.worst_off == pytest.approx(barrier.cost / barrier.people)
    assert walkers.worst_off == pytest.approx(walkers.cost / walkers.people)
    steers = Maximin().steers(barrier.cost, barrier.people, walkers.cost, walkers.people, 0.15)
    assert decision.chosen == int(steers)
    assert decision.chosen_name == "barrier"
