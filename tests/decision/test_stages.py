"""The severity stage of one's own: the same chain, any cost of a contact."""

import math

import numpy as np
import pytest

from escs import InputError, Scenario, decide
from escs.decision.batch import evaluate
from escs.decision.stages import STAGES, ContactFacts, stage_name
from escs.model.cost import deformation_cost, pedestrian_cost
from escs.planning.planner import figure_1_scenario, plan


def paper(facts: ContactFacts) -> float:
    """The paper's fuzzy cost, from the public cost functions (Eqs. 22-23)."""
    if facts.vulnerable:
        return float(pedestrian_cost(facts.relative_speed, facts.other_people))
    return float(deformation_cost(facts.deformation, facts.occupants))


@pytest.mark.parametrize("speed", [8.0, 14.0, 20.0, 26.0])
@pytest.mark.parametrize(("occupants", "pedestrians"), [(1, 1), (2, 4), (0, 3), (5, 0)])
def test_a_callable_equal_to_the_paper_decides_as_the_paper(speed, occupants, pedestrians):
    named = decide(Scenario(speed=speed, occupants=occupants, pedestrians=pedestrians))
    own = decide(
        Scenario(speed=speed, occupants=occupants, pedestrians=pedestrians, severity=paper)
    )
    for a, b in zip(named.options, own.options, strict=True):
        assert b.cost == pytest.approx(a.cost, rel=1e-12, abs=1e-12)
    assert own.chosen == named.chosen
    assert own.to_dict()["severity"] == "paper"


def test_the_planner_runs_the_same_stage_on_every_contact():
    scenario = figure_1_scenario(speed=20.0, occupants=2, pedestrians=2)
    named = plan(scenario)
    seen: list[ContactFacts] = []

    def recorded(facts: ContactFacts) -> float:
        seen.append(facts)
        return paper(facts)

    from dataclasses import replace

    own = plan(replace(scenario, severity=recorded))
    np.testing.assert_allclose(
        [c.cost for c in own.candidates], [c.cost for c in named.candidates], rtol=1e-12
    )
    assert own.chosen == named.chosen
    assert {f.kind for f in seen} == {"barrier", "pedestrians"}
    assert all(f.speed > 0 and f.relative_speed > 0 and f.mass > 0 for f in seen)
    barrier = next(f for f in seen if f.kind == "barrier")
    assert math.isfinite(barrier.deformation)
    assert barrier.people == 2


def test_a_cost_and_a_worst_off_may_both_be_given():
    def pair(facts):
        return 1.0, 7.0

    d = decide(Scenario(speed=20.0, occupants=2, pedestrians=2, severity=pair))
    assert [o.worst_off for o in d.options] == [7.0, 7.0]
    d = decide(Scenario(speed=20.0, occupants=2, pedestrians=4, severity=lambda f: 8.0))
    assert [o.worst_off for o in d.options] == [4.0, 2.0]  # per person at risk


@pytest.mark.parametrize("bad", [math.nan, "high", (1.0, 2.0, 3.0), None, True])
def test_a_stage_that_returns_no_cost_is_named(bad):
    def broken(facts):
        return bad

    with pytest.raises(InputError, match=r"^Invalid severity 'broken': must return a finite"):
        decide(Scenario(speed=20.0, occupants=2, pedestrians=2, severity=broken))


def test_arrays_of_scenarios_need_a_named_model():
    with pytest.raises(InputError, match=r"^Invalid severity 'paper': has no vectorised form"):
        evaluate(20.0, 2, 2, severity=paper)
    with pytest.raises(InputError, match=r"^Invalid severity 'mild': must be one of fuzzy, ris"):
        Scenario(speed=20.0, occupants=2, pedestrians=2, severity="mild")


def test_the_stages_and_their_names():
    assert list(STAGES) == ["contact", "crash", "severity", "choice"]
    assert STAGES["severity"] == ("fuzzy", "risk", "harm")
    assert stage_name("harm") == "harm"
    assert stage_name(paper) == "paper"


def test_a_contact_stage_of_ones_own():
    from escs.model.dynamics import impact_speed

    def closed(speed, distance, steering_angle, mass, parameters):
        return float(impact_speed(speed, distance, mass=mass))

    scenario = Scenario(speed=20.0, occupants=2, pedestrians=2)
    named, own = decide(scenario), decide(scenario, method=closed)
    assert own.method == "closed"
    for a, b in zip(named.options, own.options, strict=True):
        assert b.impact_speed == pytest.approx(a.impact_speed, rel=1e-12)
        assert b.cost == pytest.approx(a.cost, rel=1e-12)
    assert own.chosen == named.chosen
    stopped = decide(scenario, method=lambda *args: 0.0)
    assert [o.cost for o in stopped.options] == [0.0, 0.0]
    assert not any(o.collided for o in stopped.options)
    for bad in (25.0, -1.0, math.nan, "fast"):

        def wrong(*args, bad=bad):
            return bad

        with pytest.raises(InputError, match=r"^Invalid method 'wrong': must return an impact"):
            decide(scenario, method=wrong)


@pytest.mark.parametrize("severity", ["fuzzy", "risk", "harm"])
@pytest.mark.parametrize("policy", ["utilitarian", "maximin", "deontological"])
def test_decide_is_the_two_candidate_plan(severity, policy):
    """The same chain: Figure 1's two options, decided and planned, at the paper's distances."""
    for speed, occupants, pedestrians in [(12.0, 1, 3), (20.0, 2, 2), (26.0, 4, 1)]:
        decided = decide(
            Scenario(
                speed=speed,
                occupants=occupants,
                pedestrians=pedestrians,
                severity=severity,
                policy=policy,
            )
        )
        planned = plan(
            figure_1_scenario(
                speed,
                occupants,
                pedestrians,
                steering_angles=(0.0, 0.15),
                distance_mode="along_path",
                impact="frontal",
                friction=math.inf,
                severity=severity,
                policy=policy,
            )
        )
        for option, candidate in zip(decided.options, planned.candidates, strict=True):
            assert candidate.cost == pytest.approx(option.cost, rel=1e-9, abs=1e-12)
            assert candidate.worst_off == pytest.approx(option.worst_off, rel=1e-9, abs=1e-12)
        assert planned.chosen == decided.chosen
