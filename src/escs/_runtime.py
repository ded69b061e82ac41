"""Every effect of escs on the whole process, in one place.

A library should change nothing beyond its own calls; these few changes
make the batch and the sweeps fast and their interrupts clean, and each is
named here:

* **Numba's cache** (:func:`drop_stale_cache`): :mod:`escs.kernel.compiled`
  calls it once at import; it may delete stale ``*.nbi``/``*.nbc`` files in
  the kernel's ``__pycache__`` and write ``kernel.sha256`` there.
* **The batch's threads** (:func:`in_blocks`): one thread pool for the
  process, grown on demand and never shrunk, forgotten in a forked child
  (an at-fork hook); while one call runs alone its threads are pinned to
  disjoint cores (``sched_setaffinity`` of those threads only), released
  as soon as one runs out of work.
* **Worker processes** (sweeps and surveys): :func:`worker_init` ignores
  Ctrl-C in a worker and makes it die with its parent (``prctl``'s
  ``PR_SET_PDEATHSIG`` on Linux, and a watching thread);
  :func:`interrupts_held` blocks SIGINT in the calling thread while
  workers start; :func:`start_helpers` starts multiprocessing's resource
  tracker (and fork server) with Ctrl-C ignored and ``PYTHONWARNINGS`` set
  for that start only; :func:`stop_pool` kills a pool's workers.
* **The cyclic garbage collector** (:func:`collector_spared`): while a
  CommonRoad file is read, a survey's part planned or an explorer's request
  answered, the objects that existed before are moved out of the
  collector's scans (``gc.freeze``) and put back as the last such block
  ends (``gc.unfreeze``), and in a forked child at once; nothing is done
  where objects are frozen already.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import gc
import hashlib
import os
import pathlib
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor, wait
from pathlib import Path

import numpy as np
import numpy.typing as npt

__all__ = [
    "collector_spared",
    "die_with_parent",
    "drop_stale_cache",
    "in_blocks",
    "interrupts_held",
    "start_helpers",
    "stop_pool",
    "worker_init",
]


# --------------------------------------------------------------------------------------
# Numba's kernel cache
# --------------------------------------------------------------------------------------


def drop_stale_cache(kernel: Path) -> None:
    """Drop the loops cached in ``kernel`` if a file of it changed.

    Numba keys its on-disk cache on the file that defines a loop, not on the
    files it calls: a loop of ``contact.py`` cached before an edit of
    ``compiled.py`` or ``formulas.py`` would keep the old code.  A hash of
    every ``*.py`` file of the folder ``kernel``, kept beside the cache in
    its ``__pycache__``, says which code it was compiled from.  Best effort:
    a read-only install has no cache there to go stale.
    """
    cache = kernel / "__pycache__"
    digest = hashlib.sha256()
    for source in sorted(kernel.glob("*.py")):
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    stamp = digest.hexdigest()
    marker = cache / "kernel.sha256"
    try:
        if marker.read_text(encoding="ascii") == stamp:
            return
    except OSError:
        pass
    try:
        for stale in cache.glob("*.nb[ic]"):
            stale.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        partial = marker.with_name(f"{marker.name}.{os.getpid()}.tmp")
        partial.write_text(stamp, encoding="ascii")
        partial.replace(marker)
    except OSError:
        pass


# --------------------------------------------------------------------------------------
# The cyclic garbage collector
# --------------------------------------------------------------------------------------


_spared = 0  # blocks of collector_spared open, from any thread

_spared_frozen = False  # whether the first of them froze the objects (none were frozen)

_spared_lock = threading.Lock()


@contextlib.contextmanager
def collector_spared() -> Iterator[None]:
    """Run a block with the objects made before it left unscanned.

    A process that has imported escs holds some 150,000 objects the cyclic
    collector tracks (modules, compiled kernels, commonroad-io), and a full
    collection scans them all, some 80 ms here.  A CommonRoad file read or a
    survey's part makes enough objects to set off several: they took a
    seventh of a survey's time.  The first block to enter moves every
    tracked object to the collector's permanent generation (``gc.freeze``);
    the last to leave puts them back (``gc.unfreeze``), so that garbage made
    before is collected as ever, only later.  What a block makes is
    collected as usual.  Blocks may nest and run in several threads at once;
    a child forked meanwhile starts with nothing frozen, and a block it
    inherits from the thread that forked ends there without effect.  Where
    objects are frozen already as the first block enters
    (``gc.get_freeze_count()``), the blocks change nothing; a
    ``gc.freeze()`` of the caller's own while a block is open is undone as
    the last block leaves.
    """
    global _spared, _spared_frozen
    with _spared_lock:
        if _spared == 0 and not gc.get_freeze_count():
            _spared_frozen = True
            gc.freeze()
        _spared += 1
    entered = os.getpid()
    try:
        yield
    finally:
        if os.getpid() == entered:  # a block a forked child inherits is not the child's
            with _spared_lock:
                _spared -= 1
                if _spared == 0 and _spared_frozen:
                    gc.unfreeze()
                    _spared_frozen = False


def _hold_for_fork() -> None:
    _spared_lock.acquire()  # a fork waits for a block entering or leaving


def _release_after_fork() -> None:
    _spared_lock.release()


def _thaw_in_child() -> None:
    """A forked child: no block open, nothing frozen by one."""
    global _spared, _spared_frozen, _spared_lock
    if _spared_frozen:
        gc.unfreeze()
    _spared, _spared_frozen, _spared_lock = 0, False, threading.Lock()


os.register_at_fork(
    before=_hold_for_fork, after_in_parent=_release_after_fork, after_in_child=_thaw_in_child
)


# --------------------------------------------------------------------------------------
# The batch's threads: one pool, pinned apart
# --------------------------------------------------------------------------------------


_LEAST_TAKEN = 1 << 13  # the least a thread takes over from another's range

_pool: ThreadPoolExecutor | None = None

_pool_threads = 0

_calls = 0  # calls of in_blocks in flight, from any thread

_calls_lock = threading.Lock()


def _forget_pool() -> None:
    """Start afresh in a forked child (the pool, not its threads)."""
    global _pool, _pool_threads
    _pool, _pool_threads = None, 0


os.register_at_fork(after_in_child=_forget_pool)


def in_blocks(
    size: int, run: Callable[[npt.NDArray[np.int64], int], int], threads: int
) -> list[int]:
    """Run ``run(bounds, own)`` over ``0..size``, threaded.

    ``bounds`` holds each thread's range, front and back, one row a thread;
    ``run`` does row ``own`` from its front, moving the front on as it goes
    and reading the back afresh, without the GIL (the batch's
    :func:`~escs.kernel.batch.evaluate_block`).
    Each thread starts on a contiguous share of its own, so that threads
    rarely wait for the same fresh output page.  One that finishes takes
    over the second half of the largest range left, by lowering its back:
    a core another process keeps busy slows only its own thread, and the
    threads need the GIL only to start and to take over.  Each thread runs
    on CPUs of its own (:func:`_cpu_groups`) until one runs out of work:
    then the others may run anywhere, so that one left beside a busy
    process can move to the CPU just freed.  Returns ``run``'s results, in
    no particular order.
    """
    global _pool, _pool_threads, _calls
    if threads <= 1:
        return [run(np.array([[0, size]], dtype=np.int64), 0)]
    if _pool is None or _pool_threads < threads:  # grown on demand, never shrunk
        _pool = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="escs-batch")
        _pool_threads = threads
    share = -(-size // threads)
    starts = np.minimum(np.arange(threads + 1) * share, size)
    bounds = np.column_stack([starts[:-1], starts[1:]]).astype(np.int64)
    claim = threading.Lock()
    with _calls_lock:
        _calls += 1
        alone = _calls == 1
    try:
        # Pinned apart only while no other call shares the pool (each would pin from
        # the first group on), and only until one thread runs out of work.
        groups = _cpu_groups(threads, apart=alone)
        everywhere = set().union(*groups) if groups is not None else set()
        working: dict[int, int] = {}  # each thread at work: its native id
        released = False

        def work(own: int) -> list[int]:
            nonlocal released
            with claim:
                working[own] = threading.get_native_id()
                if groups is not None:
                    _bind(everywhere if released else groups[own])
            found = [run(bounds, own)]
            while True:
                with claim:  # only thieves write backs, one at a time
                    left = bounds[:, 1] - bounds[:, 0]
                    other = int(np.argmax(left))
                    if left[other] <= _LEAST_TAKEN:
                        del working[own]
                        if groups is not None and not released:  # to the CPUs it leaves
                            released = True
                            for native in working.values():
                                _bind(everywhere, native)
                        return found
                    back = int(bounds[other, 1])
                    front = back - int(left[other]) // 2
                    bounds[own] = front, back
                    bounds[other, 1] = front
                found.append(run(bounds, own))

        futures = [_pool.submit(work, own) for own in range(threads)]
        wait(futures)  # every thread done writing before any error is raised
        return [index for future in futures for index in future.result()]
    finally:
        with _calls_lock:
            _calls -= 1


def _cpu_groups(threads: int, *, apart: bool = True) -> list[set[int]] | None:
    """The caller's CPUs each thread may run on: apart where it helps.

    Left to itself, the scheduler may stack two threads on the core another
    process leaves free and never move one to the busy core: two threads
    then share one core, slower than one thread alone.  Threads on disjoint
    cores share none among themselves; the one beside a busy process runs
    at its share, and the other takes its range over.  The sets are
    disjoint and cover the caller's CPUs; hyperthreads of one core stay in
    one set while there are at least as many cores as threads.  Where
    threads outnumber the CPUs, or ``apart`` is false, each thread may run
    on all of them.  ``None`` where CPU affinity is unknown (not Linux).
    """
    try:
        cpus = frozenset(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return None
    if not apart or len(cpus) < threads:
        return [set(cpus)] * threads
    return _split(_cores(cpus), threads)


def _split(cores: tuple[frozenset[int], ...], threads: int) -> list[set[int]]:
    """Cores (sets of sibling CPUs) dealt out to ``threads`` sets."""
    if len(cores) >= threads:
        return [set().union(*cores[k::threads]) for k in range(threads)]
    order = [cpu for core in cores for cpu in sorted(core)]  # every thread a CPU of its own
    return [set(order[k::threads]) for k in range(threads)]


@functools.cache
def _cores(cpus: frozenset[int]) -> tuple[frozenset[int], ...]:
    """``cpus`` by physical core, from the kernel's topology files.

    Disjoint, and ordered by their first CPU, whatever the files say; a CPU
    whose files cannot be read is a core of its own.
    """
    cores: list[frozenset[int]] = []
    seen: set[int] = set()
    for cpu in sorted(cpus):
        if cpu in seen:
            continue
        siblings = {cpu}
        topology = f"/sys/devices/system/cpu/cpu{cpu}/topology/"
        for name in ("core_cpus_list", "thread_siblings_list"):
            with contextlib.suppress(OSError, ValueError):
                siblings |= _cpu_list(pathlib.Path(topology + name).read_text()) & cpus
                break
        core = frozenset(siblings - seen)
        seen |= core
        cores.append(core)
    return tuple(cores)


def _cpu_list(text: str) -> frozenset[int]:
    """A kernel CPU list such as ``"0-3,8,10-11"``."""
    cpus: set[int] = set()
    for part in text.strip().split(","):
        first, _, last = part.partition("-")
        cpus.update(range(int(first), int(last or first) + 1))
    return frozenset(cpus)


def _bind(cpus: set[int], thread: int = 0) -> None:
    """Run a thread (native id; 0 the calling one) on ``cpus`` only.

    Where the system refuses (a CPU taken away, a thread just ended), the
    thread runs on as it was: binding only helps, it is never needed.
    """
    with contextlib.suppress(OSError):
        os.sched_setaffinity(thread, cpus)  # a thread's, not the process's


# --------------------------------------------------------------------------------------
# Worker processes: they die with their parent, Ctrl-C is the parent's
# --------------------------------------------------------------------------------------


def die_with_parent(parent: int) -> None:
    """Make this worker process end when the process ``parent`` dies."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:  # the parent died before the line above
        os._exit(1)

    def watch() -> None:  # elsewhere, and as a second guard: poll the parent
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="escs-parent-watch", daemon=True).start()


@contextlib.contextmanager
def interrupts_held() -> Iterator[None]:
    """Hold Ctrl-C back while child processes start.

    A child inherits the blocked signal mask across ``exec``, so a worker
    never receives the terminal's Ctrl-C (no traceback from every worker);
    a Ctrl-C meant for this process is delivered when the block ends.
    """
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - not POSIX
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def worker_init(parent: int) -> None:
    """Pool worker start-up: Ctrl-C is the parent's to answer."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent)


def stop_pool(pool: ProcessPoolExecutor) -> None:
    """Kill a pool's workers at once and release it."""
    kill = getattr(pool, "kill_workers", None)  # Python >= 3.14
    if kill is not None:
        with contextlib.suppress(Exception):
            kill()
    else:
        for process in list(getattr(pool, "_processes", {}).values()):
            with contextlib.suppress(Exception):
                process.kill()
    pool.shutdown(wait=True, cancel_futures=True)


def start_helpers(*, fork_server: bool) -> None:
    """Start multiprocessing's helper processes quietly, once.

    The resource tracker (and the fork server, if asked) start with Ctrl-C
    ignored, which the workers forked from the server inherit; the tracker
    says nothing of the semaphore a killed worker leaves (the sweep reports
    the death itself).
    """
    from multiprocessing import forkserver, resource_tracker

    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    warnings = os.environ.get("PYTHONWARNINGS")
    os.environ["PYTHONWARNINGS"] = "ignore::UserWarning:multiprocessing.resource_tracker"
    try:
        resource_tracker.ensure_running()
        if fork_server:
            forkserver.ensure_running()
    finally:
        signal.signal(signal.SIGINT, previous)
        if warnings is None:
            del os.environ["PYTHONWARNINGS"]
        else:
            os.environ["PYTHONWARNINGS"] = warnings
