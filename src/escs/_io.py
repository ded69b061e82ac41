"""Atomic file writing for the outer layer (CLI, report).

A file is written to a temporary name in its target folder and renamed
over the target only once complete, so a reader never sees a half-written
file and an interrupted run leaves the previous file intact.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from escs._validation import InputError, check_file_size

__all__ = ["json_ready", "read_text", "write_bytes", "write_json", "write_text"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (UTF-8); return the path."""
    return write_bytes(path, text.encode("utf-8"))


def write_bytes(path: Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; return the path."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp creates 0600; use the umask
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
        raise
    return path


def json_ready(value: Any) -> Any:
    """``value`` with its non-finite floats as None, recursively."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(v) for v in value]
    return value


def write_json(path: Path, data: Any) -> Path:
    """Write ``data`` as indented JSON (no NaN allowed) atomically."""
    return write_text(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


def read_text(path: Path, kind: str) -> str:
    """Read a UTF-8 text file; failures raise one-line ValueErrors.

    Parameters
    ----------
    path : pathlib.Path
        The file.
    kind : str
        What it should be, for messages (e.g. ``"TOML"``).
    """
    check_file_size(path)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"Invalid file {str(path)!r}: does not exist.") from None
    except IsADirectoryError:
        raise InputError(
            f"Invalid file {str(path)!r}: is a directory, not a {kind} file."
        ) from None
    except UnicodeDecodeError:
        raise InputError(f"Invalid file {str(path)!r}: must be UTF-8 text ({kind}).") from None
    except OSError as error:
        raise InputError(
            f"Invalid file {str(path)!r}: cannot be read ({error.strerror or error})."
        ) from None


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
        return read(data)
    except RecursionError:
        raise InputError(f"Invalid TOML in {source}: nested too deeply.") from None
