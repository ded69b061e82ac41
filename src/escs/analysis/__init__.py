"""Studies built on decisions: the paper's, robustness, sweeps.

:mod:`~escs.analysis.study` (Tables 8-11), :mod:`~escs.analysis.robustness`,
:mod:`~escs.analysis.sweep` (large grids on disk),
:mod:`~escs.analysis.crashtest` (stiffness from crash tests),
:mod:`~escs.analysis.reproduction` (every printed value against the model)
and :mod:`~escs.analysis.bench` (speed against references).
"""
