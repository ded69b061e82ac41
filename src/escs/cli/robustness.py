"""``escs robustness``: how sure a decision is."""

from __future__ import annotations

import argparse
from typing import Any, TextIO

from escs.cli._common import (
    add_model_argument,
    add_scenario_arguments,
    add_severity_argument,
    count_phrase,
    model_of,
    print_json,
    real_number,
    whole_number,
)
from escs.viz.tables import (
    Column,
    Table,
)

__all__ = ["add", "run"]


def run(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``escs robustness``; return the exit status."""
    from escs.analysis.robustness import analyse

    result = analyse(
        args.speed,
        args.occupants,
        args.pedestrians,
        args.distance,
        samples=args.samples,
        speed_sd=args.speed_sd,
        distance_sd=args.distance_sd,
        mass_sd=args.mass_sd,
        stiffness_rsd=args.stiffness_rsd,
        seed=args.seed,
        convention=args.convention,
        confidence=args.confidence,
        policy=args.policy,
        severity=args.severity,
        parameters=model_of(args.model),
    )
    if args.json:
        print_json(result.to_dict(), out)
        return 0
    percent = round(100 * result.confidence)
    drawn = " drawn: --seed repeats it" if args.seed is None else ""
    # A seed matters only where something is drawn: with every sd 0 each sample is nominal.
    seed = f"seed {result.seed}{drawn}" if result.sensitivity else "nothing uncertain"
    rows = [
        (name, result.probabilities[name], *result.intervals[name], result.nominal_costs[name])
        for name in ("barrier", "pedestrians")
    ]
    decisions = Table(
        "robustness",
        f"Robustness of the {result.policy} decision  (convention: {result.convention}, "
        f"severity: {result.severity}, "
        f"{count_phrase(result.samples, 'sample')}, {seed})",
        (
            Column("option", "option"),
            Column("probability", "probability", ".4f", "right"),
            Column("low", f"{percent} % CI low", ".4f", "right"),
            Column("high", "high", ".4f", "right"),
            Column("nominal_cost", "nominal cost", ".4f", "right"),
        ),
        tuple(rows),
    )
    sensitivity = Table(
        "sensitivity",
        "Sensitivity: each uncertain input alone, the others nominal",
        (
            Column("input", "input"),
            Column("flip", "P(decision flips)", ".4f", "right"),
            Column("low", f"{percent} % CI low", ".4f", "right"),
            Column("high", "high", ".4f", "right"),
        ),
        tuple((s.input, s.flip_probability, *s.interval) for s in result.sensitivity),
        note="" if result.sensitivity else "No input is uncertain (every sd is 0).",
    )
    low, high = result.regret_interval
    out.write(
        f"{decisions.text()}\n\nNominal decision: {result.nominal_decision}; expected regret "
        f"{result.expected_regret:.4g} ({percent} % CI {low:.4g} to {high:.4g})\n\n"
        f"{sensitivity.text()}\n"
    )
    return 0


def add(commands: Any, name: str) -> None:
    """Add ``robustness`` and its arguments to the subcommands."""
    p = commands.add_parser(name, help="how sure a decision is when its inputs are only estimates")
    add_scenario_arguments(p, "nominal ")
    p.add_argument(
        "--samples",
        type=whole_number("samples"),
        default=100_000,
        help="samples per analysis (default 100000)",
    )
    p.add_argument(
        "--speed-sd",
        type=real_number("speed_sd", "m/s"),
        default=0.0,
        help="standard deviation of the speed [m/s]",
    )
    p.add_argument(
        "--distance-sd",
        type=real_number("distance_sd", "m"),
        default=0.0,
        help="standard deviation of the distance [m]",
    )
    p.add_argument(
        "--mass-sd",
        type=real_number("mass_sd", "kg"),
        default=0.0,
        help="standard deviation of the laden mass [kg]",
    )
    p.add_argument(
        "--stiffness-rsd",
        type=real_number("stiffness_rsd", "1"),
        default=0.0,
        help="relative standard deviation of the crash stiffness",
    )
    p.add_argument("--seed", type=whole_number("seed"), help="random seed (reproducible runs)")
    p.add_argument(
        "--confidence",
        type=real_number("confidence", "1"),
        default=0.95,
        help="confidence level of the intervals (default 0.95)",
    )
    p.add_argument(
        "--convention",
        default="corrected",
        metavar="NAME",
        help="{corrected,published} (default corrected)",
    )
    p.add_argument(
        "--policy",
        default="utilitarian",
        metavar="NAME",
        help="the policy whose decision is judged, any with a vectorised form (default "
        "utilitarian)",
    )
    add_severity_argument(p)
    add_model_argument(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=run)
