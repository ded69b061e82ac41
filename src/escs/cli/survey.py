"""``escs survey``: CommonRoad situations into a Parquet dataset."""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path
from typing import Any, TextIO

from escs._validation import InputError, printable, require
from escs.cli._common import (
    add_backend_arguments,
    backend_options,
    count_phrase,
    print_json,
    repair_notes,
    whole_number,
)
from escs.viz.tables import Column, Table

__all__ = ["add", "run"]


def _names(text: str) -> tuple[str, ...]:
    """Comma-separated names: ``utilitarian,maximin``."""
    return tuple(part.strip() for part in text.split(","))


def run(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``escs survey``; return the exit status."""
    from escs.analysis.survey import plan_survey, run_survey

    if not args.out.strip():
        raise InputError(f"Invalid out {args.out!r}: must name a directory.")
    from escs.decision.policies import POLICIES

    survey = plan_survey(
        args.files,
        egos=args.egos,
        every=args.every,
        severity=args.severity,
        chunk_size=32 if args.chunk_size is None else args.chunk_size,
        policies=tuple(POLICIES) if args.policies is None else _names(args.policies),
    )
    if sys.stderr.isatty():  # said before it starts, beside the progress bar
        print(
            printable(
                f"escs survey: {len(survey.situations):,} situations x "
                f"{len(survey.policies)} {'policy' if len(survey.policies) == 1 else 'policies'}"
                f" in {survey.chunks:,} {'part' if survey.chunks == 1 else 'parts'} -> {args.out}"
            ),
            file=sys.stderr,
        )
    if args.report:  # the figure's target is checked before any plan, as the dataset's
        require("matplotlib", "report", args.out)
        from escs._io import check_targets

        check_targets(Path(args.out), ["_survey.png"])
    result = run_survey(survey, args.out, **backend_options(args))
    summary = result.summary
    figure_path = _figure(result) if args.report else None
    if args.json:
        print_json(
            {
                "directory": str(result.directory),
                "situations": result.situations,
                "rows": result.rows,
                "chunks": result.chunks,
                "computed": result.computed,
                "repaired": result.repaired,
                "retries": result.retries,
                "summary": summary,
                "figure": None if figure_path is None else str(figure_path),
            },
            out,
        )
        return 0
    rows = [
        (
            policy,
            numbers["unavoidable"],
            numbers["cost_median"],
            numbers["cost_p90"],
            numbers["cost_max"],
        )
        for policy, numbers in summary["policies"].items()
    ]
    notes = [
        f"{summary['planned']:,} of {summary['situations']:,} situations planned; "
        f"{summary['skipped']:,} skipped (the ESCS cannot start there)"
    ]
    notes += [f"  {count:,} x {printable(reason, lines=False)}"
              for reason, count in list(summary["skipped_reasons"].items())[:5]]  # fmt: skip
    notes += [
        f"{pair} choose differently in {share:.1%} of the planned situations"
        for pair, share in summary["disagreement"].items()
        if share is not None
    ]
    notes += repair_notes(result.repaired, result.retries, "parts")
    if figure_path is not None:
        notes.append(f"Figures: {figure_path}")
    table = Table(
        "survey",
        f"Survey: {count_phrase(result.rows, 'row')} in {count_phrase(result.chunks, 'part')} "
        f"({result.computed:,} planned now, "
        f"{result.chunks - result.computed:,} already there) -> {result.directory}",
        (
            Column("policy", "policy"),
            Column("unavoidable", "unavoidable share", ".4f", "right"),
            Column("median", "median cost", ".4g", "right"),
            Column("p90", "cost p90", ".4g", "right"),
            Column("max", "largest cost", ".4g", "right"),
        ),
        tuple(rows),
        note="\n".join(notes),
    )
    out.write(table.text() + "\n")
    return 0


def _figure(result: Any) -> Path:
    """Draw the survey's figures into its folder: ``_survey.png``."""
    from escs._io import write_bytes
    from escs.analysis.survey import survey_rows
    from escs.viz.plots import survey_figure

    buffer = io.BytesIO()
    plot = survey_figure(result.summary, survey_rows(result.directory))
    plot.figure.savefig(buffer, format="png", dpi=110)
    try:
        return write_bytes(Path(result.directory) / "_survey.png", buffer.getvalue())
    except OSError as error:
        raise InputError(
            f"Invalid out {str(result.directory)!r}: cannot write its _survey.png "
            f"({error.strerror or error}); the dataset itself is complete."
        ) from None


def add(commands: Any, name: str) -> None:
    """Add ``survey`` and its arguments to the subcommands."""
    from escs.analysis.survey import EGO_MODES
    from escs.kernel.formulas import SEVERITY_MODELS

    p = commands.add_parser(
        name,
        help="every situation of CommonRoad scenarios, planned, into a Parquet dataset",
    )
    p.add_argument(
        "files",
        nargs="+",
        metavar="SCENARIO.xml",
        help="CommonRoad scenarios (XML, or protobuf .pb)",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="dataset folder (resumable)")
    p.add_argument(
        "--egos",
        default="problem",
        choices=EGO_MODES,
        help="each planning problem's vehicle (default), or every recorded vehicle",
    )
    p.add_argument(
        "--every",
        type=whole_number("every"),
        default=10,
        metavar="N",
        help="time steps between two situations of a recorded vehicle (default 10)",
    )
    p.add_argument(
        "--policies",
        metavar="P,...",
        help="comma-separated policies (default: every built-in one)",
    )
    p.add_argument(
        "--severity", default="fuzzy", choices=SEVERITY_MODELS, help="how contacts are costed"
    )
    p.add_argument(
        "--chunk-size",
        type=whole_number("chunk_size"),
        metavar="N",
        help="situations per Parquet part (default 32)",
    )
    add_backend_arguments(p, "survey")
    p.add_argument(
        "--report",
        action="store_true",
        help="draw the unavoidable share, the disagreement and the costs into DIR/_survey.png",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=run)
