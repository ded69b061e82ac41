"""The model, stage by stage, for arrays (NumPy in, NumPy out).

:mod:`~escs.model.dynamics` (bicycle model and emergency braking),
:mod:`~escs.model.crash` (lumped-parameter barrier crash),
:mod:`~escs.model.severity` (fuzzy memberships), :mod:`~escs.model.cost`
(common utility cost) and :mod:`~escs.model.risk` (fatality risk curves).
Each validates its inputs and calls the kernel.
"""
