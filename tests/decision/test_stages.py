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


# --- the crash stage -------------------------------------------------------------------


def _in_series(stiffness, restitution=0.0, others=None):
    """The lumped crash, derived afresh: energy into two springs in series.

    The closing speed's kinetic energy in the reduced mass ``mu`` goes into
    the springs, ``mu v**2 / 2 = k delta**2 / 2`` with ``1/k = 1/k1 + 1/k2``;
    equal force splits the crush as ``delta_i = k delta / k_i``; the impulse
    ``(1 + e) mu v`` changes each body's velocity by it over its mass.
    """
    from escs.decision.stages import CrashResult

    def lumped(facts: ContactFacts) -> CrashResult:
        assert math.isnan(facts.deformation)
        assert math.isnan(facts.delta_v)
        v, m1 = facts.closing_speed, facts.mass
        if facts.rigid:
            return CrashResult(v * math.sqrt(m1 / stiffness), (1 + restitution) * v)
        m2, k2 = others[facts.kind]
        mu, k = m1 * m2 / (m1 + m2), 1 / (1 / stiffness + 1 / k2)
        crush = v * math.sqrt(mu / k)
        impulse = (1 + restitution) * mu * v
        return CrashResult(crush * k / stiffness, impulse / m1, crush * k / k2, impulse / m2)

    return lumped


@pytest.mark.parametrize("severity", ["fuzzy", "risk", "harm", paper])
def test_a_crash_stage_equal_to_the_lumped_model_decides_as_it(severity):
    from escs.parameters import PAPER

    lumped = _in_series(PAPER.crash.stiffness)
    for speed, occupants, pedestrians in [(8.0, 1, 1), (20.0, 2, 2), (26.0, 5, 3)]:
        kwargs = dict(speed=speed, occupants=occupants, pedestrians=pedestrians)
        named = decide(Scenario(**kwargs, severity=severity))
        own = decide(Scenario(**kwargs, severity=severity, crash=lumped))
        for a, b in zip(named.options, own.options, strict=True):
            assert b.cost == pytest.approx(a.cost, rel=1e-12, abs=1e-12)
            assert b.worst_off == pytest.approx(a.worst_off, rel=1e-12, abs=1e-12)
            assert b.feature_value == pytest.approx(a.feature_value, rel=1e-12)
        assert own.chosen == named.chosen
        assert own.option("barrier").crash is None  # no lumped record under another stage
        assert own.to_dict()["crash"] == "lumped"
        assert named.to_dict()["crash"] == "lumped"


def test_a_softer_crash_stage_costs_the_barrier_more():
    from escs.decision.stages import CrashResult

    def soft(facts):
        return CrashResult(1.5, facts.closing_speed)

    named = decide(Scenario(speed=20.0, occupants=2, pedestrians=2))
    own = decide(Scenario(speed=20.0, occupants=2, pedestrians=2, crash=soft))
    assert own.option("barrier").feature_value == 1.5
    assert own.option("barrier").cost > named.option("barrier").cost
    assert own.option("pedestrians").cost == named.option("pedestrians").cost
    assert own.to_dict()["crash"] == "soft"


@pytest.mark.parametrize("severity", ["fuzzy", "risk", "harm", paper])
def test_the_planner_runs_a_crash_stage_on_every_crash(severity):
    from escs import Obstacle, PlanScenario, Road
    from escs.parameters import PAPER, ROAD_USERS

    others = {k: (ROAD_USERS[k].mass, ROAD_USERS[k].stiffness) for k in ("car", "truck")}
    scene = PlanScenario(
        speed=18.0,
        occupants=2,
        road=Road(lanes=2),
        obstacles=(
            Obstacle(kind="car", x=9.0, depth=4.5, y_min=-0.9, y_max=0.9, count=1),
            Obstacle(kind="truck", x=11.0, depth=8.0, y_min=2.0, y_max=4.5, count=1),
            Obstacle(kind="pedestrians", x=10.0, depth=0.6, y_min=-3.0, y_max=-2.0, count=2),
            Obstacle(kind="barrier", x=25.0, depth=0.5, y_min=-8.0, y_max=8.0),
        ),
        steering_angles=tuple(np.radians(np.arange(-10, 10.01, 1.0))),
        restitution=0.3,
        severity=severity,
    )
    from dataclasses import replace

    seen = []
    lumped = _in_series(PAPER.crash.stiffness, 0.3, others)

    def recorded(facts):
        seen.append(facts.kind)
        return lumped(facts)

    named, own = plan(scene), plan(replace(scene, crash=recorded))
    np.testing.assert_allclose(
        [c.cost for c in own.candidates], [c.cost for c in named.candidates], rtol=1e-9
    )
    np.testing.assert_allclose(
        [c.worst_off for c in own.candidates], [c.worst_off for c in named.candidates],
        rtol=1e-9,
    )  # fmt: skip
    assert own.chosen == named.chosen
    assert "pedestrians" not in seen
    assert {"car", "barrier"} <= set(seen)
    for a, b in zip(named.candidates, own.candidates, strict=True):
        for x, y in zip(a.contacts, b.contacts, strict=True):
            assert (x.deformation is None) == (y.deformation is None)
            if x.deformation is not None:
                np.testing.assert_allclose(y.deformation, x.deformation, rtol=1e-9)
                np.testing.assert_allclose(y.delta_v, x.delta_v, rtol=1e-9)


@pytest.mark.parametrize("bad", [3.0, None, "crash", (1.0, 2.0), "nan", "negative", "other nan"])
def test_a_crash_stage_that_returns_no_crash_is_named(bad):
    from escs import Obstacle, PlanScenario
    from escs.decision.stages import CrashResult

    given = {
        "nan": CrashResult(math.nan, 1.0),
        "negative": CrashResult(0.5, -1.0),
        "other nan": CrashResult(0.5, 1.0, math.nan, 1.0),
    }

    def broken(facts):
        return given.get(bad, bad) if isinstance(bad, str) else bad

    message = r"^Invalid crash 'broken': must return a CrashResult of finite values >= 0"
    if bad != "other nan":  # a barrier's values are not read
        with pytest.raises(InputError, match=message):
            decide(Scenario(speed=20.0, occupants=2, pedestrians=2, crash=broken))
    car = Obstacle(kind="car", x=10.0, depth=4.5, y_min=-0.9, y_max=0.9)
    with pytest.raises(InputError, match=message):
        plan(
            PlanScenario(
                speed=20.0, occupants=1, obstacles=(car,), steering_angles=(0.0,), crash=broken
            )
        )


def test_a_crash_stage_is_a_name_or_a_callable():
    for bad in ("rigid", 1.5, None):
        with pytest.raises(InputError, match=r"^Invalid crash .*: must be `lumped` or a call"):
            Scenario(speed=20.0, occupants=2, pedestrians=2, crash=bad)
    assert STAGES["crash"] == ("lumped",)
