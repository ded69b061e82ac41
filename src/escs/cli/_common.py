"""What every command shares: parser, argument types, JSON."""

from __future__ import annotations

import argparse
import io
import json
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn, TextIO

from escs._io import check_targets, read_text, read_toml
from escs._validation import InputError, printable, require, shown
from escs.parameters import (
    CONVENTIONS,
    MODEL_TABLES,
    PAPER,
    PAPER_DISTANCE,
    Convention,
    ModelParameters,
    check_convention,
    parameters_from,
)

__all__: list[str] = []


class Printable(io.TextIOBase):
    """A text stream that escapes control characters on the way out."""

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream

    def writable(self) -> bool:
        return True

    def write(self, text: str) -> int:
        self._stream.write(printable(text))
        return len(text)

    def flush(self) -> None:
        self._stream.flush()


COMPILING = (
    "escs: compiling the kernels for this machine, once (about a minute); later runs load them"
)
"""Said on a terminal when a run first compiles.

By :func:`announce_compiling`.
"""


def announce_compiling(stream: TextIO) -> None:
    """Say :data:`COMPILING` once if Numba compiles in this process.

    Only on a terminal (``stream.isatty()``): a first run on a machine
    compiles the kernels for a minute, which would otherwise look like a
    hang.  Numba reports a compilation, not a load from its cache, so a
    later run says nothing.  Imports Numba: for the commands that use it.
    Listens once per process, whatever the calls.
    """
    global _LISTENING
    if _LISTENING or not stream.isatty():
        return
    from numba.core import event

    class Once(event.Listener):
        said = False

        def on_start(self, _: event.Event) -> None:
            if not self.said:
                self.said = True
                print(COMPILING, file=stream, flush=True)

        def on_end(self, _: event.Event) -> None:
            pass

    register: Any = event.register  # untyped in Numba
    register("numba:compile", Once())
    _LISTENING = True


_LISTENING = False
"""Whether :func:`announce_compiling` listens in this process."""


class UsageError(Exception):
    """Bad command-line input, reported in one line (status 2)."""


_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(inf|infinity|nan)", re.I)


_NEGATIVE_NUMBER = re.compile(
    r"^-(\d+\.?\d*([eE][+-]?\d+)?|\.\d+([eE][+-]?\d+)?|inf|infinity|nan)$", re.I
)


class Parser(argparse.ArgumentParser):
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        # Let "-inf" and "-1e3" through as values, so that the library can name the rule.
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> NoReturn:
        # "argument --speed: Invalid speed ..." -> "Invalid speed ..."
        head, sep, tail = message.partition(": ")
        if sep and head.startswith("argument ") and tail.startswith("Invalid "):
            message = tail
        elif sep and head.startswith("argument ") and tail.startswith("not allowed with"):
            # "argument --local-cluster: not allowed with argument --scheduler"
            field = head.removeprefix("argument ").split("/")[0].lstrip("-").replace("-", "_")
            other = tail.removeprefix("not allowed with argument ").split("/")[0]
            message = (
                f"Invalid {field}: give either {other} or --{field.replace('_', '-')}, not both."
            )
        raise UsageError(message)


def real_number(field: str, unit: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        if not _NUMBER.fullmatch(text.strip()):
            raise argparse.ArgumentTypeError(
                f"Invalid {field} {shown(text)}: must be a real number [{unit}]."
            )
        return float(text)

    return parse


def whole_number(field: str, noun: str = "") -> Callable[[str], int | float]:
    def parse(text: str) -> int | float:
        if not _NUMBER.fullmatch(text.strip()):
            raise argparse.ArgumentTypeError(
                f"Invalid {field} {shown(text)}: must be a whole number{noun}."
            )
        try:
            return int(text)
        except ValueError:
            value = float(text)  # the library rejects fractional and non-finite counts
            return int(value) if value.is_integer() and abs(value) <= 2**53 else value

    return parse


def convention_list(name: str) -> tuple[Convention, ...]:
    if name == "both":
        return CONVENTIONS
    if name not in CONVENTIONS:
        raise InputError(
            f"Invalid convention {shown(name)}: must be one of {', '.join(CONVENTIONS)}, both."
        )
    return (check_convention(name),)


def print_json(data: Any, out: TextIO) -> None:
    text = json.dumps(data, indent=2, allow_nan=False)  # whole, before anything is written
    out.write(text + "\n")


def count_phrase(count: float, noun: str) -> str:
    """``count`` and ``noun``, plural unless one: ``"1,200 chunks"``."""
    return f"{int(count):,} {noun}{'' if int(count) == 1 else 's'}"


def add_model_argument(p: argparse.ArgumentParser) -> None:
    """``--model FILE.toml``: the car (decide, robustness)."""
    p.add_argument(
        "--model",
        metavar="FILE.toml",
        help="the car: [vehicle], [longitudinal] and [crash] tables changing the paper's "
        "parameters field by field (as a study file's)",
    )


def model_of(path: str | None) -> ModelParameters:
    """The parameters of a ``--model`` file; else the paper's."""
    if path is None:
        return PAPER
    from pathlib import Path

    file = Path(path)

    def read(data: dict[str, Any]) -> ModelParameters:
        for key in data:
            if key not in MODEL_TABLES:
                rule = f"unknown key; allowed: {', '.join(MODEL_TABLES)}"
                raise InputError(f"Invalid {key} {shown(data[key])} in {file.name}: {rule}.")
        return parameters_from(data, file.name)

    return read_toml(read_text(file, "TOML"), file.name, read)


def add_severity_argument(p: argparse.ArgumentParser) -> None:
    """``--severity``: how contacts are costed (decide, robustness)."""
    p.add_argument(
        "--severity",
        default="fuzzy",
        metavar="NAME",
        help="{fuzzy,risk,harm}: the paper's fuzzy cost (default), expected fatalities or "
        "expected MAIS3+ injuries",
    )


def add_scenario_arguments(p: argparse.ArgumentParser, nominal: str) -> None:
    """Figure 1 scenario flags shared by decide and robustness."""
    p.add_argument(
        "--speed",
        required=True,
        type=real_number("speed", "m/s"),
        help=f"{nominal}initial speed when the collision is detected [m/s]",
    )
    p.add_argument(
        "--occupants",
        required=True,
        type=whole_number("occupants", " of people"),
        help="occupants on board (0..5)",
    )
    p.add_argument(
        "--pedestrians",
        required=True,
        type=whole_number("pedestrians", " of people"),
        help="pedestrians on the evasive path (>= 0)",
    )
    p.add_argument(
        "--distance",
        type=real_number("distance", "m"),
        default=PAPER_DISTANCE,
        help=f"{nominal}distance along each path to its target [m] (default {PAPER_DISTANCE:g})",
    )


def add_backend_arguments(p: argparse.ArgumentParser, what: str) -> None:
    """The flags of where a run's parts are computed.

    ``--backend``, ``--workers``, ``--scheduler``, ``--local-cluster``, ``--wait``.
    """
    p.add_argument(
        "--backend", default="local", metavar="NAME", help="{local,processes,dask} (default local)"
    )
    p.add_argument("--workers", type=whole_number("workers"), help="processes (processes backend)")
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler address, e.g. tcp://host:8786 (dask backend)",
    )
    group.add_argument(
        "--local-cluster",
        type=whole_number("local_cluster"),
        metavar="N",
        help="start a Dask LocalCluster of N workers (dask backend)",
    )
    p.add_argument(
        "--wait",
        action="store_true",
        help=f"wait for another {what} writing to DIR instead of exiting",
    )


def backend_options(args: argparse.Namespace) -> dict[str, Any]:
    """``run_sweep``'s and ``run_survey``'s options from the flags."""
    return {
        "backend": args.backend,
        "workers": args.workers,
        "scheduler": args.scheduler,
        "local_cluster": args.local_cluster,
        "wait": args.wait,
    }


def repair_notes(repaired: dict[str, str], retries: int, parts: str) -> list[str]:
    """What a run repaired and the workers it lost, as notes."""
    notes = [
        f"Repaired {printable(name, lines=False)}: {reason}" for name, reason in repaired.items()
    ]
    if retries:
        notes.append(
            f"A worker process died; its {parts} were computed again ({retries} "
            f"{'retry' if retries == 1 else 'retries'})"
        )
    return notes


_PLOT_FORMATS = ("png", "svg", "pdf")


def plot_target(text: str) -> tuple[Path, str]:
    """The file ``--plot`` names and the format its suffix names.

    Checked before any work: a .png, .svg or .pdf file that may be written
    (matplotlib installed, no link or device there).
    """
    target = Path(text)
    suffix = target.suffix.lower().removeprefix(".")
    if not text.strip() or target.is_dir() or text.endswith(("/", "\\")):
        raise InputError(f"Invalid plot {text!r}: must name a .png, .svg or .pdf file.")
    if suffix not in _PLOT_FORMATS:
        raise InputError(
            f"Invalid plot {text!r}: the suffix must be .png, .svg or .pdf (the format written)."
        )
    require("matplotlib", "plot", text)
    check_targets(target.parent, [target.name], field="plot")
    return target, suffix


def save_figure(figure: Any, target: Path, suffix: str, given: str) -> None:
    """Write ``figure`` to ``target`` in ``suffix``'s format, safely."""
    from escs._io import write_bytes

    buffer = io.BytesIO()
    metadata = {"Date": None} if suffix == "svg" else None  # the same bytes on every run
    figure.savefig(buffer, format=suffix, dpi=120, metadata=metadata)
    try:
        write_bytes(target, buffer.getvalue(), field="plot")
    except OSError as error:
        raise InputError(
            f"Invalid plot {given!r}: cannot write there ({error.strerror or error})."
        ) from None
