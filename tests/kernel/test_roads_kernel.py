"""Kernel formulas for the roads beyond the paper (DESIGN: grip, two vehicles, oblique)."""

import math

import numpy as np
import pytest

from escs.kernel import formulas as f
from escs.parameters import PAPER

LAW = PAPER.longitudinal
WHEELBASE = PAPER.vehicle.wheelbase


def _regime(mass):
    return f.braking_regime(mass, LAW.force, LAW.drag_coefficient, LAW.gain, LAW.max_deceleration)


def _law(mass):
    rate, saturated, linear, _ = _regime(mass)
    return (mass, LAW.force, LAW.drag_coefficient, LAW.max_deceleration, rate, saturated, linear)


@pytest.mark.parametrize(
    ("speed", "lateral", "combined"),
    [(12.0, 8.54, 1.01), (16.0, 15.17, 1.63), (20.0, 23.71, 2.47)],
)
def test_the_papers_steered_path_needs_more_grip_than_a_dry_road(speed, lateral, combined):
    curvature = math.tan(0.15) / WHEELBASE
    # The design notes round 8.535 up to 8.54: within 0.1 %.
    assert speed**2 * curvature == pytest.approx(lateral, rel=1e-3)
    decel = f.deceleration(speed, *_law(1327.0)[:4], *_regime(1327.0)[:3])
    assert decel == LAW.max_deceleration
    assert f.friction_demand(speed, decel, curvature) == pytest.approx(combined, abs=0.005)


def test_two_vehicle_crash_of_the_design_notes():
    ego, other, dv_ego, dv_other, energy = f.two_vehicle_crash(
        17.3205, 1327.0, 894.3e3, 1400.0, 894.3e3, 0.0
    )
    assert (ego, other) == pytest.approx((0.33803, 0.33803), abs=1e-5)
    assert ego + other == pytest.approx(0.67607, abs=1e-5)
    assert (dv_ego, dv_other) == pytest.approx((8.892, 8.428), abs=1e-3)
    reduced = 1327.0 * 1400.0 / 2727.0
    assert energy == pytest.approx(0.5 * reduced * 17.3205**2)
    # Momentum: m1 dV1 = m2 dV2.
    assert 1327.0 * dv_ego == pytest.approx(1400.0 * dv_other)


def test_a_rigid_barrier_is_the_limit_and_gives_eq_5_exactly():
    mass, stiffness, speed = 1407.0, 894.3e3, 17.3205
    ego, other, dv_ego, dv_other, _ = f.two_vehicle_crash(
        speed, mass, stiffness, math.inf, math.inf, 0.3
    )
    assert ego == f.peak_deformation(speed, f.deformation_per_speed(mass, stiffness))
    assert (other, dv_other) == (0.0, 0.0)
    assert dv_ego == pytest.approx(1.3 * speed, rel=1e-15)


def test_a_softer_vehicle_takes_the_larger_share():
    ego, other, *_ = f.two_vehicle_crash(10.0, 1300.0, 900e3, 1300.0, 300e3, 0.0)
    assert other == pytest.approx(3 * ego)


def test_closing_speed_is_the_normal_component_unless_frontal():
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    assert f.closing_speed(20 * c, 20 * s, 1.0, 0.0, False) == pytest.approx(20 * c)
    assert f.closing_speed(20 * c, 20 * s, 1.0, 0.0, True) == pytest.approx(20.0)
    assert f.closing_speed(-5.0, 0.0, 1.0, 0.0, False) == 0.0  # separating


@pytest.mark.parametrize("mass", [1327.0, 1407.0, 1647.0])
@pytest.mark.parametrize("speed", [0.01, 0.5, 3.0, 12.0, 20.0, 40.0])
def test_braking_at_time_inverts_impact(speed, mass):
    law = _law(mass)
    regime = _regime(mass)
    end = f.stop_time(speed, *law)
    for time in np.linspace(0.0, end, 37)[1:-1]:
        distance, now = f.braking_at_time(speed, float(time), *law)
        hit, at, when = f.impact(
            speed, distance, mass, LAW.force, LAW.drag_coefficient, LAW.max_deceleration, *regime
        )
        assert hit
        assert at == pytest.approx(now, rel=1e-9, abs=1e-12)
        assert when == pytest.approx(time, rel=1e-9, abs=1e-12)


def test_braking_at_time_ends_at_standstill_at_the_stopping_distance():
    mass = 1407.0
    law = _law(mass)
    regime = _regime(mass)
    end = f.stop_time(20.0, *law)
    distance, now = f.braking_at_time(20.0, end, *law)
    assert now == pytest.approx(f.STANDSTILL_SPEED, rel=1e-9)
    stop = f.stopping_distance(
        20.0, mass, LAW.force, LAW.drag_coefficient, LAW.max_deceleration, *regime
    )
    assert stop - 1e-5 < distance < stop
    assert f.braking_at_time(20.0, 10 * end, *law)[1] < 1e-12


def test_braking_at_time_without_drag_is_constant_deceleration():
    mass, force = 1400.0, 5600.0
    rate, saturated, linear, _ = f.braking_regime(mass, force, 0.0, 70.0, 9.0)
    distance, now = f.braking_at_time(10.0, 1.0, mass, force, 0.0, 9.0, rate, saturated, linear)
    assert now == pytest.approx(10.0 - 4.0, rel=1e-12)
    assert distance == pytest.approx(10.0 - 2.0, rel=1e-12)


def test_harm_model_of_the_peer():
    # Geisslinger et al. (2023): 50 % MAIS3+ at a frontal dV of 4.457 / 0.177 = 25.2 m/s.
    assert f.occupant_harm(4.457 / 0.177, 0) == pytest.approx(0.5)
    assert f.occupant_harm(10.0, 0) == pytest.approx(0.064, abs=5e-4)
    assert f.occupant_harm(20.0, 1) == pytest.approx(0.338, abs=5e-4)
    assert f.occupant_harm(20.0, 2) == pytest.approx(0.206, abs=5e-4)
    assert f.vulnerable_harm(3.164 / 0.288) == pytest.approx(0.5)


@pytest.mark.parametrize(
    ("degrees", "area"),
    [(0, 0), (44, 0), (-44, 0), (46, 1), (-120, 1), (136, 2), (180, 2), (340, 0)],
)
def test_impact_areas_wrap_the_angle(degrees, area):
    # 340 degrees is a front hit (the peer's code scores it as rear: docs/errata.md).
    assert f.impact_area(math.radians(degrees)) == area


def test_relative_speed_is_the_vehicles_own_against_a_standing_body():
    assert f.relative_velocity(17.3, 0.3, 0.0, 0.0)[2] == 17.3
    x, y, size = f.relative_velocity(10.0, 0.0, -10.0, 0.0)  # head-on, both at 10 m/s
    assert (x, y, size) == (20.0, 0.0, 20.0)
