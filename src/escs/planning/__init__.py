"""Planning among many paths: contacts, scenario files, planner.

:mod:`~escs.planning.geometry` (exact first contact),
:mod:`~escs.planning.planner` (candidates, costs and the choice) and
:mod:`~escs.planning.scenario_file` (TOML scenarios).
"""
