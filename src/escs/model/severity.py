"""Injury severity as degrees of membership to fuzzy sets A..E.

Implements §3.1 and §4.1-4.2 of [1]_: each collision feature (the vehicle's
peak deformation, the pedestrian impact speed) lies on a universe of five
equally spaced triangular sets, E (lowest severity) to A (highest), and has
a degree of membership to the two adjacent sets around it (Eqs. 14-18).

Outside the universe the two conventions differ (docs/errata.md, fact 4):

* ``"corrected"`` saturates: below E counts as fully E, above A as fully A;
  memberships stay in [0, 1].
* ``"published"`` extrapolates the end segments linearly, as the paper's
  tables do (e.g. 12 m/s gives memberships 1.016 and -0.016).

References
----------
.. [1] J. E. Pickering and K. J. Burnham, "Predicting Autonomous Vehicle
   Collision Injury Severity Levels for Ethical Decision Making and Path
   Planning".

Examples
--------
>>> from escs.parameters import PEDESTRIAN_SPEED_UNIVERSE
>>> m = memberships(17.3205, PEDESTRIAN_SPEED_UNIVERSE)
>>> m.lower_label, m.higher_label, round(float(m.lower), 4), round(float(m.higher), 4)
('C', 'B', 0.6255, 0.3745)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from escs._validation import InputError, check_positive, shown
from escs.parameters import (
    SEVERITY_LABELS,
    Convention,
    FuzzyUniverse,
    check_convention,
)

__all__ = [
    "PEDESTRIAN_INJURY_TABLE",
    "InjuryBand",
    "Membership",
    "memberships",
    "memberships_unchecked",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True, slots=True, kw_only=True)
class InjuryBand:
    """One row of Table 1: injury shares in a speed band.

    Attributes
    ----------
    speed_low_kmh, speed_high_kmh : float
        Band limits; ``speed_high_kmh`` is ``inf`` for "60+" [km/h].
    slight, severe, fatal : float
        Share of injuries in the band [%].
    """

    speed_low_kmh: float
    speed_high_kmh: float
    slight: float
    severe: float
    fatal: float

    @property
    def speed_low(self) -> float:
        """Lower band limit [m/s]."""
        return self.speed_low_kmh / 3.6

    @property
    def speed_high(self) -> float:
        """Upper band limit [m/s]."""
        return self.speed_high_kmh / 3.6


PEDESTRIAN_INJURY_TABLE: tuple[InjuryBand, ...] = (
    InjuryBand(speed_low_kmh=0, speed_high_kmh=10, slight=100, severe=0, fatal=0),
    InjuryBand(speed_low_kmh=10, speed_high_kmh=20, slight=60, severe=40, fatal=0),
    InjuryBand(speed_low_kmh=20, speed_high_kmh=30, slight=67, severe=33, fatal=0),
    InjuryBand(speed_low_kmh=30, speed_high_kmh=40, slight=53, severe=43, fatal=4),
    InjuryBand(speed_low_kmh=40, speed_high_kmh=50, slight=22, severe=65, fatal=13),
    InjuryBand(speed_low_kmh=50, speed_high_kmh=60, slight=0, severe=89, fatal=11),
    InjuryBand(speed_low_kmh=60, speed_high_kmh=float("inf"), slight=0, severe=50, fatal=50),
)
"""Table 1 of [1]_ (Cuerden, Richards and Hill, 2007; 108 OTS cases); "-" read as 0."""


@dataclass(frozen=True, slots=True, kw_only=True)
class Membership:
    """Degrees of membership of a feature to two adjacent fuzzy sets.

    Fields are arrays of the shape of the input value.

    Attributes
    ----------
    value : numpy.ndarray
        The crisp feature value [unit of the universe].
    segment : numpy.ndarray of int
        Index of the lower set of the pair: 0 for E-D, 1 for D-C, 2 for C-B,
        3 for B-A.
    lower : numpy.ndarray
        Membership to the lower set, Eqs. (14)-(15).
    higher : numpy.ndarray
        Membership to the higher set, Eqs. (16)-(17).
    convention : str
        Convention used outside the universe.
    """

    value: FloatArray
    segment: IntArray
    lower: FloatArray
    higher: FloatArray
    convention: Convention

    @property
    def n_low(self) -> IntArray:
        """ID number ``n_l`` of the lower set, 1 (E) to 4 (B)."""
        return self.segment + 1

    @property
    def n_high(self) -> IntArray:
        """ID number ``n_h`` of the higher set, 2 (D) to 5 (A)."""
        return self.segment + 2

    @property
    def lower_label(self) -> str:
        """Label of the lower set (scalar memberships only)."""
        return SEVERITY_LABELS[int(self.segment)]

    @property
    def higher_label(self) -> str:
        """Label of the higher set (scalar memberships only)."""
        return SEVERITY_LABELS[int(self.segment) + 1]

    def degrees(self) -> FloatArray:
        """Full membership vector to E, D, C, B, A.

        Examples
        --------
        >>> from escs.parameters import DEFORMATION_UNIVERSE
        >>> memberships(0.57775, DEFORMATION_UNIVERSE).degrees().round(3).tolist()
        [0.0, 0.0, 1.0, 0.0, 0.0]
        """
        out = np.zeros((*self.value.shape, len(SEVERITY_LABELS)))
        segment = self.segment[..., np.newaxis]
        np.put_along_axis(out, segment, self.lower[..., np.newaxis], axis=-1)
        np.put_along_axis(out, segment + 1, self.higher[..., np.newaxis], axis=-1)
        return out


def memberships_unchecked(
    value: FloatArray, universe: FuzzyUniverse, saturate: bool
) -> tuple[IntArray, FloatArray, FloatArray]:
    """Inner kernel of :func:`memberships` (inputs trusted).

    Runs :func:`escs.kernel.formulas.membership` compiled, element by element.
    """
    from escs.kernel.compiled import elementwise, membership_arrays

    segment, lower, higher = elementwise(
        membership_arrays,
        (np.asarray(value, dtype=np.float64),),
        (universe.peaks, universe.spacing, saturate),
        (np.int64, np.float64, np.float64),
    )
    return segment, lower, higher


def memberships(
    value: npt.ArrayLike,
    universe: FuzzyUniverse,
    *,
    convention: Convention = "corrected",
) -> Membership:
    """Memberships of a feature to its two adjacent sets.

    Parameters
    ----------
    value : array_like
        Crisp feature value, finite and >= 0 (peak deformation [m] or
        pedestrian impact speed [m/s]).
    universe : FuzzyUniverse
        The feature's universe of discourse (Table 5).
    convention : {"corrected", "published"}, optional
        Saturate (``"corrected"``) or extrapolate (``"published"``) outside
        the universe.

    Returns
    -------
    Membership
        Segment, memberships to the lower and higher set.

    Raises
    ------
    ValueError
        If a value is negative or non-finite, or the convention is unknown.

    Notes
    -----
    Implements Eqs. (14)-(18) of [1]_, with the set centres equally spaced
    (fact 3).  The lower and higher memberships always sum to 1.

    Examples
    --------
    >>> from escs.parameters import PEDESTRIAN_SPEED_UNIVERSE as U
    >>> float(memberships(6.6332, U).lower)
    1.0
    >>> round(float(memberships(6.6332, U, convention="published").lower), 4)
    1.0162
    """
    convention = check_convention(convention)
    if not isinstance(universe, FuzzyUniverse):
        raise InputError(f"Invalid universe {shown(universe)}: must be a FuzzyUniverse instance.")
    crisp = check_positive("value", value, universe.unit, allow_zero=True)
    segment, lower, higher = memberships_unchecked(crisp, universe, convention == "corrected")
    return Membership(
        value=crisp, segment=segment, lower=lower, higher=higher, convention=convention
    )
