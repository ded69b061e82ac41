"""``escs fit-stiffness``: stiffness from a barrier-test pulse."""

from __future__ import annotations

import argparse
from typing import Any, TextIO

from escs.analysis.crashtest import fit_crash_test, read_crash_csv
from escs.cli._common import (
    print_json,
    real_number,
)
from escs.viz.tables import (
    fit_tables,
)

__all__ = ["add", "run"]


def run(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``escs fit-stiffness``; return the exit status."""
    test = read_crash_csv(args.file, mass=args.mass, speed=args.speed)
    fit = fit_crash_test(test, mass=args.mass, speed=args.speed)
    if args.json:
        print_json(fit.to_dict(), out)
    else:
        out.write("\n\n".join(table.text() for table in fit_tables(fit)) + "\n")
    return 0


def add(commands: Any, name: str) -> None:
    """Add ``fit-stiffness`` and its arguments to the subcommands."""
    p = commands.add_parser(
        name,
        help="fit the crash model's failure point and stiffness (Eqs. 6-7) to a CSV file",
    )
    p.add_argument(
        "file",
        metavar="FILE.csv",
        help="columns deformation [m] and force [N], or time [s] and "
        "acceleration [m/s^2] (a crash pulse, negative while crushing)",
    )
    p.add_argument(
        "--mass",
        type=real_number("mass", "kg"),
        help="test mass [kg] (needed for a pulse and for the model comparison)",
    )
    p.add_argument(
        "--speed",
        type=real_number("speed", "m/s"),
        help="impact speed [m/s] (needed for a pulse and for the model comparison)",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.set_defaults(run=run)
