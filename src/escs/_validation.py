"""Boundary checks shared by every public function.

Each check raises :class:`ValueError` (or :class:`TypeError` for a wrong kind)
with one line that names the field, the value and the rule, for example
``Invalid speed -5.0: must be finite and > 0 [m/s].``  The CLI prints the
same text, so the library and the command line speak with one voice.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "MAX_COUNT",
    "check_choice",
    "check_count",
    "check_finite",
    "check_positive",
    "check_range",
    "check_samples",
]


MAX_COUNT = 10**9
"""Largest number of people a count may hold (exact in float64 and int64)."""


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def _show(value: Any) -> str:
    """Render an offending value compactly for a message."""
    if isinstance(value, np.floating):
        return repr(float(value))
    if isinstance(value, np.integer):
        return repr(int(value))
    return repr(value)


def _as_float_array(name: str, value: Any, unit: str) -> npt.NDArray[np.float64]:
    if value is None or isinstance(value, bool | np.bool_ | str | bytes):
        raise TypeError(f"Invalid {name} {value!r}: must be a real number{_unit(unit)}.")
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"Invalid {name} {value!r}: must be a real number{_unit(unit)}.") from None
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
        raise ValueError(
            f"Invalid {name} {_show(_first_bad(array, bad))}: must be finite and {rule}"
            f"{_unit(unit)}."
        )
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
        raise ValueError(
            f"Invalid {name} {_show(_first_bad(array, bad))}: must be finite{_unit(unit)}."
        )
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
        raise ValueError(
            f"Invalid {name} {_show(_first_bad(array, bad))}: must be finite and within "
            f"[{low:g}, {high:g}]{_unit(unit)}."
        )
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
        raise TypeError(f"Invalid {name} {value!r}: must be a whole number of people.")
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):  # pragma: no cover - numpy accepts nearly anything
        raise TypeError(f"Invalid {name} {value!r}: must be a whole number of people.") from None
    if array.dtype.kind not in "iuf":
        raise TypeError(f"Invalid {name} {value!r}: must be a whole number of people.")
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
        raise ValueError(f"Invalid {name} {_show(_first_bad(array, bad))}: must be {rule}.")
    huge = as_float > MAX_COUNT
    if np.any(huge):
        raise ValueError(
            f"Invalid {name} {_show(_first_bad(array, huge))}: must be a whole number "
            f"<= {MAX_COUNT} (1e9)."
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
        raise ValueError(f"Invalid {name} {value!r}: must be one of {', '.join(valid)}.")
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
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"Invalid {name} {value!r}: must be a real number{_unit(unit)}.")
    result = float(value)
    if not math.isfinite(result):
        raise ValueError(f"Invalid {name} {_show(result)}: must be finite{_unit(unit)}.")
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
        raise ValueError(
            f"Invalid {y_name} shape {second.shape}: must match {x_name} shape {first.shape}, 1-D."
        )
    if first.size < minimum:
        raise ValueError(f"Invalid {x_name} length {first.size}: must be >= {minimum} samples.")
    for name, values in ((x_name, first), (y_name, second)):
        if not np.all(np.isfinite(values)):
            raise ValueError(f"Invalid {name}: every sample must be finite.")
    return first, second
