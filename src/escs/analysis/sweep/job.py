"""What the dataset machinery runs: a job of Parquet parts.

A sweep's grid and a survey's situations are both jobs: the store locks
their folder and keeps their record, the backends run their chunks, and a
part is trusted only when the job itself finds nothing wrong with it.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

__all__ = ["Job"]


@runtime_checkable
class Job(Protocol):
    """A job of chunks, written one Parquet part each.

    It must pickle: the ``processes`` and ``dask`` backends send it to
    their workers.
    """

    @property
    def kind(self) -> str:
        """``"sweep"`` or ``"survey"``, for messages."""
        ...

    @property
    def chunks(self) -> int:
        """How many parts the dataset has."""
        ...

    def record(self) -> dict[str, Any]:
        """The job as plain JSON (the folder's record)."""
        ...

    def fingerprint(self) -> str:
        """A hash of the record; a folder holds one job only."""
        ...

    def table(self, index: int) -> Any:
        """Compute chunk ``index``: a pyarrow Table."""
        ...

    def piece(self, index: int) -> Any:
        """What a worker needs for chunk ``index``.

        A job whose ``table(index)`` is that chunk.

        Small to pickle: a survey sends only the chunk's situations.
        """
        ...

    def fault(self, index: int, table: Any) -> str | None:
        """What is wrong with a written part's table, or None."""
        ...
