"""Dynamics (Eqs. 1-4, §2.3-2.5): closed form against the integrator."""

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from escs.kernel import formulas
from escs.model.dynamics import (
    MotionParameters,
    braking_outcome,
    controlled_acceleration,
    impact_speed,
    path_length_to_x,
    path_position,
    simulate,
    stopping_distance,
    vehicle_rhs,
)
from escs.parameters import LongitudinalControl

# Fact 1 (DESIGN.md): constant 5 m/s^2, v = sqrt(v0^2 - 2*5*d).
FACT_1 = [(12.0, 6.6332), (16.0, 12.4900), (20.0, 17.3205)]

# Other parameter sets, so that every piece of the braking law is exercised.
WEAK = LongitudinalControl(force=3000.0, gain=0.5)  # affine (F + c v)/m, then linear
SOFT_GAIN = LongitudinalControl(gain=0.05)  # saturated, then linear from 20 m/s down
NO_DRAG = LongitudinalControl(force=3000.0, gain=0.5, drag_coefficient=0.0)


@pytest.mark.parametrize(("speed", "printed"), FACT_1)
def test_fact_1_impact_speeds(speed, printed):
    # Rounded to 4 decimals in DESIGN.md: atol is half a unit of the last digit.
    assert float(impact_speed(speed, 10.0)) == pytest.approx(printed, abs=5e-5)
    assert float(impact_speed(speed, 10.0)) == pytest.approx(np.sqrt(speed**2 - 100.0), rel=1e-12)


def test_section_2_5_impact_speed():
    # §2.5 prints 17.32 m/s (4 significant digits).
    assert float(impact_speed(20.0, 10.0)) == pytest.approx(17.32, abs=5e-3)


def test_requested_force_exceeds_limit_with_paper_parameters():
    # Down to 0.02 m/s: only below about 0.01 m/s does the P action fall under the limit.
    speeds = np.linspace(0.02, 47.8, 500)
    for mass in (1247.0, 1407.0, 1647.0):
        np.testing.assert_array_equal(controlled_acceleration(speeds, 0.0, mass=mass), -5.0)


def test_controller_saturations():
    # Full throttle: (F - c v) / m, limited to 8.5 m/s^2 for a light vehicle.
    assert float(controlled_acceleration(10.0, 30.0)) == pytest.approx((10600 - 1400) / 1407)
    assert float(controlled_acceleration(10.0, 30.0, mass=1000.0)) == 8.5
    # Tiny speed error: unsaturated P action, below the limit.
    small = float(controlled_acceleration(0.001, 0.0, mass=1407.0))
    assert small == pytest.approx(-(10600 * 70 * 0.001 + 140 * 0.001) / 1407.0)


def test_stops_before_target():
    outcome = braking_outcome(8.0, 10.0)
    assert not bool(outcome.collided)
    assert float(outcome.impact_speed) == 0.0
    assert np.isnan(outcome.impact_time)
    assert float(outcome.stopping_distance) == pytest.approx(6.4, abs=1e-4)
    assert simulate(8.0, distance=10.0).event == "stopped"


def test_stopping_distance_paper():
    # 400 / 10 = 40 m, plus the last 9.5 mm/s braked by the unsaturated controller.
    assert float(stopping_distance(20.0)) == pytest.approx(40.0, abs=1e-4)
    assert float(stopping_distance(20.0)) > 40.0


def test_impact_time_closed_form():
    assert float(braking_outcome(20.0, 10.0).impact_time) == pytest.approx(
        (20.0 - np.sqrt(300.0)) / 5.0, rel=1e-12
    )


@pytest.mark.parametrize(
    ("longitudinal", "speed", "distance"),
    [
        (None, 20.0, 10.0),
        (None, 12.0, 14.39),
        (None, 0.005, 1e-6),
        (WEAK, 20.0, 10.0),
        (WEAK, 20.0, 50.0),
        (WEAK, 3.0, 2.0),
        (WEAK, 1.5, 1.0),
        (WEAK, 0.5, 0.39),
        (SOFT_GAIN, 20.0, 39.0),
        (SOFT_GAIN, 20.0, 41.0),
        (NO_DRAG, 20.0, 30.0),
        (NO_DRAG, 1.5, 1.2),
    ],
)
def test_closed_form_agrees_with_integrator(longitudinal, speed, distance):
    longitudinal = longitudinal or LongitudinalControl()
    closed = braking_outcome(speed, distance, mass=1407.0, longitudinal=longitudinal)
    run = simulate(speed, distance=distance, mass=1407.0, longitudinal=longitudinal)
    assert run.collided == bool(closed.collided)
    assert run.impact_speed == pytest.approx(float(closed.impact_speed), rel=1e-6)
    assert run.impact_time == pytest.approx(float(closed.impact_time), rel=1e-6)


@given(
    speed=st.floats(0.5, 47.8),
    fraction=st.floats(0.01, 1.2),
    force=st.floats(1000.0, 20000.0),
    gain=st.floats(0.05, 100.0),
    drag=st.floats(0.0, 500.0),
    mass=st.floats(800.0, 3000.0),
)
# Found by hypothesis: the integrator stepped over the law's kink at 7.5 m/s (3e-6 off);
# simulate() now restarts at each kink.
@example(
    speed=45.30510078537539, fraction=0.984375, force=10642.0, gain=0.05, drag=0.984375, mass=800.0
)
def test_closed_form_agrees_with_integrator_property(speed, fraction, force, gain, drag, mass):
    longitudinal = LongitudinalControl(force=force, gain=gain, drag_coefficient=drag)
    stop = float(stopping_distance(speed, mass=mass, longitudinal=longitudinal))
    distance = fraction * stop
    closed = braking_outcome(speed, distance, mass=mass, longitudinal=longitudinal)
    run = simulate(speed, distance=distance, mass=mass, longitudinal=longitudinal)
    if abs(fraction - 1.0) > 1e-3:  # away from the stopping point itself
        assert run.collided == bool(closed.collided)
    # Just short of the stopping point the impact speed is a tiny difference that the
    # integrator's tolerance dominates: 1e-6 m/s absolute there.
    assert run.impact_speed == pytest.approx(float(closed.impact_speed), rel=1e-6, abs=1e-6)


@given(
    speed=st.floats(0.1, 47.8),
    distances=st.lists(st.floats(0.01, 300.0), min_size=2, max_size=6),
)
def test_impact_speed_decreases_with_distance(speed, distances):
    distances = sorted(distances)
    values = impact_speed(speed, distances, longitudinal=WEAK)
    assert np.all(np.diff(values) <= 1e-12)
    assert np.all(values >= 0.0)
    assert np.all(values <= speed)


@given(speed=st.lists(st.floats(0.1, 47.8), min_size=1, max_size=5), distance=st.floats(0.1, 60))
def test_scalar_and_array_calls_agree(speed, distance):
    # NumPy's vectorised exp/log may differ from the scalar path in the last bit, and the
    # affine braking piece uses them: agreement to a few ulp.
    array = impact_speed(np.array(speed), distance, longitudinal=WEAK)
    for i, v in enumerate(speed):
        assert float(impact_speed(v, distance, longitudinal=WEAK)) == pytest.approx(
            array[i], rel=1e-14, abs=1e-300
        )
    paper = impact_speed(np.array(speed), distance)
    for i, v in enumerate(speed):  # the saturated piece is plain arithmetic: exact
        assert float(impact_speed(v, distance)) == paper[i]


def test_steered_path_geometry_fact_1():
    # gamma = 0.15 rad, L = 2.55 m: x = 10 m after about 10.7 m of arc, y about 3.28 m.
    arc = float(path_length_to_x(10.0, 0.15))
    assert arc == pytest.approx(10.7036, abs=1e-4)
    point = path_position(arc, 0.15)
    assert float(point.x) == pytest.approx(10.0, rel=1e-12)
    assert float(point.y) == pytest.approx(3.28, abs=5e-3)
    assert float(impact_speed(20.0, arc)) == pytest.approx(17.12, abs=5e-3)


def test_simulation_to_x_matches_geometry():
    run = simulate(20.0, distance=10.0, steering_angle=0.15, target="x")
    arc = float(path_length_to_x(10.0, 0.15))
    assert run.path_length[-1] == pytest.approx(arc, rel=1e-8)
    assert run.y[-1] == pytest.approx(float(path_position(arc, 0.15).y), rel=1e-7)
    assert run.impact_speed == pytest.approx(float(impact_speed(20.0, arc)), rel=1e-8)


def test_simulation_path_matches_closed_form_position():
    run = simulate(20.0, distance=10.0, steering_angle=-0.1, max_step=0.01)
    point = path_position(run.path_length, -0.1)
    np.testing.assert_allclose(run.x, point.x, atol=1e-8)
    np.testing.assert_allclose(run.y, point.y, atol=1e-8)
    np.testing.assert_allclose(run.heading, point.heading, atol=1e-9)
    assert run.y[-1] < 0  # negative steering turns right
    assert len(run.time) > 10


def test_straight_path_and_unreachable_x():
    assert float(path_length_to_x(10.0, 0.0)) == 10.0
    assert float(path_length_to_x(100.0, 0.17)) == np.inf
    point = path_position([0.0, 5.0], 0.0)
    assert point.y.tolist() == [0.0, 0.0]


def test_vehicle_rhs_python_control_order():
    params = MotionParameters()
    state = np.array([0.0, 0.0, 0.0, 20.0, 0.0])
    derivative = vehicle_rhs(0.0, state, (0.15, 0.0), params)
    assert derivative[0] == 20.0
    assert derivative[2] == pytest.approx(20.0 / 2.55 * np.tan(0.15))
    assert derivative[3] == -5.0
    assert derivative[4] == 20.0
    # Saturated speed integrator: no acceleration beyond max_speed.
    fast = np.array([0.0, 0.0, 0.0, 47.8, 0.0])
    assert vehicle_rhs(0.0, fast, (0.0, 60.0), params)[3] == 0.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"speed": -1.0, "distance": 10.0}, r"^Invalid speed -1.0: must be finite and > 0"),
        ({"speed": 0.0, "distance": 10.0}, r"^Invalid speed 0.0:"),
        ({"speed": 50.0, "distance": 10.0}, r"and <= 47.8 \[m/s\]"),
        ({"speed": 20.0, "distance": 0.0}, r"^Invalid distance 0.0: must be finite and > 0 \[m\]"),
        ({"speed": 20.0, "distance": float("inf")}, r"^Invalid distance inf:"),
        ({"speed": 20.0, "distance": 1.0, "mass": -1.0}, r"^Invalid mass -1.0:"),
    ],
)
def test_braking_rejects(kwargs, match):
    with pytest.raises(ValueError, match=match):
        braking_outcome(**kwargs)


def test_braking_rejects_parameters_kind():
    with pytest.raises(TypeError, match="must be a LongitudinalControl instance"):
        braking_outcome(20.0, 10.0, longitudinal="paper")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"steering_angle": 0.2}, r"^Invalid steering_angle 0.2: must be finite and within"),
        ({"target": "y"}, r"^Invalid target 'y': must be one of path, x"),
        ({"stop_speed": 0.0}, r"^Invalid stop_speed 0.0:"),
        ({"mass": 0.0}, r"^Invalid mass 0.0:"),
        ({"wheelbase": -2.0}, r"^Invalid wheelbase -2.0:"),
    ],
)
def test_simulate_rejects(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate(20.0, distance=10.0, **kwargs)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: path_position(-1.0, 0.0), r"^Invalid path_length -1.0:"),
        (lambda: path_position(1.0, 0.0, wheelbase=0.0), r"^Invalid wheelbase 0.0:"),
        (lambda: path_length_to_x(0.0, 0.1), r"^Invalid x 0.0:"),
        (lambda: path_length_to_x(1.0, -0.5), r"^Invalid steering_angle -0.5:"),
        (lambda: path_length_to_x(1.0, 0.1, wheelbase=-1.0), r"^Invalid wheelbase -1.0:"),
        (lambda: stopping_distance(-3.0), r"^Invalid speed -3.0:"),
    ],
)
def test_geometry_rejects(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_newton_polish_converges_from_either_side():
    # The affine piece: compare with a dense trapezoidal integration of dx = m v dv/(F + c v).
    mass, force, drag = 1407.0, 3000.0, 140.0
    low = formulas.braking_regime(mass, force, drag, WEAK.gain, WEAK.max_deceleration)[2]
    for distance in (0.5, 10.0, 40.0):
        speed = formulas.affine_speed_after(20.0, distance, low, mass, force, drag)
        grid = np.linspace(speed, 20.0, 200001)
        integrand = mass * grid / (force + drag * grid)
        assert np.trapezoid(integrand, grid) == pytest.approx(distance, rel=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"longitudinal": "paper"}, TypeError, r"^Invalid longitudinal 'paper'"),
        ({"speed": [20.0, 30.0]}, TypeError, r"^Invalid speed \[20.0, 30.0\]: must be a real"),
        ({"rtol": -1.0}, ValueError, r"^Invalid rtol -1.0: must be finite and > 0"),
        ({"atol": 0.0}, ValueError, r"^Invalid atol 0.0:"),
        ({"max_step": 0.0}, ValueError, r"^Invalid max_step 0.0: must be > 0"),
    ],
)
def test_simulate_rejects_kinds_and_tolerances(kwargs, error, match):
    arguments = {"speed": 20.0, "distance": 10.0} | kwargs
    with pytest.raises(error, match=match):
        simulate(**arguments)


def test_path_position_is_finite_for_astronomic_distances():
    point = path_position([1e200, 1e300], 0.0)
    assert point.y.tolist() == [0.0, 0.0]
    assert np.all(np.isfinite(path_position(1e200, 0.1).y))


def test_small_headings_keep_precision():
    # 1 - cos(h) loses every digit for h ~ 1e-9; 2 sin(h/2)^2 does not.
    y = float(path_position(1e-3, 1e-6).y)
    curvature = np.tan(1e-6) / 2.55
    assert y == pytest.approx(0.5 * curvature * 1e-6, rel=1e-9)


def test_a_vanishing_drag_does_not_overflow_the_interpreted_kernel():
    # Found by hypothesis: c = 9e-163 N s/m puts the saturation speed near 1e165 m/s,
    # where squaring in Python raises OverflowError; the kernel multiplies instead.
    _, saturated, _, tail = formulas.braking_regime(800.0, 1000.0, 9.1e-163, 1.0, 5.0)
    assert saturated > 1e160
    assert tail == np.inf
    law = LongitudinalControl(force=1000.0, gain=1.0, drag_coefficient=9.1e-163)
    closed = braking_outcome(1.0, 0.5, mass=800.0, longitudinal=law)
    run = simulate(1.0, distance=0.5, mass=800.0, longitudinal=law)
    assert run.impact_speed == pytest.approx(float(closed.impact_speed), rel=1e-6)
