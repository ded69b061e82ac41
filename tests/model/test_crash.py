"""Lumped-parameter crash model (Eqs. 5-8, Tables 3-4)."""

import numpy as np
import pytest

from escs.model.crash import (
    STANDARD_GRAVITY,
    barrier_crash,
    collision_energy,
    crash_pulse,
    discrepancy,
    fit_stiffness,
    peak_acceleration,
    peak_deformation,
    time_to_peak,
)
from escs.paper.published import TABLE_2_FE, TABLE_4
from escs.parameters import CrashModel

FE_SPEED, FE_MASS = TABLE_2_FE["impact_speed"], TABLE_2_FE["mass"]  # Table 2: 15.6464 m/s, 1247 kg
LPM = {row.quantity: row for row in TABLE_4}  # Table 4, p. 9 of the paper


def test_table_4_peak_deformation():
    # Printed 0.5842 m; v sqrt(m/k) = 0.58426 m (fact 2). 4 decimals: within 0.02 %.
    assert float(peak_deformation(FE_SPEED, FE_MASS)) == pytest.approx(
        LPM["peak_deformation"].lpm, rel=2e-4
    )


def test_fact_2_section_4_5():
    assert float(peak_deformation(np.sqrt(300.0), 1407.0)) == pytest.approx(0.6870, abs=5e-5)


@pytest.mark.parametrize(
    ("quantity", "with_failure_point"),
    [("energy_with_failure_point", True), ("energy_without_failure_point", False)],
)
def test_table_4_energies(quantity, with_failure_point):
    # Printed to 4 significant digits (160.9 kJ, 152.6 kJ): within 0.05 %.
    delta = peak_deformation(FE_SPEED, FE_MASS)
    energy = float(collision_energy(delta, with_failure_point=with_failure_point))
    assert energy == pytest.approx(LPM[quantity].lpm, rel=5e-4)


def test_fact_7_printed_failure_point_does_not_reproduce_table_4():
    delta = peak_deformation(FE_SPEED, FE_MASS)
    as_printed = CrashModel(failure_point=1.410e3)  # Table 3
    energy = float(collision_energy(delta, crash=as_printed))
    assert energy == pytest.approx(153.46e3, rel=1e-3)
    assert abs(energy - LPM["energy_with_failure_point"].lpm) / 160.9e3 > 0.04


def test_energy_without_failure_point_is_kinetic_energy():
    outcome = barrier_crash(FE_SPEED, FE_MASS)
    assert float(outcome.energy_without_failure_point) == pytest.approx(
        0.5 * FE_MASS * FE_SPEED**2, rel=1e-12
    )


@pytest.mark.xfail(reason="Table 4 prints 0.0590 s; (pi/2) sqrt(m/k) = 0.0587 s (fact 10)")
def test_table_4_duration_as_printed():
    assert float(time_to_peak(FE_MASS)) == pytest.approx(LPM["duration"].lpm, rel=2e-3)


def test_table_4_duration_fact_10():
    duration = float(time_to_peak(FE_MASS))
    assert duration == pytest.approx(0.0587, abs=5e-5)
    # The printed value is the next 1 ms sample after the true peak.
    assert np.ceil(duration * 1e3) / 1e3 == LPM["duration"].lpm


@pytest.mark.parametrize(
    "quantity", ["peak_deformation", "energy_with_failure_point", "energy_without_failure_point"]
)
def test_table_4_discrepancy_column(quantity):
    row = LPM[quantity]
    outcome = barrier_crash(FE_SPEED, FE_MASS)
    computed = {
        "peak_deformation": outcome.peak_deformation,
        "energy_with_failure_point": outcome.energy_with_failure_point,
        "energy_without_failure_point": outcome.energy_without_failure_point,
    }[quantity]
    # Printed to 4 decimals from rounded values: half a unit plus the rounding of the inputs.
    assert abs(float(discrepancy(row.fe, computed))) == pytest.approx(row.discrepancy, abs=5e-4)


def test_discrepancy_from_printed_values_is_eq_8():
    for row in TABLE_4:
        assert abs(float(discrepancy(row.fe, row.lpm))) == pytest.approx(row.discrepancy, abs=5e-5)


def test_peak_acceleration():
    a = float(peak_acceleration(FE_SPEED, FE_MASS))
    assert a == pytest.approx(FE_SPEED * np.sqrt(894.3e3 / FE_MASS))
    assert barrier_crash(FE_SPEED, FE_MASS).peak_acceleration_g == pytest.approx(
        a / STANDARD_GRAVITY
    )


def test_crash_pulse_matches_closed_form():
    pulse = crash_pulse(FE_SPEED, FE_MASS, samples=1001)
    assert pulse.deformation[-1] == pytest.approx(float(peak_deformation(FE_SPEED, FE_MASS)))
    assert pulse.time[-1] == pytest.approx(float(time_to_peak(FE_MASS)))
    assert pulse.velocity[0] == FE_SPEED
    assert pulse.velocity[-1] == pytest.approx(0.0, abs=1e-12)
    # Newton: m a = -k x (Eq. 5 with no external force after contact).
    np.testing.assert_allclose(FE_MASS * pulse.acceleration, -894.3e3 * pulse.deformation)
    assert -pulse.acceleration.min() == pytest.approx(float(peak_acceleration(FE_SPEED, FE_MASS)))


def test_barrier_crash_broadcasts():
    outcome = barrier_crash([10.0, 20.0], [[1247.0], [1407.0]])
    assert outcome.peak_deformation.shape == (2, 2)
    assert outcome.time_to_peak.shape == (2, 2)
    assert float(barrier_crash(0.0, 1247.0).peak_deformation) == 0.0


def test_fit_recovers_parameters_from_noisy_data():
    rng = np.random.default_rng(7)
    delta = np.linspace(0.0, 0.58, 400)
    force = 14.1e3 + 894.3e3 * delta + rng.normal(0.0, 5e3, delta.size)
    fit = fit_stiffness(delta, force)
    assert fit.stiffness == pytest.approx(894.3e3, rel=0.01)
    assert fit.failure_point == pytest.approx(14.1e3, rel=0.1)
    assert 0.99 < fit.r_squared <= 1.0
    assert fit.energy == pytest.approx(14.1e3 * 0.58 + 0.5 * 894.3e3 * 0.58**2, rel=0.01)
    model = fit.crash_model()
    assert model.stiffness == fit.stiffness


def test_fit_exact_line():
    fit = fit_stiffness([0.3, 0.1, 0.2], [3.0, 1.0, 2.0])
    assert fit.stiffness == pytest.approx(10.0)
    assert fit.failure_point == pytest.approx(0.0, abs=1e-12)
    assert fit.r_squared == pytest.approx(1.0)
    assert fit.energy == pytest.approx(0.5 * 10 * (0.3**2 - 0.1**2))


@pytest.mark.parametrize(
    ("deformation", "force", "match"),
    [
        ([0.1, 0.2], [1.0, 2.0], r"^Invalid deformation length 2: must be >= 3 samples"),
        ([0.1, 0.2, 0.3], [1.0, 2.0], r"^Invalid force shape \(2,\): must match"),
        (
            [0.1, np.nan, 0.3],
            [1.0, 2.0, 3.0],
            r"^Invalid deformation: every sample must be finite",
        ),
        ([0.1, 0.2, 0.3], [1.0, np.inf, 3.0], r"^Invalid force: every sample must be finite"),
        ([0.2, 0.2, 0.2], [1.0, 2.0, 3.0], r"^Invalid deformation: samples must not all be equal"),
    ],
)
def test_fit_rejects(deformation, force, match):
    with pytest.raises(ValueError, match=match):
        fit_stiffness(deformation, force)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: peak_deformation(-1.0, 1247.0), r"^Invalid speed -1.0: must be finite and >= 0"),
        (lambda: peak_deformation(10.0, 0.0), r"^Invalid mass 0.0: must be finite and > 0 \[kg\]"),
        (lambda: time_to_peak(-1.0), r"^Invalid mass -1.0:"),
        (lambda: peak_acceleration(np.nan, 1.0), r"^Invalid speed nan:"),
        (lambda: collision_energy(-0.1), r"^Invalid deformation -0.1:"),
        (lambda: barrier_crash(1.0, -1.0), r"^Invalid mass -1.0:"),
        (lambda: crash_pulse(10.0, 1247.0, samples=1), r"^Invalid samples 1: must be a whole"),
        (lambda: discrepancy(0.0, 1.0), r"^Invalid reference 0.0: must be finite and non-zero"),
    ],
)
def test_rejects(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_rejects_crash_kind():
    with pytest.raises(TypeError, match="must be a CrashModel instance"):
        peak_deformation(10.0, 1247.0, crash=894.3e3)  # type: ignore[arg-type]


def test_fitted_negative_failure_point_is_not_clipped():
    fit = fit_stiffness([0.1, 0.2, 0.3], [-1e3 + 5e4, -1e3 + 1e5, -1e3 + 1.5e5])
    assert fit.failure_point == pytest.approx(-1e3)
    with pytest.raises(ValueError, match=r"^Invalid failure_point -(999\.9|1000\.0).*>= 0 \[N\]"):
        fit.crash_model()
