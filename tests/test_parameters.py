"""Parameter sets: the paper's values (§2.5, Tables 3 and 5) and their validation."""

from dataclasses import FrozenInstanceError, replace

import numpy as np
import pytest

from escs.parameters import (
    DEFORMATION_UNIVERSE,
    PAPER,
    PAPER_CRASH,
    PAPER_LONGITUDINAL,
    PAPER_VEHICLE,
    PEDESTRIAN_SPEED_UNIVERSE,
    CrashModel,
    FuzzyUniverse,
    LongitudinalControl,
    ModelParameters,
    Vehicle,
    check_convention,
)


def test_paper_values():
    assert PAPER_VEHICLE.wheelbase == 2.55
    assert PAPER_VEHICLE.base_mass == 1247.0
    assert PAPER_VEHICLE.occupant_mass == 80.0
    assert PAPER_VEHICLE.seats == 5
    assert PAPER_LONGITUDINAL.drag_coefficient == 140.0
    assert PAPER_LONGITUDINAL.force == 10600.0
    assert PAPER_LONGITUDINAL.gain == 70.0
    assert PAPER_LONGITUDINAL.max_speed == 47.8
    assert PAPER_LONGITUDINAL.max_acceleration == 8.5
    assert PAPER_LONGITUDINAL.max_deceleration == 5.0
    assert PAPER_CRASH.stiffness == 894.3e3
    assert PAPER_CRASH.failure_point == 14.10e3  # fact 7
    assert PAPER.vehicle is PAPER_VEHICLE


def test_laden_masses_of_section_1():
    assert PAPER_VEHICLE.laden_mass([0, 1, 2]).tolist() == [1247.0, 1327.0, 1407.0]


@pytest.mark.parametrize("occupants", [-1, 6, 1.5])
def test_laden_mass_rejects_occupants(occupants):
    with pytest.raises(ValueError, match=r"^Invalid occupants .*: must be a whole number"):
        PAPER_VEHICLE.laden_mass(occupants)


def test_fuzzy_centres_fact_3():
    np.testing.assert_allclose(
        DEFORMATION_UNIVERSE.peaks, [0.2681, 0.422925, 0.57775, 0.732575, 0.8874]
    )
    np.testing.assert_allclose(
        PEDESTRIAN_SPEED_UNIVERSE.peaks, [6.7056, 11.1760, 15.6464, 20.1168, 24.5872]
    )
    assert PEDESTRIAN_SPEED_UNIVERSE.peaks[2] == pytest.approx(35 * 0.44704)
    assert DEFORMATION_UNIVERSE.labels == ("E", "D", "C", "B", "A")


def test_frozen():
    with pytest.raises(FrozenInstanceError):
        PAPER_VEHICLE.wheelbase = 3.0  # type: ignore[misc]


def test_keyword_only():
    with pytest.raises(TypeError):
        Vehicle(2.55)  # type: ignore[misc]


@pytest.mark.parametrize(
    ("base", "field", "value", "match"),
    [
        (
            PAPER_VEHICLE,
            "wheelbase",
            -1.0,
            r"^Invalid wheelbase -1.0: must be finite and > 0 and <= 50 \[m\]",
        ),
        (PAPER_VEHICLE, "base_mass", 0.0, r"^Invalid base_mass 0.0:"),
        (PAPER_VEHICLE, "occupant_mass", -80.0, r"^Invalid occupant_mass -80.0:"),
        (PAPER_LONGITUDINAL, "drag_coefficient", -1.0, r"^Invalid drag_coefficient -1.0:"),
        (PAPER_LONGITUDINAL, "force", float("nan"), r"^Invalid force nan:"),
        (PAPER_LONGITUDINAL, "gain", 0.0, r"^Invalid gain 0.0:"),
        (PAPER_LONGITUDINAL, "max_speed", -47.8, r"^Invalid max_speed -47.8:"),
        (PAPER_LONGITUDINAL, "max_acceleration", 0.0, r"^Invalid max_acceleration 0.0:"),
        (PAPER_LONGITUDINAL, "max_deceleration", 0.0, r"^Invalid max_deceleration 0.0:"),
        (PAPER_CRASH, "stiffness", 0.0, r"^Invalid stiffness 0.0:"),
        (PAPER_CRASH, "failure_point", -1.0, r"^Invalid failure_point -1.0:"),
        (PAPER_CRASH, "designed_deformation", 0.0, r"^Invalid designed_deformation 0.0:"),
    ],
)
def test_invalid_values(base, field, value, match):
    with pytest.raises(ValueError, match=match):
        replace(base, **{field: value})


@pytest.mark.parametrize("seats", [0, -2])
def test_invalid_seats(seats):
    with pytest.raises(ValueError, match=r"^Invalid seats .*: must be a whole number >= 1"):
        Vehicle(seats=seats)


@pytest.mark.parametrize("seats", [2.5, True])
def test_seats_kind(seats):
    with pytest.raises(TypeError, match=r"^Invalid seats"):
        Vehicle(seats=seats)


def test_wrong_kinds():
    with pytest.raises(TypeError, match=r"^Invalid wheelbase '2': must be a real number"):
        Vehicle(wheelbase="2")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^Invalid crash 1: must be a CrashModel instance"):
        ModelParameters(crash=1)  # type: ignore[arg-type]


def test_universe_bounds():
    with pytest.raises(
        ValueError, match=r"^Invalid upper 1.0: must be finite and > lower \(2\) \[m\]\."
    ):
        FuzzyUniverse(name="x", lower=2.0, upper=1.0, unit="m")


def test_check_convention():
    assert check_convention("corrected") == "corrected"
    with pytest.raises(ValueError, match=r"^Invalid convention 'paper': must be one of"):
        check_convention("paper")


def test_variants_are_validated_dataclasses():
    heavy = replace(PAPER_VEHICLE, base_mass=2000.0)
    assert float(heavy.laden_mass(1)) == 2080.0
    assert LongitudinalControl(drag_coefficient=0.0).drag_coefficient == 0.0
    assert CrashModel(failure_point=0.0).failure_point == 0.0
