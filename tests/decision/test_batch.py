"""Batch evaluation: equal to the scalar pipeline, chunked, validated."""

import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from escs import InputError, _runtime, _validation
from escs.decision.batch import Evaluation, evaluate
from escs.decision.pipeline import OPTION_NAMES, Scenario, decide
from escs.parameters import PAPER, LongitudinalControl

WEAK = PAPER.__class__(longitudinal=LongitudinalControl(force=3000.0, gain=0.5))


@settings(max_examples=200)
@given(
    speed=st.floats(0.1, 47.8),
    occupants=st.integers(0, 5),
    pedestrians=st.integers(0, 30),
    distance=st.floats(0.05, 120.0),
    convention=st.sampled_from(["corrected", "published"]),
    weak=st.booleans(),
)
def test_equals_scalar_decide(speed, occupants, pedestrians, distance, convention, weak):
    parameters = WEAK if weak else PAPER
    scalar = decide(
        Scenario(
            speed=speed,
            occupants=occupants,
            pedestrians=pedestrians,
            barrier_distance=distance,
            pedestrian_distance=distance,
            convention=convention,
            parameters=parameters,
        )
    )
    batch = evaluate(
        [speed],
        [occupants],
        [pedestrians],
        [distance],
        convention=convention,
        parameters=parameters,
    )
    barrier, walkers = scalar.option("barrier").cost, scalar.option("pedestrians").cost
    # One kernel, run interpreted (decide) and compiled (evaluate): the compiler
    # may fuse a multiply and an add, so the two agree to a few units in the
    # last place; the weak case also inverts the affine braking piece by Newton.
    assert batch.cost_barrier[0] == pytest.approx(barrier, rel=1e-12, abs=1e-12)
    assert batch.cost_pedestrians[0] == pytest.approx(walkers, rel=1e-12, abs=1e-12)
    if abs(barrier - walkers) > 1e-9 * max(abs(barrier), 1.0):
        assert OPTION_NAMES[batch.decision[0]] == scalar.chosen_name


@settings(max_examples=150)
@given(
    speed=st.floats(0.1, 47.8),
    occupants=st.integers(0, 5),
    pedestrians=st.integers(0, 30),
    distance=st.floats(0.05, 120.0),
    convention=st.sampled_from(["corrected", "published"]),
    severity=st.sampled_from(["fuzzy", "risk", "harm"]),
    policy=st.sampled_from(["utilitarian", "maximin", "deontological"]),
    given_mass=st.booleans(),
)
def test_every_severity_and_policy_equals_decide(
    speed, occupants, pedestrians, distance, convention, severity, policy, given_mass
):
    scalar = decide(
        Scenario(
            speed=speed,
            occupants=occupants,
            pedestrians=pedestrians,
            barrier_distance=distance,
            pedestrian_distance=distance,
            convention=convention,
            severity=severity,
            policy=policy,
        )
    )
    mass = float(PAPER.vehicle.laden_mass(occupants)) if given_mass else None
    batch = evaluate(
        [speed, speed],  # two rows: neither the scalar nor the broadcast path alone
        [occupants, occupants],
        [pedestrians, pedestrians],
        [distance, distance],
        mass=mass,
        convention=convention,
        severity=severity,
        policy=policy,
    )
    assert batch.severity == severity
    barrier, walkers = scalar.option("barrier").cost, scalar.option("pedestrians").cost
    assert batch.cost_barrier[0] == pytest.approx(barrier, rel=1e-12, abs=1e-12)
    assert batch.cost_pedestrians[0] == pytest.approx(walkers, rel=1e-12, abs=1e-12)
    if abs(barrier - walkers) > 1e-9 * max(abs(barrier), 1.0):
        assert OPTION_NAMES[batch.decision[0]] == scalar.chosen_name
        assert batch.decision[1] == batch.decision[0]


def test_severity_and_policy_are_checked():
    with pytest.raises(InputError, match=r"^Invalid severity 'mild': must be one of fuzzy, ri"):
        evaluate(20.0, 2, 2, severity="mild")
    with pytest.raises(InputError, match=r"^Invalid policy 'kantian': must be one of"):
        evaluate(20.0, 2, 2, policy="kantian")
    with pytest.raises(InputError, match=r"^Invalid policy '<lambda>': has no vectorised form"):
        evaluate(20.0, 2, 2, policy=lambda options: 0)
    fuzzy = evaluate(np.array([20.0]), 2, 2)
    with pytest.raises(InputError, match=r"^Invalid out severity 'fuzzy': must be 'harm'"):
        evaluate(np.array([20.0]), 2, 2, severity="harm", out=fuzzy)


def test_paper_study_in_one_call():
    speeds, occupants, pedestrians = np.meshgrid(
        [12.0, 16.0, 20.0], [0, 1, 2], range(5), indexing="ij"
    )
    result = evaluate(speeds, occupants, pedestrians, convention="published")
    assert result.cost_barrier.shape == (3, 3, 5)
    assert result.cost_barrier[2, 2, 0] == pytest.approx(389.81, abs=0.01)
    assert result.decision_names[2, 2, 2] == "barrier"
    corrected = evaluate(speeds, occupants, pedestrians)
    assert corrected.decision_names[2, 2, 2] == "pedestrians"


def test_broadcasting_and_scalars():
    result = evaluate(np.linspace(5, 40, 8)[:, None], 2, np.arange(4)[None, :], 10.0)
    assert result.decision.shape == (8, 4)
    assert result.decision.dtype == np.int8
    assert np.all(result.cost_pedestrians[:, 0] == 0.0)


def test_chunks_give_the_same_answer():
    rng = np.random.default_rng(1)
    n = 10_001
    args = (
        rng.uniform(1, 40, n),
        rng.integers(0, 6, n),
        rng.integers(0, 8, n),
        rng.uniform(1, 50, n),
    )
    whole = evaluate(*args)
    pieces = evaluate(*args, chunk_size=999)
    np.testing.assert_array_equal(whole.cost_barrier, pieces.cost_barrier)
    np.testing.assert_array_equal(whole.decision, pieces.decision)


def test_memory_mapped_inputs_and_outputs(tmp_path):
    n = 50_000
    speed = np.lib.format.open_memmap(tmp_path / "speed.npy", mode="w+", shape=(n,))
    speed[:] = np.linspace(5.0, 40.0, n)
    out = Evaluation(
        cost_barrier=np.lib.format.open_memmap(tmp_path / "b.npy", mode="w+", shape=(n,)),
        cost_pedestrians=np.lib.format.open_memmap(tmp_path / "p.npy", mode="w+", shape=(n,)),
        decision=np.lib.format.open_memmap(
            tmp_path / "d.npy", mode="w+", shape=(n,), dtype=np.int8
        ),
        convention="corrected",
    )
    result = evaluate(speed, 2, 3, 10.0, chunk_size=4096, out=out)
    assert result is out
    reference = evaluate(np.linspace(5.0, 40.0, n), 2, 3, 10.0)
    np.testing.assert_array_equal(np.asarray(out.cost_barrier), reference.cost_barrier)


def test_uncertain_mass_and_stiffness():
    result = evaluate([20.0, 20.0], 2, 2, mass=[1407.0, 1600.0], stiffness=[894.3e3, 700e3])
    assert result.cost_barrier[0] == pytest.approx(834.19, abs=0.01)
    assert result.cost_barrier[1] > result.cost_barrier[0]


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"speed": [20.0, -1.0]}, ValueError, r"^Invalid speed -1.0: must be finite and > 0"),
        ({"speed": [np.nan]}, ValueError, r"^Invalid speed nan"),
        ({"occupants": [1, 6]}, ValueError, r"^Invalid occupants 6: must be a whole number"),
        ({"occupants": [1.5]}, ValueError, r"^Invalid occupants 1.5"),
        ({"pedestrians": [-1]}, ValueError, r"^Invalid pedestrians -1"),
        ({"distance": [0.0]}, ValueError, r"^Invalid barrier_distance 0.0"),
        ({"mass": [0.0]}, ValueError, r"^Invalid mass 0.0"),
        ({"stiffness": [-1.0]}, ValueError, r"^Invalid stiffness -1.0"),
        ({"convention": "x"}, ValueError, r"^Invalid convention 'x'"),
        ({"chunk_size": 0}, ValueError, r"^Invalid chunk_size 0"),
        ({"speed": ["fast"]}, TypeError, r"^Invalid speed \['fast'\]: must be numeric"),
    ],
)
def test_rejects(kwargs, error, match):
    arguments = {"speed": [20.0], "occupants": [2], "pedestrians": [2]} | kwargs
    with pytest.raises(error, match=match):
        evaluate(**arguments)


@pytest.mark.parametrize("layout", ["strided", "transposed", "fortran"])
def test_out_of_any_layout_is_written(layout):
    speed = np.linspace(5.0, 40.0, 24).reshape(4, 6)
    reference = evaluate(speed, 2, 3, 10.0)

    def make(dtype):
        if layout == "strided":
            return np.zeros((4, 12), dtype=dtype)[:, ::2]
        if layout == "transposed":
            return np.zeros((6, 4), dtype=dtype).T
        return np.zeros((4, 6), dtype=dtype, order="F")

    out = Evaluation(
        cost_barrier=make(np.float64),
        cost_pedestrians=make(np.float64),
        decision=make(np.int8),
        convention="corrected",
    )
    assert not out.cost_barrier.flags.c_contiguous
    assert evaluate(speed, 2, 3, 10.0, out=out, chunk_size=5) is out
    np.testing.assert_array_equal(out.cost_barrier, reference.cost_barrier)
    np.testing.assert_array_equal(out.cost_pedestrians, reference.cost_pedestrians)
    np.testing.assert_array_equal(out.decision, reference.decision)


def test_out_is_checked():
    speed = np.array([20.0, 16.0])

    def out(convention="corrected", dtype=np.float64, shape=(2,)):
        return Evaluation(
            cost_barrier=np.zeros(shape, dtype=dtype),
            cost_pedestrians=np.zeros(shape),
            decision=np.zeros(shape, dtype=np.int8),
            convention=convention,
        )

    with pytest.raises(InputError, match=r"^Invalid out convention 'published': must be 'corr"):
        evaluate(speed, 2, 2, out=out("published"))
    with pytest.raises(InputError, match=r"^Invalid out.cost_barrier dtype float32: must be"):
        evaluate(speed, 2, 2, out=out(dtype=np.float32))
    with pytest.raises(
        InputError, match=r"^Invalid out.cost_barrier shape \(3,\): must be \(2,\)"
    ):
        evaluate(speed, 2, 2, out=out(shape=(3,)))
    frozen = out()
    frozen.decision.flags.writeable = False
    with pytest.raises(InputError, match=r"^Invalid out.decision: must be writeable"):
        evaluate(speed, 2, 2, out=frozen)
    with pytest.raises(InputError, match=r"^Invalid out dict: must be an Evaluation"):
        evaluate(speed, 2, 2, out={})


def test_evaluate_in_a_forked_child():
    # The thread pool is not inherited by a fork()ed child; a child starts its own.
    import os
    import time

    speed = np.full(200_000, 20.0)
    expected = evaluate(speed, 2, 2).cost_barrier
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        ok = np.array_equal(evaluate(speed, 2, 2).cost_barrier, expected)
        os._exit(0 if ok else 1)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        time.sleep(0.05)
    else:  # pragma: no cover - the hang this test is about
        os.kill(pid, 9)
        os.waitpid(pid, 0)
        pytest.fail("evaluate hung in a forked child")
    assert os.waitstatus_to_exitcode(status) == 0


def _decide_each(speed, occupants, pedestrians, barrier, walkers, convention, parameters):
    costs = []
    for v, o, p, d_b, d_p in zip(speed, occupants, pedestrians, barrier, walkers, strict=True):
        scalar = decide(
            Scenario(
                speed=float(v),
                occupants=int(o),
                pedestrians=int(p),
                barrier_distance=float(d_b),
                pedestrian_distance=float(d_p),
                convention=convention,
                parameters=parameters,
            )
        )
        costs.append((scalar.option("barrier").cost, scalar.option("pedestrians").cost))
    return np.array(costs).reshape(-1, 2)


@pytest.mark.parametrize("convention", ["corrected", "published"])
@pytest.mark.parametrize("layout", ["shared", "separate", "broadcast"])
def test_fast_pass_and_the_cases_it_leaves_equal_decide(convention, layout):
    # Blocks of thousands of scenarios mixing the common cases (vectorised)
    # with those the saturated law cannot decide alone: speeds below the
    # saturation speed (about 0.01 m/s), and targets within the few
    # micrometres where the vehicle is no longer saturated but not yet stopped.
    rng = np.random.default_rng(7)
    n = 6000
    speed = rng.uniform(1.0, 40.0, n)
    speed[::7] = rng.uniform(1e-4, 0.02, speed[::7].size)
    occupants = rng.integers(0, 6, n).astype(np.int32)
    pedestrians = rng.integers(0, 12, n).astype(np.float64)
    barrier = rng.uniform(0.5, 60.0, n)
    stop = speed**2 / (2 * PAPER.longitudinal.max_deceleration)
    barrier[3::11] = stop[3::11] * (1 + rng.uniform(-1e-9, 1e-6, barrier[3::11].size))
    barrier[::7] = rng.uniform(1e-9, 1e-4, barrier[::7].size)
    walkers = barrier if layout == "shared" else rng.uniform(0.5, 60.0, n)
    kwargs = {"barrier_distance": barrier, "pedestrian_distance": walkers}
    if layout == "broadcast":
        occupants, walkers = np.full(n, 3), np.full(n, 7.5)
        kwargs = {"barrier_distance": barrier, "pedestrian_distance": 7.5}
        result = evaluate(speed, 3, pedestrians, convention=convention, **kwargs)
    else:
        result = evaluate(speed, occupants, pedestrians, convention=convention, **kwargs)
    pick = np.r_[0:n:7, 3:n:11, 1:n:97]  # the slow cases and a sample of the rest
    expected = _decide_each(
        speed[pick],
        occupants[pick],
        pedestrians[pick],
        barrier[pick],
        walkers[pick],
        convention,
        PAPER,
    )
    # Interpreted and compiled, the Newton inversion of the affine braking piece
    # (through log1p) may differ in the last places.
    np.testing.assert_allclose(result.cost_barrier[pick], expected[:, 0], rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(
        result.cost_pedestrians[pick], expected[:, 1], rtol=1e-11, atol=1e-12
    )
    # The defaults, compiled per scenario (as for a given mass), agree bit for bit.
    laden = PAPER.vehicle.base_mass + PAPER.vehicle.occupant_mass * np.asarray(occupants)
    full = evaluate(
        speed,
        occupants,
        pedestrians,
        convention=convention,
        mass=laden,
        stiffness=PAPER.crash.stiffness,
        barrier_distance=barrier,
        pedestrian_distance=walkers,
    )
    np.testing.assert_array_equal(result.cost_barrier, full.cost_barrier)
    np.testing.assert_array_equal(result.cost_pedestrians, full.cost_pedestrians)
    np.testing.assert_array_equal(result.decision, full.decision)


def test_first_bad_scenario_in_a_long_batch():
    speed = np.full(10_000, 20.0)
    occupants = np.full(10_000, 2.0)
    occupants[[4321, 9000]] = [2.5, 7.0]
    speed[8000] = np.inf
    with pytest.raises(ValueError, match=r"^Invalid occupants 2.5"):
        evaluate(speed, occupants, 2)


def test_threads_leave_no_scenario_out(monkeypatch):
    import threading
    import time

    import numba

    if numba.config.NUMBA_NUM_THREADS < 2:  # pragma: no cover - one core
        pytest.skip("one thread")
    monkeypatch.setattr(_runtime, "_LEAST_TAKEN", 10)
    done = np.zeros(1001, dtype=int)
    doer = np.full(1001, -1)
    lock = threading.Lock()

    def run(bounds, own):  # as evaluate_block does, ten scenarios a stride
        lo = start = int(bounds[own, 0])
        while (hi := min(lo + 10, int(bounds[own, 1]))) > lo:
            if lo == 0:  # a slow first stride: it waits until the other takes its share over
                deadline = time.monotonic() + 30.0
                while int(bounds[own, 1]) == 501 and time.monotonic() < deadline:
                    time.sleep(0.001)
            with lock:
                done[lo:hi] += 1
                doer[lo:hi] = threading.get_ident()
            bounds[own, 0] = lo = hi
        return start

    found = _runtime.in_blocks(1001, run, 2)
    assert done.min() == 1  # none left out
    assert done.max() <= 2  # a stride done twice at most
    assert doer[500] != doer[0]  # the end of the slow first share (0..500) was taken over
    assert 0 in found
    assert len(found) > 2


@pytest.mark.parametrize("path", ["one-by-one", "vectorised", "broadcast"])
def test_the_kernel_reads_a_lowered_back(monkeypatch, path):
    import threading
    import time

    from escs.decision import batch

    size = 1 << 22
    given = path == "one-by-one"
    mass = {"mass": np.full(size, 1540.0)} if given else {}
    occupants = 2 if path == "broadcast" else np.full(size, 2)  # scratch copies
    expected = evaluate(20.0, 2, 2, **({"mass": 1540.0} if given else {}))
    captured = []
    monkeypatch.setattr(batch, "in_blocks", lambda size, run, threads: captured.append(run) or [])
    result = evaluate(np.full(size, 20.0), occupants, np.full(size, 2), **mass)
    bounds = np.array([[0, size]], dtype=np.int64)

    def lower() -> None:  # once the kernel is under way, take its second half
        while bounds[0, 0] == 0:
            time.sleep(0)  # lets the kernel start at once
        bounds[0, 1] = size // 2

    thief = threading.Thread(target=lower)
    thief.start()
    assert captured[0](bounds, 0) == -1
    thief.join()
    assert size // 2 <= bounds[0, 0] < size  # stopped at the lowered back
    assert result.cost_barrier[size // 2 - 1] == expected.cost_barrier
    assert result.cost_pedestrians[0] == expected.cost_pedestrians


def test_threads_run_on_cpus_of_their_own_until_one_is_done(monkeypatch):
    import time

    import numba

    caller = os.sched_getaffinity(0)
    if numba.config.NUMBA_NUM_THREADS < 2 or len(caller) < 2:  # pragma: no cover - one core
        pytest.skip("one core")
    monkeypatch.setattr(_runtime, "_LEAST_TAKEN", 10)
    seen: dict[int, set[int]] = {}
    freed: list[set[int]] = []

    def run(bounds, own):
        start = int(bounds[own, 0])
        seen.setdefault(own, os.sched_getaffinity(0))
        if start == 0:  # wait, doing nothing, until the other has taken the rest and is done
            deadline = time.monotonic() + 10.0
            while os.sched_getaffinity(0) != caller and time.monotonic() < deadline:
                time.sleep(0.001)
            freed.append(os.sched_getaffinity(0))
        bounds[own, 0] = bounds[own, 1]
        return start

    _runtime.in_blocks(1000, run, 2)
    assert os.sched_getaffinity(0) == caller  # the caller's CPUs are left as they were
    assert seen[0].isdisjoint(seen[1])
    assert seen[0] | seen[1] == caller
    assert freed == [caller]  # the one left may run anywhere once the other is done


def test_more_threads_than_cpus_run_anywhere():
    import os

    import numba

    if numba.get_num_threads() < 2:  # pragma: no cover - one core
        pytest.skip("one thread")
    caller = os.sched_getaffinity(0)
    one = {min(caller)}
    os.sched_setaffinity(0, one)
    try:
        assert _runtime._cpu_groups(2) == [one, one]
        result = evaluate(np.full(1 << 19, 20.0), 2, 2)
    finally:
        os.sched_setaffinity(0, caller)
    np.testing.assert_array_equal(result.decision, evaluate(20.0, 2, 2).decision)


def test_cpu_sets_keep_hyperthreads_together():

    assert _runtime._cpu_list("0-3,8,10-11\n") == {0, 1, 2, 3, 8, 10, 11}
    cores = tuple(frozenset(core) for core in ({0, 4}, {1, 5}, {2, 6}, {3, 7}))
    assert _runtime._split(cores, 2) == [{0, 4, 2, 6}, {1, 5, 3, 7}]
    assert _runtime._split(cores, 3) == [{0, 4, 3, 7}, {1, 5}, {2, 6}]
    assert _runtime._split(cores[:2], 3) == [{0, 5}, {4}, {1}]  # more threads than cores
    found = _runtime._cores(frozenset(os.sched_getaffinity(0)))  # this machine's own topology
    assert set().union(*found) == os.sched_getaffinity(0)
    assert sum(map(len, found)) == len(os.sched_getaffinity(0))  # disjoint


def test_concurrent_calls_run_unpinned(monkeypatch):
    import threading

    caller = os.sched_getaffinity(0)
    assert _runtime._cpu_groups(2, apart=False) == [caller, caller]
    apart: list[bool] = []
    groups = _runtime._cpu_groups
    monkeypatch.setattr(
        _runtime, "_cpu_groups", lambda threads, apart=True: apart_of(groups, threads, apart)
    )

    def apart_of(groups, threads, flag):
        apart.append(flag)
        return groups(threads, apart=flag)

    started, other_done = threading.Event(), threading.Event()

    def slow(bounds, own):  # the first call's first share waits until the second call is done
        if own == 0:
            started.set()
            assert other_done.wait(10.0)
        bounds[own, 0] = bounds[own, 1]
        return -1

    def quick(bounds, own):
        bounds[own, 0] = bounds[own, 1]
        return -1

    first = threading.Thread(target=_runtime.in_blocks, args=(1000, slow, 2))
    first.start()
    assert started.wait(10.0)
    _runtime.in_blocks(1000, quick, 2)
    other_done.set()
    first.join()
    assert apart == [True, False]  # the second call, while the first ran, pinned nothing
    assert _runtime._calls == 0


def test_concurrent_calls_give_the_same_numbers():
    import threading

    speed = np.linspace(1.0, 40.0, 1 << 19)
    expected = evaluate(speed, 2, 3)
    results: list[Evaluation] = []
    callers = [
        threading.Thread(target=lambda: results.append(evaluate(speed, 2, 3))) for _ in "ab"
    ]
    for thread in callers:
        thread.start()
    for thread in callers:
        thread.join()
    assert len(results) == 2
    for result in results:
        np.testing.assert_array_equal(result.cost_barrier, expected.cost_barrier)
        np.testing.assert_array_equal(result.decision, expected.decision)


def test_inputs_that_do_not_broadcast_are_named():
    with pytest.raises(
        InputError, match=r"^Invalid pedestrians \[1, 2, 3\]: has shape \(3,\), wh"
    ):
        evaluate(np.full((4, 2), 20.0), 2, [1, 2, 3])
    with pytest.raises(
        InputError, match=r"^Invalid barrier_distance \[\]: has shape \(0,\), which"
    ):
        evaluate([20.0, 25.0], 2, 2, [])
    with pytest.raises(InputError, match=r"^Invalid speed \[20, \[1\]\]: must be numeric\.$"):
        evaluate([20, [1]], 2, 2)  # ragged


@pytest.mark.parametrize("dtype", [np.int64, np.uint64, np.uint8, np.uint16, np.uint32, np.int8])
def test_integer_counts_cost_as_floats(dtype):
    # Integer counts are widened to int64 (an unsigned one above int64's range clamped)
    # and narrowed to int32 before the vectorised pass converts them
    # (kernel.batch._count): the costs are those of the same counts as float64, bit for
    # bit.  Every integer dtype runs the one compiled form of int64 counts.
    rng = np.random.default_rng(11)
    n = 5000
    speed, distance = rng.uniform(1.0, 40.0, n), rng.uniform(1.0, 60.0, n)
    occupants, pedestrians = rng.integers(0, 6, n), rng.integers(0, 10, n)
    expected = evaluate(speed, occupants.astype(float), pedestrians.astype(float), distance)
    result = evaluate(speed, occupants.astype(dtype), pedestrians.astype(dtype), distance)
    for field in ("cost_barrier", "cost_pedestrians", "decision"):
        np.testing.assert_array_equal(getattr(result, field), getattr(expected, field))


@pytest.mark.parametrize(
    ("dtype", "count"),
    [
        *((np.int64, n) for n in (2**31 - 1, 2**31, 2**32 + 1, 2**63 - 1, -1, -(2**32) + 1)),
        (np.int64, -(2**63)),
        *((np.uint64, n) for n in (2**31, 2**32 + 1, 2**63, 2**64 - 1)),
    ],
)
def test_counts_beyond_int32_are_refused_not_wrapped(dtype, count):
    # 2**32 + 1 (or -(2**32) + 1) would be 1 if narrowed by truncation; counts
    # are clamped, and out of range (MAX_COUNT is below the clamp).
    assert _validation.MAX_COUNT < 2**31 - 1
    occupants, pedestrians = np.full(3000, 1, dtype=dtype), np.full(3000, 2, dtype=dtype)
    pedestrians[1234] = count
    with pytest.raises(InputError, match=rf"^Invalid pedestrians {count}: must be a whole"):
        evaluate(np.full(3000, 20.0), occupants, pedestrians, np.full(3000, 5.0))


def test_any_real_dtype_of_a_separate_distance_and_big_endian_inputs_are_read():
    # Widened before the compiled loop (which Numba refused to type before): the costs
    # of the same values in float64 and int64, bit for bit.
    speed, counts = np.array([20.0, 13.5, 5.0]), np.array([1, 2, 0])
    far, near = np.array([9.0, 30.0, 2.0]), np.array([12.0, 7.0, 40.0])
    for other in (near.astype(np.float32), near.astype(np.int32), near.astype(">f8")):
        native = evaluate(speed, counts, counts, far, pedestrian_distance=other.astype(float))
        given = evaluate(
            speed.astype(">f8"), counts.astype(">i8"), counts, far, pedestrian_distance=other
        )
        for field in ("cost_barrier", "cost_pedestrians", "decision"):
            np.testing.assert_array_equal(getattr(given, field), getattr(native, field))


def test_half_precision_inputs_are_read_as_double():
    # Numba compiles no float16: such inputs are widened (exactly) at the boundary.
    speed = np.array([20.0, 13.5, 0.5], dtype=np.float16)
    counts = np.array([1, 2, 0], dtype=np.float16)
    half = evaluate(speed, counts, counts, np.float16(7.0))
    double = evaluate(speed.astype(float), counts.astype(float), counts.astype(float), 7.0)
    for field in ("cost_barrier", "cost_pedestrians", "decision"):
        np.testing.assert_array_equal(getattr(half, field), getattr(double, field))
