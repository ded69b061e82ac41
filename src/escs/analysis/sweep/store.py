"""One study per folder: the lock, the record, the parts to do."""

from __future__ import annotations

import contextlib
import datetime
import errno
import fcntl
import json
import os
import socket
import stat
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from escs._io import write_json
from escs._validation import (
    MAX_FILE_BYTES,
    InputError,
)
from escs.analysis.sweep.chunks import _part, check_part
from escs.analysis.sweep.job import Job

__all__ = []


_MANIFEST = "_study.json"


_SUMMARY = "_summary.json"


_LOCK = ".escs-sweep.lock"


def _holder(fd: int) -> tuple[str, str]:
    """Who holds the lock and what it runs, from the lock file.

    A note without its kind is a sweep's (as escs wrote them before surveys).
    """
    with contextlib.suppress(OSError, ValueError, TypeError, KeyError):
        data = json.loads(os.pread(fd, 4096, 0).decode("utf-8"))
        kind = data.get("kind", "sweep")
        return (
            f"pid {int(data['pid'])} on {str(data['host'])!r} since {data['since']!s}",
            kind if kind in ("sweep", "survey") else "run",
        )
    return "a process that has not said who it is yet", "run"


def _open_lock(directory: Path) -> tuple[int, bool]:
    """The lock file's descriptor, and whether this call created it.

    The lock is created fresh (``O_EXCL``) when missing; one that exists must
    be a regular file with one link, reached without following a link, so the
    holder record never lands in another file.
    """
    path = directory / _LOCK
    flags = os.O_RDWR | os.O_CLOEXEC | os.O_NOFOLLOW
    try:
        directory.mkdir(parents=True, exist_ok=True)
        try:
            return os.open(path, flags | os.O_CREAT | os.O_EXCL, 0o666), True
        except FileExistsError:
            fd = os.open(path, flags | os.O_NONBLOCK)  # a FIFO must not block the open
    except OSError as error:
        if error.errno == errno.ELOOP:
            raise InputError(
                f"Invalid out {str(directory)!r}: its {_LOCK} is a symbolic link; a sweep "
                "locks only a file of its own."
            ) from None
        if error.errno in (errno.EISDIR, errno.ENXIO, errno.ENODEV):
            raise InputError(
                f"Invalid out {str(directory)!r}: its {_LOCK} is not a regular file; remove it."
            ) from None
        raise InputError(
            f"Invalid out {str(directory)!r}: cannot write there ({error.strerror or error})."
        ) from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode) or info.st_nlink != 1:
        os.close(fd)
        what = "not a regular file" if not stat.S_ISREG(info.st_mode) else "a hard link"
        raise InputError(
            f"Invalid out {str(directory)!r}: its {_LOCK} is {what}; a sweep locks only a "
            "file of its own (remove it)."
        )
    return fd, False


@contextlib.contextmanager
def _locked(directory: Path, *, wait: bool, kind: str = "sweep") -> Iterator[None]:
    """Hold an exclusive lock on the dataset folder until exit."""
    fd, created = _open_lock(directory)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        except OSError as error:
            if error.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise InputError(
                    f"Invalid out {str(directory)!r}: cannot lock it ({error.strerror or error})."
                ) from None
            who, what = _holder(fd)
            raise InputError(
                f"Invalid out {str(directory)!r}: another escs {what} ({who}) is "
                "writing there; wait for it (--wait) or use another folder."
            ) from None
        since = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
        note = json.dumps(
            {"pid": os.getpid(), "host": socket.gethostname(), "since": since, "kind": kind}
        )
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, note.encode("utf-8"), 0)
        except OSError as error:
            if created:  # ours and empty: leave nothing behind
                with contextlib.suppress(OSError):
                    os.unlink(directory / _LOCK)
            raise InputError(
                f"Invalid out {str(directory)!r}: cannot write its {_LOCK} "
                f"({error.strerror or error})."
            ) from None
        yield
    finally:
        os.close(fd)  # releases the lock


@contextlib.contextmanager
def _unwritable_is_input(directory: Path) -> Iterator[None]:
    """An unwritable folder is bad input (exit 2), not a crash."""
    try:
        yield
    except OSError as error:
        reason = error.strerror or str(error).splitlines()[0][:100]
        name = Path(error.filename).name if error.filename else ""
        raise InputError(
            f"Invalid out {str(directory)!r}: cannot write there ({reason}"
            f"{f': {name}' if name else ''})."
        ) from None


def _prepare(study: Job, directory: Path) -> None:
    """Under the lock: the folder holds this job or none."""
    manifest = directory / _MANIFEST
    wanted: dict[str, Any] = {"fingerprint": study.fingerprint(), "study": study.record()}
    if study.kind != "sweep":  # a sweep's record is as it always was
        wanted["kind"] = study.kind
    if manifest.exists() or manifest.is_symlink():
        existing: Any = None
        if manifest.is_file() and manifest.stat().st_size <= MAX_FILE_BYTES:
            with contextlib.suppress(OSError, ValueError):
                existing = json.loads(manifest.read_text(encoding="utf-8"))
        if not isinstance(existing, dict) or "fingerprint" not in existing:
            raise InputError(
                f"Invalid out {str(directory)!r}: its {_MANIFEST} is not a study record "
                f"written by escs {study.kind}; use a new folder."
            )
        held = existing.get("kind", "sweep")
        if held != study.kind:
            raise InputError(
                f"Invalid out {str(directory)!r}: it holds the parts of an escs {held}, not "
                f"of a {study.kind}; use a new folder."
            )
        if existing.get("fingerprint") != wanted["fingerprint"]:
            raise InputError(
                f"Invalid out {str(directory)!r}: it holds the chunks of a different "
                f"{'study' if study.kind == 'sweep' else study.kind}; use a new folder."
            )
        return
    if any(directory.glob("part-*.parquet")):
        raise InputError(
            f"Invalid out {str(directory)!r}: it holds Parquet parts of an unknown study."
        )
    write_json(manifest, wanted)


def _survey(study: Job, directory: Path) -> tuple[list[int], dict[str, str]]:
    """Chunks to compute; damaged parts (removed, to recompute)."""
    for stale in directory.glob(".part-*.tmp"):  # left by a killed writer; we hold the lock
        with contextlib.suppress(OSError):
            stale.unlink()
    todo, repaired = [], {}
    expected = {_part(directory, index).name for index in range(study.chunks)}
    for stray in sorted(directory.glob("part-*.parquet")):
        if stray.name in expected:
            continue
        if not (stray.is_symlink() or stray.is_file()):  # a folder, FIFO or device: not ours
            raise InputError(
                f"Invalid out {str(directory)!r}: its {stray.name} is not a regular file and "
                "not a chunk of this study; remove it."
            )
        stray.unlink()  # our folder (its record says so), our naming: not our chunk
        repaired[stray.name] = "not a chunk of this study; removed"
    for index in range(study.chunks):
        path = _part(directory, index)
        if path.is_symlink() or (path.exists() and not path.is_file()):
            if path.is_dir():
                raise InputError(
                    f"Invalid out {str(directory)!r}: its {path.name} is a directory, not a "
                    "part; remove it."
                )
            path.unlink()
            repaired[path.name] = "not a regular file; computed again"
            todo.append(index)
            continue
        if not path.exists():
            todo.append(index)
            continue
        reason = check_part(study, index, directory)
        if reason is not None:
            path.unlink()
            repaired[path.name] = f"{reason}; computed again"
            todo.append(index)
    return todo, repaired
