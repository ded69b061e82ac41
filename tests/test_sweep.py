"""Sweeps: study files, chunked Parquet output, resuming after a kill, Dask = local."""

import io
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from escs.batch import evaluate
from escs.cli import main
from escs.sweep import load_study, parse_study, read_dataset, run_sweep

STUDY = """
[grid]
speed = {start = 10.0, stop = 30.0, num = 41}
distance = [10.0, 12.5]
occupants = [0, 1, 2]
pedestrians = [0, 1, 2, 3, 4]
conventions = ["corrected", "published"]
policies = ["utilitarian", "deontological", "maximin"]
[sweep]
chunk_size = 700
"""


@pytest.fixture(scope="module")
def study():
    return parse_study(STUDY)


@pytest.fixture(scope="module")
def local(study, tmp_path_factory):
    folder = tmp_path_factory.mktemp("local")
    run_sweep(study, folder, progress=False)
    return read_dataset(folder)


def test_grid_and_columns(study, local):
    assert study.rows == 41 * 2 * 3 * 5 * 2 * 3
    assert local.num_rows == study.rows
    assert local.column_names == [
        "speed",
        "distance",
        "occupants",
        "pedestrians",
        "convention",
        "policy",
        "cost_barrier",
        "cost_pedestrians",
        "decision",
    ]


def test_rows_equal_the_batch_evaluator(local):
    table = local.to_pydict()
    rows = [
        i
        for i, (c, p) in enumerate(zip(table["convention"], table["policy"], strict=True))
        if c == "published" and p == "utilitarian"
    ]
    pick = np.asarray(rows[::37])
    speed = np.asarray(table["speed"])[pick]
    result = evaluate(
        speed,
        np.asarray(table["occupants"])[pick],
        np.asarray(table["pedestrians"])[pick],
        np.asarray(table["distance"])[pick],
        convention="published",
    )
    np.testing.assert_array_equal(result.cost_barrier, np.asarray(table["cost_barrier"])[pick])
    assert [table["decision"][i] for i in pick] == result.decision_names.tolist()
    deontological = {
        d for d, p in zip(table["decision"], table["policy"], strict=True) if p == "deontological"
    }
    assert deontological == {"barrier"}


def test_rerun_computes_nothing_and_resumes_missing_chunks(study, local, tmp_path):
    first = run_sweep(study, tmp_path, progress=False)
    assert first.computed == study.chunks
    assert run_sweep(study, tmp_path, progress=False).computed == 0
    for name in ("part-000002.parquet", "part-000005.parquet"):
        (tmp_path / name).unlink()
    (tmp_path / ".part-000009.parquet.4242.tmp").write_bytes(b"half a file")  # killed worker
    again = run_sweep(study, tmp_path, progress=False)
    assert again.computed == 2
    assert not list(tmp_path.glob("*.tmp"))
    assert read_dataset(tmp_path).equals(local)


def test_killed_process_then_rerun_gives_every_row_once(tmp_path, local):
    path = tmp_path / "study.toml"
    path.write_text(STUDY.replace("chunk_size = 700", "chunk_size = 20"))
    out = tmp_path / "out"
    process = subprocess.Popen(
        [sys.executable, "-m", "escs", "sweep", str(path), "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.time() + 120
    while time.time() < deadline and len(list(out.glob("part-*.parquet"))) < 3:
        time.sleep(0.005)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    done = len(list(out.glob("part-*.parquet")))
    assert done >= 3
    study = load_study(path)
    assert done < study.chunks  # really interrupted
    result = run_sweep(study, out, progress=False)
    assert result.computed == study.chunks - done
    table = read_dataset(out)
    assert table.num_rows == study.rows
    assert table.to_pydict() == local.to_pydict()  # every row once, in grid order


def test_processes_and_dask_equal_local(study, local, tmp_path):
    run_sweep(study, tmp_path / "p", backend="processes", workers=2, progress=False)
    assert read_dataset(tmp_path / "p").equals(local)
    run_sweep(study, tmp_path / "d", backend="dask", local_cluster=2, progress=False)
    assert read_dataset(tmp_path / "d").equals(local)


def test_cli_summary_and_map(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(STUDY)
    out = io.StringIO()
    assert main(["sweep", str(path), "--out", str(tmp_path / "o"), "--json"], stdout=out) == 0
    data = json.loads(out.getvalue())
    assert data["rows"] == 7380
    assert set(data["summary"]["shares"]) == {
        f"{c}/{p}"
        for c in ("corrected", "published")
        for p in ("utilitarian", "deontological", "maximin")
    }
    assert (tmp_path / "o" / "_decision-map.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "o" / "_summary.json").is_file()


def test_a_folder_holds_one_study(study, tmp_path):
    run_sweep(parse_study(STUDY.replace("num = 41", "num = 3")), tmp_path, progress=False)
    with pytest.raises(ValueError, match=r"holds the chunks of a different study"):
        run_sweep(study, tmp_path, progress=False)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("[grid]", "[grd]"), "Invalid grd"),
        (
            ("distance = [10.0, 12.5]", "distance = [10.0, -1.0]"),
            "Invalid grid.distance -1.0 in s.toml: must be > 0 [m].",
        ),
        (
            ("occupants = [0, 1, 2]", "occupants = [0, 1.5]"),
            "Invalid grid.occupants 1.5 in s.toml: every value must be a whole number >= 0.",
        ),
        (
            ("num = 41", "num = 0"),
            "Invalid grid.speed.num 0 in s.toml: must be a whole number >= 1.",
        ),
        (
            ("stop = 30.0", "stop = 60.0"),
            "Invalid grid.speed 48.75 in s.toml: must be > 0 and <= 47.8",
        ),
        (
            ('"maximin"]', '"kantian"]'),
            "Invalid grid.policies 'kantian' in s.toml: must be one of",
        ),
        (
            ("chunk_size = 700", "chunk_size = 0"),
            "Invalid sweep.chunk_size 0 in s.toml: must be a whole number >= 1.",
        ),
        (("chunk_size = 700", "chunks = 7"), "Invalid sweep.chunks 7 in s.toml: unknown key"),
        (
            ("pedestrians = [0, 1, 2, 3, 4]", "pedestrians = [1, 1]"),
            "Invalid grid.pedestrians [1, 1] in s.toml: values must be distinct.",
        ),
    ],
)
def test_bad_study_files_write_nothing(tmp_path, capsys, change, message):
    path = tmp_path / "s.toml"
    old, new = change
    path.write_text(STUDY.replace(old, new, 1))
    status = main(["sweep", str(path), "--out", str(tmp_path / "out")], stdout=io.StringIO())
    err = capsys.readouterr().err
    assert status == 2
    assert message in err
    assert err.count("\n") == 1
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["--backend", "spark"],
            "Invalid backend 'spark': must be one of local, processes, dask.",
        ),
        (["--local-cluster", "2"], "Invalid backend 'local': a scheduler or local cluster needs"),
        (["--backend", "dask", "--local-cluster", "0"], "Invalid local_cluster 0"),
    ],
)
def test_bad_options(tmp_path, capsys, argv, message):
    path = tmp_path / "s.toml"
    path.write_text(STUDY)
    status = main(
        ["sweep", str(path), "--out", str(tmp_path / "out"), *argv], stdout=io.StringIO()
    )
    assert status == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_summary_says_where_the_decision_flips(study, tmp_path):
    result = run_sweep(study, tmp_path, progress=False)
    flips = result.summary["flips"]
    assert flips
    example = next(
        f
        for f in flips
        if f["convention"] == "corrected"
        and f["policy"] == "utilitarian"
        and f["occupants"] == 2
        and f["pedestrians"] == 2
        and f["distance"] == 10.0
    )
    assert all(10.0 < v < 30.0 for v in example["speeds"])
    total = sum(
        len(f["speeds"])
        for f in flips
        if f["convention"] == "corrected" and f["policy"] == "utilitarian"
    )
    assert total == result.summary["flips_along_speed"]["corrected/utilitarian"]
    table = read_dataset(tmp_path)
    grouped = table.group_by(["convention", "policy"]).aggregate([("cost_barrier", "mean")])
    assert grouped.num_rows == 6


def test_over_limit_count_writes_nothing(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(STUDY.replace("pedestrians = [0, 1, 2, 3, 4]", "pedestrians = [100000000000]"))
    status = main(["sweep", str(path), "--out", str(tmp_path / "out")], stdout=io.StringIO())
    assert status == 2
    assert "must be a whole number <= 1000000000" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_bad_scheduler_is_one_line(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(STUDY)
    status = main(
        [
            "sweep",
            str(path),
            "--out",
            str(tmp_path / "out"),
            "--backend",
            "dask",
            "--scheduler",
            "not an address",
        ],
        stdout=io.StringIO(),
    )
    err = capsys.readouterr().err
    assert status == 2
    assert err.startswith("escs: error: Invalid scheduler 'not an address': cannot connect")
    assert err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_evaluate_at_the_top_level():
    import escs

    assert escs.evaluate([20.0], 2, 2).decision_names.tolist() == ["pedestrians"]
    with pytest.raises(AttributeError, match="no attribute 'evaluat'"):
        escs.evaluat  # noqa: B018
