"""``escs bench``: goals with verdicts, limits checked before any allocation."""

import io
import json
import math
import os

import pytest

from escs import evaluate
from escs._io import EXAMPLES
from escs.analysis import bench
from escs.analysis.bench import BenchResult, Goal, run_bench
from escs.cli import main


def _result(ratio: float, plan_time: float = 1e-4, reference_time: float = 1.0) -> BenchResult:
    return BenchResult(
        scenarios=1000,
        evaluate_rate=ratio * 1e8,
        fresh_rate=ratio * 0.8e8,
        copy_rate=1e8,
        evaluate_ratio=ratio,
        threads=2,
        thread_speedup=1.5,
        plan_time=plan_time,
        reference_time=reference_time,
        plan_1001_time=1e-3,
        walled_1001_time=1e-3,
        same_choice=None if math.isnan(reference_time) else True,
        decide_time=2e-5,
        import_ratio=0.5,
        process_time=0.2,
    )


NAMES = [
    "batch_vs_copy",
    "batch_threads",
    "plan_41",
    "plan_1001",
    "plan_walled_1001",
    "decide",
    "import_vs_numpy",
    "decide_process",
]


def test_goals_and_verdicts():
    met = _result(0.7)
    assert [g.name for g in met.goals] == [*NAMES, "plan_vs_reference", "plan_same_choice"]
    assert met.met
    missed = _result(0.1, plan_time=3e-3)
    assert [g.met for g in missed.goals] == [False, True, False, *[True] * 7]
    assert not missed.met
    assert Goal(name="x", measured=2.0, target=2.0, unit="ms", at_least=False).met
    assert [g.name for g in _result(0.7, reference_time=math.nan).goals] == NAMES


@pytest.mark.parametrize(
    ("ratio", "check", "status"), [(0.7, True, 0), (0.1, True, 1), (0.1, False, 0)]
)
def test_check_turns_a_missed_goal_into_status_1(monkeypatch, ratio, check, status):
    monkeypatch.setattr(bench, "run_bench", lambda *a, **k: _result(ratio))
    out = io.StringIO()
    argv = ["bench", "--scenarios", "1000", *(["--check"] if check else [])]
    assert main(argv, stdout=out) == status
    text = out.getvalue()
    if ratio < 0.6:
        assert "batch_vs_copy               10 %  >=     60 %   NOT MET" in text
        assert "Verdict: 1 of 10 goals not met (batch_vs_copy)" in text
    else:
        assert "Verdict: every goal met" in text
    out = io.StringIO()
    assert main([*argv, "--json"], stdout=out) == status
    data = json.loads(out.getvalue())
    assert data["met"] is (ratio >= 0.6)
    assert data["goals"][0] == {
        "name": "batch_vs_copy",
        "measured": pytest.approx(100 * ratio),
        "target": 60.0,
        "unit": "%",
        "at_least": True,
        "met": ratio >= 0.6,
    }


def test_real_scenarios_against_the_checker_and_a_surveys_rate():
    pytest.importorskip("commonroad_dc")
    from escs._io import EXAMPLES

    ratio, rate = bench._real_times(1, [EXAMPLES / "commonroad" / "USA_US101-3_3_T-1.xml"], 100)
    assert 0 < ratio < math.inf
    assert rate > 0
    result = _result(0.7)
    measured = BenchResult(**{**_fields(result), "real_ratio": 0.4, "survey_rate": 150.0})
    goals = {g.name: g for g in measured.goals}
    assert goals["plan_real_vs_checker"].met
    assert not goals["survey_rate"].met  # at least 200 situations a second


def _fields(result):
    import dataclasses

    return {f.name: getattr(result, f.name) for f in dataclasses.fields(result)}


def test_scaling_plans_beside_the_checker_and_their_goal():
    pytest.importorskip("commonroad_dc")
    (point,) = bench._scaling(1, movers=(5,), candidates=(11,))
    assert (point.movers, point.candidates) == (5, 11)
    assert 0 < point.first <= point.every * 3  # first contacts only: no more work
    assert point.checker > 0
    large = bench.Scaling(200, 1001, 0.04, 0.5, 0.2)
    measured = BenchResult(**{**_fields(_result(0.7)), "scaling": (point, large)})
    goals = {g.name: g for g in measured.goals}
    assert goals["plan_200_movers_1001"].measured == pytest.approx(40.0)
    assert goals["plan_200_movers_1001"].met  # at most 50 ms
    assert measured.to_dict()["scaling"][1] == {
        "movers": 200, "candidates": 1001, "first": 0.04, "every": 0.5, "checker": 0.2,
    }  # fmt: skip
    assert "plan_200_movers_1001" not in {g.name for g in _result(0.7).goals}


def test_bench_prints_and_plots_the_scaling_plans(monkeypatch, tmp_path):
    pytest.importorskip("matplotlib")
    pytest.importorskip("commonroad_dc")
    points = tuple(
        bench.Scaling(movers, size, 1e-3 * movers, 3e-3 * movers, 2e-3 * movers)
        for movers in (20, 200)
        for size in (81, 1001)
    )
    monkeypatch.setattr(
        bench,
        "run_bench",
        lambda *a, **k: BenchResult(**{**_fields(_result(0.7)), "scaling": points}),
    )
    out = io.StringIO()
    target = tmp_path / "scaling.png"
    assert main(["bench", "--scenarios", "1000", "--plot", str(target)], stdout=out) == 0
    assert target.read_bytes().startswith(b"\x89PNG")
    text = out.getvalue()
    assert "    200      1,001       200.0 ms       600.0 ms   400.0 ms" in text
    assert "plan_200_movers_1001" in text


def test_bench_refuses_a_bad_plot_before_measuring(monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(bench, "run_bench", lambda *a, **k: pytest.fail("measured"))
    assert main(["bench", "--plot", str(tmp_path / "scaling.gif")], stdout=io.StringIO()) == 2
    assert capsys.readouterr().err.startswith("escs: error: Invalid plot ")


def test_runs_small_and_warms_up(monkeypatch):
    monkeypatch.setattr(bench, "_real_times", lambda repeats: (math.nan, math.nan))  # above
    monkeypatch.setattr(bench, "_scaling", lambda repeats: ())  # above
    batches = []

    def counted(speed, *args, **kwargs):
        batches.append((len(speed), kwargs.get("out") is not None))
        return evaluate(speed, *args, **kwargs)

    monkeypatch.setattr(bench, "evaluate", counted)
    result = run_bench(2000, repeats=1, reference=False, explorer=False)
    assert len(batches) > 2  # the timed runs and at least one untimed run first
    # The goal's batch writes into outputs written before, as the copy does; the
    # rate into new ones is timed beside it.
    assert set(batches) == {(2000, True), (2000, False)}
    assert result.scenarios == 2000
    assert result.evaluate_rate > 0
    assert result.fresh_rate > 0
    assert result.copy_rate > 0
    assert result.evaluate_ratio > 0
    assert result.plan_time > 0
    assert result.new_plan_time > 0  # a new scenario each time: what it keeps, built anew
    assert math.isnan(result.reference_time)


def test_run_bench_rejects_a_small_batch():
    with pytest.raises(ValueError, match=r"^Invalid scenarios 10: must be a whole number >= 1000"):
        run_bench(10)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["--scenarios", "100000000000"],
            "Invalid scenarios 100,000,000,000: must be <= 16,777,216 scenarios (the documented "
            "limit).",
        ),
        (["--scenarios", "10"], "Invalid scenarios 10: must be a whole number >= 1000."),
        (["--repeats", "0"], "Invalid repeats 0: must be a whole number >= 1."),
        (["--scenarios", "many"], "Invalid scenarios 'many': must be a whole number."),
    ],
)
def test_limits_before_any_allocation(capsys, argv, message):
    assert main(["bench", *argv], stdout=io.StringIO()) == 2
    assert capsys.readouterr().err == f"escs: error: {message}\n"


def test_busy_keeps_a_core_busy_and_cleans_up(monkeypatch):
    import psutil

    seen = []

    def spy(*args):  # what the measurement would see, without measuring
        children = psutil.Process().children()
        seen.extend(c for c in children if "while True" in " ".join(c.cmdline()))
        return _result(0.7)

    monkeypatch.setattr(bench, "_measure", spy)
    result = run_bench(2000, repeats=1, reference=False, busy=True, explorer=False)
    assert result.busy
    assert len(seen) == 1
    assert not psutil.pid_exists(seen[0].pid)  # killed and reaped


def test_the_explorers_goals_and_their_lines(monkeypatch):
    import dataclasses

    timed = dataclasses.replace(
        _result(0.7),
        explore_decide_time=0.012,
        explore_plan_time=0.06,
        explore_upload_time=0.2,
        explore_uploads=(("a.xml", 170_000, 0.1), ("b.xml", 610_000, 0.3)),
    )
    goals = {g.name: g for g in timed.goals}
    assert [goals[n].met for n in ("explore_decide", "explore_plan_toml", "explore_upload")] == [
        True,
        False,
        False,
    ]
    assert (goals["explore_upload"].measured, goals["explore_upload"].target) == (200.0, 150.0)
    assert timed.to_dict()["explore_uploads"][1] == {
        "file": "b.xml",
        "bytes": 610_000,
        "time": 0.3,
    }
    monkeypatch.setattr(bench, "run_bench", lambda *a, **k: timed)
    out = io.StringIO()
    assert main(["bench"], stdout=out) == 0
    assert (
        "escs explore in Chromium, input to updated page: Decide 12.0 ms, TOML plans 60.0 ms, "
        "CommonRoad uploads, each file read anew: a.xml (170 kB) 100 ms; b.xml (610 kB) 300 ms"
    ) in out.getvalue()
    monkeypatch.setattr(bench, "run_bench", lambda *a, **k: _result(0.7))
    monkeypatch.setattr("escs.analysis.browser.missing", lambda: "Debian's chromium")
    out = io.StringIO()
    assert main(["bench"], stdout=out) == 0
    assert "escs explore: not measured (needs Debian's chromium)" in out.getvalue()
    out = io.StringIO()
    assert main(["bench", "--no-explorer"], stdout=out) == 0
    assert "escs explore" not in out.getvalue()


def test_the_explorer_is_timed_in_chromium():
    from escs.analysis.browser import explorer_times, missing

    if missing() is not None:
        if os.environ.get("CI"):
            pytest.fail(f"the explorer's latencies are measured on CI: {missing()} is missing")
        pytest.skip(f"needs {missing()}")
    times = explorer_times(1)
    assert times is not None
    for seconds in (times.decide, times.plan, times.upload):  # measured, never judged here
        assert math.isfinite(seconds)
        assert seconds > 0
    assert [name for name, _, _ in times.uploads] == sorted(
        (p.name for p in (EXAMPLES / "commonroad").glob("*.xml")),
        key=lambda name: (EXAMPLES / "commonroad" / name).stat().st_size,
    )
    assert all(seconds > 0 for _, _, seconds in times.uploads)


def test_a_browser_that_fails_costs_its_part_not_the_run(monkeypatch):
    monkeypatch.setattr(bench, "_real_times", lambda repeats: (math.nan, math.nan))
    monkeypatch.setattr(bench, "_scaling", lambda repeats: ())
    monkeypatch.setattr(bench, "_trajectory_times", lambda repeats: (math.nan, math.nan))
    monkeypatch.setattr(bench, "_commonroad_times", lambda repeats: (math.nan, math.nan))

    def broken(repeats):
        raise RuntimeError("the explorer refused a benchmark input:\n  Invalid request")

    monkeypatch.setattr(bench, "_explorer_times", broken)
    result = run_bench(2000, repeats=1, reference=False)
    assert result.explore_failure == (
        "RuntimeError: the explorer refused a benchmark input: Invalid request"
    )
    assert math.isnan(result.explore_decide_time)
    assert "explore_decide" not in {g.name for g in result.goals}
    monkeypatch.setattr(bench, "run_bench", lambda *a, **k: result)
    out = io.StringIO()
    assert main(["bench"], stdout=out) == 0
    assert "escs explore: not measured (RuntimeError: the explorer refused" in out.getvalue()


def test_without_commonroad_the_uploads_are_not_timed(monkeypatch):
    import dataclasses

    timed = dataclasses.replace(
        _result(0.7), explore_decide_time=0.012, explore_plan_time=0.04, explore_uploads=()
    )
    assert "explore_upload" not in {g.name for g in timed.goals}
    monkeypatch.setattr(bench, "run_bench", lambda *a, **k: timed)
    out = io.StringIO()
    assert main(["bench"], stdout=out) == 0
    assert "CommonRoad uploads not measured (install the extra 'commonroad')" in out.getvalue()


def test_a_plan_of_a_new_scenario_is_printed_beside_a_plan_again(monkeypatch):
    import dataclasses

    timed = dataclasses.replace(_result(0.7, plan_time=4e-4), new_plan_time=6e-4)
    assert timed.to_dict()["new_plan_time"] == 6e-4
    assert "plan_41_new" not in {g.name for g in timed.goals}  # information, not a goal
    monkeypatch.setattr(bench, "run_bench", lambda *a, **k: timed)
    out = io.StringIO()
    assert main(["bench", "--no-explorer"], stdout=out) == 0
    assert (
        "plan, 41 paths:               0.400 ms planned again, 0.600 ms a new scenario each time"
    ) in out.getvalue()
