"""The chain's stages: contact, crash, severity and cost, choice.

Every runner of escs (``decide`` for Figure 1's two options, ``plan`` for
any candidates, the batch, sweeps and robustness for arrays of scenarios)
runs the same chain:

* **contact**: ``"closed_form"`` or ``"simulation"`` for Figure 1's paths, or
  a callable giving each path's impact speed (``decide(method=)``); the
  planner's exact search for any candidates.
* **crash**: ``"lumped"`` (Eqs. 5-6; two bodies in series beyond the paper),
  or a callable ``(ContactFacts) -> CrashResult`` (the scalar runners), given
  every contact that loads the vehicle's crush zone.
* **severity** and cost: ``"fuzzy"``, ``"risk"`` or ``"harm"``, or a callable
  ``(ContactFacts) -> cost`` (the scalar runners).
* **choice**: ``"utilitarian"``, ``"deontological"``, ``"maximin"``, an
  installed policy or a callable one; arrays of scenarios take those with a
  vectorised form.

A named severity model runs compiled (:func:`~escs.kernel.formulas.contact_cost`);
a callable is given the facts of each contact after the crash stage and
returns its cost (or its cost and its worst-off person's), so a model of
one's own is judged by the same policies on the same contacts.  A crash
stage of one's own is given the facts before the crash (its crush and
velocity changes NaN); the named severity models cost what it returns
(:func:`~escs.kernel.formulas.crash_cost`).

Examples
--------
>>> from escs import Scenario, decide
>>> def crush(facts):  # metres of crush per occupant, pedestrians at their speed
...     if facts.kind == "barrier":
...         return facts.deformation * facts.occupants
...     return facts.relative_speed * facts.other_people
>>> d = decide(Scenario(speed=20.0, occupants=2, pedestrians=2, severity=crush))
>>> d.to_dict()["severity"], round(d.option("barrier").cost, 4)
('crush', 1.374)
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal, TypeAlias

from escs._rules import Satisfies
from escs._validation import InputError, check_choice
from escs.kernel import formulas
from escs.kernel.formulas import SEVERITY_MODELS, SeverityModel

__all__ = [
    "CRASH_RULE",
    "SEVERITY_RULE",
    "STAGES",
    "ContactFacts",
    "CrashFunction",
    "CrashLike",
    "CrashResult",
    "SeverityFunction",
    "SeverityLike",
    "check_crash",
    "check_severity",
    "named_severity",
    "own_cost",
    "own_crash",
    "stage_name",
]


@dataclass(frozen=True, slots=True)
class ContactFacts:
    """What one contact did: the crash stage's outputs, in SI units.

    A severity stage of one's own reads these and returns a cost.

    Attributes
    ----------
    kind : str
        What was hit: ``"barrier"``, ``"pedestrians"``, ``"car"``, ... (an
        obstacle kind, :data:`~escs.planning.world.OBSTACLE_KINDS`).
    speed : float
        The vehicle's speed at the contact [m/s].
    relative_speed : float
        Speed of the vehicle relative to the body hit [m/s].
    closing_speed : float
        Relative speed normal to the face hit (the whole relative speed
        for a frontal impact); NaN when a vulnerable road user is hit [m/s].
    deformation, other_deformation : float
        Peak crush of the vehicle and of the body hit (Eqs. 5-6, two bodies
        in series); NaN without a crash [m].
    delta_v, other_delta_v : float
        Velocity changes of the vehicle and of the body hit; NaN without a
        crash [m/s].
    occupants : int
        The vehicle's occupants.
    other_people : int
        People in or on the body hit (pedestrians, riders, occupants).
    vulnerable : bool
        Whether the body hit holds a vulnerable road user (pedestrians, a
        rider, an unknown obstacle), costed at the relative speed by the
        named models.
    rigid : bool
        Whether the body hit does not deform (a barrier, the road boundary,
        an unknown obstacle): the vehicle's occupants are in a crash.
    mass : float
        The vehicle's laden mass [kg].
    convention : str
        ``"corrected"`` or ``"published"``.
    """

    kind: str
    speed: float
    relative_speed: float
    closing_speed: float
    deformation: float
    other_deformation: float
    delta_v: float
    other_delta_v: float
    occupants: int
    other_people: int
    vulnerable: bool
    rigid: bool
    mass: float
    convention: str

    @property
    def people(self) -> int:
        """Those the named models count at risk.

        The other's people when a vulnerable road user is hit; the
        occupants and the other's people in a crash (a rigid body too).
        """
        crash = self.rigid or not self.vulnerable
        return self.occupants + self.other_people if crash else self.other_people


@dataclass(frozen=True, slots=True)
class CrashResult:
    """A crash stage's result: each body's crush and velocity change.

    Attributes
    ----------
    deformation : float
        The vehicle's peak crush, >= 0 [m].
    delta_v : float
        The vehicle's velocity change, >= 0 [m/s].
    other_deformation, other_delta_v : float, optional
        The same of the body hit, >= 0; a rigid body's are 0 whatever is
        given (it neither deforms nor moves), so NaN (the default) may stand
        for them [m, m/s].
    """

    deformation: float
    delta_v: float
    other_deformation: float = math.nan
    other_delta_v: float = math.nan


CrashFunction: TypeAlias = Callable[[ContactFacts], CrashResult]
"""A crash stage of one's own: a :class:`CrashResult` from a contact's facts."""

CrashLike: TypeAlias = Literal["lumped"] | CrashFunction
"""The lumped crash model by name, or a callable."""

SeverityFunction: TypeAlias = Callable[[ContactFacts], Any]
"""A severity stage of one's own: ``cost`` or ``(cost, worst_off)`` of a contact."""

SeverityLike: TypeAlias = SeverityModel | SeverityFunction
"""A named severity model or a callable."""

STAGES: dict[str, tuple[str, ...]] = {
    "contact": ("closed_form", "simulation"),
    "crash": ("lumped",),
    "severity": SEVERITY_MODELS,
    "choice": ("utilitarian", "deontological", "maximin"),
}
"""The chain's stages and their named models (installed policies add choices)."""


def check_severity(field: str, value: Any) -> None:
    """A severity stage: a model's name or a callable.

    Raises
    ------
    escs.InputError
        If it is neither.
    """
    if not callable(value) and not (isinstance(value, str) and value in SEVERITY_MODELS):
        rule = "must be one of fuzzy, risk, harm, or a callable `(ContactFacts) -> cost`"
        raise InputError.of(field, value, rule)


def check_crash(field: str, value: Any) -> None:
    """A crash stage: ``"lumped"`` or a callable.

    Raises
    ------
    escs.InputError
        If it is neither.
    """
    if not callable(value) and not (isinstance(value, str) and value in STAGES["crash"]):
        rule = "must be `lumped` or a callable `(ContactFacts) -> CrashResult`"
        raise InputError.of(field, value, rule)


CRASH_RULE = Satisfies(
    check_crash,
    "`lumped`, or a callable `(ContactFacts) -> CrashResult`",
    bad=("rigid", 1.5),
)
"""The rule of a ``crash`` field of a scalar runner."""


SEVERITY_RULE = Satisfies(
    check_severity,
    "one of `fuzzy`, `risk`, `harm`, or a callable `(ContactFacts) -> cost`",
    bad=("mild", 1.5),
)
"""The rule of a ``severity`` field of a scalar runner."""


def stage_name(stage: str | Callable[..., Any]) -> str:
    """The name of a stage: the model's, or the callable's."""
    if isinstance(stage, str):
        return stage
    return str(getattr(stage, "name", None) or getattr(stage, "__name__", None) or stage)


def named_severity(field: str, severity: Any) -> SeverityModel:
    """A severity model for arrays of scenarios, which run compiled.

    Raises
    ------
    escs.InputError
        If ``severity`` is a callable (it has no vectorised form) or an
        unknown name.
    """
    if callable(severity):
        rule = "has no vectorised form; arrays of scenarios take fuzzy, risk or harm"
        raise InputError.of(field, stage_name(severity), rule)
    check_choice(field, severity, SEVERITY_MODELS)
    return severity  # type: ignore[no-any-return]


def _finite(value: Any) -> bool:
    if isinstance(value, bool):
        return False
    return isinstance(value, numbers.Real) and math.isfinite(value)


def own_crash(crash: CrashFunction, facts: ContactFacts) -> tuple[float, float, float, float]:
    """The crash of a contact by a stage of one's own.

    The stage is given the contact's facts before the crash (the
    deformations and velocity changes NaN) and returns a
    :class:`CrashResult`.

    Returns
    -------
    tuple of float
        Both deformations and both velocity changes, ``(deformation,
        other_deformation, delta_v, other_delta_v)`` [m, m, m/s, m/s]; the
        body hit's are 0 when it is rigid.

    Raises
    ------
    escs.InputError
        If it returns anything but a :class:`CrashResult` of finite values
        >= 0 (the body hit's are not read when it is rigid).
    """
    value = crash(facts)
    ok = isinstance(value, CrashResult)
    if ok:
        own = (value.deformation, value.delta_v)
        other = (value.other_deformation, value.other_delta_v)
        ok = all(_finite(v) and v >= 0 for v in own) and (
            facts.rigid or all(_finite(v) and v >= 0 for v in other)
        )
    if not ok:
        rule = "must return a CrashResult of finite values >= 0"
        raise InputError.of("crash", stage_name(crash), f"{rule} (it gave {value!r})")
    other_deformation, other_delta_v = (0.0, 0.0) if facts.rigid else other
    return (
        float(value.deformation),
        float(other_deformation),
        float(value.delta_v),
        float(other_delta_v),
    )


def own_cost(severity: SeverityFunction, facts: ContactFacts) -> tuple[float, float]:
    """Cost and worst-off of a contact by a stage of one's own.

    The stage returns a cost, whose worst-off is the cost per person at
    risk (:func:`~escs.kernel.formulas.per_person`), or both.

    Raises
    ------
    escs.InputError
        If it returns anything but one or two finite real numbers.
    """
    value = severity(facts)
    pair = value if isinstance(value, tuple) else (value, None)
    if len(pair) != 2 or not _finite(pair[0]) or not (pair[1] is None or _finite(pair[1])):
        rule = "must return a finite cost, or a finite cost and worst-off"
        raise InputError.of("severity", stage_name(severity), f"{rule} (it gave {value!r})")
    cost = float(pair[0])
    worst = formulas.per_person(cost, facts.people) if pair[1] is None else float(pair[1])
    return cost, worst
