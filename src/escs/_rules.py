"""Constraints declared as data: one table per dataclass.

Each dataclass with rules on its fields states them once, in a class-level
table ``RULES`` that maps a field's name to its rules, in the spirit of
scikit-learn's ``_parameter_constraints`` (``Interval``, ``StrOptions``)::

    RULES: ClassVar[Rules] = {
        "speed": Real(0, Bound("longitudinal.max_speed", _max_speed), unit="m/s"),
        "convention": Options(CONVENTIONS),
    }

and checks them in ``__post_init__`` with :func:`check_fields`.  The same
table writes the reference table of docs/limits.md (:func:`markdown`) and
the invalid-input tests (:meth:`Rule.breaking`), so the rule a message
states, the rule the documentation lists and the rule a test breaks are
one.  Readers (TOML, JSON, the command line, the explorer, CommonRoad)
only map their keys to fields and relocate the error
(:meth:`~escs.InputError.relocated`).

A rule raises :class:`~escs.InputError` with its parts (``field``,
``value``, ``rule``, ``unit``) and the one-line message the library has
always given, e.g. ``Invalid speed -5.0: must be finite and > 0 and <= 47.8
[m/s].``
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterable, Mapping
from dataclasses import MISSING, dataclass, fields, is_dataclass
from typing import Any, TypeAlias

import numpy as np

from escs._validation import (
    MAX_COUNT,
    InputError,
    check_choice,
    check_count,
    check_limit,
    check_scalar,
    check_text,
)

__all__ = [
    "Bound",
    "Each",
    "Instance",
    "Options",
    "PerSample",
    "Real",
    "Rule",
    "Rules",
    "Satisfies",
    "Size",
    "Text",
    "Whole",
    "check_field",
    "check_fields",
    "markdown",
    "rows",
]


@dataclass(frozen=True, slots=True)
class Bound:
    """A bound that depends on the other fields of the same object.

    Parameters
    ----------
    text : str
        What it is, for the documentation (``"parameters' max_speed"``).
    get : callable
        ``get(owner) -> float``: its value for one object, None where the
        object has none (the rule then holds without it).
    named : bool, optional
        Name it in messages beside its value (``>= wheelbase +
        front_overhang (3.38)``), not the value alone.
    """

    text: str
    get: Callable[[Any], float | None]
    named: bool = False

    def value(self, owner: Any) -> float | None:
        """The bound for ``owner``; None where it has none."""
        value = self.get(owner)
        return None if value is None else float(value)

    def shown(self, owner: Any) -> str:
        """The bound as a message states it."""
        value = f"{self.value(owner):g}"
        return f"{self.text} ({value})" if self.named else value


Limit: TypeAlias = float | Bound | None


def _limit(limit: Limit, owner: Any) -> float | None:
    # A bound of other fields holds for a whole object: none for a value alone.
    if isinstance(limit, Bound):
        return None if owner is None else limit.value(owner)
    return limit


def _said(limit: float | Bound, owner: Any) -> str:
    return limit.shown(owner) if isinstance(limit, Bound) else f"{limit:g}"


def _documented(limit: float | Bound) -> str:
    return limit.text if isinstance(limit, Bound) else f"{limit:g}"


class Rule:
    """One constraint on one field.

    Subclasses say what they accept (:meth:`check`), how the documentation
    states it (:meth:`describe`) and which values break it
    (:meth:`breaking`), for the generated invalid-input tests.
    """

    __slots__ = ()
    unit = ""
    optional = False

    def check(self, field: str, value: Any, owner: Any = None) -> None:
        """Raise :class:`~escs.InputError` unless it keeps the rule."""
        raise NotImplementedError

    def describe(self) -> str:
        """The rule as the reference table states it."""
        raise NotImplementedError

    def breaking(self, owner: Any = None) -> tuple[Any, ...]:
        """Values that break the rule, each refused with its message."""
        raise NotImplementedError


@dataclass(frozen=True, slots=True)
class Real(Rule):
    """A finite real number between two bounds.

    Parameters
    ----------
    low, high : float, Bound or None
        The bounds; None for none.
    low_open, high_open : bool, optional
        Whether a bound itself is excluded: by default ``low < value <=
        high``.
    unit : str, optional
        The unit, shown at the end of the message.
    optional : bool, optional
        None is accepted too (the field's "not given").

    Examples
    --------
    >>> Real(0, 47.8, unit="m/s").check("speed", -5.0)
    Traceback (most recent call last):
    ...
    escs.InputError: Invalid speed -5.0: must be finite and > 0 and <= 47.8 [m/s].
    >>> Real(0, 1, low_open=False).describe()
    '[0, 1]'
    """

    low: Limit = None
    high: Limit = None
    low_open: bool = True
    high_open: bool = False
    unit: str = ""
    optional: bool = False

    def _text(self, say: Callable[[float | Bound], str]) -> str:
        low, high = self.low, self.high
        if low is not None and high is not None and not self.low_open and not self.high_open:
            return f"within [{say(low)}, {say(high)}]"
        parts = []
        if low is not None:
            parts.append(f"{'>' if self.low_open else '>='} {say(low)}")
        if high is not None:
            parts.append(f"{'<' if self.high_open else '<='} {say(high)}")
        return " and ".join(parts)

    def check(self, field: str, value: Any, owner: Any = None) -> None:
        """Raise unless ``value`` is a finite real within the bounds."""
        if value is None and self.optional:
            return
        number = check_scalar(field, value, self.unit)
        low, high = _limit(self.low, owner), _limit(self.high, owner)
        if (low is not None and (number <= low if self.low_open else number < low)) or (
            high is not None and (number >= high if self.high_open else number > high)
        ):
            rule = "must be finite and " + self._text(lambda b: _said(b, owner))
            raise InputError.of(field, number, rule, self.unit)

    def describe(self) -> str:
        """The interval, e.g. ``(0, 50]``; ``finite`` without bounds."""
        if self.low is None and self.high is None:
            return "finite"
        low = "(-inf" if self.low is None else "(["[not self.low_open] + _documented(self.low)
        high = "inf)" if self.high is None else _documented(self.high) + ")]"[not self.high_open]
        return f"{low}, {high}"

    def breaking(self, owner: Any = None) -> tuple[Any, ...]:
        """NaN, text, and a value just past each bound."""
        values: list[Any] = [math.nan, "1"]
        low, high = _limit(self.low, owner), _limit(self.high, owner)
        if low is not None:
            values.append(low if self.low_open else low - max(1.0, abs(low)) * 1e-3)
        if high is not None:
            values.append(high if self.high_open else high + max(1.0, abs(high)) * 1e-3)
        return tuple(values)


@dataclass(frozen=True, slots=True)
class Whole(Rule):
    """A whole number (a count of people, lanes or seats).

    Parameters
    ----------
    minimum : int, optional
        Inclusive lower bound.
    maximum : int, Bound or None, optional
        Inclusive upper bound; never above :data:`~escs._validation.MAX_COUNT`.
    integral : bool, optional
        Only an integer type: a whole float (``2.0``) is refused too.
    people : bool, optional
        The field counts people (the message says so for a wrong kind).
    optional : bool, optional
        None is accepted too.

    Examples
    --------
    >>> Whole(1, 100).check("lanes", 0)
    Traceback (most recent call last):
    ...
    escs.InputError: Invalid lanes 0: must be a whole number in 1..100.
    """

    minimum: int = 0
    maximum: int | Bound | None = None
    integral: bool = False
    people: bool = True
    optional: bool = False

    def check(self, field: str, value: Any, owner: Any = None) -> None:
        """Raise unless ``value`` is a whole number within the bounds."""
        if value is None and self.optional:
            return
        if not self.people and (
            isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real)
        ):
            raise InputError.of(field, value, f"must be a whole number >= {self.minimum}")
        if self.integral and not isinstance(value, numbers.Integral | np.integer):
            raise InputError.of(field, value, f"must be a whole number >= {self.minimum}")
        if isinstance(value, list | tuple | dict | set | np.ndarray):  # one count, not an array
            raise InputError.of(field, value, "must be a whole number of people")
        high = _limit(self.maximum, owner)
        if (
            type(value) is int
            and self.minimum <= value <= MAX_COUNT
            and (high is None or value <= high)
        ):
            return  # the common case, without arrays
        top = MAX_COUNT if high is None else int(high)
        if type(value) is int and not self.people and value > top:  # however large
            raise InputError.of(field, value, f"must be a whole number in {self.minimum}..{top}")
        check_count(
            field, value, minimum=self.minimum, maximum=None if high is None else int(high)
        )

    def describe(self) -> str:
        """``whole``, with the bounds."""
        if self.maximum is None:
            return f"whole, >= {self.minimum}"
        return f"whole, {self.minimum}..{_documented(self.maximum)}"

    def breaking(self, owner: Any = None) -> tuple[Any, ...]:
        """A fraction, a number below, a number above, text."""
        high = _limit(self.maximum, owner)
        above = MAX_COUNT + 1 if high is None else int(high) + 1
        return (self.minimum + 0.5, self.minimum - 1, above, "2")


@dataclass(frozen=True, slots=True)
class Options(Rule):
    """One of a few names.

    Examples
    --------
    >>> Options(("fuzzy", "risk")).check("severity", "harm")
    Traceback (most recent call last):
    ...
    escs.InputError: Invalid severity 'harm': must be one of fuzzy, risk.
    """

    names: tuple[str, ...]

    def check(self, field: str, value: Any, owner: Any = None) -> None:
        """Raise unless ``value`` is one of the names."""
        check_choice(field, value, self.names)

    def describe(self) -> str:
        """``one of`` the names."""
        return "one of " + ", ".join(f"`{name}`" for name in self.names)

    def breaking(self, owner: Any = None) -> tuple[Any, ...]:
        """A name not among them, and a number."""
        return ("-".join(self.names) + "?", 1)


@dataclass(frozen=True, slots=True)
class Text(Rule):
    """A text from a file: a name or a label, at most 256 characters."""

    optional: bool = False

    def check(self, field: str, value: Any, owner: Any = None) -> None:
        """Raise unless ``value`` is a short enough text."""
        if value is None and self.optional:
            return
        check_text(field, value)

    def describe(self) -> str:
        """``text``, with its limit."""
        return "text of at most 256 characters"

    def breaking(self, owner: Any = None) -> tuple[Any, ...]:
        """A number and a text too long."""
        return (1.5, "x" * 257)


@dataclass(frozen=True, slots=True)
class Instance(Rule):
    """An instance of one class (a nested parameter object).

    Examples
    --------
    >>> Instance(float, "float").check("lane_width", "wide")
    Traceback (most recent call last):
    ...
    escs.InputError: Invalid lane_width 'wide': must be a float instance.
    """

    kind: type
    name: str
    optional: bool = False

    def check(self, field: str, value: Any, owner: Any = None) -> None:
        """Raise unless ``value`` is an instance of the class."""
        if value is None and self.optional:
            return
        if not isinstance(value, self.kind):
            alternative = " or None" if self.optional else ""
            raise InputError.of(field, value, f"must be a {self.name} instance{alternative}")

    def describe(self) -> str:
        """``a ... instance``."""
        return f"a `{self.name}`"

    def breaking(self, owner: Any = None) -> tuple[Any, ...]:
        """A text, never an instance."""
        return ("?",)


@dataclass(frozen=True, slots=True)
class Satisfies(Rule):
    """A rule held by a check of its own (arrays, a tolerance).

    Parameters
    ----------
    check_value : callable
        ``check_value(field, value)``; raises :class:`~escs.InputError`.
    text : str
        The rule, for the documentation.
    bad : tuple
        Values that break it, for the generated tests.
    unit : str, optional
        Its unit.
    """

    check_value: Callable[[str, Any], Any]
    text: str
    bad: tuple[Any, ...]
    unit: str = ""
    optional: bool = False

    def check(self, field: str, value: Any, owner: Any = None) -> None:
        """Raise unless ``check_value`` accepts ``value``."""
        if value is None and self.optional:
            return
        try:
            self.check_value(field, value)
        except InputError as error:  # a check of another field's name: this field's
            if error.field is None or error.field.startswith(field) or error.rule is None:
                raise
            raise error.renamed(field) from None

    def describe(self) -> str:
        """The text given."""
        return self.text

    def breaking(self, owner: Any = None) -> tuple[Any, ...]:
        """The values given."""
        return self.bad


def _big(value: float) -> str:
    """A bound as a message states it: ``10,000,000``, not ``1e+07``."""
    return f"{value:,.0f}" if float(value).is_integer() and abs(value) >= 1e5 else f"{value:g}"


@dataclass(frozen=True, slots=True)
class PerSample(Rule):
    """Every sample of an array within closed bounds.

    The message names the first sample that breaks it, by its index.

    Examples
    --------
    >>> PerSample(0, 100, unit="m/s").check("velocity", [10.0, 120.0])
    Traceback (most recent call last):
    ...
    escs.InputError: Invalid velocity[1] 120.0: must be within [0, 100] [m/s].
    """

    low: float
    high: float
    unit: str = ""
    optional: bool = False

    def check(self, field: str, value: Any, owner: Any = None) -> None:
        """Raise at the first sample not finite or outside the bounds."""
        if value is None and self.optional:
            return
        array = np.asarray(value, dtype=np.float64)
        bad = ~np.isfinite(array) | (array < self.low) | (array > self.high)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            rule = f"must be within {self._interval()}"
            raise InputError.of(f"{field}[{k}]", float(array[k]), rule, self.unit)

    def _interval(self) -> str:
        return f"[{_big(self.low)}, {_big(self.high)}]"

    def describe(self) -> str:
        """Every sample in the closed interval."""
        return f"every sample in {self._interval()}"

    def breaking(self, owner: Any = None) -> tuple[Any, ...]:
        """Two samples past each bound, and two not finite."""
        below = self.low - max(1.0, abs(self.low)) * 1e-3
        above = self.high + max(1.0, abs(self.high)) * 1e-3
        return tuple([v, v] for v in (below, above, math.nan))


@dataclass(frozen=True, slots=True)
class Size(Rule):
    """A size that bounds memory or time, up to a limit.

    Examples
    --------
    >>> Size(2_000_000, "rows").check("chunk_size", 3_000_000)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    escs.InputError: Invalid chunk_size 3,000,000: must be <= 2,000,000 rows (the documented...
    """

    limit: int
    what: str
    minimum: int = 1

    def check(self, field: str, value: Any, owner: Any = None) -> None:
        """Raise unless ``value`` is whole, within ``minimum..limit``."""
        check_limit(field, value, self.limit, minimum=self.minimum, what=self.what)

    def describe(self) -> str:
        """The range, with what it counts."""
        return f"whole, {self.minimum}..{self.limit:,} {self.what}"

    def breaking(self, owner: Any = None) -> tuple[Any, ...]:
        """One past each end, and a fraction."""
        return (self.minimum - 1, self.limit + 1, self.minimum + 0.5)


@dataclass(frozen=True, slots=True)
class Each(Rule):
    """Distinct values, each keeping one rule (a grid's axis).

    Its length is checked before its values: at least 1, at most
    ``most``.

    Examples
    --------
    >>> Each(Real(0, unit="m"), 100).check("distance", (10.0, -1.0))
    Traceback (most recent call last):
    ...
    escs.InputError: Invalid distance -1.0: must be finite and > 0 [m].
    """

    rule: Rule
    most: int

    @property
    def unit(self) -> str:  # type: ignore[override]
        """The unit of every value."""
        return self.rule.unit

    def check_size(self, field: str, value: Any) -> None:
        """Raise unless ``value`` is a tuple of 1 to ``most`` values."""
        if not isinstance(value, tuple):
            raise InputError.of(field, value, "must be a tuple")
        check_limit(f"len({field})", len(value), self.most, what="values per axis")

    def check(self, field: str, value: Any, owner: Any = None) -> None:
        """Raise unless ``value`` is such a tuple."""
        self.check_size(field, value)
        for item in value:
            self.rule.check(field, item, owner)
        if len(set(value)) != len(value):
            raise InputError.of(field, value, "values must be distinct")

    def describe(self) -> str:
        """``1 to most distinct values, each ...``."""
        return f"1 to {self.most:,} distinct values, each {self.rule.describe()}"

    def breaking(self, owner: Any = None) -> tuple[Any, ...]:
        """Empty, a list, and each value that breaks the rule."""
        return ((), [1.0], *((bad,) for bad in self.rule.breaking(owner)))


Rules: TypeAlias = Mapping[str, Rule | tuple[Rule, ...]]
"""A class's table: each field's rule, or rules checked in order."""


def _each(rules: Rule | tuple[Rule, ...]) -> tuple[Rule, ...]:
    return rules if isinstance(rules, tuple) else (rules,)


def check_fields(owner: Any, names: Iterable[str] | None = None, *, prefix: str = "") -> None:
    """Check the fields of ``owner`` against its class's ``RULES``.

    Parameters
    ----------
    owner : object
        A dataclass instance whose class has a ``RULES`` table.
    names : iterable of str, optional
        Only these fields, in this order (the others are checked where a
        rule needs more than one field).
    prefix : str, optional
        Put before each field's name in messages (``candidates[3].trajectory.``).

    Raises
    ------
    InputError
        At the first field that breaks its rule, naming the field, the
        value and the rule.
    """
    table: Rules = type(owner).RULES
    for name in table if names is None else names:
        value = getattr(owner, name)
        for rule in _each(table[name]):
            rule.check(prefix + name, value, owner)


def check_field(kind: type, name: str, value: Any) -> None:
    """Check one value against a field's rules, without an object.

    The rules that need the object's other fields (a :class:`Bound`) are
    left to its construction: a reader checks a key where it reads it.

    Examples
    --------
    >>> from escs.parameters import Vehicle
    >>> check_field(Vehicle, "width", 0.0)
    Traceback (most recent call last):
    ...
    escs.InputError: Invalid width 0.0: must be finite and > 0 and <= 50 [m].
    """
    for rule in _each(kind.RULES[name]):  # type: ignore[attr-defined]
        rule.check(name, value)


def _default(value: Any) -> str:
    """A default as the reference table shows it."""
    if is_dataclass(value) and not isinstance(value, type):
        made = f"`{type(value).__name__}()`"
        try:
            return made if value == type(value)() else "the paper's"
        except TypeError:  # a class without defaults: the paper's values
            return "the paper's"
    if isinstance(value, tuple):
        return ", ".join(_default(v) for v in value)
    if isinstance(value, str):
        return f"`{value!r}`"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def rows(kind: type) -> list[tuple[str, str, str, str]]:
    """The reference table of one class: field, rule, unit, default."""
    table: Rules = kind.RULES  # type: ignore[attr-defined]
    defaults = {f.name: f for f in fields(kind)}
    out = []
    for name, rules in table.items():
        each = _each(rules)
        optional = any(r.optional for r in each)
        rule = "; ".join(r.describe() for r in each) + ("; or none" if optional else "")
        unit = next((r.unit for r in each if r.unit), "")
        given = defaults[name]
        if given.default is not MISSING:
            default = "none" if given.default is None else _default(given.default)
        elif given.default_factory is not MISSING:
            default = _default(given.default_factory())
        else:
            default = "required"
        out.append((name, rule, unit, default))
    return out


def markdown(kinds: Iterable[type]) -> str:
    """The reference tables of ``kinds``, as Markdown.

    One table per class, every field with a rule: what the field must be,
    its unit and its default.  docs/limits.md holds this text, and a test
    keeps it equal to what this writes.
    """
    parts = []
    for kind in kinds:
        parts.append(f"**`{kind.__module__}.{kind.__qualname__}`**\n")
        parts.append("| field | must be | unit | default |")
        parts.append("|---|---|---|---|")
        for name, rule, unit, default in rows(kind):
            parts.append(f"| `{name}` | {rule} | {unit} | {default} |")
        parts.append("")
    return "\n".join(parts)
