"""The paper's figures and a decision map (outer layer).

Each function returns a :class:`Plot`: the matplotlib figure and the data it
drew, so that tests and users can check the numbers behind every picture.
Figures are built with the object-oriented API (:class:`matplotlib.figure.Figure`),
never through ``pyplot``, so no display or global backend is involved.

Examples
--------
>>> plot = trajectories()
>>> round(plot.data["barrier"]["impact_speed"], 2)
17.32
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
from matplotlib import colormaps
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Polygon, Rectangle
from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator

from escs._validation import check_count, check_positive
from escs.analysis.study import PAPER_OCCUPANTS, PAPER_PEDESTRIANS, PAPER_SPEEDS
from escs.decision.pipeline import evaluate_options
from escs.decision.policies import utilitarian_index
from escs.decision.stages import stage_name
from escs.kernel.formulas import STANDARD_GRAVITY
from escs.model.crash import barrier_crash, crash_pulse
from escs.model.dynamics import path_position, simulate
from escs.model.risk import pedestrian_fatality_risk
from escs.model.severity import PEDESTRIAN_INJURY_TABLE, memberships_unchecked
from escs.parameters import (
    CONVENTIONS,
    PAPER,
    PAPER_DISTANCE,
    PAPER_LANE_WIDTH,
    PAPER_STEERING_ANGLE,
    SEVERITY_LABELS,
    Convention,
    CrashModel,
    FuzzyUniverse,
    ModelParameters,
    check_convention,
)
from escs.planning.geometry import vehicle_corners
from escs.planning.planner import Plan

__all__ = [
    "Plot",
    "commonroad_figure",
    "cost_curves",
    "crash_response",
    "decision_map",
    "fuzzy_universes",
    "injury_table",
    "paper_figures",
    "plan_figure",
    "scaling_figure",
    "survey_figure",
    "sweep_map",
    "trajectories",
]

_STYLE = {"corrected": "-", "published": "--"}
_OPTION_COLOURS = {"barrier": "tab:blue", "pedestrians": "tab:red"}


@dataclass(frozen=True, slots=True)
class Plot:
    """A figure and the data drawn on it.

    Attributes
    ----------
    name : str
        File stem, e.g. ``"figure-04-trajectories"``.
    title : str
        Caption.
    figure : matplotlib.figure.Figure
        The figure.
    data : dict
        The numbers drawn, by name (SI units).
    """

    name: str
    title: str
    figure: Figure
    data: dict[str, Any] = field(default_factory=dict)


def _figure(width: float, height: float) -> Figure:
    return Figure(figsize=(width, height), layout="constrained")


# --------------------------------------------------------------------------------------
# Figure 4: braking and steering response
# --------------------------------------------------------------------------------------


def trajectories(
    speed: float = 20.0,
    *,
    occupants: int = 2,
    distance: float = PAPER_DISTANCE,
    steering_angle: float = PAPER_STEERING_ANGLE,
    parameters: ModelParameters = PAPER,
) -> Plot:
    """Figure 4: x-t, speed-t and x-y of both paths up to impact.

    Parameters
    ----------
    speed : float, optional
        Initial speed [m/s].
    occupants : int, optional
        Occupants on board (sets the mass).
    distance : float, optional
        Distance along each path to its target [m].
    steering_angle : float, optional
        Steering angle of the evasive path [rad].
    parameters : ModelParameters, optional
        Model parameters.

    Returns
    -------
    Plot
        ``data[option]`` holds ``time``, ``x``, ``y``, ``speed`` arrays and the
        ``impact_speed``, ``impact_time``, ``impact_x``, ``impact_y`` of each
        option (``"barrier"`` on course, ``"pedestrians"`` steered).

    Raises
    ------
    ValueError
        If an input is out of range.
    """
    mass = float(parameters.vehicle.laden_mass(occupants))
    data: dict[str, Any] = {}
    for name, angle in (("barrier", 0.0), ("pedestrians", steering_angle)):
        run = simulate(
            speed,
            distance=distance,
            steering_angle=angle,
            mass=mass,
            wheelbase=parameters.vehicle.wheelbase,
            longitudinal=parameters.longitudinal,
            max_step=0.005,
        )
        data[name] = {
            "time": run.time,
            "x": run.x,
            "y": run.y,
            "speed": run.speed,
            "collided": run.collided,
            "impact_speed": run.impact_speed,
            "impact_time": run.impact_time,
            "impact_x": float(run.x[-1]),
            "impact_y": float(run.y[-1]),
        }
    figure = _figure(11.0, 7.0)
    grid = figure.add_gridspec(2, 2)
    ax_x, ax_v = figure.add_subplot(grid[0, 0]), figure.add_subplot(grid[0, 1])
    ax_xy = figure.add_subplot(grid[1, :])
    for name, run_data in data.items():
        colour = _OPTION_COLOURS[name]
        label = f"{name} (steering {0.0 if name == 'barrier' else steering_angle:g} rad)"
        ax_x.plot(run_data["time"], run_data["x"], color=colour, label=label)
        ax_v.plot(run_data["time"], run_data["speed"], color=colour, label=label)
        ax_xy.plot(run_data["x"], run_data["y"], color=colour, label=label)
        if run_data["collided"]:
            ax_v.plot(run_data["impact_time"], run_data["impact_speed"], "o", color=colour)
            # The impact is the last, slowest point (lower right): the label goes to
            # its left and below the line, which rises to the left, so it stays inside.
            ax_v.annotate(
                f"{run_data['impact_speed']:.2f} m/s",
                (run_data["impact_time"], run_data["impact_speed"]),
                textcoords="offset points",
                xytext=(-8, -4 if name == "barrier" else -17),
                ha="right",
                va="top",
                color=colour,
            )
            ax_xy.plot(run_data["impact_x"], run_data["impact_y"], "x", color=colour, ms=10)
    ax_x.set(xlabel="time [s]", ylabel="x displacement [m]", title="Displacement")
    ax_v.set(xlabel="time [s]", ylabel="speed [m/s]", title="Speed (reference 0 on detection)")
    ax_v.margins(y=0.2)  # room for the two impact labels below the slowest point
    ax_x.legend(loc="upper left")
    ax_v.legend(
        loc="upper right",
        fontsize="small",
        title="both paths brake alike" if len(data) == 2 else None,
    )
    # Road: two lanes, the vehicle starts centred in the lower one.
    reach = max(float(np.max(d["x"])) for d in data.values()) + 2.0
    for lane in range(2):
        ax_xy.axhline(-PAPER_LANE_WIDTH / 2 + lane * PAPER_LANE_WIDTH, color="0.6", lw=1, ls="--")
    ax_xy.axhline(-PAPER_LANE_WIDTH / 2, color="0.3", lw=2)
    ax_xy.axhline(1.5 * PAPER_LANE_WIDTH, color="0.3", lw=2)
    ax_xy.add_patch(
        Rectangle(
            (distance, -PAPER_LANE_WIDTH / 2),
            0.5,
            PAPER_LANE_WIDTH,
            color="0.2",
            label="rigid barrier",
        )
    )
    walkers = path_position(distance, steering_angle, wheelbase=parameters.vehicle.wheelbase)
    ax_xy.plot(
        float(walkers.x), float(walkers.y), "^", color="tab:red", ms=11, label="pedestrians"
    )
    ax_xy.set(
        xlabel="x [m]",
        ylabel="y [m]",
        title=f"Paths on two {PAPER_LANE_WIDTH:g} m lanes (x: impact)",
        xlim=(-1.0, max(reach, distance + 2.0)),
        ylim=(-PAPER_LANE_WIDTH / 2 - 0.5, 1.5 * PAPER_LANE_WIDTH + 0.5),
        aspect="equal",
    )
    ax_xy.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small")
    data["barrier_position"] = {"x": distance, "width": PAPER_LANE_WIDTH}
    data["pedestrian_position"] = {"x": float(walkers.x), "y": float(walkers.y)}
    figure.suptitle(
        f"Figure 4: emergency braking from {speed:g} m/s, targets {distance:g} m along each path"
    )
    return Plot("figure-04-trajectories", "Figure 4: braking and steering response", figure, data)


# --------------------------------------------------------------------------------------
# Figures 8 and 10: the lumped-parameter crash
# --------------------------------------------------------------------------------------


def crash_response(
    speed: float = 15.6464,
    mass: float = 1247.0,
    *,
    crash: CrashModel = PAPER.crash,
    name: str = "figure-08-crash-model",
    title: str = "Figure 8: lumped-parameter model of the Table 2 crash",
    deformation_data: npt.ArrayLike | None = None,
    force_data: npt.ArrayLike | None = None,
) -> Plot:
    """Figures 8 and 10: the lumped-parameter crash.

    Parameters
    ----------
    speed : float, optional
        Impact speed; Table 2's 15.6464 m/s by default [m/s].
    mass : float, optional
        Laden mass; Table 2's 1247 kg by default [kg].
    crash : CrashModel, optional
        Lumped-parameter model.
    name, title : str, optional
        File stem and caption.
    deformation_data, force_data : array_like, optional
        Measured force-deformation points to draw beside the fitted line
        [m], [N].

    Returns
    -------
    Plot
        ``data`` holds ``time``, ``deformation``, ``acceleration`` arrays, the
        ``peak_deformation``, ``time_to_peak``, ``peak_acceleration`` and the
        line ``force_line`` over ``deformation_line``.

    Raises
    ------
    ValueError
        If an input is out of range.
    """
    pulse = crash_pulse(speed, mass, crash=crash, samples=401)
    outcome = barrier_crash(speed, mass, crash=crash)
    delta = float(outcome.peak_deformation)
    line = np.linspace(0.0, max(delta, 1e-9), 50)
    force_line = crash.failure_point + crash.stiffness * line  # Eq. (6)
    data: dict[str, Any] = {
        "time": pulse.time,
        "deformation": pulse.deformation,
        "acceleration": pulse.acceleration,
        "peak_deformation": delta,
        "time_to_peak": float(outcome.time_to_peak),
        "peak_acceleration": float(outcome.peak_acceleration),
        "deformation_line": line,
        "force_line": force_line,
    }
    figure = _figure(11.0, 7.0)
    ax_d, ax_a, ax_f = (figure.add_subplot(2, 2, i) for i in (1, 2, 3))
    ax_d.plot(pulse.time * 1e3, pulse.deformation, color="tab:blue", label="LPM")
    ax_d.axhline(crash.designed_deformation, color="0.5", ls=":", label="designed deformation")
    ax_d.plot(data["time_to_peak"] * 1e3, delta, "o", color="tab:blue")
    ax_d.annotate(
        f"{delta:.4f} m",
        (data["time_to_peak"] * 1e3, delta),
        textcoords="offset points",
        xytext=(-60, -14),
    )
    ax_d.set(xlabel="time [ms]", ylabel="deformation [m]", title="Deformation")
    ax_d.legend(loc="lower right", fontsize="small")
    ax_a.plot(pulse.time * 1e3, pulse.acceleration / STANDARD_GRAVITY, color="tab:orange")
    ax_a.set(xlabel="time [ms]", ylabel="acceleration [g]", title="Acceleration")
    ax_f.plot(
        line,
        force_line / 1e3,
        color="tab:green",
        label=f"f = {crash.failure_point / 1e3:.2f} kN + {crash.stiffness / 1e3:.1f} kN/m δ",
    )
    if deformation_data is not None and force_data is not None:
        measured_d = np.asarray(deformation_data, dtype=np.float64)
        measured_f = np.asarray(force_data, dtype=np.float64)
        ax_f.plot(measured_d, measured_f / 1e3, ".", color="0.4", ms=3, label="data")
        data["deformation_data"] = measured_d
        data["force_data"] = measured_f
    ax_f.set(xlabel="deformation [m]", ylabel="force [kN]", title="Force against deformation")
    ax_f.legend(loc="upper left", fontsize="small")
    ax_text = figure.add_subplot(2, 2, 4)
    ax_text.axis("off")
    ax_text.text(
        0.0,
        0.9,
        "\n".join(
            [
                f"impact speed  {speed:.4f} m/s",
                f"mass          {mass:.0f} kg",
                f"stiffness     {crash.stiffness / 1e3:.1f} kN/m",
                f"peak deformation  {delta:.4f} m",
                f"time to peak      {data['time_to_peak']:.4f} s",
                f"peak acceleration {data['peak_acceleration'] / STANDARD_GRAVITY:.1f} g",
                f"energy (with f_p) {float(outcome.energy_with_failure_point) / 1e3:.1f} kJ",
                f"energy (no f_p)   {float(outcome.energy_without_failure_point) / 1e3:.1f} kJ",
            ]
        ),
        family="monospace",
        va="top",
    )
    figure.suptitle(title)
    return Plot(name, title, figure, data)


# --------------------------------------------------------------------------------------
# Figures 9 and 11: the fuzzy universes
# --------------------------------------------------------------------------------------


def _draw_universe(
    ax: Any, universe: FuzzyUniverse, value: float | None, convention: Convention
) -> dict[str, Any]:
    centres = np.array(universe.peaks)
    spacing = universe.spacing
    grid = np.linspace(universe.lower - spacing, universe.upper + spacing, 801)
    segment, lower, higher = memberships_unchecked(grid, universe, convention == "corrected")
    degrees = np.zeros((grid.size, len(SEVERITY_LABELS)))
    np.put_along_axis(degrees, segment[:, None], lower[:, None], axis=-1)
    np.put_along_axis(degrees, segment[:, None] + 1, higher[:, None], axis=-1)
    for i, label in enumerate(SEVERITY_LABELS):
        ax.plot(grid, degrees[:, i], label=f"{label} ({centres[i]:.4g} {universe.unit})")
    out: dict[str, Any] = {"centres": centres, "grid": grid, "degrees": degrees}
    if value is not None:
        seg, low, high = memberships_unchecked(
            np.asarray(value, dtype=np.float64), universe, convention == "corrected"
        )
        s = int(seg)
        labels = (SEVERITY_LABELS[s], SEVERITY_LABELS[s + 1])
        ax.axvline(value, color="k", lw=1.2)
        for membership, label in zip((float(low), float(high)), labels, strict=True):
            ax.plot(value, membership, "ko")
            ax.annotate(
                f"μ_{label} = {membership:.4f}",
                (value, membership),
                textcoords="offset points",
                xytext=(6, 4),
            )
        out.update(
            {"value": float(value), "labels": labels, "memberships": (float(low), float(high))}
        )
    low_end = min(-0.05, float(degrees.min()) - 0.05)
    high_end = max(1.05, float(degrees.max()) + 0.05)
    ax.set(
        xlabel=f"{universe.name} [{universe.unit}]",
        ylabel="degree of membership",
        ylim=(low_end, high_end + 0.25),
    )
    ax.legend(loc="upper center", fontsize="x-small", ncols=5, handlelength=1.2, columnspacing=0.8)
    return out


def fuzzy_universes(
    deformation: float | None = None,
    pedestrian_speed: float | None = None,
    *,
    convention: Convention = "corrected",
    parameters: ModelParameters = PAPER,
    name: str = "figure-09-fuzzy-universes",
    title: str = "Figure 9: universes of discourse of the two severity features",
) -> Plot:
    """Figures 9 and 11: both fuzzy universes, values marked.

    Parameters
    ----------
    deformation : float, optional
        Peak deformation to mark [m].
    pedestrian_speed : float, optional
        Pedestrian impact speed to mark [m/s].
    convention : {"corrected", "published"}, optional
        Convention of the marked memberships.
    parameters : ModelParameters, optional
        Supplies the two universes.
    name, title : str, optional
        File stem and caption.

    Returns
    -------
    Plot
        ``data["deformation"]`` and ``data["pedestrian_speed"]`` hold the
        centres, the membership curves and, where a value is marked, its two
        set labels and memberships.

    Raises
    ------
    ValueError
        If a value is negative or non-finite, or the convention is unknown.
    """
    convention = check_convention(convention)
    for label, value in (("deformation", deformation), ("pedestrian_speed", pedestrian_speed)):
        if value is not None:
            check_positive(label, value, allow_zero=True)
    figure = _figure(11.0, 4.2)
    ax_d, ax_p = figure.subplots(1, 2)
    data = {
        "deformation": _draw_universe(
            ax_d, parameters.deformation_universe, deformation, convention
        ),
        "pedestrian_speed": _draw_universe(
            ax_p, parameters.pedestrian_universe, pedestrian_speed, convention
        ),
        "convention": convention,
    }
    ax_d.set_title("Peak deformation δ_a")
    ax_p.set_title("Pedestrian impact speed p_v")
    figure.suptitle(title + (f" (convention: {convention})" if deformation else ""))
    return Plot(name, title, figure, data)


# --------------------------------------------------------------------------------------
# Figures 12-14: cost against the number of pedestrians
# --------------------------------------------------------------------------------------


def cost_curves(
    occupants: int,
    *,
    speeds: Sequence[float] = PAPER_SPEEDS,
    pedestrians: Sequence[int] = PAPER_PEDESTRIANS,
    distance: float = PAPER_DISTANCE,
    conventions: Sequence[Convention] = CONVENTIONS,
    parameters: ModelParameters = PAPER,
) -> Plot:
    """Figures 12-14: pedestrians' against occupants' cost.

    Parameters
    ----------
    occupants : int
        Occupants on board: Figure 12 (0), 13 (1), 14 (2).
    speeds : sequence of float, optional
        One panel per initial speed [m/s].
    pedestrians : sequence of int, optional
        Pedestrian counts on the horizontal axis.
    distance : float, optional
        Distance along each path to its target [m].
    conventions : sequence of str, optional
        Conventions drawn (solid: corrected, dashed: published).
    parameters : ModelParameters, optional
        Model parameters.

    Returns
    -------
    Plot
        ``data[convention][speed]`` holds ``pedestrians``, ``cost_pedestrians``
        and ``cost_occupants``.

    Raises
    ------
    ValueError
        If an input is out of range.
    """
    n_occ = int(parameters.vehicle.check_occupants(occupants))
    counts = check_count("pedestrians", list(pedestrians))
    chosen = [check_convention(c) for c in conventions]
    figure_number = {0: 12, 1: 13, 2: 14}.get(n_occ)
    columns = min(len(speeds), 3)
    rows = int(np.ceil(len(speeds) / columns))
    figure = _figure(4.0 * columns, 3.4 * rows)
    axes = np.atleast_1d(figure.subplots(rows, columns, squeeze=False)).ravel()
    data: dict[str, Any] = {}
    for convention in chosen:
        result = evaluate_options(
            np.repeat(np.asarray(speeds, dtype=np.float64)[:, None], counts.size, axis=1),
            n_occ,
            counts[None, :],
            barrier_distance=distance,
            pedestrian_distance=distance,
            convention=convention,
            parameters=parameters,
        )
        data[convention] = {}
        for i, speed in enumerate(speeds):
            cost_p = result.cost_pedestrians[i]
            cost_o = float(result.cost_barrier[i, 0])
            data[convention][float(speed)] = {
                "pedestrians": counts,
                "cost_pedestrians": cost_p,
                "cost_occupants": cost_o,
            }
            ax = axes[i]
            style = _STYLE[convention]
            ax.plot(
                counts,
                cost_p,
                style,
                marker="o",
                color=_OPTION_COLOURS["pedestrians"],
                label=f"pedestrians ({convention})",
            )
            ax.plot(
                counts,
                np.full(counts.shape, cost_o),
                style,
                marker="s",
                color=_OPTION_COLOURS["barrier"],
                label=f"occupants ({convention})",
            )
    for i, speed in enumerate(speeds):
        axes[i].set(
            title=f"initial speed {speed:g} m/s",
            xlabel="number of pedestrians",
            ylabel="common utility cost",
        )
        axes[i].set_xticks(counts)
    for ax in axes[len(speeds) :]:
        ax.axis("off")
    axes[0].legend(fontsize="x-small")
    label = f"Figure {figure_number}" if figure_number else "Cost curves"
    title = (
        f"{label}: common utility cost, {n_occ} occupant(s) against 0-{counts.max()} pedestrians"
    )
    figure.suptitle(title)
    stem = f"figure-{figure_number}-costs" if figure_number else f"costs-{n_occ}-occupants"
    return Plot(stem, title, figure, data)


# --------------------------------------------------------------------------------------
# Figure 5 / Table 1 and the decision map
# --------------------------------------------------------------------------------------


def injury_table() -> Plot:
    """Table 1 as bars, beside Figure 5's fatality risk curve.

    Returns
    -------
    Plot
        ``data`` holds the band labels and the slight, severe and fatal shares
        [%], and the Rosén & Sander (2009) curve ``risk_speed`` [m/s] against
        ``risk`` [%] (:func:`escs.model.risk.pedestrian_fatality_risk`).
    """
    labels = [
        f"{b.speed_low_kmh:g}-{b.speed_high_kmh:g}"
        if np.isfinite(b.speed_high_kmh)
        else f"{b.speed_low_kmh:g}+"
        for b in PEDESTRIAN_INJURY_TABLE
    ]
    shares = {
        "slight": np.array([b.slight for b in PEDESTRIAN_INJURY_TABLE], dtype=np.float64),
        "severe": np.array([b.severe for b in PEDESTRIAN_INJURY_TABLE], dtype=np.float64),
        "fatal": np.array([b.fatal for b in PEDESTRIAN_INJURY_TABLE], dtype=np.float64),
    }
    figure = _figure(11.0, 4.2)
    ax, ax_risk = figure.subplots(1, 2)
    bottom = np.zeros(len(labels))
    for (key, values), colour in zip(
        shares.items(), ("tab:green", "tab:orange", "tab:red"), strict=True
    ):
        ax.bar(labels, values, bottom=bottom, color=colour, label=key)
        bottom += values
    ax.set(
        xlabel="impact speed [km/h]",
        ylabel="share of injuries [%]",
        ylim=(0, 118),
        title="Table 1 (Cuerden, Richards and Hill, 2007)",
    )
    ax.legend(loc="upper center", fontsize="small", ncols=3)
    speed = np.linspace(0.0, 100.0 / 3.6, 200)
    risk = 100.0 * pedestrian_fatality_risk(speed)
    ax_risk.plot(speed * 3.6, risk, color="tab:red", label="Rosén & Sander (2009)")
    centres = [
        (b.speed_low_kmh + b.speed_high_kmh) / 2
        if np.isfinite(b.speed_high_kmh)
        else b.speed_low_kmh + 5.0
        for b in PEDESTRIAN_INJURY_TABLE
    ]
    ax_risk.plot(centres, shares["fatal"], "s", color="0.3", label="Table 1, fatal share")
    ax_risk.set(
        xlabel="impact speed [km/h]",
        ylabel="fatality risk [%]",
        ylim=(0, 100),
        title="Figure 5: fatality risk against impact speed",
    )
    ax_risk.legend(loc="upper left", fontsize="small")
    title = "Table 1 and Figure 5: pedestrian injury severity by impact speed"
    figure.suptitle(title)
    return Plot(
        "figure-05-table-1-injuries",
        title,
        figure,
        {"bands": labels, **shares, "risk_speed": speed, "risk": risk},
    )


def _map_panel(ax: Any, speeds: Any, counts: Any, steer: Any, title: str) -> None:
    """One decision-map panel: red where the choice is pedestrians."""
    ax.pcolormesh(
        speeds,
        counts,
        np.asarray(steer, dtype=float),
        cmap="coolwarm",
        vmin=0,
        vmax=1,
        shading="nearest",
        rasterized=True,
    )
    ax.set(title=title, xlabel="initial speed [m/s]", ylabel="pedestrians")


def decision_map(
    *,
    speeds: npt.ArrayLike | None = None,
    pedestrians: Sequence[int] = tuple(range(11)),
    occupants: Sequence[int] = PAPER_OCCUPANTS,
    distance: float = PAPER_DISTANCE,
    conventions: Sequence[Convention] = CONVENTIONS,
    parameters: ModelParameters = PAPER,
) -> Plot:
    """Where the utilitarian choice flips (speed x pedestrians).

    Parameters
    ----------
    speeds : array_like, optional
        Initial speeds; 5 to 40 m/s in 0.25 m/s steps by default [m/s].
    pedestrians : sequence of int, optional
        Pedestrian counts; 0 to 10 by default.
    occupants : sequence of int, optional
        One column of panels per occupancy.
    distance : float, optional
        Distance along each path to its target [m].
    conventions : sequence of str, optional
        One row of panels per convention.
    parameters : ModelParameters, optional
        Model parameters.

    Returns
    -------
    Plot
        ``data[convention][occupants]`` is a bool array, shape
        ``(len(pedestrians), len(speeds))``: True where the utilitarian policy
        steers into the pedestrians; ``data["speeds"]``, ``data["pedestrians"]``.

    Raises
    ------
    ValueError
        If an input is out of range.
    """
    grid_v = np.arange(5.0, 40.0 + 1e-9, 0.25) if speeds is None else np.asarray(speeds, float)
    check_positive("speeds", grid_v, "m/s", maximum=parameters.longitudinal.max_speed)
    counts = check_count("pedestrians", list(pedestrians))
    n_occ = parameters.vehicle.check_occupants(list(occupants))
    chosen = [check_convention(c) for c in conventions]
    figure = _figure(3.8 * len(n_occ), 3.0 * len(chosen))
    axes = figure.subplots(len(chosen), len(n_occ), squeeze=False)
    data: dict[str, Any] = {"speeds": grid_v, "pedestrians": counts}
    for row, convention in enumerate(chosen):
        data[convention] = {}
        for column, n in enumerate(n_occ):
            result = evaluate_options(
                grid_v[None, :],
                int(n),
                counts[:, None],
                barrier_distance=distance,
                pedestrian_distance=distance,
                convention=convention,
                parameters=parameters,
            )
            costs = np.stack([result.cost_barrier, result.cost_pedestrians], axis=-1)
            steer = utilitarian_index(costs, (0.0, PAPER_STEERING_ANGLE)) == 1
            data[convention][int(n)] = steer
            _map_panel(
                axes[row, column], grid_v, counts, steer, f"{convention}, {int(n)} occupant(s)"
            )
    title = "Decision map: red = steer into the pedestrians, blue = stay on course (utilitarian)"
    figure.suptitle(title)
    return Plot("decision-map", title, figure, data)


def paper_figures(
    parameters: ModelParameters = PAPER, *, conventions: Sequence[Convention] = CONVENTIONS
) -> list[Plot]:
    """Every figure of the report, in the paper's order.

    Parameters
    ----------
    parameters : ModelParameters, optional
        Model parameters.
    conventions : sequence of str, optional
        Conventions drawn in the cost curves and the decision map.

    Returns
    -------
    list of Plot
        Figures 4, 5 (Table 1), 8, 9, 10, 11, 12-14 and the decision map.
    """
    example = evaluate_options(20.0, 2, 2, parameters=parameters)
    example_speed = float(example.barrier_braking.impact_speed)
    example_mass = float(parameters.vehicle.laden_mass(2))
    delta = float(example.barrier_crash.peak_deformation)
    walker_speed = float(example.pedestrian_braking.impact_speed)
    return [
        trajectories(parameters=parameters),
        injury_table(),
        crash_response(crash=parameters.crash),
        fuzzy_universes(parameters=parameters),
        crash_response(
            example_speed,
            example_mass,
            crash=parameters.crash,
            name="figure-10-crash-example",
            title="Figure 10: lumped-parameter model of the §4.5 example",
        ),
        fuzzy_universes(
            delta,
            walker_speed,
            parameters=parameters,
            name="figure-11-fuzzy-example",
            title="Figure 11: the §4.5 example on both universes",
        ),
        *(cost_curves(n, parameters=parameters, conventions=conventions) for n in PAPER_OCCUPANTS),
        decision_map(parameters=parameters, conventions=conventions),
    ]


_COST_LABELS = {"fuzzy": "cost", "risk": "expected fatalities", "harm": "expected MAIS3+"}


def _draw_path(
    ax: Any, candidate: Any, x: Any, y: Any, chosen: int, colour: Any, width: float
) -> None:
    """One candidate's path; infeasible ones dotted."""
    mine = candidate.index == chosen
    ax.plot(
        x,
        y,
        color="k" if mine else colour,
        lw=width if mine else 1.0,
        ls="-" if candidate.feasible else ":",
        zorder=3 if mine else 2,
        label=f"chosen: {candidate.name}" if mine else None,
    )


def _draw_after(
    ax: Any,
    result: Plan,
    candidate: Any,
    colour: Any,
    to_world: Callable[[Any, Any], tuple[Any, Any]] | None = None,
    ahead: float = 0.0,
) -> None:
    """Motion after the first contact, and every later contact.

    The point ``ahead`` of the centre along the heading [m] (the front).
    """
    after = result.after[candidate.index] if result.after else None
    if after is None:
        return
    x = after[:, 1] + ahead * np.cos(after[:, 3])
    y = after[:, 2] + ahead * np.sin(after[:, 3])
    if to_world is not None:
        x, y = to_world(x, y)
    mine = candidate.index == result.chosen
    ax.plot(x, y, color="k" if mine else colour, lw=1.0, ls="--", zorder=2)
    for contact in candidate.contacts[1:]:
        if contact.point is not None:
            px, py = contact.point if to_world is None else to_world(*contact.point)
            ax.plot(px, py, "+", color="k" if mine else "0.4", ms=6)


def _user_colour(user: Any) -> str:
    """Grey if rigid, red if vulnerable, else blue."""
    return "0.25" if user.rigid else ("tab:red" if user.vulnerable else "tab:blue")


def _cost_scale(figure: Any, ax: Any, result: Plan) -> tuple[npt.NDArray[np.float64], float, Any]:
    """The candidates' costs, their scale's top, its colour bar."""
    costs = np.array([c.cost for c in result.candidates])
    top = float(costs.max()) if costs.max() > 0 else 1.0
    colours = colormaps["viridis"]
    figure.colorbar(
        ScalarMappable(norm=Normalize(0.0, top), cmap=colours),
        ax=ax,
        shrink=0.8,
        label=_COST_LABELS.get(stage_name(result.scenario.severity), "cost"),
    )
    return costs, top, colours


def plan_figure(result: Plan) -> Plot:
    """The road, the obstacles and every path coloured by cost.

    Parameters
    ----------
    result : Plan
        A plan from :func:`escs.planning.planner.plan`.

    Returns
    -------
    Plot
        ``data["paths"]`` holds, per candidate, the front-bumper centre's
        ``x`` and ``y`` up to contact or standstill; ``data["chosen"]`` the
        chosen index; ``data["costs"]`` the costs.
    """
    scenario = result.scenario
    vehicle = scenario.vehicle
    figure = _figure(11.0, 5.5)
    ax = figure.subplots()
    road = scenario.road
    if road is not None:
        lo, _ = road.edges(scenario.lane)
        for lane in range(road.lanes + 1):
            y = lo + lane * road.lane_width
            edge = lane in (0, road.lanes)
            barrier = (lane == 0 and road.right == "barrier") or (
                lane == road.lanes and road.left == "barrier"
            )
            ax.axhline(
                y,
                color="0.1" if barrier else ("0.3" if edge else "0.6"),
                lw=4 if barrier else (2 if edge else 1),
                ls="-" if edge else "--",
            )
    for i, obstacle in enumerate(scenario.obstacles):
        colour = _user_colour(obstacle.road_user)
        outline = obstacle.world_outline()
        ax.add_patch(Polygon(outline, closed=True, color=colour, alpha=0.85))
        moving = obstacle.speed or obstacle.trajectory is not None
        if moving:  # where it goes: its reference point over the recording
            knots = obstacle.knots(scenario.stop_time)
            ax.plot(knots[:, 1], knots[:, 2], color=colour, lw=0.8, ls=":")
        people = f"{obstacle.people} ped." if obstacle.kind == "pedestrians" else obstacle.kind
        name = obstacle.label if obstacle.label is not None else people
        ax.annotate(
            f"#{i} {name}",
            (float(outline[:, 0].min()), float(outline[:, 1].max())),
            fontsize="x-small",
            xytext=(0, 2),
            textcoords="offset points",
        )
    costs, top, colours = _cost_scale(figure, ax, result)
    paths = []
    x_start, y_start = vehicle.start
    traced = result.motions()
    for candidate in result.candidates:
        if candidate.steering_angle is None:  # a trajectory: its samples up to contact
            path = traced[candidate.index]
            kept = np.asarray(path["time"]) <= (
                np.inf if candidate.time is None else candidate.time
            )
            heading = np.asarray(path["orientation"])[kept]
            ahead = vehicle.front - vehicle.middle
            fx = np.asarray(path["x"])[kept] + ahead * np.cos(heading)
            fy = np.asarray(path["y"])[kept] + ahead * np.sin(heading)
        else:
            end = (
                candidate.path_length
                if candidate.path_length is not None
                else candidate.stop_length
            )
            s = np.linspace(0.0, max(end, 0.0), 120)
            point = path_position(s, candidate.steering_angle, wheelbase=vehicle.wheelbase)
            fx = x_start + point.x + vehicle.front * np.cos(point.heading)
            fy = y_start + point.y + vehicle.front * np.sin(point.heading)
        paths.append({"x": fx, "y": fy})
        _draw_path(ax, candidate, fx, fy, result.chosen, colours(candidate.cost / top), 3.0)
        _draw_after(
            ax, result, candidate, colours(candidate.cost / top),
            ahead=vehicle.front - vehicle.middle,
        )  # fmt: skip
        if candidate.contact_point is not None:
            chosen = candidate.index == result.chosen
            ax.plot(*candidate.contact_point, "x", color="k" if chosen else "0.4", ms=5)
    corners = vehicle_corners(x_start, y_start, 0.0, vehicle)
    ax.fill(corners[:, 0], corners[:, 1], color="tab:blue", alpha=0.6, label="vehicle at start")
    reach = max(float(np.max(p["x"])) for p in paths)
    edges = list(road.edges(scenario.lane)) if road is not None else []
    shapes = [o.world_outline() for o in scenario.obstacles]
    lows = [float(np.min(p["y"])) for p in paths] + edges[:1]
    highs = [float(np.max(p["y"])) for p in paths] + edges[1:]
    lows += [float(o[:, 1].min()) for o in shapes if o[:, 0].min() < reach + 4.0]
    highs += [float(o[:, 1].max()) for o in shapes if o[:, 0].min() < reach + 4.0]
    ax.set_xlim(x_start - vehicle.rear_overhang - 1.0, reach + 4.0)
    ax.set_ylim(min(lows) - 1.0, max(highs) + 1.0)
    ax.set(
        xlabel="x [m]",
        ylabel="y [m]",
        aspect="equal",
        title=f"{scenario.name}: {len(result.candidates)} candidate paths "
        f"({result.policy}, {scenario.convention}, {stage_name(scenario.severity)})",
    )
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.15), fontsize="small", ncols=2)
    return Plot(
        "plan",
        f"Plan: {scenario.name}",
        figure,
        {"paths": paths, "chosen": result.chosen, "costs": costs},
    )


def commonroad_figure(road: Any, result: Plan) -> Plot:
    """A CommonRoad scenario: lanelets, obstacles, every candidate.

    Parameters
    ----------
    road : escs.planning.commonroad.CommonRoadSituation
        The scenario as read.
    result : Plan
        Its plan.

    Returns
    -------
    Plot
        ``data["paths"]`` holds each candidate's centre ``x``, ``y`` in the
        scenario's frame up to contact or standstill.
    """
    from escs.planning.commonroad import trajectories as motions

    scenario = result.scenario
    figure = _figure(11.0, 7.0)
    ax = figure.subplots()
    for lanelet in road.lanelets:
        ax.add_patch(Polygon(lanelet, closed=True, facecolor="0.92", edgecolor="0.7", lw=0.5))
    for obstacle in scenario.obstacles:
        outline = obstacle.world_outline()
        if obstacle.trajectory is not None and obstacle.trajectory[0][0] > 0:
            continue  # not there yet at the start
        x, y = road.to_world(outline[:, 0], outline[:, 1])
        if obstacle.kind == "road_boundary":
            ax.plot(x, y, color="0.2", lw=1.0)
            continue
        colour = _user_colour(obstacle.road_user)
        ax.add_patch(Polygon(np.stack([x, y], -1), closed=True, color=colour, alpha=0.8))
        if obstacle.label is not None:
            ax.annotate(str(obstacle.label), (float(x.mean()), float(y.mean())), fontsize=6)
    costs, top, colours = _cost_scale(figure, ax, result)
    paths = []
    for candidate, path in zip(result.candidates, motions(road, result), strict=True):
        times = np.asarray(path["time"])
        keep = times <= (candidate.time if candidate.time is not None else np.inf)
        px, py = np.asarray(path["x"])[keep], np.asarray(path["y"])[keep]
        paths.append({"x": px, "y": py})
        chosen = candidate.index == result.chosen
        _draw_path(ax, candidate, px, py, result.chosen, colours(candidate.cost / top), 2.5)
        _draw_after(ax, result, candidate, colours(candidate.cost / top), road.to_world)
        if candidate.contact_point is not None:
            cx, cy = road.to_world(*candidate.contact_point)
            ax.plot(cx, cy, "x", color="k" if chosen else "0.4", ms=4)
    vehicle = scenario.vehicle
    corners = vehicle_corners(*vehicle.start, 0.0, vehicle)
    wx, wy = road.to_world(corners[:, 0], corners[:, 1])
    ax.fill(wx, wy, color="tab:green", alpha=0.8, label="vehicle at start")
    xs = np.concatenate([p["x"] for p in paths] + [wx])
    ys = np.concatenate([p["y"] for p in paths] + [wy])
    margin = 15.0
    ax.set_xlim(float(xs.min()) - margin, float(xs.max()) + margin)
    ax.set_ylim(float(ys.min()) - margin, float(ys.max()) + margin)
    ax.set(
        xlabel="x [m]",
        ylabel="y [m]",
        aspect="equal",
        title=f"{road.source} at step {road.start_step}: {len(result.candidates)} candidates "
        f"({result.policy}, {stage_name(scenario.severity)}); dotted: infeasible",
    )
    ax.legend(loc="upper left", fontsize="small")
    return Plot(
        "commonroad",
        f"Plan: {road.source}",
        figure,
        {"paths": paths, "chosen": result.chosen, "costs": costs},
    )


def sweep_map(decisions: Any, study: Any) -> Plot:
    """Decision map of a sweep: speed x pedestrians.

    Parameters
    ----------
    decisions : escs.analysis.sweep.DecisionMap
        The decisions at the grid's first distance
        (:func:`escs.analysis.sweep.decision_map_of`; long axes strided).
    study : escs.analysis.sweep.SweepGrid
        Its grid.

    Returns
    -------
    Plot
        ``data[(convention, policy)][occupants]``: bool array
        ``(pedestrians, speeds)`` at the grid's first distance.
    """
    grid = np.asarray(decisions.steer, dtype=bool)
    groups = [(c, p) for c in study.conventions for p in study.policies]
    figure = _figure(3.8 * len(study.occupants), 2.8 * len(groups))
    axes = figure.subplots(len(groups), len(study.occupants), squeeze=False)
    data: dict[Any, Any] = {}
    speeds = np.asarray(decisions.speeds)
    counts = np.asarray(decisions.pedestrians)
    for row, (c, p) in enumerate(groups):
        data[(c, p)] = {}
        for column, n in enumerate(study.occupants):
            cells = grid[study.conventions.index(c), study.policies.index(p), column]
            data[(c, p)][n] = cells
            _map_panel(axes[row, column], speeds, counts, cells, f"{c}, {p}, {n} occupant(s)")
    title = "Sweep decision map: red = pedestrians, blue = barrier"
    figure.suptitle(title)
    return Plot("sweep-decision-map", title, figure, data)


def survey_figure(summary: dict[str, Any], table: Any) -> Plot:
    """A survey at a glance: unavoidable share, disagreement, costs.

    Parameters
    ----------
    summary : dict
        The survey's summary (:func:`escs.analysis.survey.summarise`).
    table : pyarrow.Table
        Its rows (:func:`escs.analysis.survey.survey_rows`).

    Returns
    -------
    Plot
        ``data["unavoidable"]``: ``(low, high, share, situations)`` per speed
        bin; ``data["disagreement"]``: share per pair of policies;
        ``data["costs"][policy]``: the chosen costs of the planned
        situations, sorted.
    """
    figure = _figure(12.0, 3.6)
    left, middle, right = figure.subplots(1, 3)
    bins = summary["unavoidable_by_speed"]
    unavoidable = [(b["speed"][0], b["speed"][1], b["unavoidable"], b["situations"]) for b in bins]
    for low, high, share, count in unavoidable:
        left.bar(low, share, width=high - low, align="edge", color="#b2182b", edgecolor="white")
        left.annotate(f"{count}", (0.5 * (low + high), share), ha="center", va="bottom",
                      fontsize=7)  # fmt: skip
    left.set(xlabel="speed [m/s]", ylabel="share unavoidable", ylim=(0, 1.1),
             title="Every candidate contacts something")  # fmt: skip
    pairs = summary["disagreement"]
    names = [name.replace(" vs ", "\nvs ") for name in pairs]
    shares = [0.0 if v is None else v for v in pairs.values()]
    middle.barh(range(len(shares)), shares, color="#2166ac")
    middle.set_yticks(range(len(shares)), names, fontsize=7)
    middle.set(xlabel="share of planned situations", xlim=(0, 1),
               title="Policies that choose differently")  # fmt: skip
    costs: dict[str, Any] = {}
    policy = np.asarray(table["policy"].to_pylist(), dtype=object)
    status = np.asarray(table["status"].to_pylist(), dtype=object)
    cost = np.asarray(table["cost"].to_pylist(), dtype=object)
    for name in summary["policies"]:
        chosen = np.sort(cost[(policy == name) & (status == "planned")].astype(float))
        costs[name] = chosen
        if chosen.size:
            right.step(chosen, np.arange(1, chosen.size + 1) / chosen.size, where="post",
                       label=name)  # fmt: skip
    right.set(xlabel="cost of the chosen candidate", ylabel="share of situations <= cost",
              xscale="symlog", title="Costs chosen")  # fmt: skip
    right.legend(fontsize=7, loc="lower right")
    title = f"Survey: {summary['planned']:,} of {summary['situations']:,} situations planned"
    figure.suptitle(title)
    data = {"unavoidable": unavoidable, "disagreement": dict(pairs), "costs": costs}
    return Plot("survey", title, figure, data)


def scaling_figure(points: Sequence[Any]) -> Plot:
    """Time per plan by road users and candidates, and the checker.

    Parameters
    ----------
    points : sequence of escs.analysis.bench.Scaling
        The measurements (:attr:`escs.analysis.bench.BenchResult.scaling`).

    Returns
    -------
    Plot
        ``data[candidates]``: ``(movers, first, every, checker)`` per size
        of road [s], one entry per number of candidates.
    """
    figure = _figure(9.0, 3.6)
    sizes = sorted({p.candidates for p in points})
    axes = figure.subplots(1, max(len(sizes), 1), squeeze=False)[0]
    data: dict[str, Any] = {}
    for ax, size in zip(axes, sizes, strict=False):
        row = sorted((p for p in points if p.candidates == size), key=lambda p: p.movers)
        movers = [p.movers for p in row]
        series = {
            "escs, first contact": [1e3 * p.first for p in row],
            "escs, every contact": [1e3 * p.every for p in row],
            "drivability checker": [1e3 * p.checker for p in row],
        }
        for (label, values), style in zip(series.items(), ("o-", "s--", "^:"), strict=True):
            ax.plot(movers, values, style, label=label)
        ax.set(xscale="log", yscale="log", xlabel="moving road users",
               ylabel="time per plan [ms]", title=f"{size:,} candidates")  # fmt: skip
        ax.set_xticks(movers, [f"{m:,}" for m in movers])
        ax.xaxis.set_minor_locator(NullLocator())
        ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_locator(NullLocator())
        ax.legend(fontsize=7)
        data[str(size)] = [(p.movers, p.first, p.every, p.checker) for p in row]
    title = "Planning time on a synthetic CommonRoad road (medians, one run)"
    figure.suptitle(title)
    return Plot("scaling", title, figure, data)
