"""Figures: assert on the data each figure returns (Figures 4, 5, 8-14, decision map)."""

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.patches import Rectangle
from matplotlib.text import Annotation

from escs.analysis.study import run_study
from escs.model.severity import PEDESTRIAN_INJURY_TABLE
from escs.paper.published import EQ24_MEMBERSHIPS, TABLES_8_TO_10
from escs.viz.plots import (
    cost_curves,
    crash_response,
    decision_map,
    fuzzy_universes,
    injury_table,
    paper_figures,
    trajectories,
)


def test_figure_4_impact_at_17_32_after_10_m():
    plot = trajectories()
    straight = plot.data["barrier"]
    assert straight["impact_speed"] == pytest.approx(17.32, abs=5e-3)
    assert straight["impact_x"] == pytest.approx(10.0, rel=1e-9)
    assert straight["impact_y"] == 0.0
    assert straight["speed"][0] == 20.0
    steered = plot.data["pedestrians"]
    assert steered["impact_speed"] == pytest.approx(17.32, abs=5e-3)
    assert steered["impact_y"] == pytest.approx(plot.data["pedestrian_position"]["y"], rel=1e-7)
    assert 1.75 < steered["impact_y"] < 5.25  # in the second 3.5 m lane
    road = plot.figure.axes[2]
    assert any(isinstance(p, Rectangle) for p in road.patches)  # the barrier
    assert len(road.get_lines()) >= 4


@pytest.mark.parametrize("dpi", [100, 110])  # 110: the report's PNG
def test_figure_4_speed_labels_sit_inside_their_axes(dpi):
    plot = trajectories()
    plot.figure.set_dpi(dpi)
    FigureCanvasAgg(plot.figure).draw()
    speed = plot.figure.axes[1]
    labels = [text for text in speed.texts if isinstance(text, Annotation)]
    assert [label.get_text() for label in labels] == ["17.32 m/s", "17.32 m/s"]
    frame = speed.get_window_extent()
    boxes = [label.get_window_extent() for label in labels]
    for box in boxes:
        assert frame.x0 <= box.x0 < box.x1 <= frame.x1
        assert frame.y0 <= box.y0 < box.y1 <= frame.y1
        assert not box.overlaps(speed.get_legend().get_window_extent())
        for line in speed.get_lines():  # no vertex of a curve under a label
            points = line.get_transform().transform(line.get_xydata())
            assert not box.count_contains(points)
    assert not boxes[0].overlaps(boxes[1])


def test_figure_8_peak_deformation():
    plot = crash_response()
    assert plot.data["peak_deformation"] == pytest.approx(0.5842, rel=2e-4)
    assert plot.data["deformation"].max() == pytest.approx(plot.data["peak_deformation"])
    assert plot.data["time_to_peak"] == pytest.approx(0.0587, abs=5e-5)
    assert plot.data["force_line"][0] == pytest.approx(14.10e3)
    assert len(plot.figure.axes) == 4


def test_figure_10_example():
    plot = crash_response(np.sqrt(300.0), 1407.0, name="figure-10")
    assert plot.data["peak_deformation"] == pytest.approx(0.687, abs=5e-4)


def test_figure_11_memberships_of_eq_24():
    (d_c, d_b), (p_c, p_b) = EQ24_MEMBERSHIPS
    plot = fuzzy_universes(0.6870147490026681, np.sqrt(300.0))
    deformation, speed = plot.data["deformation"], plot.data["pedestrian_speed"]
    assert deformation["labels"] == ("C", "B")
    assert deformation["memberships"] == pytest.approx((d_c, d_b), rel=2e-3)
    assert speed["labels"] == ("C", "B")
    assert speed["memberships"] == pytest.approx((p_c, p_b), abs=5e-5)
    assert deformation["degrees"].shape == (801, 5)
    np.testing.assert_allclose(deformation["degrees"].sum(axis=1), 1.0)


def test_figure_9_without_values():
    plot = fuzzy_universes()
    assert "value" not in plot.data["deformation"]
    np.testing.assert_allclose(
        plot.data["pedestrian_speed"]["centres"][[0, -1]], [6.7056, 24.5872]
    )


@pytest.mark.parametrize("occupants", [0, 1, 2])
def test_figures_12_to_14_show_tables_8_to_10(occupants):
    plot = cost_curves(occupants)
    assert plot.name == f"figure-{12 + occupants}-costs"
    published = plot.data["published"]
    for row in (r for r in TABLES_8_TO_10 if r.occupants == occupants):
        curve = published[row.speed]
        cost = curve["cost_pedestrians"][list(curve["pedestrians"]).index(row.pedestrians)]
        if (row.table, row.speed, row.pedestrians) != (8, 16.0, 3):  # misprint, fact 6
            assert cost == pytest.approx(row.cost_pedestrians, rel=2e-3)
        rtol = 3e-3 if row.speed == 12.0 else 2e-3
        assert curve["cost_occupants"] == pytest.approx(row.cost_occupants, rel=rtol)
    assert set(plot.data) == {"corrected", "published"}
    assert len(plot.figure.axes) == 3


def test_figure_5_table_1():
    plot = injury_table()
    assert plot.data["fatal"].tolist() == [b.fatal for b in PEDESTRIAN_INJURY_TABLE]
    assert plot.data["bands"][-1] == "60+"
    np.testing.assert_allclose(
        plot.data["slight"] + plot.data["severe"] + plot.data["fatal"], 100.0
    )


def test_decision_map_agrees_with_the_study():
    speeds = np.array([12.0, 16.0, 20.0])
    plot = decision_map(speeds=speeds, pedestrians=range(5))
    for convention in ("corrected", "published"):
        study = run_study(convention=convention)
        for occupants in (0, 1, 2):
            steer = plot.data[convention][occupants]
            assert steer.shape == (5, 3)
            for i, pedestrians in enumerate(range(5)):
                for j, speed in enumerate(speeds):
                    row = study.row(float(speed), occupants, pedestrians)
                    assert steer[i, j] == (row.decisions["utilitarian"] == "pedestrians")
    assert bool(plot.data["corrected"][2][2, 2]) is True  # 20 m/s, 2 occupants, 2 pedestrians
    assert bool(plot.data["published"][2][2, 2]) is False


def test_paper_figures_are_all_there():
    names = [plot.name for plot in paper_figures()]
    assert names == [
        "figure-04-trajectories",
        "figure-05-table-1-injuries",
        "figure-08-crash-model",
        "figure-09-fuzzy-universes",
        "figure-10-crash-example",
        "figure-11-fuzzy-example",
        "figure-12-costs",
        "figure-13-costs",
        "figure-14-costs",
        "decision-map",
    ]


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: trajectories(-1.0), r"^Invalid speed -1.0"),
        (lambda: crash_response(10.0, 0.0), r"^Invalid mass 0.0"),
        (lambda: fuzzy_universes(-0.1), r"^Invalid deformation -0.1"),
        (lambda: fuzzy_universes(convention="x"), r"^Invalid convention 'x'"),
        (lambda: cost_curves(7), r"^Invalid occupants 7"),
        (lambda: decision_map(speeds=[0.0, 10.0]), r"^Invalid speeds 0.0"),
        (lambda: decision_map(pedestrians=[-1]), r"^Invalid pedestrians -1"),
    ],
)
def test_rejects(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_plan_figure():
    from escs.planning.planner import figure_1_scenario, plan
    from escs.viz.plots import plan_figure

    result = plan(figure_1_scenario(steering_angles=(0.0, 0.05, 0.15)))
    drawn = plan_figure(result)
    assert drawn.data["chosen"] == result.chosen
    assert len(drawn.data["paths"]) == 3
    straight = drawn.data["paths"][0]
    assert straight["x"][-1] == pytest.approx(10.0)  # the front bumper reaches the barrier
    np.testing.assert_allclose(straight["y"], 0.0, atol=1e-12)
    assert drawn.data["costs"].tolist() == [c.cost for c in result.candidates]
