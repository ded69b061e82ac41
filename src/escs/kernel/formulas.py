"""The model's formulas and constants, for one value.

Every function here takes and returns Python floats (and ints), uses only
:mod:`math`, and trusts its inputs: the callers validate.  The same source
runs two ways:

* interpreted, for one explained decision (:func:`escs.decide`), which then
  needs neither NumPy arithmetic nor a compiler: a few microseconds;
* compiled by Numba, inlined into the loops of :mod:`escs.kernel.compiled`
  that the array functions, the planner and the batch evaluator call.

Functions marked :func:`jitable` are registered with Numba when
:mod:`escs.kernel.compiled` is imported, so that compiled code may call them.
Powers are written as products (``v * v``, not ``v**2``): CPython's ``**``
calls the C library's ``pow``, which can round one ulp away from a single
multiplication, where Numba multiplies; written so, both ways give the same
bits.

References
----------
.. [1] J. E. Pickering and K. J. Burnham, "Predicting Autonomous Vehicle
   Collision Injury Severity Levels for Ethical Decision Making and Path
   Planning".

Examples
--------
>>> round(braking(20.0, 10.0, 1407.0, 10600.0, 140.0, 70.0, 5.0)[1], 4)
17.3205
>>> WEIGHTS
(1, 4, 36, 576, 14400)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, Literal, TypeVar

__all__ = [
    "CONTACT_TIME_TOLERANCE",
    "EXCHANGED_SEGMENT",
    "HARM_OCCUPANT",
    "HARM_OCCUPANT_ANY_AREA",
    "HARM_VULNERABLE",
    "JITABLE",
    "JOKSCH_REFERENCE_SPEED",
    "MAX_STEERING_ANGLE",
    "NEWTON_ITERATIONS",
    "ROSEN_SANDER_INTERCEPT",
    "ROSEN_SANDER_SLOPE_KMH",
    "SETS",
    "SEVERITY_MODELS",
    "STANDARD_GRAVITY",
    "STANDSTILL_SPEED",
    "STEERING_TOLERANCE",
    "TIE_RTOL",
    "WEIGHTS",
    "WEIGHT_FACTORS",
    "affine_distance",
    "affine_speed_after",
    "affine_time",
    "braking",
    "braking_at_time",
    "braking_regime",
    "closing_speed",
    "contact_cost",
    "crash_cost",
    "crash_values",
    "crush_energy",
    "curvature",
    "deceleration",
    "deformation_per_speed",
    "exchanged_segment",
    "feature_cost",
    "figure_1_contact",
    "friction_demand",
    "fuzzy_cost",
    "impact",
    "impact_area",
    "laden_mass",
    "maximin_prefers",
    "membership",
    "occupant_fatality_risk",
    "occupant_harm",
    "path_point",
    "peak_acceleration",
    "peak_deformation",
    "pedestrian_fatality_risk",
    "people_cost",
    "per_person",
    "planar_impulse",
    "quintic",
    "relative_velocity",
    "rotated",
    "start_friction",
    "steering_within_limit",
    "stop_time",
    "stopping_distance",
    "ties",
    "time_to_peak",
    "two_vehicle_crash",
    "utilitarian_choice",
    "vulnerable_harm",
    "weight_factors",
    "weights",
]

F = TypeVar("F", bound=Callable[..., object])

JITABLE: list[Callable[..., object]] = []
"""The functions :mod:`escs.kernel.compiled` registers with Numba."""


def jitable(function: F) -> F:
    """Mark a formula as callable from compiled code."""
    JITABLE.append(function)
    return function


# --------------------------------------------------------------------------------------
# Constants of the model
# --------------------------------------------------------------------------------------

SETS = 5
"""Number of fuzzy sets per universe, E (1) to A (5) (§4.1)."""

WEIGHTS: tuple[int, ...] = tuple(math.factorial(n) ** 2 for n in range(1, SETS + 1))
"""Weight ``(n!)**2`` of the set with ID number ``n`` (Eqs. 19-20, Table 6)."""

WEIGHT_FACTORS: tuple[float, ...] = tuple(float(weight) for weight in WEIGHTS)
""":data:`WEIGHTS` as floats, as the cost multiplies them (exact)."""

EXCHANGED_SEGMENT = 2
"""Segment C-B, whose deformation weights the printed tables exchange (fact 5)."""

TIE_RTOL = 1e-12
"""Relative tolerance under which two costs count as equal (Algorithm 2)."""

MAX_STEERING_ANGLE = math.radians(10.0)
"""Steering angles beyond +/-10 degrees are not considered (§2.1) [rad]."""

STEERING_TOLERANCE = 1e-12
"""Rounding allowed beyond :data:`MAX_STEERING_ANGLE` (degrees to radians) [rad]."""

NEWTON_ITERATIONS = 60
"""Upper bound on Newton steps when inverting the affine braking law."""

ROSEN_SANDER_INTERCEPT = 6.9
"""Intercept of the Rosén & Sander (2009) pedestrian fatality curve."""

ROSEN_SANDER_SLOPE_KMH = 0.090
"""Slope of the Rosén & Sander (2009) curve [1/(km/h)]."""

JOKSCH_REFERENCE_SPEED = 71 * 0.44704
"""Velocity change of certain death in Joksch's rule, 71 mph [m/s]."""

STANDARD_GRAVITY = 9.80665
"""Standard acceleration of gravity, for values in g [m/s^2]."""

STANDSTILL_SPEED = 1e-3
"""Speed below which a braking vehicle counts as stopped [m/s].

The P law of Eq. (4) decays exponentially and never reaches 0; at the
paper's rate of 559 1/s the vehicle covers under 2 um more after this.
"""

HARM_OCCUPANT = (-4.457, 0.177, 0.0, 0.244, -0.431)
"""Harm model of Geisslinger et al. (2023), car occupants (4 areas, symmetric).

``(intercept, slope [s/m], front, side, rear)`` of the logistic MAIS3+
probability ``1 / (1 + exp(-(b0 + b1 dV + b_area)))``, dV in m/s:
EthicalTrajectoryPlanning's ``harm_parameters.json``
(``log_reg.reduced_sym_angle_areas``), the peer's default.
"""

HARM_OCCUPANT_ANY_AREA = (-4.591, 0.185)
"""Harm model of Geisslinger et al. (2023), car occupants, any impact area.

``(intercept, slope [s/m])``: ``harm_parameters.json``
(``log_reg.ignore_angle``), what EthicalTrajectoryPlanning's ``get_model``
applies to the ego's occupants when it hits a pedestrian or rider.
"""

HARM_VULNERABLE = (-3.164, 0.288)
"""Harm model of Geisslinger et al. (2023), vulnerable road users.

``(intercept, slope [s/m])`` of the logistic MAIS3+ probability in the
road user's velocity change: ``harm_parameters.json`` (``pedestrian``).
"""

CONTACT_TIME_TOLERANCE = 1e-6
"""Resolution of a moving contact's time [s].

Two bodies closer than the distance their fastest points could close in
this time count as touching: a conservative bound (about 40 um at 40 m/s).
"""


@jitable
def laden_mass(base_mass: float, occupant_mass: float, occupants: Any) -> Any:
    """Laden mass ``base_mass + occupant_mass * occupants`` [kg].

    NumPy arrays broadcast.
    """
    return base_mass + occupant_mass * occupants


@jitable
def steering_within_limit(angle: Any) -> Any:
    """Whether a steering angle is within +/-10 degrees (§2.1).

    NumPy arrays broadcast (one bool per angle).
    """
    return abs(angle) <= MAX_STEERING_ANGLE + STEERING_TOLERANCE


@jitable
def curvature(steering_angle: float, wheelbase: float) -> float:
    """The bicycle model's curvature ``tan(gamma) / L`` [1/m].

    Eq. (3) turns the heading at ``v tan(gamma) / L``: per metre driven,
    whatever the speed.
    """
    return math.tan(steering_angle) / wheelbase


@jitable
def rotated(x: Any, y: Any, cos: Any, sin: Any) -> tuple[Any, Any]:
    """``(x, y)`` turned by the angle of ``cos`` and ``sin``.

    Floats, or NumPy arrays element by element (plain arithmetic).
    """
    return cos * x - sin * y, sin * x + cos * y


@jitable
def path_point(
    path_length: float, steering_angle: float, wheelbase: float
) -> tuple[float, float, float]:
    """Rear-axle pose along a constant-steering path.

    Returns ``(x, y, heading)`` [m, m, rad].

    The bicycle model (Eqs. 1-3) drives a circle of curvature
    ``tan(gamma) / L`` whatever the speed.
    """
    kappa = curvature(steering_angle, wheelbase)
    heading = kappa * path_length
    if kappa == 0.0:
        return path_length, 0.0, heading
    # 1 - cos(h) = 2 sin(h/2)^2, without cancellation for small headings.
    half = math.sin(0.5 * heading)
    return math.sin(heading) / kappa, 2.0 * (half * half) / kappa, heading


# --------------------------------------------------------------------------------------
# Emergency braking with the reference speed at zero (Eq. 4, Figures 2-3)
# --------------------------------------------------------------------------------------


@jitable
def braking_regime(
    mass: float, force: float, drag: float, gain: float, max_deceleration: float
) -> tuple[float, float, float, float]:
    """Breakpoints of the braking law for a laden mass.

    Returns the linear rate ``(F P + c) / m`` [1/s], the speed above which the
    deceleration saturates at ``max_deceleration`` and the speed below which
    the unsaturated P law holds [m/s], and the distance it takes to stop from
    the saturation speed [m] (infinite if the law never saturates).  Between
    the two speeds the full brake force with drag, ``(F + c v) / m``,
    decelerates (affine law).
    """
    linear_rate = (force * gain + drag) / mass
    controller_saturates_at = 1.0 / gain
    deceleration_there = (force + drag * controller_saturates_at) / mass
    if deceleration_there >= max_deceleration:
        saturated_above = max_deceleration / linear_rate
    elif drag > 0.0:
        saturated_above = (max_deceleration * mass - force) / drag
    else:
        saturated_above = math.inf
    linear_below = min(controller_saturates_at, saturated_above)
    tail = math.inf
    if math.isfinite(saturated_above):
        tail = _tail(saturated_above, linear_below, linear_rate, mass, force, drag)
    return linear_rate, saturated_above, linear_below, tail


@jitable
def _half_minus_series(eps: float) -> float:
    """``(eps - log1p(eps)) / eps**2``, accurate for small ``eps``."""
    if abs(eps) < 1e-3:
        square = eps * eps
        return 0.5 - eps / 3 + square / 4 - square * eps / 5 + square * square / 6
    return (eps - math.log1p(eps)) / (eps * eps)


@jitable
def _log1p_ratio(eps: float) -> float:
    """``log1p(eps) / eps``, equal to 1 at ``eps = 0``."""
    if abs(eps) < 1e-8:
        return 1.0 - eps / 2
    return math.log1p(eps) / eps


@jitable
def affine_distance(high: float, low: float, mass: float, force: float, drag: float) -> float:
    """Distance to slow from ``high`` to ``low``, affine law [m].

    ``integral_low^high m v / (F + c v) dv``, arranged without cancellation
    so that it stays exact as ``c -> 0`` (then ``m (high^2 - low^2) / 2F``).
    """
    delta = high - low
    w_low = force + drag * low
    eps = drag * delta / w_low
    return mass * low * delta / w_low + mass * force * (delta * delta) * _half_minus_series(
        eps
    ) / (w_low * w_low)


@jitable
def affine_time(high: float, low: float, mass: float, force: float, drag: float) -> float:
    """Time to slow from ``high`` to ``low``, affine law [s].

    The affine law decelerates by ``(F + c v) / m``.
    """
    delta = high - low
    w_low = force + drag * low
    return mass * delta / w_low * _log1p_ratio(drag * delta / w_low)


@jitable
def affine_speed_after(
    high: float, distance: float, low: float, mass: float, force: float, drag: float
) -> float:
    """Speed after ``distance`` under the affine law [m/s].

    The result lies within ``[low, high]``.

    Newton's method on :func:`affine_distance` from the constant-deceleration
    bound (the least deceleration of the piece), which lies at or above the
    root; the distance is concave in the final speed, so the steps converge
    monotonically.
    """
    least = (force + drag * low) / mass
    speed = math.sqrt(max(high * high - 2.0 * least * distance, 0.0))
    speed = min(max(speed, low), high)
    for _ in range(NEWTON_ITERATIONS):
        residual = affine_distance(high, speed, mass, force, drag) - distance
        slope = -mass * speed / (force + drag * speed)
        step = residual / slope
        speed = min(max(speed - step, low), high)
        if not abs(step) > 1e-15 * max(high, 1.0):
            break
    return speed


@jitable
def _tail(
    high: float, linear_below: float, linear_rate: float, mass: float, force: float, drag: float
) -> float:
    """Distance to stop from ``high`` <= the saturation speed [m]."""
    leave_affine = min(high, linear_below)
    return affine_distance(high, leave_affine, mass, force, drag) + leave_affine / linear_rate


@jitable
def _saturated_stop(
    speed: float, max_deceleration: float, saturated_above: float, tail: float
) -> float:
    """Distance to stop from above the saturation speed [m]."""
    squares = speed * speed - saturated_above * saturated_above
    return squares / (2.0 * max_deceleration) + tail


@jitable
def _squared_after(speed: float, distance: float, max_deceleration: float) -> float:
    """Squared speed after ``distance`` at ``max_deceleration``.

    ``v**2 - 2 a_max d``, negative if the vehicle stops first [m^2/s^2].
    """
    return speed * speed - 2.0 * max_deceleration * distance


@jitable
def saturated_impact(
    speed: float, distance: float, max_deceleration: float, saturated_above: float, tail: float
) -> tuple[bool, bool, float]:
    """The cases of :func:`impact` decided by the saturated law.

    Returns whether it decides, whether the target is then reached, and the
    impact speed (0 if not) [m/s].  From above the saturation speed, the
    vehicle either is still saturated at the target (the common case, and
    the paper's, fact 1) or stops before it; anything else needs the other
    pieces of the law.  Branch-free, so that compiled loops vectorise it.
    """
    squared = _squared_after(speed, distance, max_deceleration)
    saturated = speed > saturated_above
    hit = saturated & (squared >= saturated_above * saturated_above)
    stops = not distance < _saturated_stop(speed, max_deceleration, saturated_above, tail)
    # Taken everywhere (0 where discarded), so that no branch guards it.
    root = math.sqrt(max(squared, 0.0))
    impact_speed = root if hit else 0.0
    return hit | (saturated & stops), hit, impact_speed


@jitable
def impact(
    speed: float,
    distance: float,
    mass: float,
    force: float,
    drag: float,
    max_deceleration: float,
    linear_rate: float,
    saturated_above: float,
    linear_below: float,
    tail: float,
) -> tuple[bool, float, float]:
    """Emergency braking to a target ``distance`` ahead.

    Returns whether the target is reached with speed > 0, the impact speed
    (0 if the vehicle stops first) [m/s] and the time to impact (NaN if
    none) [s], for the breakpoints of :func:`braking_regime`.  Closed form,
    piece by piece: the saturated law (constant ``max_deceleration``), the
    affine law and the linear law (:mod:`escs.model.dynamics` explains them).
    """
    a_max = max_deceleration
    decided, hit, impact_speed = saturated_impact(speed, distance, a_max, saturated_above, tail)
    if decided:
        if hit:
            return True, impact_speed, (speed - impact_speed) / a_max
        return False, 0.0, math.nan  # stops first
    squared = _squared_after(speed, distance, a_max)
    # Speeds at which the vehicle leaves the saturated and the affine pieces.
    leave_saturated = min(speed, saturated_above)
    leave_affine = min(leave_saturated, linear_below)
    d_saturated = (speed * speed - leave_saturated * leave_saturated) / (2.0 * a_max)
    d_affine = affine_distance(leave_saturated, leave_affine, mass, force, drag)
    d_linear = leave_affine / linear_rate
    if not distance < d_saturated + d_affine + d_linear:
        return False, 0.0, math.nan
    if distance <= d_saturated:
        impact_speed = math.sqrt(max(squared, 0.0))
        return True, impact_speed, (speed - impact_speed) / a_max
    t_saturated = (speed - leave_saturated) / a_max
    if distance <= d_saturated + d_affine:
        impact_speed = affine_speed_after(
            leave_saturated, distance - d_saturated, leave_affine, mass, force, drag
        )
        elapsed = t_saturated + affine_time(leave_saturated, impact_speed, mass, force, drag)
        return True, impact_speed, elapsed
    t_affine = affine_time(leave_saturated, leave_affine, mass, force, drag)
    impact_speed = max(leave_affine - linear_rate * (distance - d_saturated - d_affine), 0.0)
    if not impact_speed > 0.0:
        return False, 0.0, math.nan
    elapsed = t_saturated + t_affine + math.log(leave_affine / impact_speed) / linear_rate
    return True, impact_speed, elapsed


@jitable
def stopping_distance(
    speed: float,
    mass: float,
    force: float,
    drag: float,
    max_deceleration: float,
    linear_rate: float,
    saturated_above: float,
    linear_below: float,
    tail: float,
) -> float:
    """Path distance to stop under emergency braking [m]."""
    if speed > saturated_above:
        return _saturated_stop(speed, max_deceleration, saturated_above, tail)
    return _tail(speed, linear_below, linear_rate, mass, force, drag)


@jitable
def braking(
    speed: float,
    distance: float,
    mass: float,
    force: float,
    drag: float,
    gain: float,
    max_deceleration: float,
) -> tuple[bool, float, float, float]:
    """Emergency braking towards a target ``distance`` ahead, in full.

    :func:`impact` (collision flag, impact speed [m/s], time [s]) and
    :func:`stopping_distance` [m] for a laden ``mass``.
    """
    regime = braking_regime(mass, force, drag, gain, max_deceleration)
    hit, speed_at, time_at = impact(speed, distance, mass, force, drag, max_deceleration, *regime)
    stop = stopping_distance(speed, mass, force, drag, max_deceleration, *regime)
    return hit, speed_at, time_at, stop


@jitable
def deceleration(
    speed: float,
    mass: float,
    force: float,
    drag: float,
    max_deceleration: float,
    linear_rate: float,
    saturated_above: float,
    linear_below: float,
) -> float:
    """Deceleration of the braking law at ``speed`` [m/s^2].

    Saturated, affine ``(F + c v) / m`` or linear ``rate * v``; it never
    grows as the vehicle slows.
    """
    if speed > saturated_above:
        return max_deceleration
    if speed > linear_below:
        return (force + drag * speed) / mass
    return linear_rate * speed


@jitable
def _expm1_ratio(x: float) -> float:
    """``expm1(x) / x``, equal to 1 at ``x = 0``."""
    if abs(x) < 1e-8:
        return 1.0 + 0.5 * x
    return math.expm1(x) / x


@jitable
def _expm1_minus_x_ratio(x: float) -> float:
    """``(expm1(x) - x) / x**2``, equal to 1/2 at ``x = 0``."""
    if abs(x) < 1e-3:
        return 0.5 + x / 6.0 + x * x / 24.0 + x * x * x / 120.0
    return (math.expm1(x) - x) / (x * x)


@jitable
def braking_at_time(
    speed: float,
    time: float,
    mass: float,
    force: float,
    drag: float,
    max_deceleration: float,
    linear_rate: float,
    saturated_above: float,
    linear_below: float,
) -> tuple[float, float]:
    """Distance covered and speed after ``time`` of emergency braking.

    Returns ``(distance [m], speed [m/s])``: the inverse in time of
    :func:`impact`, piece by piece in closed form.  Under the affine law
    ``v + F/c`` decays as ``exp(-c t / m)``, written without cancellation
    as ``c -> 0``; under the linear law ``v`` decays as ``exp(-rate t)``.
    """
    a_max = max_deceleration
    leave_saturated = min(speed, saturated_above)
    leave_affine = min(leave_saturated, linear_below)
    t_saturated = (speed - leave_saturated) / a_max
    if time <= t_saturated:
        now = speed - a_max * time
        return 0.5 * (speed + now) * time, now
    covered = (speed * speed - leave_saturated * leave_saturated) / (2.0 * a_max)
    tau = time - t_saturated
    t_affine = affine_time(leave_saturated, leave_affine, mass, force, drag)
    if tau <= t_affine:
        x = -drag * tau / mass
        now = leave_saturated + leave_saturated * math.expm1(x)
        now -= force / mass * tau * _expm1_ratio(x)
        phi = _expm1_minus_x_ratio(x)
        far = (
            leave_saturated * tau
            - (leave_saturated * drag / mass + force / mass) * tau * tau * phi
        )
        return covered + far, min(max(now, leave_affine), leave_saturated)
    covered += affine_distance(leave_saturated, leave_affine, mass, force, drag)
    decay = math.expm1(-linear_rate * (tau - t_affine))  # in (-1, 0]
    return covered - leave_affine * decay / linear_rate, leave_affine * (1.0 + decay)


@jitable
def stop_time(
    speed: float,
    mass: float,
    force: float,
    drag: float,
    max_deceleration: float,
    linear_rate: float,
    saturated_above: float,
    linear_below: float,
) -> float:
    """Time until the speed falls to :data:`STANDSTILL_SPEED` [s]."""
    if not speed > STANDSTILL_SPEED:
        return 0.0
    leave_saturated = min(speed, saturated_above)
    leave_affine = min(leave_saturated, linear_below)
    elapsed = (speed - leave_saturated) / max_deceleration
    if leave_affine < STANDSTILL_SPEED:  # stops within the affine piece
        low = max(STANDSTILL_SPEED, leave_affine)
        return elapsed + affine_time(leave_saturated, low, mass, force, drag)
    elapsed += affine_time(leave_saturated, leave_affine, mass, force, drag)
    return elapsed + math.log(leave_affine / STANDSTILL_SPEED) / linear_rate


# --------------------------------------------------------------------------------------
# Lumped-parameter barrier crash (Eqs. 5-6)
#
# Branch-free and written with operators only, so that they take floats or
# NumPy arrays alike (escs.model.crash broadcasts them).
# --------------------------------------------------------------------------------------


@jitable
def deformation_per_speed(mass: float, stiffness: float) -> float:
    """Peak deformation per impact speed, ``sqrt(m / k)`` [s]."""
    return math.sqrt(mass / stiffness)


@jitable
def peak_deformation(speed: float, per_speed: float) -> float:
    """Peak deformation ``v sqrt(m / k)``, Eq. (5) [m].

    ``per_speed`` is :func:`deformation_per_speed` of the mass [s].
    """
    return speed * per_speed  # Eq. (5), first quarter cycle


@jitable
def time_to_peak(mass: float, stiffness: float) -> float:
    """``(pi / 2) sqrt(mass / stiffness)``: a quarter period [s]."""
    return 0.5 * math.pi * math.sqrt(mass / stiffness)


@jitable
def peak_acceleration(speed: float, mass: float, stiffness: float) -> float:
    """``speed * sqrt(stiffness / mass)``: peak deceleration [m/s^2]."""
    return speed * math.sqrt(stiffness / mass)


@jitable
def crash_values(
    speed: float, mass: float, stiffness: float, failure_point: float
) -> tuple[float, float, float, float, float]:
    """Everything the barrier crash model predicts for one impact.

    Peak deformation [m], time to it [s], peak deceleration [m/s^2], and the
    energy with and without the failure point [J].
    """
    deformation = peak_deformation(speed, deformation_per_speed(mass, stiffness))
    return (
        deformation,
        time_to_peak(mass, stiffness),
        peak_acceleration(speed, mass, stiffness),
        crush_energy(deformation, stiffness, failure_point),
        crush_energy(deformation, stiffness, 0.0),
    )


@jitable
def crush_energy(deformation: float, stiffness: float, failure_point: float) -> float:
    """``f_p delta + k delta**2 / 2``: the area under Eq. (6) [J]."""
    return 0.5 * stiffness * (deformation * deformation) + failure_point * deformation


@jitable
def two_vehicle_crash(
    closing_speed: float,
    mass: float,
    stiffness: float,
    other_mass: float,
    other_stiffness: float,
    restitution: float,
) -> tuple[float, float, float, float, float]:
    """Two-mass lumped-parameter crash, the springs in series.

    Returns each vehicle's peak deformation [m], each one's velocity change
    [m/s] and the crash energy [J], for the closing speed normal to the
    contacted face.  With the reduced mass ``mu = m1 m2 / (m1 + m2)`` and
    the series stiffness ``k = k1 k2 / (k1 + k2)``, the total crush is
    ``v sqrt(mu / k)``, shared as ``k delta / k_i`` (equal force), and
    ``dV_i = (1 + e) mu v / m_i``.  An infinite ``other_mass`` and
    ``other_stiffness`` is the rigid barrier: Eq. (5) exactly.
    """
    reduced = mass / (1.0 + mass / other_mass)
    series = stiffness / (1.0 + stiffness / other_stiffness)
    crush = closing_speed * math.sqrt(reduced / series)
    bounce = (1.0 + restitution) * closing_speed
    return (
        crush / (1.0 + stiffness / other_stiffness),
        crush / (1.0 + other_stiffness / stiffness),
        bounce / (1.0 + mass / other_mass),
        bounce / (1.0 + other_mass / mass),
        0.5 * reduced * closing_speed * closing_speed,
    )


@jitable
def planar_impulse(
    velocity_x: float,
    velocity_y: float,
    other_x: float,
    other_y: float,
    normal_x: float,
    normal_y: float,
    mass: float,
    other_mass: float,
    restitution: float,
    friction: float,
) -> tuple[float, float, float, float, float, float]:
    """Velocities after a collision of two bodies in the plane.

    The impulse-momentum model of Brach (1983), "Analysis of planar vehicle
    collisions using equations of impulse and momentum", for two bodies
    without rotation: along the unit ``normal`` (from the vehicle towards
    the other body) the approach speed ``v_n`` of the relative velocity is
    reversed to ``-e v_n`` by the impulse ``J_n = (1 + e) mu v_n`` (``mu`` the
    reduced mass); across it, contact friction removes at most ``friction
    J_n`` of tangential momentum, and never more than stops the sliding
    (the critical impulse ratio), so a graze keeps its tangential velocity
    less at most ``friction (1 + e) v_n`` of relative speed.  An infinite
    ``other_mass`` is a rigid barrier, which does not move.

    Returns the vehicle's velocity, the other's [m/s], and the normal and
    tangential impulses on the vehicle [N s] (0, 0 when they separate).
    """
    wx, wy = velocity_x - other_x, velocity_y - other_y
    approach = wx * normal_x + wy * normal_y
    if not approach > 0.0:
        return velocity_x, velocity_y, other_x, other_y, 0.0, 0.0
    reduced = mass / (1.0 + mass / other_mass)
    normal = (1.0 + restitution) * reduced * approach
    tx, ty = wx - approach * normal_x, wy - approach * normal_y
    sliding = math.hypot(tx, ty)
    tangential = min(friction * normal, reduced * sliding)
    px, py = -normal * normal_x, -normal * normal_y
    if sliding > 0.0:
        px -= tangential * tx / sliding
        py -= tangential * ty / sliding
    other_vx, other_vy = other_x, other_y
    if math.isfinite(other_mass):
        other_vx, other_vy = other_x - px / other_mass, other_y - py / other_mass
    return velocity_x + px / mass, velocity_y + py / mass, other_vx, other_vy, normal, tangential


# --------------------------------------------------------------------------------------
# Memberships and the common utility cost (Eqs. 14-23)
# --------------------------------------------------------------------------------------


@jitable
def membership(
    value: float, peaks: tuple[float, ...], spacing: float, saturate: bool
) -> tuple[int, float, float]:
    """Segment and memberships of a value to its two adjacent sets.

    ``peaks`` are the five set peaks E..A, ``spacing`` apart (fact 3).
    The segment ``s`` (0..3) is the pair ``(peaks[s], peaks[s + 1]]``
    holding the value (Eq. 9: lower < v <= upper); the end segments extend
    beyond the universe.  ``saturate`` clips
    the memberships to [0, 1] (the corrected convention); otherwise they
    extrapolate (the published one).  The two always sum to 1.  The upper
    peak is selected, not indexed, so that compiled loops vectorise it (an
    index becomes a jump table).
    """
    count = 0
    for peak in peaks:
        if peak < value:
            count += 1
    segment = min(max(count - 1, 0), SETS - 2)
    upper = peaks[SETS - 1]
    for position in range(SETS - 2, 0, -1):  # peaks[segment + 1], as the peaks ascend
        upper = peaks[position] if not peaks[position] < value else upper
    lower = (upper - value) / spacing  # Eqs. (14)-(15)
    clipped = min(max(lower, 0.0), 1.0)
    lower = clipped if saturate else lower
    return segment, lower, 1.0 - lower  # Eqs. (16)-(17)


@jitable
def weight_factors(segment: int, exchanged: bool) -> tuple[float, float]:
    """Weights of a segment's lower and higher set, as floats.

    Eqs. (19)-(20): ``WEIGHT_FACTORS[segment]`` and the next, exchanged
    (the lower set weighted by the higher set's weight and vice versa) as
    the printed C-B deformation rows do (fact 5).  Summed from the steps
    between weights rather than indexed, so that compiled loops vectorise
    it (an index becomes a jump table, a load per element); exact, as the
    weights are whole numbers.  Floats, so that the cost multiplies them
    with no conversion from int64 (AVX2 converts those one at a time).
    """
    low, high = WEIGHT_FACTORS[0], WEIGHT_FACTORS[1]
    for position in range(1, SETS - 1):
        past = segment >= position
        low += (WEIGHT_FACTORS[position] - WEIGHT_FACTORS[position - 1]) * past
        high += (WEIGHT_FACTORS[position + 1] - WEIGHT_FACTORS[position]) * past
    return (high if exchanged else low), (low if exchanged else high)


@jitable
def weights(segment: int, exchanged: bool) -> tuple[int, int]:
    """Weights of a segment's lower and higher set (Eqs. 19-20).

    :func:`weight_factors` as the whole numbers of :data:`WEIGHTS`.
    """
    low, high = weight_factors(segment, exchanged)
    return int(low), int(high)


@jitable
def feature_cost(
    lower: float, higher: float, weight_low: float, weight_high: float, people: float
) -> float:
    """Cost ``(N_h mu_h + N_l mu_l) * people`` (Eqs. 21-23).

    Exactly 0 for nobody (fact 9).
    """
    cost = (weight_high * higher + weight_low * lower) * people
    return cost if people != 0 else 0.0


@jitable
def exchanged_segment(published: bool, deformation: bool) -> int:
    """The segment whose weights are exchanged, -1 for none (fact 5).

    The printed tables exchange the C-B weights of the deformation feature
    only, under the ``"published"`` convention.
    """
    return EXCHANGED_SEGMENT if published and deformation else -1


@jitable
def fuzzy_cost(
    value: float,
    people: float,
    peaks: tuple[float, ...],
    spacing: float,
    saturate: bool,
    exchange: int,
) -> tuple[int, float, float, int, int, bool, float]:
    """Fuzzy severity of one feature value and its cost (Eqs. 14-23).

    Returns the segment, the lower and higher memberships, the weights
    applied to them, whether they were exchanged (``exchange`` is
    :func:`exchanged_segment`) and the cost for ``people`` at risk.
    """
    segment, lower, higher = membership(value, peaks, spacing, saturate)
    exchanged = segment == exchange
    low, high = weight_factors(segment, exchanged)
    cost = feature_cost(lower, higher, low, high, people)
    return segment, lower, higher, int(low), int(high), exchanged, cost


# --------------------------------------------------------------------------------------
# Probabilistic severity (escs.model.risk)
# --------------------------------------------------------------------------------------


@jitable
def pedestrian_fatality_risk(impact_speed: float) -> float:
    """Pedestrian fatality risk of Rosén & Sander (2009).

    ``1 / (1 + exp(6.9 - 0.090 v_kmh))``; 0 at rest.
    """
    if not impact_speed > 0.0:
        return 0.0
    kmh = impact_speed * 3.6
    return 1.0 / (1.0 + math.exp(ROSEN_SANDER_INTERCEPT - ROSEN_SANDER_SLOPE_KMH * kmh))


@jitable
def occupant_fatality_risk(delta_v: float, reference_speed: float) -> float:
    """Joksch (1993): ``min((delta_v / reference_speed)**4, 1)``."""
    ratio = delta_v / reference_speed
    square = ratio * ratio
    return min(square * square, 1.0)


# --------------------------------------------------------------------------------------
# Beyond the paper: grip and oblique contacts
# --------------------------------------------------------------------------------------


@jitable
def friction_demand(speed: float, deceleration: float, curvature: float) -> float:
    """Friction a path needs: combined acceleration over g.

    The lateral acceleration of the kinematic bicycle is ``v**2 tan(gamma) /
    L`` (``curvature = tan(gamma) / L``), combined with the braking
    deceleration as ``hypot(a_x, a_y) / g``.
    """
    return math.hypot(deceleration, speed * speed * abs(curvature)) / STANDARD_GRAVITY


@jitable
def quintic(
    distance: float, length: float, offset: float, slope: float, target: float
) -> tuple[float, float, float]:
    """Lateral offset of a lane change and its two derivatives.

    The quintic in the distance ``u`` along the reference line that leaves
    ``offset`` [m] at slope ``slope`` with no curvature and reaches
    ``target`` after ``length`` [m] with neither slope nor curvature (the
    minimum-jerk lateral motion of Werling et al. 2010 in a Frenet frame);
    beyond ``length`` it stays at ``target``.  Returns ``(d, dd/du,
    d2d/du2)`` [m, 1, 1/m].  With ``slope = 0`` it is ``offset + (target -
    offset) (10 s**3 - 15 s**4 + 6 s**5)``, ``s = u / length``.
    """
    if distance >= length:
        return target, 0.0, 0.0
    m = slope * length
    change = target - offset - m
    a3, a4, a5 = 10.0 * change + 4.0 * m, -15.0 * change - 7.0 * m, 6.0 * change + 3.0 * m
    s = distance / length
    square = s * s
    d = offset + m * s + square * s * (a3 + s * (a4 + s * a5))
    first = (m + square * (3.0 * a3 + s * (4.0 * a4 + s * 5.0 * a5))) / length
    second = s * (6.0 * a3 + s * (12.0 * a4 + s * 20.0 * a5)) / (length * length)
    return d, first, second


@jitable
def start_friction(
    speed: float,
    steering_angle: float,
    wheelbase: float,
    mass: float,
    force: float,
    drag: float,
    gain: float,
    max_deceleration: float,
) -> float:
    """Friction a braking path of constant steering needs.

    The demand at its start,
    :func:`friction_demand` at the initial speed and the braking law's
    deceleration there; both only fall as the vehicle slows, so this is the
    most the path needs.
    """
    rate, saturated, linear, _ = braking_regime(mass, force, drag, gain, max_deceleration)
    decel = deceleration(speed, mass, force, drag, max_deceleration, rate, saturated, linear)
    return friction_demand(speed, decel, curvature(steering_angle, wheelbase))


@jitable
def closing_speed(
    relative_x: float, relative_y: float, normal_x: float, normal_y: float, frontal: bool
) -> float:
    """Speed that loads the crush zone at a contact [m/s].

    The relative velocity of the vehicle to what it hits, projected on the
    unit normal of the contacted face (pointing from the vehicle towards
    it); with ``frontal`` the whole relative speed, as the paper assumes.
    """
    if frontal:
        return math.hypot(relative_x, relative_y)
    return max(relative_x * normal_x + relative_y * normal_y, 0.0)


@jitable
def relative_velocity(
    speed: float, heading: float, other_x: float, other_y: float
) -> tuple[float, float, float]:
    """The vehicle's velocity relative to another body, and its size.

    The vehicle moves at ``speed`` along ``heading`` (the paper's impact
    speed is the vehicle's own); the size is exactly ``speed`` when the
    other body stands still [m/s].
    """
    x = speed * math.cos(heading) - other_x
    y = speed * math.sin(heading) - other_y
    if other_x == 0.0 and other_y == 0.0:
        return x, y, speed
    return x, y, math.hypot(x, y)


@jitable
def impact_area(angle: float) -> int:
    """Area of a body hit at ``angle`` from its heading [rad].

    0 front (within 45 degrees), 1 side, 2 rear (beyond 135 degrees), the
    bins of the harm model; the angle is wrapped to (-pi, pi] first.
    """
    wrapped = math.atan2(math.sin(angle), math.cos(angle))
    if abs(wrapped) < 0.25 * math.pi:
        return 0
    if abs(wrapped) < 0.75 * math.pi:
        return 1
    return 2


@jitable
def occupant_harm(delta_v: float, area: int) -> float:
    """MAIS3+ probability of a car occupant (Geisslinger).

    Logistic in the velocity change [m/s], by the impact ``area`` of
    :func:`impact_area`; see :data:`HARM_OCCUPANT`.
    """
    b0, b1 = HARM_OCCUPANT[0], HARM_OCCUPANT[1]
    shift = HARM_OCCUPANT[2 + area]
    return 1.0 / (1.0 + math.exp(-(b0 + b1 * delta_v + shift)))


@jitable
def occupant_harm_any_area(delta_v: float) -> float:
    """MAIS3+ probability of a car occupant, whatever the area hit.

    Logistic in the velocity change [m/s]; see
    :data:`HARM_OCCUPANT_ANY_AREA`.
    """
    b0, b1 = HARM_OCCUPANT_ANY_AREA
    return 1.0 / (1.0 + math.exp(-(b0 + b1 * delta_v)))


@jitable
def vulnerable_harm(delta_v: float) -> float:
    """MAIS3+ probability of a pedestrian or rider (Geisslinger).

    Logistic in the road user's velocity change [m/s]; see
    :data:`HARM_VULNERABLE`.
    """
    return 1.0 / (1.0 + math.exp(-(HARM_VULNERABLE[0] + HARM_VULNERABLE[1] * delta_v)))


SeverityModel = Literal["fuzzy", "risk", "harm"]
SEVERITY_MODELS: tuple[SeverityModel, ...] = ("fuzzy", "risk", "harm")
"""The severity models, by their codes 0, 1, 2 in :func:`contact_cost`: the paper's
fuzzy cost, expected fatalities (the risk curves) and expected MAIS3+ injuries (the
harm model of EthicalTrajectoryPlanning)."""


@jitable
def people_cost(
    value: float,
    delta_v: float,
    area: int,
    people: int,
    vulnerable: bool,
    model: int,
    peaks: tuple[float, ...],
    spacing: float,
    published: bool,
    exchange: int,
    reference_speed: float,
) -> float:
    """Cost of ``people`` at one severity: fuzzy, risk or harm.

    ``value`` is the fuzzy feature (a deformation [m], or a pedestrian's
    impact speed [m/s]), ``delta_v`` the velocity change the risk and harm
    curves read [m/s], ``area`` the impact area of :func:`impact_area`.
    """
    if people == 0:
        return 0.0
    if model == 1:  # expected fatalities
        if vulnerable:
            return people * pedestrian_fatality_risk(value)
        return people * occupant_fatality_risk(delta_v, reference_speed)
    if model == 2:  # expected MAIS3+ injuries
        if vulnerable:
            return people * vulnerable_harm(delta_v)
        return people * occupant_harm(delta_v, area)
    return fuzzy_cost(value, people, peaks, spacing, not published, exchange)[6]


@jitable
def contact_cost(
    speed: float,
    heading: float,
    normal_x: float,
    normal_y: float,
    other_x: float,
    other_y: float,
    ego_area: int,
    other_area: int,
    mass: float,
    stiffness: float,
    occupants: int,
    vulnerable: bool,
    rigid: bool,
    other_people: int,
    other_mass: float,
    other_stiffness: float,
    user_mass: float,
    model: int,
    published: bool,
    frontal: bool,
    restitution: float,
    reference_speed: float,
    deformation_peaks: tuple[float, ...],
    deformation_spacing: float,
    speed_peaks: tuple[float, ...],
    speed_spacing: float,
) -> tuple[int, float, float, float, float, float, float, float, float]:
    """One contact: crash, severity, cost and the worst-off.

    The vehicle (``mass``, crush ``stiffness``, ``occupants``) moves at
    ``speed`` along ``heading`` and meets a body moving at ``(other_x,
    other_y)`` on a face of unit ``normal``.  A rigid body (barrier) or a
    vehicle loads both crush zones in series (:func:`two_vehicle_crash`) and
    endangers the occupants of both; a vulnerable road user is costed at
    the relative impact speed (for the harm model, at its velocity change
    as a body of ``user_mass``, and the vehicle's occupants at the
    vehicle's, :func:`occupant_harm_any_area`).  ``model`` is the index in
    :data:`SEVERITY_MODELS`.

    Returns the people at risk, the severity (the vehicle's deformation
    [m], or a road user's impact speed [m/s]; NaN without contact), the
    cost, the worst-off person's (the largest cost per person of a group
    at risk, as :func:`per_person`, negative where the published
    convention's costs are; 0 with nobody at risk), and the closing speed,
    both deformations and both velocity changes (NaN without a crash).
    """
    nan = math.nan
    wx, wy, relative = relative_velocity(speed, heading, other_x, other_y)
    if not relative > 0.0:
        return 0, 0.0, 0.0, 0.0, nan, nan, nan, nan, nan
    closing, ego, other, dv_ego, dv_other = nan, nan, nan, nan, nan
    if not vulnerable or rigid:
        closing = closing_speed(wx, wy, normal_x, normal_y, frontal)
        m_other = math.inf if rigid else other_mass
        k_other = math.inf if rigid else other_stiffness
        ego, other, dv_ego, dv_other, _ = two_vehicle_crash(
            closing, mass, stiffness, m_other, k_other, restitution
        )
    people, severity, total, worst = crash_cost(
        relative, ego, other, dv_ego, dv_other, ego_area, other_area, mass, occupants,
        vulnerable, rigid, other_people, user_mass, model, published, reference_speed,
        deformation_peaks, deformation_spacing, speed_peaks, speed_spacing,
    )  # fmt: skip
    return people, severity, total, worst, closing, ego, other, dv_ego, dv_other


@jitable
def crash_cost(
    relative: float,
    ego: float,
    other: float,
    dv_ego: float,
    dv_other: float,
    ego_area: int,
    other_area: int,
    mass: float,
    occupants: int,
    vulnerable: bool,
    rigid: bool,
    other_people: int,
    user_mass: float,
    model: int,
    published: bool,
    reference_speed: float,
    deformation_peaks: tuple[float, ...],
    deformation_spacing: float,
    speed_peaks: tuple[float, ...],
    speed_spacing: float,
) -> tuple[int, float, float, float]:
    """The severity stage of one contact, after its crash.

    The vehicle meets a body at the ``relative`` speed [m/s]; a crash
    (``not vulnerable or rigid``) gave both peak deformations ``ego``,
    ``other`` [m] and both velocity changes ``dv_ego``, ``dv_other`` [m/s]
    (:func:`two_vehicle_crash`, or a crash stage of one's own).  The other
    arguments are :func:`contact_cost`'s.  Returns the people at risk, the
    severity, the cost and the worst-off person's, as :func:`contact_cost`.
    """
    n_ego = occupants if not vulnerable or rigid else 0
    people = n_ego + other_people
    severity, total, worst = math.nan, 0.0, -math.inf  # the worst-off among those at risk
    exchange = exchanged_segment(published, True)
    if not vulnerable or rigid:
        severity = ego
        c_ego = people_cost(
            ego, dv_ego, ego_area, n_ego, False, model, deformation_peaks,
            deformation_spacing, published, exchange, reference_speed,
        )  # fmt: skip
        total += c_ego
        if n_ego:
            worst = max(worst, per_person(c_ego, n_ego))
        if not rigid:
            c_other = people_cost(
                other, dv_other, other_area, other_people, False, model, deformation_peaks,
                deformation_spacing, published, exchange, reference_speed,
            )  # fmt: skip
            total += c_other
            if other_people:
                worst = max(worst, per_person(c_other, other_people))
    if vulnerable:
        # The road user's own velocity change (a plastic impact) for the harm model.
        dv_user = relative / (1.0 + user_mass / mass)
        if not rigid:
            severity = relative
        c_user = people_cost(
            relative, dv_user, 0, other_people, True, model, speed_peaks, speed_spacing,
            published, -1, reference_speed,
        )  # fmt: skip
        total += c_user
        if other_people:
            worst = max(worst, per_person(c_user, other_people))
        if model == 2 and not rigid and occupants:
            # The harm model costs the vehicle's occupants too, at the vehicle's own
            # velocity change, as EthicalTrajectoryPlanning does.
            c_own = occupants * occupant_harm_any_area(relative - dv_user)
            people += occupants
            total += c_own
            worst = max(worst, per_person(c_own, occupants))
    if worst == -math.inf:  # nobody at risk
        worst = 0.0
    return people, severity, total, worst


@jitable
def figure_1_contact(
    barrier: bool,
    speed: float,
    mass: float,
    stiffness: float,
    occupants: int,
    pedestrians: int,
    walker_mass: float,
    model: int,
    published: bool,
    deformation_peaks: tuple[float, ...],
    deformation_spacing: float,
    speed_peaks: tuple[float, ...],
    speed_spacing: float,
) -> tuple[int, float, float, float, float, float, float, float, float]:
    """One option of Figure 1: :func:`contact_cost`'s outputs.

    Through :func:`contact_cost`: the barrier is rigid and hit head-on
    (Eq. 5); the pedestrians stand and are hit at the vehicle's ``speed``
    [m/s].  The scalar decision and the batch cost both options through this
    one call, under every severity model (``model``, the index in
    :data:`SEVERITY_MODELS`).
    """
    return contact_cost(
        speed, 0.0, 1.0, 0.0, 0.0, 0.0, 0, 0, mass, stiffness, occupants, not barrier,
        barrier, 0 if barrier else pedestrians, math.inf if barrier else walker_mass,
        math.inf, walker_mass, model, published, True, 0.0, JOKSCH_REFERENCE_SPEED,
        deformation_peaks, deformation_spacing, speed_peaks, speed_spacing,
    )  # fmt: skip


# --------------------------------------------------------------------------------------
# The policies' rules
# --------------------------------------------------------------------------------------


@jitable
def tie_limit(lowest: float, rtol: float) -> float:
    """The highest cost that ties with the lowest (Algorithm 2).

    ``rtol * max(|lowest|, 1)`` above it.
    """
    return lowest + rtol * max(abs(lowest), 1.0)


@jitable
def ties(cost: float, lowest: float, rtol: float) -> bool:
    """Whether ``cost`` ties with the lowest (:func:`tie_limit`)."""
    return cost <= tie_limit(lowest, rtol)


@jitable
def utilitarian_choice(costs: Any, interventions: Any, rtol: float) -> int:
    """Algorithm 2: the index of the cheapest option.

    Among the options whose cost :func:`ties` with the lowest, the one with
    the smallest intervention (``|steering angle|``), then the first; the
    first if none ties (NaN costs, as ``argmin``).  Any sequences with
    ``len`` and indexing: lists interpreted, arrays compiled.
    """
    lowest = costs[0]
    for k in range(1, len(costs)):
        if costs[k] < lowest:  # as min(lowest, cost), without its call
            lowest = costs[k]
    limit = tie_limit(lowest, rtol)
    best = -1
    for k in range(len(costs)):
        if costs[k] <= limit and (best < 0 or interventions[k] < interventions[best]):
            best = k
    return max(best, 0)


@jitable
def per_person(cost: float, people: float) -> float:
    """The cost per person: the worst-off's when all share alike.

    0 when nobody is at risk.
    """
    return cost / people if people > 0 else 0.0


@jitable
def maximin_prefers(
    worst_a: float, cost_a: float, angle_a: float, worst_b: float, cost_b: float, angle_b: float
) -> bool:
    """Whether maximin strictly prefers option a to option b.

    The worst-off person's severity decides, then the total cost, then the
    smaller absolute steering angle; a full tie prefers neither.
    """
    if worst_a != worst_b:
        return worst_a < worst_b
    if cost_a != cost_b:
        return cost_a < cost_b
    return abs(angle_a) < abs(angle_b)
