"""Probabilistic severity: published fatality risk curves.

A second severity model beside the paper's fuzzy cost: each person at risk
dies with a probability given by a published risk curve, and an option's
cost is the expected number of fatalities.

* Pedestrians — Rosén & Sander (2009) [1]_: logistic regression of adult
  pedestrian fatality on car impact speed, fitted to the German in-depth
  accident study GIDAS, ``P = 1 / (1 + exp(6.9 - 0.090 v))`` with ``v`` in
  km/h.  Their abstract's check: the risk at 50 km/h is more than twice
  that at 40 km/h and more than five times that at 30 km/h.
* Occupants — Joksch (1993) [2]_: driver fatality risk against the crash's
  velocity change, ``P = (delta_v / 71 mph)**4`` (71 mph = 31.74 m/s),
  capped at 1.  For a full-frontal rigid-barrier impact ``delta_v`` is the
  impact speed times ``1 + e`` for a coefficient of restitution ``e``
  (0 by default; Table 2's rebound energy is 5 % of the main energy).

References
----------
.. [1] E. Rosén and U. Sander, "Pedestrian fatality risk as a function of
   car impact speed", Accident Analysis & Prevention 41(3), 536-542, 2009.
.. [2] H. C. Joksch, "Velocity change and fatality risk in a crash — a rule
   of thumb", Accident Analysis & Prevention 25(1), 103-104, 1993.

Examples
--------
>>> round(float(pedestrian_fatality_risk(50 / 3.6)), 3)
0.083
>>> round(float(occupant_fatality_risk(31.74 / 2)), 4)
0.0625
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from escs._validation import check_positive
from escs.kernel.formulas import (
    JOKSCH_REFERENCE_SPEED,
    ROSEN_SANDER_INTERCEPT,
    ROSEN_SANDER_SLOPE_KMH,
)

__all__ = [
    "JOKSCH_REFERENCE_SPEED",
    "ROSEN_SANDER_INTERCEPT",
    "ROSEN_SANDER_SLOPE_KMH",
    "occupant_fatality_risk",
    "pedestrian_fatality_risk",
]

FloatArray = npt.NDArray[np.float64]


def pedestrian_fatality_risk(impact_speed: npt.ArrayLike) -> FloatArray:
    """Pedestrian fatality probability (Rosén & Sander).

    Parameters
    ----------
    impact_speed : array_like
        Car impact speed, >= 0 [m/s].

    Returns
    -------
    numpy.ndarray
        Fatality probability in (0, 1); exactly 0 at zero speed (no impact).

    Raises
    ------
    ValueError
        If a speed is negative or non-finite.
    """
    v = check_positive("impact_speed", impact_speed, "m/s", allow_zero=True)
    from escs.kernel.compiled import elementwise, pedestrian_risk_arrays

    return elementwise(pedestrian_risk_arrays, (v,), (), (np.float64,))[0]


def occupant_fatality_risk(
    delta_v: npt.ArrayLike, *, reference_speed: float = JOKSCH_REFERENCE_SPEED
) -> FloatArray:
    """Occupant fatality probability from delta-v (Joksch).

    Parameters
    ----------
    delta_v : array_like
        Velocity change of the crash, >= 0 [m/s].
    reference_speed : float, optional
        Velocity change of certain death [m/s].

    Returns
    -------
    numpy.ndarray
        ``min((delta_v / reference_speed)**4, 1)``.

    Raises
    ------
    ValueError
        If a velocity change is negative or non-finite.
    """
    dv = check_positive("delta_v", delta_v, "m/s", allow_zero=True)
    reference = float(check_positive("reference_speed", reference_speed, "m/s"))
    from escs.kernel.compiled import elementwise, occupant_risk_arrays

    return elementwise(occupant_risk_arrays, (dv,), (reference,), (np.float64,))[0]
