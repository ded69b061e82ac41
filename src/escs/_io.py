"""Safe, atomic file writing for the CLI, the report and sweeps.

A file is written to a temporary name in its target folder and renamed
over the target only once complete, so a reader never sees a half-written
file and an interrupted run leaves the previous file intact.

Nothing is ever written through anything that is not ours: the folders
between the folder a command owns (``root``) and the file are opened one
by one without following links, and a target that exists must be a regular
file with one link.  A symbolic link, a device, a FIFO, a socket, a folder
or a hard link at the target is refused with one line and left untouched.
"""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import secrets
import stat
import tomllib
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from escs._validation import MAX_FILE_BYTES, InputError

__all__ = [
    "EXAMPLES",
    "check_targets",
    "json_ready",
    "read_once",
    "read_text",
    "remove_own",
    "write_bytes",
    "write_json",
    "write_text",
]

_PACKAGED = Path(__file__).resolve().parent / "examples"  # in an installed wheel
EXAMPLES = _PACKAGED if _PACKAGED.is_dir() else Path(__file__).resolve().parents[2] / "examples"
"""The example scenarios: in the wheel, or beside the sources of a clone."""

_DIRECTORY = os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC
_NEW_FILE = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC


def _kind(mode: int) -> str:
    """What a non-regular file is, for messages."""
    for test, name in (
        (stat.S_ISLNK, "a symbolic link"),
        (stat.S_ISDIR, "a directory"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def _parts(path: Path, root: Path | None) -> tuple[Path, tuple[str, ...]]:
    """The owned folder, and the folders from it to ``path``."""
    if root is None:
        return path.parent, ()
    try:
        relative = path.parent.relative_to(root)
    except ValueError:
        raise InputError(f"Invalid path {str(path)!r}: must lie inside {str(root)!r}.") from None
    if ".." in relative.parts:
        raise InputError(f"Invalid path {str(path)!r}: must lie inside {str(root)!r}.")
    return root, relative.parts


@contextlib.contextmanager
def _folder(path: Path, root: Path | None, *, field: str, create: bool) -> Iterator[int | None]:
    """``path``'s folder as a descriptor, reached without links.

    The owned folder ``root`` (``path``'s parent if None) is the user's to
    name and may itself be a link; every folder below it must be a real one.
    Yields None when ``create`` is false and a folder is missing.
    """
    top, names = _parts(path, root)
    try:
        if create:
            top.mkdir(parents=True, exist_ok=True)
        fd = os.open(top, _DIRECTORY)
    except FileNotFoundError:
        if create:
            raise
        yield None
        return
    except (NotADirectoryError, FileExistsError):
        raise InputError(
            f"Invalid {field} {str(top)!r}: cannot write there (it or a folder above it is "
            "not a directory)."
        ) from None
    try:
        here = top
        for name in names:
            here = here / name
            if create:
                with contextlib.suppress(FileExistsError):
                    os.mkdir(name, 0o777, dir_fd=fd)
            try:
                inner = os.open(name, _DIRECTORY | os.O_NOFOLLOW, dir_fd=fd)
            except FileNotFoundError:
                if create:
                    raise
                yield None
                return
            except OSError as error:
                if error.errno not in (errno.ELOOP, errno.ENOTDIR):
                    raise
                mode = os.stat(name, dir_fd=fd, follow_symlinks=False).st_mode
                raise InputError(
                    f"Invalid {field} {str(here)!r}: is {_kind(mode)}, not a folder of its own; "
                    "escs never writes through one (remove it)."
                ) from None
            os.close(fd)
            fd = inner
        yield fd
    finally:
        os.close(fd)


def _check_target(fd: int, name: str, shown_path: Path, field: str) -> None:
    """Refuse a target that is not a regular file with one link."""
    try:
        info = os.stat(name, dir_fd=fd, follow_symlinks=False)
    except FileNotFoundError:
        return
    if not stat.S_ISREG(info.st_mode):
        what = _kind(info.st_mode)
    elif info.st_nlink != 1:
        what = f"a file with {info.st_nlink} hard links"
    else:
        return
    raise InputError(
        f"Invalid {field} {str(shown_path)!r}: is {what}; escs writes only regular files of "
        "its own and never replaces or writes through anything else."
    )


def check_targets(
    root: Path, names: Iterable[str], *, folders: Iterable[str] = (), field: str = "out"
) -> None:
    """Refuse, before any work, what :func:`write_bytes` would refuse.

    Parameters
    ----------
    root : pathlib.Path
        The folder a command owns.
    names : iterable of str
        Paths relative to ``root`` that the command will write.
    folders : iterable of str, optional
        Folders relative to ``root`` that it will write into.
    field : str, optional
        The field to name in messages.

    Raises
    ------
    escs.InputError
        If a folder on the way is a link or not a folder, or a target
        exists and is not a regular file with one link.
    """
    if root.exists() and not root.is_dir():
        raise InputError(f"Invalid {field} {str(root)!r}: must be a directory, not a file.")
    for name in names:
        path = root / name
        with _folder(path, root, field=field, create=False) as fd:
            if fd is not None:
                _check_target(fd, path.name, path, field)
    for folder in folders:
        with _folder(root / folder / "-", root, field=field, create=False):
            pass


def write_text(path: Path, text: str, *, root: Path | None = None, field: str = "out") -> Path:
    """Write ``text`` to ``path`` atomically (UTF-8); return the path."""
    return write_bytes(path, text.encode("utf-8"), root=root, field=field)


def write_bytes(path: Path, data: bytes, *, root: Path | None = None, field: str = "out") -> Path:
    """Write ``data`` to ``path`` atomically; return the path.

    Parameters
    ----------
    path : pathlib.Path
        The file to write.
    data : bytes
        Its new content.
    root : pathlib.Path, optional
        The folder the command owns (``path``'s parent by default); the
        folders between it and ``path`` are created if missing and must be
        real folders, never links.
    field : str, optional
        The field to name in messages.

    Raises
    ------
    escs.InputError
        If ``path`` exists and is not a regular file with one link, or a
        folder on the way is a link.
    OSError
        If the folder cannot be written (a full disk, no permission).
    """
    path = Path(path)
    with _folder(path, root, field=field, create=True) as fd:
        assert fd is not None  # created
        _check_target(fd, path.name, path, field)
        temporary = f".{path.name}.{secrets.token_hex(6)}.tmp"
        handle = os.open(temporary, _NEW_FILE, 0o666, dir_fd=fd)  # the umask applies
        try:
            with os.fdopen(handle, "wb") as stream:
                stream.write(data)
                stream.flush()
                os.fsync(stream.fileno())
            _check_target(fd, path.name, path, field)  # again: it may have changed meanwhile
            os.replace(temporary, path.name, src_dir_fd=fd, dst_dir_fd=fd)
        except BaseException:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(temporary, dir_fd=fd)
            raise
    return path


def remove_own(root: Path, name: str) -> bool:
    """Remove ``root / name``: a regular file, reached without links.

    For files a command wrote itself in the folder it owns (a report's stale
    figures): a link on the way or at the name, or anything but a regular
    file with one link, is left alone.  Returns whether a file was removed.
    """
    path = root / name
    try:
        with _folder(path, root, field="out", create=False) as fd:
            if fd is None:
                return False
            info = os.stat(path.name, dir_fd=fd, follow_symlinks=False)
            if not stat.S_ISREG(info.st_mode) or info.st_nlink != 1:
                return False
            os.unlink(path.name, dir_fd=fd)
            return True
    except (OSError, InputError):
        return False


def json_ready(value: Any) -> Any:
    """``value`` for JSON: non-finite as None, NumPy scalars plain."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(v) for v in value]
    return value


def write_json(path: Path, data: Any, *, root: Path | None = None, field: str = "out") -> Path:
    """Write ``data`` as indented JSON (no NaN allowed) atomically."""
    text = json.dumps(data, indent=2, allow_nan=False) + "\n"
    return write_text(path, text, root=root, field=field)


Refusal = Callable[[str, Any], InputError]
"""Builds a reader's message for why a file is refused: ``(reason, detail)`` with the
reason ``"missing"``, ``"directory"``, ``"special"`` (a device, pipe or socket),
``"unreadable"`` (detail: the error's text) or ``"large"`` (detail: the larger of the
file's stated size and the bytes read)."""


def read_once(path: Path, limit: int, refuse: Refusal) -> bytes:
    """A regular file's bytes, opened and read once, bounded.

    Opened without blocking and checked on the open file, so a path swapped
    for a device or a pipe after a check is never read or waited on, and what
    was checked is what is returned; every refusal is ``refuse``'s one line.
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except FileNotFoundError:
        raise refuse("missing", None) from None
    except IsADirectoryError:
        raise refuse("directory", None) from None
    except OSError as error:
        raise refuse("unreadable", error.strerror or error) from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):
        os.close(fd)
        raise refuse("directory" if stat.S_ISDIR(info.st_mode) else "special", None)
    with os.fdopen(fd, "rb") as stream:
        if info.st_size > limit:
            raise refuse("large", info.st_size)
        try:
            data = stream.read(limit + 1)
        except OSError as error:
            raise refuse("unreadable", error.strerror or error) from None
    if len(data) > limit:
        raise refuse("large", max(info.st_size, len(data)))
    return data


def read_text(path: Path, kind: str, limit: int = MAX_FILE_BYTES) -> str:
    """Read a UTF-8 text file; failures raise one-line ValueErrors.

    The file is read once (:func:`read_once`), at most ``limit`` bytes.

    Parameters
    ----------
    path : pathlib.Path
        The file.
    kind : str
        What it should be, for messages (e.g. ``"TOML"``).
    limit : int, optional
        Largest size [bytes]; :data:`~escs._validation.MAX_FILE_BYTES` by
        default.
    """
    shown_path = repr(str(path))

    def refuse(reason: str, detail: Any) -> InputError:
        if reason == "large":
            rule = (
                f"{detail:,} bytes; input files must be <= {limit:,} bytes (the documented limit)."
            )
        else:
            rule = {
                "missing": "does not exist.",
                "directory": f"is a directory, not a {kind} file.",
                "special": "must be a regular file (not a device, pipe or socket).",
                "unreadable": f"cannot be read ({detail}).",
            }[reason]
        return InputError(f"Invalid file {shown_path}: {rule}")

    data = read_once(path, limit, refuse)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(f"Invalid file {shown_path}: must be UTF-8 text ({kind}).") from None


_Read = TypeVar("_Read")


def read_toml(text: str, source: str, read: Callable[[dict[str, Any]], _Read]) -> _Read:
    """``read`` a TOML text's table; failures are one-line errors.

    A malformed text, and a value nested too deeply to parse, walk or show
    (Python's recursion limit), are an :class:`~escs.InputError` naming
    ``source``; ``read`` raises its own for the keys and values.
    """
    try:
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as error:
            raise InputError(f"Invalid TOML in {source}: {error}.") from None
        except ValueError:  # a whole number past Python's 4,300 digits
            raise InputError(
                f"Invalid TOML in {source}: a whole number of more than 4,300 digits; every "
                "value must be a finite number."
            ) from None
        return read(data)
    except RecursionError:
        raise InputError(f"Invalid TOML in {source}: nested too deeply.") from None
    except OverflowError:  # a whole number beyond float64, where a number was read
        raise InputError(
            f"Invalid TOML in {source}: a number beyond the range of float64 (about "
            "1.8e308); every value must be a finite number."
        ) from None
