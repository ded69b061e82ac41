"""Fitting the crash model to data (Eqs. 6-7): synthetic data, pulses, bad files."""

import dataclasses
import json
import math
from importlib import resources

import numpy as np
import pytest

from escs.analysis.crashtest import (
    CrashTest,
    LpmComparison,
    crash_test_from_pulse,
    fit_crash_test,
    read_crash_csv,
    synthetic_pulse,
)

K, F_P, MASS, SPEED = 894.3e3, 14.10e3, 1247.0, 15.6464  # known synthetic parameters
DATA = resources.files("escs") / "data"


def shipped(name):
    with resources.as_file(DATA / name) as path:
        return path


def test_fit_recovers_parameters_from_shipped_force_deformation():
    fit = fit_crash_test(read_crash_csv(shipped("synthetic-barrier-force-deformation.csv")))
    assert fit.fit.stiffness == pytest.approx(K, rel=0.01)
    assert fit.fit.failure_point == pytest.approx(F_P, rel=0.01)
    assert fit.fit.r_squared > 0.999
    assert fit.comparison == ()  # no mass and speed given


def test_pulse_recovers_the_same_parameters_as_force_deformation():
    pulse = fit_crash_test(
        read_crash_csv(shipped("synthetic-barrier-pulse.csv"), mass=MASS, speed=SPEED)
    )
    pairs = fit_crash_test(read_crash_csv(shipped("synthetic-barrier-force-deformation.csv")))
    assert pulse.fit.stiffness == pytest.approx(K, rel=0.01)
    assert pulse.fit.failure_point == pytest.approx(F_P, rel=0.01)
    assert pulse.fit.stiffness == pytest.approx(pairs.fit.stiffness, rel=0.01)
    assert pulse.fit.failure_point == pytest.approx(pairs.fit.failure_point, rel=0.01)


@pytest.mark.parametrize("seed", range(20))
def test_fit_recovers_parameters_from_noisy_pulses(seed):
    # The shipped data's noise (0.5 m/s^2 at 20 kHz): every seed recovers both within 1 %.
    time, acceleration, _ = synthetic_pulse(noise=0.5, sample_rate=20e3, seed=seed)
    fit = fit_crash_test(crash_test_from_pulse(time, acceleration, mass=MASS, speed=SPEED))
    assert fit.fit.stiffness == pytest.approx(K, rel=0.01)
    assert fit.fit.failure_point == pytest.approx(F_P, rel=0.01)


def test_noise_free_pulse_is_exact():
    time, acceleration, deformation = synthetic_pulse()
    test = crash_test_from_pulse(time, acceleration, mass=MASS, speed=SPEED)
    peak = float(deformation.max())
    assert test.peak_deformation == pytest.approx(peak, rel=1e-4)
    fit = fit_crash_test(test)
    assert fit.fit.stiffness == pytest.approx(K, rel=1e-5)
    assert fit.fit.failure_point == pytest.approx(F_P, rel=1e-3)
    # Energy: the whole kinetic energy is absorbed up to peak deformation.
    assert fit.fit.energy == pytest.approx(0.5 * MASS * SPEED**2, rel=1e-5)


def test_table_4_layout():
    time, acceleration, _ = synthetic_pulse()
    fit = fit_crash_test(crash_test_from_pulse(time, acceleration, mass=MASS, speed=SPEED))
    rows = {row.quantity: row for row in fit.comparison}
    assert set(rows) == {
        "peak_deformation",
        "energy_with_failure_point",
        "energy_without_failure_point",
        "duration",
    }
    # The LPM without the failure point overestimates the peak deformation of a model with one.
    assert rows["peak_deformation"].lpm > rows["peak_deformation"].data
    assert rows["energy_without_failure_point"].discrepancy == pytest.approx(0.0, abs=1e-4)
    data = fit.to_dict()
    assert data["stiffness"] == fit.fit.stiffness
    assert len(data["comparison"]) == 4


def write(tmp_path, text, name="data.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("text", "kwargs", "match"),
    [
        (
            "a,b\n1,2\n3,4\n5,6\n",
            {},
            r"^Invalid file 'data.csv': needs columns deformation and force, or time and "
            r"acceleration; found a, b\.$",
        ),
        (
            "deformation,force\n0.1,1\n0.2,2\n",
            {},
            r"^Invalid file 'data.csv': has 2 data rows; needs >= 3\.$",
        ),
        (
            "deformation,force\n0.1,1\n0.2,abc\n0.3,3\n",
            {},
            r"^Invalid file 'data.csv' row 3, column force: 'abc' is not a number\.$",
        ),
        (
            "deformation,force\n0.1,1\nnan,2\n0.3,3\n",
            {},
            r"^Invalid file 'data.csv' row 3, column deformation: 'nan' must be finite\.$",
        ),
        (
            "deformation,force\n0.1,1\n0.2,\n0.3,3\n",
            {},
            r"^Invalid file 'data.csv' row 3, column force: '' is not a number\.$",
        ),
        (
            "time,acceleration\n0,-1\n0.001,-2\n0.001,-3\n0.003,-4\n",
            {"mass": 1.0, "speed": 1.0},
            r"^Invalid file 'data.csv' row 4, column time: must be strictly increasing\.$",
        ),
        (
            "time,acceleration\n0,-1\n0.001,-2\n0.002,-3\n",
            {},
            r"^Invalid mass None: a crash pulse \('data.csv'\) needs the test's mass",
        ),
        (
            "time,acceleration\n0,-1\n0.001,-2\n0.002,-3\n",
            {"mass": 1000.0, "speed": 10.0},
            r"^Invalid file .data.csv.: acceleration: the closing speed never reaches 0",
        ),
        ("", {}, r"^Invalid file '.*data.csv': is empty; needs a header row\.$"),
    ],
)
def test_bad_files(tmp_path, text, kwargs, match):
    with pytest.raises(ValueError, match=match):
        read_crash_csv(write(tmp_path, text), **kwargs)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(ValueError, match=r"^Invalid file '.*nope.csv': does not exist\.$"):
        read_crash_csv(tmp_path / "nope.csv")
    with pytest.raises(ValueError, match=r": is a directory, not a CSV file\.$"):
        read_crash_csv(tmp_path)


def test_extra_columns_and_header_case(tmp_path):
    path = write(tmp_path, "Deformation, Force ,note\n0,0,a\n0.1,1,b\n0.2,2,c\n")
    test = read_crash_csv(path)
    assert test.force.tolist() == [0.0, 1.0, 2.0]


def test_falling_force_is_rejected():
    test = CrashTest(deformation=np.array([0.1, 0.2, 0.3]), force=np.array([3.0, 2.0, 1.0]))
    with pytest.raises(
        ValueError, match=r"^Invalid data in data: the fitted stiffness .* is not positive"
    ):
        fit_crash_test(test)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mass": -1.0}, r"^Invalid mass -1.0"),
        ({"speed": 0.0}, r"^Invalid speed 0.0"),
        ({"time": [0.0, 0.1]}, r"^Invalid acceleration shape"),
        (
            {"time": [0.0, 0.2, 0.1], "acceleration": [-1.0, -1.0, -1.0]},
            r"^Invalid time at sample 2: must be strictly increasing",
        ),
        ({"acceleration": [-1.0, np.nan, -1.0]}, r"^Invalid acceleration: every sample"),
    ],
)
def test_pulse_rejects(kwargs, match):
    arguments = {
        "time": [0.0, 0.1, 0.2],
        "acceleration": [-1.0, -1.0, -1.0],
        "mass": 1.0,
        "speed": 0.1,
    } | kwargs
    with pytest.raises(ValueError, match=match):
        crash_test_from_pulse(**arguments)


@pytest.mark.parametrize(
    ("text", "kwargs", "match"),
    [
        (
            "deformation,force,force\n0,1,1\n1,2,2\n2,3,3\n",
            {},
            r"^Invalid file 'data.csv': column force appears more than once\.$",
        ),
        (
            "deformation,force,time,acceleration\n0,1,0,1\n1,2,1,2\n2,3,2,3\n",
            {},
            r"^Invalid file 'data.csv': has both deformation/force and time/acceleration",
        ),
        (
            "deformation,force\n0,1\n\n\n1,1_000\n2,3\n",
            {},
            r"^Invalid file 'data.csv' row 5, column force: '1_000' is not a number\.$",
        ),
        (
            "time,acceleration\n0,-1000\n0.01,-1000\n0.02,-1000\n0.03,-1000\n",
            {"mass": 1000.0, "speed": 10.0},
            r"^Invalid file 'data.csv': acceleration: the closing speed reaches 0 after 2 samples",
        ),
    ],
)
def test_more_bad_files(tmp_path, text, kwargs, match):
    with pytest.raises(ValueError, match=match):
        read_crash_csv(write(tmp_path, text), **kwargs)


@pytest.mark.parametrize(
    ("deformation", "force", "match"),
    [
        (
            [0.0, 0.1, 0.2, 0.3],
            [-4e5, -3e5, -2e5, -1e5],
            r"^Invalid force in data: the barrier "
            r"force must be positive",
        ),
        (
            [0.0, 0.1, 0.2, 0.3],
            [5e4, 5e4, 5e4, 5e4],
            r"^Invalid force: samples must not all be "
            r"equal; Eq. \(6\) needs a slope",
        ),
        ([0.0, 1e200, 2e200, 3e200], [1.0, 2e200, 3e200, 4e200], r"^Invalid data: magnitudes"),
    ],
)
def test_nonsense_fits_are_rejected(deformation, force, match):
    test = CrashTest(deformation=np.array(deformation), force=np.array(force))
    with pytest.raises(ValueError, match=match):
        fit_crash_test(test)


def test_pre_trigger_samples_are_left_out(tmp_path):
    time, acceleration, _ = synthetic_pulse()
    lines = ["time,acceleration"] + [f"{t - 0.02:.6f},0.0" for t in time[:200:10]]
    lines += [f"{t:.6f},{a:.9f}" for t, a in zip(time, acceleration, strict=True)]
    path = write(tmp_path, "\n".join(lines) + "\n")
    fit = fit_crash_test(read_crash_csv(path, mass=MASS, speed=SPEED))
    assert fit.fit.stiffness == pytest.approx(K, rel=1e-4)
    assert fit.fit.failure_point == pytest.approx(F_P, rel=1e-2)


def test_json_has_no_nan():
    time, acceleration, _ = synthetic_pulse()
    fit = fit_crash_test(crash_test_from_pulse(time, acceleration, mass=MASS, speed=SPEED))
    data = fit.to_dict()
    assert json.loads(json.dumps(data, allow_nan=False)) == data
    # A discrepancy without data to divide by is NaN in the fit, null in the JSON.
    undefined = LpmComparison(quantity="duration", data=0.0, lpm=0.05, discrepancy=math.nan)
    with_nan = dataclasses.replace(fit, comparison=(*fit.comparison[:3], undefined))
    data = with_nan.to_dict()
    assert data["comparison"][3] == {
        "quantity": "duration",
        "data": 0.0,
        "lpm": 0.05,
        "discrepancy": None,
    }
    assert data["comparison"][:3] == fit.to_dict()["comparison"][:3]
    assert json.loads(json.dumps(data, allow_nan=False)) == data  # no NaN, no infinity


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (
            "deformation,force\n0.1,1\n0.2,2,9\n0.3,3\n",
            r"^Invalid file 'data.csv' row 3: has 3 fields but the header has 2; every row "
            r"must have as many fields as the header\.$",
        ),
        (
            "deformation,force\n0.1,1\n0.2\n0.3,3\n",
            r"^Invalid file 'data.csv' row 3: has 1 fields but the header has 2;",
        ),
        (  # a trailing comma is an extra (empty) field
            "deformation,force\n0.1,1\n0.2,2\n0.3,3,\n",
            r"^Invalid file 'data.csv' row 4: has 3 fields but the header has 2;",
        ),
        (  # in a column that is otherwise ignored, too
            "time,acceleration,note\n0,-1,a\n0.001,-2\n0.002,-3,c\n",
            r"^Invalid file 'data.csv' row 3: has 2 fields but the header has 3;",
        ),
        (  # blank lines are skipped, but counted in the row number
            "deformation,force\n\n0.1,1\n\n0.2,2\n0.3,3,4,5\n",
            r"^Invalid file 'data.csv' row 6: has 4 fields but the header has 2;",
        ),
    ],
)
def test_rows_must_have_the_header_s_fields(tmp_path, text, match):
    with pytest.raises(ValueError, match=match):
        read_crash_csv(write(tmp_path, text), mass=1.0, speed=1.0)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (
            "deformation,force\n0.0,1\n0.1,2\n0.2,3\n0.4,4\n0.3,5\n0.5,6\n",
            r"^Invalid file 'data.csv' row 6, column deformation: 0.3 is below the previous "
            r"row's 0.4; rows must be in order of increasing deformation\.$",
        ),
        (  # the line in the file, blank lines included
            "deformation,force\n0.2,1\n\n0.1,2\n0.3,3\n",
            r"^Invalid file 'data.csv' row 4, column deformation: 0.1 is below the previous "
            r"row's 0.2;",
        ),
        (  # a cell that is not a number is named first
            "deformation,force\n0.2,1\n0.1,2\n0.3,x\n",
            r"^Invalid file 'data.csv' row 4, column force: 'x' is not a number\.$",
        ),
    ],
)
def test_deformation_must_not_decrease(tmp_path, text, match):
    with pytest.raises(ValueError, match=match):
        read_crash_csv(write(tmp_path, text))


def test_out_of_order_rows_are_rejected_not_sorted(tmp_path):
    # The shipped data with two rows exchanged: rejected at the second of them.
    lines = shipped("synthetic-barrier-force-deformation.csv").read_text().splitlines()
    lines[7], lines[8] = lines[8], lines[7]
    path = write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=r"^Invalid file 'data.csv' row 9, column deformation: "):
        read_crash_csv(path)


def test_equal_deformations_are_in_order(tmp_path):
    # Non-decreasing: a repeated deformation (a plateau of the data) is accepted.
    test = read_crash_csv(write(tmp_path, "deformation,force\n0,1\n0.1,2\n0.1,2.5\n0.2,3\n"))
    assert test.deformation.tolist() == [0.0, 0.1, 0.1, 0.2]
    assert test.force.tolist() == [1.0, 2.0, 2.5, 3.0]


@pytest.mark.parametrize(
    "name", ["synthetic-barrier-force-deformation.csv", "synthetic-barrier-pulse.csv"]
)
def test_shipped_files_are_in_order_with_full_rows(name):
    test = read_crash_csv(shipped(name), mass=MASS, speed=SPEED)
    assert np.all(np.diff(test.deformation) >= 0)
    assert test.deformation.size > 1000
