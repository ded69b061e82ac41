"""Boundary checks shared by every public function.

Each check raises :class:`InputError` (a :class:`ValueError`, and a
:class:`TypeError` for a wrong kind) with one line that names the field, the
value and the rule, for example
``Invalid speed -5.0: must be finite and > 0 [m/s].``  The CLI prints the
same text, so the library and the command line speak with one voice.
"""

from __future__ import annotations

import math
import numbers
import os
import pickle
import re
import unicodedata
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "MAX_AXIS_VALUES",
    "MAX_BENCH_SCENARIOS",
    "MAX_CANDIDATES",
    "MAX_CHUNKS",
    "MAX_CHUNK_ROWS",
    "MAX_COUNT",
    "MAX_FILE_BYTES",
    "MAX_GRID_ROWS",
    "MAX_OBSTACLES",
    "MAX_PAIRS",
    "MAX_SAMPLES",
    "MAX_STUDY_ROWS",
    "InputError",
    "RunError",
    "available_cores",
    "check_choice",
    "check_count",
    "check_finite",
    "check_limit",
    "check_positive",
    "check_range",
    "check_rule",
    "check_samples",
    "check_workers",
    "require",
    "shown",
]


MAX_COUNT = 10**9
"""Largest number of people a count may hold (exact in float64 and int64)."""


class InputError(ValueError, TypeError):
    """Bad input: out of range, wrong kind, unknown name, bad file.

    Every validation failure of the library raises it, with one line that
    names the field, the value and the rule.  It is a :class:`ValueError`
    (and a :class:`TypeError`, for wrong kinds), so ``except ValueError``
    catches it; the CLI prints its message and exits with status 2, and
    lets any other exception surface as the bug it is.

    Parameters
    ----------
    message : str
        The one line, ``Invalid {field} {value}: {rule}.`` as a rule.
    field, value, rule, unit, where : optional
        The same in parts, where the raiser knows them: the field's name
        (as the caller wrote it: ``vehicle.speed`` in a file), the offending
        value, the rule it breaks, the rule's unit and where the input came
        from (a file's name).  None where unknown.

    Examples
    --------
    >>> error = InputError.of("speed", -5.0, "must be finite and > 0", "m/s")
    >>> str(error), error.field, error.value, error.unit
    ('Invalid speed -5.0: must be finite and > 0 [m/s].', 'speed', -5.0, 'm/s')
    >>> str(error.relocated(prefix="vehicle.", where="s.toml"))
    'Invalid vehicle.speed -5.0: must be finite and > 0 [m/s]. (s.toml)'
    """

    def __init__(
        self,
        message: str,
        *,
        field: str | None = None,
        value: Any = None,
        rule: str | None = None,
        unit: str | None = None,
        where: str | None = None,
    ) -> None:
        super().__init__(message)
        self.field, self.value, self.rule, self.unit, self.where = field, value, rule, unit, where

    @classmethod
    def of(
        cls, field: str, value: Any, rule: str, unit: str = "", where: str | None = None
    ) -> InputError:
        """``Invalid {field} {value}: {rule} [unit].``, with its parts."""
        message = f"Invalid {field} {_show(value)}: {rule}{_unit(unit)}."
        if where:
            message += f" ({where})"
        return cls(message, field=field, value=value, rule=rule, unit=unit or None, where=where)

    @classmethod
    def in_file(cls, key: str, value: Any, rule: str, source: str) -> InputError:
        """``Invalid {key} {value} in {source}: {rule}.``: a file's key.

        The form every reader of a file uses, with its parts.
        """
        message = f"Invalid {key} {_show(value)} in {source}: {rule}."
        return cls(message, field=key, value=value, rule=rule, where=source)

    def renamed(self, field: str, unit: str | None = None) -> InputError:
        """The same rule broken, told of ``field`` (a form's name for it).

        ``unit`` replaces the rule's unit where the caller knows it better.
        """
        if self.rule is None:
            return self
        given = (self.unit or "") if unit is None else unit
        return InputError.of(field, self.value, self.rule, given)

    def __reduce__(self) -> tuple[Any, ...]:
        # Across processes (a sweep's workers): the message and the parts that pickle.
        value = self.value
        try:
            pickle.dumps(value)
        except Exception:
            value = _show(value)
        parts = {"field": self.field, "value": value, "rule": self.rule, "unit": self.unit}
        return (_rebuilt, (type(self), str(self), {**parts, "where": self.where}))

    @property
    def stated_rule(self) -> str | None:
        """The rule with its unit, as a message states it."""
        return None if self.rule is None else self.rule + _unit(self.unit or "")

    @property
    def detail(self) -> str:
        """The message without its ``Invalid``, to quote in another."""
        return str(self).removeprefix("Invalid ")

    def relocated(self, *, prefix: str = "", where: str | None = None) -> InputError:
        """The error as a reader names it: a prefix, then where.

        The field of a dataclass becomes the key of a file's table
        (``prefix`` ``"vehicle."``) and the file is named at the end.
        """
        detail = self.detail
        if where and self.where and detail.endswith(f" ({self.where})"):
            detail = detail.removesuffix(f" ({self.where})")  # named once, where it is now
        message = f"Invalid {prefix}{detail}" + (f" ({where})" if where else "")
        return type(self)(
            message,
            field=None if self.field is None else prefix + self.field,
            value=self.value,
            rule=self.rule,
            unit=self.unit,
            where=where or self.where,
        )


def _rebuilt(kind: type[InputError], message: str, parts: dict[str, Any]) -> InputError:
    """An :class:`InputError` unpickled."""
    return kind(message, **parts)


class RunError(RuntimeError):
    """Work that could not finish through no fault of its input.

    For example a worker process killed from outside.  Its message is one
    line that says what happened and what was kept; the CLI prints it and
    exits with status 1.
    """


# Shown, pickled and documented as ``escs.InputError`` and ``escs.RunError``,
# the names users import.
InputError.__module__ = RunError.__module__ = "escs"


# Limits on every count that sizes memory or time, checked before any work
# starts; the library and the CLI share them (docs/limits.md lists them).
MAX_CANDIDATES = 10_001
"""Most candidate paths (steering angles) of one plan."""
MAX_OBSTACLES = 10_000
"""Most obstacles of one planning scenario."""
MAX_PAIRS = 250_000
"""Most candidate-obstacle pairs of one plan (about 0.5 GB and a few seconds)."""
MAX_STUDY_ROWS = 100_000
"""Most rows of one ``escs study`` (held and printed whole; ``escs sweep`` streams)."""
MAX_GRID_ROWS = 10**9
"""Most rows of one sweep (about 10 GB of Parquet; minutes per core)."""
MAX_CHUNKS = 100_000
"""Most chunks (Parquet files) of one sweep."""
MAX_AXIS_VALUES = 100_000
"""Most values along one axis of a sweep's grid."""
MAX_CHUNK_ROWS = 2_000_000
"""Most rows of one sweep chunk (about 0.5 GB of working memory)."""
MAX_SAMPLES = 10**8
"""Most Monte Carlo samples of one robustness analysis (streamed)."""
MAX_FILE_BYTES = 4 << 20
"""Largest input file read (TOML scenario or study, CSV crash test): 4 MiB."""
MAX_BENCH_SCENARIOS = 1 << 24
"""Most scenarios of one ``escs bench`` batch run (about 1.7 GB)."""
MAX_TEXT = 256
"""Most characters of one text from a file: a scenario's name, an obstacle's label."""


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def _show(value: Any, most: int = 80) -> str:
    """An offending value for a message, cut to ``most`` characters."""
    if isinstance(value, np.floating):
        value = float(value)
    if isinstance(value, np.integer):
        value = int(value)
    try:
        text = repr(value)
    except ValueError:  # an integer past Python's digit limit for str()
        return f"<a whole number of about {int(value).bit_length() * 0.30103:,.0f} digits>"
    return text if len(text) <= most else f"{text[: most - 6]}... ({len(text):,} characters)"


def _as_float_array(name: str, value: Any, unit: str) -> npt.NDArray[np.float64]:
    if value is None or isinstance(value, bool | np.bool_ | str | bytes):
        raise InputError.of(name, value, "must be a real number", unit)
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError.of(name, value, "must be a real number", unit) from None
    return array


def _first_bad(array: npt.NDArray[Any], bad: npt.NDArray[np.bool_]) -> Any:
    return array[bad].flat[0] if array.ndim else array[()]


def check_positive(
    name: str,
    value: Any,
    unit: str = "",
    *,
    allow_zero: bool = False,
    maximum: float | None = None,
) -> npt.NDArray[np.float64]:
    """Check that every element is finite and > 0 (or >= 0).

    Parameters
    ----------
    name : str
        Field name used in the message.
    value : array_like
        Scalar or array to check.
    unit : str, optional
        Unit shown in brackets at the end of the message.
    allow_zero : bool, optional
        Accept zero as well.
    maximum : float, optional
        Inclusive upper bound.

    Returns
    -------
    numpy.ndarray
        ``value`` as a float array (0-d for a scalar).

    Raises
    ------
    ValueError
        If an element is not finite, not positive, or above ``maximum``.
    TypeError
        If ``value`` is not numeric.
    """
    array = _as_float_array(name, value, unit)
    bad = ~np.isfinite(array)
    bad |= array < 0 if allow_zero else array <= 0
    if maximum is not None:
        bad |= array > maximum
    if np.any(bad):
        rule = ">= 0" if allow_zero else "> 0"
        if maximum is not None:
            rule += f" and <= {maximum:g}"
        raise InputError.of(name, _first_bad(array, bad), f"must be finite and {rule}", unit)
    return array


def check_finite(name: str, value: Any, unit: str = "") -> npt.NDArray[np.float64]:
    """Check that every element is finite; return floats.

    Raises
    ------
    ValueError
        If an element is NaN or infinite.
    TypeError
        If ``value`` is not numeric.
    """
    array = _as_float_array(name, value, unit)
    bad = ~np.isfinite(array)
    if np.any(bad):
        raise InputError.of(name, _first_bad(array, bad), "must be finite", unit)
    return array


def check_range(
    name: str,
    value: Any,
    low: float,
    high: float,
    unit: str = "",
) -> npt.NDArray[np.float64]:
    """Check that every element is finite and within ``[low, high]``.

    Parameters
    ----------
    name : str
        Field name used in the message.
    value : array_like
        Scalar or array to check.
    low, high : float
        Inclusive bounds.
    unit : str, optional
        Unit shown in brackets at the end of the message.

    Returns
    -------
    numpy.ndarray
        ``value`` as a float array.

    Raises
    ------
    ValueError
        If an element is not finite or outside the bounds.
    """
    array = _as_float_array(name, value, unit)
    bad = ~np.isfinite(array) | (array < low) | (array > high)
    if np.any(bad):
        within = f"must be finite and within [{low:g}, {high:g}]"
        raise InputError.of(name, _first_bad(array, bad), within, unit)
    return array


def check_rule(
    name: str,
    value: Any,
    unit: str,
    holds: Callable[[npt.NDArray[np.float64]], npt.NDArray[np.bool_]],
    rule: str,
) -> npt.NDArray[np.float64]:
    """Check that every element is finite and ``holds`` a rule.

    Raises
    ------
    ValueError
        If an element is not finite or breaks the rule; the message is
        ``Invalid {name} {value}: {rule}.``
    """
    array = _as_float_array(name, value, unit)
    bad = ~np.isfinite(array)
    bad |= ~np.asarray(holds(np.where(bad, 0.0, array)), dtype=bool)
    if np.any(bad):
        raise InputError.of(name, _first_bad(array, bad), rule)
    return array


def check_count(
    name: str,
    value: Any,
    *,
    minimum: int = 0,
    maximum: int | None = None,
) -> npt.NDArray[np.int64]:
    """Check that every element is a whole number in range.

    The range is ``minimum`` to ``maximum`` (no upper bound if None), and
    never above :data:`MAX_COUNT`.

    Parameters
    ----------
    name : str
        Field name used in the message.
    value : array_like
        Scalar or array of counts; floats are accepted only when whole.
    minimum : int, optional
        Inclusive lower bound, 0 by default.
    maximum : int, optional
        Inclusive upper bound.

    Returns
    -------
    numpy.ndarray
        ``value`` as an int64 array.

    Raises
    ------
    ValueError
        If an element is negative, fractional, non-finite or above ``maximum``.
    TypeError
        If ``value`` is not numeric.
    """
    if value is None or isinstance(value, bool | np.bool_ | str | bytes):
        raise InputError.of(name, value, "must be a whole number of people")
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):  # pragma: no cover - numpy accepts nearly anything
        raise InputError.of(name, value, "must be a whole number of people") from None
    if array.dtype.kind not in "iuf":
        raise InputError.of(name, value, "must be a whole number of people")
    as_float = array.astype(np.float64)
    bad = ~np.isfinite(as_float) | (as_float < minimum) | (as_float != np.floor(as_float))
    if maximum is not None:
        bad |= as_float > maximum
    if np.any(bad):
        rule = (
            f"a whole number >= {minimum}"
            if maximum is None
            else f"a whole number in {minimum}..{maximum}"
        )
        raise InputError.of(name, _first_bad(array, bad), f"must be {rule}")
    huge = as_float > MAX_COUNT
    if np.any(huge):
        raise InputError.of(
            name, _first_bad(array, huge), f"must be a whole number <= {MAX_COUNT} (1e9)"
        )
    return as_float.astype(np.int64)


def check_choice(name: str, value: Any, choices: Iterable[str]) -> str:
    """Check that ``value`` is one of the named choices.

    Parameters
    ----------
    name : str
        Field name used in the message.
    value : object
        The name given.
    choices : iterable of str
        The valid names.

    Returns
    -------
    str
        ``value``, unchanged.

    Raises
    ------
    ValueError
        If ``value`` is not one of ``choices``; the message lists them.
    """
    valid = list(choices)
    if not isinstance(value, str) or value not in valid:
        raise InputError.of(name, value, f"must be one of {', '.join(valid)}")
    return value


def check_scalar(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as a float; it must be a finite real scalar.

    Raises
    ------
    ValueError
        If ``value`` is not finite.
    TypeError
        If ``value`` is not a real scalar.
    """
    if type(value) is float:  # the common case, without the abstract class's check
        result = value
    elif isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError.of(name, value, "must be a real number", unit)
    else:
        result = float(value)
    if not math.isfinite(result):
        raise InputError.of(name, result, "must be finite", unit)
    return result


def check_samples(
    x_name: str, x: Any, y_name: str, y: Any, *, minimum: int = 3
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Check two 1-D sample arrays: same length, enough, finite.

    Returns
    -------
    tuple of numpy.ndarray
        ``x`` and ``y`` as float arrays.

    Raises
    ------
    ValueError
        If the shapes differ or are not 1-D, there are too few samples, or a
        sample is not finite.
    """
    first = np.asarray(x, dtype=np.float64)
    second = np.asarray(y, dtype=np.float64)
    if first.ndim != 1 or second.shape != first.shape:
        raise InputError(
            f"Invalid {y_name} shape {second.shape}: must match {x_name} shape {first.shape}, 1-D."
        )
    if first.size < minimum:
        raise InputError(f"Invalid {x_name} length {first.size}: must be >= {minimum} samples.")
    for name, values in ((x_name, first), (y_name, second)):
        if not np.all(np.isfinite(values)):
            raise InputError(f"Invalid {name}: every sample must be finite.")
    return first, second


def check_limit(name: str, value: Any, limit: int, *, minimum: int = 1, what: str = "") -> int:
    """Check a size that bounds memory or time (a whole number).

    Parameters
    ----------
    name : str
        Field name used in the message.
    value : int
        The size asked for.
    limit : int
        Inclusive upper bound (one of the ``MAX_*`` limits).
    minimum : int, optional
        Inclusive lower bound.
    what : str, optional
        What the limit bounds, for the message (e.g. ``"rows"``).

    Returns
    -------
    int
        ``value``.

    Raises
    ------
    ValueError
        If ``value`` is not a whole number within ``minimum..limit``.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputError.of(name, value, f"must be a whole number >= {minimum}")
    number = int(value)
    if number < minimum:
        raise InputError.of(name, number, f"must be a whole number >= {minimum}")
    if number > limit:
        unit = f" {what}" if what else ""
        rule = f"must be <= {limit:,}{unit} (the documented limit)"
        raise InputError(
            f"Invalid {name} {number:,}: {rule}.", field=name, value=number, rule=rule
        )
    return number


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity where known)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def check_workers(name: str, value: Any) -> int:
    """Check a worker count: ``1 .. available_cores()``.

    Raises
    ------
    ValueError
        If ``value`` is not a whole number, below 1, or above the cores this
        machine gives the process.
    """
    cores = available_cores()
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or int(value) < 1:
        raise InputError.of(name, value, "must be a whole number >= 1")
    if int(value) > cores:
        raise InputError.of(name, int(value), f"must be <= {cores} (the cores this machine has)")
    return int(value)


EXTRAS = {
    "matplotlib": "report",
    "jinja2": "report",
    "pyarrow": "sweep",
    "distributed": "sweep",
    "dask": "sweep",
    "commonroad": "commonroad",
    "commonroad_dc": "commonroad",
    "starlette": "explore",
    "uvicorn": "explore",
    "multipart": "explore",
}
"""Optional dependencies and the extra of ``ethical-steering`` that installs each."""


def require(module: str, field: str, value: Any) -> None:
    """Check that an optional dependency is there; name its extra.

    Parameters
    ----------
    module : str
        The module to import (a key of :data:`EXTRAS`).
    field, value : str, object
        What asked for it, for the message (e.g. ``"plot"``, ``"a.png"``).

    Raises
    ------
    InputError
        If the module cannot be imported; the message names the extra to
        install from the clone, e.g. ``pip install ".[report]"`` (the
        distribution is not on PyPI: a name there is not ours).
    """
    import importlib.util

    if importlib.util.find_spec(module) is None:
        extra = EXTRAS[module]
        raise InputError(
            f"Invalid {field} {_show(value)}: needs {module}, which is not installed; install the "
            f'extra {extra!r}: pip install ".[{extra}]" in the escs clone.'
        )


def shown(value: Any, most: int = 80) -> str:
    """A value's repr for a message, cut to ``most`` characters.

    Examples
    --------
    >>> print(shown("x" * 100, most=20))
    'xxxxxxxxxxxxx... (102 characters)
    """
    return _show(value, most)


def check_text(field: str, value: Any) -> str:
    """Check a text from a file: a name or a label, not too long.

    A string of at most :data:`MAX_TEXT` characters.

    Examples
    --------
    >>> check_text("label", "parked truck")
    'parked truck'
    """
    if not isinstance(value, str):
        raise InputError.of(field, value, "must be text")
    if len(value) > MAX_TEXT:
        rule = f"must be at most {MAX_TEXT} characters (the documented limit)"
        raise InputError.of(field, value, rule)
    return value


_INVISIBLE = frozenset(("Cc", "Cf", "Co", "Cs", "Zl", "Zp"))
"""Unicode categories never printed raw: controls, format characters (soft hyphen,
zero-width and bidi marks, word joiner, tags), private use, surrogates, separators."""

_IGNORABLE = re.compile(
    "[\u034f\u115f\u1160\u17b4\u17b5\u180b-\u180f\u3164\ufe00-\ufe0f\uffa0\U000e0100-\U000e01ef]"
)
"""Unicode's default-ignorable characters outside those categories (the grapheme
joiner, Hangul fillers, Khmer and Mongolian marks, variation selectors): shown as
nothing, so escaped too."""


def _escape(character: str) -> str:
    code = ord(character)
    if code < 0x100:
        return f"\\x{code:02x}"
    return f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"


def printable(text: str, *, lines: bool = True) -> str:
    r"""Escape what a terminal would act on or not show.

    Text read from files (a scenario's name, say) reaches the terminal only
    through this: every control, format, private-use and separator
    character is shown as its escape, so a file can neither retitle the
    window, clear the screen, reorder text nor hide a character.

    Parameters
    ----------
    text : str
        The text.
    lines : bool, optional
        Keep newlines and tabs (for whole outputs); with False they are
        escaped too, so that a text from a file stays on its own line.

    Examples
    --------
    >>> printable("a\x1b]0;pwned\x07\x1b[2J\x00b")
    'a\\x1b]0;pwned\\x07\\x1b[2J\\x00b'
    >>> printable("wall\nDecision: forged\u00ad", lines=False)
    'wall\\x0aDecision: forged\\xad'
    """
    kept = "\n\t" if lines else ""
    if text.isascii():
        if text.isprintable() or (lines and text.translate(_LINES).isprintable()):
            return text
        return "".join(c if c.isprintable() or c in kept else _escape(c) for c in text)
    return "".join(
        _escape(c)
        if c not in kept and (unicodedata.category(c) in _INVISIBLE or _IGNORABLE.match(c))
        else c
        for c in text
    )


_LINES = str.maketrans("", "", "\n\t")
