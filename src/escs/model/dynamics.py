"""Vehicle motion: bicycle model, braking and speed control.

Implements §2.2-2.4 of [1]_: the kinematic bicycle model (Eqs. 1-3) coupled
with the longitudinal plant of Eq. (4), its acceleration and speed
saturations, and the proportional speed controller whose reference drops to
zero when the collision is detected (Figures 2-3).

Two ways to the impact speed are offered and tested against each other:

* :func:`braking_outcome` / :func:`impact_speed` — closed form.  With the
  reference at zero the deceleration depends on the speed only, and it is
  piecewise one of three laws: the saturation ``a_max`` (constant), the full
  brake force with drag ``(F + c v) / m`` (affine) and the unsaturated P
  controller ``(F P + c) v / m`` (linear).  Distance and time across each
  piece are closed-form; the affine piece is inverted for the speed by
  Newton's method to machine precision.  The law is written once, in
  :func:`escs.kernel.formulas.braking`.
* :func:`simulate` — a time-domain integration with :func:`scipy.integrate.solve_ivp`
  that stops at the collision event and returns the trajectory.

Along a path of constant steering angle the bicycle model drives a circle
of radius ``L / tan(gamma)`` whatever the speed, so positions along the path
are closed-form too (:func:`path_position`).

References
----------
.. [1] J. E. Pickering and K. J. Burnham, "Predicting Autonomous Vehicle
   Collision Injury Severity Levels for Ethical Decision Making and Path
   Planning".

Examples
--------
>>> round(float(impact_speed(20.0, 10.0)), 4)
17.3205
>>> bool(braking_outcome(10.0, 20.0).collided)
False
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numpy as np
import numpy.typing as npt

from escs._rules import Instance, Real, Rules, Satisfies, check_fields
from escs._validation import (
    InputError,
    check_choice,
    check_positive,
    check_rule,
    check_scalar,
    shown,
)
from escs.kernel.formulas import (
    MAX_STEERING_ANGLE,
    braking_regime,
    curvature,
    steering_within_limit,
)
from escs.parameters import PAPER_LONGITUDINAL, PAPER_VEHICLE, LongitudinalControl

__all__ = [
    "EXAMPLE_MASS",
    "BrakingOutcome",
    "MotionParameters",
    "PathPoint",
    "SimulationResult",
    "braking_outcome",
    "braking_unchecked",
    "check_steering_angle",
    "controlled_acceleration",
    "impact_speed",
    "path_length_to_x",
    "path_position",
    "path_position_unchecked",
    "simulate",
    "stopping_distance",
    "vehicle_rhs",
]

FloatArray = npt.NDArray[np.float64]

EXAMPLE_MASS = float(PAPER_VEHICLE.laden_mass(2))
"""Laden mass of the §2.5 example, 1247 kg + 2 x 80 kg [kg]."""


# --------------------------------------------------------------------------------------
# Longitudinal model and speed control (Eq. 4, Figures 2-3)
# --------------------------------------------------------------------------------------


def controlled_acceleration(
    speed: npt.ArrayLike,
    reference_speed: npt.ArrayLike,
    *,
    mass: npt.ArrayLike = EXAMPLE_MASS,
    longitudinal: LongitudinalControl = PAPER_LONGITUDINAL,
) -> FloatArray:
    """Acceleration of the P-controlled longitudinal plant.

    The controller output ``P (v_ref - v)`` is saturated to [-1, 1] and
    multiplies the force ``F``; the plant of Eq. (4) gives
    ``m dv/dt = F u - c v``, and the result is saturated to
    ``[-max_deceleration, max_acceleration]``.

    Parameters
    ----------
    speed : array_like
        Vehicle speed [m/s].
    reference_speed : array_like
        Speed the controller aims for; 0 once a collision is detected [m/s].
    mass : array_like, optional
        Laden mass [kg].
    longitudinal : LongitudinalControl, optional
        Plant and controller parameters.

    Returns
    -------
    numpy.ndarray
        Longitudinal acceleration, negative when braking [m/s^2].

    Notes
    -----
    Implements Eq. (4) of [1]_ with the saturations of Figures 2 and 3.
    Inner kernel: inputs are not validated.

    Examples
    --------
    >>> float(controlled_acceleration(20.0, 0.0))
    -5.0
    """
    p = longitudinal
    v = np.asarray(speed, dtype=np.float64)
    u = np.clip(p.gain * (np.asarray(reference_speed, dtype=np.float64) - v), -1.0, 1.0)
    acceleration = (p.force * u - p.drag_coefficient * v) / np.asarray(mass)  # Eq. (4)
    return np.asarray(
        np.clip(acceleration, -p.max_deceleration, p.max_acceleration), dtype=np.float64
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class MotionParameters:
    """Parameters of the coupled bicycle and longitudinal model.

    Parameters
    ----------
    wheelbase : float
        Axle distance ``L`` [m].
    mass : float
        Laden mass [kg].
    longitudinal : LongitudinalControl
        Plant and controller parameters.
    """

    wheelbase: float = PAPER_VEHICLE.wheelbase
    mass: float = EXAMPLE_MASS
    longitudinal: LongitudinalControl = PAPER_LONGITUDINAL

    RULES: ClassVar[Rules] = {
        "wheelbase": Real(0, unit="m"),
        "mass": Real(0, unit="kg"),
        "longitudinal": Instance(LongitudinalControl, "LongitudinalControl"),
    }

    def __post_init__(self) -> None:
        check_fields(self)


def vehicle_rhs(
    t: float,
    state: FloatArray,
    control: tuple[float, float],
    params: MotionParameters,
) -> FloatArray:
    """Right-hand side of the coupled model, in python-control order.

    Parameters
    ----------
    t : float
        Time; the model is autonomous [s].
    state : numpy.ndarray, shape (5,)
        ``x`` [m], ``y`` [m], heading ``theta`` [rad], speed ``v`` [m/s] and
        distance travelled along the path ``s`` [m].
    control : tuple of float
        Steering angle ``gamma`` [rad] and reference speed [m/s].
    params : MotionParameters
        Model parameters.

    Returns
    -------
    numpy.ndarray, shape (5,)
        Time derivative of ``state``.

    Notes
    -----
    Implements Eqs. (1)-(3) of [1]_ with the speed from the saturated
    longitudinal model; the speed integrator is limited to
    ``[0, max_speed]`` (Figure 2, left saturation).
    """
    _, _, heading, speed, _ = state
    steering_angle, reference_speed = control
    acceleration = float(
        controlled_acceleration(
            speed, reference_speed, mass=params.mass, longitudinal=params.longitudinal
        )
    )
    if (speed >= params.longitudinal.max_speed and acceleration > 0) or (
        speed <= 0 and acceleration < 0
    ):
        acceleration = 0.0  # saturated integrator
    return np.array(
        [
            speed * np.cos(heading),  # Eq. (1)
            speed * np.sin(heading),  # Eq. (2)
            speed * curvature(steering_angle, params.wheelbase),  # Eq. (3)
            acceleration,
            speed,
        ]
    )


# --------------------------------------------------------------------------------------
# Closed form of emergency braking (reference speed 0)
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class BrakingOutcome:
    """Result of emergency braking towards a target.

    All fields are arrays of the broadcast shape of the inputs.

    Attributes
    ----------
    collided : numpy.ndarray of bool
        Whether the vehicle reaches the target with speed > 0.
    impact_speed : numpy.ndarray
        Speed at the target; 0 where the vehicle stops before it [m/s].
    impact_time : numpy.ndarray
        Time from detection to impact; NaN where there is no collision [s].
    stopping_distance : numpy.ndarray
        Path distance the vehicle needs to stop [m].
    """

    collided: npt.NDArray[np.bool_]
    impact_speed: FloatArray
    impact_time: FloatArray
    stopping_distance: FloatArray


def braking_unchecked(
    speed: npt.ArrayLike,
    distance: npt.ArrayLike,
    mass: npt.ArrayLike,
    longitudinal: LongitudinalControl,
) -> BrakingOutcome:
    """Inner kernel of :func:`braking_outcome` (inputs trusted).

    Runs :func:`escs.kernel.formulas.braking` compiled, element by element.
    """
    from escs.kernel.compiled import braking_arrays, elementwise

    p = longitudinal
    collided, speed_at, time_at, stopping = elementwise(
        braking_arrays,
        (
            np.asarray(speed, dtype=np.float64),
            np.asarray(distance, dtype=np.float64),
            np.asarray(mass, dtype=np.float64),
        ),
        (p.force, p.drag_coefficient, p.gain, p.max_deceleration),
        (np.bool_, np.float64, np.float64, np.float64),
    )
    return BrakingOutcome(
        collided=collided, impact_speed=speed_at, impact_time=time_at, stopping_distance=stopping
    )


def _check_braking_inputs(
    speed: Any, distance: Any, mass: Any, longitudinal: LongitudinalControl
) -> tuple[FloatArray, FloatArray, FloatArray]:
    if not isinstance(longitudinal, LongitudinalControl):
        raise InputError(
            f"Invalid longitudinal {shown(longitudinal)}: must be a LongitudinalControl instance."
        )
    return (
        check_positive("speed", speed, "m/s", maximum=longitudinal.max_speed),
        check_positive("distance", distance, "m"),
        check_positive("mass", mass, "kg"),
    )


def braking_outcome(
    speed: npt.ArrayLike,
    distance: npt.ArrayLike,
    *,
    mass: npt.ArrayLike = EXAMPLE_MASS,
    longitudinal: LongitudinalControl = PAPER_LONGITUDINAL,
) -> BrakingOutcome:
    """Closed-form outcome of emergency braking over a path distance.

    Parameters
    ----------
    speed : array_like
        Initial speed when the collision is detected, ``0 < v0 <= max_speed``
        [m/s].
    distance : array_like
        Distance along the path to the target, > 0 [m].
    mass : array_like, optional
        Laden mass; irrelevant while the deceleration limit holds [kg].
    longitudinal : LongitudinalControl, optional
        Plant and controller parameters.

    Returns
    -------
    BrakingOutcome
        Collision flag, impact speed and time, stopping distance.

    Raises
    ------
    ValueError
        If a speed, distance or mass is not finite and positive, or a speed
        exceeds ``max_speed``.

    Notes
    -----
    With the reference speed at zero the deceleration is
    ``min(a_max, (F min(P v, 1) + c v) / m)``, a function of the speed
    alone (Eq. (4) with the saturations of Figures 2-3 of [1]_).  It is
    integrated piecewise in closed form.  With the paper's parameters the
    limit holds down to 0.0095 m/s, so ``v = sqrt(v0**2 - 2 a_max d)``
    (docs/errata.md, fact 1).

    Examples
    --------
    >>> outcome = braking_outcome([12.0, 16.0, 20.0], 10.0)
    >>> outcome.impact_speed.round(4).tolist()
    [6.6332, 12.49, 17.3205]
    """
    v0, d, m = _check_braking_inputs(speed, distance, mass, longitudinal)
    return braking_unchecked(v0, d, m, longitudinal)


def impact_speed(
    speed: npt.ArrayLike,
    distance: npt.ArrayLike,
    *,
    mass: npt.ArrayLike = EXAMPLE_MASS,
    longitudinal: LongitudinalControl = PAPER_LONGITUDINAL,
) -> FloatArray:
    """Closed-form impact speed after emergency braking.

    Parameters
    ----------
    speed : array_like
        Initial speed, ``0 < v0 <= max_speed`` [m/s].
    distance : array_like
        Distance along the path to the target, > 0 [m].
    mass : array_like, optional
        Laden mass [kg].
    longitudinal : LongitudinalControl, optional
        Plant and controller parameters.

    Returns
    -------
    numpy.ndarray
        Impact speed; 0 where the vehicle stops before the target [m/s].

    Raises
    ------
    ValueError
        As :func:`braking_outcome`.

    See Also
    --------
    braking_outcome : the same, with collision flag, time and stopping distance.

    Examples
    --------
    >>> float(impact_speed(20.0, 10.0)) ** 2
    300.00000000000006
    """
    return braking_outcome(speed, distance, mass=mass, longitudinal=longitudinal).impact_speed


def stopping_distance(
    speed: npt.ArrayLike,
    *,
    mass: npt.ArrayLike = EXAMPLE_MASS,
    longitudinal: LongitudinalControl = PAPER_LONGITUDINAL,
) -> FloatArray:
    """Path distance needed to stop under emergency braking.

    Parameters
    ----------
    speed : array_like
        Initial speed, ``0 < v0 <= max_speed`` [m/s].
    mass : array_like, optional
        Laden mass [kg].
    longitudinal : LongitudinalControl, optional
        Plant and controller parameters.

    Returns
    -------
    numpy.ndarray
        Stopping distance [m].

    Raises
    ------
    ValueError
        If a speed or mass is out of range.

    Examples
    --------
    >>> round(float(stopping_distance(20.0)), 3)  # 400 / (2 * 5), plus 9 micrometres
    40.0
    """
    v0, _, m = _check_braking_inputs(speed, 1.0, mass, longitudinal)
    return braking_unchecked(v0, 1.0, m, longitudinal).stopping_distance


# --------------------------------------------------------------------------------------
# Geometry of a constant-steering path
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class PathPoint:
    """Position on a constant-steering path.

    Attributes
    ----------
    x : numpy.ndarray
        Longitudinal position from the start [m].
    y : numpy.ndarray
        Lateral position, positive to the left [m].
    heading : numpy.ndarray
        Heading angle ``theta`` [rad].
    """

    x: FloatArray
    y: FloatArray
    heading: FloatArray


def check_steering_angle(name: str, value: Any, unit: str = "rad") -> FloatArray:
    """Check steering angles against the +/-10 degree limit of §2.1.

    Parameters
    ----------
    name : str
        Field name used in the message.
    value : array_like
        Steering angles, in ``unit``.
    unit : {"rad", "deg"}, optional
        Unit of ``value``.

    Returns
    -------
    numpy.ndarray
        ``value`` as a float array, in ``unit``.

    Raises
    ------
    ValueError
        If an angle is not finite or lies beyond the limit.
    """
    if unit == "deg":
        rule = "must be within [-10, 10] (the paper's limit) [deg]"
        return check_rule(name, value, unit, lambda a: steering_within_limit(np.deg2rad(a)), rule)
    rule = f"must be finite and within [{-MAX_STEERING_ANGLE:g}, {MAX_STEERING_ANGLE:g}] [rad]"
    return check_rule(name, value, unit, steering_within_limit, rule)


def _steering_scalar(name: str, value: Any) -> None:
    angle = check_scalar(name, value, "rad")
    if not steering_within_limit(angle):
        check_steering_angle(name, angle)


STEERING_ANGLE_RULE = Satisfies(
    _steering_scalar,
    f"[{-MAX_STEERING_ANGLE:g}, {MAX_STEERING_ANGLE:g}] (+-10 degrees, §2.1)",
    bad=(0.2, -0.2, math.nan, "0.1"),
    unit="rad",
)
"""The rule of one held steering angle, in radians."""


def path_position(
    path_length: npt.ArrayLike,
    steering_angle: npt.ArrayLike,
    *,
    wheelbase: float = PAPER_VEHICLE.wheelbase,
) -> PathPoint:
    """Closed-form position along a constant-steering path.

    Parameters
    ----------
    path_length : array_like
        Distance travelled along the path, >= 0 [m].
    steering_angle : array_like
        Constant steering angle, within +/-10 degrees; positive turns left
        [rad].
    wheelbase : float, optional
        Axle distance ``L`` [m].

    Returns
    -------
    PathPoint
        Position and heading.

    Raises
    ------
    ValueError
        If an input is out of range.

    Notes
    -----
    Eq. (3) of [1]_ gives ``d theta / d s = tan(gamma) / L``: the path is a
    circle of radius ``L / tan(gamma)`` whatever the speed profile.

    Examples
    --------
    >>> point = path_position(10.0, 0.0)
    >>> float(point.x), float(point.y)
    (10.0, 0.0)
    """
    s = check_positive("path_length", path_length, "m", allow_zero=True)
    gamma = check_steering_angle("steering_angle", steering_angle)
    check_positive("wheelbase", wheelbase, "m")
    return path_position_unchecked(s, gamma, float(wheelbase))


def path_position_unchecked(
    path_length: npt.ArrayLike, steering_angle: npt.ArrayLike, wheelbase: float
) -> PathPoint:
    """Inner kernel of :func:`path_position` (inputs trusted)."""
    from escs.kernel.compiled import elementwise, path_point_arrays

    x, y, heading = elementwise(
        path_point_arrays,
        (np.asarray(path_length, dtype=np.float64), np.asarray(steering_angle, dtype=np.float64)),
        (wheelbase,),
        (np.float64, np.float64, np.float64),
    )
    return PathPoint(x=x, y=y, heading=heading)


def path_length_to_x(
    x: npt.ArrayLike,
    steering_angle: npt.ArrayLike,
    *,
    wheelbase: float = PAPER_VEHICLE.wheelbase,
) -> FloatArray:
    """Distance along a constant-steering path until it reaches ``x``.

    Parameters
    ----------
    x : array_like
        Longitudinal position to reach, > 0 [m].
    steering_angle : array_like
        Constant steering angle [rad].
    wheelbase : float, optional
        Axle distance ``L`` [m].

    Returns
    -------
    numpy.ndarray
        Path length; ``inf`` where the circle never reaches ``x`` [m].

    Raises
    ------
    ValueError
        If an input is out of range.

    Examples
    --------
    >>> round(float(path_length_to_x(10.0, 0.15)), 3)
    10.704
    """
    target = check_positive("x", x, "m")
    gamma = check_steering_angle("steering_angle", steering_angle)
    check_positive("wheelbase", wheelbase, "m")
    from escs.kernel.compiled import curvature_arrays, elementwise

    (kappa,) = elementwise(curvature_arrays, (gamma,), (float(wheelbase),), (np.float64,))
    kappa = np.abs(kappa)
    reach = kappa * target
    safe_curvature = np.where(kappa > 0, kappa, 1.0)
    arc = np.arcsin(np.minimum(reach, 1.0)) / safe_curvature
    return np.where(kappa > 0, np.where(reach <= 1.0, arc, np.inf), target)


# --------------------------------------------------------------------------------------
# Time-domain simulation
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class SimulationResult:
    """Trajectory of one manoeuvre, up to impact or standstill.

    Attributes
    ----------
    time : numpy.ndarray, shape (n,)
        Sample times from detection [s].
    x, y : numpy.ndarray, shape (n,)
        Position [m].
    heading : numpy.ndarray, shape (n,)
        Heading angle [rad].
    speed : numpy.ndarray, shape (n,)
        Speed [m/s].
    path_length : numpy.ndarray, shape (n,)
        Distance travelled along the path [m].
    collided : bool
        Whether the target was reached with speed > 0.
    impact_time : float
        Time of the collision event; NaN if none [s].
    impact_speed : float
        Speed at the collision event; 0 if the vehicle stopped [m/s].
    steering_angle : float
        Constant steering angle of the manoeuvre [rad].
    event : str
        ``"collision"`` or ``"stopped"``.
    """

    time: FloatArray
    x: FloatArray
    y: FloatArray
    heading: FloatArray
    speed: FloatArray
    path_length: FloatArray
    collided: bool
    impact_time: float
    impact_speed: float
    steering_angle: float
    event: Literal["collision", "stopped"]


def simulate(
    speed: float,
    *,
    distance: float,
    steering_angle: float = 0.0,
    mass: float = EXAMPLE_MASS,
    wheelbase: float = PAPER_VEHICLE.wheelbase,
    longitudinal: LongitudinalControl = PAPER_LONGITUDINAL,
    target: Literal["path", "x"] = "path",
    stop_speed: float = 1e-9,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_step: float = np.inf,
) -> SimulationResult:
    """Integrate the coupled model up to collision or standstill.

    Parameters
    ----------
    speed : float
        Initial speed, ``0 < v0 <= max_speed`` [m/s].
    distance : float
        Distance to the target, > 0: along the path (``target="path"``, as
        in the paper) or in ``x`` (``target="x"``) [m].
    steering_angle : float, optional
        Constant steering angle within +/-10 degrees [rad].
    mass : float, optional
        Laden mass [kg].
    wheelbase : float, optional
        Axle distance ``L`` [m].
    longitudinal : LongitudinalControl, optional
        Plant and controller parameters.
    target : {"path", "x"}, optional
        How ``distance`` is measured.
    stop_speed : float, optional
        Speed below which the vehicle counts as stopped [m/s].
    rtol, atol : float, optional
        Tolerances passed to :func:`scipy.integrate.solve_ivp`.
    max_step : float, optional
        Largest integrator step, e.g. to get a dense trajectory [s].

    Returns
    -------
    SimulationResult
        Trajectory and collision event.

    Raises
    ------
    ValueError
        If an input is out of range or ``target`` is unknown.

    Notes
    -----
    The reference speed is 0 from the start: detection and braking
    coincide, as in §2.5 of [1]_.

    Examples
    --------
    >>> result = simulate(20.0, distance=10.0)
    >>> result.event, round(result.impact_speed, 4)
    ('collision', 17.3205)
    """
    from scipy.integrate import solve_ivp  # loaded when first needed

    if not isinstance(longitudinal, LongitudinalControl):
        raise InputError(
            f"Invalid longitudinal {shown(longitudinal)}: must be a LongitudinalControl instance."
        )
    v0 = float(
        check_positive(
            "speed", check_scalar("speed", speed, "m/s"), "m/s", maximum=longitudinal.max_speed
        )
    )
    d = float(check_positive("distance", check_scalar("distance", distance, "m"), "m"))
    gamma = float(
        check_steering_angle(
            "steering_angle", check_scalar("steering_angle", steering_angle, "rad")
        )
    )
    check_choice("target", target, ("path", "x"))
    for name, value in (("stop_speed", stop_speed), ("rtol", rtol), ("atol", atol)):
        check_positive(name, check_scalar(name, value))
    if not (isinstance(max_step, int | float) and max_step > 0):
        raise InputError(f"Invalid max_step {shown(max_step)}: must be > 0 (inf allowed) [s].")
    params = MotionParameters(
        wheelbase=float(check_scalar("wheelbase", wheelbase, "m")),
        mass=float(check_scalar("mass", mass, "kg")),
        longitudinal=longitudinal,
    )
    coordinate = 4 if target == "path" else 0

    def reach(t: float, state: FloatArray, *_: object) -> float:
        return float(state[coordinate] - d)

    def stop(t: float, state: FloatArray, *_: object) -> float:
        return float(state[3] - stop_speed)

    reach.terminal = True  # type: ignore[attr-defined]
    reach.direction = 1.0  # type: ignore[attr-defined]
    stop.terminal = True  # type: ignore[attr-defined]
    stop.direction = -1.0  # type: ignore[attr-defined]

    # Generous horizon: time at the least deceleration the model can produce
    # above stop_speed, plus the exponential tail of the linear law.
    p = longitudinal
    linear_rate = braking_regime(
        params.mass, p.force, p.drag_coefficient, p.gain, p.max_deceleration
    )[0]
    horizon = v0 / min(longitudinal.max_deceleration, longitudinal.force / params.mass)
    horizon += 2.0 * math.log(max(v0, 1.0) / stop_speed) / linear_rate + 1.0

    # The braking law has kinks where it changes piece (the saturation and the
    # controller's limit); an integrator stepping over one loses its order there,
    # so each piece is integrated on its own, restarted at the kink.
    kinks = sorted(
        {
            k
            for k in braking_regime(
                params.mass, p.force, p.drag_coefficient, p.gain, p.max_deceleration
            )[1:3]
            if stop_speed < k < v0
        },
        reverse=True,
    )
    start, state = 0.0, np.array([0.0, 0.0, 0.0, v0, 0.0])
    times: list[FloatArray] = []
    pieces: list[FloatArray] = []
    collided, impact_time, impact = False, float("nan"), 0.0
    for k in range(len(kinks) + 1):
        events: list[Any] = [reach, stop]
        if k < len(kinks):

            def kink(t: float, state: FloatArray, *_: object, at: float = kinks[k]) -> float:
                return float(state[3] - at)

            kink.terminal = True  # type: ignore[attr-defined]
            kink.direction = -1.0  # type: ignore[attr-defined]
            events.append(kink)
        solution = solve_ivp(
            vehicle_rhs,
            (start, horizon),
            state,
            method="DOP853",
            args=((gamma, 0.0), params),
            events=events,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
        )
        if solution.status < 0:  # pragma: no cover - integrator failure
            raise RuntimeError(f"Integration failed: {solution.message}")
        times.append(np.asarray(solution.t, dtype=np.float64))
        pieces.append(np.asarray(solution.y, dtype=np.float64))
        if len(solution.t_events[0]) > 0:
            collided = True
            impact_time = float(solution.t_events[0][0])
            impact = float(solution.y_events[0][0][3])
            break
        if len(solution.t_events[1]) > 0 or k == len(kinks) or not len(solution.t_events[2]):
            break
        start, state = float(solution.t_events[2][0]), solution.y_events[2][0]
    time = np.concatenate(times)
    states = np.concatenate(pieces, axis=1)
    return SimulationResult(
        time=time,
        x=states[0],
        y=states[1],
        heading=states[2],
        speed=states[3],
        path_length=states[4],
        collided=collided,
        impact_time=impact_time,
        impact_speed=impact,
        steering_angle=gamma,
        event="collision" if collided else "stopped",
    )
