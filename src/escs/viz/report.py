"""A self-contained HTML report of the reproduction (outer layer).

``escs reproduce --out DIR`` writes ``DIR/report.html`` — one file with
every figure embedded (PNG as data URIs), no network and no CDN — plus each
table as CSV and JSON under ``DIR/tables/`` and each figure as PNG and SVG
under ``DIR/figures/``.  Every file is written atomically (temporary name,
then rename); ``DIR/manifest.json`` lists them, so that a rerun removes the
files an earlier run wrote and this one did not.  The HTML comes from a
Jinja2 template with autoescaping, so any user-given text is escaped.

Every table fits the page, on screen and in print (A4): a decision is
transposed, Tables 8-10 become two stacked tables (the pedestrians' and the
occupants' costs), the check of a fact goes beneath its row, and a value
never wraps inside its cell.  Only the HTML is arranged so; the CSV and JSON
files hold each table as the CLI computes it.
"""

from __future__ import annotations

import base64
import io
import json
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import Any

from jinja2 import Environment
from matplotlib import rc_context

from escs import __version__
from escs._io import check_targets, remove_own, write_bytes, write_json, write_text
from escs.analysis.crashtest import fit_crash_test, read_crash_csv
from escs.analysis.reproduction import Reproduction, reproduce
from escs.decision.pipeline import Scenario, decide
from escs.paper.published import FACTS
from escs.parameters import CONVENTIONS, PAPER, Convention
from escs.viz.plots import Plot, crash_response, paper_figures
from escs.viz.tables import (
    Column,
    Table,
    decision_table,
    fit_tables,
    reproduction_tables,
    study_table,
)

__all__ = ["DEFAULT_TITLE", "SYNTHETIC_FORCE_DEFORMATION", "Report", "write_report"]

DEFAULT_TITLE = "Reproduction of Pickering & Burnham, Ethical Steering Control System"

SYNTHETIC_FORCE_DEFORMATION = "synthetic-barrier-force-deformation.csv"
"""Shipped synthetic test data (see ``escs/data/README.md``); not a measurement."""

_MANIFEST = "manifest.json"
_REPORT_FILES = ("report.html", "reproduction.json", _MANIFEST)
"""The report's files outside its two folders (``figures``, ``tables``)."""


@dataclass(frozen=True, slots=True)
class Report:
    """What :func:`write_report` wrote.

    Attributes
    ----------
    directory : pathlib.Path
        The output folder.
    html : pathlib.Path
        The report.
    files : tuple of pathlib.Path
        Every file written, relative to ``directory``.
    """

    directory: Path
    html: Path
    files: tuple[Path, ...]


def _png(plot: Plot) -> bytes:
    buffer = io.BytesIO()
    plot.figure.savefig(buffer, format="png", dpi=110)
    return buffer.getvalue()


def _svg(plot: Plot) -> bytes:
    buffer = io.BytesIO()
    with rc_context({"svg.hashsalt": "escs"}):  # the same ids on every run
        plot.figure.savefig(buffer, format="svg", metadata={"Date": None})
    return buffer.getvalue()


def _status_class(text: str) -> str:
    word = text.split(" ", 1)[0].lower()
    return {"ok": "match", "explained": "explained", "deviates": "deviates"}.get(word, "")


def _cell_class(text: str, key: str, align: str) -> str:
    classes = ["num"] if align == "right" else []
    if key.startswith("status"):
        classes += ["status", _status_class(text)]
    return " ".join(c for c in classes if c)


@dataclass(frozen=True, slots=True)
class _Cell:
    """One HTML cell: text, CSS classes, whether it heads its row."""

    text: str
    css: str = ""
    header: bool = False


@dataclass(frozen=True, slots=True)
class _Row:
    """One HTML row: its value cells and the prose shown beneath them."""

    cells: tuple[_Cell, ...]
    prose: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class _HtmlTable:
    """One ``<table>`` of the report: a view of a :class:`Table`."""

    anchor: str
    caption: str
    headers: tuple[_Cell, ...]
    rows: tuple[_Row, ...]


_PROSE = "check"
"""Key (prefix) of the columns that hold prose, shown beneath their row."""

_HALVES = ("pedestrians", "occupants")
"""The halves of Tables 8-10: column keys ``*_pedestrians`` and ``*_occupants``."""


def _is_prose(column: Column) -> bool:
    return column.key.startswith(_PROSE)


def _html_table(table: Table, anchor: str) -> _HtmlTable:
    """Value columns side by side and prose beneath its row.

    Columns empty in every row are left out (the CSV and JSON keep them).
    """
    cells = table.formatted()
    shown = [
        i
        for i, column in enumerate(table.columns)
        if not _is_prose(column) and any(row[i] for row in cells)
    ]
    prose = [i for i, column in enumerate(table.columns) if _is_prose(column)]
    return _HtmlTable(
        anchor=anchor,
        caption=table.title,
        headers=tuple(
            _Cell(table.columns[i].label, "num" if table.columns[i].align == "right" else "")
            for i in shown
        ),
        rows=tuple(
            _Row(
                cells=tuple(
                    _Cell(
                        row[i], _cell_class(row[i], table.columns[i].key, table.columns[i].align)
                    )
                    for i in shown
                ),
                prose=tuple(row[i] for i in prose if row[i]),
            )
            for row in cells
        ),
    )


def _transposed(table: Table, anchor: str) -> _HtmlTable:
    """One column per row of ``table`` (few rows, many columns).

    Each row of the result holds one quantity for every option, so its cells
    are left-aligned: there is no column of like numbers to align.
    """
    cells = table.formatted()
    key, *fields = range(len(table.columns))
    return _HtmlTable(
        anchor=anchor,
        caption=table.title,
        headers=(
            _Cell(table.columns[key].label),
            *(_Cell(row[key]) for row in cells),
        ),
        rows=tuple(
            _Row(
                cells=(
                    _Cell(table.columns[i].label, header=True),
                    *(
                        _Cell(row[i], _cell_class(row[i], table.columns[i].key, "left"))
                        for row in cells
                    ),
                )
            )
            for i in fields
        ),
    )


def _has_halves(table: Table) -> bool:
    return all(any(c.key.endswith(f"_{who}") for c in table.columns) for who in _HALVES)


def _halves(table: Table) -> list[Table]:
    """Split the side-by-side halves of Tables 8-10 into two tables.

    The columns of neither half (the row keys) are repeated in each; a half's
    columns lose the suffix of their key and the prefix of their label.
    """
    suffixes = tuple(f"_{who}" for who in _HALVES)
    halves = []
    for who in _HALVES:
        suffix, prefix = f"_{who}", f"{who}: "
        keep = [
            i
            for i, column in enumerate(table.columns)
            if column.key.endswith(suffix) or not column.key.endswith(suffixes)
        ]
        columns = tuple(
            replace(
                table.columns[i],
                key=table.columns[i].key.removesuffix(suffix),
                label=table.columns[i].label.removeprefix(prefix),
            )
            for i in keep
        )
        rows = tuple(tuple(row[i] for i in keep) for row in table.rows)
        halves.append(
            Table(f"{table.name}-{who}", f"{table.title}: cost of the {who}", columns, rows)
        )
    return halves


def _html_tables(table: Table) -> list[_HtmlTable]:
    """The HTML tables that show ``table``, each fitting a page.

    A decision (few options, many columns) is transposed; Tables 8-10 (both
    costs side by side) become two stacked tables, the pedestrians' and the
    occupants', each with the row keys; prose columns go beneath their row.
    """
    if table.name.startswith("decision-"):
        return [_transposed(table, "")]
    if _has_halves(table):
        return [_html_table(half, f"table-{half.name}") for half in _halves(table)]
    return [_html_table(table, "")]


def _synthetic_fit_section() -> tuple[list[Table], Plot]:
    path = resources.files("escs") / "data" / SYNTHETIC_FORCE_DEFORMATION
    with resources.as_file(path) as file:
        test = read_crash_csv(file, mass=1247.0, speed=15.6464)
    fit = fit_crash_test(test)
    plot = crash_response(
        15.6464,
        1247.0,
        crash=fit.crash_model(),
        name="figure-07-fit-synthetic",
        title="Figure 7 analogue: least-squares fit to SYNTHETIC force-deformation data "
        "(known k = 894.3 kN/m, f_p = 14.10 kN)",
        deformation_data=test.deformation,
        force_data=test.force,
    )
    return fit_tables(fit), plot


def _sections(
    result: Reproduction, plots: dict[str, Plot], tables: dict[str, Table]
) -> list[dict[str, Any]]:
    def items(*names: str) -> list[dict[str, Any]]:
        out = []
        for name in names:
            if name in tables:
                out.append(
                    {"kind": "table", "table": tables[name], "parts": _html_tables(tables[name])}
                )
            elif name in plots:
                out.append({"kind": "figure", "plot": plots[name], "png": ""})
        return out

    conventions = result.conventions
    path = result.steered_path
    return [
        {
            "anchor": "example",
            "heading": "Illustrative example (§2.5, §4.5, Eq. 24, Table 7)",
            "text": [
                "Two occupants, 20 m/s, a rigid barrier 10 m ahead and two pedestrians 10 m "
                "along the path steered at 0.15 rad. Emergency braking is a constant 5 m/s² "
                "(fact 1), so both targets are hit at 17.3205 m/s; the barrier impact deforms "
                "the vehicle by 0.6870 m (fact 2).",
                f"Measured to x = 10 m instead of 10 m of arc, the steered path is "
                f"{path.path_length:.3f} m long, ends at y = {path.y:.3f} m and hits at "
                f"{path.impact_speed:.4f} m/s.",
            ],
            "content": items(
                *(f"decision-{c}" for c in conventions),
                *(f"example-{c}" for c in conventions),
                "figure-04-trajectories",
                "figure-10-crash-example",
                "figure-11-fuzzy-example",
            ),
        },
        {
            "anchor": "crash",
            "heading": "Crash model (§3.2, Tables 2-4)",
            "text": [
                "The lumped-parameter model of Eq. (5) with k = 894.3 kN/m against the "
                "printed LPM column of Table 4. The Toyota Yaris FE data of Figure 7 are not "
                "public: the fit below is to synthetic data with known parameters, shipped "
                "with escs to show that the least-squares fit of Eq. (7) recovers them.",
            ],
            "content": items(
                "crash-model",
                "figure-08-crash-model",
                "fit-parameters",
                "fit-lpm",
                "figure-07-fit-synthetic",
            ),
        },
        {
            "anchor": "universes",
            "heading": "Fuzzy severity sets (§4.1, Table 5)",
            "text": [
                "Five equally spaced triangular sets per feature, E (lowest severity) to A "
                "(highest); the set centres are the midpoints (fact 3).",
            ],
            "content": items("sets-and-weights", "figure-09-fuzzy-universes"),
        },
        {
            "anchor": "study",
            "heading": "The study (§5, Tables 8-11)",
            "text": [
                "Every printed cost beside the computed one. Under the published convention "
                "all but the Table 8 misprint (fact 6) lie within 0.2 % (0.3 % for the 12 m/s "
                "occupant rows); under the corrected convention the rows that facts 4 and 5 "
                "explain differ, each with the check that the published convention gives the "
                "printed number.",
            ],
            "content": items(
                *(f"tables-8-10-{c}" for c in conventions),
                *(f"table-11-{c}" for c in conventions),
                "figure-12-costs",
                "figure-13-costs",
                "figure-14-costs",
                *(f"study-{c}" for c in conventions),
            ),
        },
        {
            "anchor": "decisions",
            "heading": "Decisions under both conventions",
            "text": [
                "The utilitarian choice of every scenario of the study under both conventions "
                "and the deontological one; the map shows where the choice flips over a fine "
                "grid of initial speeds and pedestrian counts.",
                "Under the published convention an empty vehicle at 10-11 m/s steers into the "
                "pedestrians: their extrapolated cost at an impact below 5.2 m/s is negative "
                "(fact 4). The thin bands elsewhere are where the barrier's deformation and "
                "the pedestrians' impact speed cross a set centre at different initial speeds.",
            ],
            "content": items("decisions", "decision-map"),
        },
        {
            "anchor": "injuries",
            "heading": "Pedestrian injury data (§3.1, Table 1, Figure 5)",
            "text": [
                "Table 1's share of slight, severe and fatal injuries by impact-speed band, and "
                "the Rosén & Sander (2009) fatality risk curve that the paper's Figure 5 shows "
                "(escs.model.risk), with Table 1's fatal shares at the band centres."
            ],
            "content": items("figure-05-table-1-injuries"),
        },
    ]


_GENERATOR = "escs reproduce --out"
_OWN_FILES = re.compile(
    r"(figures/[\w.-]+\.(png|svg)|tables/[\w.-]+\.(csv|json)|reproduction\.json)"
)


def _own_names(directory: Path) -> list[str]:
    """Names of the report's kinds in its folders, links aside."""
    names = []
    for folder in ("figures", "tables"):
        place = directory / folder
        if place.is_dir() and not place.is_symlink():
            with os.scandir(place) as entries:  # a link is left alone, and never written
                names += [f"{folder}/{e.name}" for e in entries if not e.is_symlink()]
    return [name for name in names if _OWN_FILES.fullmatch(name)]


def _remove_stale(directory: Path, keep: set[str]) -> None:
    """Remove files an earlier report wrote and this one did not.

    Only a manifest that this function's own writer made is trusted, and only
    names of the report's own kinds (``figures/*.png|svg``, ``tables/*.csv|json``,
    ``reproduction.json``) are removed; anything else in the folder stays.
    """
    manifest = directory / _MANIFEST
    if manifest.is_symlink() or not manifest.is_file():
        return
    try:
        data = json.loads(manifest.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return
    if not isinstance(data, dict) or data.get("generator") != _GENERATOR:
        return
    previous = data.get("files", [])
    if not isinstance(previous, list):
        return
    for name in previous:
        if not isinstance(name, str) or name in keep or not _OWN_FILES.fullmatch(name):
            continue
        remove_own(directory, name)  # never through a link, never outside the folder


def write_report(
    directory: str | Path,
    *,
    conventions: Sequence[Convention] = CONVENTIONS,
    title: str = DEFAULT_TITLE,
    result: Reproduction | None = None,
) -> Report:
    """Write the HTML report, its tables and its figures.

    Parameters
    ----------
    directory : str or pathlib.Path
        Output folder; created if missing.
    conventions : sequence of str, optional
        Conventions to compare.
    title : str, optional
        Title of the report (escaped in the HTML).
    result : Reproduction, optional
        A reproduction to reuse; computed if not given.

    Returns
    -------
    Report
        The paths written.

    Raises
    ------
    ValueError
        If ``directory`` names a file, or a convention is unknown.
    OSError
        If the folder cannot be written.
    """
    out = Path(directory)
    # Before any work: links, devices, FIFOs and hard links refused at every name the
    # report may write (its fixed files, and what of its kinds its folders already hold).
    check_targets(out, _REPORT_FILES, folders=("figures", "tables"))
    check_targets(out, _own_names(out))
    result = result or reproduce(tuple(conventions))
    tables = {t.name: t for t in reproduction_tables(result)}
    for convention in result.conventions:
        decision = decide(Scenario(speed=20.0, occupants=2, pedestrians=2, convention=convention))
        table = decision_table(decision)
        tables[f"decision-{convention}"] = Table(
            f"decision-{convention}", table.title, table.columns, table.rows
        )
        study = result.studies[convention]
        tables[f"study-{convention}"] = study_table(study)
    fit, fit_plot = _synthetic_fit_section()
    tables.update({t.name: t for t in fit})
    plots = {p.name: p for p in (*paper_figures(PAPER, conventions=result.conventions), fit_plot)}

    written: list[Path] = []
    images: dict[str, str] = {}
    for name, plot in plots.items():
        png = _png(plot)
        images[name] = base64.b64encode(png).decode("ascii")
        written.append(write_bytes(out / "figures" / f"{name}.png", png, root=out))
        written.append(write_bytes(out / "figures" / f"{name}.svg", _svg(plot), root=out))
    for name, table in tables.items():
        written.append(write_text(out / "tables" / f"{name}.csv", table.csv(), root=out))
        written.append(write_json(out / "tables" / f"{name}.json", table.to_dict(), root=out))
    written.append(write_json(out / "reproduction.json", result.to_dict(), root=out))

    sections = _sections(result, plots, tables)
    for section in sections:
        for item in section["content"]:
            if item["kind"] == "figure":
                item["png"] = images[item["plot"].name]
    counts = {
        status: sum(c.status == status for c in result.comparisons)
        for status in ("match", "explained", "deviates")
    }
    summary = (
        f"{len(result.comparisons)} printed values compared: {counts['match']} within "
        f"tolerance, {counts['explained']} explained by a fact whose check holds, "
        f"{counts['deviates']} unexplained."
    )
    relative = [*sorted(str(p.relative_to(out)) for p in written), "report.html"]
    template = (
        resources.files("escs.viz")
        .joinpath("templates", "report.html.j2")
        .read_text(encoding="utf-8")
    )
    html = (
        Environment(autoescape=True, keep_trailing_newline=True)
        .from_string(template)
        .render(
            title=title,
            version=__version__,
            conventions=list(result.conventions),
            directory=str(out),
            summary=summary,
            sections=sections,
            facts=sorted(FACTS.items(), key=lambda item: int(item[0])),
            files=relative,
        )
    )
    html_path = write_text(out / "report.html", html, root=out)
    written.append(html_path)
    keep = set(relative) | {_MANIFEST}
    _remove_stale(out, keep)
    record = {"generator": _GENERATOR, "escs": __version__, "files": relative}
    write_json(out / _MANIFEST, record, root=out)
    return Report(
        directory=out,
        html=html_path,
        files=tuple(Path(name) for name in [*relative, _MANIFEST]),
    )
