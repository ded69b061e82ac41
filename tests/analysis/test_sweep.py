"""Sweeps: study files, chunked Parquet output, resuming after a kill, Dask = local."""

import io
import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from escs.analysis.sweep import (
    SweepGrid,
    check_part,
    decision_map_of,
    load_grid,
    parse_grid,
    read_dataset,
    run_sweep,
    steering_map_of,
)
from escs.cli import main
from escs.decision.batch import evaluate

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
    return parse_grid(STUDY)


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
    study = load_grid(path)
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
    run_sweep(parse_grid(STUDY.replace("num = 41", "num = 3")), tmp_path, progress=False)
    with pytest.raises(ValueError, match=r"holds the chunks of a different study"):
        run_sweep(study, tmp_path, progress=False)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("[grid]", "[grd]"), "Invalid grd"),
        (
            ("distance = [10.0, 12.5]", "distance = [10.0, -1.0]"),
            "Invalid grid.distance -1.0 in s.toml: must be finite and > 0 [m].",
        ),
        (
            ("occupants = [0, 1, 2]", "occupants = [0, 1.5]"),
            "Invalid grid.occupants 1.5 in s.toml: must be a whole number in 0..5.",
        ),
        (
            ("num = 41", "num = 0"),
            "Invalid grid.speed.num 0 in s.toml: must be a whole number >= 1.",
        ),
        (
            ("stop = 30.0", "stop = 60.0"),
            "Invalid grid.speed 48.75 in s.toml: must be finite and > 0 and <= 47.8 [m/s].",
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
            "Invalid grid.pedestrians (1, 1) in s.toml: values must be distinct.",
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


# --------------------------------------------------------------------------------------
# Issue 8: one study per folder, damaged parts, workers, interrupts, limits
# --------------------------------------------------------------------------------------

SMALL = STUDY.replace("num = 41", "num = 5")
NO_MAP = SMALL.replace("pedestrians = [0, 1, 2, 3, 4]", "pedestrians = [2]").replace(
    "chunk_size = 700", "chunk_size = 140"
)  # 180 rows in 2 chunks; one pedestrian count, so `escs sweep` draws no decision map


def _reference_summary(study, directory):
    """The summary computed from the whole decision grid at once."""
    steer = steering_map_of(study, directory)
    changes = np.diff(steer.astype(np.int8), axis=-1) != 0
    speeds = np.asarray(study.speed)
    shares, counts, flips = {}, {}, []
    for c, convention in enumerate(study.conventions):
        for p, policy in enumerate(study.policies):
            key = f"{convention}/{policy}"
            share = float(steer[c, p].mean())
            shares[key] = {"pedestrians": share, "barrier": 1.0 - share}
            counts[key] = int(changes[c, p].sum())
            for o, n, d in np.argwhere(changes[c, p].any(axis=-1)):
                where = np.flatnonzero(changes[c, p, o, n, d])
                flips.append(
                    {
                        "convention": convention,
                        "policy": policy,
                        "occupants": study.occupants[o],
                        "pedestrians": study.pedestrians[n],
                        "distance": study.distance[d],
                        "speeds": ((speeds[where] + speeds[where + 1]) / 2).tolist(),
                    }
                )
    return shares, counts, flips


@pytest.mark.parametrize("chunk_size", [700, 41, 1, 100_000])
def test_streamed_summary_equals_the_whole_grid(tmp_path, chunk_size):
    study = parse_grid(STUDY.replace("chunk_size = 700", f"chunk_size = {chunk_size}"))
    if chunk_size == 1:  # one file per row: 360 rows, every flip between two chunks
        small = SMALL.replace("occupants = [0, 1, 2]", "occupants = [0, 2]")
        small = small.replace("pedestrians = [0, 1, 2, 3, 4]", "pedestrians = [0, 2, 4]")
        study = parse_grid(small.replace("chunk_size = 700", "chunk_size = 1"))
    result = run_sweep(study, tmp_path, progress=False)
    shares, counts, flips = _reference_summary(study, tmp_path)
    assert flips  # the grid has flips to find
    assert result.summary["shares"] == shares
    assert result.summary["flips_along_speed"] == counts
    assert result.summary["flips"] == flips
    assert result.summary["flip_lines"] == len(flips)
    assert result.summary["flips_truncated"] is False


def test_decision_map_streams_and_strides(study, tmp_path):
    run_sweep(study, tmp_path, progress=False)
    whole = steering_map_of(study, tmp_path)
    full = decision_map_of(study, tmp_path)
    np.testing.assert_array_equal(full.steer, whole[:, :, :, :, 0, :])
    strided = decision_map_of(study, tmp_path, most=4)
    pick = [0, 13, 27, 40]  # evenly strided, first and last kept
    assert strided.speeds.tolist() == [study.speed[i] for i in pick]
    np.testing.assert_array_equal(strided.steer, whole[:, :, :, [0, 1, 3, 4], 0, :][..., pick])


def _hold_lock(folder):
    """Hold a sweep's folder lock from another process; return it once held."""
    folder.mkdir(parents=True, exist_ok=True)
    code = (
        "import fcntl, json, os, sys, time\n"
        f"fd = os.open({str(folder / '.escs-sweep.lock')!r}, os.O_RDWR | os.O_CREAT)\n"
        "fcntl.flock(fd, fcntl.LOCK_EX)\n"
        "os.write(fd, json.dumps({'pid': os.getpid(), 'host': 'h', 'since': 'now'}).encode())\n"
        "print('held', flush=True)\n"
        "sys.stdin.read()\n"
    )
    holder = subprocess.Popen(
        [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    assert holder.stdout.readline() == "held\n"
    return holder


def test_a_second_run_on_a_held_folder_exits_naming_the_holder(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(SMALL)
    holder = _hold_lock(tmp_path / "out")
    try:
        status = main(["sweep", str(path), "--out", str(tmp_path / "out")], stdout=io.StringIO())
        err = capsys.readouterr().err
        assert status == 2
        assert err == (
            f"escs: error: Invalid out {str(tmp_path / 'out')!r}: another escs sweep (pid "
            f"{holder.pid} on 'h' since now) is writing there; wait for it (--wait) or use "
            "another folder.\n"
        )
        assert not list((tmp_path / "out").glob("part-*"))
        assert not (tmp_path / "out" / "_study.json").exists()
    finally:
        holder.communicate("")


def test_wait_waits_for_the_holder(study, tmp_path):
    holder = _hold_lock(tmp_path)
    results = []
    waiting = threading.Thread(
        target=lambda: results.append(run_sweep(study, tmp_path, progress=False, wait=True))
    )
    waiting.start()
    time.sleep(0.5)
    assert waiting.is_alive()  # still waiting
    assert not list(tmp_path.glob("part-*"))
    holder.communicate("")
    waiting.join(timeout=120)
    assert results[0].computed == study.chunks


def test_two_studies_started_together_never_mix(tmp_path):
    first, second = tmp_path / "a.toml", tmp_path / "b.toml"
    first.write_text(NO_MAP)
    second.write_text(NO_MAP.replace("distance = [10.0, 12.5]", "distance = [10.0, 15.0]"))
    out = tmp_path / "c"
    runs = [
        subprocess.Popen(
            [sys.executable, "-m", "escs", "sweep", str(p), "--out", str(out)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        for p in (first, second)
    ]
    outcomes = [(run.wait(timeout=300), run.stderr.read()) for run in runs]
    for run in runs:
        run.stderr.close()
    assert sorted(status for status, _ in outcomes) == [0, 2]
    won, lost = (first, second) if outcomes[0][0] == 0 else (second, first)
    message = next(err for status, err in outcomes if status == 2)
    assert message.count("\n") == 1
    assert (
        "another escs sweep" in message
        or "another escs run (a process that has not said" in message  # not yet written
        or "holds the chunks of a different study" in message
    )
    study = load_grid(won)
    assert json.loads((out / "_study.json").read_text())["fingerprint"] == study.fingerprint()
    table = read_dataset(out)
    assert table.num_rows == study.rows
    assert sorted(set(table["distance"].to_pylist())) == list(study.distance)
    assert lost != won


def test_damaged_parts_are_recomputed_and_named(study, local, tmp_path):
    run_sweep(study, tmp_path, progress=False)
    part = tmp_path / "part-000005.parquet"
    os.truncate(part, 100)
    (tmp_path / "part-000007.parquet").write_bytes((tmp_path / "part-000001.parquet").read_bytes())
    (tmp_path / "part-000010.parquet").write_bytes(b"")
    result = run_sweep(study, tmp_path, progress=False)
    assert result.computed == 3
    assert set(result.repaired) == {
        "part-000005.parquet",
        "part-000007.parquet",
        "part-000010.parquet",
    }
    assert result.repaired["part-000005.parquet"].startswith("unreadable (")
    assert result.repaired["part-000007.parquet"] == (
        "column speed does not hold its chunk's grid values; computed again"
    )
    assert read_dataset(tmp_path).equals(local)
    assert run_sweep(study, tmp_path, progress=False).repaired == {}


def test_check_part_reasons(study, tmp_path):
    import pyarrow.parquet as pq

    run_sweep(study, tmp_path, progress=False)
    assert check_part(study, 3, tmp_path) is None
    table = pq.read_table(tmp_path / "part-000003.parquet")
    pq.write_table(table.slice(0, 10), tmp_path / "part-000003.parquet")
    assert check_part(study, 3, tmp_path) == "holds 10 rows, not its chunk's 700"
    pq.write_table(table.drop_columns(["decision"]), tmp_path / "part-000003.parquet")
    assert check_part(study, 3, tmp_path) == "columns differ from the dataset's"


def test_cli_says_what_it_repaired(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(NO_MAP)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out)], stdout=io.StringIO()) == 0
    os.truncate(out / "part-000000.parquet", 100)
    text = io.StringIO()
    assert main(["sweep", str(path), "--out", str(out)], stdout=text) == 0
    assert "Repaired part-000000.parquet: unreadable (" in text.getvalue()
    assert "(1 computed now, 1 already there)" in text.getvalue()


def _children(pid):
    import psutil

    return psutil.Process(pid).children(recursive=True)


def _wait_for_parts(out, count=1, timeout=180):
    """Wait until ``count`` parts are written: the workers are computing."""
    deadline = time.time() + timeout
    while len(list(out.glob("part-*.parquet"))) < count:
        assert time.time() < deadline, "no part was written"
        time.sleep(0.02)


def _sweep_process(path, out, *options, session=False):
    return subprocess.Popen(
        [sys.executable, "-m", "escs", "sweep", str(path), "--out", str(out), *options],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=session,
    )


LONG = NO_MAP.replace("num = 5", "num = 10000").replace(
    "chunk_size = 140", "chunk_size = 1000"
)  # 360,000 rows in 360 chunks: still running, for seconds, when the first part is written


def test_a_killed_pool_worker_is_retried(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(LONG)
    process = _sweep_process(path, tmp_path / "out", "--backend", "processes", "--workers", "2")
    _wait_for_parts(tmp_path / "out")
    worker = next(c for c in _children(process.pid) if "spawn_main" in " ".join(c.cmdline()))
    worker.kill()
    out, err = process.communicate(timeout=300)
    assert process.returncode == 0, err
    assert "A worker process died; its chunks were computed again (1 retry)" in out
    study = load_grid(path)
    assert read_dataset(tmp_path / "out").num_rows == study.rows
    assert all(check_part(study, i, tmp_path / "out") is None for i in range(study.chunks))


def test_a_killed_dask_worker_is_counted(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(LONG)
    process = _sweep_process(path, tmp_path / "out", "--backend", "dask", "--local-cluster", "2")
    _wait_for_parts(tmp_path / "out")
    server = next(c for c in _children(process.pid) if "forkserver" in " ".join(c.cmdline()))
    server.children()[0].kill()  # a worker: its nanny starts another
    out, err = process.communicate(timeout=300)
    assert process.returncode == 0, err
    assert "A worker process died; its chunks were computed again (1 retry)" in out
    study = load_grid(path)
    assert read_dataset(tmp_path / "out").num_rows == study.rows
    assert all(check_part(study, i, tmp_path / "out") is None for i in range(study.chunks))


def test_workers_die_with_their_killed_parent(tmp_path):
    import psutil

    path = tmp_path / "s.toml"
    path.write_text(LONG)
    process = _sweep_process(path, tmp_path / "out", "--backend", "processes", "--workers", "2")
    _wait_for_parts(tmp_path / "out")
    family = _children(process.pid)
    assert len(family) >= 2
    process.kill()
    process.communicate()
    _, alive = psutil.wait_procs(family, timeout=60)
    assert not alive, [p.cmdline() for p in alive]


@pytest.mark.parametrize(
    "options",
    [
        ("--backend", "local"),
        ("--backend", "processes", "--workers", "2"),
        ("--backend", "dask", "--local-cluster", "2"),
    ],
)
def test_ctrl_c_is_one_line_and_130_on_every_backend(tmp_path, options):
    import psutil

    path = tmp_path / "s.toml"
    path.write_text(LONG)
    # A terminal's foreground job takes Ctrl-C; but pytest started in the background (`&`
    # in a script, nohup) ignores SIGINT, and a child would inherit that and finish.
    ignored = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        process = _sweep_process(path, tmp_path / "out", *options, session=True)
    finally:
        signal.signal(signal.SIGINT, ignored)
    _wait_for_parts(tmp_path / "out")
    family = _children(process.pid)
    os.killpg(process.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole group
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130
    assert err == "escs: interrupted; files already written are complete\n"
    _, alive = psutil.wait_procs(family, timeout=60)
    assert not alive


def test_worker_counts_are_bounded_by_the_machine(tmp_path, capsys):
    from escs._validation import available_cores

    path = tmp_path / "s.toml"
    path.write_text(SMALL)
    out = str(tmp_path / "out")
    cores = available_cores()
    for argv, field in (
        (["--backend", "dask", "--local-cluster", "1000"], "local_cluster"),
        (["--backend", "processes", "--workers", "1000"], "workers"),
    ):
        assert main(["sweep", str(path), "--out", out, *argv], stdout=io.StringIO()) == 2
        err = capsys.readouterr().err
        assert err == (
            f"escs: error: Invalid {field} 1000: must be <= {cores} (the cores this machine "
            "has).\n"
        )
    assert main(["sweep", str(path), "--out", out, "--workers", "2"], stdout=io.StringIO()) == 2
    assert capsys.readouterr().err == (
        "escs: error: Invalid workers 2: only the processes backend takes workers (backend is "
        "'local').\n"
    )
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            ("num = 41", "num = 1000000000"),
            "Invalid grid.speed.num 1000000000 in s.toml: must be <= 100,000 values per axis.",
        ),
        (
            ("stop = 30.0", "stop = inf"),
            "Invalid grid.speed.stop inf in s.toml: must be a finite number.",
        ),
        (
            ("start = 10.0", "start = nan"),
            "Invalid grid.speed.start nan in s.toml: must be a finite number.",
        ),
        (
            ("distance = [10.0, 12.5]", "distance = {start = 1.0, stop = 50.0, num = 99999}"),
            "Invalid rows 8,999,910,000 in s.toml: must be <= 1,000,000,000 rows per study (the "
            "documented limit).",
        ),
        (
            ("chunk_size = 700", "chunk_size = 100000000"),
            "Invalid sweep.chunk_size 100,000,000 in s.toml: must be <= 2,000,000 rows per chunk "
            "(the documented limit).",
        ),
        (
            ("distance = [10.0, 12.5]", "distance = [10.0, inf]"),
            "Invalid grid.distance inf in s.toml: must be finite [m].",
        ),
    ],
)
def test_oversized_or_non_finite_grids_are_refused_at_once(
    tmp_path, capsys, monkeypatch, change, message
):
    from escs.analysis.sweep import chunks

    def no_work(*args, **kwargs):
        raise AssertionError("a chunk was evaluated")

    monkeypatch.setattr(chunks, "evaluate", no_work)  # refused before any work
    path = tmp_path / "s.toml"
    old, new = change
    text = STUDY.replace(old, new, 1)
    if "rows per study" in message:
        text = text.replace("num = 41", "num = 1000")
    path.write_text(text)
    status = main(["sweep", str(path), "--out", str(tmp_path / "out")], stdout=io.StringIO())
    err = capsys.readouterr().err
    assert status == 2
    assert err == f"escs: error: {message}\n"
    assert not (tmp_path / "out").exists()


def test_a_long_list_is_refused_by_its_length(tmp_path, capsys):
    path = tmp_path / "s.toml"
    speeds = ", ".join(["20.0"] * 100_001)
    path.write_text(
        STUDY.replace("speed = {start = 10.0, stop = 30.0, num = 41}", f"speed = [{speeds}]")
    )
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")], stdout=io.StringIO()) == 2
    assert capsys.readouterr().err == (
        "escs: error: Invalid grid.speed (a list of 100,001 values) in s.toml: must hold <= "
        "100,000 values per axis.\n"
    )


def test_study_limits_hold_in_the_library():
    with pytest.raises(
        ValueError, match=r"^Invalid rows 10,000,000,000: must be <= 1,000,000,000"
    ):
        SweepGrid(
            speed=tuple(range(1, 100_001)),
            distance=tuple(range(1, 100_001)),
            occupants=(0,),
            pedestrians=(0,),
        )
    with pytest.raises(ValueError, match=r"^Invalid chunk_size 0: must be a whole number >= 1"):
        SweepGrid(speed=(10.0,), chunk_size=0)
    with pytest.raises(ValueError, match=r"^Invalid len\(speed\) 0: must be a whole number >= 1"):
        SweepGrid(speed=())
    with pytest.raises(
        ValueError, match=r"^Invalid speed 60.0: must be finite and > 0 and <= 47.8"
    ):
        SweepGrid(speed=(20.0, 60.0))  # the model's top speed, also without a file
    with pytest.raises(ValueError, match=r"^Invalid occupants 6: must be a whole number in 0..5"):
        SweepGrid(speed=(20.0,), occupants=(6,))


@pytest.mark.parametrize("out", ["/proc/sweep", "afile/sub"])
def test_unwritable_out_is_one_line(tmp_path, capsys, monkeypatch, out):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("x")
    path = tmp_path / "s.toml"
    path.write_text(SMALL)
    assert main(["sweep", str(path), "--out", out], stdout=io.StringIO()) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"escs: error: Invalid out {out!r}: cannot write there (")
    assert err.count("\n") == 1


# --- issue 8 review: locks, strays, unwritable folders, special files, nesting ---


def _cli_sweep(tmp_path, text=SMALL, out="out", *options):
    path = tmp_path / "s.toml"
    path.write_text(text)
    return main(["sweep", str(path), "--out", str(tmp_path / out), *options], stdout=io.StringIO())


def test_a_lock_file_that_is_a_link_is_refused(tmp_path, capsys):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / ".escs-sweep.lock").symlink_to(victim)
    assert _cli_sweep(tmp_path) == 2
    assert "its .escs-sweep.lock is a symbolic link" in capsys.readouterr().err
    assert victim.read_text() == "precious"
    (tmp_path / "out" / ".escs-sweep.lock").unlink()
    (tmp_path / "out" / ".escs-sweep.lock").mkdir()
    assert _cli_sweep(tmp_path) == 2
    assert "is not a regular file; remove it." in capsys.readouterr().err


def test_stray_and_odd_parts(tmp_path, capsys):
    assert _cli_sweep(tmp_path, NO_MAP) == 0
    out = tmp_path / "out"
    (out / "part-000099.parquet").write_bytes((out / "part-000000.parquet").read_bytes())
    text = io.StringIO()
    path = tmp_path / "s.toml"
    assert main(["sweep", str(path), "--out", str(out)], stdout=text) == 0
    assert "Repaired part-000099.parquet: not a chunk of this study; removed" in text.getvalue()
    assert read_dataset(out).num_rows == load_grid(path).rows
    (out / "part-000001.parquet").unlink()
    (out / "part-000001.parquet").mkdir()
    assert _cli_sweep(tmp_path, NO_MAP) == 2
    assert "its part-000001.parquet is a directory, not a part" in capsys.readouterr().err


def test_a_flipped_byte_is_caught_by_the_checksums(study, tmp_path):
    run_sweep(study, tmp_path, progress=False)
    part = tmp_path / "part-000001.parquet"
    data = bytearray(part.read_bytes())
    data[len(data) // 3] ^= 0x10  # inside the first column's data pages
    part.write_bytes(bytes(data))
    reason = check_part(study, 1, tmp_path)
    assert reason.startswith("unreadable (")
    assert "checksum" in reason  # the page checksum, not a later check of the values


def test_an_unwritable_file_in_the_folder_is_one_line(tmp_path, capsys):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "_summary.json").mkdir()
    assert _cli_sweep(tmp_path) == 2
    err = capsys.readouterr().err
    summary = str(tmp_path / "out" / "_summary.json")
    assert err.startswith(f"escs: error: Invalid out {summary!r}: is a directory; escs writes")
    assert err.count("\n") == 1


def test_a_record_that_is_not_ours_is_named(tmp_path, capsys):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "_study.json").write_text("[1, 2]")
    assert _cli_sweep(tmp_path) == 2
    assert "its _study.json is not a study record written by escs sweep" in (
        capsys.readouterr().err
    )


@pytest.mark.parametrize("name", ["/dev/zero", "/dev/null"])
def test_devices_are_not_study_files(capsys, name):
    assert main(["sweep", name, "--out", "unused"], stdout=io.StringIO()) == 2
    assert capsys.readouterr().err == (
        f"escs: error: Invalid file {name!r}: must be a regular file (not a device, pipe or "
        "socket).\n"
    )


@pytest.mark.parametrize(
    "text",
    [
        "[grid]\nspeed = " + "[" * 5000 + "]" * 5000 + "\n",
        "[" + ".".join(["z"] * 20_000) + "]\n",
        "[grid]\nspeed = [20.0]\nx = " + "{a = " * 3000 + "1" + "}" * 3000 + "\n",
    ],
)
def test_deep_nesting_is_one_line(tmp_path, capsys, text):
    assert _cli_sweep(tmp_path, text) == 2
    err = capsys.readouterr().err
    assert err.startswith("escs: error: Invalid ")
    assert err.count("\n") == 1


def test_too_many_chunks_are_refused(tmp_path, capsys):
    text = STUDY.replace("num = 41", "num = 10000").replace("chunk_size = 700", "chunk_size = 1")
    assert _cli_sweep(tmp_path, text) == 2
    assert capsys.readouterr().err == (
        "escs: error: Invalid sweep.chunk_size 1 in s.toml: gives 1,800,000 chunks; must give "
        "<= 100,000 (one file each).\n"
    )


def test_either_scheduler_or_local_cluster(tmp_path, capsys):
    options = ("--backend", "dask", "--scheduler", "tcp://h:1", "--local-cluster", "2")
    assert _cli_sweep(tmp_path, SMALL, "out", *options) == 2
    assert capsys.readouterr().err == (
        "escs: error: Invalid local_cluster: give either --scheduler or --local-cluster, not "
        "both.\n"
    )


def test_a_huge_unknown_value_is_cut_in_the_message(tmp_path, capsys):
    assert _cli_sweep(tmp_path, SMALL + "\n[extra]\nx = '" + "y" * 100_000 + "'\n") == 2
    err = capsys.readouterr().err
    assert len(err) < 300
    assert "(100,009 characters)" in err


def test_a_sweep_takes_its_model_parameters(tmp_path):
    from dataclasses import replace

    from escs.parameters import PAPER

    heavy = replace(PAPER, vehicle=replace(PAPER.vehicle, base_mass=1800.0))
    study = SweepGrid(speed=(12.0, 20.0), occupants=(1,), pedestrians=(2,), parameters=heavy)
    run_sweep(study, tmp_path / "heavy", progress=False)
    table = read_dataset(tmp_path / "heavy").sort_by("speed")
    expected = evaluate([12.0, 20.0], 1, 2, 10.0, parameters=heavy)
    np.testing.assert_array_equal(table["cost_barrier"].to_numpy(), expected.cost_barrier)
    paper = evaluate([12.0, 20.0], 1, 2, 10.0)
    assert not np.array_equal(expected.cost_barrier, paper.cost_barrier)  # the car matters
    assert study.fingerprint() != replace(study, parameters=PAPER).fingerprint()


def test_a_study_record_is_plain_json_whatever_its_parameters():
    from dataclasses import replace

    from escs.parameters import PAPER, PAPER_VEHICLE

    numpy_seats = replace(PAPER, vehicle=replace(PAPER_VEHICLE, seats=np.int64(5)))
    study = SweepGrid(speed=(10.0,), parameters=numpy_seats)
    assert study.fingerprint() == SweepGrid(speed=(10.0,)).fingerprint()
    json.dumps(study.record(), allow_nan=False)


def test_a_study_file_names_its_severity_model(tmp_path):
    text = (
        "[grid]\nspeed = [12.0, 20.0]\noccupants = [1]\npedestrians = [2]\n"
        'policies = ["maximin"]\n[sweep]\nseverity = "harm"\n'
    )
    study = parse_grid(text)
    assert study.severity == "harm"
    run_sweep(study, tmp_path / "harm", progress=False)
    table = read_dataset(tmp_path / "harm").sort_by("speed")
    expected = evaluate([12.0, 20.0], 1, 2, 10.0, severity="harm", policy="maximin")
    np.testing.assert_array_equal(table["cost_barrier"].to_numpy(), expected.cost_barrier)
    np.testing.assert_array_equal(
        table["decision"].to_pylist(), [("barrier", "pedestrians")[d] for d in expected.decision]
    )
    assert study.fingerprint() != parse_grid(text.replace('"harm"', '"fuzzy"')).fingerprint()
    with pytest.raises(ValueError, match=r"^Invalid sweep.severity 'mild' in s.toml: must be one"):
        parse_grid(text.replace('"harm"', '"mild"'), source="s.toml")


STUDY_CAR = (
    "[grid]\nspeed = [12.0, 20.0]\noccupants = [2]\npedestrians = [2]\n"
    "[vehicle]\nbase_mass = 1800.0\n[crash]\nstiffness = 950000.0\n"
)


def test_a_study_file_takes_its_car():
    from dataclasses import replace

    from escs.parameters import PAPER

    heavy = replace(
        PAPER,
        vehicle=replace(PAPER.vehicle, base_mass=1800.0),
        crash=replace(PAPER.crash, stiffness=950_000.0),
    )
    grid = SweepGrid(speed=(12.0, 20.0), occupants=(2,), pedestrians=(2,), parameters=heavy)
    assert parse_grid(STUDY_CAR) == grid


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ("base_mass = -1.0", r"^Invalid vehicle\.base_mass -1\.0 in s\.toml: must be finite"),
        ("wheels = 4", r"^Invalid vehicle\.wheels 4 in s\.toml: unknown key; allowed: wheel"),
        ("seats = 1", r"^Invalid grid\.occupants 2 in s\.toml: must be a whole number in 0\.\.1"),
        ("base_mass = true", r"^Invalid vehicle\.base_mass True in s\.toml: must be a real"),
    ],
)
def test_a_study_files_car_keeps_the_cars_rules(change, message):
    with pytest.raises(ValueError, match=message):
        parse_grid(STUDY_CAR.replace("base_mass = 1800.0", change), source="s.toml")
