"""Outer-layer tables, rendered as text, CSV, JSON and HTML.

One :class:`Table` holds raw values with a format per column; the CLI prints
it as aligned text, the report as HTML, and both write it as CSV and JSON,
so every view of a result shows the same numbers.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

from escs._validation import printable
from escs.decision.pipeline import Decision
from escs.decision.stages import stage_name
from escs.parameters import CONVENTIONS

if TYPE_CHECKING:  # only named here: escs decide need not import the studies
    from escs.analysis.crashtest import CrashTestFit
    from escs.analysis.reproduction import Comparison, Reproduction
    from escs.analysis.study import Study

__all__ = [
    "COST_HEADERS",
    "Column",
    "Table",
    "comparison_table",
    "cost_table",
    "decision_table",
    "decisions_table",
    "fit_tables",
    "reproduction_tables",
    "study_table",
    "summary_table",
]


@dataclass(frozen=True, slots=True)
class Column:
    """One column: machine key, human label, format and alignment."""

    key: str
    label: str
    format: str = ""
    align: Literal["left", "right"] = "left"
    in_text: bool = True  # False: only in HTML, CSV and JSON (too wide for a terminal)


@dataclass(frozen=True, slots=True)
class Table:
    """A titled table of raw values.

    Attributes
    ----------
    name : str
        File stem, e.g. ``"tables-8-10-published"``.
    title : str
        Caption.
    columns : tuple of Column
        Column definitions.
    rows : tuple of tuple
        Raw values, one tuple per row.
    note : str
        Text printed under the table.
    """

    name: str
    title: str
    columns: tuple[Column, ...]
    rows: tuple[tuple[Any, ...], ...]
    note: str = ""

    def formatted(self) -> list[list[str]]:
        """Rows as display strings."""
        return [
            [
                _format(value, column.format)
                for value, column in zip(row, self.columns, strict=True)
            ]
            for row in self.rows
        ]

    def records(self) -> list[dict[str, Any]]:
        """Rows as dictionaries of raw, JSON-ready values."""
        return [
            {c.key: _plain(v) for c, v in zip(self.columns, row, strict=True)} for row in self.rows
        ]

    def to_dict(self) -> dict[str, Any]:
        """Title, columns and records, for JSON."""
        return {
            "name": self.name,
            "title": self.title,
            "columns": [{"key": c.key, "label": c.label} for c in self.columns],
            "rows": self.records(),
            "note": self.note,
        }

    def csv(self) -> str:
        """The table as CSV text with raw values (full precision)."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow([c.key for c in self.columns])
        for row in self.rows:
            writer.writerow([_csv_cell(v) for v in row])
        return buffer.getvalue()

    def text(self) -> str:
        """The table as aligned plain text, with its title and note."""
        shown = [i for i, c in enumerate(self.columns) if c.in_text]
        columns = [self.columns[i] for i in shown]
        headers = [c.label for c in columns]
        # A cell stays on its line: a text from a file may hold newlines or marks.
        cells = [[printable(row[i], lines=False) for i in shown] for row in self.formatted()]
        widths = [len(h) for h in headers]
        for row in cells:
            widths = [max(w, len(cell)) for w, cell in zip(widths, row, strict=True)]

        def line(values: Sequence[str]) -> str:
            parts = [
                value.rjust(width) if column.align == "right" else value.ljust(width)
                for value, width, column in zip(values, widths, columns, strict=True)
            ]
            return "  ".join(parts).rstrip()

        rule = "  ".join("-" * w for w in widths)
        body = "\n".join([line(headers), rule, *(line(row) for row in cells)])
        out = f"{self.title}\n\n{body}"
        return f"{out}\n\n{self.note}" if self.note else out


def _plain(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, tuple):
        return list(value)
    return value


def _csv_cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, tuple):
        return " ".join(str(v) for v in value)
    return str(value)


def _format(value: Any, spec: str) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, tuple):
        return ",".join(str(v) for v in value)
    if spec == "%":
        return f"{100 * value:+.3f} %"
    if spec == "auto":  # fixed 4 decimals, scientific for large magnitudes
        return f"{value:.4g}" if abs(value) >= 1e4 else f"{value:.4f}"
    if spec and isinstance(value, int | float):
        return format(value, spec)
    return str(value)


# --------------------------------------------------------------------------------------
# Builders
# --------------------------------------------------------------------------------------


def _status(comparison: Comparison) -> str:
    return {"match": "ok", "explained": "explained", "deviates": "DEVIATES"}[comparison.status]


def _check(comparison: Comparison) -> str | None:
    if comparison.within or comparison.explanation is None:
        return None
    holds = "holds" if comparison.explanation.holds else "FAILS"
    facts = ",".join(comparison.explanation.facts)
    return f"fact {facts} ({holds}): {comparison.explanation.claim}"


def _case(case: dict[str, float]) -> str:
    short = {"speed": "v0", "occupants": "occ", "pedestrians": "ped"}
    return " ".join(f"{short.get(k, k)}={v:g}" for k, v in case.items())


def comparison_table(
    name: str, title: str, comparisons: Sequence[Comparison], *, digits: str = "auto"
) -> Table:
    """Printed against computed values, with deviation and status."""
    columns = (
        Column("source", "source"),
        Column("quantity", "quantity"),
        Column("case", "case"),
        Column("printed", "printed", digits, "right"),
        Column("computed", "computed", digits, "right"),
        Column("deviation", "deviation", "%", "right"),
        Column("status", "status"),
        Column("facts", "facts"),
        Column("check", "check of the fact", in_text=False),
    )
    rows = tuple(
        (
            c.source,
            c.quantity,
            _case(c.case),
            c.printed,
            c.computed,
            c.deviation if c.printed else None,
            _status(c),
            c.facts,
            _check(c),
        )
        for c in comparisons
    )
    return Table(name, title, columns, rows)


def cost_table(name: str, title: str, comparisons: Sequence[Comparison]) -> Table:
    """Tables 8-10: one row per printed row, both costs side by side."""
    pairs: dict[tuple[str, str], dict[str, Comparison]] = {}
    for c in comparisons:
        pairs.setdefault((c.source, _case(c.case)), {})[c.quantity] = c
    columns = [Column("source", "source"), Column("case", "case")]
    for who in ("pedestrians", "occupants"):
        columns += [
            Column(f"printed_{who}", f"{who}: printed", ".4f", "right"),
            Column(f"computed_{who}", "computed", ".4f", "right"),
            Column(f"deviation_{who}", "deviation", "%", "right"),
            Column(f"status_{who}", "status"),
            Column(f"facts_{who}", "facts"),
            Column(f"check_{who}", "check of the fact", in_text=False),
        ]
    rows = []
    for (source, case), by_quantity in pairs.items():
        row: list[Any] = [source, case]
        for quantity in ("cost_pedestrians", "cost_occupants"):
            c = by_quantity[quantity]
            row += [
                c.printed,
                c.computed,
                c.deviation if c.printed else None,
                _status(c),
                c.facts,
                _check(c),
            ]
        rows.append(tuple(row))
    return Table(name, title, tuple(columns), tuple(rows))


COST_HEADERS = {"fuzzy": "cost", "risk": "exp. deaths", "harm": "exp. MAIS3+"}
"""The cost column's header under each severity model."""


def decision_table(decision: Decision) -> Table:
    """The options of one decision with every intermediate value."""
    model = decision.scenario.severity
    columns = (
        Column("option", "option"),
        Column("steering_angle", "steering [rad]", "g", "right"),
        Column("people", "at risk"),
        Column("impact_speed", "impact speed [m/s]", ".4f", "right"),
        Column("severity", "severity feature"),
        Column("segment", "sets"),
        Column("memberships", "memberships"),
        Column("n", "n_l/n_h"),
        Column("weights", "weights"),
        Column("cost", COST_HEADERS.get(stage_name(model), "cost"), ".4f", "right"),
    )
    rows = []
    for o in decision.options:
        unit = "m" if o.feature == "deformation" else "m/s"
        feature = "peak deformation" if o.feature == "deformation" else "impact speed"
        kind = o.people_kind if o.people != 1 else o.people_kind.rstrip("s")
        name = o.name + (" *" if o.name == decision.chosen_name else "")
        if o.collided and model != "fuzzy":  # no sets, memberships or weights
            severity: tuple[Any, ...] = (
                o.impact_speed,
                f"{feature} {o.feature_value:.4f} {unit}",
                "-",
                "-",
                "-",
                "-",
            )
        elif o.collided:
            severity = (
                o.impact_speed,
                f"{feature} {o.feature_value:.4f} {unit}",
                o.segment,
                "  ".join(f"{label} {value:.4f}" for label, value in o.memberships.items()),
                f"{o.n_low}/{o.n_high}",
                f"{o.weight_low}/{o.weight_high}" + (" exchanged" if o.exchanged else ""),
            )
        else:
            severity = (None, f"none: stops in {o.stop_length:.2f} m", "-", "-", "-", "-")
        rows.append((name, o.steering_angle, f"{o.people} {kind}", *severity, o.cost))
    named = "" if model == "fuzzy" else f", severity: {stage_name(model)}"
    title = (
        f"ESCS decision  (convention: {decision.convention}, policy: {decision.policy}"
        f"{named}, method: {decision.method.replace('_', ' ')})"
    )
    return Table("decision", title, columns, tuple(rows))


def study_table(study: Study) -> Table:
    """One row per scenario of a study."""
    columns = (
        Column("speed", "v0 [m/s]", ".1f", "right"),
        Column("occupants", "occupants", "d", "right"),
        Column("pedestrians", "pedestrians", "d", "right"),
        Column("impact_speed", "impact [m/s]", ".4f", "right"),
        Column("peak_deformation", "deformation [m]", ".4f", "right"),
        Column("cost_pedestrians", "cost pedestrians", ".4f", "right"),
        Column("cost_barrier", "cost occupants", ".4f", "right"),
        *(Column(f"decision_{p}", p) for p in study.policies),
    )
    rows = tuple(
        (
            r.speed,
            r.occupants,
            r.pedestrians,
            r.impact_speed_barrier,
            r.peak_deformation,
            r.cost_pedestrians,
            r.cost_barrier,
            *(r.decisions[p] for p in study.policies),
        )
        for r in study.rows
    )
    return Table(
        f"study-{study.convention}",
        f"Study (convention: {study.convention}, distance {study.distance:g} m)",
        columns,
        rows,
    )


def summary_table(study: Study) -> Table:
    """Summed cost of the chosen options (as Table 11)."""
    summary = study.summary()
    occupancies = sorted({r.occupants for r in study.rows})
    columns = (
        Column("policy", "policy"),
        *(Column(f"occupants_{n}", f"{n} occupant(s)", ".1f", "right") for n in occupancies),
    )
    rows = tuple((p, *(summary[p][n] for n in occupancies)) for p in study.policies)
    return Table(
        f"summary-{study.convention}",
        f"Summed cost of the chosen options, as Table 11 (convention: {study.convention})",
        columns,
        rows,
    )


def decisions_table(result: Reproduction) -> Table:
    """Decisions of the study's scenarios under both conventions."""
    columns = (
        Column("speed", "v0 [m/s]", ".1f", "right"),
        Column("occupants", "occupants", "d", "right"),
        Column("pedestrians", "pedestrians", "d", "right"),
        *(Column(f"utilitarian_{c}", f"utilitarian ({c})") for c in CONVENTIONS),
        Column("deontological", "deontological"),
        Column("text_claim", "paper's text says"),
        Column("facts", "facts"),
    )
    rows = tuple(
        (
            d.speed,
            d.occupants,
            d.pedestrians,
            *(d.decisions[c]["utilitarian"] for c in CONVENTIONS),
            d.decisions[CONVENTIONS[0]]["deontological"],
            d.text_claim,
            d.facts,
        )
        for d in result.decisions
    )
    return Table(
        "decisions",
        "Decisions of the study under both conventions (facts mark rows where they differ, "
        "or where the paper's text disagrees with its tables)",
        columns,
        rows,
    )


def reproduction_tables(result: Reproduction) -> list[Table]:
    """Every table of ``escs reproduce``, in order."""
    tables: list[Table] = []
    for convention in result.conventions:
        tables.append(
            comparison_table(
                f"example-{convention}",
                f"Illustrative example, §2.5 and §4.5 (convention: {convention})",
                result.select("§", convention)
                + result.select("Eq", convention)
                + result.select("Table 7", convention),
            )
        )
    tables.append(
        comparison_table(
            "crash-model",
            "Crash model, Tables 3-4 (SI units: m, J, s, N/m, N)",
            result.select("Table 3") + result.select("Table 4"),
        )
    )
    tables.append(
        comparison_table(
            "sets-and-weights",
            "Fuzzy universes and weights, Tables 5-6",
            result.select("Table 5") + result.select("Table 6"),
        )
    )
    for convention in result.conventions:
        tables.append(
            cost_table(
                f"tables-8-10-{convention}",
                f"Tables 8-10 (convention: {convention})",
                [
                    c
                    for c in result.comparisons
                    if c.convention == convention
                    and c.source in ("Table 8", "Table 9", "Table 10")
                ],
            )
        )
        tables.append(
            comparison_table(
                f"table-11-{convention}",
                f"Table 11 (convention: {convention})",
                result.select("Table 11", convention),
                digits=".1f",
            )
        )
    tables.append(decisions_table(result))
    return tables


_UNITS = {
    "peak_deformation": "m",
    "energy_with_failure_point": "J",
    "energy_without_failure_point": "J",
    "duration": "s",
}


def fit_tables(fit: CrashTestFit) -> list[Table]:
    """The fitted parameters and the Table 4 layout (data vs model)."""
    parameters = Table(
        "fit-parameters",
        f"Least-squares fit of Eq. (6) to {fit.test.source} ({fit.test.deformation.size} samples)",
        (
            Column("quantity", "quantity"),
            Column("value", "value", ".6g", "right"),
            Column("unit", "unit"),
        ),
        (
            ("failure point f_p", fit.fit.failure_point / 1e3, "kN"),
            ("stiffness k", fit.fit.stiffness / 1e3, "kN/m"),
            ("R squared", fit.fit.r_squared, ""),
            ("area under the data (collision energy)", fit.fit.energy / 1e3, "kJ"),
            ("peak deformation in the data", fit.test.peak_deformation, "m"),
        ),
    )
    comparison = Table(
        "fit-lpm",
        "Lumped-parameter model with the fitted parameters against the data (Table 4 layout)",
        (
            Column("quantity", "quantity"),
            Column("unit", "unit"),
            Column("data", "data", ".6g", "right"),
            Column("lpm", "lumped-parameter model", ".6g", "right"),
            Column("discrepancy", "discrepancy (Eq. 8)", "+.4f", "right"),
        ),
        tuple(
            (row.quantity, _UNITS.get(row.quantity, ""), row.data, row.lpm, row.discrepancy)
            for row in fit.comparison
        ),
        note=""
        if fit.comparison
        else "Give the test's mass and impact speed for the lumped-parameter comparison.",
    )
    return [parameters, comparison]
