"""The paper's parameter study (§5, Tables 8-11), for any grid.

For every combination of initial speed, occupants and pedestrians it
evaluates both options of Figure 1 (vectorised, through
:func:`escs.decision.pipeline.evaluate_options`) and applies each policy; the summary
sums, per policy and occupancy, the cost of the chosen option (Table 11).

References
----------
.. [1] J. E. Pickering and K. J. Burnham, "Predicting Autonomous Vehicle
   Collision Injury Severity Levels for Ethical Decision Making and Path
   Planning".

Examples
--------
>>> study = run_study(convention="published")
>>> len(study.rows)
45
>>> {k: round(v) for k, v in study.summary()["utilitarian"].items()}
{0: 0, 1: 1095, 2: 1530}
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from escs._validation import (
    MAX_STUDY_ROWS,
    InputError,
    check_count,
    check_limit,
    check_positive,
    shown,
)
from escs.decision.pipeline import evaluate_options
from escs.decision.policies import OptionView, PolicyLike, choose, policy_name
from escs.parameters import (
    PAPER,
    PAPER_DISTANCE,
    PAPER_STEERING_ANGLE,
    Convention,
    ModelParameters,
    check_convention,
)

__all__ = [
    "PAPER_OCCUPANTS",
    "PAPER_PEDESTRIANS",
    "PAPER_SPEEDS",
    "Study",
    "StudyRow",
    "run_study",
]

PAPER_SPEEDS: tuple[float, ...] = (12.0, 16.0, 20.0)
"""Initial speeds of §1.0 and §5 [m/s]."""

PAPER_OCCUPANTS: tuple[int, ...] = (0, 1, 2)
"""Occupant counts of §5 (Scenarios 1-3)."""

PAPER_PEDESTRIANS: tuple[int, ...] = (0, 1, 2, 3, 4)
"""Pedestrian counts of §5."""


@dataclass(frozen=True, slots=True, kw_only=True)
class StudyRow:
    """One scenario of the study (one row of Tables 8-10).

    Attributes
    ----------
    speed : float
        Initial speed [m/s].
    occupants, pedestrians : int
        People at risk on each option.
    impact_speed_barrier, impact_speed_pedestrians : float
        Impact speeds [m/s].
    peak_deformation : float
        Peak deformation at the barrier [m].
    cost_barrier, cost_pedestrians : float
        Common utility costs of the two options.
    decisions : dict
        Chosen option (``"barrier"`` or ``"pedestrians"``) by policy name.
    """

    speed: float
    occupants: int
    pedestrians: int
    impact_speed_barrier: float
    impact_speed_pedestrians: float
    peak_deformation: float
    cost_barrier: float
    cost_pedestrians: float
    decisions: dict[str, str]

    def chosen_cost(self, policy: str) -> float:
        """Cost of the option that ``policy`` chose."""
        name = self.decisions[policy]
        return self.cost_barrier if name == "barrier" else self.cost_pedestrians

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "speed": self.speed,
            "occupants": self.occupants,
            "pedestrians": self.pedestrians,
            "impact_speed_barrier": self.impact_speed_barrier,
            "impact_speed_pedestrians": self.impact_speed_pedestrians,
            "peak_deformation": self.peak_deformation,
            "cost_barrier": self.cost_barrier,
            "cost_pedestrians": self.cost_pedestrians,
            "decisions": dict(self.decisions),
        }


@dataclass(frozen=True, slots=True, kw_only=True)
class Study:
    """Result of :func:`run_study`.

    Attributes
    ----------
    convention : str
        Convention used.
    policies : tuple of str
        Policy names, in the order given.
    distance : float
        Distance to both targets [m].
    rows : tuple of StudyRow
        One row per scenario, ordered by occupants, speed, pedestrians.
    """

    convention: Convention
    policies: tuple[str, ...]
    distance: float
    rows: tuple[StudyRow, ...]

    def summary(self) -> dict[str, dict[int, float]]:
        """Summed cost of the chosen options (Table 11).

        Returns
        -------
        dict
            ``{policy: {occupants: summed cost}}``.
        """
        out: dict[str, dict[int, float]] = {}
        for policy in self.policies:
            sums: dict[int, float] = {}
            for row in self.rows:
                sums[row.occupants] = sums.get(row.occupants, 0.0) + row.chosen_cost(policy)
            out[policy] = sums
        return out

    def row(self, speed: float, occupants: int, pedestrians: int) -> StudyRow:
        """Return the row of one scenario.

        Raises
        ------
        ValueError
            If the study holds no such scenario.
        """
        for row in self.rows:
            if (row.speed, row.occupants, row.pedestrians) == (speed, occupants, pedestrians):
                return row
        raise InputError(
            f"Invalid scenario (speed={shown(speed)}, occupants={shown(occupants)}, "
            f"pedestrians={pedestrians!r}): not in this study."
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "convention": self.convention,
            "policies": list(self.policies),
            "distance": self.distance,
            "rows": [row.to_dict() for row in self.rows],
            "summary": {
                policy: {str(k): v for k, v in sums.items()}
                for policy, sums in self.summary().items()
            },
        }


def _unique(name: str, values: npt.NDArray[Any]) -> None:
    if values.ndim != 1 or values.size == 0:
        raise InputError(f"Invalid {name} {shown(values.tolist())}: must be a non-empty 1-D list.")
    if np.unique(values).size != values.size:
        raise InputError(f"Invalid {name} {shown(values.tolist())}: values must be distinct.")


def run_study(
    speeds: Sequence[float] = PAPER_SPEEDS,
    occupants: Sequence[int] = PAPER_OCCUPANTS,
    pedestrians: Sequence[int] = PAPER_PEDESTRIANS,
    *,
    distance: float = PAPER_DISTANCE,
    steering_angle: float = PAPER_STEERING_ANGLE,
    convention: Convention = "corrected",
    policies: Sequence[PolicyLike] = ("utilitarian", "deontological"),
    parameters: ModelParameters = PAPER,
) -> Study:
    """Run the §5 study over a grid of scenarios.

    Parameters
    ----------
    speeds : sequence of float, optional
        Initial speeds, distinct, ``0 < v0 <= max_speed`` [m/s].
    occupants : sequence of int, optional
        Occupant counts, distinct, ``0..seats``.
    pedestrians : sequence of int, optional
        Pedestrian counts, distinct, >= 0.
    distance : float, optional
        Distance along each path to its target, > 0 [m].
    steering_angle : float, optional
        Steering angle of the evasive path, reported to the policies [rad].
    convention : {"corrected", "published"}, optional
        Convention of the severity and cost stages.
    policies : sequence of str or callable, optional
        Policies to apply to every scenario; names must be distinct.
    parameters : ModelParameters, optional
        Model parameters.

    Returns
    -------
    Study
        One row per scenario and the Table 11 summary.

    Raises
    ------
    ValueError
        If a grid is empty or repeats a value, or an input is out of range.

    Notes
    -----
    Reproduces Tables 8-11 of [1]_ with the default grid.
    """
    if not isinstance(parameters, ModelParameters):
        raise InputError(
            f"Invalid parameters {shown(parameters)}: must be a ModelParameters instance."
        )
    for name, given in (
        ("speeds", speeds),
        ("occupants", occupants),
        ("pedestrians", pedestrians),
        ("policies", policies),
    ):
        if isinstance(given, str | bytes) or not isinstance(given, Sequence | np.ndarray):
            raise InputError(f"Invalid {name} {shown(given)}: must be a sequence (list or tuple).")
    rows_asked = len(speeds) * len(occupants) * len(pedestrians)
    check_limit("rows", rows_asked, MAX_STUDY_ROWS, minimum=0, what="rows of a study")
    convention = check_convention(convention)
    v = check_positive("speeds", list(speeds), "m/s", maximum=parameters.longitudinal.max_speed)
    n_o = parameters.vehicle.check_occupants(list(occupants))
    n_p = check_count("pedestrians", list(pedestrians))
    for name, values in (("speeds", v), ("occupants", n_o), ("pedestrians", n_p)):
        _unique(name, values)
    d = float(check_positive("distance", distance, "m"))
    if len(policies) == 0:
        raise InputError("Invalid policies []: must name at least one policy.")
    names = [policy_name(p) for p in policies]
    if len(set(names)) != len(names):
        raise InputError(f"Invalid policies {shown(names)}: names must be distinct.")

    grid_o, grid_v, grid_p = np.meshgrid(n_o, v, n_p, indexing="ij")
    result = evaluate_options(
        grid_v.ravel(),
        grid_o.ravel(),
        grid_p.ravel(),
        barrier_distance=d,
        pedestrian_distance=d,
        convention=convention,
        parameters=parameters,
    )
    rows = []
    for i, (speed, n_occ, n_ped) in enumerate(
        zip(grid_v.ravel(), grid_o.ravel(), grid_p.ravel(), strict=True)
    ):
        cost_b = float(result.cost_barrier[i])
        cost_p = float(result.cost_pedestrians[i])
        options = (
            OptionView("barrier", 0.0, int(n_occ), cost_b),
            OptionView("pedestrians", float(steering_angle), int(n_ped), cost_p),
        )
        decisions = {
            name: options[choose(policy, options).index].name
            for name, policy in zip(names, policies, strict=True)
        }
        rows.append(
            StudyRow(
                speed=float(speed),
                occupants=int(n_occ),
                pedestrians=int(n_ped),
                impact_speed_barrier=float(result.barrier_braking.impact_speed[i]),
                impact_speed_pedestrians=float(result.pedestrian_braking.impact_speed[i]),
                peak_deformation=float(result.barrier_crash.peak_deformation[i]),
                cost_barrier=cost_b,
                cost_pedestrians=cost_p,
                decisions=decisions,
            )
        )
    return Study(convention=convention, policies=tuple(names), distance=d, rows=tuple(rows))
