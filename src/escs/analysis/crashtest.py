"""Fitting the crash model to barrier-test data (§3.2).

A user's crash data come either as force-deformation pairs or as a crash
pulse (acceleration against time, the form in which barrier tests are
published).  A pulse is integrated, with the test's mass and impact speed,
to deformation and force (``f = -m a``) up to peak deformation.  Either way
the failure point and stiffness of Eq. (6) are fitted by linear least
squares (Eq. 7), and the lumped-parameter model with the fitted stiffness is
compared with the data in the layout of Table 4.

Examples
--------
>>> import numpy as np
>>> time, acceleration, _ = synthetic_pulse()
>>> test = crash_test_from_pulse(time, acceleration, mass=1247.0, speed=15.6464)
>>> fit = fit_crash_test(test)
>>> round(fit.fit.stiffness / 1e3), round(fit.fit.failure_point / 1e3, 1)
(894, 14.1)
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from escs._io import json_ready, read_text
from escs._validation import (
    InputError,
    check_positive,
    check_samples,
    check_scalar,
    shown,
)
from escs.model.crash import StiffnessFit, barrier_crash, discrepancy, fit_stiffness
from escs.parameters import CrashModel

__all__ = [
    "CrashTest",
    "CrashTestFit",
    "LpmComparison",
    "crash_test_from_pulse",
    "fit_crash_test",
    "read_crash_csv",
    "synthetic_pulse",
]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True, kw_only=True)
class CrashTest:
    """Force-deformation data of one barrier test.

    Attributes
    ----------
    deformation : numpy.ndarray, shape (n,)
        Crumple-zone deformation [m].
    force : numpy.ndarray, shape (n,)
        Barrier force [N].
    time : numpy.ndarray or None, shape (n,)
        Sample times, when the data came as a pulse [s].
    mass : float or None
        Test mass, if known [kg].
    speed : float or None
        Impact speed, if known [m/s].
    source : str
        Where the data came from (file name or description).
    """

    deformation: FloatArray
    force: FloatArray
    time: FloatArray | None = None
    mass: float | None = None
    speed: float | None = None
    source: str = "data"

    @property
    def peak_deformation(self) -> float:
        """Largest deformation in the data [m]."""
        return float(np.max(self.deformation))

    @property
    def duration(self) -> float | None:
        """Time from contact to peak deformation, for a pulse [s]."""
        if self.time is None:
            return None
        return float(self.time[int(np.argmax(self.deformation))] - self.time[0])


def _check_mass_speed(mass: Any, speed: Any) -> tuple[float, float]:
    m = float(check_positive("mass", check_scalar("mass", mass, "kg"), "kg"))
    v = float(check_positive("speed", check_scalar("speed", speed, "m/s"), "m/s"))
    return m, v


def crash_test_from_pulse(
    time: npt.ArrayLike,
    acceleration: npt.ArrayLike,
    *,
    mass: float,
    speed: float,
    source: str = "pulse",
) -> CrashTest:
    """Integrate a crash pulse to force-deformation data.

    Parameters
    ----------
    time : array_like, shape (n,)
        Sample times, strictly increasing, n >= 3 [s].
    acceleration : array_like, shape (n,)
        Vehicle acceleration along its direction of travel, negative while
        crushing [m/s^2].
    mass : float
        Test mass, > 0 [kg].
    speed : float
        Impact speed at the first sample, > 0 [m/s].
    source : str, optional
        Description kept with the data.

    Returns
    -------
    CrashTest
        Deformation ``x = integral v dt`` with ``v = speed + integral a dt``,
        force ``-mass * a``, up to the instant the closing speed reaches 0
        (interpolated).

    Raises
    ------
    ValueError
        If the arrays differ in length, hold fewer than 3 samples or a
        non-finite value, the time is not strictly increasing, or the
        closing speed never reaches 0.
    """
    from scipy.integrate import cumulative_trapezoid  # loaded when first needed

    m, v0 = _check_mass_speed(mass, speed)
    t, a = check_samples("time", time, "acceleration", acceleration)
    if np.any(np.diff(t) <= 0):
        row = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
        raise InputError(f"Invalid time at sample {row}: must be strictly increasing [s].")
    velocity = v0 + cumulative_trapezoid(a, t, initial=0.0)
    stopped = np.flatnonzero(velocity <= 0.0)
    if stopped.size == 0:
        raise InputError(
            f"Invalid acceleration: the closing speed never reaches 0 (ends at "
            f"{velocity[-1]:.4g} m/s); it must be negative while crushing and integrate "
            f"to -speed [m/s^2]."
        )
    end = int(stopped[0])
    if end < 2:
        raise InputError(
            f"Invalid acceleration: the closing speed reaches 0 after {end + 1} samples; "
            "needs >= 3 samples up to peak deformation."
        )
    # Interpolate the instant of zero closing speed within the last interval.
    fraction = velocity[end - 1] / (velocity[end - 1] - velocity[end]) if end > 0 else 0.0
    t_peak = t[end - 1] + fraction * (t[end] - t[end - 1]) if end > 0 else t[0]
    a_peak = a[end - 1] + fraction * (a[end] - a[end - 1]) if end > 0 else a[0]
    times = np.append(t[:end], t_peak)
    accelerations = np.append(a[:end], a_peak)
    speeds = np.append(velocity[:end], 0.0)
    deformation = cumulative_trapezoid(speeds, times, initial=0.0)
    return CrashTest(
        deformation=deformation,
        force=-m * accelerations,
        time=times - times[0],
        mass=m,
        speed=v0,
        source=source,
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class LpmComparison:
    """One row of the Table 4 layout: data against the model.

    Attributes
    ----------
    quantity : str
        ``"peak_deformation"``, ``"energy_with_failure_point"``,
        ``"energy_without_failure_point"`` or ``"duration"``.
    data : float
        Value from the data (energies: area under the data) [SI].
    lpm : float
        Value of the model with the fitted parameters [SI].
    discrepancy : float
        ``(data - lpm) / data`` (Eq. 8).
    """

    quantity: str
    data: float
    lpm: float
    discrepancy: float


@dataclass(frozen=True, slots=True, kw_only=True)
class CrashTestFit:
    """Result of :func:`fit_crash_test`.

    Attributes
    ----------
    test : CrashTest
        The data fitted.
    fit : StiffnessFit
        Failure point, stiffness, R squared and area under the data.
    comparison : tuple of LpmComparison
        Table 4 layout; empty without mass and speed.
    """

    test: CrashTest
    fit: StiffnessFit
    comparison: tuple[LpmComparison, ...]

    def crash_model(self) -> CrashModel:
        """The fitted :class:`~escs.parameters.CrashModel`."""
        return self.fit.crash_model()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (SI units; null where not finite)."""
        data: dict[str, Any] = json_ready(
            {
                "source": self.test.source,
                "samples": int(self.test.deformation.size),
                "mass": self.test.mass,
                "speed": self.test.speed,
                "failure_point": self.fit.failure_point,
                "stiffness": self.fit.stiffness,
                "r_squared": self.fit.r_squared,
                "energy": self.fit.energy,
                "peak_deformation": self.test.peak_deformation,
                "comparison": [
                    {
                        "quantity": row.quantity,
                        "data": row.data,
                        "lpm": row.lpm,
                        "discrepancy": row.discrepancy,
                    }
                    for row in self.comparison
                ],
            }
        )
        return data


def fit_crash_test(
    test: CrashTest, *, mass: float | None = None, speed: float | None = None
) -> CrashTestFit:
    """Fit Eq. (6) to a crash test and compare with the data.

    Parameters
    ----------
    test : CrashTest
        Force-deformation data (from a file or a pulse).
    mass, speed : float, optional
        Test mass [kg] and impact speed [m/s]; default to the test's own.
        Without them the Table 4 comparison is empty.

    Returns
    -------
    CrashTestFit
        The fit and the Table 4 layout.

    Raises
    ------
    ValueError
        If the data cannot be fitted, or a mass or speed is out of range.

    Notes
    -----
    Implements Eqs. (6)-(8) of the paper: the model's peak deformation is
    ``v sqrt(m / k)`` with the fitted ``k``, its energies the areas under
    the fitted line, its duration ``(pi / 2) sqrt(m / k)``.
    """
    if not isinstance(test, CrashTest):
        raise InputError(f"Invalid test {shown(test)}: must be a CrashTest instance.")
    if float(np.median(test.force)) <= 0:
        raise InputError(
            f"Invalid force in {test.source}: the barrier force must be positive (compressive); "
            f"its median is {float(np.median(test.force)):.4g} N."
        )
    try:
        fit = fit_stiffness(test.deformation, test.force)
    except ValueError as error:
        raise InputError(f"{error} ({test.source})") from None
    scale = float(np.max(np.abs(test.force))) / max(test.peak_deformation, 1e-300)
    if not fit.stiffness > 1e-6 * scale:
        raise InputError(
            f"Invalid data in {test.source}: the fitted stiffness {fit.stiffness:.4g} N/m is "
            "not positive; the force must rise with deformation for Eq. (6)."
        )
    mass = test.mass if mass is None else mass
    speed = test.speed if speed is None else speed
    rows: list[LpmComparison] = []
    if mass is not None and speed is not None:
        m, v = _check_mass_speed(mass, speed)
        model = fit.crash_model()
        outcome = barrier_crash(v, m, crash=model)
        delta_data = test.peak_deformation
        # As in Table 4, both energies of the model face the one area under the data.
        pairs = [
            ("peak_deformation", delta_data, float(outcome.peak_deformation)),
            ("energy_with_failure_point", fit.energy, float(outcome.energy_with_failure_point)),
            (
                "energy_without_failure_point",
                fit.energy,
                float(outcome.energy_without_failure_point),
            ),
        ]
        if test.duration is not None:
            pairs.append(("duration", test.duration, float(outcome.time_to_peak)))
        rows = [
            LpmComparison(
                quantity=q,
                data=d,
                lpm=p,
                discrepancy=float(discrepancy(d, p)) if d != 0 else math.nan,
            )
            for q, d, p in pairs
        ]
    return CrashTestFit(test=test, fit=fit, comparison=tuple(rows))


_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(inf|infinity|nan)", re.I)

Rows = list[tuple[int, list[str]]]  # (line number in the file, cells)


def _read_rows(path: Path) -> tuple[list[str], Rows]:
    text = read_text(path, "CSV").removeprefix("\ufeff")  # opened once, size checked
    try:
        reader = csv.reader(io.StringIO(text, newline=""))
        lines = [(reader.line_num, row) for row in reader if row and any(c.strip() for c in row)]
    except ValueError:
        raise InputError(f"Invalid file {str(path)!r}: must be UTF-8 text (CSV).") from None
    except csv.Error as error:
        raise InputError(f"Invalid file {str(path)!r}: not readable as CSV ({error}).") from None
    except OSError as error:
        raise InputError(
            f"Invalid file {str(path)!r}: cannot be read ({error.strerror or error})."
        ) from None
    if not lines:
        raise InputError(f"Invalid file {str(path)!r}: is empty; needs a header row.")
    header = [cell.strip().lower() for cell in lines[0][1]]
    for name in ("deformation", "force", "time", "acceleration"):
        if header.count(name) > 1:
            raise InputError(f"Invalid file {path.name!r}: column {name} appears more than once.")
    for line, row in lines[1:]:
        if len(row) != len(header):
            raise InputError(
                f"Invalid file {path.name!r} row {line}: has {len(row)} fields but the "
                f"header "
                f"has {len(header)}; every row must have as many fields as the header."
            )
    return header, lines[1:]


def _column(path: Path, header: list[str], rows: Rows, name: str) -> FloatArray:
    index = header.index(name)  # every row has the header's fields (_read_rows)
    values = []
    for line, row in rows:
        cell = row[index].strip()
        if not _NUMBER.fullmatch(cell):
            raise InputError(
                f"Invalid file {path.name!r} row {line}, column {name}: {shown(cell)} is "
                f"not a number."
            )
        value = float(cell)
        if not math.isfinite(value):
            raise InputError(
                f"Invalid file {path.name!r} row {line}, column {name}: {shown(cell)} must "
                f"be finite."
            )
        values.append(value)
    return np.asarray(values, dtype=np.float64)


def _check_increasing(path: Path, rows: Rows, name: str, values: FloatArray) -> None:
    """Reject the first row whose value is below the previous row's."""
    falls = np.flatnonzero(np.diff(values) < 0)
    if falls.size:
        row = int(falls[0]) + 1
        raise InputError(
            f"Invalid file {path.name!r} row {rows[row][0]}, column {name}: "
            f"{float(values[row])!r} is below the previous row's {float(values[row - 1])!r}; "
            f"rows must be in order of increasing {name}."
        )


def read_crash_csv(
    path: str | Path, *, mass: float | None = None, speed: float | None = None
) -> CrashTest:
    """Read barrier-test data from a CSV file.

    Parameters
    ----------
    path : str or pathlib.Path
        CSV file with a header row and either the columns ``deformation`` [m]
        and ``force`` [N], or ``time`` [s] and ``acceleration`` [m/s^2] (a
        pulse, which then needs ``mass`` and ``speed``).  Other columns are
        ignored.  Every data row has as many fields as the header.  Rows
        come in the order of the test: ``deformation`` non-decreasing (a
        row below the previous row's is rejected, not sorted), ``time``
        strictly increasing.  A pulse's contact is at ``time = 0``: earlier
        samples (a pre-trigger) are left out.
    mass : float, optional
        Test mass [kg]; required for a pulse.
    speed : float, optional
        Impact speed [m/s]; required for a pulse.

    Returns
    -------
    CrashTest
        The force-deformation data (integrated, for a pulse).

    Raises
    ------
    ValueError
        With the file, line and column, if the file is missing or empty,
        lacks the columns (or has both pairs, or a column twice), has fewer
        than 3 data rows, a row with more or fewer fields than the header,
        a non-numeric or non-finite cell, a deformation below the previous
        row's or a non-increasing time; or if a pulse lacks mass or speed.
    """
    file = Path(path)
    header, rows = _read_rows(file)
    pairs = {"deformation", "force"} <= set(header), {"time", "acceleration"} <= set(header)
    if all(pairs):
        raise InputError(
            f"Invalid file {file.name!r}: has both deformation/force and time/acceleration "
            "columns; give one pair."
        )
    if not any(pairs):
        raise InputError(
            f"Invalid file {file.name!r}: needs columns deformation and force, or time and "
            f"acceleration; found {', '.join(header) or 'none'}."
        )
    if len(rows) < 3:
        raise InputError(f"Invalid file {file.name!r}: has {len(rows)} data rows; needs >= 3.")
    if pairs[0]:
        deformation = _column(file, header, rows, "deformation")
        force = _column(file, header, rows, "force")
        _check_increasing(file, rows, "deformation", deformation)
        return CrashTest(
            deformation=deformation, force=force, mass=mass, speed=speed, source=file.name
        )
    if mass is None or speed is None:
        missing = "mass" if mass is None else "speed"
        raise InputError(
            f"Invalid {missing} None: a crash pulse ({file.name!r}) needs the test's mass "
            f"[kg] "
            "and impact speed [m/s]."
        )
    time = _column(file, header, rows, "time")
    steps = np.diff(time)
    if np.any(steps <= 0):
        line = rows[int(np.flatnonzero(steps <= 0)[0]) + 1][0]
        raise InputError(
            f"Invalid file {file.name!r} row {line}, column time: must be strictly increasing."
        )
    acceleration = _column(file, header, rows, "acceleration")
    after_contact = time >= 0.0
    try:
        return crash_test_from_pulse(
            time[after_contact],
            acceleration[after_contact],
            mass=mass,
            speed=speed,
            source=file.name,
        )
    except InputError as error:
        raise InputError(f"Invalid file {file.name!r}: {error.detail}") from None


def synthetic_pulse(
    *,
    mass: float = 1247.0,
    speed: float = 15.6464,
    stiffness: float = 894.3e3,
    failure_point: float = 14.10e3,
    sample_rate: float = 10e3,
    noise: float = 0.0,
    seed: int = 0,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Synthetic crash pulse with known parameters (not data).

    The model ``m x'' = -(f_p + k x)`` from ``x = 0``, ``x' = speed`` is solved
    in closed form and sampled up to a little past peak deformation; this is
    made-up data with known parameters, for tests and examples — not a
    measurement.

    Parameters
    ----------
    mass, speed, stiffness, failure_point : float, optional
        Test mass [kg], impact speed [m/s], stiffness [N/m], failure point [N];
        the paper's Table 2-3 values by default.
    sample_rate : float, optional
        Samples per second [Hz].
    noise : float, optional
        Standard deviation of Gaussian noise added to the acceleration
        [m/s^2].
    seed : int, optional
        Seed of the noise.

    Returns
    -------
    time, acceleration, deformation : numpy.ndarray
        Sample times [s], acceleration (negative while crushing, with the
        noise) [m/s^2] and the exact deformation [m].
    """
    omega = math.sqrt(stiffness / mass)
    offset = failure_point / stiffness
    t_peak = math.atan2(speed / omega, offset) / omega
    time = np.arange(0.0, 1.1 * t_peak, 1.0 / sample_rate)
    deformation = speed / omega * np.sin(omega * time) - offset * (1.0 - np.cos(omega * time))
    acceleration = -(failure_point + stiffness * deformation) / mass
    if noise > 0:
        acceleration = acceleration + np.random.default_rng(seed).normal(0.0, noise, time.size)
    return time, acceleration, deformation
