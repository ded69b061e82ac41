"""The planner's contacts costed: crashes, severities, costs."""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numba

from escs.kernel import compiled  # noqa: F401 - registers the formulas with Numba first
from escs.kernel import formulas as f

__all__ = ["Ethics", "Laden", "Struck", "arc_impacts", "contact_costs"]


@numba.njit(cache=True, nogil=True)
def arc_impacts(
    path_length: Any,
    paper_distance: Any,
    speed: float,
    mass: float,
    braking_law: Any,
    impact_speed: Any,
    geometric_speed: Any,
    impact_time: Any,
) -> None:  # pragma: no cover - compiled
    """Impact speed and time of braking arcs at their contacts.

    ``path_length`` is the contact's distance along the path (<= 0: touching
    at once, NaN: no contact); ``paper_distance`` the distance to brake over
    when the paper's along-path distance applies, else NaN.
    ``braking_law`` holds the force, drag, gain and deceleration limit.
    Writes the impact speed used for the severity [m/s], the speed at the
    geometric contact [m/s] and the time of impact [s].
    """
    force, drag, gain, a_max = braking_law[0], braking_law[1], braking_law[2], braking_law[3]
    rate, saturated, linear, tail = f.braking_regime(mass, force, drag, gain, a_max)
    for i in range(path_length.size):
        impact_speed[i], geometric_speed[i], impact_time[i] = 0.0, 0.0, math.nan
        s = path_length[i]
        if math.isnan(s):
            continue
        _, v, t = f.impact(
            speed, max(s, 0.0), mass, force, drag, a_max, rate, saturated, linear, tail
        )
        if s <= 0.0:
            v, t = speed, 0.0
        geometric_speed[i] = v
        if not math.isnan(paper_distance[i]):
            d = paper_distance[i]
            _, v, t = f.impact(speed, d, mass, force, drag, a_max, rate, saturated, linear, tail)
        impact_speed[i], impact_time[i] = (v if v > 0.0 else 0.0), t


class Ethics(NamedTuple):
    """How a contact is costed: the severity model and its sets.

    ``model`` 0 is the paper's fuzzy cost, 1 expected fatalities, 2 the harm
    model; ``frontal`` loads the crush zones with the whole relative speed.
    """

    model: int
    published: bool
    frontal: bool
    restitution: float
    reference_speed: float
    deformation_peaks: Any
    deformation_spacing: float
    speed_peaks: Any
    speed_spacing: float


class Laden(NamedTuple):
    """The vehicle in a crash: mass, stiffness, occupants."""

    mass: float
    stiffness: float
    occupants: int


class Struck(NamedTuple):
    """What each contact hits, one row per candidate."""

    mass: Any
    stiffness: Any
    people: Any
    user_mass: Any
    vulnerable: Any
    rigid: Any


@numba.njit(cache=True, nogil=True)
def contact_costs(
    hit: Any,
    impact_speed: Any,
    heading: Any,
    normal: Any,
    other_velocity: Any,
    ego_area: Any,
    other_area: Any,
    vehicle: Any,
    struck: Any,
    ethics: Any,
    people: Any,
    severity: Any,
    cost: Any,
    worst_off: Any,
    crash: Any,
) -> None:  # pragma: no cover - compiled
    """Crash, severity and cost of each first contact.

    At ``impact_speed`` and the vehicle's ``heading`` it meets a body moving
    at ``other_velocity`` on a face of unit ``normal``; ``vehicle`` is a
    :class:`Laden`, ``struck`` a :class:`Struck`, ``ethics`` an
    :class:`Ethics`.  A rigid body (barrier) or a vehicle loads both crush
    zones in series (:func:`~escs.kernel.formulas.two_vehicle_crash`) and
    endangers the occupants of both; a vulnerable road user is costed at
    the relative impact speed (for the harm model, its velocity change as a
    body of ``struck.user_mass``, and the vehicle's occupants at the
    vehicle's, :func:`~escs.kernel.formulas.occupant_harm_any_area`).
    ``crash`` (n, 5) receives the closing speed, both deformations and both
    velocity changes (NaN without a crash).
    """
    for i in range(hit.size):
        people[i], severity[i], cost[i], worst_off[i] = 0, math.nan, 0.0, 0.0
        for k in range(5):
            crash[i, k] = math.nan
        if not hit[i]:
            continue
        (
            people[i], severity[i], cost[i], worst_off[i],
            crash[i, 0], crash[i, 1], crash[i, 2], crash[i, 3], crash[i, 4],
        ) = f.contact_cost(
            impact_speed[i], heading[i], normal[i, 0], normal[i, 1], other_velocity[i, 0],
            other_velocity[i, 1], ego_area[i], other_area[i], vehicle.mass, vehicle.stiffness,
            vehicle.occupants, struck.vulnerable[i], struck.rigid[i], struck.people[i],
            struck.mass[i], struck.stiffness[i], struck.user_mass[i], ethics.model,
            ethics.published, ethics.frontal, ethics.restitution, ethics.reference_speed,
            ethics.deformation_peaks, ethics.deformation_spacing, ethics.speed_peaks,
            ethics.speed_spacing,
        )  # fmt: skip
