"""``escs decide``: one explained decision."""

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
)
from escs.decision.pipeline import METHODS, Decision, Scenario, decide, grip_note
from escs.decision.policies import POLICIES
from escs.parameters import PAPER_STEERING_ANGLE, check_convention
from escs.viz.tables import (
    decision_table,
)

__all__ = ["add", "run"]


def _format_decision(decision: Decision) -> str:
    s = decision.scenario
    mass = float(s.parameters.vehicle.laden_mass(s.occupants))
    table = decision_table(decision).text()
    scenario = (
        f"Scenario: initial speed {s.speed:g} m/s, {count_phrase(s.occupants, 'occupant')} "
        f"({mass:g} kg), {count_phrase(s.pedestrians, 'pedestrian')}; barrier "
        f"{s.barrier_distance:g} m ahead, pedestrians {s.pedestrian_distance:g} m along the "
        f"path steered at {s.steering_angle:g} rad"
    )
    title, _, body = table.partition("\n\n")
    lines = [title, scenario, "", body, ""]
    crash = decision.option("barrier").crash
    if decision.option("barrier").collided and crash is not None:
        lines += [
            f"Barrier crash (lumped-parameter model): peak deformation "
            f"{float(crash.peak_deformation):.4f} m after {float(crash.time_to_peak):.4f} s, "
            f"peak deceleration {float(crash.peak_acceleration_g):.1f} g, energy "
            f"{float(crash.energy_without_failure_point) / 1e3:.1f} kJ",
            "",
        ]
    grip = grip_note(decision)
    if grip is not None:
        lines += [grip, ""]
    lines.append(f"Decision: {decision.chosen_name} -- {decision.reason}")
    return "\n".join(lines)


def run(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``escs decide``; return the exit status."""
    barrier = args.barrier_distance if args.barrier_distance is not None else args.distance
    walkers = args.pedestrian_distance if args.pedestrian_distance is not None else args.distance
    scenario = Scenario(
        speed=args.speed,
        occupants=args.occupants,
        pedestrians=args.pedestrians,
        barrier_distance=barrier,
        pedestrian_distance=walkers,
        steering_angle=args.steering_angle,
        convention=check_convention(args.convention),
        policy=args.policy,
        severity=args.severity,
        parameters=model_of(args.model),
    )
    decision = decide(scenario, method=args.method)
    if args.json:
        print_json(decision.to_dict(), out)
    else:
        out.write(_format_decision(decision) + "\n")
    return 0


def add(commands: Any, name: str) -> None:
    """Add ``decide`` and its arguments to the subcommands."""
    p = commands.add_parser(name, help="decide one scenario of Figure 1, with explanation")
    add_scenario_arguments(p, "")
    p.add_argument(
        "--barrier-distance",
        type=real_number("barrier_distance", "m"),
        help="distance to the barrier, if not --distance [m]",
    )
    p.add_argument(
        "--pedestrian-distance",
        type=real_number("pedestrian_distance", "m"),
        help="distance along the evasive path to the pedestrians [m]",
    )
    p.add_argument(
        "--steering-angle",
        type=real_number("steering_angle", "rad"),
        default=PAPER_STEERING_ANGLE,
        help=f"steering angle of the evasive path [rad] (default {PAPER_STEERING_ANGLE:g})",
    )
    p.add_argument(
        "--convention",
        default="corrected",
        metavar="NAME",
        help="{corrected,published}: severity/cost convention (default corrected)",
    )
    p.add_argument(
        "--policy",
        default="utilitarian",
        metavar="NAME",
        help=f"{{{','.join(POLICIES)}}}: decision policy (default utilitarian)",
    )
    add_severity_argument(p)
    add_model_argument(p)
    p.add_argument(
        "--method",
        default="closed_form",
        metavar="NAME",
        help=f"{{{','.join(METHODS)}}}: impact speeds from the closed form "
        "(default) or the time-domain simulation",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(run=run)
