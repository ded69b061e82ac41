"""``escs plan``: every candidate path, and the choice."""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path
from typing import Any, TextIO

from escs._io import check_targets
from escs._validation import InputError, printable, shown
from escs.cli._common import (
    count_phrase,
    plot_target,
    print_json,
    real_number,
    save_figure,
    whole_number,
)
from escs.decision.stages import stage_name
from escs.planning.planner import Candidate, Plan, plan
from escs.planning.scenario import COMMONROAD_GRID_STEP_DEG, GRID_STEP_DEG
from escs.planning.scenario_file import load_scenario, steering_step, with_options
from escs.viz.tables import (
    COST_HEADERS,
    Column,
    Table,
)

__all__ = ["add", "run"]


def _course(candidate: Candidate) -> str:
    """``+0.1484 rad`` for an arc, the intervention for a trajectory."""
    if candidate.steering_angle is None:
        return f"intervention {candidate.intervention:.4f} rad"
    return f"{candidate.steering_angle:+.4f} rad"


def _kind_name(kind: str) -> str:
    """A kind of body as the text shows it: ``road boundary``."""
    return kind.replace("_", " ")


def _contact_name(candidate: Candidate) -> str:
    """What a candidate hits first, as a table shows it."""
    if candidate.contact_kind == "road_boundary":
        return _kind_name(candidate.contact_kind)
    name = f"{candidate.contact_kind} #{candidate.obstacle}"
    if candidate.label is not None:
        name += f" ({candidate.label})"  # the table escapes it
    return name


def _format_plan(result: Plan) -> str:
    s = result.scenario
    named = any(c.steering_angle is None for c in result.candidates)  # trajectories among them
    every = s.contacts == "all"  # the cost is the sum over every contact until rest
    columns = (
        Column("index", "#", "d", "right"),
        *([Column("maneuver", "manoeuvre")] if named else []),
        Column("steering_deg", "steering [deg]", "+.2f", "right"),
        Column("steering_angle", "[rad]", "+.4f", "right"),
        Column("contact", "first contact"),
        *([Column("contacts", "contacts", "d", "right")] if every else []),
        Column("path_length", "at [m]", ".3f", "right"),
        Column("impact_speed", "impact [m/s]", ".3f", "right"),
        *(
            [Column("geometric", "geometric [m/s]", ".3f", "right")]
            if s.distance_mode == "along_path"
            else []
        ),
        Column("severity", "severity"),
        Column("people", "at risk", "d", "right"),
        Column("friction", "friction", "", "right"),
        Column("cost", COST_HEADERS.get(stage_name(s.severity), "cost"), ".4f", "right"),
    )
    rows = []
    for c in result.candidates:
        if c.outcome == "contact":
            contact = _contact_name(c)
            by_speed = c.deformation is None
            unit = "m/s" if by_speed else "m"
            what = "speed" if by_speed else "deformation"
            severity = f"{what} {c.feature_value:.4f} {unit}"
        else:
            contact, severity = f"none: {c.outcome}", ""
        mark = " *" if c.index == result.chosen else ""
        geometric = (
            [c.geometric_impact_speed if c.outcome == "contact" else None]
            if s.distance_mode == "along_path"
            else []
        )
        rows.append(
            (
                c.index,
                *([printable(c.maneuver or "", lines=False)] if named else []),
                None if c.steering_angle is None else math.degrees(c.steering_angle),
                c.steering_angle,
                contact + mark,
                *([len(c.contacts)] if every else []),
                c.path_length,
                c.impact_speed if c.outcome == "contact" else None,
                *geometric,
                severity,
                c.people,
                f"{c.friction_demand:.2f}" + ("" if c.feasible else " !"),
                c.cost,
            )
        )
    title = (
        f"Plan: {printable(s.name, lines=False)}  (convention: {s.convention}, policy: "
        f"{result.policy}, severity: {stage_name(s.severity)}, distance: {s.distance_mode})\n"
        "Vehicle: "
        f"{s.speed:g} m/s, {count_phrase(s.occupants, 'occupant')}"
        + (f", lane {s.lane} of {s.road.lanes}" if s.road is not None else "")
        + f"; {count_phrase(len(s.obstacles), 'obstacle')}; stops after "
        f"{result.chosen_candidate.stop_length:.2f} m; friction "
        + (f"{s.friction:g}" if math.isfinite(s.friction) else "unlimited")
        + " (! marks a path that needs more)"
        + (
            "\nContacts: every one until rest and after it (the cost is their sum, at risk "
            "everyone in any)"
            if every
            else '\nContacts: the first alone (contacts = "first")'
        )
    )
    table = Table("plan", title, columns, tuple(rows)).text()
    decision = result.chosen_candidate
    outcome = decision.outcome if decision.outcome != "contact" else decision.contact_kind
    return (
        f"{table}\n\nDecision: {printable(decision.name, lines=False)} ({_course(decision)}), "
        f"{_kind_name(str(outcome))}, "
        f"cost {decision.cost:.4g} -- {printable(result.reason, lines=False)}"
    )


def _plan_options(args: argparse.Namespace, step: float) -> dict[str, Any]:
    """PlanScenario fields from ``--config``, then the flags."""
    from escs.planning.scenario_file import load_options, plan_options

    options = load_options(args.config) if args.config is not None else {}
    flags = ("occupants", "policy", "convention", "severity", "impact", "friction", "maneuvers")
    grid = ("steering_min_deg", "steering_max_deg", "steering_step_deg")
    options.update(plan_options({key: getattr(args, key) for key in flags + grid}, step=step))
    return options


def run(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``escs plan``; return the exit status."""
    plot = plot_target(args.plot) if args.plot is not None else None
    if args.write_solution is not None:
        solution = Path(args.write_solution)
        if (
            args.write_solution.endswith(("/", "\\"))
            or solution.resolve() == Path(args.file).resolve()
        ):
            raise InputError(
                f"Invalid write-solution {args.write_solution!r}: must name a file, neither a "
                "folder nor the scenario read."
            )
        check_targets(solution.parent, [solution.name], field="write-solution")
    from escs.planning.commonroad import SUFFIXES  # needs no extra: commonroad-io on use

    commonroad = Path(args.file).suffix.lower() in SUFFIXES
    options = _plan_options(args, steering_step(commonroad))
    supplied = None
    if args.candidates is not None:
        from escs.planning.trajectory import load_candidates

        for end in ("min", "max", "step"):
            if getattr(args, f"steering_{end}_deg") is not None:
                raise InputError(
                    f"Invalid steering-{end}-deg {getattr(args, f'steering_{end}_deg'):g}: "
                    "the candidates come from --candidates, not from a steering grid."
                )
        supplied = load_candidates(args.candidates)
    road = None
    if commonroad:
        from escs.planning.commonroad import load_commonroad

        road = load_commonroad(
            args.file,
            planning_problem=args.planning_problem,
            ego=args.ego,
            at=args.at,
            options=options,
            **({} if args.vehicle_type is None else {"vehicle_type": args.vehicle_type}),
        )
        if supplied is not None:
            road = road.with_candidates(supplied)
        scenario = road.scenario
    else:
        for flag, value in (
            ("planning-problem", args.planning_problem),
            ("ego", args.ego),
            ("at", args.at),
            ("write-solution", args.write_solution),
            ("vehicle-type", args.vehicle_type),
        ):
            if value is not None:
                raise InputError(
                    f"Invalid {flag} {shown(value)}: it goes with a CommonRoad scenario "
                    f"(.xml, .pb), not {Path(args.file).name}."
                )
        scenario = with_options(load_scenario(args.file), options)
        if supplied is not None:
            scenario = dataclasses.replace(scenario, steering_angles=(), candidates=supplied)
    result = plan(scenario)
    if road is not None and args.write_solution is not None:
        from escs.planning.commonroad import write_solution

        try:
            write_solution(road, result, args.write_solution)
        except OSError as error:
            raise InputError(
                f"Invalid write-solution {args.write_solution!r}: cannot write there "
                f"({error.strerror or error})."
            ) from None
    if plot is not None:
        from escs.viz.plots import commonroad_figure, plan_figure  # matplotlib only when asked

        figure = commonroad_figure(road, result) if road is not None else plan_figure(result)
        save_figure(figure.figure, *plot, args.plot)
    if args.json:
        data = result.to_dict()
        if road is not None:
            data.update(_commonroad_json(road, result, data))
        else:  # sampled every 0.1 s until the vehicle stops
            rows = data["candidates"]
            for row, motion in zip(rows, result.motions(), strict=True):
                row["trajectory"] = motion
            _planned(result, rows, result.motions(predicted=False))
            data["decision"] = data["candidates"][result.chosen]
        print_json(data, out)
    else:
        out.write(_format_plan(result) + "\n")
    return 0


def _planned(
    result: Plan, rows: list[dict[str, Any]], planned: list[dict[str, list[float]]]
) -> None:
    """Beside a motion through contacts, the candidate as planned."""
    for row, knots, motion in zip(rows, result.after or [None] * len(rows), planned, strict=True):
        if knots is not None:
            row["planned"] = motion


def _commonroad_json(road: Any, result: Plan, data: dict[str, Any]) -> dict[str, Any]:
    """Trajectories and contact points in the scenario's frame."""
    from escs.planning.commonroad import trajectories

    paths = trajectories(road, result)
    for row, path in zip(data["candidates"], paths, strict=True):
        row["trajectory"] = path
        for contact in row["contacts"]:
            if contact["point"] is not None:
                x, y = road.to_world(*contact["point"])
                contact["point"] = [float(x), float(y)]
        row["contact"] = row["contacts"][0] if row["contacts"] else None
    _planned(result, data["candidates"], trajectories(road, result, predicted=False))
    data["decision"] = data["candidates"][result.chosen]
    cx, cy, heading = road.origin
    data["scenario"] = {
        "file": road.source,
        "dt": road.dt,
        "start_step": road.start_step,
        "planning_problem": road.planning_problem,
        "ego": road.ego,
        "start": {"x": cx, "y": cy, "orientation": heading},
    }
    return data


def add(commands: Any, name: str) -> None:
    """Add ``plan`` and its arguments to the subcommands."""
    p = commands.add_parser(
        name,
        help="plan among any number of candidate paths from a scenario file (TOML or CommonRoad "
        "XML or protobuf)",
    )
    p.add_argument(
        "file",
        metavar="SCENARIO",
        help="scenario file: TOML (see examples/), or CommonRoad .xml or .pb (extra 'commonroad')",
    )
    p.add_argument(
        "--plot",
        metavar="FILE",
        help="also draw the road, the obstacles and every path coloured by cost "
        "(.png, .svg or .pdf)",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument(
        "--config",
        metavar="FILE.toml",
        help="planning options: the top-level keys and [planner] of a scenario file, and "
        "[vehicle] occupants, length, width",
    )
    p.add_argument(
        "--occupants", type=whole_number("occupants", " of people"), help="occupants (0..5)"
    )
    p.add_argument("--policy", help="decision policy (default utilitarian)")
    p.add_argument("--convention", help="{corrected,published} (default corrected)")
    p.add_argument("--severity", help="{fuzzy,risk,harm} (default fuzzy)")
    p.add_argument("--impact", help="{oblique,frontal} (default oblique)")
    p.add_argument(
        "--maneuvers",
        help="{arcs,lane-change,all}: the paper's steering angles (default), lane changes to "
        "every other lane with braking straight on, or both",
    )
    p.add_argument(
        "--friction", help='road friction, a number in (0, 10] or "unlimited" (default 1.0)'
    )
    for end, default in (("min", "-10"), ("max", "10"), ("step", f"{GRID_STEP_DEG:g}")):
        p.add_argument(
            f"--steering-{end}-deg",
            type=real_number(f"steering_{end}_deg", "deg"),
            help=f"candidate steering angles: grid {end} [deg] (default {default}"
            + (f"; {COMMONROAD_GRID_STEP_DEG:g} for CommonRoad)" if end == "step" else ")"),
        )
    p.add_argument(
        "--candidates",
        metavar="FILE.json",
        help="plan these candidate trajectories instead of the steering grid: the shape escs "
        'plan --json prints ({"candidates": [{"trajectory": {"time", "x", "y", "orientation", '
        '"velocity"}}]}), in the scenario\'s frame',
    )
    cr = p.add_argument_group("CommonRoad scenarios")
    cr.add_argument(
        "--planning-problem",
        type=whole_number("planning_problem"),
        help="id of the planning problem that starts the vehicle (default the first)",
    )
    cr.add_argument(
        "--ego",
        type=whole_number("ego"),
        metavar="OBSTACLE_ID",
        help="instead, drive this recorded vehicle from --at STEP",
    )
    cr.add_argument(
        "--at", type=whole_number("at"), metavar="STEP", help="time step to take over --ego"
    )
    cr.add_argument(
        "--write-solution",
        metavar="FILE.xml",
        help="write the chosen trajectory as a CommonRoad solution",
    )
    p.add_argument(
        "--vehicle-type",
        metavar="TYPE",
        help="CommonRoad vehicle type whose size and wheelbase the vehicle has, declared in "
        "the solution: FORD_ESCORT, BMW_320i (default), VW_VANAGON, TRUCK",
    )
    p.set_defaults(run=run)
