"""Decisions: one explained, many at once, and the policies.

:mod:`~escs.decision.pipeline` (scenario to explained decision),
:mod:`~escs.decision.batch` (millions of scenarios) and
:mod:`~escs.decision.policies` (the ethical policies).
"""
