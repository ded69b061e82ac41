"""``escs sweep``: a study grid into a Parquet dataset."""

from __future__ import annotations

import argparse
import importlib.util
import io
import sys
from pathlib import Path
from typing import Any, TextIO

from escs._validation import InputError, printable
from escs.cli._common import (
    add_backend_arguments,
    backend_options,
    count_phrase,
    print_json,
    repair_notes,
)
from escs.viz.tables import (
    Column,
    Table,
)

__all__ = ["add", "run"]


def run(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``escs sweep``; return the exit status."""
    from escs.analysis.sweep import decision_map_of, load_grid, run_sweep

    study = load_grid(args.file)
    if not args.out.strip():
        raise InputError(f"Invalid out {args.out!r}: must name a directory.")
    if sys.stderr.isatty():  # said before it starts, beside the progress bar
        print(
            printable(
                f"escs sweep: {count_phrase(study.rows, 'row')} in "
                f"{count_phrase(study.chunks, 'chunk')} of at most "
                f"{count_phrase(study.chunk_size, 'row')} -> {args.out}"
            ),
            file=sys.stderr,
        )
    result = run_sweep(study, args.out, **backend_options(args))
    figure_path = None
    drawable = importlib.util.find_spec("matplotlib") is not None
    if len(study.speed) > 1 and len(study.pedestrians) > 1 and drawable:
        from escs._io import write_bytes
        from escs.viz.plots import sweep_map

        buffer = io.BytesIO()
        sweep_map(decision_map_of(study, result.directory), study).figure.savefig(
            buffer, format="png", dpi=110
        )
        try:
            figure_path = write_bytes(
                Path(result.directory) / "_decision-map.png", buffer.getvalue()
            )
        except OSError as error:
            raise InputError(
                f"Invalid out {args.out!r}: cannot write its _decision-map.png "
                f"({error.strerror or error}); the dataset itself is complete."
            ) from None
    if args.json:
        print_json(
            {
                "directory": str(result.directory),
                "rows": result.rows,
                "chunks": result.chunks,
                "computed": result.computed,
                "repaired": result.repaired,
                "retries": result.retries,
                "summary": result.summary,
                "figure": None if figure_path is None else str(figure_path),
            },
            out,
        )
        return 0
    rows = [
        (key, shares["barrier"], shares["pedestrians"], result.summary["flips_along_speed"][key])
        for key, shares in result.summary["shares"].items()
    ]
    notes = repair_notes(result.repaired, result.retries, "chunks")
    if figure_path is not None:
        notes.append(f"Decision map: {figure_path}")
    elif not drawable:
        notes.append(
            'No decision map: it needs matplotlib (pip install ".[report]" in the escs clone)'
        )
    table = Table(
        "sweep",
        f"Sweep: {count_phrase(result.rows, 'row')} in {count_phrase(result.chunks, 'chunk')} "
        f"({result.computed} computed now, "
        f"{result.chunks - result.computed} already there) -> {result.directory}",
        (
            Column("group", "convention/policy"),
            Column("barrier", "share barrier", ".4f", "right"),
            Column("pedestrians", "share pedestrians", ".4f", "right"),
            Column("flips", "flips along speed", "d", "right"),
        ),
        tuple(rows),
        note="\n".join(notes),
    )
    out.write(table.text() + "\n")
    return 0


def add(commands: Any, name: str) -> None:
    """Add ``sweep`` and its arguments to the subcommands."""
    p = commands.add_parser(
        name,
        help="a large grid study into a resumable Parquet dataset (local, processes, dask)",
    )
    p.add_argument("file", metavar="STUDY.toml", help="study file with a [grid] table")
    p.add_argument("--out", required=True, metavar="DIR", help="dataset folder (resumable)")
    add_backend_arguments(p, "sweep")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=run)
