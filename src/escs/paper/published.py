"""Values printed in the paper, for side-by-side comparison only.

Nothing in the model reads this module: these numbers are what the
computed values are compared against (:mod:`escs.analysis.reproduction`, the tests
and ``escs reproduce``).  Each constant names its table and section of
[1]_.  Known misprints are kept as printed and listed in :data:`FACTS`.

References
----------
.. [1] J. E. Pickering and K. J. Burnham, "Predicting Autonomous Vehicle
   Collision Injury Severity Levels for Ethical Decision Making and Path
   Planning".
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Final

__all__ = [
    "EQ24_MEMBERSHIPS",
    "EXAMPLE_IMPACT_SPEED",
    "EXAMPLE_PEAK_DEFORMATION",
    "FACTS",
    "TABLES_8_TO_10",
    "TABLE_2_FE",
    "TABLE_3",
    "TABLE_4",
    "TABLE_5",
    "TABLE_6",
    "TABLE_7",
    "TABLE_11",
    "CostRow",
    "Table4Row",
]

FACTS: Final = MappingProxyType(
    {
        "1": "Braking is a constant 5 m/s^2 (the requested force always exceeds the "
        "limit): v = sqrt(v0^2 - 2*5*d); d is the distance along the path.",
        "2": "Peak deformation is v*sqrt(m/k): 0.5843 m for Table 4, 0.6870 m for §4.5.",
        "3": "Set centres are equally spaced; the paper's '(A - E)/2' means (A + E)/2.",
        "4": "Outside the universe the printed costs extrapolate linearly (12 m/s: "
        "0.9514 per pedestrian, below the minimum weight 1).",
        "5": "Deformation costs on the C-B segment are printed with the two memberships "
        "exchanged (Table 7's 390.2, Table 9's 264.38, Table 10's 390.205); Eqs. 14-23 "
        "give 834.19 and 347.98.",
        "6": "Table 8, 3 pedestrians at 16 m/s: 39.8117 is a misprint of 40.2175 (= 3 x 13.4058).",
        "7": "Table 3's failure point 1.410 kN does not reproduce Table 4's 160.9 kJ; "
        "14.10 kN does.",
        "8": "§5.2 says the barrier is cheaper at 16 m/s with one occupant, but Table 9 "
        "(13.41 < 16.03) and Table 11 (1096) choose the single pedestrian.",
        "9": "Ties and empty targets: zero people cost 0; a tie keeps the vehicle on course.",
        "10": "Table 4's LPM duration 0.0590 s is not (pi/2)*sqrt(m/k) = 0.0587 s; it is "
        "the next 1 ms sample after the peak, as a fixed-step simulation would report it; "
        "its discrepancy 0.1303 follows from 0.0590.",
        "11": "§5.3 says two occupants at 16 m/s choose the barrier for more than one "
        "pedestrian, but Table 10 (26.81 < 37.96) and Table 11 (1531) choose two "
        "pedestrians.",
        "12": "The printed occupant costs imply impact distances of 9.997-10.009 m instead "
        "of 10 m (the paper's simulation located the event a few millimetres off; Eq. 24's "
        "0.2946 likewise implies 0.68696 m): printed and computed costs differ by up to "
        "0.14 % at 16-20 m/s and 0.23 % at 12 m/s, where the extrapolated cost is most "
        "sensitive.",
    }
)
"""Facts re-derived from the paper (1-9 from DESIGN.md, 10-12 found here)."""

EXAMPLE_IMPACT_SPEED: Final = 17.32
"""§2.5: impact speed from 20 m/s over 10 m [m/s]."""

EXAMPLE_PEAK_DEFORMATION: Final = 0.687
"""§4.5: peak deformation at 17.32 m/s, 1407 kg [m]."""

EQ24_MEMBERSHIPS: Final = ((0.2946, 0.7054), (0.6255, 0.3745))
"""Eq. (24): memberships to C and B of the deformation (row 1) and the
pedestrian impact speed (row 2)."""

TABLE_5: Final = MappingProxyType(
    {
        "deformation_lower": 0.2681,
        "deformation_upper": 0.8874,
        "pedestrian_speed_lower": 6.7056,
        "pedestrian_speed_upper": 24.5872,
    }
)
"""Table 5: the ends of the two universes, E and A [m], [m/s]."""

TABLE_6: Final = (1, 4, 36, 576, 14400)
"""Table 6: factorial-squared weights of n = 1..5."""

TABLE_7: Final = MappingProxyType({"barrier": 390.2, "pedestrians": 476.4})
"""Table 7: costs of the §4.5 example (two occupants, two pedestrians, 20 m/s)."""

TABLE_2_FE: Final = MappingProxyType(
    {
        "mass": 1247.0,
        "impact_speed": 15.6464,
        "post_test_deformation": 0.5201,
        "peak_deformation": 0.5625,
        "designed_deformation": 0.5900,
        "peak_acceleration_g": 55.04,
        "energy_main": 149.1e3,
        "energy_rebound": 7.560e3,
        "energy": 141.5e3,
        "duration": 0.0522,
    }
)
"""Table 2, FE model column (SI units; acceleration in g)."""

TABLE_3: Final = MappingProxyType(
    {"stiffness": 894.3e3, "failure_point": 1.410e3, "area": 149.2e3}
)
"""Table 3: fitted stiffness [N/m], failure point as printed [N] (fact 7), area [J]."""


@dataclass(frozen=True, slots=True)
class Table4Row:
    """One row of Table 4 (SI units)."""

    quantity: str
    fe: float
    lpm: float
    discrepancy: float


TABLE_4: Final = (
    Table4Row("peak_deformation", 0.5625, 0.5842, 0.0386),
    Table4Row("energy_with_failure_point", 149.1e3, 160.9e3, 0.0791),
    Table4Row("energy_without_failure_point", 149.1e3, 152.6e3, 0.0235),
    Table4Row("duration", 0.0522, 0.0590, 0.1303),
)
"""Table 4: FE model, lumped-parameter model and |discrepancy| (Eq. 8)."""


@dataclass(frozen=True, slots=True)
class CostRow:
    """One row of Tables 8-10."""

    table: int
    pedestrians: int
    occupants: int
    speed: float
    cost_pedestrians: float
    cost_occupants: float


# (table, pedestrians, occupants, initial speed [m/s], cost pedestrians, cost occupants),
# copied row by row from Tables 8, 9 and 10 of the paper.
TABLES_8_TO_10: Final = (
    CostRow(8, 0, 0, 12.0, 0.0, 0.0),
    CostRow(8, 1, 0, 12.0, 0.9514, 0.0),
    CostRow(8, 2, 0, 12.0, 1.9029, 0.0),
    CostRow(8, 3, 0, 12.0, 2.8543, 0.0),
    CostRow(8, 4, 0, 12.0, 3.8058, 0.0),
    CostRow(8, 0, 0, 16.0, 0.0, 0.0),
    CostRow(8, 1, 0, 16.0, 13.4058, 0.0),
    CostRow(8, 2, 0, 16.0, 26.8117, 0.0),
    CostRow(8, 3, 0, 16.0, 39.8117, 0.0),  # misprint, fact 6
    CostRow(8, 4, 0, 16.0, 53.6234, 0.0),
    CostRow(8, 0, 0, 20.0, 0.0, 0.0),
    CostRow(8, 1, 0, 20.0, 238.2231, 0.0),
    CostRow(8, 2, 0, 20.0, 476.4463, 0.0),
    CostRow(8, 3, 0, 20.0, 714.6694, 0.0),
    CostRow(8, 4, 0, 20.0, 952.8926, 0.0),
    CostRow(9, 0, 1, 12.0, 0.0, 0.7579),
    CostRow(9, 1, 1, 12.0, 0.9514, 0.7579),
    CostRow(9, 2, 1, 12.0, 1.9029, 0.7579),
    CostRow(9, 3, 1, 12.0, 2.8543, 0.7579),
    CostRow(9, 4, 1, 12.0, 3.8058, 0.7579),
    CostRow(9, 0, 1, 16.0, 0.0, 16.028),
    CostRow(9, 1, 1, 16.0, 13.4058, 16.028),
    CostRow(9, 2, 1, 16.0, 26.8117, 16.028),
    CostRow(9, 3, 1, 16.0, 40.2175, 16.028),
    CostRow(9, 4, 1, 16.0, 53.6234, 16.028),
    CostRow(9, 0, 1, 20.0, 0.0, 264.3827),
    CostRow(9, 1, 1, 20.0, 238.2231, 264.3827),
    CostRow(9, 2, 1, 20.0, 476.4463, 264.3827),
    CostRow(9, 3, 1, 20.0, 714.6694, 264.3827),
    CostRow(9, 4, 1, 20.0, 952.8926, 264.3827),
    CostRow(10, 0, 2, 12.0, 0.0, 1.8092),
    CostRow(10, 1, 2, 12.0, 0.9514, 1.8092),
    CostRow(10, 2, 2, 12.0, 1.9029, 1.8092),
    CostRow(10, 3, 2, 12.0, 2.8543, 1.8092),
    CostRow(10, 4, 2, 12.0, 3.8058, 1.8092),
    CostRow(10, 0, 2, 16.0, 0.0, 37.9579),
    CostRow(10, 1, 2, 16.0, 13.4058, 37.9579),
    CostRow(10, 2, 2, 16.0, 26.8117, 37.9579),
    CostRow(10, 3, 2, 16.0, 40.2175, 37.9579),
    CostRow(10, 4, 2, 16.0, 53.6234, 37.9579),
    CostRow(10, 0, 2, 20.0, 0.0, 390.205),
    CostRow(10, 1, 2, 20.0, 238.2231, 390.205),
    CostRow(10, 2, 2, 20.0, 476.4463, 390.205),
    CostRow(10, 3, 2, 20.0, 714.6694, 390.205),
    CostRow(10, 4, 2, 20.0, 952.8926, 390.205),
)
"""Tables 8 (0 occupants), 9 (1) and 10 (2), as printed, 45 rows."""

TABLE_11: Final = MappingProxyType(
    {
        "utilitarian": MappingProxyType({0: 0.0, 1: 1096.0, 2: 1531.0}),
        "deontological": MappingProxyType({0: 0.0, 1: 1406.0, 2: 2150.0}),
    }
)
"""Table 11: summed cost of the chosen options by policy and occupants."""
