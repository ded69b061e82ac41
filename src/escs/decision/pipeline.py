"""Scenario to decision: the ESCS pipeline, explained.

The only module that knows every stage.  For the two options of Figure 1
of [1]_ — stay on course into the rigid barrier, or steer into the
pedestrians — it predicts the impact speed (:mod:`escs.model.dynamics`), the
barrier crash (:mod:`escs.model.crash`), the memberships (:mod:`escs.model.severity`)
and the common utility cost (:mod:`escs.model.cost`), then lets a policy
(:mod:`escs.decision.policies`) choose.

:func:`evaluate_options` does the numerical work for arrays of scenarios
(it broadcasts); :func:`decide` wraps one scenario and returns a
:class:`Decision` that carries every intermediate value.

References
----------
.. [1] J. E. Pickering and K. J. Burnham, "Predicting Autonomous Vehicle
   Collision Injury Severity Levels for Ethical Decision Making and Path
   Planning".

Examples
--------
>>> decision = decide(Scenario(speed=20.0, occupants=2, pedestrians=2, convention="published"))
>>> decision.chosen_name, round(decision.option("barrier").cost, 1)
('barrier', 389.8)
>>> decide(Scenario(speed=20.0, occupants=2, pedestrians=2)).chosen_name
'pedestrians'
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar, Literal

import numpy as np
import numpy.typing as npt

from escs._rules import Instance, Options, Real, Rules, Whole, check_fields
from escs._validation import (
    InputError,
    check_choice,
    check_count,
    check_positive,
    shown,
)
from escs.decision.policies import POLICY_RULE, PolicyLike, choose, policy_name
from escs.decision.stages import (
    CRASH_RULE,
    SEVERITY_RULE,
    ContactFacts,
    CrashLike,
    SeverityLike,
    own_cost,
    own_crash,
    stage_name,
)
from escs.kernel import formulas
from escs.kernel.formulas import SEVERITY_MODELS
from escs.model.cost import FeatureCost, feature_cost_unchecked
from escs.model.crash import CrashOutcome, barrier_crash_unchecked
from escs.model.dynamics import (
    STEERING_ANGLE_RULE,
    BrakingOutcome,
    braking_unchecked,
    simulate,
)
from escs.parameters import (
    CONVENTIONS,
    PAPER,
    PAPER_DISTANCE,
    PAPER_STEERING_ANGLE,
    PARAMETERS_MAX_SPEED,
    PARAMETERS_SEATS,
    ROAD_USERS,
    SEVERITY_LABELS,
    Convention,
    ModelParameters,
    check_convention,
)

__all__ = [
    "METHODS",
    "OPTION_NAMES",
    "Decision",
    "ImpactStage",
    "OptionArrays",
    "OptionOutcome",
    "Scenario",
    "decide",
    "evaluate_options",
    "grip_note",
]

FloatArray = npt.NDArray[np.float64]
Method = Literal["closed_form", "simulation"]
METHODS: tuple[Method, ...] = ("closed_form", "simulation")
OptionName = Literal["barrier", "pedestrians"]
OPTION_NAMES: tuple[OptionName, ...] = ("barrier", "pedestrians")
"""The two options of §2.5, and the batch's decision codes: 0 stays on course into
the barrier, 1 steers into the pedestrians."""


# --------------------------------------------------------------------------------------
# Array evaluation
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class OptionArrays:
    """Both options evaluated for arrays of scenarios.

    Attributes
    ----------
    barrier_braking, pedestrian_braking : BrakingOutcome
        Emergency braking towards each target.
    barrier_crash : CrashOutcome
        Lumped-parameter crash at the barrier impact speed.
    barrier_feature, pedestrian_feature : FeatureCost
        Memberships, weights and costs of each option's severity feature.
    convention : str
        The convention used.
    """

    barrier_braking: BrakingOutcome
    pedestrian_braking: BrakingOutcome
    barrier_crash: CrashOutcome
    barrier_feature: FeatureCost
    pedestrian_feature: FeatureCost
    convention: Convention

    @property
    def cost_barrier(self) -> FloatArray:
        """Cost of staying on course into the barrier (occupants at risk)."""
        return self.barrier_feature.cost

    @property
    def cost_pedestrians(self) -> FloatArray:
        """Cost of steering into the pedestrians."""
        return self.pedestrian_feature.cost


def _evaluate(
    speed: FloatArray,
    occupants: npt.NDArray[np.int64],
    pedestrians: npt.NDArray[np.int64],
    barrier_distance: FloatArray,
    pedestrian_distance: FloatArray,
    parameters: ModelParameters,
    convention: Convention,
    barrier_speed: FloatArray | None = None,
    pedestrian_speed: FloatArray | None = None,
) -> OptionArrays:
    """Inner kernel of :func:`evaluate_options` (inputs trusted).

    ``barrier_speed`` / ``pedestrian_speed`` override the closed-form impact
    speeds (the simulation method).
    """
    vehicle = parameters.vehicle
    mass = np.asarray(
        formulas.laden_mass(vehicle.base_mass, vehicle.occupant_mass, occupants), dtype=np.float64
    )
    barrier = braking_unchecked(speed, barrier_distance, mass, parameters.longitudinal)
    pedestrian = braking_unchecked(speed, pedestrian_distance, mass, parameters.longitudinal)
    if barrier_speed is not None:
        barrier = _override(barrier, barrier_speed)
    if pedestrian_speed is not None:
        pedestrian = _override(pedestrian, pedestrian_speed)
    crash = barrier_crash_unchecked(barrier.impact_speed, mass, parameters.crash)
    return OptionArrays(
        barrier_braking=barrier,
        pedestrian_braking=pedestrian,
        barrier_crash=crash,
        barrier_feature=feature_cost_unchecked(
            "deformation",
            crash.peak_deformation,
            occupants,
            barrier.collided,
            parameters.deformation_universe,
            convention,
        ),
        pedestrian_feature=feature_cost_unchecked(
            "pedestrian_speed",
            pedestrian.impact_speed,
            pedestrians,
            pedestrian.collided,
            parameters.pedestrian_universe,
            convention,
        ),
        convention=convention,
    )


def _override(braking: BrakingOutcome, speed: FloatArray) -> BrakingOutcome:
    collided = speed > 0
    return BrakingOutcome(
        collided=collided,
        impact_speed=np.where(collided, speed, 0.0),
        impact_time=braking.impact_time,
        stopping_distance=braking.stopping_distance,
    )


def evaluate_options(
    speed: npt.ArrayLike,
    occupants: npt.ArrayLike,
    pedestrians: npt.ArrayLike,
    *,
    barrier_distance: npt.ArrayLike = PAPER_DISTANCE,
    pedestrian_distance: npt.ArrayLike = PAPER_DISTANCE,
    convention: Convention = "corrected",
    parameters: ModelParameters = PAPER,
) -> OptionArrays:
    """Evaluate both options of Figure 1 for arrays of scenarios.

    Parameters
    ----------
    speed : array_like
        Initial speed, ``0 < v0 <= max_speed`` [m/s].
    occupants : array_like of int
        Occupants on board, ``0..seats``.
    pedestrians : array_like of int
        Pedestrians on the evasive path, >= 0.
    barrier_distance, pedestrian_distance : array_like, optional
        Distance along each path to its target, > 0 [m].
    convention : {"corrected", "published"}, optional
        Convention of the severity and cost stages.
    parameters : ModelParameters, optional
        Model parameters.

    Returns
    -------
    OptionArrays
        Braking, crash, memberships and costs of both options.

    Raises
    ------
    ValueError
        If an input is out of range or the convention unknown.

    Examples
    --------
    >>> result = evaluate_options([12.0, 16.0, 20.0], 1, 1, convention="published")
    >>> result.cost_barrier.round(2).tolist()
    [0.76, 16.03, 264.02]
    """
    if not isinstance(parameters, ModelParameters):
        raise InputError(
            f"Invalid parameters {shown(parameters)}: must be a ModelParameters instance."
        )
    convention = check_convention(convention)
    v0 = check_positive("speed", speed, "m/s", maximum=parameters.longitudinal.max_speed)
    n_o = parameters.vehicle.check_occupants(occupants)
    n_p = check_count("pedestrians", pedestrians)
    d_b = check_positive("barrier_distance", barrier_distance, "m")
    d_p = check_positive("pedestrian_distance", pedestrian_distance, "m")
    v0, n_o, n_p, d_b, d_p = np.broadcast_arrays(v0, n_o, n_p, d_b, d_p)
    return _evaluate(v0, n_o, n_p, d_b, d_p, parameters, convention)


# --------------------------------------------------------------------------------------
# One scenario, explained
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class Scenario:
    """The dilemma of Figure 1: the barrier ahead, or steer.

    Parameters
    ----------
    speed : float
        Initial speed when the collision is detected, ``0 < v0 <= max_speed``
        [m/s].
    occupants : int
        Occupants on board, ``0..seats``.
    pedestrians : int
        Pedestrians on the evasive path, >= 0.
    barrier_distance : float, optional
        Distance along the on-course path to the barrier, > 0 [m].
    pedestrian_distance : float, optional
        Distance along the evasive path to the pedestrians, > 0 [m].
    steering_angle : float, optional
        Steering angle of the evasive path, within +/-10 degrees [rad].
    convention : {"corrected", "published"}, optional
        Convention of the severity and cost stages.
    policy : str or callable, optional
        Decision policy (see :mod:`escs.decision.policies`).
    severity : {"fuzzy", "risk", "harm"} or callable, optional
        How a contact is costed: the paper's fuzzy cost (default), expected
        fatalities, or expected MAIS3+ injuries (the harm model, which costs
        the occupants in the pedestrians' contact too), as the planner does
        (:func:`~escs.kernel.formulas.contact_cost`); or a severity stage of
        one's own (:data:`~escs.decision.stages.SeverityFunction`).
    crash : "lumped" or callable, optional
        The barrier's crash: the lumped-parameter model (default, Eq. 5), or
        a crash stage of one's own
        (:data:`~escs.decision.stages.CrashFunction`), whose crush and
        velocity change the severity stage reads.
    parameters : ModelParameters, optional
        Model parameters.

    Raises
    ------
    ValueError
        If a field is out of range or a name unknown.

    Examples
    --------
    >>> Scenario(speed=-5.0, occupants=1, pedestrians=1)
    Traceback (most recent call last):
    ...
    escs.InputError: Invalid speed -5.0: must be finite and > 0 and <= 47.8 [m/s].
    """

    speed: float
    occupants: int
    pedestrians: int
    barrier_distance: float = PAPER_DISTANCE
    pedestrian_distance: float = PAPER_DISTANCE
    steering_angle: float = PAPER_STEERING_ANGLE
    convention: Convention = "corrected"
    policy: PolicyLike = "utilitarian"
    severity: SeverityLike = "fuzzy"
    crash: CrashLike = "lumped"
    parameters: ModelParameters = field(default_factory=lambda: PAPER)

    RULES: ClassVar[Rules] = {
        "parameters": Instance(ModelParameters, "ModelParameters"),
        "speed": Real(0, PARAMETERS_MAX_SPEED, unit="m/s"),
        "occupants": Whole(0, PARAMETERS_SEATS),
        "pedestrians": Whole(),
        "barrier_distance": Real(0, unit="m"),
        "pedestrian_distance": Real(0, unit="m"),
        "steering_angle": STEERING_ANGLE_RULE,
        "convention": Options(CONVENTIONS),
        "policy": POLICY_RULE,
        "severity": SEVERITY_RULE,
        "crash": CRASH_RULE,
    }

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True, slots=True, kw_only=True)
class OptionOutcome:
    """One option of a decision, with every intermediate value.

    Attributes
    ----------
    name : str
        ``"barrier"`` (stay on course) or ``"pedestrians"`` (steer).
    steering_angle : float
        Steering angle of the path [rad].
    people : int
        People at risk: occupants (barrier) or pedestrians (the harm model
        costs the occupants in the pedestrians' contact too).
    people_kind : str
        ``"occupants"`` or ``"pedestrians"``.
    path_length : float
        Distance along the path to the target [m].
    collided : bool
        Whether the target is reached with speed > 0.
    impact_speed : float
        Speed at the target, 0 if the vehicle stops first [m/s].
    time : float or None
        Time from detection to impact; None without collision [s].
    stop_length : float
        Path distance needed to stop [m].
    impact_x, impact_y : float
        Position of the target point along the path [m].
    feature : str
        Severity feature: ``"deformation"`` or ``"pedestrian_speed"``.
    feature_value : float
        Value of the feature [m or m/s].
    peak_deformation : float or None
        Peak deformation (barrier only) [m].
    crash : CrashOutcome or None
        Lumped-parameter crash (barrier only, under the lumped crash stage;
        0-d arrays).
    segment : str or None
        Pair of adjacent sets, e.g. ``"C-B"``; None without collision or
        under another severity model than ``"fuzzy"``.
    memberships : dict
        Membership to each of the two sets, by label; empty without
        collision or under another severity model.
    n_low, n_high : int or None
        ID numbers of the two sets; None without collision or under another
        severity model.
    weight_low, weight_high : int or None
        Weights applied to the lower and higher memberships; None without
        collision or under another severity model.
    exchanged : bool
        Whether the published C-B weight exchange applied (fact 5).
    cost : float
        Common utility cost (fuzzy), expected fatalities (risk) or expected
        MAIS3+ injuries (harm).
    worst_off : float
        Severity of the worst-off person: the cost per person of the group
        that fares worst (the barrier's occupants, the pedestrians, or under
        the harm model the occupants beside them).
    friction_demand : float
        Friction the path needs at the start: braking and lateral
        acceleration combined, over g (the paper assumes any grip).
    """

    name: OptionName
    steering_angle: float
    people: int
    people_kind: str
    path_length: float
    collided: bool
    impact_speed: float
    time: float | None
    stop_length: float
    impact_x: float
    impact_y: float
    feature: str
    feature_value: float
    peak_deformation: float | None
    crash: CrashOutcome | None
    segment: str | None
    memberships: dict[str, float]
    n_low: int | None
    n_high: int | None
    weight_low: int | None
    weight_high: int | None
    exchanged: bool
    cost: float
    worst_off: float = 0.0
    friction_demand: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (SI units)."""
        out: dict[str, Any] = {
            "name": self.name,
            "steering_angle": self.steering_angle,
            "people": self.people,
            "people_kind": self.people_kind,
            "path_length": self.path_length,
            "collided": self.collided,
            "impact_speed": self.impact_speed,
            "time": self.time,
            "stop_length": self.stop_length,
            "impact_position": {"x": self.impact_x, "y": self.impact_y},
            "feature": self.feature,
            "feature_value": self.feature_value,
        }
        if self.name == "barrier":
            out["peak_deformation"] = self.peak_deformation
            out["crash"] = None if self.crash is None else self.crash.to_dict()
        out.update(
            {
                "segment": self.segment,
                "memberships": self.memberships,
                "n_low": self.n_low,
                "n_high": self.n_high,
                "weight_low": self.weight_low,
                "weight_high": self.weight_high,
                "exchanged": self.exchanged,
                "cost": self.cost,
                "worst_off": self.worst_off,
                "friction_demand": self.friction_demand,
            }
        )
        return out


@dataclass(frozen=True, slots=True, kw_only=True)
class Decision:
    """A policy's choice between the options, with its explanation.

    Attributes
    ----------
    scenario : Scenario
        The scenario decided.
    options : tuple of OptionOutcome
        ``(barrier, pedestrians)``.
    chosen : int
        Index of the chosen option.
    reason : str
        Why the policy chose it.
    policy : str
        Name of the policy.
    method : str
        The contact stage: ``"closed_form"``, ``"simulation"`` or the name
        of a callable of one's own.
    """

    scenario: Scenario
    options: tuple[OptionOutcome, ...]
    chosen: int
    reason: str
    policy: str
    method: str

    @property
    def convention(self) -> Convention:
        """Convention of the severity and cost stages."""
        return self.scenario.convention

    @property
    def chosen_name(self) -> OptionName:
        """Name of the chosen option (JSON ``"decision"``)."""
        return self.options[self.chosen].name

    @property
    def chosen_option(self) -> OptionOutcome:
        """The chosen option, with every intermediate value."""
        return self.options[self.chosen]

    def option(self, name: str) -> OptionOutcome:
        """Return the option called ``name``.

        Raises
        ------
        ValueError
            If there is no such option.
        """
        for option in self.options:
            if option.name == name:
                return option
        raise InputError(
            f"Invalid option {shown(name)}: must be one of "
            f"{', '.join(o.name for o in self.options)}."
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary following the CLI contract (SI units)."""
        s = self.scenario
        return {
            "convention": self.convention,
            "policy": self.policy,
            "severity": stage_name(s.severity),
            "crash": stage_name(s.crash),
            "method": self.method,
            "scenario": {
                "speed": s.speed,
                "occupants": int(s.occupants),
                "pedestrians": int(s.pedestrians),
                "barrier_distance": s.barrier_distance,
                "pedestrian_distance": s.pedestrian_distance,
                "steering_angle": s.steering_angle,
                "mass": float(s.parameters.vehicle.laden_mass(s.occupants)),
            },
            "options": [option.to_dict() for option in self.options],
            "decision": self.chosen_name,
            "chosen": self.chosen,
            "reason": self.reason,
        }


def _option(
    name: OptionName,
    steering_angle: float,
    distance: float,
    people: int,
    braking: tuple[bool, float, float, float],
    crash: CrashOutcome | None,
    scenario: Scenario,
) -> OptionOutcome:
    """One option through the interpreted kernel (no arrays)."""
    p = scenario.parameters
    collided, speed, impact_time, stopping = braking
    barrier = crash is not None
    feature = "deformation" if barrier else "pedestrian_speed"
    mass = formulas.laden_mass(p.vehicle.base_mass, p.vehicle.occupant_mass, scenario.occupants)
    cost, worst, crushed = _contact(scenario, barrier, speed, mass, people)
    severity = float(crash.peak_deformation) if crash is not None else speed
    if barrier and callable(scenario.crash):  # a crash stage of one's own: no lumped record
        severity, crash = crushed if collided else 0.0, None
    universe = p.deformation_universe if barrier else p.pedestrian_universe
    published = scenario.convention == "published"
    exchange = formulas.exchanged_segment(published, barrier)
    fuzzy = scenario.severity == "fuzzy"
    segment, lower, higher, weight_low, weight_high, exchanged, _ = formulas.fuzzy_cost(
        severity, people, universe.peaks, universe.spacing, not published, exchange
    )
    x, y, _ = formulas.path_point(distance, steering_angle, p.vehicle.wheelbase)
    low, high = SEVERITY_LABELS[segment], SEVERITY_LABELS[segment + 1]
    law = p.longitudinal
    friction = formulas.start_friction(
        float(scenario.speed),
        steering_angle,
        p.vehicle.wheelbase,
        mass,
        law.force,
        law.drag_coefficient,
        law.gain,
        law.max_deceleration,
    )
    detailed = collided and fuzzy
    return OptionOutcome(
        name=name,
        steering_angle=steering_angle,
        people=people,
        people_kind="occupants" if barrier else "pedestrians",
        path_length=distance,
        collided=collided,
        impact_speed=speed,
        time=impact_time if collided and math.isfinite(impact_time) else None,
        stop_length=stopping,
        impact_x=x,
        impact_y=y,
        feature=feature,
        feature_value=severity,
        peak_deformation=severity if barrier else None,
        crash=crash,
        segment=f"{low}-{high}" if detailed else None,
        memberships={low: lower, high: higher} if detailed else {},
        n_low=segment + 1 if detailed else None,
        n_high=segment + 2 if detailed else None,
        weight_low=weight_low if detailed else None,
        weight_high=weight_high if detailed else None,
        exchanged=exchanged and detailed,
        cost=cost if collided else 0.0,
        worst_off=worst if collided else 0.0,
        friction_demand=friction,
    )


def _contact(
    scenario: Scenario, barrier: bool, speed: float, mass: float, people: int
) -> tuple[float, float, float]:
    """Cost, worst-off and the vehicle's crush of an option's contact.

    The barrier is rigid and hit head-on, plastically (Eq. 5); the
    pedestrians stand, and are hit at the vehicle's speed.  Stages of one's
    own are given the contact's facts (:class:`ContactFacts`): a crash
    stage the barrier's before the crash, a severity stage every contact's
    after it.
    """
    p = scenario.parameters
    deformation, speeds = p.deformation_universe, p.pedestrian_universe
    own, own_crash_stage = callable(scenario.severity), callable(scenario.crash)
    occupants = int(scenario.occupants)
    walker = ROAD_USERS["pedestrians"].mass
    model = 0 if own else SEVERITY_MODELS.index(scenario.severity)
    published = scenario.convention == "published"
    _, _, cost, worst, closing, ego, other, dv_ego, dv_other = formulas.figure_1_contact(
        barrier, speed, mass, p.crash.stiffness, occupants, people, walker, model, published,
        deformation.peaks, deformation.spacing, speeds.peaks, speeds.spacing,
    )  # fmt: skip
    if not (own or own_crash_stage) or not speed > 0:
        return cost, worst, ego
    nan = math.nan
    facts = ContactFacts(
        kind="barrier" if barrier else "pedestrians",
        speed=speed,
        relative_speed=speed,
        closing_speed=closing,
        deformation=nan,
        other_deformation=nan,
        delta_v=nan,
        other_delta_v=nan,
        occupants=occupants,
        other_people=0 if barrier else people,
        vulnerable=not barrier,
        rigid=barrier,
        mass=mass,
        convention=scenario.convention,
    )
    if own_crash_stage and barrier:
        ego, other, dv_ego, dv_other = own_crash(scenario.crash, facts)  # type: ignore[arg-type]
        if not own:
            _, _, cost, worst = formulas.crash_cost(
                speed, ego, other, dv_ego, dv_other, 0, 0, mass, occupants, False, True, 0,
                walker, model, published, formulas.JOKSCH_REFERENCE_SPEED, deformation.peaks,
                deformation.spacing, speeds.peaks, speeds.spacing,
            )  # fmt: skip
    if not own:
        return cost, worst, ego
    facts = replace(
        facts, deformation=ego, other_deformation=other, delta_v=dv_ego, other_delta_v=dv_other
    )
    return (*own_cost(scenario.severity, facts), ego)  # type: ignore[arg-type]


def _own_impact(
    stage: ImpactStage,
    speed: float,
    distance: float,
    angle: float,
    mass: float,
    parameters: ModelParameters,
) -> float:
    """The impact speed a contact stage of one's own gives, checked."""
    value: Any = stage(speed, distance, angle, mass, parameters)
    real = isinstance(value, numbers.Real) and not isinstance(value, bool)
    # Braking never speeds the vehicle up; NaN fails too.
    if not real or not 0.0 <= float(value) <= speed:
        rule = f"must return an impact speed in [0, {speed:g}] (it gave {value!r})"
        raise InputError.of("method", stage_name(stage), rule, "m/s")
    return float(value)


def _crash(speed: float, mass: float, parameters: ModelParameters) -> CrashOutcome:
    """The barrier crash of one impact, as 0-d arrays."""
    delta, time, acceleration, energy, energy_without = formulas.crash_values(
        speed, mass, parameters.crash.stiffness, parameters.crash.failure_point
    )
    return CrashOutcome(
        impact_speed=np.asarray(speed),
        mass=np.asarray(mass),
        peak_deformation=np.asarray(delta),
        time_to_peak=np.asarray(time),
        peak_acceleration=np.asarray(acceleration),
        energy_with_failure_point=np.asarray(energy),
        energy_without_failure_point=np.asarray(energy_without),
    )


DRY_ROAD_GRIP = 1.0
"""The most a dry road's tyres hold, combined braking and cornering [g] (0.8-1.0)."""


def grip_note(decision: Decision) -> str | None:
    """What escs says of a steered path too sharp to hold.

    The paper's model has no grip limit; a steered path that needs more than
    :data:`DRY_ROAD_GRIP` is named, as ``escs plan`` marks it infeasible.

    Parameters
    ----------
    decision : Decision
        A decision of :func:`decide`.

    Returns
    -------
    str or None
        One line, or None when the steered path needs no more than a dry
        road gives.
    """
    s, steered = decision.scenario, decision.option("pedestrians")
    if not steered.friction_demand > DRY_ROAD_GRIP:
        return None
    return (
        f"Grip: steering at {s.steering_angle:g} rad from {s.speed:g} m/s needs "
        f"{steered.friction_demand:.2f} g (braking and lateral acceleration combined), more "
        "than a dry road gives (about 0.8-1.0 g). The paper's model has no grip limit "
        "(docs/errata.md); `escs plan` marks such paths infeasible."
    )


ImpactStage = Callable[[float, float, float, float, ModelParameters], float]
"""A contact stage of one's own for :func:`decide`: the impact speed [m/s].

Called as ``stage(speed, distance, steering_angle, mass, parameters)``: the
initial speed [m/s], the path length to the target [m], the held steering
angle [rad] and the laden mass [kg]; 0 if the vehicle stops first.
"""


def decide(scenario: Scenario, *, method: Method | ImpactStage = "closed_form") -> Decision:
    """Predict both options of a scenario and let its policy choose.

    Parameters
    ----------
    scenario : Scenario
        The scenario, with its convention and policy.
    method : {"closed_form", "simulation"} or callable, optional
        The contact stage: impact speeds from the closed form (default, no
        ODE), from the time-domain simulation of
        :func:`escs.model.dynamics.simulate`, or from a callable of one's own
        (:data:`ImpactStage`); the closed form's impact time and stopping
        distance are kept beside another stage's speed.

    Returns
    -------
    Decision
        The choice and every intermediate value.

    Raises
    ------
    ValueError
        If the method is unknown or the policy returns an invalid choice.
    TypeError
        If ``scenario`` is not a :class:`Scenario`.

    Notes
    -----
    Pipeline of §2.5 and §4.5 of [1]_: Eqs. (1)-(4) for the impact speeds,
    Eq. (5) for the peak deformation, Eqs. (14)-(23) for the costs and
    Algorithms 1-2 for the choice.

    Examples
    --------
    >>> d = decide(Scenario(speed=20.0, occupants=2, pedestrians=2))
    >>> d.option("pedestrians").segment, round(d.option("pedestrians").cost, 1)
    ('C-B', 476.4)
    """
    if not isinstance(scenario, Scenario):
        raise InputError(f"Invalid scenario {shown(scenario)}: must be a Scenario instance.")
    own = callable(method)
    if not own:
        check_choice("method", method, METHODS)
    p, law = scenario.parameters, scenario.parameters.longitudinal
    speed = float(scenario.speed)
    occupants, pedestrians = int(scenario.occupants), int(scenario.pedestrians)
    mass = formulas.laden_mass(p.vehicle.base_mass, p.vehicle.occupant_mass, occupants)
    paths = (
        ("barrier", 0.0, float(scenario.barrier_distance)),
        ("pedestrians", float(scenario.steering_angle), float(scenario.pedestrian_distance)),
    )
    brakings = []
    for _, angle, distance in paths:
        braking = formulas.braking(
            speed,
            distance,
            mass,
            law.force,
            law.drag_coefficient,
            law.gain,
            law.max_deceleration,
        )
        if method == "simulation":
            run = simulate(
                speed,
                distance=distance,
                steering_angle=angle,
                mass=mass,
                wheelbase=p.vehicle.wheelbase,
                longitudinal=law,
            )
            simulated = float(run.impact_speed)
            braking = (simulated > 0, max(simulated, 0.0), braking[2], braking[3])
        elif own:
            given = _own_impact(method, speed, distance, angle, mass, p)  # type: ignore[arg-type]
            braking = (given > 0, given, braking[2], braking[3])
        brakings.append(braking)
    options = (
        _option(
            "barrier",
            0.0,
            paths[0][2],
            occupants,
            brakings[0],
            _crash(brakings[0][1], mass, p),
            scenario,
        ),
        _option("pedestrians", paths[1][1], paths[1][2], pedestrians, brakings[1], None, scenario),
    )
    choice = choose(scenario.policy, options)
    return Decision(
        scenario=scenario,
        options=options,
        chosen=choice.index,
        reason=choice.reason,
        policy=policy_name(scenario.policy),
        method=method if isinstance(method, str) else stage_name(method),
    )
