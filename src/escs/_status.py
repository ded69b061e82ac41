"""What the command line says on Ctrl-C (light: imports nothing)."""

from __future__ import annotations

__all__ = ["INTERRUPTED"]

INTERRUPTED = "escs: interrupted; files already written are complete"
"""The one line printed on Ctrl-C (exit status 130)."""
