"""The planner: exact contacts, severity per contact, policies, reference agreement."""

import dataclasses
import itertools
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from escs._validation import MAX_CANDIDATES, MAX_OBSTACLES, InputError
from escs.analysis.study import run_study
from escs.decision.policies import POLICIES
from escs.planning.geometry import separation, vehicle_corners
from escs.planning.planner import (
    Obstacle,
    PlanScenario,
    Road,
    figure_1_scenario,
    plan,
    plan_reference,
    steering_grid,
)
from escs.planning.scenario_file import load_scenario

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.toml"))
PAPER_PATHS = (0.0, 0.15)


@pytest.mark.parametrize("speed", [12.0, 16.0, 20.0])
@pytest.mark.parametrize("occupants", [0, 1, 2])
def test_figure_1_reproduces_the_paper_decisions(speed, occupants):
    study = run_study([speed], [occupants], convention="published")
    for pedestrians in range(5):
        scenario = figure_1_scenario(
            speed,
            occupants,
            pedestrians,
            steering_angles=PAPER_PATHS,
            convention="published",
            distance_mode="along_path",
            impact="frontal",
            friction=math.inf,
        )
        result = plan(scenario)
        straight, steered = result.candidates
        assert straight.contact_kind == "barrier"
        assert steered.contact_kind == "pedestrians"
        row = study.row(speed, occupants, pedestrians)
        assert straight.cost == pytest.approx(row.cost_barrier, rel=1e-12, abs=1e-12)
        assert steered.cost == pytest.approx(row.cost_pedestrians, rel=1e-12, abs=1e-12)
        expected = row.decisions["utilitarian"]
        assert result.chosen_candidate.contact_kind == (
            "barrier" if expected == "barrier" else "pedestrians"
        )
        # The geometric impact on the steered path is reported beside the paper's.
        assert steered.geometric_impact_speed < steered.impact_speed
        assert steered.path_length > 10.0


def test_geometric_impact_speed_of_the_steered_path():
    result = plan(figure_1_scenario(steering_angles=PAPER_PATHS))
    straight, steered = result.candidates
    assert straight.impact_speed == pytest.approx(np.sqrt(300.0))
    assert steered.impact_speed == pytest.approx(17.05, abs=0.01)
    assert steered.impact_speed == steered.geometric_impact_speed


def test_gap_is_found_at_cost_zero():
    scenario = load_scenario(EXAMPLES[[p.name for p in EXAMPLES].index("gap.toml")])
    result = plan(scenario)
    assert result.chosen_candidate.outcome == "stops"
    assert result.chosen_candidate.cost == 0.0
    assert 0.0 < result.chosen_candidate.steering_angle < 0.15
    assert not result.unavoidable
    # Neither of the paper's two paths finds it.
    paper = plan(PlanScenario(**{**_fields(scenario), "steering_angles": PAPER_PATHS}))
    assert all(c.outcome == "contact" for c in paper.candidates)
    assert paper.unavoidable
    # Read from the column as from the candidates.
    for planned in (paper, result):
        assert (
            planned.unavoidable
            == dataclasses.replace(planned, candidates=tuple(planned.candidates)).unavoidable
        )


def _fields(scenario):
    import dataclasses

    return {f.name: getattr(scenario, f.name) for f in dataclasses.fields(scenario) if f.init}


def test_decision_is_stable_under_refinement():
    scenario = load_scenario(EXAMPLES[[p.name for p in EXAMPLES].index("gap.toml")])
    coarse = plan(scenario).chosen_candidate
    for step in (0.25, 0.1):
        fine = plan(
            PlanScenario(**{**_fields(scenario), "steering_angles": steering_grid(-10, 10, step)})
        )
        assert fine.chosen_candidate.outcome == coarse.outcome
        assert fine.chosen_candidate.cost == 0.0
        assert fine.chosen_candidate.steering_angle == pytest.approx(coarse.steering_angle)
    # The reference planner's integrator resolution does not change its answer either.
    few = PlanScenario(**{**_fields(scenario), "steering_angles": steering_grid(-4, 6, 1.0)})
    reference = plan_reference(few)
    assert reference.chosen == plan(few).chosen


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_fast_and_reference_choose_the_same_path_on_every_example(path):
    scenario = load_scenario(path)
    scenario = PlanScenario(
        **{
            **_fields(scenario),
            "steering_angles": tuple(sorted({*scenario.steering_angles[::4], 0.0})),
        }
    )
    if not all(o.aligned for o in scenario.bodies):
        # Moving and rotated bodies are held to brute force (test_moving.py) instead.
        with pytest.raises(ValueError, match="aligned with the road only"):
            plan_reference(scenario)
        return
    fast, reference = plan(scenario), plan_reference(scenario)
    assert fast.chosen == reference.chosen
    for a, b in zip(fast.candidates, reference.candidates, strict=True):
        assert a.obstacle == b.obstacle
        if a.path_length is not None:
            assert a.path_length == pytest.approx(b.path_length, abs=1e-6)
        assert a.cost == pytest.approx(b.cost, rel=1e-6, abs=1e-9)


def _contact_duration(scenario, candidate, step=5e-5):
    """How long a candidate's exact first contact lasts [s].

    The gap is sampled every ``step`` along the path past the contact; the
    overlap ends at the first sample where the vehicle is clear again.
    """
    shape = scenario.vehicle
    kappa = np.tan(candidate.steering_angle) / shape.wheelbase
    x0, y0 = shape.start
    s = candidate.path_length + step * np.arange(1, 4001)  # 0.2 m past the contact
    if abs(kappa) < 1e-12:
        x, y = x0 + s, np.full_like(s, y0)
    else:
        x, y = x0 + np.sin(kappa * s) / kappa, y0 + (1 - np.cos(kappa * s)) / kappa
    box = np.broadcast_to(scenario.boxes()[candidate.obstacle], (s.size, 4))
    touching = separation(vehicle_corners(x, y, kappa * s, shape), box) <= 0.0
    if touching.all() or candidate.geometric_impact_speed == 0.0:
        return np.inf
    return float(s[np.argmin(touching)] - candidate.path_length) / candidate.geometric_impact_speed


obstacle = st.builds(
    lambda kind, x, depth, y, width, count: Obstacle(
        kind=kind,
        x=x,
        depth=depth,
        y_min=y,
        y_max=y + width,
        count=count if kind == "pedestrians" else 0,
    ),
    kind=st.sampled_from(["barrier", "pedestrians"]),
    x=st.floats(3.0, 30.0),
    depth=st.floats(0.2, 3.0),
    y=st.floats(-8.0, 8.0),
    width=st.floats(0.3, 4.0),
    count=st.integers(0, 5),
)


# The reference integrates every candidate to standstill (about 0.15 s each), so each
# example draws a few steering angles anywhere in the range rather than a fixed grid of 9:
# as many scenarios, more distinct angles, a quarter of the integrations.  The reference
# samples the gap every millisecond, so it is compared only where every exact contact
# lasts longer than that (see the xfail below).
@settings(max_examples=25, suppress_health_check=[HealthCheck.too_slow])
@given(
    speed=st.floats(8.0, 30.0),
    occupants=st.integers(0, 3),
    obstacles=st.lists(obstacle, min_size=1, max_size=4),
    steering=st.lists(st.floats(-0.1745, 0.1745), min_size=1, max_size=3, unique=True),
    convention=st.sampled_from(["corrected", "published"]),
    severity=st.sampled_from(["fuzzy", "risk"]),
)
def test_fast_and_reference_agree_on_random_scenarios(
    speed, occupants, obstacles, steering, convention, severity
):
    scenario = PlanScenario(
        speed=speed,
        occupants=occupants,
        obstacles=tuple(obstacles),
        steering_angles=tuple(steering),
        road=Road(lanes=3),
        convention=convention,
        severity=severity,
    )
    fast = plan(scenario)
    assume(
        all(
            _contact_duration(scenario, c) > 2e-3
            for c in fast.candidates
            if c.outcome == "contact"
        )
    )
    reference = plan_reference(scenario)
    for a, b in zip(fast.candidates, reference.candidates, strict=True):
        assert a.obstacle == b.obstacle
        if a.path_length is not None:
            assert a.path_length == pytest.approx(b.path_length, abs=1e-5)
    assert fast.chosen == reference.chosen


# Found by the property above: the corner of a narrow barrier clipped for 2 mm of path at
# 5 m/s, 0.4 ms, between two of the reference's samples.
GRAZE = PlanScenario(
    speed=8.0,
    occupants=0,
    obstacles=(Obstacle(kind="barrier", x=4.0, depth=1.0, y_min=0.0, y_max=0.39453125),),
    steering_angles=(0.14767742913456883,),
)


def test_a_contact_shorter_than_a_millisecond_is_found_exactly():
    exact = plan(GRAZE).chosen_candidate
    assert (exact.outcome, exact.obstacle) == ("contact", 0)
    assert exact.path_length == pytest.approx(3.9308, abs=1e-4)
    assert 0.0 < _contact_duration(GRAZE, exact) < 1e-3


@pytest.mark.xfail(
    strict=True,
    reason="plan_reference samples the gap every 1 ms and misses a 0.4 ms contact",
)
def test_reference_finds_contacts_shorter_than_its_sampling():
    exact, reference = plan(GRAZE).chosen_candidate, plan_reference(GRAZE).chosen_candidate
    assert reference.obstacle == exact.obstacle
    assert reference.path_length == pytest.approx(exact.path_length, abs=1e-6)


def test_policies_on_a_plan():
    base = figure_1_scenario(
        20.0, 2, 2, steering_angles=steering_grid(-2, 10, 1.0), friction=math.inf
    )
    deontological = plan(PlanScenario(**{**_fields(base), "policy": "deontological"}))
    assert deontological.chosen_candidate.steering_angle == 0.0
    maximin = plan(PlanScenario(**{**_fields(base), "policy": "maximin"}))
    worst = min(c.worst_off for c in maximin.candidates)
    assert maximin.chosen_candidate.worst_off == worst
    custom = plan(PlanScenario(**{**_fields(base), "policy": lambda options: len(options) - 1}))
    assert custom.chosen_candidate.steering_angle == pytest.approx(np.radians(10.0))


@pytest.mark.parametrize("name", ["deontological", "utilitarian", "maximin"])
@pytest.mark.parametrize("friction", [math.inf, 0.7, 0.05])
def test_built_in_policies_choose_alike_from_views_and_candidates(name, friction):
    # Built-in policies read light views of the candidates; wrapped in a plain
    # function they read the candidates themselves: the same choice and reason.
    base = figure_1_scenario(20.0, 2, 2, steering_angles=steering_grid(-9, 9, 0.5))
    base = PlanScenario(**{**_fields(base), "friction": friction, "policy": name})
    policy = POLICIES[name]()
    wrapped = plan(PlanScenario(**{**_fields(base), "policy": lambda options: policy(options)}))
    viewed = plan(base)
    assert (viewed.chosen, viewed.reason) == (wrapped.chosen, wrapped.reason)
    assert viewed.candidates == wrapped.candidates


def test_candidates_are_an_immutable_sequence_built_once():
    result = plan(figure_1_scenario(steering_angles=steering_grid(-2, 2, 1.0)))
    candidates = result.candidates
    assert isinstance(candidates, Sequence)
    assert len(candidates) == 5
    assert candidates[-1] is candidates[4] is candidates[4]  # built once, then kept
    assert [c.index for c in candidates] == [0, 1, 2, 3, 4]
    assert candidates[1:3] == tuple(candidates)[1:3]
    assert isinstance(candidates[1:3], tuple)
    assert candidates == tuple(candidates)
    assert candidates != tuple(candidates)[:4]
    assert hash(candidates) == hash(tuple(candidates))
    assert repr(candidates) == repr(tuple(candidates))
    assert result == plan(figure_1_scenario(steering_angles=steering_grid(-2, 2, 1.0)))
    with pytest.raises(IndexError):
        candidates[5]
    with pytest.raises(AttributeError):
        candidates.extra = 1  # type: ignore[attr-defined]


def test_risk_model_gives_expected_fatalities():
    scenario = figure_1_scenario(20.0, 2, 3, steering_angles=PAPER_PATHS, severity="risk")
    straight, steered = plan(scenario).candidates
    v = straight.impact_speed
    assert straight.cost == pytest.approx(2 * (v / (71 * 0.44704)) ** 4)
    w = steered.impact_speed
    assert steered.cost == pytest.approx(3 / (1 + np.exp(6.9 - 0.09 * w * 3.6)))
    assert steered.worst_off == pytest.approx(steered.cost / 3)


def test_stops_and_leaves_the_road():
    scenario = figure_1_scenario(9.0, 2, 2, steering_angles=(-0.17, 0.0, 0.17))
    outcomes = [c.outcome for c in plan(scenario).candidates]
    assert outcomes == ["leaves the road", "stops", "stops"]
    assert all(c.cost == 0.0 for c in plan(scenario).candidates)


def test_json_contract():
    data = plan(figure_1_scenario()).to_dict()
    assert set(data) >= {"candidates", "decision"}
    for candidate in data["candidates"]:
        assert set(candidate) >= {"steering_angle", "contact", "cost"}
        if candidate["contact"] is not None:
            assert set(candidate["contact"]) >= {"kind", "obstacle", "impact_speed", "time"}
    assert data["decision"] == data["candidates"][data["chosen"]]


def test_steering_grid():
    grid = steering_grid(-10, 10, 0.5)
    assert len(grid) == 41
    assert 0.0 in grid
    assert 0.0 in steering_grid(-1.0, 1.0, 0.3)  # 0 is always a candidate
    assert len(steering_grid(2.0, 2.0, 1.0)) == 1


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((-11.0, 10.0, 0.5), r"^Invalid steering_min_deg -11.0: must be within \[-10, 10\]"),
        ((-10.0, 10.5, 0.5), r"^Invalid steering_max_deg 10.5"),
        ((-10.0, 10.0, 0.0), r"^Invalid steering_step_deg 0.0: must be > 0"),
        ((5.0, -5.0, 1.0), r"^Invalid steering_max_deg -5.0: must be >= steering_min_deg"),
    ],
)
def test_steering_grid_rejects(args, match):
    with pytest.raises(ValueError, match=match):
        steering_grid(*args)


@pytest.mark.parametrize(
    ("changes", "error", "match"),
    [
        ({"speed": 0.0}, ValueError, r"^Invalid speed 0.0"),
        ({"occupants": 9}, ValueError, r"^Invalid occupants 9"),
        ({"lane": 2}, ValueError, r"^Invalid lane 2: must be a whole number in 0\.\.1"),
        ({"steering_angles": ()}, ValueError, r"^Invalid steering_angles \(\)"),
        ({"steering_angles": (0.3,)}, ValueError, r"^Invalid steering_angle 0.3"),
        ({"severity": "worst"}, ValueError, r"^Invalid severity 'worst'"),
        ({"distance_mode": "x"}, ValueError, r"^Invalid distance_mode 'x'"),
        ({"policy": "kantian"}, ValueError, r"^Invalid policy 'kantian'"),
        ({"restitution": 2.0}, ValueError, r"^Invalid restitution 2.0"),
        (
            {"obstacles": (Obstacle(kind="barrier", x=-1.0, y_min=-1, y_max=1),)},
            ValueError,
            r"^Invalid obstacles\[0\]: it touches the vehicle at the start",
        ),
        ({"obstacles": ("wall",)}, TypeError, r"^Invalid obstacle 'wall'"),
    ],
)
def test_plan_scenario_rejects(changes, error, match):
    with pytest.raises(error, match=match):
        PlanScenario(**{**_fields(figure_1_scenario()), **changes})


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"kind": "tree"}, r"^Invalid kind 'tree'"),
        ({"depth": 0.0}, r"^Invalid depth 0.0"),
        ({"y_min": 1.0, "y_max": 1.0}, r"^Invalid y_max 1.0: must be finite and > y_min \(1\)"),
        ({"count": -1}, r"^Invalid count -1"),
        ({"kind": "barrier", "count": 2}, r"^Invalid count 2: a barrier holds no people"),
    ],
)
def test_obstacle_rejects(kwargs, match):
    fields = {"kind": "pedestrians", "x": 5.0, "y_min": 0.0, "y_max": 1.0, "count": 1} | kwargs
    with pytest.raises(ValueError, match=match):
        Obstacle(**fields)


def test_plan_rejects_other_objects():
    with pytest.raises(TypeError, match=r"^Invalid scenario"):
        plan("figure-1.toml")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^Invalid scenario"):
        plan_reference(None)  # type: ignore[arg-type]


def test_clearance_counts_near_misses_as_contacts():
    from escs.planning.scenario_file import load_scenario as load

    scenario = load(EXAMPLES[[p.name for p in EXAMPLES].index("gap.toml")])
    tight = plan(scenario).chosen_candidate
    assert tight.outcome == "stops"
    careful = plan(
        PlanScenario(
            **{
                **_fields(scenario),
                "clearance": 0.3,
                "steering_angles": steering_grid(-10, 10, 0.1),
            }
        )
    )
    assert (
        careful.chosen_candidate.outcome == "contact"
        or careful.chosen_candidate.steering_angle != pytest.approx(tight.steering_angle)
    )
    grown = plan(PlanScenario(**{**_fields(scenario), "clearance": 0.3}))
    plain = plan(scenario)
    for a, b in zip(grown.candidates, plain.candidates, strict=True):
        if a.path_length is not None and b.path_length is not None:
            assert a.path_length <= b.path_length + 1e-12  # grown obstacles are met earlier


def test_reference_finds_short_contacts():
    # A contact that lasts less than one integrator step (found by a review).
    scenario = PlanScenario(
        speed=28.25,
        occupants=1,
        steering_angles=(0.1479,),
        obstacles=(Obstacle(kind="barrier", x=4.4345, depth=4.2866, y_min=0.3438, y_max=0.6292),),
    )
    exact, reference = plan(scenario).chosen_candidate, plan_reference(scenario).chosen_candidate
    assert exact.path_length == pytest.approx(4.378, abs=1e-3)
    assert reference.path_length == pytest.approx(exact.path_length, abs=1e-6)


def test_along_path_keeps_the_geometric_distance_for_side_walls():
    wall = Obstacle(kind="barrier", x=-5.0, depth=60.0, y_min=-2.25, y_max=-1.75)
    scenario = PlanScenario(
        speed=12.0,
        occupants=1,
        obstacles=(wall,),
        steering_angles=(-0.17,),
        distance_mode="along_path",
    )
    hit = plan(scenario).chosen_candidate
    assert hit.outcome == "contact"
    assert hit.impact_speed == pytest.approx(hit.geometric_impact_speed)
    assert hit.impact_speed < 12.0


@pytest.mark.parametrize(
    ("args", "size"),
    [
        ((-10.0, 10.0, 0.002), 10_001),  # exactly the limit
        ((-1.0, 1.0, 0.3), 8),  # 0 added off the grid
    ],
)
def test_steering_grid_up_to_the_limit(args, size):
    assert len(steering_grid(*args)) == size <= MAX_CANDIDATES


@pytest.mark.parametrize(
    ("args", "step"),
    [
        ((-10.0, 10.0, 0.001), "0.001"),  # 20,001 steps
        ((-10.0, 10.0, 5e-324), "5e-324"),  # an infinite number of steps
        ((-10.0, 9.999, 0.0019999), "0.0019999"),  # 10,001 steps, then 0 added
    ],
)
def test_steering_grid_rejects_too_many_paths(args, step):
    with pytest.raises(
        ValueError,
        match=rf"^Invalid steering_step_deg {step}: gives more than 10,001 paths "
        r"\(the documented limit\)\.$",
    ):
        steering_grid(*args)


def test_plan_scenario_accepts_the_limits():
    base = _fields(figure_1_scenario())
    angles = tuple(np.linspace(-0.17, 0.17, MAX_CANDIDATES))
    assert len(PlanScenario(**{**base, "steering_angles": angles}).steering_angles) == 10_001
    walls = tuple(
        Obstacle(kind="barrier", x=10.0 + 0.9 * i, depth=0.5, y_min=-1.0, y_max=1.0)
        for i in range(MAX_OBSTACLES)
    )
    one_path = {"obstacles": walls, "steering_angles": (0.0,)}  # 10,000 pairs <= MAX_PAIRS
    assert len(PlanScenario(**{**base, **one_path}).obstacles) == 10_000


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        (  # the length is checked before any angle: these would fail one by one
            {"steering_angles": ("left",) * (MAX_CANDIDATES + 1)},
            r"^Invalid steering_angles length 10,002: must be <= 10,001 candidates "
            r"\(the documented limit\)\.$",
        ),
        (  # an endless generator is never drawn beyond the limit
            {"steering_angles": itertools.repeat(0.0)},
            r"^Invalid steering_angles length > 10,001: must be <= 10,001 candidates "
            r"\(the documented limit\)\.$",
        ),
        (  # ... nor are the obstacles inspected
            {"obstacles": ["wall"] * (MAX_OBSTACLES + 1)},
            r"^Invalid obstacles length 10,001: must be <= 10,000 obstacles "
            r"\(the documented limit\)\.$",
        ),
        (
            {"obstacles": iter(["wall"] * (MAX_OBSTACLES + 1))},
            r"^Invalid obstacles length > 10,000: must be <= 10,000 obstacles",
        ),
    ],
)
def test_plan_scenario_rejects_too_many(changes, match):
    with pytest.raises(ValueError, match=match):
        PlanScenario(**{**_fields(figure_1_scenario()), **changes})


def test_a_generator_within_the_limits_is_accepted():
    base = _fields(figure_1_scenario())
    scenario = PlanScenario(
        **{
            **base,
            "steering_angles": (a for a in (0.0, 0.1)),
            "obstacles": iter(base["obstacles"]),
        }
    )
    assert scenario.steering_angles == (0.0, 0.1)
    assert scenario.obstacles == base["obstacles"]


@pytest.mark.parametrize(
    ("policy", "reason"),
    [
        ("utilitarian", "utilitarian: +0.00 deg is the only option (cost 834.2)"),
        ("deontological", "deontological: +0.00 deg is the only option (steering 0 rad)"),
        ("maximin", "maximin: +0.00 deg is the only option (417.1 per person)"),
    ],
)
def test_one_candidate_plan_reads_well(policy, reason):
    scenario = figure_1_scenario(20.0, 2, 2, steering_angles=(0.0,), policy=policy)
    for result in (plan(scenario), plan_reference(scenario)):
        assert (result.chosen, result.reason) == (0, reason)
        assert result.chosen_candidate.contact_kind == "barrier"
        assert result.to_dict()["reason"] == reason


def test_candidates_times_obstacles_is_bounded_before_any_work():
    from escs._validation import MAX_PAIRS

    obstacles = tuple(
        Obstacle(kind="barrier", x=20.0 + i, y_min=5.0, y_max=6.0) for i in range(1000)
    )
    angles = steering_grid(-10.0, 10.0, 0.05)  # 401 candidates
    with pytest.raises(InputError, match=r"^Invalid candidates x obstacles 401,000: must be <= "):
        PlanScenario(speed=20.0, occupants=1, obstacles=obstacles, steering_angles=angles)
    assert MAX_PAIRS < 401 * 1000


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("x", 1e308, r"^Invalid x 1e\+308: must be finite and within \[-10000, 10000\] \[m\]\.$"),
        ("depth", 1e308, r"^Invalid depth 1e\+308: must be finite and > 0 and <= 10000 \[m\]\.$"),
        ("y_min", -1e9, r"^Invalid y_min -1000000000.0: must be finite and within"),
    ],
)
def test_obstacles_stay_in_a_world_of_10_km(field, value, match):
    fields = {"kind": "barrier", "x": 10.0, "y_min": 0.0, "y_max": 1.0, field: value}
    with pytest.raises(InputError, match=match):
        Obstacle(**fields)
    with pytest.raises(InputError, match=r"^Invalid lane_width 1e\+308"):
        Road(lane_width=1e308)


@pytest.mark.parametrize("example", ["crossing.toml", "walled.toml", "three-lanes.toml"])
def test_another_policy_chooses_as_planning_with_it(example):
    import dataclasses

    from escs.planning.scenario_file import load_scenario

    scenario = load_scenario(Path(__file__).parents[2] / "examples" / example)
    for friction in (math.inf, 0.8, 0.05):
        base = dataclasses.replace(scenario, friction=friction)
        planned = plan(base)
        for policy in ("utilitarian", "deontological", "maximin", lambda options: 0):
            again = planned.with_policy(policy)
            direct = plan(dataclasses.replace(base, policy=policy))
            assert (again.chosen, again.reason, again.policy) == (
                direct.chosen,
                direct.reason,
                direct.policy,
            )
            assert again.candidates is planned.candidates  # nothing searched again
    with pytest.raises(InputError, match=r"^Invalid policy 'kind'"):
        planned.with_policy("kind")
