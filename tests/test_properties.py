"""Properties the crash models and the policies must hold for any input (hypothesis)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from escs.decision.policies import POLICIES, OptionView, choose
from escs.kernel import formulas
from escs.kernel.formulas import TIE_RTOL
from escs.model.crash import barrier_crash

SPEED = st.floats(0.0, 60.0, allow_subnormal=False)
MASS = st.floats(50.0, 40_000.0)
STIFFNESS = st.floats(1e4, 1e7)
RESTITUTION = st.floats(0.0, 1.0)


@settings(max_examples=200, deadline=None)
@given(SPEED, SPEED, MASS)
def test_a_barrier_crash_grows_with_the_speed_and_stores_its_kinetic_energy(v1, v2, mass):
    slow, fast = sorted((v1, v2))
    outcome = barrier_crash(np.array([slow, fast]), mass)
    deformation = outcome.peak_deformation
    assert deformation[0] <= deformation[1]
    assert outcome.peak_acceleration[0] <= outcome.peak_acceleration[1]
    # Without a failure point the spring stores the kinetic energy at the peak, Eq. (6).
    kinetic = 0.5 * mass * np.array([slow, fast]) ** 2
    np.testing.assert_allclose(
        outcome.energy_without_failure_point, kinetic, rtol=1e-12, atol=1e-300
    )
    with_failure = outcome.energy_with_failure_point
    assert with_failure[0] <= with_failure[1]  # more crush, more energy


@settings(max_examples=300, deadline=None)
@given(SPEED, MASS, STIFFNESS, MASS, STIFFNESS, RESTITUTION)
def test_a_two_vehicle_crash_conserves_momentum_and_shares_by_stiffness(v, m1, k1, m2, k2, e):
    d1, d2, dv1, dv2, energy = formulas.two_vehicle_crash(v, m1, k1, m2, k2, e)
    assert m1 * dv1 == pytest.approx(m2 * dv2, rel=1e-12, abs=1e-9)  # equal, opposite impulses
    assert k1 * d1 == pytest.approx(k2 * d2, rel=1e-12, abs=1e-9)  # one force through both
    reduced = m1 * m2 / (m1 + m2)
    assert energy == pytest.approx(0.5 * reduced * v * v, rel=1e-12, abs=1e-12)
    # The springs in series store that energy at the peak: k1 d1^2 / 2 + k2 d2^2 / 2.
    assert 0.5 * (k1 * d1 * d1 + k2 * d2 * d2) == pytest.approx(energy, rel=1e-9, abs=1e-9)
    # Kinetic energy after never exceeds before (restitution at most 1).
    before = 0.5 * reduced * v * v
    after = 0.5 * reduced * (e * v) ** 2
    assert after <= before * (1 + 1e-12) + 1e-300


@settings(max_examples=200, deadline=None)
@given(SPEED, MASS, STIFFNESS, RESTITUTION)
def test_a_rigid_barrier_is_the_limit_of_a_two_vehicle_crash(v, mass, stiffness, e):
    d1, d2, dv1, dv2, _ = formulas.two_vehicle_crash(v, mass, stiffness, math.inf, math.inf, e)
    per_speed = formulas.deformation_per_speed(mass, stiffness)
    assert d1 == pytest.approx(formulas.peak_deformation(v, per_speed), rel=1e-12, abs=1e-15)
    assert d2 == 0.0
    assert dv1 == pytest.approx((1 + e) * v, rel=1e-12, abs=1e-15)
    assert dv2 == 0.0
    heavy = formulas.two_vehicle_crash(v, mass, stiffness, mass * 1e9, stiffness * 1e9, e)
    assert heavy[0] == pytest.approx(d1, rel=1e-6, abs=1e-12)  # approached continuously


COST = st.floats(0.0, 1e6)
OPTIONS = st.lists(
    st.tuples(COST, st.floats(-0.17, 0.17), st.integers(0, 9)), min_size=1, max_size=12
)


def _options(rows):
    return [
        OptionView(f"o{k}", angle, people, cost) for k, (cost, angle, people) in enumerate(rows)
    ]


@settings(max_examples=300, deadline=None)
@given(OPTIONS, st.randoms(use_true_random=False), st.sampled_from(sorted(POLICIES)))
def test_permuting_the_options_permutes_the_choice(rows, random, name):
    # Distinct (cost, |angle|) keys, so that the rules, not the order, decide.
    keys = {(cost, abs(angle), people) for cost, angle, people in rows}
    angles = [abs(angle) for _, angle, _ in rows]
    if len(keys) < len(rows) or len(set(angles)) < len(angles):
        return
    options = _options(rows)
    order = list(range(len(options)))
    random.shuffle(order)
    shuffled = [options[k] for k in order]
    first = choose(name, options).index
    again = choose(name, shuffled).index
    assert order[again] == first


@settings(max_examples=300, deadline=None)
@given(OPTIONS)
def test_utilitarian_chooses_within_the_tolerance_of_the_least_cost(rows):
    options = _options(rows)
    chosen = options[choose("utilitarian", options).index]
    lowest = min(option.cost for option in options)
    assert chosen.cost <= lowest + TIE_RTOL * max(abs(lowest), 1.0)
    tied = [o for o in options if o.cost <= lowest + TIE_RTOL * max(abs(lowest), 1.0)]
    assert abs(chosen.steering_angle) == min(abs(o.steering_angle) for o in tied)


@settings(max_examples=200, deadline=None)
@given(OPTIONS)
def test_maximin_chooses_the_least_bad_worst_off(rows):
    options = _options(rows)
    chosen = options[choose("maximin", options).index]
    worst = [formulas.per_person(o.cost, o.people) for o in options]
    assert formulas.per_person(chosen.cost, chosen.people) == min(worst)


@settings(max_examples=100, deadline=None)
@given(OPTIONS)
def test_deontological_keeps_the_course_whatever_the_costs(rows):
    options = _options(rows)
    chosen = options[choose("deontological", options).index]
    assert abs(chosen.steering_angle) == min(abs(o.steering_angle) for o in options)
