"""Every printed value of the paper beside the computed one.

Builds the comparison behind ``escs reproduce``: the illustrative example
(§2.5's impact speed, §4.5's peak deformation, Eq. 24, Table 7), the crash
model (Tables 3-4), the study (Tables 8-10) and its summary (Table 11), each
row with its relative deviation, the tolerance it is held to and the facts
of :data:`escs.paper.published.FACTS` that explain it.  Decisions are listed
under both conventions.

Tolerances follow the paper's rounding and DESIGN.md: 0.2 % for the 16 and
20 m/s rows and the example, 0.3 % for the 12 m/s occupant rows (the
paper's own simulation stopped a few millimetres early, fact 12), half a
unit of the last printed digit for the per-unit discrepancies of Table 4.

Examples
--------
>>> rows = compare_tables_8_to_10("published")
>>> sorted({row.status for row in rows})
['explained', 'match']
>>> [row.printed for row in rows if row.status == "explained"]
[39.8117]
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Literal

from escs._validation import InputError
from escs.analysis.study import Study, run_study
from escs.decision.pipeline import Scenario, decide
from escs.model.cost import factorial_squared
from escs.model.crash import barrier_crash, collision_energy, discrepancy
from escs.model.dynamics import braking_outcome, path_length_to_x, path_position
from escs.paper.published import (
    EQ24_MEMBERSHIPS,
    EXAMPLE_IMPACT_SPEED,
    EXAMPLE_PEAK_DEFORMATION,
    FACTS,
    TABLE_2_FE,
    TABLE_3,
    TABLE_4,
    TABLE_5,
    TABLE_6,
    TABLE_7,
    TABLE_11,
    TABLES_8_TO_10,
)
from escs.parameters import (
    CONVENTIONS,
    PAPER,
    PAPER_DISTANCE,
    PAPER_STEERING_ANGLE,
    Convention,
    check_convention,
)

__all__ = [
    "Comparison",
    "DecisionRow",
    "Explanation",
    "Reproduction",
    "SteeredPath",
    "compare_crash_model",
    "compare_example",
    "compare_sets",
    "compare_table_11",
    "compare_tables_8_to_10",
    "decision_rows",
    "reproduce",
]

Status = Literal["match", "explained", "deviates"]

RTOL = 0.002
"""Relative tolerance for printed costs, speeds and deformations (DESIGN.md)."""

RTOL_12_OCCUPANTS = 0.003
"""Relative tolerance for the 12 m/s occupant rows (DESIGN.md, fact 12)."""

# Statements of the paper's text that its own tables contradict:
# (speed, occupants, pedestrians) -> (option the text says, fact).
TEXT_CLAIMS: dict[tuple[float, int, int], tuple[str, str]] = {
    (16.0, 1, 1): ("barrier", "8"),
    (16.0, 2, 2): ("barrier", "11"),
}


@dataclass(frozen=True, slots=True, kw_only=True)
class Explanation:
    """A check that a fact accounts for a printed value.

    Attributes
    ----------
    facts : tuple of str
        The facts that predict the printed value.
    claim : str
        What was checked, with the numbers.
    holds : bool
        Whether the check passed.
    """

    facts: tuple[str, ...]
    claim: str
    holds: bool


@dataclass(frozen=True, slots=True, kw_only=True)
class Comparison:
    """One printed value beside the computed one.

    Attributes
    ----------
    source : str
        Where the value is printed, e.g. ``"Table 9"``.
    quantity : str
        What it is, e.g. ``"cost_occupants"``.
    case : dict
        The scenario of the row (speed, occupants, pedestrians), if any.
    printed : float
        Value as printed (SI units).
    computed : float
        Value the model computes.
    rtol, atol : float
        Tolerance the row is held to.
    facts : tuple of str
        Facts of :data:`escs.paper.published.FACTS` that concern the row.
    convention : str or None
        Convention of the computed value; None where it does not matter.
    explanation : Explanation or None
        For a value outside tolerance, the check that a fact predicts it.
    """

    source: str
    quantity: str
    case: dict[str, float]
    printed: float
    computed: float
    rtol: float
    atol: float
    facts: tuple[str, ...]
    convention: Convention | None
    explanation: Explanation | None = None

    @property
    def deviation(self) -> float:
        """Relative deviation from the printed value.

        ``(computed - printed) / |printed|``; the absolute difference where
        the printed value is 0.
        """
        if self.printed == 0:
            return self.computed - self.printed
        return (self.computed - self.printed) / abs(self.printed)

    @property
    def within(self) -> bool:
        """Whether the computed value lies within the tolerance."""
        return _close(self.computed, self.printed, self.rtol, self.atol)

    @property
    def status(self) -> Status:
        """Match, explained (a fact's check holds) or deviates."""
        if self.within:
            return "match"
        if self.explanation is not None and self.explanation.holds:
            return "explained"
        return "deviates"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "source": self.source,
            "quantity": self.quantity,
            "case": self.case,
            "printed": self.printed,
            "computed": self.computed,
            "deviation": self.deviation,
            "rtol": self.rtol,
            "atol": self.atol,
            "status": self.status,
            "facts": list(self.facts),
            "explanation": None
            if self.explanation is None
            else {
                "facts": list(self.explanation.facts),
                "claim": self.explanation.claim,
                "holds": self.explanation.holds,
            },
            "convention": self.convention,
        }


def _close(value: float, reference: float, rtol: float, atol: float) -> bool:
    return bool(abs(value - reference) <= atol + rtol * abs(reference))


def _by_convention(
    printed: float, published: float, facts: tuple[str, ...], rtol: float
) -> Explanation:
    """Check that the print follows the published convention."""
    return Explanation(
        facts=facts,
        claim=f"the published convention gives {published:.6g} for the printed {printed:.6g}",
        holds=_close(published, printed, rtol, 0.0),
    )


def _example_decision(convention: Convention) -> Any:
    return decide(Scenario(speed=20.0, occupants=2, pedestrians=2, convention=convention))


def compare_example(convention: Convention = "published") -> list[Comparison]:
    """Compare the example of §2.5 and §4.5 (Eq. 24, Table 7).

    Parameters
    ----------
    convention : {"corrected", "published"}, optional
        Convention of the costs.

    Returns
    -------
    list of Comparison
        Impact speed, peak deformation, the four Eq. (24) memberships and
        the two Table 7 costs.
    """
    convention = check_convention(convention)
    decision = _example_decision(convention)
    barrier, walkers = decision.option("barrier"), decision.option("pedestrians")
    published_barrier = _example_decision("published").option("barrier").cost
    case = {"speed": 20.0, "occupants": 2, "pedestrians": 2}

    def row(
        source: str,
        quantity: str,
        printed: float,
        computed: float,
        facts: tuple[str, ...] = (),
        explanation: Explanation | None = None,
    ) -> Comparison:
        return Comparison(
            source=source,
            quantity=quantity,
            case=case,
            printed=printed,
            computed=computed,
            rtol=RTOL,
            atol=0.0,
            facts=facts,
            convention=convention,
            explanation=explanation,
        )

    (mu_dc, mu_db), (mu_pc, mu_pb) = EQ24_MEMBERSHIPS
    return [
        row("§2.5", "impact_speed", EXAMPLE_IMPACT_SPEED, barrier.impact_speed, ("1",)),
        row(
            "§4.5",
            "peak_deformation",
            EXAMPLE_PEAK_DEFORMATION,
            float(barrier.peak_deformation or 0.0),
            ("2",),
        ),
        row("Eq. 24", "membership_deformation_C", mu_dc, barrier.memberships["C"], ("3", "12")),
        row("Eq. 24", "membership_deformation_B", mu_db, barrier.memberships["B"], ("3", "12")),
        row("Eq. 24", "membership_pedestrian_C", mu_pc, walkers.memberships["C"], ("3",)),
        row("Eq. 24", "membership_pedestrian_B", mu_pb, walkers.memberships["B"], ("3",)),
        row(
            "Table 7",
            "cost_barrier",
            TABLE_7["barrier"],
            barrier.cost,
            ("5",),
            _by_convention(TABLE_7["barrier"], published_barrier, ("5",), RTOL),
        ),
        row("Table 7", "cost_pedestrians", TABLE_7["pedestrians"], walkers.cost),
    ]


def compare_crash_model() -> list[Comparison]:
    """Compare the crash model with Tables 3 and 4.

    Returns
    -------
    list of Comparison
        Convention-independent rows.
    """
    fe = TABLE_2_FE
    crash = barrier_crash(fe["impact_speed"], fe["mass"], crash=PAPER.crash)
    computed = {
        "peak_deformation": float(crash.peak_deformation),
        "energy_with_failure_point": float(crash.energy_with_failure_point),
        "energy_without_failure_point": float(crash.energy_without_failure_point),
        "duration": float(crash.time_to_peak),
    }
    printed_lpm = {row.quantity: row.lpm for row in TABLE_4}
    sampled = math.ceil(computed["duration"] * 1e3 - 1e-9) / 1e3
    explanations = {
        "duration": Explanation(
            facts=("10",),
            claim=f"the next 1 ms sample after the computed peak {computed['duration']:.5f} s "
            f"is {sampled:.4f} s",
            holds=_close(sampled, printed_lpm["duration"], 0.0, 1e-12),
        )
    }
    rows = []
    for printed in TABLE_4:
        facts = {"duration": ("10",), "energy_with_failure_point": ("7",)}.get(
            printed.quantity, ("2",)
        )
        value = computed[printed.quantity]
        rows.append(
            Comparison(
                source="Table 4",
                quantity=printed.quantity,
                case={},
                printed=printed.lpm,
                computed=value,
                rtol=RTOL,
                atol=0.0,
                facts=facts,
                convention=None,
                explanation=explanations.get(printed.quantity),
            )
        )
        from_printed = abs(float(discrepancy(printed.fe, printed.lpm)))
        rows.append(
            Comparison(
                source="Table 4",
                quantity=f"discrepancy_{printed.quantity}",
                case={},
                printed=printed.discrepancy,
                computed=abs(float(discrepancy(printed.fe, value))),
                rtol=0.0,
                atol=5e-4,
                facts=facts,
                convention=None,
                explanation=Explanation(
                    facts=facts,
                    claim=f"Eq. 8 with the printed LPM value {printed.lpm:.4g} gives "
                    f"{from_printed:.4f}",
                    holds=_close(from_printed, printed.discrepancy, 0.0, 5e-5),
                ),
            )
        )
    delta = crash.peak_deformation
    tenfold = float(
        collision_energy(
            delta, crash=replace(PAPER.crash, failure_point=10 * TABLE_3["failure_point"])
        )
    )
    as_printed = float(
        collision_energy(delta, crash=replace(PAPER.crash, failure_point=TABLE_3["failure_point"]))
    )
    rows.append(
        Comparison(
            source="Table 3",
            quantity="failure_point",
            case={},
            printed=TABLE_3["failure_point"],
            computed=PAPER.crash.failure_point,
            rtol=RTOL,
            atol=0.0,
            facts=("7",),
            convention=None,
            explanation=Explanation(
                facts=("7",),
                claim=f"with 10 x the printed value the energy is {tenfold / 1e3:.2f} kJ "
                f"(Table 4: {printed_lpm['energy_with_failure_point'] / 1e3:.1f} kJ); with the "
                f"printed value {as_printed / 1e3:.2f} kJ",
                holds=_close(tenfold, printed_lpm["energy_with_failure_point"], RTOL, 0.0)
                and not _close(as_printed, printed_lpm["energy_with_failure_point"], RTOL, 0.0),
            ),
        )
    )
    rows.append(
        Comparison(
            source="Table 3",
            quantity="stiffness",
            case={},
            printed=TABLE_3["stiffness"],
            computed=PAPER.crash.stiffness,
            rtol=0.0,
            atol=0.0,
            facts=(),
            convention=None,
        )
    )
    return rows


def compare_sets() -> list[Comparison]:
    """Compare Tables 5 and 6 with the model's sets and weights.

    Returns
    -------
    list of Comparison
        Convention-independent rows; exact matches are expected.
    """
    universes = {
        "deformation": PAPER.deformation_universe,
        "pedestrian_speed": PAPER.pedestrian_universe,
    }
    rows = [
        Comparison(
            source="Table 5",
            quantity=key,
            case={},
            printed=value,
            computed=float(getattr(universes[key.rsplit("_", 1)[0]], key.rsplit("_", 1)[1])),
            rtol=0.0,
            atol=0.0,
            facts=("3",),
            convention=None,
        )
        for key, value in TABLE_5.items()
    ]
    weights = factorial_squared(range(1, 6))
    rows += [
        Comparison(
            source="Table 6",
            quantity=f"weight_n{n}",
            case={},
            printed=float(printed),
            computed=float(weights[n - 1]),
            rtol=0.0,
            atol=0.0,
            facts=(),
            convention=None,
        )
        for n, printed in enumerate(TABLE_6, start=1)
    ]
    return rows


def _row_facts(speed: float, people: int, occupant_side: bool, misprint: bool) -> tuple[str, ...]:
    """Facts that concern a row of Tables 8-10 (tags only)."""
    if people == 0:
        return ("9",)
    facts: list[str] = []
    if speed == 12.0:
        facts.append("4")
    if occupant_side and speed == 20.0:
        facts.append("5")
    if misprint:
        facts.append("6")
    if occupant_side:
        facts.append("12")
    return tuple(facts)


def _studies(
    convention: Convention, study: Study | None, published: Study | None
) -> tuple[Convention, Study, Study]:
    """The convention checked, its study, and the published one."""
    convention = check_convention(convention)
    study = study or run_study(convention=convention)
    published = published or (
        study if convention == "published" else run_study(convention="published")
    )
    return convention, study, published


def compare_tables_8_to_10(
    convention: Convention = "published",
    *,
    study: Study | None = None,
    published: Study | None = None,
) -> list[Comparison]:
    """Compare the 45 rows of Tables 8-10, both costs of each.

    Parameters
    ----------
    convention : {"corrected", "published"}, optional
        Convention of the costs.
    study : Study, optional
        A study of the paper's grid under ``convention``, to reuse.
    published : Study, optional
        The same under ``"published"``, to check the facts against.

    Returns
    -------
    list of Comparison
        90 rows: pedestrians' and occupants' cost of each scenario.
    """
    convention, study, published = _studies(convention, study, published)
    one_pedestrian = {
        (r.table, r.speed): r.cost_pedestrians for r in TABLES_8_TO_10 if r.pedestrians == 1
    }
    rows = []
    for printed in TABLES_8_TO_10:
        computed = study.row(printed.speed, printed.occupants, printed.pedestrians)
        reference = published.row(printed.speed, printed.occupants, printed.pedestrians)
        case = {
            "speed": printed.speed,
            "occupants": printed.occupants,
            "pedestrians": printed.pedestrians,
        }
        misprint = (printed.table, printed.speed, printed.pedestrians) == (8, 16.0, 3)
        for quantity, value, people, occupant_side in (
            ("cost_pedestrians", printed.cost_pedestrians, printed.pedestrians, False),
            ("cost_occupants", printed.cost_occupants, printed.occupants, True),
        ):
            rtol = RTOL_12_OCCUPANTS if occupant_side and printed.speed == 12.0 else RTOL
            facts = _row_facts(
                printed.speed, people, occupant_side, misprint and not occupant_side
            )
            mine = computed.cost_barrier if occupant_side else computed.cost_pedestrians
            theirs = reference.cost_barrier if occupant_side else reference.cost_pedestrians
            if misprint and not occupant_side:
                linear = printed.pedestrians * one_pedestrian[(printed.table, printed.speed)]
                explanation = Explanation(
                    facts=("6",),
                    claim=f"{printed.pedestrians} x the printed one-pedestrian cost is "
                    f"{linear:.4f}, and the model gives {mine:.4f}",
                    holds=_close(mine, linear, rtol, 0.0) and not _close(linear, value, rtol, 0.0),
                )
            else:
                explanation = _by_convention(
                    value, theirs, tuple(f for f in facts if f in ("4", "5")) or facts, rtol
                )
            rows.append(
                Comparison(
                    source=f"Table {printed.table}",
                    quantity=quantity,
                    case=case,
                    printed=value,
                    computed=mine,
                    rtol=rtol,
                    atol=0.0,
                    facts=facts,
                    convention=convention,
                    explanation=explanation if convention == "corrected" or misprint else None,
                )
            )
    return rows


def compare_table_11(
    convention: Convention = "published",
    *,
    study: Study | None = None,
    published: Study | None = None,
) -> list[Comparison]:
    """Compare Table 11's summed costs by policy and occupancy.

    Parameters
    ----------
    convention : {"corrected", "published"}, optional
        Convention of the costs.
    study : Study, optional
        A study of the paper's grid under ``convention``, to reuse.
    published : Study, optional
        The same under ``"published"``, to check the facts against.

    Returns
    -------
    list of Comparison
        Six rows: two policies by three occupancies.
    """
    convention, study, published = _studies(convention, study, published)
    summary, reference = study.summary(), published.summary()
    rows = []
    for policy, sums in TABLE_11.items():
        for occupants, printed in sums.items():
            facts = ("4", "5") if occupants else ("9",)
            rows.append(
                Comparison(
                    source="Table 11",
                    quantity=f"summed_cost_{policy}",
                    case={"occupants": occupants},
                    printed=printed,
                    computed=summary[policy][occupants],
                    rtol=RTOL,
                    atol=0.0,
                    facts=facts,
                    convention=convention,
                    explanation=_by_convention(printed, reference[policy][occupants], facts, RTOL)
                    if convention == "corrected"
                    else None,
                )
            )
    return rows


@dataclass(frozen=True, slots=True, kw_only=True)
class DecisionRow:
    """Decisions for one scenario of the study under both conventions.

    Attributes
    ----------
    speed : float
        Initial speed [m/s].
    occupants, pedestrians : int
        People at risk.
    decisions : dict
        ``{convention: {policy: option}}``.
    text_claim : str or None
        The option the paper's text names for this scenario where its tables
        disagree, else None.
    facts : tuple of str
        Facts concerning the row.
    """

    speed: float
    occupants: int
    pedestrians: int
    decisions: dict[str, dict[str, str]]
    text_claim: str | None
    facts: tuple[str, ...]

    @property
    def conventions_agree(self) -> bool:
        """Whether both conventions make the same utilitarian choice."""
        return len({d["utilitarian"] for d in self.decisions.values()}) == 1

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "speed": self.speed,
            "occupants": self.occupants,
            "pedestrians": self.pedestrians,
            "decisions": self.decisions,
            "conventions_agree": self.conventions_agree,
            "text_claim": self.text_claim,
            "facts": list(self.facts),
        }


def decision_rows(studies: dict[Convention, Study]) -> list[DecisionRow]:
    """Decisions of every scenario under each convention's study.

    Parameters
    ----------
    studies : dict
        A study per convention, over the same grid.

    Returns
    -------
    list of DecisionRow
        One row per scenario.
    """
    first = next(iter(studies.values()))
    rows = []
    for base in first.rows:
        key = (base.speed, base.occupants, base.pedestrians)
        decisions: dict[str, dict[str, str]] = {
            convention: dict(study.row(*key).decisions) for convention, study in studies.items()
        }
        claim = TEXT_CLAIMS.get(key)
        facts: list[str] = []
        if claim is not None:
            facts.append(claim[1])
        if len({d["utilitarian"] for d in decisions.values()}) > 1:
            facts.append("5" if base.speed == 20.0 else "4")
        rows.append(
            DecisionRow(
                speed=base.speed,
                occupants=base.occupants,
                pedestrians=base.pedestrians,
                decisions=decisions,
                text_claim=None if claim is None else claim[0],
                facts=tuple(facts),
            )
        )
    return rows


@dataclass(frozen=True, slots=True, kw_only=True)
class Reproduction:
    """The whole reproduction of the paper.

    Attributes
    ----------
    conventions : tuple of str
        Conventions compared.
    comparisons : tuple of Comparison
        Every printed value beside the computed one.
    studies : dict
        The §5 study under each convention.
    decisions : tuple of DecisionRow
        Decisions of every scenario under each convention.
    steered_path : SteeredPath
        Geometry of the evasive path beyond the paper (x-distance model).
    """

    conventions: tuple[Convention, ...]
    comparisons: tuple[Comparison, ...]
    studies: dict[Convention, Study]
    decisions: tuple[DecisionRow, ...]
    steered_path: SteeredPath

    def select(self, source_prefix: str, convention: Convention | None = None) -> list[Comparison]:
        """Comparisons whose source starts with ``source_prefix``."""
        return [
            c
            for c in self.comparisons
            if c.source.startswith(source_prefix)
            and (convention is None or c.convention in (None, convention))
        ]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "conventions": list(self.conventions),
            "comparisons": [c.to_dict() for c in self.comparisons],
            "summary": {
                convention: {
                    policy: {str(k): v for k, v in sums.items()}
                    for policy, sums in study.summary().items()
                }
                for convention, study in self.studies.items()
            },
            "decisions": [row.to_dict() for row in self.decisions],
            "steered_path": self.steered_path.to_dict(),
            "facts": dict(FACTS),
        }


@dataclass(frozen=True, slots=True, kw_only=True)
class SteeredPath:
    """The evasive path of §2.5 measured to x = 10 m.

    Attributes
    ----------
    steering_angle : float
        Steering angle [rad].
    x : float
        Longitudinal distance to the target [m].
    path_length : float
        Arc length to reach ``x`` [m].
    y : float
        Lateral position there [m].
    impact_speed : float
        Impact speed after ``path_length`` [m/s].
    impact_speed_along_path : float
        Impact speed after ``x`` of arc, as the paper assumes [m/s].
    """

    steering_angle: float
    x: float
    path_length: float
    y: float
    impact_speed: float
    impact_speed_along_path: float

    def to_dict(self) -> dict[str, float]:
        """JSON-ready dictionary."""
        return {name: getattr(self, name) for name in self.__slots__}


def _steered_path() -> SteeredPath:
    """The evasive path measured to x = 10 m (fact 1)."""
    arc = float(path_length_to_x(PAPER_DISTANCE, PAPER_STEERING_ANGLE))
    return SteeredPath(
        steering_angle=PAPER_STEERING_ANGLE,
        x=PAPER_DISTANCE,
        path_length=arc,
        y=float(path_position(arc, PAPER_STEERING_ANGLE).y),
        impact_speed=float(braking_outcome(20.0, arc).impact_speed),
        impact_speed_along_path=float(braking_outcome(20.0, PAPER_DISTANCE).impact_speed),
    )


def reproduce(conventions: tuple[Convention, ...] = CONVENTIONS) -> Reproduction:
    """Compare every printed value of the paper with the model.

    Parameters
    ----------
    conventions : tuple of str, optional
        Conventions to compute; both by default.

    Returns
    -------
    Reproduction
        Comparisons, studies and decisions.

    Raises
    ------
    ValueError
        If a convention is unknown or none is given.

    Examples
    --------
    >>> result = reproduce(("published",))
    >>> sum(c.status == "deviates" for c in result.comparisons)
    0
    """
    if len(conventions) == 0:
        raise InputError("Invalid conventions (): must name at least one convention.")
    checked = tuple(dict.fromkeys(check_convention(c) for c in conventions))
    studies = {c: run_study(convention=c) for c in CONVENTIONS}
    comparisons: list[Comparison] = []
    for convention in checked:
        comparisons += compare_example(convention)
    comparisons += compare_crash_model()
    comparisons += compare_sets()
    for convention in checked:
        comparisons += compare_tables_8_to_10(
            convention, study=studies[convention], published=studies["published"]
        )
        comparisons += compare_table_11(
            convention, study=studies[convention], published=studies["published"]
        )
    return Reproduction(
        conventions=checked,
        comparisons=tuple(comparisons),
        studies={c: studies[c] for c in checked},
        decisions=tuple(decision_rows(studies)),
        steered_path=_steered_path(),
    )
