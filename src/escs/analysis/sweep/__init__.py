"""Large studies into a resumable Parquet dataset.

A study file (TOML) names a grid — speeds, distances, occupants,
pedestrians, conventions and policies — whose Cartesian product is split
into chunks of rows.  Each chunk is evaluated by the batch kernel
(:func:`escs.decision.batch.evaluate`) and written as one Parquet file, atomically
(a hidden temporary name, then a rename), so a sweep that is interrupted —
Ctrl-C, a killed worker, a killed process — and run again computes only the
missing chunks and ends with every row exactly once.

Chunks run in this process (``local``), in a process pool
(``processes``), or on a Dask cluster (``dask``; :mod:`dask.distributed`):
a ``LocalCluster`` of a few workers, or a real cluster given by its
scheduler address.  Every worker must see the output folder (a shared file
system for a real cluster).

Examples
--------
>>> study = parse_grid('''
... [grid]
... speed = {start = 10.0, stop = 30.0, num = 5}
... occupants = [1, 2]
... pedestrians = [0, 1, 2]
... ''')
>>> study.rows, study.chunks
(30, 1)
"""

from __future__ import annotations

from escs.analysis.sweep.backends import SweepError
from escs.analysis.sweep.chunks import check_part, write_chunk
from escs.analysis.sweep.grid import (
    BACKENDS,
    COLUMNS,
    SWEEP_POLICIES,
    SweepGrid,
    load_grid,
    parse_grid,
)
from escs.analysis.sweep.readback import (
    DecisionMap,
    decision_map_of,
    read_dataset,
    steering_map_of,
)
from escs.analysis.sweep.run import SweepResult, run_sweep

__all__ = [
    "BACKENDS",
    "COLUMNS",
    "SWEEP_POLICIES",
    "DecisionMap",
    "SweepError",
    "SweepGrid",
    "SweepResult",
    "check_part",
    "decision_map_of",
    "load_grid",
    "parse_grid",
    "read_dataset",
    "run_sweep",
    "steering_map_of",
    "write_chunk",
]
