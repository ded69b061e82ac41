"""``escs explore``: the browser explorer on this machine."""

from __future__ import annotations

import argparse
import sys
from typing import Any, TextIO

from escs._validation import InputError, require, shown
from escs.cli._common import (
    whole_number,
)

__all__ = ["add", "run"]


def run(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``escs explore``; return the exit status."""
    require("starlette", "command", "explore")
    require("uvicorn", "command", "explore")
    port = args.port
    if not isinstance(port, int) or not 1 <= port <= 65535:
        raise InputError(f"Invalid port {shown(port)}: must be a whole number in 1..65535.")
    from escs.explore import serve

    def say(text: str) -> None:
        out.write(text + "\n")
        out.flush()

    try:
        serve(args.host, port, browser=not args.no_browser, say=say)
    except KeyboardInterrupt:
        print("escs: explore stopped (Ctrl-C)", file=sys.stderr)
        return 130
    return 0


def add(commands: Any, name: str) -> None:
    """Add ``explore`` and its arguments to the subcommands."""
    p = commands.add_parser(
        name, help="explore decisions, plans and the decision map in a browser"
    )
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to serve on (default 127.0.0.1: this machine only)",
    )
    p.add_argument("--port", type=whole_number("port"), default=8050, help="port (default 8050)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.set_defaults(run=run)
