"""Every printed value of the paper (Tables 4, 7-11, §2.5, §4.5, Eq. 24), under `published`.

Fixtures are the paper's own tables (escs.paper.published, copied row by row from
Tables 2-11 of Pickering & Burnham).  Tolerances come from DESIGN.md: the
16 and 20 m/s rows within 0.2 %, the 12 m/s occupant rows within 0.3 % (the
paper's simulation located the impact a few millimetres off, fact 12).
"""

from dataclasses import replace

import pytest

from escs.analysis.reproduction import (
    compare_crash_model,
    compare_example,
    compare_table_11,
    compare_tables_8_to_10,
    decision_rows,
    reproduce,
)
from escs.analysis.study import run_study
from escs.paper.published import FACTS, TABLE_7, TABLE_11, TABLES_8_TO_10

PUBLISHED = run_study(convention="published")
CORRECTED = run_study(convention="corrected")
MISPRINT_FACT_6 = (8, 3, 16.0)  # (table, pedestrians, speed)


def _tolerance(row, occupant_side):
    return 3e-3 if occupant_side and row.speed == 12.0 else 2e-3


def _params():
    for row in TABLES_8_TO_10:
        marks = []
        if (row.table, row.pedestrians, row.speed) == MISPRINT_FACT_6:
            marks = [pytest.mark.xfail(reason="Table 8 misprint 39.8117 (fact 6)", strict=True)]
        yield pytest.param(
            row, marks=marks, id=f"T{row.table}-v{row.speed:g}-o{row.occupants}-p{row.pedestrians}"
        )


@pytest.mark.parametrize("row", list(_params()))
def test_tables_8_to_10_pedestrian_costs(row):
    computed = PUBLISHED.row(row.speed, row.occupants, row.pedestrians).cost_pedestrians
    assert computed == pytest.approx(row.cost_pedestrians, rel=_tolerance(row, False), abs=0)


@pytest.mark.parametrize(
    "row", TABLES_8_TO_10, ids=lambda r: f"T{r.table}-v{r.speed:g}-o{r.occupants}-p{r.pedestrians}"
)
def test_tables_8_to_10_occupant_costs(row):
    computed = PUBLISHED.row(row.speed, row.occupants, row.pedestrians).cost_barrier
    assert computed == pytest.approx(row.cost_occupants, rel=_tolerance(row, True), abs=0)


def test_fact_6_misprint():
    computed = PUBLISHED.row(16.0, 0, 3).cost_pedestrians
    assert computed == pytest.approx(3 * 13.4058, rel=1e-5)
    assert computed == pytest.approx(40.2175, abs=5e-5)  # as printed in Tables 9 and 10
    assert abs(computed - 39.8117) / 39.8117 > 0.01


@pytest.mark.parametrize(
    ("policy", "occupants"), [(p, n) for p in ("utilitarian", "deontological") for n in (0, 1, 2)]
)
def test_table_11(policy, occupants):
    # Printed as whole numbers: within 0.2 %, as the rows they sum.
    assert PUBLISHED.summary()[policy][occupants] == pytest.approx(
        TABLE_11[policy][occupants], rel=2e-3, abs=0
    )


def test_corrected_differs_where_facts_4_and_5_say():
    assert CORRECTED.row(20.0, 2, 0).cost_barrier == pytest.approx(834.19, abs=5e-3)
    assert CORRECTED.row(20.0, 1, 0).cost_barrier == pytest.approx(347.98, abs=5e-3)
    assert CORRECTED.row(12.0, 0, 1).cost_pedestrians == 1.0
    # Fact 5: under `corrected` the utilitarian steers into 2 or 3 pedestrians at 20 m/s.
    for pedestrians, cost in ((2, 476.4), (3, 714.7)):
        row = CORRECTED.row(20.0, 2, pedestrians)
        assert row.cost_pedestrians == pytest.approx(cost, abs=0.05)
        assert row.decisions["utilitarian"] == "pedestrians"
        assert PUBLISHED.row(20.0, 2, pedestrians).decisions["utilitarian"] == "barrier"


def test_fact_8_and_11_text_contradicts_tables():
    rows = {
        (r.speed, r.occupants, r.pedestrians): r
        for r in decision_rows({"corrected": CORRECTED, "published": PUBLISHED})
    }
    for key, fact in (((16.0, 1, 1), "8"), ((16.0, 2, 2), "11")):
        assert rows[key].text_claim == "barrier"
        assert rows[key].decisions["published"]["utilitarian"] == "pedestrians"
        assert fact in rows[key].facts


def test_example_comparisons_all_match_under_published():
    rows = compare_example("published")
    assert len(rows) == 8
    assert all(row.status == "match" for row in rows)
    table_7 = {row.quantity: row.printed for row in rows if row.source == "Table 7"}
    assert table_7 == {
        "cost_barrier": TABLE_7["barrier"],
        "cost_pedestrians": TABLE_7["pedestrians"],
    }


def test_example_under_corrected_explained_by_fact_5():
    rows = {row.quantity: row for row in compare_example("corrected")}
    assert rows["cost_barrier"].status == "explained"
    assert rows["cost_barrier"].facts == ("5",)
    assert rows["cost_pedestrians"].status == "match"


def test_crash_model_comparisons():
    rows = {(row.source, row.quantity): row for row in compare_crash_model()}
    assert rows[("Table 4", "peak_deformation")].status == "match"
    assert rows[("Table 4", "energy_with_failure_point")].status == "match"
    assert rows[("Table 4", "energy_without_failure_point")].status == "match"
    assert rows[("Table 4", "duration")].status == "explained"  # fact 10
    assert rows[("Table 3", "failure_point")].facts == ("7",)


def test_every_published_value_is_reproduced_or_explained():
    result = reproduce()
    assert result.conventions == ("corrected", "published")
    statuses = [c.status for c in result.comparisons]
    assert "deviates" not in statuses
    published = [c for c in result.comparisons if c.convention == "published"]
    explained = [c for c in published if c.status == "explained"]
    assert [(c.source, c.printed) for c in explained] == [("Table 8", 39.8117)]
    for comparison in result.comparisons:
        assert set(comparison.facts) <= set(FACTS)


def test_table_rows_covered():
    assert len(compare_tables_8_to_10("published", study=PUBLISHED)) == 90
    assert len(compare_table_11("published", study=PUBLISHED)) == 6


def test_steered_path_beyond_paper():
    path = reproduce(("published",)).steered_path
    assert path.path_length == pytest.approx(10.70, abs=5e-3)
    assert path.y == pytest.approx(3.28, abs=5e-3)
    assert path.impact_speed == pytest.approx(17.12, abs=5e-3)


def test_reproduce_rejects():
    with pytest.raises(ValueError, match=r"^Invalid conventions \(\): must name at least one"):
        reproduce(())
    with pytest.raises(ValueError, match=r"^Invalid convention 'both'"):
        reproduce(("both",))  # type: ignore[arg-type]


def test_a_fact_tag_alone_explains_nothing():
    from escs.analysis.reproduction import Comparison, Explanation

    far_off = Comparison(
        source="Table 9",
        quantity="cost_occupants",
        case={},
        printed=16.028,
        computed=1e6,
        rtol=2e-3,
        atol=0.0,
        facts=("12",),
        convention="corrected",
    )
    assert far_off.status == "deviates"
    failed = Explanation(facts=("5",), claim="the published convention gives 1e6", holds=False)
    assert replace(far_off, explanation=failed).status == "deviates"
    held = Explanation(facts=("5",), claim="the published convention gives 16.03", holds=True)
    assert replace(far_off, explanation=held).status == "explained"


def test_explanations_are_checked_against_the_published_convention():
    rows = {
        (c.source, c.quantity, tuple(c.case.values())): c
        for c in compare_tables_8_to_10("corrected", study=CORRECTED, published=PUBLISHED)
    }
    barrier = rows[("Table 10", "cost_occupants", (20.0, 2, 1))]
    assert barrier.status == "explained"
    assert barrier.explanation is not None
    assert "389.811" in barrier.explanation.claim
    # A study that does not reproduce the print leaves the row unexplained.
    wrong = compare_tables_8_to_10("corrected", study=CORRECTED, published=CORRECTED)
    statuses = {(c.source, c.quantity, tuple(c.case.values())): c.status for c in wrong}
    assert statuses[("Table 10", "cost_occupants", (20.0, 2, 1))] == "deviates"
