"""Fuzzy severity sets and memberships (§4.1-4.2, Eqs. 14-18, Table 5)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from escs.model.severity import PEDESTRIAN_INJURY_TABLE, memberships
from escs.paper.published import EQ24_MEMBERSHIPS
from escs.parameters import DEFORMATION_UNIVERSE, PEDESTRIAN_SPEED_UNIVERSE

DELTA_EXAMPLE = np.sqrt(300.0) * np.sqrt(1407.0 / 894.3e3)  # §4.5, 0.6870 m
SPEED_EXAMPLE = np.sqrt(300.0)  # §2.5, 17.3205 m/s


def test_eq_24_memberships():
    # Eq. (24) prints 4 decimals from a deformation of 0.68696 m (fact 12): within 0.2 %.
    (d_c, d_b), (p_c, p_b) = EQ24_MEMBERSHIPS
    deformation = memberships(DELTA_EXAMPLE, DEFORMATION_UNIVERSE)
    speed = memberships(SPEED_EXAMPLE, PEDESTRIAN_SPEED_UNIVERSE)
    assert (deformation.lower_label, deformation.higher_label) == ("C", "B")
    assert (speed.lower_label, speed.higher_label) == ("C", "B")
    assert float(deformation.lower) == pytest.approx(d_c, rel=2e-3)
    assert float(deformation.higher) == pytest.approx(d_b, rel=2e-3)
    assert float(speed.lower) == pytest.approx(p_c, abs=5e-5)
    assert float(speed.higher) == pytest.approx(p_b, abs=5e-5)
    assert int(speed.n_low) == 3
    assert int(speed.n_high) == 4


def test_eq_24_deformation_implied_by_print():
    # 0.2946 is reproduced exactly by the paper's own deformation of 0.68696 m.
    assert float(memberships(0.68696, DEFORMATION_UNIVERSE).lower) == pytest.approx(
        0.2946, abs=5e-5
    )


def test_segments_and_ids():
    values = [6.0, 8.0, 12.0, 16.0, 21.0, 30.0]
    m = memberships(values, PEDESTRIAN_SPEED_UNIVERSE)
    assert m.segment.tolist() == [0, 0, 1, 2, 3, 3]
    assert m.n_low.tolist() == [1, 1, 2, 3, 4, 4]
    assert m.n_high.tolist() == [2, 2, 3, 4, 5, 5]


def test_centre_has_full_membership():
    for i, centre in enumerate(DEFORMATION_UNIVERSE.peaks):
        degrees = memberships(centre, DEFORMATION_UNIVERSE).degrees()
        assert degrees[i] == pytest.approx(1.0)
        assert degrees.sum() == pytest.approx(1.0)


def test_outside_universe_fact_4():
    low = 6.6332  # 12 m/s over 10 m
    published = memberships(low, PEDESTRIAN_SPEED_UNIVERSE, convention="published")
    assert float(published.lower) == pytest.approx((11.176 - low) / 4.4704)
    assert float(published.lower) > 1.0
    assert float(published.higher) < 0.0
    corrected = memberships(low, PEDESTRIAN_SPEED_UNIVERSE, convention="corrected")
    assert (float(corrected.lower), float(corrected.higher)) == (1.0, 0.0)
    high = memberships(30.0, PEDESTRIAN_SPEED_UNIVERSE)
    assert (high.higher_label, float(high.higher)) == ("A", 1.0)


@given(
    value=st.floats(0.0, 60.0),
    universe=st.sampled_from([DEFORMATION_UNIVERSE, PEDESTRIAN_SPEED_UNIVERSE]),
)
def test_corrected_memberships_in_unit_interval_and_sum_to_one(value, universe):
    m = memberships(value, universe)
    assert 0.0 <= float(m.lower) <= 1.0
    assert 0.0 <= float(m.higher) <= 1.0
    assert float(m.lower) + float(m.higher) == pytest.approx(1.0, abs=1e-12)
    degrees = m.degrees()
    assert np.all((degrees >= 0) & (degrees <= 1))
    assert degrees.sum() == pytest.approx(1.0, abs=1e-12)


@given(value=st.floats(0.0, 60.0))
def test_published_memberships_sum_to_one_and_agree_inside(value):
    published = memberships(value, PEDESTRIAN_SPEED_UNIVERSE, convention="published")
    assert float(published.lower) + float(published.higher) == pytest.approx(1.0, abs=1e-12)
    if 6.7056 <= value <= 24.5872:
        corrected = memberships(value, PEDESTRIAN_SPEED_UNIVERSE)
        assert float(published.lower) == pytest.approx(float(corrected.lower), abs=1e-12)


@given(st.lists(st.floats(0.0, 2.0), min_size=1, max_size=8))
def test_scalar_and_array_calls_agree(values):
    array = memberships(values, DEFORMATION_UNIVERSE)
    for i, value in enumerate(values):
        scalar = memberships(value, DEFORMATION_UNIVERSE)
        assert int(scalar.segment) == array.segment[i]
        assert float(scalar.lower) == array.lower[i]


def test_membership_is_continuous_across_centres():
    for centre in PEDESTRIAN_SPEED_UNIVERSE.peaks[1:-1]:
        below = memberships(centre - 1e-9, PEDESTRIAN_SPEED_UNIVERSE).degrees()
        above = memberships(centre + 1e-9, PEDESTRIAN_SPEED_UNIVERSE).degrees()
        np.testing.assert_allclose(below, above, atol=1e-6)


def test_table_1_rows_sum_to_100():
    assert len(PEDESTRIAN_INJURY_TABLE) == 7
    for band in PEDESTRIAN_INJURY_TABLE:
        assert band.slight + band.severe + band.fatal == 100
    assert PEDESTRIAN_INJURY_TABLE[1].speed_high == pytest.approx(20 / 3.6)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"value": -0.1}, ValueError, r"^Invalid value -0.1: must be finite and >= 0 \[m\]"),
        ({"value": np.nan}, ValueError, r"^Invalid value nan:"),
        ({"value": 0.5, "convention": "printed"}, ValueError, r"^Invalid convention 'printed'"),
        ({"value": "0.5"}, TypeError, r"^Invalid value '0.5': must be a real number"),
    ],
)
def test_rejects(kwargs, error, match):
    with pytest.raises(error, match=match):
        memberships(universe=DEFORMATION_UNIVERSE, **kwargs)


def test_rejects_universe_kind():
    with pytest.raises(TypeError, match="must be a FuzzyUniverse instance"):
        memberships(0.5, (0.2681, 0.8874))  # type: ignore[arg-type]


def test_exact_centre_is_on_the_segment_below():
    # Eq. (9): lower < s <= upper, so a value at a centre belongs to the segment below it.
    centres = PEDESTRIAN_SPEED_UNIVERSE.peaks
    segments = memberships(centres[1:], PEDESTRIAN_SPEED_UNIVERSE).segment
    assert segments.tolist() == [0, 1, 2, 3]
