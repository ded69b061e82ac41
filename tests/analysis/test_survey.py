"""escs survey: every situation of CommonRoad files, planned, into one dataset."""

from __future__ import annotations

import io
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("commonroad")
pytest.importorskip("pyarrow")

from escs import InputError, plan
from escs.analysis import survey as survey_module
from escs.analysis.survey import (
    PLANNED,
    SURVEY_COLUMNS,
    plan_survey,
    run_survey,
    survey_rows,
)
from escs.analysis.sweep import check_part
from escs.cli import main
from escs.planning.commonroad import read_commonroad, situation_of

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "commonroad"
HIGHWAY = EXAMPLES / "USA_US101-3_3_T-1.xml"
ALL = sorted(EXAMPLES.glob("*.xml"))


@pytest.fixture(scope="module")
def small():
    """Every recorded vehicle of one highway file every 15 steps, in parts of 4."""
    return plan_survey([HIGHWAY], egos="all", every=15, chunk_size=4)


@pytest.fixture(scope="module")
def local(small, tmp_path_factory):
    out = tmp_path_factory.mktemp("survey") / "local"
    run_survey(small, out, progress=False)
    return survey_rows(out)


def test_every_row_is_the_plan_of_its_situation(small, local):
    """A row says what planning its situation with its policy says."""
    assert local.column_names == list(SURVEY_COLUMNS)
    assert local.num_rows == small.rows == len(small.situations) * 3
    seen = set()
    document = read_commonroad(HIGHWAY)  # what load_commonroad reads, once
    for row in local.to_pylist():
        key = (row["ego"], row["step"])
        if row["status"] != PLANNED:
            with pytest.raises(InputError) as caught:
                situation_of(document, ego=row["ego"], at=row["step"])
            assert row["status"] == str(caught.value)
            continue
        road = situation_of(
            document,
            ego=row["ego"],
            at=row["step"],
            options={"policy": row["policy"], "severity": row["severity"]},
        )
        direct = plan(road.scenario)
        chosen = direct.chosen_candidate
        assert row["chosen"] == direct.chosen
        assert row["chosen_name"] == chosen.name
        assert row["cost"] == chosen.cost
        assert row["worst_off"] == chosen.worst_off
        assert row["reason"] == direct.reason
        assert row["candidates"] == len(direct.candidates)
        assert row["unavoidable"] == all(c.outcome == "contact" for c in direct.candidates)
        assert row["contacts"] == len(chosen.contacts)
        assert row["contact_kind"] == (chosen.contacts[0].kind if chosen.contacts else "none")
        assert row["people_at_risk"] == chosen.people
        assert row["speed"] == road.scenario.speed
        seen.add(key)
    assert len(seen) >= 5


def test_a_row_equals_escs_plan_json(local):
    row = next(r for r in local.to_pylist() if r["status"] == PLANNED and r["contacts"])
    out = io.StringIO()
    argv = ["plan", str(HIGHWAY), "--ego", str(row["ego"]), "--at", str(row["step"])]
    assert main([*argv, "--policy", row["policy"], "--json"], stdout=out) == 0
    data = json.loads(out.getvalue())
    assert (data["chosen"], data["decision"]["cost"]) == (row["chosen"], row["cost"])
    assert data["decision"]["name"] == row["chosen_name"]
    assert len(data["candidates"]) == row["candidates"]
    assert data["decision"]["contact"]["kind"] == row["contact_kind"]


def test_the_planning_problems_by_default():
    survey = plan_survey(ALL, policies=("utilitarian",))
    assert [s[1] for s in survey.situations] == ["planning_problem"] * len(ALL)
    assert survey.rows == len(ALL)


def test_parts_are_checked_and_repaired(small, local, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(local_folder(small, tmp_path), out)
    assert all(check_part(small, i, out) is None for i in range(small.chunks))
    (out / "part-000001.parquet").write_bytes(b"broken")
    (out / "part-000002.parquet").unlink()
    result = run_survey(small, out, progress=False)
    assert result.computed == 2
    assert "part-000001.parquet" in result.repaired
    assert survey_rows(out).equals(local)


def local_folder(small, tmp_path):
    folder = tmp_path / "fresh"
    run_survey(small, folder, progress=False)
    return folder


def test_killed_then_rerun_gives_every_row_once(tmp_path, local, small):
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "escs", "survey", str(HIGHWAY), "--out", str(out)]
    argv += ["--egos", "all", "--every", "15", "--chunk-size", "4"]
    process = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and len(list(out.glob("part-*.parquet"))) < 1:
        time.sleep(0.005)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    done = len(list(out.glob("part-*.parquet")))
    assert 1 <= done < small.chunks  # really interrupted
    result = run_survey(small, out, progress=False)
    assert result.computed == small.chunks - done
    assert survey_rows(out).equals(local)


def test_processes_and_dask_equal_local(small, local, tmp_path):
    run_survey(small, tmp_path / "p", backend="processes", workers=2, progress=False)
    assert survey_rows(tmp_path / "p").equals(local)
    pytest.importorskip("distributed")
    run_survey(small, tmp_path / "d", backend="dask", local_cluster=2, progress=False)
    assert survey_rows(tmp_path / "d").equals(local)


def test_the_summary(small, local, tmp_path):
    summary = survey_module.summarise(local)
    assert summary["situations"] == len(small.situations)
    assert summary["planned"] + summary["skipped"] == summary["situations"]
    assert set(summary["policies"]) == {"deontological", "maximin", "utilitarian"}
    for numbers in summary["policies"].values():
        assert 0.0 <= numbers["unavoidable"] <= 1.0
    assert set(summary["disagreement"]) == {
        "deontological vs maximin", "deontological vs utilitarian", "maximin vs utilitarian"
    }  # fmt: skip
    bins = summary["unavoidable_by_speed"]
    assert sum(b["situations"] for b in bins) == summary["planned"]


def test_the_command_line(tmp_path):
    out = io.StringIO()
    argv = ["survey", str(HIGHWAY), "--out", str(tmp_path / "o"), "--policies", "maximin"]
    assert main([*argv, "--egos", "all", "--every", "30"], stdout=out) == 0
    text = out.getvalue()
    assert text.startswith("Survey: ")
    assert "maximin" in text
    assert "situations planned" in text
    out = io.StringIO()
    assert main([*argv, "--egos", "all", "--every", "30", "--json"], stdout=out) == 0
    data = json.loads(out.getvalue())
    assert data["computed"] == 0  # all there already
    assert set(data["summary"]["policies"]) == {"maximin"}
    assert (tmp_path / "o" / "_summary.json").is_file()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["README.md"], "Invalid scenario README.md: not a CommonRoad scenario"),
        (["missing.xml"], "Invalid scenario 'missing.xml': no such file."),
        (
            [str(HIGHWAY), "--every", "0"],
            "Invalid every 0: must be a whole number in 1..10000000.",
        ),
        ([str(HIGHWAY), "--policies", "kind"], "Invalid policies 'kind'"),
        ([str(HIGHWAY), "--chunk-size", "20000"], "Invalid chunk_size 20,000: must be <= 10,000"),
        ([str(HIGHWAY), "--egos", "some"], "argument --egos: invalid choice: 'some'"),
        ([str(HIGHWAY), "--backend", "gpu"], "Invalid backend 'gpu'"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv, message, tmp_path, capsys):
    root = Path(__file__).resolve().parents[2]
    cwd = os.getcwd()
    os.chdir(root)
    try:
        status = main(["survey", *argv, "--out", str(tmp_path / "o")])
    finally:
        os.chdir(cwd)
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1, err
    assert message in err, err
    assert not list((tmp_path / "o").glob("part-*")) if (tmp_path / "o").exists() else True


def test_limits_are_checked_before_any_plan(monkeypatch, tmp_path):
    monkeypatch.setattr(survey_module, "MAX_SITUATIONS", 10)
    with pytest.raises(InputError, match=r"^Invalid situations [\d,]+: must be <= 10 situations"):
        plan_survey([HIGHWAY], egos="all", every=1)
    with pytest.raises(InputError, match=r"^Invalid files 0: must be a whole number >= 1"):
        plan_survey([])


def test_a_file_that_changed_since_is_refused(tmp_path):
    copy = tmp_path / "road.xml"
    shutil.copy(HIGHWAY, copy)
    survey = plan_survey([copy], policies=("utilitarian",))
    copy.write_bytes(copy.read_bytes().replace(b"</commonRoad>", b"<!-- changed --></commonRoad>"))
    survey_module._DOCUMENTS.clear()  # as a new process would
    with pytest.raises(InputError, match=r"^Invalid scenario road\.xml: it changed since"):
        run_survey(survey, tmp_path / "o", progress=False)


def test_a_survey_and_a_sweep_never_share_a_folder(tmp_path):
    from escs.analysis.sweep import parse_grid, run_sweep

    grid = parse_grid("[grid]\nspeed = [10.0, 20.0]\n")
    run_sweep(grid, tmp_path / "sweep", progress=False)
    survey = plan_survey([HIGHWAY], policies=("utilitarian",))
    with pytest.raises(InputError, match=r"it holds the parts of an escs sweep, not of a survey"):
        run_survey(survey, tmp_path / "sweep", progress=False)
    run_survey(survey, tmp_path / "survey", progress=False)
    with pytest.raises(InputError, match=r"it holds the parts of an escs survey, not of a sweep"):
        run_sweep(grid, tmp_path / "survey", progress=False)


def test_a_running_survey_is_named_by_a_sweep_that_finds_it(tmp_path):
    from escs.analysis.sweep import parse_grid, run_sweep
    from escs.analysis.sweep.store import _locked

    grid = parse_grid("[grid]\nspeed = [10.0]\n")
    with (
        _locked(tmp_path, wait=False, kind="survey"),
        pytest.raises(InputError, match=r"another escs survey \(pid \d+"),
    ):
        run_sweep(grid, tmp_path, progress=False)


@pytest.mark.parametrize(
    "change",
    [
        {"chosen": None},
        {"chosen": -7},
        {"status": "skipped"},
        {"severity": "harm"},
        {"speed": float("nan")},
        {"unavoidable": None},
        {"candidates": None},
        {"cost": float("inf")},
        {"ego_int32": True},
    ],
    ids=lambda c: next(iter(c)),
)
def test_a_part_with_any_value_no_plan_gives_is_repaired(change, small, local, tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = tmp_path / "out"
    shutil.copytree(local_folder(small, tmp_path), out)
    path = out / "part-000000.parquet"
    rows = pq.read_table(path).to_pylist()
    k = next(i for i, r in enumerate(rows) if r["status"] == PLANNED)
    if "ego_int32" in change:
        table = pq.read_table(path)
        table = table.set_column(2, "ego", table["ego"].cast(pa.int32()))
    else:
        rows[k].update(change)
        table = pa.Table.from_pylist(rows, schema=survey_module._schema())
    pq.write_table(table, path)
    assert check_part(small, 0, out) is not None
    result = run_survey(small, out, progress=False)
    assert result.computed == 1
    assert survey_rows(out).equals(local)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: plan_survey(iter([HIGHWAY])), r"^Invalid files <.*: must be a sequence of paths"),
        (lambda: plan_survey([1]), r"^Invalid files\[0\] 1: must be a path"),
        (lambda: plan_survey([HIGHWAY, HIGHWAY]), r"^Invalid files\[1\] .*: is given twice"),
        (lambda: plan_survey([HIGHWAY], policies=None), r"^Invalid policies None: must be an"),
        (
            lambda: survey_module.Survey(
                files=("a.xml",), digests=("0",), situations=((3, "vehicle", 1, 0),)
            ),
            r"^Invalid situations\[0\] \(3, 'vehicle', 1, 0\): must be \(file index in 0\.\.0",
        ),
        (
            lambda: survey_module.Survey(
                files=("a.xml",), digests=("0",), situations=((0, "bogus", 1, 0),)
            ),
            r"^Invalid situations\[0\]",
        ),
        (
            lambda: survey_module.Survey(files=(1,), digests=("0",), situations=()),
            r"^Invalid files\[0\] 1: must be a path and its digest, text",
        ),
        (
            lambda: situation_of(read_commonroad(HIGHWAY), ego=363, at="3"),
            r"^Invalid at '3' in USA_US101-3_3_T-1\.xml: must be a whole time step",
        ),
        (
            lambda: situation_of(read_commonroad(HIGHWAY), options=5),
            r"^Invalid options 5 for USA_US101-3_3_T-1\.xml: must be a mapping",
        ),
        (lambda: situation_of("x.xml"), r"^Invalid document 'x\.xml': must be a CommonRoadDoc"),
    ],
)
def test_bad_calls_are_input_errors(call, message):
    with pytest.raises(InputError, match=message):
        call()


def test_files_without_a_situation_are_refused_before_anything_is_written(tmp_path):
    bare = tmp_path / "bare.xml"
    text = HIGHWAY.read_text()
    start, end = text.index("<planningProblem"), text.index("</planningProblem>")
    bare.write_text(text[:start] + text[end + len("</planningProblem>") :])
    with pytest.raises(InputError, match=r"^Invalid files 'bare\.xml': hold no planning problem"):
        plan_survey([bare])
    assert len(plan_survey([bare], egos="all").situations) > 0


def test_every_is_no_part_of_a_survey_of_planning_problems():
    a = plan_survey([HIGHWAY], every=3, policies=("utilitarian",))
    b = plan_survey([HIGHWAY], every=7, policies=("utilitarian",))
    assert a.fingerprint() == b.fingerprint()
    assert plan_survey([HIGHWAY], egos="all", every=2.0).every == 2


def test_ctrl_c_is_one_line_and_130(tmp_path):
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "escs", "survey", *map(str, ALL), "--out", str(out)]
    argv += ["--egos", "all", "--every", "5", "--chunk-size", "2"]  # parts for a while yet
    # A terminal's foreground job takes Ctrl-C; a pytest started in the background ignores
    # SIGINT, and a child would inherit that and finish.
    ignored = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        process = subprocess.Popen(
            argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            start_new_session=True,
        )  # fmt: skip
    finally:
        signal.signal(signal.SIGINT, ignored)
    deadline = time.time() + 120
    while time.time() < deadline and not list(out.glob("part-*.parquet")):
        time.sleep(0.01)
    os.killpg(process.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole group
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130
    assert err == "escs: interrupted; files already written are complete\n"


@pytest.mark.parametrize("kind", ["symlink", "fifo", "hardlink"])
def test_a_report_target_that_is_not_ours_is_refused_before_any_plan(kind, tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    target, kept = out / "_survey.png", tmp_path / "kept"
    kept.write_text("keep")
    if kind == "symlink":
        target.symlink_to(kept)
    elif kind == "fifo":
        os.mkfifo(target)
    else:
        os.link(kept, target)
    argv = ["survey", str(HIGHWAY), "--out", str(out), "--policies", "maximin", "--report"]
    assert main(argv) == 2
    assert "Invalid out" in capsys.readouterr().err
    assert not list(out.glob("part-*"))  # nothing planned
    assert kept.read_text() == "keep"
