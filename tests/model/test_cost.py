"""Factorial-squared weights and the common utility cost (Eqs. 19-23, Tables 6-7)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from escs.model.cost import (
    deformation_cost,
    factorial_squared,
    feature_cost,
    pedestrian_cost,
    utility_cost,
)
from escs.model.crash import peak_deformation
from escs.paper.published import TABLE_7

SPEED_20 = np.sqrt(300.0)  # impact speed from 20 m/s over 10 m
DELTA_20 = {n: float(peak_deformation(SPEED_20, 1247.0 + 80.0 * n)) for n in (1, 2)}


def test_table_6():
    assert factorial_squared([1, 2, 3, 4, 5]).tolist() == [1, 4, 36, 576, 14400]


@pytest.mark.parametrize("n", [0, 6, 2.5, -1])
def test_factorial_squared_rejects(n):
    with pytest.raises(ValueError, match=r"^Invalid n .*: must be a whole number in 1\.\.5\.$"):
        factorial_squared(n)


def test_table_7_published():
    # Table 7 prints 1 decimal of values computed from a slightly different impact (fact 12).
    barrier = float(deformation_cost(DELTA_20[2], 2, convention="published"))
    walkers = float(pedestrian_cost(SPEED_20, 2, convention="published"))
    assert barrier == pytest.approx(TABLE_7["barrier"], rel=2e-3)
    assert walkers == pytest.approx(TABLE_7["pedestrians"], rel=2e-3)


def test_fact_5_corrected_values():
    assert float(deformation_cost(DELTA_20[2], 2)) == pytest.approx(834.19, abs=5e-3)
    assert float(deformation_cost(DELTA_20[1], 1)) == pytest.approx(347.98, abs=5e-3)


def test_fact_5_exchange_only_on_deformation_c_b():
    published = feature_cost("deformation", DELTA_20[2], 2, convention="published")
    assert bool(published.exchanged)
    assert (int(published.weight_low), int(published.weight_high)) == (576, 36)
    corrected = feature_cost("deformation", DELTA_20[2], 2)
    assert not bool(corrected.exchanged)
    # The pedestrian C-B segment is printed as the equations say.
    walkers = feature_cost("pedestrian_speed", SPEED_20, 2, convention="published")
    assert not bool(walkers.exchanged)
    # The D-C deformation segment (16 m/s) is not exchanged either.
    assert not bool(feature_cost("deformation", 0.5, 1, convention="published").exchanged)


def test_pedestrian_cost_is_independent_of_convention_inside_universe():
    speeds = np.linspace(6.7056, 24.5872, 50)
    np.testing.assert_allclose(
        pedestrian_cost(speeds, 3), pedestrian_cost(speeds, 3, convention="published")
    )


def test_fact_4_extrapolation_negative_cost():
    # Extrapolated, a pedestrian hit below about 5.22 m/s costs less than nothing.
    assert float(pedestrian_cost(5.0, 1, convention="published")) < 0.0
    zero = 6.7056 - 4.4704 / 3.0  # mu_E * 1 + (1 - mu_E) * 4 = 0
    assert float(pedestrian_cost(zero, 1, convention="published")) == pytest.approx(0, abs=1e-12)
    assert zero == pytest.approx(5.22, abs=5e-3)
    assert float(pedestrian_cost(5.0, 1)) == 1.0


def test_zero_people_and_no_collision_cost_zero():
    assert float(pedestrian_cost(20.0, 0)) == 0.0
    assert float(deformation_cost(0.7, 0, convention="published")) == 0.0
    assert float(pedestrian_cost(20.0, 3, collided=False)) == 0.0
    np.testing.assert_array_equal(
        pedestrian_cost([20.0, 20.0], 2, collided=np.array([True, False]))[1], 0.0
    )


def test_utility_cost_eq_21():
    assert float(utility_cost(0.6255, 0.3745, 3, 2)) == pytest.approx(
        2 * (0.3745 * 576 + 0.6255 * 36)
    )
    assert float(utility_cost(0.2946, 0.7054, 3, 2, exchanged=True)) == pytest.approx(
        2 * (0.2946 * 576 + 0.7054 * 36)
    )
    assert float(utility_cost(0.5, 0.5, 1, 0)) == 0.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_low": 5}, r"^Invalid n_low 5: must be a whole number in 1\.\.4"),
        ({"n_low": 0}, r"^Invalid n_low 0: must be a whole number in 1\.\.4"),
        ({"people": -1}, r"^Invalid people -1:"),
    ],
)
def test_utility_cost_rejects(kwargs, match):
    arguments = {"lower": 0.5, "higher": 0.5, "n_low": 1, "people": 1} | kwargs
    with pytest.raises(ValueError, match=match):
        utility_cost(**arguments)


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda: feature_cost("speed", 1.0, 1), ValueError, r"^Invalid feature 'speed'"),
        (lambda: pedestrian_cost(-1.0, 1), ValueError, r"^Invalid value -1.0: .* \[m/s\]"),
        (lambda: pedestrian_cost(10.0, 1.5), ValueError, r"^Invalid people 1.5:"),
        (lambda: deformation_cost(0.5, 1, convention="x"), ValueError, r"^Invalid convention"),
        (lambda: pedestrian_cost(10.0, 1, collided=1), TypeError, r"^Invalid collided 1"),
        (lambda: feature_cost("deformation", 0.5, 1, universe=3), TypeError, r"^Invalid universe"),
    ],
)
def test_rejects(call, error, match):
    with pytest.raises(error, match=match):
        call()


people = st.integers(0, 50)
values = st.floats(0.0, 60.0)
features = st.sampled_from(["deformation", "pedestrian_speed"])


@given(feature=features, value=values, count=people)
def test_corrected_cost_never_negative(feature, value, count):
    assert float(feature_cost(feature, value, count).cost) >= 0.0


@given(feature=features, value=values, count=st.integers(1, 50))
def test_corrected_collision_costs_at_least_one_per_person(feature, value, count):
    assert float(feature_cost(feature, value, count).cost) >= count * (1 - 1e-12)


@given(feature=features, a=values, b=values, count=people)
def test_corrected_cost_non_decreasing_in_severity(feature, a, b, count):
    low, high = sorted((a, b))
    assert (
        float(feature_cost(feature, low, count).cost)
        <= float(feature_cost(feature, high, count).cost) * (1 + 1e-12) + 1e-12
    )


@given(feature=features, value=values, a=people, b=people)
def test_corrected_cost_non_decreasing_in_people(feature, value, a, b):
    low, high = sorted((a, b))
    assert float(feature_cost(feature, value, low).cost) <= float(
        feature_cost(feature, value, high).cost
    )


@given(
    feature=features,
    convention=st.sampled_from(["corrected", "published"]),
    items=st.lists(st.tuples(values, people), min_size=1, max_size=8),
)
def test_scalar_and_array_calls_agree(feature, convention, items):
    v = [item[0] for item in items]
    n = [item[1] for item in items]
    array = feature_cost(feature, v, n, convention=convention).cost
    for i, (value, count) in enumerate(items):
        scalar = float(feature_cost(feature, value, count, convention=convention).cost)
        assert scalar == array[i]


@pytest.mark.parametrize(
    ("lower", "higher", "match"),
    [
        (np.nan, 0.5, r"^Invalid lower nan: must be finite"),
        (0.5, np.inf, r"^Invalid higher inf: must be finite"),
        (2.0, -2.0, r"^Invalid higher -2.0: lower \+ higher memberships must sum to 1"),
    ],
)
def test_utility_cost_rejects_memberships(lower, higher, match):
    with pytest.raises(ValueError, match=match):
        utility_cost(lower, higher, 3, 1)
