"""The loops compiled without reference counts, and what they may call."""

import builtins
import dis
import inspect
import math

import numba
import numpy as np
import pytest

from escs.kernel import boxes, contact
from escs.kernel import formulas as f
from escs.kernel.compiled import _NO_REFERENCE_COUNTS

UNCOUNTED = (contact._search_pairs, boxes._box_pairs)


def _calls(function):
    """What ``function``'s code reads from its globals, module attributes resolved."""
    instructions = list(dis.get_instructions(function))
    for k, instruction in enumerate(instructions):
        if instruction.opname != "LOAD_GLOBAL":
            continue
        name = instruction.argval
        value = function.__globals__.get(name, getattr(builtins, name, None))
        following = instructions[k + 1] if k + 1 < len(instructions) else None
        if (
            inspect.ismodule(value)
            and following
            and following.opname in ("LOAD_ATTR", "LOAD_METHOD")
        ):
            name, value = f"{name}.{following.argval}", getattr(value, following.argval)
        yield name, value


def _reached(function, seen):
    """Every function Numba compiles into ``function``, through the helpers it inlines."""
    for name, value in _calls(function):
        if isinstance(value, numba.core.registry.CPUDispatcher):
            if value.targetoptions.get("_nrt") is True or not _NO_REFERENCE_COUNTS:
                continue  # compiled on its own, counted whoever calls it first (counted)
            assert value.targetoptions.get("inline") == "always", (
                f"{function.__qualname__} calls {name}, which Numba compiles on its own: it "
                "would inherit the caller's lack of reference counts (make it counted)"
            )
            if value.py_func not in seen:
                seen.add(value.py_func)
                _reached(value.py_func, seen)
        elif callable(value) and not isinstance(value, type):
            # Only the kernel's scalar formulas and the math and built-in functions.
            assert (
                value in f.JITABLE
                or value in vars(math).values()
                or value in vars(builtins).values()
            ), f"{function.__qualname__} calls {name}"
    return seen


def test_the_uncounted_loops_call_only_what_numba_inlines_into_them():
    # Numba compiles a callee first reached from a loop without reference counts without
    # them too, and keeps that version for every caller: a callee that returned one of its
    # arrays would then hand it on uncounted. So these loops call no callee of their own.
    for loop in UNCOUNTED:
        _reached(loop.py_func, set())


def test_the_uncounted_loops_return_nothing():
    # An array handed back uncounted would outlive the arrays it views.
    for loop in UNCOUNTED:
        assert inspect.signature(loop.py_func).return_annotation in (None, "None")
        instructions = list(dis.get_instructions(loop.py_func))
        for k, instruction in enumerate(instructions):
            if instruction.opname == "RETURN_VALUE":
                before = instructions[k - 1]
                assert (before.opname, before.argval) == ("LOAD_CONST", None), loop.__name__
            assert instruction.opname != "RETURN_CONST" or instruction.argval is None


@pytest.mark.skipif(not _NO_REFERENCE_COUNTS, reason="this Numba counts every loop")
def test_numba_refuses_an_uncounted_loop_that_allocates():
    def allocates(n):
        return np.empty(n)

    with pytest.raises(numba.core.errors.NumbaError):
        numba.njit(**_NO_REFERENCE_COUNTS)(allocates)(3)
