"""The ``escs`` command line: :func:`main`; a module per command.

Each command's module (:data:`COMMANDS`) holds its arguments (``add``), its
run (``run``) and its text; :mod:`escs.cli._common` what they share.  A
command imports its own module only, so that ``escs decide`` starts without
what ``escs survey`` needs (Numba, Dask); ``escs --help`` imports them all.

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
import importlib
import sys
from collections.abc import Sequence
from types import ModuleType
from typing import TextIO

from escs import __version__
from escs._status import INTERRUPTED
from escs._validation import InputError, RunError, printable
from escs.cli._common import Parser, Printable, UsageError, announce_compiling

__all__ = ["COMMANDS", "INTERPRETED", "main", "printable"]

COMMANDS: dict[str, str] = {
    "decide": "decide",
    "study": "study",
    "reproduce": "reproduce",
    "fit-stiffness": "fit",
    "plan": "plan",
    "robustness": "robustness",
    "sweep": "sweep",
    "survey": "survey",
    "bench": "bench",
    "explore": "explore",
}
"""Each command and its module in :mod:`escs.cli`.

In the order ``--help`` lists them.
"""

INTERPRETED = frozenset({"decide", "fit-stiffness"})
"""The commands that run no compiled kernel: they never import Numba.

The others say on a terminal when their run compiles the kernels
(:func:`~escs.cli._common.announce_compiling`).
"""


def _module(name: str) -> ModuleType:
    """The module of the command ``name`` (a key of :data:`COMMANDS`)."""
    return importlib.import_module(f"{__name__}.{COMMANDS[name]}")


def __getattr__(name: str) -> ModuleType:
    """A command's module, imported when first asked for.

    ``escs.cli.plan`` for ``escs plan``, say.
    """
    if name in COMMANDS.values():
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _parser(argv: Sequence[str]) -> argparse.ArgumentParser:
    """The parser of the command ``argv`` names, or of every command."""
    parser = Parser(
        prog="escs",
        description="Ethical Steering Control System of Pickering & Burnham: predict the "
        "injury severity of each collision option and let an ethical policy choose.",
    )
    parser.add_argument("--version", action="version", version=f"escs {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    named = [argv[0]] if argv and argv[0] in COMMANDS else list(COMMANDS)
    for name in named:
        _module(name).add(commands, name)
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
    arguments = list(sys.argv[1:] if argv is None else argv)
    try:
        args = _parser(arguments).parse_args(arguments)
        if args.command not in INTERPRETED:
            announce_compiling(sys.stderr)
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
