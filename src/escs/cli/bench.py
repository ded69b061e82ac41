"""``escs bench``: the speed goals, measured."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any, TextIO

from escs._validation import require
from escs.cli._common import (
    count_phrase,
    plot_target,
    print_json,
    save_figure,
    whole_number,
)

__all__ = ["add", "run"]


def _progress(part: str) -> None:
    """Each part as it starts, on standard error (a minute a run)."""
    print(f"escs bench: measuring {part}", file=sys.stderr, flush=True)


def _measured(measured: float, target: float, met: bool) -> str:
    """A measurement with the digits that tell it from its target.

    Three significant digits, more where a missed goal would read as equal
    to its target (``50 us <= 50 us NOT MET``).
    """
    for digits in range(3, 10):
        text = f"{measured:.{digits}g}"
        if met or float(text) != target:
            return text
    return repr(measured)


def run(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``escs bench``; return the exit status."""
    from escs.analysis.bench import run_bench  # compiles the batch kernel on first use

    plot = None
    if args.plot is not None:  # before any work: the scaling plans need CommonRoad
        plot = plot_target(args.plot)
        require("commonroad_dc", "plot", args.plot)
    result = run_bench(
        args.scenarios,
        repeats=args.repeats,
        reference=not args.no_reference,
        busy=args.busy,
        explorer=not args.no_explorer,
        progress=_progress,
    )
    status = 1 if args.check and not result.met else 0
    if plot is not None:
        from escs.viz.plots import scaling_figure

        save_figure(scaling_figure(result.scaling).figure, *plot, args.plot)
    if args.json:
        print_json(result.to_dict(), out)
        return status
    verdict = {goal.name: "met" if goal.met else "NOT MET" for goal in result.goals}
    lines = [
        f"escs bench ({count_phrase(result.scenarios, 'scenario')} per batch run, "
        f"{count_phrase(args.repeats, 'alternating pair')}; medians; ratios from this run)",
        "",
        f"batch evaluate, 1 thread: {result.evaluate_rate / 1e6:7.2f} M scenarios/s"
        f"  ({result.threads} threads: {result.thread_speedup:.2f} x"
        f"{'; another process keeps a core busy' if args.busy else ''}),"
        " into outputs written before",
        f"numpy copy, same bytes: {result.copy_rate / 1e6:9.2f} M scenarios/s,"
        " into arrays written before",
        f"ratio                 : {100 * result.evaluate_ratio:9.1f} %",
        f"batch into new outputs: {result.fresh_rate / 1e6:9.2f} M scenarios/s"
        " (the system zeroes their pages first)",
        f"plan, 41 paths:           {result.plan_time * 1e3:9.3f} ms planned again, "
        f"{result.new_plan_time * 1e3:.3f} ms a new scenario each time",
    ]
    if not args.no_reference:
        lines.append(f"plan_reference, 41 paths: {result.reference_time * 1e3:9.1f} ms")
    if math.isfinite(result.commonroad_time):
        lines.append(
            f"CommonRoad, 20 moving road users, 81 paths: escs plan "
            f"{result.commonroad_time * 1e3:.1f} ms; drivability checker, the same collision "
            f"queries alone: {result.checker_time * 1e3:.1f} ms"
        )
        lines.append(
            f"Real CommonRoad scenarios (the shipped ones): escs plan / checker "
            f"{result.real_ratio:.2f} x (median); survey {result.survey_rate:.1f} situations/s "
            "in one process, reading included"
        )
    else:
        lines.append("CommonRoad: not measured (install the extra 'commonroad')")
    if result.scaling:
        lines += [
            "",
            "Synthetic CommonRoad road, escs beside the drivability checker (medians):",
            f"{'movers':>7} {'candidates':>10} {'first contact':>14} {'every contact':>14} "
            f"{'checker':>10}",
        ]
        lines += [
            f"{p.movers:>7,} {p.candidates:>10,} {p.first * 1e3:>11.1f} ms "
            f"{p.every * 1e3:>11.1f} ms {p.checker * 1e3:>7.1f} ms"
            for p in result.scaling
        ]
    if math.isfinite(result.lane_change_time):
        lines.append(
            f"20 moving road users: 27 lane changes {result.lane_change_time * 1e3:.2f} ms; "
            f"1,000 supplied trajectories of 50 samples {result.trajectories_time * 1e3:.1f} ms"
        )
    if math.isfinite(result.explore_decide_time):
        uploads = "; ".join(
            f"{name} ({size / 1e3:.0f} kB) {seconds * 1e3:.0f} ms"
            for name, size, seconds in result.explore_uploads
        )
        lines.append(
            f"escs explore in Chromium, input to updated page: Decide "
            f"{result.explore_decide_time * 1e3:.1f} ms, TOML plans "
            f"{result.explore_plan_time * 1e3:.1f} ms, "
            + (
                f"CommonRoad uploads, each file read anew: {uploads}"
                if uploads
                else "CommonRoad uploads not measured (install the extra 'commonroad')"
            )
        )
    elif result.explore_failure:
        lines.append(f"escs explore: not measured ({result.explore_failure})")
    elif not args.no_explorer:
        from escs.analysis.browser import missing

        lines.append(f"escs explore: not measured (needs {missing() or 'its server'})")
    lines += ["", f"{'goal':<20} {'measured':>12} {'target':>12}  verdict"]
    for goal in result.goals:
        sign = ">=" if goal.at_least else "<="
        lines.append(
            f"{goal.name:<20} {_measured(goal.measured, goal.target, goal.met):>9} {goal.unit:<2} "
            f"{sign} {goal.target:>6g} "
            f"{goal.unit:<2}  {verdict[goal.name]}"
        )
    missed = [goal.name for goal in result.goals if not goal.met]
    lines += [
        "",
        "Verdict: every goal met"
        if not missed
        else f"Verdict: {len(missed)} of {len(result.goals)} goals not met ({', '.join(missed)})",
    ]
    out.write("\n".join(lines) + "\n")
    return status


def add(commands: Any, name: str) -> None:
    """Add ``bench`` and its arguments to the subcommands."""
    p = commands.add_parser(name, help="measure the speed goals (ratios within one run)")
    p.add_argument(
        "--scenarios",
        type=whole_number("scenarios"),
        default=1 << 22,
        help="scenarios per batch run (1000..16777216; default 4194304)",
    )
    p.add_argument(
        "--repeats",
        type=whole_number("repeats"),
        default=5,
        help="timed runs per measurement, after one untimed (1..1000; default 5)",
    )
    p.add_argument(
        "--check", action="store_true", help="exit with status 1 when a goal is not met"
    )
    p.add_argument(
        "--no-reference",
        action="store_true",
        help="skip the integrator-based planner (saves a few seconds)",
    )
    p.add_argument(
        "--no-explorer",
        action="store_true",
        help="skip timing escs explore in Chromium (saves about 20 s)",
    )
    p.add_argument(
        "--busy",
        action="store_true",
        help="keep one core busy with another process while measuring",
    )
    p.add_argument(
        "--plot",
        metavar="FILE",
        help="draw the scaling plans beside the checker (.png, .svg or .pdf; needs the "
        "'commonroad' and 'report' extras)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=run)
