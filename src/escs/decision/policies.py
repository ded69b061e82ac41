"""Ethical decision policies behind one small interface.

Implements §4.4 of [1]_: Algorithm 1 (deontological: never leave the
intended course) and Algorithm 2 (utilitarian: the lowest common utility
cost).  A policy is anything callable on a sequence of options that returns
the index of the chosen one, or a :class:`Choice` with its reason::

    def cautious(options):
        return min(range(len(options)), key=lambda i: options[i].people)

Each option exposes at least ``name``, ``steering_angle`` [rad], ``people``
and ``cost``; an option that is not a constant steering angle (a planner's
trajectory) has ``steering_angle`` None and says how far it departs from
braking straight on as ``intervention`` [rad].  Built-in policies are looked up by name with
:func:`resolve_policy`; unknown names raise and list the valid ones.

Ties keep the vehicle on course (fact 9): a steering intervention needs a
strict gain.  Ties go to the smallest intervention: ``intervention`` where
an option has one, else ``|steering_angle|``.  Given a single option, each
built-in policy chooses it and its reason says it was the only one.

References
----------
.. [1] J. E. Pickering and K. J. Burnham, "Predicting Autonomous Vehicle
   Collision Injury Severity Levels for Ethical Decision Making and Path
   Planning".

Examples
--------
>>> from escs.decision.policies import OptionView, choose
>>> options = [OptionView("barrier", 0.0, 2, 834.2), OptionView("pedestrians", 0.15, 2, 476.4)]
>>> choice = choose("utilitarian", options)
>>> options[choice.index].name
'pedestrians'
>>> choose("deontological", options).index
0
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any, Protocol, TypeAlias, runtime_checkable

import numpy as np
import numpy.typing as npt

from escs._rules import Satisfies
from escs._validation import InputError, shown
from escs.kernel.formulas import (
    TIE_RTOL,
    maximin_prefers,
    per_person,
    tie_limit,
    utilitarian_choice,
)

__all__ = [
    "ENTRY_POINT_GROUP",
    "POLICIES",
    "Choice",
    "Deontological",
    "Maximin",
    "OptionLike",
    "OptionView",
    "Policy",
    "PolicyLike",
    "Utilitarian",
    "VectorisedPolicy",
    "available_policies",
    "choose",
    "intervention",
    "is_vectorised",
    "policy_name",
    "resolve_policy",
    "utilitarian_index",
    "vectorised_policies",
]


@runtime_checkable
class OptionLike(Protocol):
    """What a policy may read of an option."""

    @property
    def name(self) -> str:
        """Short name of the option, e.g. ``"barrier"``."""
        ...

    @property
    def steering_angle(self) -> float | None:
        """Steering angle of the option's path; 0 is on course [rad]."""
        ...

    @property
    def people(self) -> int:
        """Number of people at risk on this option."""
        ...

    @property
    def cost(self) -> float:
        """Common utility cost of this option."""
        ...


@dataclass(frozen=True, slots=True)
class OptionView:
    """Minimal option, for calling policies directly.

    Parameters
    ----------
    name : str
        Option name.
    steering_angle : float
        Steering angle [rad].
    people : int
        People at risk.
    cost : float
        Common utility cost.
    """

    name: str
    steering_angle: float
    people: int
    cost: float


@dataclass(frozen=True, slots=True)
class Choice:
    """A policy's choice and the reason for it.

    Parameters
    ----------
    index : int
        Index of the chosen option.
    reason : str
        One sentence saying why.
    """

    index: int
    reason: str


@runtime_checkable
class VectorisedPolicy(Protocol):
    """A policy with a vectorised form for two options (sweeps).

    ``steers`` takes the costs and people of staying on course and of
    steering at ``steering_angle`` (arrays, broadcast) and returns 1 where
    the policy steers, 0 where it stays: the same choice as calling it on
    the two options, element by element.
    """

    def steers(
        self,
        cost_stay: npt.ArrayLike,
        people_stay: npt.ArrayLike,
        cost_steer: npt.ArrayLike,
        people_steer: npt.ArrayLike,
        steering_angle: float,
    ) -> npt.NDArray[np.int8]:
        """Where the policy steers (1) rather than stays (0)."""
        ...


class Policy(Protocol):
    """A decision policy: options in, chosen index out."""

    def __call__(self, options: Sequence[OptionLike], /) -> Choice | int:
        """Choose one of ``options``."""
        ...


PolicyLike: TypeAlias = str | Policy | Callable[[Sequence[OptionLike]], "Choice | int"]


def intervention(option: OptionLike) -> float:
    """How far an option departs from its course [rad].

    Its ``intervention`` attribute where it has one, else the absolute
    steering angle.

    Examples
    --------
    >>> intervention(OptionView("a", -0.15, 1, 0.0))
    0.15
    """
    value = getattr(option, "intervention", None)
    if value is not None:
        return float(value)
    angle = option.steering_angle
    if angle is None:
        raise InputError(
            f"Invalid option {shown(option.name)}: has neither a steering angle nor an "
            "intervention."
        )
    return abs(angle)


class _Read:
    """One value of each option, read from it whenever asked for."""

    def __init__(self, options: Sequence[OptionLike], read: Callable[[Any], float]) -> None:
        self._options, self._read = options, read

    def __len__(self) -> int:
        return len(self._options)

    def __getitem__(self, k: int) -> float:
        return self._read(self._options[k])


class _OptionRows(Sequence[OptionLike]):
    """Options held as columns, each option made when read.

    What a planner hands the built-in policies: they read the columns of
    costs, worst-off and interventions whole, and make only the options
    they name.  ``make(k)`` builds option ``k``; every column holds what
    the option's attribute (and :func:`intervention`) gives.
    """

    __slots__ = ("_make", "cost", "intervention", "worst_off")

    def __init__(
        self,
        make: Callable[[int], OptionLike],
        cost: Sequence[float],
        worst_off: Sequence[float],
        intervention: Sequence[float],
    ) -> None:
        self._make = make
        self.cost, self.worst_off, self.intervention = cost, worst_off, intervention

    def __len__(self) -> int:
        return len(self.cost)

    def __getitem__(self, k: Any) -> Any:
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        return self._make(range(len(self))[k])  # IndexError, and negative indices, as a list's


def _costs(options: Sequence[OptionLike]) -> Sequence[float] | _Read:
    """Each option's cost, read when asked for."""
    return options.cost if isinstance(options, _OptionRows) else _Read(options, _cost)


def _cost(option: OptionLike) -> float:
    return option.cost


def _interventions(options: Sequence[OptionLike]) -> Sequence[float] | _Read:
    """Each option's :func:`intervention`, read when asked for."""
    return (
        options.intervention if isinstance(options, _OptionRows) else _Read(options, intervention)
    )


def _on_course(options: Sequence[OptionLike], among: Sequence[int]) -> int:
    """Index in ``among`` with the smallest intervention."""
    interventions = _interventions(options)
    return min(among, key=lambda i: (interventions[i], i))


def _course(option: OptionLike) -> str:
    """``steering 0.15 rad``, or a trajectory's intervention."""
    if option.steering_angle is None:
        return f"intervention {intervention(option):.4g} rad"
    return f"steering {option.steering_angle:g} rad"


def _fmt(value: float) -> str:
    return f"{value:.4g}" if abs(value) < 1e4 else f"{value:.0f}"


class Deontological:
    """Algorithm 1: keep the intended course whatever the outcome.

    Chooses the option with the smallest absolute steering angle (the
    smallest :func:`intervention`).

    Examples
    --------
    >>> Deontological()([OptionView("a", 0.15, 1, 0.0), OptionView("b", 0.0, 1, 9.0)]).index
    1
    """

    name = "deontological"

    def __call__(self, options: Sequence[OptionLike], /) -> Choice:
        """Choose the on-course option."""
        index = _on_course(options, range(len(options)))
        if len(options) == 1:
            return Choice(
                index,
                f"deontological: {options[index].name} is the only option "
                f"({_course(options[index])})",
            )
        return Choice(
            index,
            f"deontological: stays on course ({options[index].name}, "
            f"{_course(options[index])}) whatever the costs",
        )

    def steers(
        self,
        cost_stay: npt.ArrayLike,
        people_stay: npt.ArrayLike,
        cost_steer: npt.ArrayLike,
        people_steer: npt.ArrayLike,
        steering_angle: float,
    ) -> npt.NDArray[np.int8]:
        """Vectorised for two options: never steer (0 everywhere)."""
        return np.zeros(np.broadcast_shapes(*map(np.shape, (cost_stay, cost_steer))), np.int8)


class Utilitarian:
    """Algorithm 2: the option with the lowest common utility cost.

    Ties (costs equal to within ``rtol``) go to the option with the smallest
    absolute steering angle: no intervention without a strict gain.

    Parameters
    ----------
    rtol : float, optional
        Relative tolerance under which two costs count as equal.

    Examples
    --------
    >>> Utilitarian()([OptionView("a", 0.0, 0, 0.0), OptionView("b", 0.15, 0, 0.0)]).index
    0
    """

    name = "utilitarian"

    def __init__(self, *, rtol: float = TIE_RTOL) -> None:
        if not (math.isfinite(rtol) and rtol >= 0):
            raise InputError(f"Invalid rtol {shown(rtol)}: must be finite and >= 0.")
        self.rtol = rtol

    def __call__(self, options: Sequence[OptionLike], /) -> Choice:
        """Choose the cheapest option."""
        costs = options.cost if isinstance(options, _OptionRows) else [o.cost for o in options]
        lowest = min(costs)
        limit = tie_limit(lowest, self.rtol)
        tied = [i for i, cost in enumerate(costs) if cost <= limit]
        index = utilitarian_choice(costs, _interventions(options), self.rtol)
        rest = [k for k in range(len(costs)) if k != index]  # in order: min keeps the first
        others = [options[k] for k in rest] if len(rest) <= 2 else []
        chosen = options[index]
        if not rest:
            reason = f"utilitarian: {chosen.name} is the only option (cost {_fmt(chosen.cost)})"
        elif len(tied) > 1:
            least = "steering angle" if chosen.steering_angle is not None else "intervention"
            reason = (
                f"utilitarian: tie at cost {_fmt(lowest)}; keeps the smallest {least} "
                f"({chosen.name})"
            )
        elif others:
            comparison = ", ".join(f"{o.name} {_fmt(o.cost)}" for o in others)
            reason = (
                f"utilitarian: {chosen.name} has the lowest cost ({_fmt(chosen.cost)} "
                f"< {comparison})"
            )
        else:
            runner_up = options[min(rest, key=costs.__getitem__)]
            reason = (
                f"utilitarian: {chosen.name} has the lowest cost of {len(options)} "
                f"({_fmt(chosen.cost)}; next {runner_up.name} {_fmt(runner_up.cost)})"
            )
        return Choice(index, reason)

    def steers(
        self,
        cost_stay: npt.ArrayLike,
        people_stay: npt.ArrayLike,
        cost_steer: npt.ArrayLike,
        people_steer: npt.ArrayLike,
        steering_angle: float,
    ) -> npt.NDArray[np.int8]:
        """Vectorised: 1 where steering is strictly cheaper.

        The staying option, on course, keeps a tie (:func:`utilitarian_index`).
        """
        costs = np.stack(np.broadcast_arrays(cost_stay, cost_steer), axis=-1)
        turns = np.array([0.0, abs(float(steering_angle))])
        return utilitarian_index(costs, turns, rtol=self.rtol).astype(np.int8)

    def __repr__(self) -> str:
        return f"Utilitarian(rtol={self.rtol!r})"


def utilitarian_index(
    costs: npt.ArrayLike,
    steering_angles: npt.ArrayLike,
    *,
    rtol: float = TIE_RTOL,
) -> npt.NDArray[np.intp]:
    """Vectorised Algorithm 2: the cheapest option's index.

    Parameters
    ----------
    costs : array_like, shape (..., k)
        Cost of each of ``k`` options, for any number of scenarios.
    steering_angles : array_like, shape (k,) or broadcastable to ``costs``
        Steering angle of each option [rad].
    rtol : float, optional
        Relative tolerance under which two costs count as equal.

    Returns
    -------
    numpy.ndarray of int
        Index of the chosen option, shape ``costs.shape[:-1]``.

    Notes
    -----
    The same rule as :class:`Utilitarian`, for arrays: among the options
    whose cost is within ``rtol * max(|lowest|, 1)`` of the lowest, the one
    with the smallest absolute steering angle (then the first).

    Examples
    --------
    >>> utilitarian_index([[834.2, 476.4], [2.0, 2.0]], [0.0, 0.15]).tolist()
    [1, 0]
    """
    from escs.kernel.batch import utilitarian_arrays

    c = np.asarray(costs, dtype=np.float64)
    if c.ndim == 0 or c.shape[-1] == 0:
        raise InputError(f"Invalid costs {shown(costs)}: must hold at least one option.")
    angle = np.broadcast_to(np.abs(np.asarray(steering_angles, dtype=np.float64)), c.shape)
    flat_costs = np.ascontiguousarray(c).reshape(-1, c.shape[-1])
    flat_angles = np.ascontiguousarray(angle).reshape(-1, c.shape[-1])
    chosen = np.empty(flat_costs.shape[0], dtype=np.intp)
    utilitarian_arrays(flat_costs, flat_angles, float(rtol), chosen)
    return chosen.reshape(c.shape[:-1])


def _worst_off(option: OptionLike) -> float:
    value = getattr(option, "worst_off", None)
    if value is not None:
        return float(value)
    return per_person(option.cost, option.people)


class Maximin:
    """Rawls's maximin: the option whose worst-off person fares best.

    The worst-off person's severity is the option's ``worst_off`` attribute
    when it has one (the per-person cost, or the individual fatality
    probability under the risk model), else ``cost / people``.  Ties go to
    the lower total cost, then to the smallest absolute steering angle.

    Examples
    --------
    >>> options = [OptionView("a", 0.0, 1, 300.0), OptionView("b", 0.1, 4, 400.0)]
    >>> Maximin()(options).index  # 100 per person beats 300 for one
    1
    """

    name = "maximin"

    def __call__(self, options: Sequence[OptionLike], /) -> Choice:
        """Choose the option with the least-bad worst outcome."""
        worst = (
            options.worst_off if isinstance(options, _OptionRows) else _Read(options, _worst_off)
        )
        costs, interventions = _costs(options), _interventions(options)
        index = 0
        for i in range(1, len(options)):
            if maximin_prefers(
                worst[i], costs[i], interventions[i], worst[index], costs[index],
                interventions[index],
            ):  # fmt: skip
                index = i
        chosen = options[index]
        if len(options) == 1:
            return Choice(
                index,
                f"maximin: {chosen.name} is the only option ({_fmt(worst[index])} per person)",
            )
        return Choice(
            index,
            f"maximin: {chosen.name} has the least-bad worst-off person "
            f"({_fmt(worst[index])} per person)",
        )

    def steers(
        self,
        cost_stay: npt.ArrayLike,
        people_stay: npt.ArrayLike,
        cost_steer: npt.ArrayLike,
        people_steer: npt.ArrayLike,
        steering_angle: float,
    ) -> npt.NDArray[np.int8]:
        """Vectorised: 1 where steering's worst-off fares better."""
        from escs.kernel.batch import maximin_arrays
        from escs.kernel.compiled import elementwise

        inputs = (
            np.asarray(cost_stay, dtype=np.float64),
            np.asarray(people_stay, dtype=np.int64),
            np.asarray(cost_steer, dtype=np.float64),
            np.asarray(people_steer, dtype=np.int64),
        )
        (steer,) = elementwise(maximin_arrays, inputs, (float(steering_angle),), (np.int8,))
        return steer


ENTRY_POINT_GROUP = "escs.policies"
"""Entry-point group under which installed packages register policies."""

POLICIES: dict[str, Callable[[], Policy]] = {
    "deontological": Deontological,
    "maximin": Maximin,
    "utilitarian": Utilitarian,
}
"""Built-in policies by name; each value makes a fresh policy."""


def _installed_policies() -> dict[str, Any]:
    """Policies that installed packages register."""
    found: dict[str, Any] = {}
    for entry in entry_points(group=ENTRY_POINT_GROUP):
        if entry.name not in POLICIES:
            found[entry.name] = entry
    return found


def available_policies() -> list[str]:
    """Names of the built-in and installed policies.

    Examples
    --------
    >>> {"deontological", "maximin", "utilitarian"} <= set(available_policies())
    True
    """
    return sorted({*POLICIES, *_installed_policies()})


def vectorised_policies() -> list[str]:
    """Names of the policies with a vectorised form.

    The built-in ones and those installed packages register, as sweeps
    accept them.

    Examples
    --------
    >>> vectorised_policies()[:3]
    ['deontological', 'maximin', 'utilitarian']
    """
    return [name for name in available_policies() if is_vectorised(name)]


def is_vectorised(policy: PolicyLike) -> bool:
    """Whether a policy has a vectorised form (False if unloadable)."""
    try:
        return isinstance(resolve_policy(policy), VectorisedPolicy)
    except InputError:
        return False


def resolve_policy(policy: PolicyLike) -> Policy:
    """Return a policy from a name or a callable.

    Parameters
    ----------
    policy : str or callable
        A built-in name (see :data:`POLICIES`) or a callable policy.

    Returns
    -------
    Policy
        The callable policy.

    Raises
    ------
    ValueError
        If a name is unknown; the message lists the valid names.
    TypeError
        If ``policy`` is neither a string nor callable.

    Examples
    --------
    >>> resolve_policy("utilitarian")
    Utilitarian(rtol=1e-12)
    """
    if isinstance(policy, str):
        if policy in POLICIES:
            return POLICIES[policy]()
        installed = _installed_policies()
        if policy not in installed:
            rule = f"must be one of {', '.join(available_policies())}"
            raise InputError.of("policy", policy, rule)
        try:
            loaded = installed[policy].load()
            made = loaded() if isinstance(loaded, type) else loaded
        except Exception as error:  # an installed package's fault, named in one line
            reason = " ".join(str(error).split())[:120] or type(error).__name__
            rule = (
                f"its entry point {installed[policy].value} cannot be loaded "
                f"({type(error).__name__}: {reason})"
            )
            raise InputError.of("policy", policy, rule) from None
        if not callable(made):
            rule = f"the entry point gives {shown(made)}, not a callable"
            raise InputError.of("policy", policy, rule)
        return made  # type: ignore[no-any-return]
    if callable(policy):
        return policy
    raise InputError.of("policy", policy, "must be a policy name or a callable")


POLICY_RULE = Satisfies(
    lambda field, value: resolve_policy(value),
    "a policy's name (`escs policies`) or a callable",
    bad=("nobody", 1.5),
)
"""The rule of a ``policy`` field: a name that resolves, or a callable."""


def policy_name(policy: PolicyLike) -> str:
    """Name of a policy: its ``name``, function name or repr.

    Examples
    --------
    >>> policy_name("deontological")
    'deontological'
    """
    if isinstance(policy, str):
        resolve_policy(policy)
        return policy
    name = getattr(policy, "name", None) or getattr(policy, "__name__", None)
    return str(name) if name else repr(policy)


def choose(policy: PolicyLike, options: Sequence[OptionLike]) -> Choice:
    """Apply a policy to options and check what it returns.

    Parameters
    ----------
    policy : str or callable
        Policy name or callable.
    options : sequence of OptionLike
        At least one option, each with a finite cost.

    Returns
    -------
    Choice
        The chosen index and the reason.

    Raises
    ------
    ValueError
        If there are no options, a cost is not finite, or the policy returns
        an index out of range.
    TypeError
        If the policy returns neither an int nor a :class:`Choice`.
    """
    if len(options) == 0:
        raise InputError("Invalid options []: must hold at least one option.")
    if isinstance(options, _OptionRows):  # a plan's: the column at once
        bad = next((k for k, cost in enumerate(options.cost) if not math.isfinite(cost)), None)
        if bad is not None:
            raise InputError(
                f"Invalid cost {shown(options.cost[bad])} of {options[bad].name}: must be finite."
            )
    else:
        for option in options:
            if not math.isfinite(option.cost):
                raise InputError(
                    f"Invalid cost {shown(option.cost)} of {option.name}: must be finite."
                )
    resolved = resolve_policy(policy)
    result = resolved(options)
    if isinstance(result, Choice):
        choice = result
    elif isinstance(result, int | np.integer) and not isinstance(result, bool | np.bool_):
        result = int(result)
        choice = Choice(
            result,
            f"{policy_name(policy)}: chose {options[result].name}"
            if 0 <= result < len(options)
            else "",
        )
    else:
        raise InputError(
            f"Invalid policy result {shown(result)}: must be an option index (int) or a Choice."
        )
    if not 0 <= choice.index < len(options):
        raise InputError(
            f"Invalid policy result {shown(choice.index)}: must be an index in "
            f"0..{len(options) - 1}."
        )
    return choice
