"""Lumped-parameter model of a full-frontal barrier impact.

Implements §3.2 of [1]_: the undamped mass-spring model of Eq. (5), whose
first quarter cycle is the crash up to peak deformation; the affine
force-deformation law of Eq. (6) and its linear least-squares fit (Eq. 7);
the collision energy as the area under that law; and the discrepancy
measure of Eq. (8).

With initial speed ``v`` and natural frequency ``omega = sqrt(k / m)`` the
free response of Eq. (5) is ``x(t) = (v / omega) sin(omega t)``, so

* peak deformation ``delta = v sqrt(m / k)`` (fact 2),
* time to peak ``(pi / 2) sqrt(m / k)``,
* peak deceleration ``v omega``.

References
----------
.. [1] J. E. Pickering and K. J. Burnham, "Predicting Autonomous Vehicle
   Collision Injury Severity Levels for Ethical Decision Making and Path
   Planning".

Examples
--------
>>> round(float(peak_deformation(15.6464, 1247.0)), 4)
0.5843
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from escs._validation import InputError, check_positive, check_samples, shown
from escs.kernel import formulas
from escs.parameters import PAPER_CRASH, CrashModel

__all__ = [
    "STANDARD_GRAVITY",
    "CrashOutcome",
    "CrashPulse",
    "StiffnessFit",
    "barrier_crash",
    "barrier_crash_unchecked",
    "collision_energy",
    "crash_pulse",
    "discrepancy",
    "fit_stiffness",
    "peak_acceleration",
    "peak_deformation",
    "time_to_peak",
]

FloatArray = npt.NDArray[np.float64]

STANDARD_GRAVITY = formulas.STANDARD_GRAVITY
"""Standard acceleration of gravity, for values in g [m/s^2]."""


def _check_crash(crash: CrashModel) -> CrashModel:
    if not isinstance(crash, CrashModel):
        raise InputError(f"Invalid crash {shown(crash)}: must be a CrashModel instance.")
    return crash


def peak_deformation(
    speed: npt.ArrayLike, mass: npt.ArrayLike, *, crash: CrashModel = PAPER_CRASH
) -> FloatArray:
    """Peak crumple-zone deformation of a barrier impact.

    Parameters
    ----------
    speed : array_like
        Impact speed, >= 0 [m/s].
    mass : array_like
        Laden mass, > 0 [kg].
    crash : CrashModel, optional
        Stiffness of the lumped-parameter model.

    Returns
    -------
    numpy.ndarray
        ``speed * sqrt(mass / stiffness)`` [m].

    Raises
    ------
    ValueError
        If a speed is negative or a mass not positive.

    Notes
    -----
    Peak of the free response of Eq. (5) of [1]_.

    Examples
    --------
    >>> round(float(peak_deformation(17.320508, 1407.0)), 4)
    0.687
    """
    v = check_positive("speed", speed, "m/s", allow_zero=True)
    m = check_positive("mass", mass, "kg")
    return barrier_crash_unchecked(v, m, _check_crash(crash)).peak_deformation


def time_to_peak(mass: npt.ArrayLike, *, crash: CrashModel = PAPER_CRASH) -> FloatArray:
    """Duration from contact to peak deformation, a quarter period.

    Parameters
    ----------
    mass : array_like
        Laden mass, > 0 [kg].
    crash : CrashModel, optional
        Stiffness of the lumped-parameter model.

    Returns
    -------
    numpy.ndarray
        ``(pi / 2) sqrt(mass / stiffness)`` [s].

    Raises
    ------
    ValueError
        If a mass is not positive.

    Examples
    --------
    >>> round(float(time_to_peak(1247.0)), 4)
    0.0587
    """
    m = check_positive("mass", mass, "kg")
    return barrier_crash_unchecked(0.0, m, _check_crash(crash)).time_to_peak


def peak_acceleration(
    speed: npt.ArrayLike, mass: npt.ArrayLike, *, crash: CrashModel = PAPER_CRASH
) -> FloatArray:
    """Magnitude of the peak deceleration of a barrier impact.

    Parameters
    ----------
    speed : array_like
        Impact speed, >= 0 [m/s].
    mass : array_like
        Laden mass, > 0 [kg].
    crash : CrashModel, optional
        Stiffness of the lumped-parameter model.

    Returns
    -------
    numpy.ndarray
        ``speed * sqrt(stiffness / mass)`` [m/s^2]; divide by
        :data:`STANDARD_GRAVITY` for g.

    Raises
    ------
    ValueError
        If a speed is negative or a mass not positive.

    Examples
    --------
    >>> round(float(peak_acceleration(15.6464, 1247.0) / STANDARD_GRAVITY), 1)
    42.7
    """
    v = check_positive("speed", speed, "m/s", allow_zero=True)
    m = check_positive("mass", mass, "kg")
    return barrier_crash_unchecked(v, m, _check_crash(crash)).peak_acceleration


def collision_energy(
    deformation: npt.ArrayLike,
    *,
    crash: CrashModel = PAPER_CRASH,
    with_failure_point: bool = True,
) -> FloatArray:
    """Area under the force-deformation law of Eq. (6).

    Parameters
    ----------
    deformation : array_like
        Deformation to integrate to, >= 0 [m].
    crash : CrashModel, optional
        Stiffness and failure point.
    with_failure_point : bool, optional
        Include the failure point ``f_p`` (Table 4, second row) or not
        (third row).

    Returns
    -------
    numpy.ndarray
        ``f_p delta + k delta**2 / 2`` (or ``k delta**2 / 2``) [J].

    Raises
    ------
    ValueError
        If a deformation is negative.

    Notes
    -----
    Without the failure point this equals the kinetic energy
    ``m v**2 / 2`` at peak deformation.

    Examples
    --------
    >>> delta = peak_deformation(15.6464, 1247.0)
    >>> round(float(collision_energy(delta)) / 1e3, 1)
    160.9
    >>> round(float(collision_energy(delta, with_failure_point=False)) / 1e3, 1)
    152.6
    """
    delta = check_positive("deformation", deformation, "m", allow_zero=True)
    crash = _check_crash(crash)
    from escs.kernel.compiled import elementwise, energy_arrays

    failure_point = crash.failure_point if with_failure_point else 0.0
    return elementwise(energy_arrays, (delta,), (crash.stiffness, failure_point), (np.float64,))[
        0
    ]  # Eq. (6)


@dataclass(frozen=True, slots=True, kw_only=True)
class CrashOutcome:
    """Everything the lumped-parameter model predicts for one impact.

    Attributes hold arrays of the broadcast shape of the inputs.

    Attributes
    ----------
    impact_speed : numpy.ndarray
        Speed at contact [m/s].
    mass : numpy.ndarray
        Laden mass [kg].
    peak_deformation : numpy.ndarray
        Peak crumple-zone deformation [m].
    time_to_peak : numpy.ndarray
        Duration from contact to peak deformation [s].
    peak_acceleration : numpy.ndarray
        Peak deceleration magnitude [m/s^2].
    energy_with_failure_point : numpy.ndarray
        Area under Eq. (6) with ``f_p`` [J].
    energy_without_failure_point : numpy.ndarray
        Area under Eq. (6) without ``f_p``, the kinetic energy [J].
    """

    impact_speed: FloatArray
    mass: FloatArray
    peak_deformation: FloatArray
    time_to_peak: FloatArray
    peak_acceleration: FloatArray
    energy_with_failure_point: FloatArray
    energy_without_failure_point: FloatArray

    @property
    def peak_acceleration_g(self) -> FloatArray:
        """Peak deceleration in units of standard gravity [g]."""
        return self.peak_acceleration / STANDARD_GRAVITY

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (SI units)."""
        fields = {
            "impact_speed": self.impact_speed,
            "mass": self.mass,
            "peak_deformation": self.peak_deformation,
            "time_to_peak": self.time_to_peak,
            "peak_acceleration": self.peak_acceleration,
            "peak_acceleration_g": self.peak_acceleration_g,
            "energy_with_failure_point": self.energy_with_failure_point,
            "energy_without_failure_point": self.energy_without_failure_point,
        }
        return {key: np.asarray(value).tolist() for key, value in fields.items()}


def barrier_crash(
    speed: npt.ArrayLike, mass: npt.ArrayLike, *, crash: CrashModel = PAPER_CRASH
) -> CrashOutcome:
    """Predict a full-frontal barrier impact (Table 4, LPM).

    Parameters
    ----------
    speed : array_like
        Impact speed, >= 0 [m/s].
    mass : array_like
        Laden mass, > 0 [kg].
    crash : CrashModel, optional
        Lumped-parameter model.

    Returns
    -------
    CrashOutcome
        Peak deformation, duration, peak acceleration and energies.

    Raises
    ------
    ValueError
        If a speed is negative or a mass not positive.

    Examples
    --------
    >>> outcome = barrier_crash(15.6464, 1247.0)
    >>> round(float(outcome.peak_deformation), 4), round(float(outcome.time_to_peak), 4)
    (0.5843, 0.0587)
    """
    v = check_positive("speed", speed, "m/s", allow_zero=True)
    m = check_positive("mass", mass, "kg")
    return barrier_crash_unchecked(v, m, _check_crash(crash))


def barrier_crash_unchecked(
    speed: npt.ArrayLike, mass: npt.ArrayLike, crash: CrashModel
) -> CrashOutcome:
    """Inner kernel of :func:`barrier_crash` (inputs trusted)."""
    from escs.kernel.compiled import crash_arrays, elementwise

    inputs = np.asarray(speed, dtype=np.float64), np.asarray(mass, np.float64)
    delta, time, acceleration, energy, energy_without = elementwise(
        crash_arrays, inputs, (crash.stiffness, crash.failure_point), (np.float64,) * 5
    )
    v, m = np.broadcast_arrays(*inputs)
    return CrashOutcome(
        impact_speed=v,
        mass=m,
        peak_deformation=delta,
        time_to_peak=time,
        peak_acceleration=acceleration,
        energy_with_failure_point=energy,
        energy_without_failure_point=energy_without,
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class CrashPulse:
    """Time history of the crash up to peak deformation.

    Attributes
    ----------
    time : numpy.ndarray, shape (n,)
        Time from contact [s].
    deformation : numpy.ndarray, shape (n,)
        Crumple-zone deformation [m].
    velocity : numpy.ndarray, shape (n,)
        Closing speed [m/s].
    acceleration : numpy.ndarray, shape (n,)
        Acceleration, negative while crushing [m/s^2].
    """

    time: FloatArray
    deformation: FloatArray
    velocity: FloatArray
    acceleration: FloatArray


def crash_pulse(
    speed: float, mass: float, *, crash: CrashModel = PAPER_CRASH, samples: int = 201
) -> CrashPulse:
    """Closed-form crash pulse of Eq. (5), first quarter cycle.

    Parameters
    ----------
    speed : float
        Impact speed, >= 0 [m/s].
    mass : float
        Laden mass, > 0 [kg].
    crash : CrashModel, optional
        Lumped-parameter model.
    samples : int, optional
        Number of equally spaced samples, >= 2.

    Returns
    -------
    CrashPulse
        Deformation, velocity and acceleration against time.

    Raises
    ------
    ValueError
        If an input is out of range.

    Examples
    --------
    >>> pulse = crash_pulse(15.6464, 1247.0)
    >>> round(float(pulse.deformation.max()), 4)
    0.5843
    """
    v = float(check_positive("speed", speed, "m/s", allow_zero=True))
    m = float(check_positive("mass", mass, "kg"))
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 2:
        raise InputError(f"Invalid samples {shown(samples)}: must be a whole number >= 2.")
    omega = float(np.sqrt(_check_crash(crash).stiffness / m))
    time = np.linspace(0.0, 0.5 * np.pi / omega, samples)
    return CrashPulse(
        time=time,
        deformation=v / omega * np.sin(omega * time),
        velocity=v * np.cos(omega * time),
        acceleration=-v * omega * np.sin(omega * time),
    )


def discrepancy(reference: npt.ArrayLike, model: npt.ArrayLike) -> FloatArray:
    """Per-unit discrepancy against a reference (Eq. 8).

    Parameters
    ----------
    reference : array_like
        Reference (FE) value, non-zero.
    model : array_like
        Model (LPM) value.

    Returns
    -------
    numpy.ndarray
        ``(reference - model) / reference`` (signed; Table 4 prints its
        magnitude).

    Raises
    ------
    ValueError
        If a reference value is zero or non-finite.

    Examples
    --------
    >>> round(abs(float(discrepancy(0.5625, 0.5842))), 4)
    0.0386
    """
    ref = np.asarray(reference, dtype=np.float64)
    if np.any(~np.isfinite(ref) | (ref == 0)):
        raise InputError(f"Invalid reference {shown(reference)}: must be finite and non-zero.")
    return (ref - np.asarray(model, dtype=np.float64)) / ref  # Eq. (8)


@dataclass(frozen=True, slots=True, kw_only=True)
class StiffnessFit:
    """Least-squares fit of Eq. (6) to force-deformation data.

    Attributes
    ----------
    failure_point : float
        Intercept ``f_p`` [N].
    stiffness : float
        Slope ``k_a`` [N/m].
    r_squared : float
        Coefficient of determination of the fit.
    energy : float
        Trapezoidal area under the data (collision energy) [J].
    """

    failure_point: float
    stiffness: float
    r_squared: float
    energy: float

    def crash_model(self, base: CrashModel = PAPER_CRASH) -> CrashModel:
        """Return ``base`` with the fitted stiffness and failure point.

        Raises
        ------
        ValueError
            If the fitted stiffness is not positive or the failure point is
            negative (the data do not fit the model of Eq. 6).
        """
        return CrashModel(
            stiffness=self.stiffness,
            failure_point=self.failure_point,
            designed_deformation=base.designed_deformation,
        )


def fit_stiffness(deformation: npt.ArrayLike, force: npt.ArrayLike) -> StiffnessFit:
    """Fit Eq. (6) by linear least squares (Eq. 7).

    Parameters
    ----------
    deformation : array_like, shape (n,)
        Deformation samples, n >= 3, not all equal [m].
    force : array_like, shape (n,)
        Barrier force at each sample [N].

    Returns
    -------
    StiffnessFit
        Failure point, stiffness, R squared and area under the data.

    Raises
    ------
    ValueError
        If the arrays differ in length, hold fewer than 3 samples, hold a
        non-finite value, or the deformation does not vary.

    Notes
    -----
    Implements Eq. (7) of [1]_, ``theta = (Phi^T Phi)^-1 Phi^T f`` with
    ``Phi = [1, delta]``, solved with :func:`numpy.linalg.lstsq`.

    Examples
    --------
    >>> delta = [0.0, 0.1, 0.2, 0.3]
    >>> fit = fit_stiffness(delta, [14.1e3 + 894.3e3 * d for d in delta])
    >>> round(fit.stiffness / 1e3, 1), round(fit.failure_point / 1e3, 2)
    (894.3, 14.1)
    """
    delta, f = check_samples("deformation", deformation, "force", force)
    if np.ptp(delta) == 0:
        raise InputError("Invalid deformation: samples must not all be equal [m].")
    if np.ptp(f) == 0:
        raise InputError("Invalid force: samples must not all be equal; Eq. (6) needs a slope.")
    if max(float(np.max(np.abs(delta))), float(np.max(np.abs(f)))) > 1e100:
        raise InputError(
            "Invalid data: magnitudes above 1e100 cannot be fitted in double precision."
        )
    phi = np.column_stack([np.ones_like(delta), delta])  # observation matrix
    theta, *_ = np.linalg.lstsq(phi, f, rcond=None)  # Eq. (7)
    residual = f - phi @ theta
    total = float(np.sum((f - f.mean()) ** 2))
    r_squared = 1.0 - float(np.sum(residual**2)) / total
    order = np.argsort(delta, kind="stable")
    energy = float(np.trapezoid(f[order], delta[order]))
    return StiffnessFit(
        failure_point=float(theta[0]),
        stiffness=float(theta[1]),
        r_squared=r_squared,
        energy=energy,
    )
