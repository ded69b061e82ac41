"""The model's formulas and constants, each written once.

:mod:`escs.kernel.formulas` holds them as scalar Python (interpreted for one
explained decision); :mod:`escs.kernel.compiled` compiles them with Numba
into the loops that the array functions, the planner and the batch evaluator
run.  Internal: the public API is :mod:`escs`.
"""
