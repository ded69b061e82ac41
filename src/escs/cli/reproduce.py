"""``escs reproduce``: every printed value of the paper, compared."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, TextIO

from escs._validation import InputError, require, shown
from escs.analysis.reproduction import Reproduction, reproduce
from escs.cli._common import (
    convention_list,
    print_json,
)
from escs.paper.published import FACTS
from escs.viz.tables import (
    reproduction_tables,
)

__all__ = ["add", "run"]


def _format_reproduction(result: Reproduction) -> str:
    parts = [
        "Reproduction of Pickering & Burnham, ESCS",
        "status: ok = within tolerance; explained = outside it, and the check of a fact in "
        "the facts column holds (--json and the --out report show the check); DEVIATES = "
        "neither",
    ]
    path = result.steered_path
    tables = reproduction_tables(result)
    for table in tables:
        parts.append(table.text())
        if table.name == f"example-{result.conventions[-1]}":
            parts.append(
                "Evasive path measured to x = 10 m instead of 10 m of arc (beyond the paper): "
                f"{path.path_length:.3f} m of arc, y = {path.y:.3f} m, impact at "
                f"{path.impact_speed:.4f} m/s instead of {path.impact_speed_along_path:.4f} m/s"
            )
    counts = {
        status: sum(c.status == status for c in result.comparisons)
        for status in ("match", "explained", "deviates")
    }
    parts.append(
        f"{len(result.comparisons)} printed values compared: {counts['match']} within "
        f"tolerance, {counts['explained']} explained by a fact, {counts['deviates']} "
        "unexplained"
    )
    used = sorted(
        {f for c in result.comparisons for f in c.facts}
        | {f for d in result.decisions for f in d.facts},
        key=int,
    )
    parts.append("Facts (docs/errata.md)\n\n" + "\n".join(f"[{f}] {FACTS[f]}" for f in used))
    return "\n\n".join(parts)


def _check_out(text: str) -> Path:
    if not text.strip():
        raise InputError(f"Invalid out {text!r}: must name a directory.")
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise InputError(f"Invalid out {text!r}: must be a directory, not a file.")
    return path


def run(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``escs reproduce``; return the exit status."""
    conventions = convention_list(args.convention)
    if args.title is not None and args.out is None:
        raise InputError(f"Invalid title {shown(args.title)}: only used with --out DIR.")
    directory = _check_out(args.out) if args.out is not None else None
    if directory is not None:
        for module in ("matplotlib", "jinja2"):
            require(module, "out", args.out)
    result = reproduce(conventions)
    if directory is not None:
        from escs.viz.report import DEFAULT_TITLE, write_report  # matplotlib only when asked

        try:
            report = write_report(directory, result=result, title=args.title or DEFAULT_TITLE)
        except OSError as error:
            raise InputError(
                f"Invalid out {args.out!r}: cannot write there ({error.strerror or error})."
            ) from None
    if args.json:
        print_json(result.to_dict(), out)
    else:
        out.write(_format_reproduction(result) + "\n")
        if directory is not None:
            out.write(f"\nReport: {report.html} ({len(report.files)} files in {directory})\n")
    return 0


def add(commands: Any, name: str) -> None:
    """Add ``reproduce`` and its arguments to the subcommands."""
    p = commands.add_parser(name, help="every printed value of the paper beside the computed one")
    p.add_argument(
        "--convention",
        default="both",
        metavar="NAME",
        help="{corrected,published,both}: conventions to compare (default both)",
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        help="also write DIR/report.html (self-contained), every table as CSV and "
        "JSON and every figure as PNG and SVG",
    )
    p.add_argument("--title", help="title of the HTML report (default: the paper's)")
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.set_defaults(run=run)
