"""Command-line interface: ``escs decide``, ``escs study``, ``escs reproduce``.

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
import json
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn, TextIO

from escs import __version__
from escs._io import write_csv, write_json
from escs.parameters import CONVENTIONS, Convention, check_convention
from escs.pipeline import METHODS, Decision, Scenario, decide
from escs.policies import POLICIES
from escs.published import FACTS
from escs.reproduction import Comparison, Reproduction, reproduce
from escs.study import PAPER_OCCUPANTS, PAPER_PEDESTRIANS, PAPER_SPEEDS, Study, run_study

__all__ = ["main"]


class UsageError(Exception):
    """Bad command-line input; reported in one line with exit status 2."""


_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(inf|infinity|nan)", re.I)
_NEGATIVE_NUMBER = re.compile(
    r"^-(\d+\.?\d*([eE][+-]?\d+)?|\.\d+([eE][+-]?\d+)?|inf|infinity|nan)$", re.I
)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        # Let "-inf" and "-1e3" through as values, so that the library can name the rule.
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> NoReturn:
        # "argument --speed: Invalid speed ..." -> "Invalid speed ..."
        head, sep, tail = message.partition(": ")
        if sep and head.startswith("argument ") and tail.startswith("Invalid "):
            message = tail
        raise UsageError(message)


# --------------------------------------------------------------------------------------
# Argument types: parse text, leave the rules to the library
# --------------------------------------------------------------------------------------


def _number(field: str, unit: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        if not _NUMBER.fullmatch(text.strip()):
            raise argparse.ArgumentTypeError(
                f"Invalid {field} {text!r}: must be a real number [{unit}]."
            )
        return float(text)

    return parse


def _count(field: str) -> Callable[[str], int | float]:
    def parse(text: str) -> int | float:
        if not _NUMBER.fullmatch(text.strip()):
            raise argparse.ArgumentTypeError(
                f"Invalid {field} {text!r}: must be a whole number of people."
            )
        try:
            return int(text)
        except ValueError:
            return float(text)  # the library rejects fractional and non-finite counts

    return parse


# --------------------------------------------------------------------------------------
# Plain-text tables
# --------------------------------------------------------------------------------------


def _table(headers: Sequence[str], rows: Sequence[Sequence[str]], right: set[int]) -> str:
    """Align ``rows`` under ``headers``; columns in ``right`` align right."""
    widths = [len(h) for h in headers]
    for row in rows:
        widths = [max(w, len(cell)) for w, cell in zip(widths, row, strict=True)]

    def line(cells: Sequence[str]) -> str:
        parts = [
            cell.rjust(width) if i in right else cell.ljust(width)
            for i, (cell, width) in enumerate(zip(cells, widths, strict=True))
        ]
        return "  ".join(parts).rstrip()

    rule = "  ".join("-" * w for w in widths)
    return "\n".join([line(headers), rule, *(line(row) for row in rows)])


def _g(value: float, digits: int = 4) -> str:
    """Fixed decimals, as the paper prints them."""
    return f"{value:.{digits}f}"


def _percent(value: float) -> str:
    return f"{100 * value:+.3f} %"


def _status(comparison: Comparison) -> str:
    flags = ",".join(comparison.facts)
    mark = {"match": "ok", "explained": "explained", "deviates": "DEVIATES"}[comparison.status]
    return f"{mark} [{flags}]" if flags else mark


def _json(data: Any, out: TextIO) -> None:
    text = json.dumps(data, indent=2, allow_nan=False)  # whole, before anything is written
    out.write(text + "\n")


# --------------------------------------------------------------------------------------
# decide
# --------------------------------------------------------------------------------------


def _people(count: float, noun: str) -> str:
    return f"{int(count)} {noun}{'' if int(count) == 1 else 's'}"


def _format_decision(decision: Decision) -> str:
    s = decision.scenario
    mass = float(s.parameters.vehicle.laden_mass(s.occupants))
    head = (
        f"ESCS decision  (convention: {decision.convention}, policy: {decision.policy}, "
        f"method: {decision.method.replace('_', ' ')})\n"
        f"Scenario: initial speed {s.speed:g} m/s, {_people(s.occupants, 'occupant')} "
        f"({mass:g} kg), {_people(s.pedestrians, 'pedestrian')}; barrier "
        f"{s.barrier_distance:g} m "
        f"ahead, pedestrians {s.pedestrian_distance:g} m along the path steered at "
        f"{s.steering_angle:g} rad"
    )
    rows = []
    for o in decision.options:
        unit = "m" if o.feature == "deformation" else "m/s"
        feature = "peak deformation" if o.feature == "deformation" else "impact speed"
        kind = o.people_kind if o.people != 1 else o.people_kind.rstrip("s")
        name = o.name + (" *" if o.name == decision.decision else "")
        if o.collided:
            mu = "  ".join(f"{label} {_g(value)}" for label, value in o.memberships.items())
            weights = f"{o.weight_low}/{o.weight_high}" + (" exchanged" if o.exchanged else "")
            severity = [
                f"{_g(o.impact_speed)} m/s",
                f"{feature} {_g(o.severity)} {unit}",
                o.segment or "",
                mu,
                f"{o.n_low}/{o.n_high}",
                weights,
            ]
        else:
            severity = [f"none: stops in {o.stopping_distance:.2f} m", "-", "-", "-", "-", "-"]
        rows.append([name, f"{o.steering_angle:g}", f"{o.people} {kind}", *severity, _g(o.cost)])
    table = _table(
        [
            "option",
            "steering [rad]",
            "at risk",
            "impact speed",
            "severity feature",
            "sets",
            "memberships",
            "n_l/n_h",
            "weights",
            "cost",
        ],
        rows,
        right={1, 9},
    )
    barrier = decision.option("barrier")
    crash = barrier.crash
    crash_line = ""
    if barrier.collided and crash is not None:
        crash_line = (
            f"\nBarrier crash (lumped-parameter model): peak deformation "
            f"{float(crash.peak_deformation):.4f} m after {float(crash.time_to_peak):.4f} s, "
            f"peak deceleration {float(crash.peak_acceleration_g):.1f} g, energy "
            f"{float(crash.energy_without_failure_point) / 1e3:.1f} kJ\n"
        )
    return f"{head}\n\n{table}\n{crash_line}\nDecision: {decision.decision} -- {decision.reason}"


def _cmd_decide(args: argparse.Namespace, out: TextIO) -> int:
    barrier = args.barrier_distance if args.barrier_distance is not None else args.distance
    walkers = args.pedestrian_distance if args.pedestrian_distance is not None else args.distance
    scenario = Scenario(
        speed=args.speed,
        occupants=args.occupants,
        pedestrians=args.pedestrians,
        barrier_distance=barrier,
        pedestrian_distance=walkers,
        steering_angle=args.steering_angle,
        convention=args.convention,
        policy=args.policy,
    )
    decision = decide(scenario, method=args.method)
    if args.json:
        _json(decision.to_dict(), out)
    else:
        out.write(_format_decision(decision) + "\n")
    return 0


# --------------------------------------------------------------------------------------
# study
# --------------------------------------------------------------------------------------


def _format_study(study: Study) -> str:
    rows = [
        [
            _g(r.speed, 1),
            str(r.occupants),
            str(r.pedestrians),
            _g(r.impact_speed_barrier),
            _g(r.peak_deformation),
            _g(r.cost_pedestrians),
            _g(r.cost_barrier),
            *(r.decisions[p] for p in study.policies),
        ]
        for r in study.rows
    ]
    table = _table(
        [
            "v0 [m/s]",
            "occupants",
            "pedestrians",
            "impact [m/s]",
            "deformation [m]",
            "cost pedestrians",
            "cost occupants",
            *study.policies,
        ],
        rows,
        right=set(range(7)),
    )
    summary = study.summary()
    occupancies = sorted({r.occupants for r in study.rows})
    sums = _table(
        ["policy", *(f"{n} occupant(s)" for n in occupancies)],
        [[p, *(_g(summary[p][n], 1) for n in occupancies)] for p in study.policies],
        right=set(range(1, len(occupancies) + 1)),
    )
    return (
        f"Study (convention: {study.convention}, distance {study.distance:g} m)\n\n{table}\n\n"
        f"Summed cost of the chosen options (as Table 11)\n\n{sums}"
    )


def _cmd_study(args: argparse.Namespace, out: TextIO) -> int:
    conventions: tuple[Convention, ...] = (
        CONVENTIONS if args.convention == "both" else (check_convention(args.convention),)
    )
    studies = [
        run_study(
            args.speeds,
            args.occupants,
            args.pedestrians,
            distance=args.distance,
            convention=convention,
            policies=args.policies,
        )
        for convention in conventions
    ]
    if args.json:
        _json({"studies": [s.to_dict() for s in studies]}, out)
    else:
        out.write("\n\n".join(_format_study(s) for s in studies) + "\n")
    return 0


# --------------------------------------------------------------------------------------
# reproduce
# --------------------------------------------------------------------------------------


def _comparison_rows(comparisons: Sequence[Comparison], digits: int = 4) -> list[list[str]]:
    return [
        [
            c.source,
            c.quantity,
            _case(c.case),
            f"{c.printed:.{digits}g}" if abs(c.printed) >= 1e4 else _g(c.printed, digits),
            f"{c.computed:.{digits}g}" if abs(c.computed) >= 1e4 else _g(c.computed, digits),
            _percent(c.deviation) if c.printed else f"{c.deviation:+.2g}",
            _status(c),
        ]
        for c in comparisons
    ]


def _case(case: dict[str, float]) -> str:
    short = {"speed": "v0", "occupants": "occ", "pedestrians": "ped"}
    return " ".join(f"{short.get(k, k)}={v:g}" for k, v in case.items())


_COMPARISON_HEADERS = ["source", "quantity", "case", "printed", "computed", "deviation", "status"]


def _format_reproduction(result: Reproduction) -> str:
    parts = [
        "Reproduction of Pickering & Burnham, ESCS",
        "status: ok = within tolerance; explained = outside it for the reason given by the "
        "fact(s) in brackets (listed at the end)",
    ]
    path = result.steered_path
    for convention in result.conventions:
        rows = _comparison_rows(
            result.select("§", convention)
            + result.select("Eq", convention)
            + result.select("Table 7", convention)
        )
        parts.append(
            f"Illustrative example, §2.5 and §4.5 (convention: {convention})\n\n"
            + _table(_COMPARISON_HEADERS, rows, right={3, 4, 5})
        )
    parts.append(
        "Evasive path measured to x = 10 m instead of 10 m of arc (beyond the paper): "
        f"{path.path_length:.3f} m of arc, y = {path.y:.3f} m, impact at "
        f"{path.impact_speed:.4f} m/s instead of {path.impact_speed_along_path:.4f} m/s"
    )
    parts.append(
        "Crash model, Tables 3-4 (SI units: m, J, s, N/m, N)\n\n"
        + _table(
            _COMPARISON_HEADERS,
            _comparison_rows(result.select("Table 3") + result.select("Table 4")),
            right={3, 4, 5},
        )
    )
    for convention in result.conventions:
        comparisons = [
            c
            for c in result.comparisons
            if c.convention == convention and c.source in ("Table 8", "Table 9", "Table 10")
        ]
        parts.append(
            f"Tables 8-10 (convention: {convention})\n\n" + _format_cost_tables(comparisons)
        )
        parts.append(
            f"Table 11 (convention: {convention})\n\n"
            + _table(
                _COMPARISON_HEADERS,
                _comparison_rows(result.select("Table 11", convention), digits=1),
                right={3, 4, 5},
            )
        )
    parts.append(_format_decisions(result))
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


def _format_cost_tables(comparisons: Sequence[Comparison]) -> str:
    """One line per printed row: pedestrians' and occupants' cost side by side."""
    pairs: dict[tuple[str, str], dict[str, Comparison]] = {}
    for c in comparisons:
        pairs.setdefault((c.source, _case(c.case)), {})[c.quantity] = c
    rows = []
    for (source, case), by_quantity in pairs.items():
        cells = [source, case]
        for quantity in ("cost_pedestrians", "cost_occupants"):
            c = by_quantity[quantity]
            deviation = _percent(c.deviation) if c.printed else f"{c.deviation:+.2g}"
            cells += [_g(c.printed), _g(c.computed), deviation, _status(c)]
        rows.append(cells)
    headers = ["source", "case"]
    for who in ("pedestrians", "occupants"):
        headers += [f"{who}: printed", "computed", "deviation", "status"]
    return _table(headers, rows, right={2, 3, 4, 6, 7, 8})


def _format_decisions(result: Reproduction) -> str:
    conventions = list(CONVENTIONS)
    rows = []
    for d in result.decisions:
        cells = [
            _g(d.speed, 1),
            str(d.occupants),
            str(d.pedestrians),
            *(d.decisions[c]["utilitarian"] for c in conventions),
            d.decisions[conventions[0]]["deontological"],
            d.text_claim or "",
            ",".join(d.facts),
        ]
        rows.append(cells)
    return (
        "Decisions of the study under both conventions (rows where they differ, or where "
        "the paper's text disagrees with its tables, carry facts)\n\n"
        + _table(
            [
                "v0 [m/s]",
                "occupants",
                "pedestrians",
                *(f"utilitarian ({c})" for c in conventions),
                "deontological",
                "paper's text says",
                "facts",
            ],
            rows,
            right={0, 1, 2},
        )
    )


def _write_reproduction(result: Reproduction, directory: Path) -> list[Path]:
    written = [write_json(directory / "reproduction.json", result.to_dict())]
    written.append(
        write_csv(
            directory / "comparisons.csv",
            [
                "source",
                "quantity",
                "case",
                "convention",
                "printed",
                "computed",
                "deviation",
                "rtol",
                "atol",
                "status",
                "facts",
            ],
            (
                [
                    c.source,
                    c.quantity,
                    _case(c.case),
                    c.convention or "",
                    repr(c.printed),
                    repr(c.computed),
                    repr(c.deviation),
                    c.rtol,
                    c.atol,
                    c.status,
                    " ".join(c.facts),
                ]
                for c in result.comparisons
            ),
        )
    )
    for convention, study in result.studies.items():
        written.append(
            write_csv(
                directory / f"study-{convention}.csv",
                [
                    "speed",
                    "occupants",
                    "pedestrians",
                    "impact_speed_barrier",
                    "impact_speed_pedestrians",
                    "peak_deformation",
                    "cost_barrier",
                    "cost_pedestrians",
                    *(f"decision_{p}" for p in study.policies),
                ],
                (
                    [
                        r.speed,
                        r.occupants,
                        r.pedestrians,
                        repr(r.impact_speed_barrier),
                        repr(r.impact_speed_pedestrians),
                        repr(r.peak_deformation),
                        repr(r.cost_barrier),
                        repr(r.cost_pedestrians),
                        *(r.decisions[p] for p in study.policies),
                    ]
                    for r in study.rows
                ),
            )
        )
    return written


def _check_out(text: str) -> None:
    if not text.strip():
        raise ValueError(f"Invalid out {text!r}: must name a directory.")
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise ValueError(f"Invalid out {text!r}: must be a directory, not a file.")


def _cmd_reproduce(args: argparse.Namespace, out: TextIO) -> int:
    conventions: tuple[Convention, ...] = (
        CONVENTIONS if args.convention == "both" else (check_convention(args.convention),)
    )
    if args.out is not None:
        _check_out(args.out)
    result = reproduce(conventions)
    if args.out is not None:
        try:
            _write_reproduction(result, Path(args.out))
        except OSError as error:
            raise ValueError(
                f"Invalid out {args.out!r}: cannot write there ({error.strerror or error})."
            ) from None
    if args.json:
        _json(result.to_dict(), out)
    else:
        out.write(_format_reproduction(result) + "\n")
    return 0


# --------------------------------------------------------------------------------------
# main
# --------------------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="escs",
        description="Ethical Steering Control System of Pickering & Burnham: predict the "
        "injury severity of each collision option and let an ethical policy choose.",
    )
    parser.add_argument("--version", action="version", version=f"escs {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    convention_help = "{corrected,published}: severity/cost convention (default corrected)"
    policy_help = f"{{{','.join(POLICIES)}}}: decision policy (default utilitarian)"

    p = commands.add_parser("decide", help="decide one scenario of Figure 1, with explanation")
    p.add_argument(
        "--speed",
        required=True,
        type=_number("speed", "m/s"),
        help="initial speed when the collision is detected [m/s]",
    )
    p.add_argument(
        "--occupants", required=True, type=_count("occupants"), help="occupants on board (0..5)"
    )
    p.add_argument(
        "--pedestrians",
        required=True,
        type=_count("pedestrians"),
        help="pedestrians on the evasive path (>= 0)",
    )
    p.add_argument(
        "--distance",
        type=_number("distance", "m"),
        default=10.0,
        help="distance along each path to its target [m] (default 10)",
    )
    p.add_argument(
        "--barrier-distance",
        type=_number("barrier_distance", "m"),
        help="distance to the barrier, if not --distance [m]",
    )
    p.add_argument(
        "--pedestrian-distance",
        type=_number("pedestrian_distance", "m"),
        help="distance along the evasive path to the pedestrians [m]",
    )
    p.add_argument(
        "--steering-angle",
        type=_number("steering_angle", "rad"),
        default=0.15,
        help="steering angle of the evasive path [rad] (default 0.15)",
    )
    p.add_argument("--convention", default="corrected", metavar="NAME", help=convention_help)
    p.add_argument("--policy", default="utilitarian", metavar="NAME", help=policy_help)
    p.add_argument(
        "--method",
        default="closed_form",
        metavar="NAME",
        help=f"{{{','.join(METHODS)}}}: impact speeds from the closed form "
        "(default) or the time-domain simulation",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(run=_cmd_decide)

    p = commands.add_parser("study", help="the paper's parameter study (Tables 8-11) on any grid")
    p.add_argument(
        "--speeds",
        nargs="+",
        type=_number("speeds", "m/s"),
        default=list(PAPER_SPEEDS),
        help="initial speeds [m/s] (default 12 16 20)",
    )
    p.add_argument(
        "--occupants",
        nargs="+",
        type=_count("occupants"),
        default=list(PAPER_OCCUPANTS),
        help="occupant counts (default 0 1 2)",
    )
    p.add_argument(
        "--pedestrians",
        nargs="+",
        type=_count("pedestrians"),
        default=list(PAPER_PEDESTRIANS),
        help="pedestrian counts (default 0..4)",
    )
    p.add_argument(
        "--distance",
        type=_number("distance", "m"),
        default=10.0,
        help="distance along each path to its target [m] (default 10)",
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
    p.set_defaults(run=_cmd_study)

    p = commands.add_parser(
        "reproduce", help="every printed value of the paper beside the computed one"
    )
    p.add_argument(
        "--convention",
        default="both",
        metavar="NAME",
        help="{corrected,published,both}: conventions to compare (default both)",
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        help="also write reproduction.json and CSV tables into DIR",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.set_defaults(run=_cmd_reproduce)
    return parser


def _fail(message: str) -> int:
    print(f"escs: error: {' '.join(message.split())}", file=sys.stderr)
    return 2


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
        Exit status: 0 on success, 2 on bad input.
    """
    out = stdout if stdout is not None else sys.stdout
    try:
        args = _parser().parse_args(argv)
        for name in ("convention",):
            value = getattr(args, name, None)
            if value == "both" and args.command == "decide":
                raise ValueError("Invalid convention 'both': must be one of corrected, published.")
            if value not in (None, "both"):
                check_convention(value)
        status: int = args.run(args, out)
    except UsageError as error:
        return _fail(str(error))
    except (ValueError, TypeError) as error:
        # The library's own messages start with "Invalid"; anything else is a bug.
        if not str(error).startswith("Invalid "):
            raise
        return _fail(str(error))
    except BrokenPipeError:  # pragma: no cover - e.g. `escs reproduce | head`
        return 0
    return status
