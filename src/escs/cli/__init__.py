"""The ``escs`` command line: :func:`main`; a module per command.

Each command's module (``decide``, ``study``, ``reproduce``, ``fit``
for ``fit-stiffness``, ``plan``, ``robustness``, ``sweep``, ``bench``,
``survey``, ``explore``) holds its arguments (``add``), its run (``run``) and its text;
:mod:`escs.cli._common` what they share.

Bad input exits with status 2 and one line on standard error that names the
field, the value and the rule — the same text the library raises.

Examples
--------
>>> main(["decide", "--speed", "20", "--occupants", "2", "--pedestrians", "2", "--json"])
... # doctest: +ELLIPSIS
{...
0
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import TextIO

from escs import __version__
from escs._status import INTERRUPTED
from escs._validation import InputError, RunError, printable
from escs.cli import (
    bench,
    decide,
    explore,
    fit,
    plan,
    reproduce,
    robustness,
    study,
    survey,
    sweep,
)
from escs.cli._common import Parser, Printable, UsageError

__all__ = ["main", "printable"]


def _parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="escs",
        description="Ethical Steering Control System of Pickering & Burnham: predict the "
        "injury severity of each collision option and let an ethical policy choose.",
    )
    parser.add_argument("--version", action="version", version=f"escs {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for add in (
        decide.add,
        study.add,
        reproduce.add,
        fit.add,
        plan.add,
        robustness.add,
        sweep.add,
        survey.add,
        bench.add,
        explore.add,
    ):
        add(commands)
    return parser


def _fail(message: str, status: int = 2) -> int:
    print(f"escs: error: {printable(' '.join(message.split()))}", file=sys.stderr)
    return status


def main(argv: Sequence[str] | None = None, *, stdout: TextIO | None = None) -> int:
    """Run the ``escs`` command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; ``sys.argv[1:]`` by default.
    stdout : file-like, optional
        Where results go; standard output by default.

    Returns
    -------
    int
        Exit status: 0 on success, 1 when work could not finish (a worker
        killed from outside; a goal of ``bench --check`` not met), 2 on bad
        input, 130 on Ctrl-C.
    """
    out = Printable(stdout if stdout is not None else sys.stdout)
    try:
        args = _parser().parse_args(argv)
        status: int = args.run(args, out)
    except UsageError as error:
        return _fail(str(error))
    except RunError as error:
        return _fail(str(error), 1)
    except InputError as error:  # anything else is a bug, and surfaces as one
        return _fail(str(error))
    except KeyboardInterrupt:
        print(INTERRUPTED, file=sys.stderr)
        return 130
    except BrokenPipeError:  # pragma: no cover - e.g. `escs reproduce | head`
        return 0
    return status
