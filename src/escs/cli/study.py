"""``escs study``: the paper's parametric study, Tables 8-11."""

from __future__ import annotations

import argparse
from typing import Any, TextIO

from escs.analysis.study import PAPER_OCCUPANTS, PAPER_PEDESTRIANS, PAPER_SPEEDS, run_study
from escs.cli._common import (
    convention_list,
    print_json,
    real_number,
    whole_number,
)
from escs.parameters import PAPER_DISTANCE
from escs.viz.tables import (
    study_table,
    summary_table,
)

__all__ = ["add", "run"]


def run(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``escs study``; return the exit status."""
    studies = [
        run_study(
            args.speeds,
            args.occupants,
            args.pedestrians,
            distance=args.distance,
            convention=convention,
            policies=args.policies,
        )
        for convention in convention_list(args.convention)
    ]
    if args.json:
        print_json({"studies": [s.to_dict() for s in studies]}, out)
    else:
        parts = [f"{study_table(s).text()}\n\n{summary_table(s).text()}" for s in studies]
        out.write("\n\n".join(parts) + "\n")
    return 0


def add(commands: Any, name: str) -> None:
    """Add ``study`` and its arguments to the subcommands."""
    p = commands.add_parser(name, help="the paper's parameter study (Tables 8-11) on any grid")
    p.add_argument(
        "--speeds",
        nargs="+",
        type=real_number("speeds", "m/s"),
        default=list(PAPER_SPEEDS),
        help="initial speeds [m/s] (default 12 16 20)",
    )
    p.add_argument(
        "--occupants",
        nargs="+",
        type=whole_number("occupants", " of people"),
        default=list(PAPER_OCCUPANTS),
        help="occupant counts (default 0 1 2)",
    )
    p.add_argument(
        "--pedestrians",
        nargs="+",
        type=whole_number("pedestrians", " of people"),
        default=list(PAPER_PEDESTRIANS),
        help="pedestrian counts (default 0..4)",
    )
    p.add_argument(
        "--distance",
        type=real_number("distance", "m"),
        default=PAPER_DISTANCE,
        help=f"distance along each path to its target [m] (default {PAPER_DISTANCE:g})",
    )
    p.add_argument(
        "--convention",
        default="corrected",
        metavar="NAME",
        help="{corrected,published,both} (default corrected)",
    )
    p.add_argument(
        "--policies",
        nargs="+",
        default=["utilitarian", "deontological"],
        metavar="NAME",
        help="policies to apply (default: utilitarian deontological)",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.set_defaults(run=run)
