"""Common utility cost of lives at risk (Eqs. 19-23).

Implements §4.3 of [1]_: each set has an ID number ``n`` = 1 (E) .. 5 (A),
weighted by ``N = (n!)**2`` (Eqs. 19-20, Table 6), and the cost of a
feature is

``cost = (N_h mu_h + N_l mu_l) * people``            (Eqs. 21-23)

for the number of occupants (peak deformation) or pedestrians (impact
speed) at risk.  Zero people, or no collision, cost exactly 0 (fact 9).

Under the ``"published"`` convention the deformation cost on the C-B
segment weights the membership to C by B's weight and vice versa, as the
printed Tables 7, 9 and 10 do (docs/errata.md, fact 5).

References
----------
.. [1] J. E. Pickering and K. J. Burnham, "Predicting Autonomous Vehicle
   Collision Injury Severity Levels for Ethical Decision Making and Path
   Planning".

Examples
--------
>>> factorial_squared([1, 2, 3, 4, 5]).tolist()
[1, 4, 36, 576, 14400]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from escs._validation import (
    InputError,
    check_choice,
    check_count,
    check_finite,
    check_positive,
    shown,
)
from escs.kernel.formulas import EXCHANGED_SEGMENT, WEIGHTS, exchanged_segment
from escs.model.severity import Membership
from escs.parameters import (
    DEFORMATION_UNIVERSE,
    PEDESTRIAN_SPEED_UNIVERSE,
    SEVERITY_LABELS,
    Convention,
    FuzzyUniverse,
    check_convention,
)

__all__ = [
    "FEATURES",
    "PUBLISHED_EXCHANGED_SEGMENTS",
    "FeatureCost",
    "deformation_cost",
    "factorial_squared",
    "feature_cost",
    "feature_cost_unchecked",
    "pedestrian_cost",
    "utility_cost",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

Feature = Literal["deformation", "pedestrian_speed"]
FEATURES: tuple[Feature, ...] = ("deformation", "pedestrian_speed")

PUBLISHED_EXCHANGED_SEGMENTS: dict[Feature, frozenset[int]] = {
    "deformation": frozenset({EXCHANGED_SEGMENT}),  # C-B (fact 5)
    "pedestrian_speed": frozenset(),
}
"""Segments whose weights the ``"published"`` convention exchanges."""


def factorial_squared(n: npt.ArrayLike) -> IntArray:
    """Factorial-squared weight ``(n!)**2`` (Eqs. 19-20).

    Parameters
    ----------
    n : array_like of int
        ID numbers, 1 (E) to 5 (A).

    Returns
    -------
    numpy.ndarray of int
        Weights, as in Table 6.

    Raises
    ------
    ValueError
        If an ID number is not a whole number in 1..5.

    Examples
    --------
    >>> int(factorial_squared(4))
    576
    """
    ids = check_count("n", n, minimum=1, maximum=len(SEVERITY_LABELS))
    return np.asarray(WEIGHTS, dtype=np.int64)[ids - 1]


def utility_cost(
    lower: npt.ArrayLike,
    higher: npt.ArrayLike,
    n_low: npt.ArrayLike,
    people: npt.ArrayLike,
    *,
    exchanged: npt.ArrayLike = False,
) -> FloatArray:
    """Common utility cost of Eq. (21) from memberships.

    Parameters
    ----------
    lower, higher : array_like
        Memberships to the lower and higher set of a segment.
    n_low : array_like of int
        ID number of the lower set, 1..4 (the higher one is ``n_low + 1``).
    people : array_like of int
        Number of people at risk, >= 0.
    exchanged : array_like of bool, optional
        Weight the lower membership by the higher set's weight and vice
        versa (the printed C-B deformation rows, fact 5).

    Returns
    -------
    numpy.ndarray
        ``(N_h mu_h + N_l mu_l) * people``; exactly 0 where ``people == 0``.

    Raises
    ------
    ValueError
        If ``people`` or ``n_low`` is out of range, or the memberships are not
        finite or do not sum to 1.

    Examples
    --------
    >>> round(float(utility_cost(0.6255, 0.3745, 3, 2)), 1)
    476.5
    """
    count = check_count("people", people)
    mu_low = check_finite("lower", lower)
    mu_high = check_finite("higher", higher)
    if not np.allclose(mu_low + mu_high, 1.0, rtol=0.0, atol=1e-9):
        raise InputError(
            f"Invalid higher {shown(higher)}: lower + higher memberships must sum to 1."
        )
    segment = check_count("n_low", n_low, minimum=1, maximum=len(SEVERITY_LABELS) - 1) - 1
    from escs.kernel.compiled import elementwise, utility_cost_arrays

    (cost,) = elementwise(
        utility_cost_arrays,
        (mu_low, mu_high, segment, np.asarray(exchanged, dtype=np.bool_), count),
        (),
        (np.float64,),
    )
    return cost  # Eq. (21)


@dataclass(frozen=True, slots=True, kw_only=True)
class FeatureCost:
    """Membership, weights and cost of one feature.

    Attributes
    ----------
    feature : str
        ``"deformation"`` or ``"pedestrian_speed"``.
    membership : Membership
        Segment and memberships.
    weight_low, weight_high : numpy.ndarray of int
        Weights applied to the lower and higher memberships (exchanged on
        the printed C-B deformation rows under ``"published"``).
    exchanged : numpy.ndarray of bool
        Where the ``"published"`` weight exchange applied.
    collided : numpy.ndarray of bool
        Where a collision happens; elsewhere the cost is 0.
    people : numpy.ndarray of int
        Number of people at risk.
    cost : numpy.ndarray
        Common utility cost, Eqs. (22)-(23).
    convention : str
        The convention used.
    """

    feature: Feature
    membership: Membership
    weight_low: IntArray
    weight_high: IntArray
    exchanged: npt.NDArray[np.bool_]
    collided: npt.NDArray[np.bool_]
    people: IntArray
    cost: FloatArray
    convention: Convention


def feature_cost_unchecked(
    feature: Feature,
    value: npt.ArrayLike,
    people: npt.ArrayLike,
    collided: npt.ArrayLike,
    universe: FuzzyUniverse,
    convention: Convention,
) -> FeatureCost:
    """Inner kernel of :func:`feature_cost` (inputs trusted).

    Runs the kernel's membership, weights and cost compiled, element by
    element.
    """
    from escs.kernel.compiled import elementwise, feature_cost_arrays

    exchange = exchanged_segment(convention == "published", feature == "deformation")
    inputs = (
        np.asarray(value, dtype=np.float64),
        np.asarray(people, dtype=np.int64),
        np.asarray(collided, dtype=np.bool_),
    )
    value, people, collided = np.broadcast_arrays(*inputs)
    segment, lower, higher, weight_low, weight_high, exchanged, cost = elementwise(
        feature_cost_arrays,
        inputs,
        (universe.peaks, universe.spacing, convention == "corrected", exchange),
        (np.int64, np.float64, np.float64, np.int64, np.int64, np.bool_, np.float64),
    )
    return FeatureCost(
        feature=feature,
        membership=Membership(
            value=value, segment=segment, lower=lower, higher=higher, convention=convention
        ),
        weight_low=weight_low,
        weight_high=weight_high,
        exchanged=exchanged,
        collided=collided,
        people=people,
        cost=cost,
        convention=convention,
    )


def feature_cost(
    feature: Feature,
    value: npt.ArrayLike,
    people: npt.ArrayLike,
    *,
    collided: npt.ArrayLike = True,
    universe: FuzzyUniverse | None = None,
    convention: Convention = "corrected",
) -> FeatureCost:
    """Cost of one collision feature for a number of people at risk.

    Parameters
    ----------
    feature : {"deformation", "pedestrian_speed"}
        Which feature ``value`` is.
    value : array_like
        Peak deformation [m] or pedestrian impact speed [m/s], >= 0.
    people : array_like of int
        Occupants (deformation) or pedestrians (impact speed) at risk.
    collided : array_like of bool, optional
        Whether the collision happens; where not, the cost is 0.
    universe : FuzzyUniverse, optional
        The feature's universe; Table 5's by default.
    convention : {"corrected", "published"}, optional
        Convention (see module docstring).

    Returns
    -------
    FeatureCost
        Membership, weights and cost.

    Raises
    ------
    ValueError
        If an input is out of range or a name unknown.

    Notes
    -----
    Implements Eqs. (19)-(23) of [1]_.

    Examples
    --------
    >>> result = feature_cost("deformation", 0.687, 2, convention="published")
    >>> round(float(result.cost), 1), result.weight_low.tolist()
    (389.9, 576)
    """
    check_choice("feature", feature, FEATURES)
    convention = check_convention(convention)
    if universe is None:
        universe = DEFORMATION_UNIVERSE if feature == "deformation" else PEDESTRIAN_SPEED_UNIVERSE
    if not isinstance(universe, FuzzyUniverse):
        raise InputError(f"Invalid universe {shown(universe)}: must be a FuzzyUniverse instance.")
    crisp = check_positive("value", value, universe.unit, allow_zero=True)
    count = check_count("people", people)
    hit = np.asarray(collided)
    if hit.dtype != np.bool_:
        raise InputError(f"Invalid collided {shown(collided)}: must be a bool or array of bool.")
    return feature_cost_unchecked(feature, crisp, count, hit, universe, convention)


def deformation_cost(
    peak_deformation: npt.ArrayLike,
    occupants: npt.ArrayLike,
    *,
    collided: npt.ArrayLike = True,
    universe: FuzzyUniverse = DEFORMATION_UNIVERSE,
    convention: Convention = "corrected",
) -> FloatArray:
    """Occupants' cost of a barrier impact, Eq. (22).

    Parameters
    ----------
    peak_deformation : array_like
        Peak deformation of the vehicle, >= 0 [m].
    occupants : array_like of int
        Occupants on board.
    collided : array_like of bool, optional
        Whether the barrier is hit; where not, the cost is 0.
    universe : FuzzyUniverse, optional
        Deformation universe (Table 5).
    convention : {"corrected", "published"}, optional
        Convention (see module docstring).

    Returns
    -------
    numpy.ndarray
        Cost, >= 0 under ``"corrected"``.

    Raises
    ------
    ValueError
        If an input is out of range.

    Examples
    --------
    >>> round(float(deformation_cost(0.687, 2)), 1)
    834.1
    """
    return feature_cost(
        "deformation",
        peak_deformation,
        occupants,
        collided=collided,
        universe=universe,
        convention=convention,
    ).cost


def pedestrian_cost(
    impact_speed: npt.ArrayLike,
    pedestrians: npt.ArrayLike,
    *,
    collided: npt.ArrayLike = True,
    universe: FuzzyUniverse = PEDESTRIAN_SPEED_UNIVERSE,
    convention: Convention = "corrected",
) -> FloatArray:
    """Common utility cost of hitting pedestrians, Eq. (23).

    Parameters
    ----------
    impact_speed : array_like
        Speed at which the pedestrians are hit, >= 0 [m/s].
    pedestrians : array_like of int
        Number of pedestrians hit.
    collided : array_like of bool, optional
        Whether they are hit; where not, the cost is 0.
    universe : FuzzyUniverse, optional
        Pedestrian impact-speed universe (Table 5).
    convention : {"corrected", "published"}, optional
        Convention (see module docstring).

    Returns
    -------
    numpy.ndarray
        Cost, >= 0 under ``"corrected"``.

    Raises
    ------
    ValueError
        If an input is out of range.

    Examples
    --------
    >>> round(float(pedestrian_cost(17.320508, 2)), 2)
    476.45
    """
    return feature_cost(
        "pedestrian_speed",
        impact_speed,
        pedestrians,
        collided=collided,
        universe=universe,
        convention=convention,
    ).cost
