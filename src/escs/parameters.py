"""Frozen, validated parameter sets with the paper's values.

Every default is the value printed in Pickering & Burnham [1]_; the module
constants (``PAPER_VEHICLE`` and friends) name their source.  A parameter set
is immutable: derive a variant with :func:`dataclasses.replace`, which
validates again.

References
----------
.. [1] J. E. Pickering and K. J. Burnham, "Predicting Autonomous Vehicle
   Collision Injury Severity Levels for Ethical Decision Making and Path
   Planning".

Examples
--------
>>> from dataclasses import replace
>>> from escs.parameters import PAPER_VEHICLE
>>> float(PAPER_VEHICLE.laden_mass(2))
1407.0
>>> replace(PAPER_VEHICLE, wheelbase=-1.0)
Traceback (most recent call last):
...
escs.InputError: Invalid wheelbase -1.0: must be finite and > 0 and <= 50 [m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

import numpy as np
import numpy.typing as npt

from escs._rules import Bound, Instance, Real, Rules, Text, Whole, check_fields
from escs._validation import (
    InputError,
    check_choice,
    check_count,
)
from escs.kernel.formulas import laden_mass

__all__ = [
    "CONVENTIONS",
    "DEFORMATION_UNIVERSE",
    "PAPER",
    "PAPER_CRASH",
    "PAPER_DISTANCE",
    "PAPER_LANE_WIDTH",
    "PAPER_LONGITUDINAL",
    "PAPER_STEERING_ANGLE",
    "PAPER_VEHICLE",
    "PEDESTRIAN_SPEED_UNIVERSE",
    "ROAD_USERS",
    "SEVERITY_LABELS",
    "Convention",
    "CrashModel",
    "FuzzyUniverse",
    "LongitudinalControl",
    "ModelParameters",
    "RoadUserClass",
    "Vehicle",
    "check_convention",
    "parameters_from",
]

Convention = Literal["corrected", "published"]
"""Name of a convention: ``"corrected"`` (default) or ``"published"``."""

CONVENTIONS: tuple[Convention, ...] = ("corrected", "published")

SEVERITY_LABELS: tuple[str, ...] = ("E", "D", "C", "B", "A")
"""Fuzzy set labels from lowest (E) to highest (A) injury severity (§4.1)."""


def check_convention(convention: Any) -> Convention:
    """Return ``convention`` if it names a known convention.

    Raises
    ------
    ValueError
        If it is not ``"corrected"`` or ``"published"``.

    Examples
    --------
    >>> check_convention("published")
    'published'
    """
    check_choice("convention", convention, CONVENTIONS)
    return convention  # type: ignore[no-any-return]


MAX_VEHICLE_SIZE = 50.0
"""Largest length, width, wheelbase or overhang of the automated vehicle [m]."""

_FRONT = Bound("wheelbase + front_overhang", lambda v: v.front, named=True)


@dataclass(frozen=True, slots=True, kw_only=True)
class Vehicle:
    """Geometry and mass of the automated vehicle (§2.5, §1.0).

    One description for the dynamics (the wheelbase of the bicycle model)
    and for the geometry of contacts (the plan-view rectangle around it).
    The size defaults are those of the 2010 Toyota Yaris sedan: length
    4.30 m, width 1.69 m, front overhang 0.83 m.

    Parameters
    ----------
    wheelbase : float
        Distance between the front and rear axles, ``L`` in Eq. (3) [m].
    base_mass : float
        Unladen mass (the 2010 Toyota Yaris FE model) [kg].
    occupant_mass : float
        Mass added per occupant [kg].
    seats : int
        Number of seats; occupants must lie in ``0..seats``.
    length : float
        Bumper to bumper, at least ``wheelbase + front_overhang`` [m].
    width : float
        Body width [m].
    front_overhang : float
        Front axle to front bumper, >= 0 [m].
    """

    wheelbase: float = 2.55
    base_mass: float = 1247.0
    occupant_mass: float = 80.0
    seats: int = 5
    length: float = 4.30
    width: float = 1.69
    front_overhang: float = 0.83

    RULES: ClassVar[Rules] = {
        "wheelbase": Real(0, MAX_VEHICLE_SIZE, unit="m"),
        "base_mass": Real(0, unit="kg"),
        "occupant_mass": Real(0, low_open=False, unit="kg"),
        "seats": Whole(1, integral=True, people=False),
        "width": Real(0, MAX_VEHICLE_SIZE, unit="m"),
        "front_overhang": Real(0, MAX_VEHICLE_SIZE, low_open=False, unit="m"),
        "length": (
            Real(0, MAX_VEHICLE_SIZE, unit="m"),
            Real(_FRONT, low_open=False, unit="m"),
        ),
    }

    def __post_init__(self) -> None:
        check_fields(self)

    @property
    def rear_overhang(self) -> float:
        """Rear axle to rear bumper [m]."""
        return self.length - self.wheelbase - self.front_overhang

    @property
    def front(self) -> float:
        """Rear axle to front bumper [m]."""
        return self.wheelbase + self.front_overhang

    @property
    def middle(self) -> float:
        """Rear axle to the rectangle's centre, forward [m]."""
        return 0.5 * (self.front - self.rear_overhang)

    @property
    def start(self) -> tuple[float, float]:
        """Rear-axle position at the start [m].

        The front bumper is at the origin.
        """
        return (-self.front, 0.0)

    def check_occupants(self, occupants: Any) -> npt.NDArray[np.int64]:
        """Validate an occupant count (scalar or array) against the seats.

        Raises
        ------
        ValueError
            If a count is negative, fractional or above ``seats``.
        """
        return check_count("occupants", occupants, maximum=self.seats)

    def laden_mass(self, occupants: Any) -> npt.NDArray[np.float64]:
        """Mass with the given number of occupants on board.

        Parameters
        ----------
        occupants : int or array_like of int
            Number of occupants, ``0..seats``.

        Returns
        -------
        numpy.ndarray
            ``base_mass + occupant_mass * occupants`` [kg].

        Raises
        ------
        ValueError
            If ``occupants`` is outside ``0..seats`` or fractional.
        """
        count = self.check_occupants(occupants)
        return np.asarray(laden_mass(self.base_mass, self.occupant_mass, count), dtype=np.float64)


@dataclass(frozen=True, slots=True, kw_only=True)
class LongitudinalControl:
    """Longitudinal plant (Eq. 4), saturations, P speed control.

    Parameters
    ----------
    drag_coefficient : float
        Combined rolling resistance and aerodynamic drag ``c`` [N s/m].
    force : float
        Force that a controller output of 1 commands, ``F`` [N].
    gain : float
        Proportional gain ``P`` of the speed controller, per unit of speed
        error; its output is saturated to [-1, 1] and multiplies ``force``
        [s/m].
    max_speed : float
        Upper limit of the speed integrator (107 mph) [m/s].
    max_acceleration : float
        Upper limit of the acceleration saturation [m/s^2].
    max_deceleration : float
        Magnitude of the lower limit of the acceleration saturation [m/s^2].
    """

    drag_coefficient: float = 140.0
    force: float = 10600.0
    gain: float = 70.0
    max_speed: float = 47.8
    max_acceleration: float = 8.5
    max_deceleration: float = 5.0

    RULES: ClassVar[Rules] = {
        "drag_coefficient": Real(0, low_open=False, unit="N s/m"),
        "force": Real(0, unit="N"),
        "gain": Real(0, unit="s/m"),
        "max_speed": Real(0, unit="m/s"),
        "max_acceleration": Real(0, unit="m/s^2"),
        "max_deceleration": Real(0, unit="m/s^2"),
    }

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True, slots=True, kw_only=True)
class CrashModel:
    """Lumped-parameter barrier model (Eqs. 5-6, Table 3).

    Parameters
    ----------
    stiffness : float
        Average structural stiffness ``k_a`` [N/m].
    failure_point : float
        Crumple-zone failure (buckling) force ``f_p`` of Eq. (6) [N].
        Table 3 prints 1.410 kN, but only 14.10 kN reproduces Table 4's
        160.9 kJ (docs/errata.md, fact 7); the default is 14.10 kN.
    designed_deformation : float
        Deformation beyond which the passenger cell is intruded (§3) [m].
    """

    stiffness: float = 894.3e3
    failure_point: float = 14.10e3
    designed_deformation: float = 0.5900

    RULES: ClassVar[Rules] = {
        "stiffness": Real(0, unit="N/m"),
        "failure_point": Real(0, low_open=False, unit="N"),
        "designed_deformation": Real(0, unit="m"),
    }

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True, slots=True, kw_only=True)
class FuzzyUniverse:
    """Universe of five equally spaced triangular sets (Table 5).

    Parameters
    ----------
    name : str
        The feature it describes.
    lower : float
        Peak of set E, the lowest severity [unit].
    upper : float
        Peak of set A, the highest severity [unit].
    unit : str
        Unit of the feature, for messages and tables.

    Examples
    --------
    >>> [round(c, 4) for c in PEDESTRIAN_SPEED_UNIVERSE.peaks]
    [6.7056, 11.176, 15.6464, 20.1168, 24.5872]
    """

    name: str
    lower: float
    upper: float
    unit: str = ""
    _peaks: tuple[float, ...] = field(init=False, repr=False, compare=False, default=())

    RULES: ClassVar[Rules] = {
        "name": Text(),
        "unit": Text(),
        "lower": Real(),
        "upper": Real(Bound("lower", lambda u: u.lower, named=True)),
    }

    def __post_init__(self) -> None:
        try:
            check_fields(self)
        except InputError as error:  # the bounds in the universe's own unit
            if (
                error.field not in ("lower", "upper")
                or not error.rule
                or not isinstance(self.unit, str)
            ):
                raise
            raise error.renamed(error.field, self.unit) from None
        lower, upper = float(self.lower), float(self.upper)
        last = len(SEVERITY_LABELS) - 1
        step = (upper - lower) / last
        # Read by every cost: worked out once.
        object.__setattr__(self, "_peaks", (*(i * step + lower for i in range(last)), upper))

    @property
    def labels(self) -> tuple[str, ...]:
        """Set labels from lowest to highest severity: E, D, C, B, A."""
        return SEVERITY_LABELS

    @property
    def peaks(self) -> tuple[float, ...]:
        """Peaks of the five sets, E to A (fact 3: midpoints) [unit]."""
        return self._peaks

    @property
    def spacing(self) -> float:
        """Distance between adjacent peaks [unit]."""
        return (self.upper - self.lower) / (len(SEVERITY_LABELS) - 1)


PAPER_VEHICLE = Vehicle()
"""Toyota Yaris Sedan 2010 as used in §1.0 and §2.5 (L = 2.55 m, 1247 kg + 80 kg/occupant)."""

PAPER_LONGITUDINAL = LongitudinalControl()
"""Longitudinal model and speed control of §2.5 (c = 140 N s/m, F = 10600 N, P = 70)."""

PAPER_CRASH = CrashModel()
"""Lumped-parameter model of Table 3 (k = 894.3 kN/m; f_p = 14.10 kN, see fact 7)."""

DEFORMATION_UNIVERSE = FuzzyUniverse(name="peak deformation", lower=0.2681, upper=0.8874, unit="m")
"""Peak-deformation universe of Table 5 (0.2681 m to 0.8874 m)."""

PEDESTRIAN_SPEED_UNIVERSE = FuzzyUniverse(
    name="pedestrian impact speed", lower=6.7056, upper=24.5872, unit="m/s"
)
"""Pedestrian impact-speed universe of Table 5 (15 mph to 55 mph)."""

PAPER_STEERING_ANGLE = 0.15
"""Steering angle of the evasive path in §2.5 [rad]."""

PAPER_DISTANCE = 10.0
"""Distance to both targets in Figure 1 and §2.5 [m]."""

PAPER_LANE_WIDTH = 3.5
"""Lane width of §2.1 [m]."""


@dataclass(frozen=True, slots=True, kw_only=True)
class ModelParameters:
    """Every parameter of the ESCS model in one immutable bundle.

    Parameters
    ----------
    vehicle : Vehicle
        Geometry and mass.
    longitudinal : LongitudinalControl
        Braking plant and speed controller.
    crash : CrashModel
        Lumped-parameter barrier model.
    deformation_universe : FuzzyUniverse
        Fuzzy universe of the occupants' feature, peak deformation [m].
    pedestrian_universe : FuzzyUniverse
        Fuzzy universe of the pedestrians' feature, impact speed [m/s].
    """

    vehicle: Vehicle = field(default_factory=lambda: PAPER_VEHICLE)
    longitudinal: LongitudinalControl = field(default_factory=lambda: PAPER_LONGITUDINAL)
    crash: CrashModel = field(default_factory=lambda: PAPER_CRASH)
    deformation_universe: FuzzyUniverse = field(default_factory=lambda: DEFORMATION_UNIVERSE)
    pedestrian_universe: FuzzyUniverse = field(default_factory=lambda: PEDESTRIAN_SPEED_UNIVERSE)

    RULES: ClassVar[Rules] = {
        "vehicle": Instance(Vehicle, "Vehicle"),
        "longitudinal": Instance(LongitudinalControl, "LongitudinalControl"),
        "crash": Instance(CrashModel, "CrashModel"),
        "deformation_universe": Instance(FuzzyUniverse, "FuzzyUniverse"),
        "pedestrian_universe": Instance(FuzzyUniverse, "FuzzyUniverse"),
    }

    def __post_init__(self) -> None:
        check_fields(self)


PAPER = ModelParameters()
"""The complete parameter set of the paper."""

MODEL_TABLES: tuple[str, ...] = ("vehicle", "longitudinal", "crash")
"""A file's tables of model parameters, each a field of :class:`ModelParameters`."""


def parameters_from(data: dict[str, Any], source: str) -> ModelParameters:
    """The paper's parameters, changed by a document's model tables.

    ``[vehicle]``, ``[longitudinal]`` and ``[crash]`` change the paper's
    :class:`Vehicle`, :class:`LongitudinalControl` and :class:`CrashModel`
    field by field; other keys of ``data`` are the caller's.

    Parameters
    ----------
    data : dict
        A parsed document (TOML's tables).
    source : str
        Its name, for messages.

    Returns
    -------
    ModelParameters
        :data:`PAPER` when no table is given.

    Raises
    ------
    escs.InputError
        For a table that is not one, an unknown key, or a value that breaks
        its object's rule, named as the file's key: ``Invalid
        vehicle.base_mass -1.0 in s.toml: must be finite and > 0 [kg].``

    Examples
    --------
    >>> parameters_from({"vehicle": {"base_mass": 1800.0}}, "s.toml").vehicle.base_mass
    1800.0
    """
    from dataclasses import fields, replace

    parts: dict[str, Any] = {}
    for table in MODEL_TABLES:
        given = data.get(table)
        if given is None:
            continue
        if not isinstance(given, dict):
            raise InputError.in_file(table, given, "must be a table", source)
        current = getattr(PAPER, table)
        allowed = [f.name for f in fields(current)]
        for key in given:
            if key not in allowed:
                rule = f"unknown key; allowed: {', '.join(allowed)}"
                raise InputError.in_file(f"{table}.{key}", given[key], rule, source)
        try:
            parts[table] = replace(current, **given)
        except InputError as error:  # the parameter object's own rules
            if error.field is None or error.stated_rule is None:
                raise
            key = f"{table}.{error.field}"
            raise InputError.in_file(key, error.value, error.stated_rule, source) from None
    return replace(PAPER, **parts) if parts else PAPER


PARAMETERS_MAX_SPEED = Bound(
    "parameters.longitudinal.max_speed", lambda owner: owner.parameters.longitudinal.max_speed
)
"""A scenario's largest speed: its parameters' (47.8 m/s, the paper's) [m/s]."""

PARAMETERS_SEATS = Bound("parameters.vehicle.seats", lambda owner: owner.parameters.vehicle.seats)
"""A scenario's most occupants: its vehicle's seats (5, the paper's)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class RoadUserClass:
    """Defaults of a class of road users.

    Parameters
    ----------
    name : str
        The class, e.g. ``"car"``.
    mass : float
        Mass [kg]; ``inf`` for a rigid body.
    stiffness : float
        Crush stiffness of its structure [N/m]; ``inf`` for a rigid body.
    length, width : float
        Size in plan view [m].
    people : int
        People at risk in or on it: occupants, riders or pedestrians.
    rigid : bool
        Whether it does not deform (a barrier): the vehicle's occupants are
        costed as in the paper's barrier crash.
    vulnerable : bool
        Whether its people are costed through the pedestrian universe at the
        relative impact speed (pedestrians, riders).
    """

    name: str
    mass: float
    stiffness: float
    length: float
    width: float
    people: int
    rigid: bool = False
    vulnerable: bool = False


_CAR_MASS = 1400.0
_STIFFNESS_PER_MASS = PAPER_CRASH.stiffness / _CAR_MASS  # equal crush per speed [N/(m kg)]


def _heavy(name: str, mass: float, length: float, width: float) -> RoadUserClass:
    return RoadUserClass(
        name=name,
        mass=mass,
        stiffness=_STIFFNESS_PER_MASS * mass,
        length=length,
        width=width,
        people=1,
    )


ROAD_USERS: dict[str, RoadUserClass] = {
    "barrier": RoadUserClass(
        name="barrier",
        mass=math.inf,
        stiffness=math.inf,
        length=0.5,
        width=PAPER_LANE_WIDTH,  # across the lane, as Figure 1's
        people=0,
        rigid=True,
    ),
    "road_boundary": RoadUserClass(
        name="road_boundary",
        mass=math.inf,
        stiffness=math.inf,
        length=0.5,
        width=0.5,
        people=0,
        rigid=True,
    ),
    "pedestrians": RoadUserClass(
        name="pedestrians",
        mass=75.0,
        stiffness=math.inf,
        length=0.5,
        width=0.5,
        people=1,
        vulnerable=True,
    ),
    "car": RoadUserClass(
        name="car",
        mass=_CAR_MASS,
        stiffness=PAPER_CRASH.stiffness,
        length=4.5,
        width=1.8,
        people=1,
    ),
    "truck": _heavy("truck", 25_000.0, 12.0, 2.55),
    "bus": _heavy("bus", 13_000.0, 12.0, 2.55),
    "train": _heavy("train", 118_800.0, 25.0, 3.0),
    "motorcycle": RoadUserClass(
        name="motorcycle",
        mass=250.0,
        stiffness=math.inf,
        length=2.2,
        width=0.8,
        people=1,
        vulnerable=True,
    ),
    "bicycle": RoadUserClass(
        name="bicycle",
        mass=90.0,
        stiffness=math.inf,
        length=1.8,
        width=0.6,
        people=1,
        vulnerable=True,
    ),
    "unknown": RoadUserClass(
        name="unknown",
        mass=math.inf,
        stiffness=math.inf,
        length=1.0,
        width=1.0,
        people=1,
        rigid=True,
        vulnerable=True,
    ),
}
"""Defaults by class, overridable per obstacle.

Masses of the heavy classes, motorcycles, bicycles and pedestrians are those of
Geisslinger et al.'s EthicalTrajectoryPlanning; a car is 1400 kg with the
paper's stiffness; heavier vehicles have the car's crush per impact speed
(stiffness in proportion to mass).  ``unknown`` is the worst case of both: a
rigid body for the vehicle's occupants and a person at the relative speed.
"""
