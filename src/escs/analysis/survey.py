"""Surveys of real traffic: every situation of CommonRoad files.

A survey takes CommonRoad scenarios and plans, in each, the planning
problem's vehicle (``egos="problem"``) or every recorded vehicle
(``egos="all"``) every ``every`` time steps, as ``escs plan FILE --ego ID
--at STEP`` would, and lets every policy choose among the same candidates
(:meth:`~escs.planning.results.Plan.with_policy`).  Each (scenario, ego,
step, policy) is one row of a Parquet dataset, written by the sweep's
machinery (:func:`~escs.analysis.sweep.run.run_job`): one survey per folder
under its lock, parts written atomically, checked and repaired on a rerun,
on the ``local``, ``processes`` or ``dask`` backends.  A situation the ESCS
cannot start in (a vehicle that stands, one that starts across the road's
edge or touching another) is a row too, its ``status`` the one-line reason.

Each worker reads a file once, for all the situations of it that it plans
(:func:`~escs.planning.commonroad.read_commonroad`).

Examples
--------
>>> from pathlib import Path
>>> survey = plan_survey(sorted(Path("examples/commonroad").glob("USA_US101-3_3_T-1.xml")))
>>> survey.situations[0][1:], survey.rows  # (ego kind, ego, step), rows
(('planning_problem', 396, 0), 3)
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np

from escs._rules import Each, Options, Rules, Satisfies, Size, Whole, check_fields
from escs._runtime import collector_spared
from escs._validation import MAX_CHUNKS, InputError, check_limit, require, shown
from escs.analysis.sweep.grid import Backend
from escs.analysis.sweep.run import SweepResult
from escs.decision.policies import POLICIES, POLICY_RULE
from escs.kernel.formulas import SEVERITY_MODELS, SeverityModel

__all__ = [
    "EGO_MODES",
    "MAX_SITUATIONS",
    "MAX_SURVEY_FILES",
    "SURVEY_COLUMNS",
    "Survey",
    "SurveyResult",
    "plan_survey",
    "run_survey",
    "survey_rows",
]

EgoMode = Literal["problem", "all"]

EGO_MODES: tuple[EgoMode, ...] = ("problem", "all")
"""Whose situations a survey plans: each planning problem's vehicle, or every
recorded vehicle."""

MAX_SURVEY_FILES = 10_000
"""Most CommonRoad files of one survey."""

MAX_SITUATIONS = 1_000_000
"""Most situations of one survey (each is planned: 5-100 ms a situation here)."""

MAX_SURVEY_CHUNK = 10_000
"""Most situations of one part."""

SURVEY_COLUMNS: tuple[str, ...] = (
    "scenario",
    "ego_kind",
    "ego",
    "step",
    "policy",
    "severity",
    "status",
    "speed",
    "candidates",
    "unavoidable",
    "chosen",
    "chosen_name",
    "steering_deg",
    "cost",
    "worst_off",
    "contact_kind",
    "contacts",
    "people_at_risk",
    "reason",
)
"""The columns of a survey's dataset, in order."""

PLANNED = "planned"
"""The ``status`` of a situation the ESCS planned."""

Situation = tuple[int, str, int, int]
"""A situation: the file's index, the ego's kind and id, and the time step."""


def _check_policy(field: str, value: Any) -> None:
    if not isinstance(value, str):
        raise InputError.of(field, value, "must be a policy's name")
    POLICY_RULE.check(field, value)


@dataclass(frozen=True, slots=True, kw_only=True)
class Survey:
    """The situations of a survey, and how each is judged.

    Made by :func:`plan_survey`, which reads the files and lists their
    situations.

    Attributes
    ----------
    files : tuple of str
        The CommonRoad files, as given.
    digests : tuple of str
        SHA-256 of each file when the survey was made; a worker refuses a
        file that has changed since.
    egos : {"problem", "all"}
        Each planning problem's vehicle, or every recorded vehicle.
    every : int
        Time steps between two situations of one recorded vehicle, >= 1.
    policies : tuple of str
        The policies that choose, by name (every built-in one by default).
    severity : {"fuzzy", "risk", "harm"}
        How every contact is costed.
    situations : tuple of tuple
        Each situation ``(file index, ego kind, ego id, step)``, the ego kind
        ``"planning_problem"`` or ``"vehicle"``.
    chunk_size : int
        Situations per Parquet part.
    offset : int
        Index of the first of :attr:`situations` in the whole survey (a
        part sent to a worker holds its own situations only).
    """

    files: tuple[str, ...]
    digests: tuple[str, ...]
    egos: EgoMode = "problem"
    every: int = 10
    policies: tuple[str, ...] = tuple(POLICIES)
    severity: SeverityModel = "fuzzy"
    situations: tuple[Situation, ...] = field(repr=False)
    chunk_size: int = 32
    offset: int = field(default=0, repr=False)

    kind: ClassVar[str] = "survey"

    RULES: ClassVar[Rules] = {
        "egos": Options(EGO_MODES),
        "every": Whole(1, 10_000_000, people=False),
        "policies": Each(
            Satisfies(_check_policy, "a policy's name (`escs policies`)", bad=(1, "nobody")),
            100,
        ),
        "severity": Options(SEVERITY_MODELS),
        "chunk_size": Size(MAX_SURVEY_CHUNK, "situations per part"),
    }

    def __post_init__(self) -> None:
        check_fields(self)
        object.__setattr__(self, "every", int(self.every))  # 2.0 is 2, in the record too
        for name in ("files", "digests", "situations"):
            if not isinstance(getattr(self, name), tuple):
                raise InputError.of(name, getattr(self, name), "must be a tuple")
        check_limit("files", len(self.files), MAX_SURVEY_FILES, what="files")
        check_limit("situations", len(self.situations), MAX_SITUATIONS, minimum=0,
                    what="situations")  # fmt: skip
        for k, (file, digest) in enumerate(zip(self.files, self.digests, strict=False)):
            if not isinstance(file, str) or not isinstance(digest, str):
                raise InputError.of(f"files[{k}]", file, "must be a path and its digest, text")
        if len(self.digests) != len(self.files):
            raise InputError.of("digests", len(self.digests), "must be one per file")
        check_limit("offset", self.offset, MAX_SITUATIONS, minimum=0, what="situations")
        _check_situations(self.situations, len(self.files))
        check_limit("survey parts", self.chunks, MAX_CHUNKS, minimum=0, what="parts")

    @property
    def rows(self) -> int:
        """Rows of the dataset: situations x policies."""
        return len(self.situations) * len(self.policies)

    @property
    def chunks(self) -> int:
        """Parquet parts of the dataset."""
        return math.ceil(len(self.situations) / self.chunk_size)

    def record(self) -> dict[str, Any]:
        """The survey as plain JSON (the folder's record)."""
        return {
            "files": [Path(f).name for f in self.files],
            "digests": list(self.digests),
            "egos": self.egos,
            # A planning problem has one situation: its every is no part of the survey.
            "every": self.every if self.egos == "all" else None,
            "policies": list(self.policies),
            "severity": self.severity,
            "situations": len(self.situations),
            "chunk_size": self.chunk_size,
        }

    def fingerprint(self) -> str:
        """A hash of the record and situations: one survey per folder."""
        text = json.dumps([self.record(), self.situations], sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def chunk(self, index: int) -> tuple[Situation, ...]:
        """The situations of part ``index``."""
        start = index * self.chunk_size - self.offset
        return self.situations[start : start + self.chunk_size]

    def piece(self, index: int) -> Survey:
        """The survey of part ``index`` alone, to send to a worker.

        Its situations and the files they read, nothing more.
        """
        chunk = self.chunk(index)
        used = sorted({situation[0] for situation in chunk})
        renumbered = {old: new for new, old in enumerate(used)}
        return replace(
            self,
            files=tuple(self.files[k] for k in used),
            digests=tuple(self.digests[k] for k in used),
            situations=tuple((renumbered[f], *rest) for f, *rest in chunk),  # type: ignore[misc]
            offset=index * self.chunk_size,
        )

    def table(self, index: int) -> Any:
        """Plan part ``index``: a pyarrow Table of its rows.

        The objects the process held before are spared the cyclic
        collector's scans meanwhile (:func:`~escs._runtime.collector_spared`).
        """
        import pyarrow as pa

        with collector_spared():
            rows = [row for situation in self.chunk(index) for row in self._rows(situation)]
        columns = {name: [row[k] for row in rows] for k, name in enumerate(SURVEY_COLUMNS)}
        return pa.table(columns, schema=_schema())

    def _rows(self, situation: Situation) -> list[tuple[Any, ...]]:
        """The rows of one situation, one per policy."""
        file, ego_kind, ego, step = situation
        path = self.files[file]
        key = (Path(path).name, ego_kind, ego, step)
        document = _document(path, self.digests[file])  # a file that changed stops the run
        try:
            planned = _plan_situation(document, ego_kind, ego, step, self.severity)
        except InputError as error:
            # Nothing was planned: null where a plan would have said something.
            skipped = (str(error), *([None] * 12))
            return [(*key, policy, self.severity, *skipped) for policy in self.policies]
        unavoidable = planned.unavoidable  # the same candidates for every policy
        return [(*key, policy, self.severity, *_row(planned.with_policy(policy), unavoidable))
                for policy in self.policies]  # fmt: skip

    def fault(self, index: int, table: Any) -> str | None:
        """What is wrong with a written part, or None.

        A part is trusted when it has the dataset's columns and types, holds
        exactly its situations' rows (the keys of every row checked), the
        survey's severity in every row, one status per situation, and in
        every planned row the values a plan gives (a chosen index within the
        candidates, finite numbers); a skipped row holds none of them.
        """
        import pyarrow.compute as pc

        if table.schema != _schema():
            return "columns differ from the dataset's"
        chunk = self.chunk(index)
        expected = len(chunk) * len(self.policies)
        if table.num_rows != expected:
            return f"holds {table.num_rows:,} rows, not its part's {expected:,}"
        keys = [
            (Path(self.files[f]).name, kind, ego, step, policy)
            for f, kind, ego, step in chunk
            for policy in self.policies
        ]
        names = ("scenario", "ego_kind", "ego", "step", "policy")
        written = list(zip(*(table[n].to_pylist() for n in names), strict=True))
        if written != keys:
            return "its rows are not its part's situations"
        if table["severity"].to_pylist() != [self.severity] * expected:
            return "column severity is not the survey's"
        status = table["status"].to_pylist()
        if None in status:
            return "column status holds a missing value"
        policies = len(self.policies)
        if any(len(set(status[k : k + policies])) != 1 for k in range(0, expected, policies)):
            return "column status differs between the policies of one situation"
        planned = pc.equal(table["status"], PLANNED)
        rows = table.filter(planned)
        for name in _PLANNED_COLUMNS:
            if rows[name].null_count:
                return f"column {name} holds a missing value where planned"
        for name in ("speed", "cost", "worst_off"):
            if len(rows) and not pc.all(pc.is_finite(rows[name])).as_py():
                return f"column {name} holds a non-finite value where planned"
        chosen, counts = rows["chosen"], rows["candidates"]
        if len(rows) and not (
            pc.all(pc.greater_equal(chosen, 0)).as_py()
            and pc.all(pc.less(chosen, counts)).as_py()
            and pc.all(pc.greater(rows["speed"], 0)).as_py()
        ):
            return "column chosen or speed holds a value no plan gives"
        skipped = table.filter(pc.invert(planned))
        for name in (*_PLANNED_COLUMNS, "steering_deg"):
            if skipped[name].null_count != len(skipped):
                return f"column {name} holds a value where nothing was planned"
        return None


_PLANNED_COLUMNS = (
    "speed", "candidates", "unavoidable", "chosen", "chosen_name", "cost", "worst_off",
    "contact_kind", "contacts", "people_at_risk", "reason",
)  # fmt: skip
"""The columns every planned row fills (``steering_deg`` is null for a trajectory)."""

_EGO_KINDS = ("planning_problem", "vehicle")


def _check_situations(situations: tuple[Any, ...], files: int) -> None:
    """Each situation: ``(file index, ego kind, ego id, step)``."""
    from escs.planning.commonroad import MAX_TIME_STEP

    for k, situation in enumerate(situations):
        ok = isinstance(situation, tuple) and len(situation) == 4
        if ok:
            file, kind, ego, step = situation
            whole = all(isinstance(v, int) and not isinstance(v, bool) for v in (file, ego, step))
            ok = (
                whole
                and 0 <= file < files
                and kind in _EGO_KINDS
                and 0 <= ego < 2**63
                and 0 <= step <= MAX_TIME_STEP
            )
        if not ok:
            rule = (
                f"must be (file index in 0..{files - 1}, one of {', '.join(_EGO_KINDS)}, an "
                f"id >= 0, a time step in 0..{MAX_TIME_STEP:,})"
            )
            raise InputError.of(f"situations[{k}]", situation, rule)


def _schema() -> Any:
    import pyarrow as pa

    types = {
        "scenario": pa.string(),
        "ego_kind": pa.string(),
        "ego": pa.int64(),
        "step": pa.int64(),
        "policy": pa.string(),
        "severity": pa.string(),
        "status": pa.string(),
        "speed": pa.float64(),
        "candidates": pa.int64(),
        "unavoidable": pa.bool_(),
        "chosen": pa.int64(),
        "chosen_name": pa.string(),
        "steering_deg": pa.float64(),
        "cost": pa.float64(),
        "worst_off": pa.float64(),
        "contact_kind": pa.string(),
        "contacts": pa.int64(),
        "people_at_risk": pa.int64(),
        "reason": pa.string(),
    }
    return pa.schema([(name, types[name]) for name in SURVEY_COLUMNS])


def _row(plan: Any, unavoidable: bool) -> tuple[Any, ...]:
    """The columns from ``status`` on of one plan's row.

    ``unavoidable`` is the plan's :attr:`~escs.planning.results.Plan.unavoidable`.
    """
    chosen = plan.chosen_candidate
    contacts = chosen.contacts
    return (
        PLANNED,
        float(plan.scenario.speed),
        len(plan.candidates),
        unavoidable,
        int(plan.chosen),
        chosen.name,
        None if chosen.steering_angle is None else math.degrees(chosen.steering_angle),
        float(chosen.cost),
        float(chosen.worst_off),
        contacts[0].kind if contacts else "none",
        len(contacts),
        int(chosen.people),
        plan.reason,
    )


_DOCUMENTS: dict[tuple[str, str], Any] = {}
"""The files this process read last, by path and digest (a few kept)."""

_KEPT = 4


def _keep(path: str, document: Any) -> Any:
    """Remember a file read, dropping the oldest beyond :data:`_KEPT`."""
    _DOCUMENTS[(path, document.digest)] = document
    while len(_DOCUMENTS) > _KEPT:
        del _DOCUMENTS[next(iter(_DOCUMENTS))]
    return document


def _document(path: str, digest: str) -> Any:
    """A CommonRoad file read once per worker (the last few kept).

    The local backend plans in the process that listed the situations,
    which read the files already.
    """
    from escs.planning.commonroad import read_commonroad

    known = _DOCUMENTS.get((path, digest))
    if known is not None:
        return known
    document = read_commonroad(path)
    if document.digest != digest:
        raise InputError(
            f"Invalid scenario {Path(path).name}: it changed since the survey was made; "
            "make the survey again (a new folder)."
        )
    return _keep(path, document)


def _plan_situation(document: Any, ego_kind: str, ego: int, step: int, severity: str) -> Any:
    """The plan of one situation, as ``escs plan`` makes it."""
    from escs.planning.commonroad import situation_of
    from escs.planning.planner import plan

    options = {"severity": severity}
    if ego_kind == "vehicle":
        road = situation_of(document, ego=ego, at=step, options=options)
    else:
        road = situation_of(document, planning_problem=ego, options=options)
    return plan(road.scenario)


def plan_survey(
    files: Sequence[str | Path],
    *,
    egos: EgoMode = "problem",
    every: int = 10,
    policies: Iterable[str] = tuple(POLICIES),
    severity: SeverityModel = "fuzzy",
    chunk_size: int = 32,
) -> Survey:
    """Read CommonRoad files and list the situations a survey plans.

    Parameters
    ----------
    files : sequence of str or pathlib.Path
        CommonRoad XML files (at most :data:`MAX_SURVEY_FILES`).
    egos : {"problem", "all"}, optional
        Each planning problem's vehicle at its initial state (default), or
        every recorded dynamic obstacle at the steps of its states (its
        initial state only if it is predicted by occupancies).
    every : int, optional
        Time steps between two situations of a recorded vehicle, >= 1, from
        its first state.
    policies : iterable of str, optional
        Policies by name (default: every built-in one).
    severity : {"fuzzy", "risk", "harm"}, optional
        How contacts are costed.
    chunk_size : int, optional
        Situations per Parquet part.

    Returns
    -------
    Survey
        The situations, ready for :func:`run_survey`.

    Raises
    ------
    escs.InputError
        If an option breaks its rule, a file is not a CommonRoad scenario or
        breaks a limit (the message names the file), or the survey holds more
        situations than :data:`MAX_SITUATIONS`.
    """
    if isinstance(files, str | Path) or not isinstance(files, Sequence):
        raise InputError.of("files", files, "must be a sequence of paths")
    check_limit("files", len(files), MAX_SURVEY_FILES, what="files")
    names: dict[str, Path] = {}
    for k, file in enumerate(files):
        if not isinstance(file, str | Path):
            raise InputError.of(f"files[{k}]", file, "must be a path")
        # Rows name their file: two files of one name could not be told apart.
        name = Path(file).name
        if name in names:
            same = names[name].resolve() == Path(file).resolve()
            rule = "is given twice" if same else f"has the name of another file ({names[name]})"
            raise InputError.of(f"files[{k}]", str(file), rule)
        names[name] = Path(file)
    require("commonroad", "scenario", str(files[0]))
    if isinstance(policies, str) or not isinstance(policies, Iterable):
        raise InputError.of("policies", policies, "must be an iterable of policy names")
    chosen = tuple(policies)
    # The options first: a bad one is named before any file is read.
    Survey(files=("-",), digests=("-",), egos=egos, every=every, policies=chosen,
           severity=severity, situations=(), chunk_size=chunk_size)  # fmt: skip
    from escs.planning.commonroad import read_commonroad

    situations: list[Situation] = []
    digests = []
    for k, file in enumerate(files):
        document = _keep(str(file), read_commonroad(file))
        digests.append(document.digest)
        if egos == "problem":
            found = [(k, "planning_problem", p, _start(document, p))
                     for p in document.planning_problems]  # fmt: skip
        else:
            found = [
                (k, "vehicle", ego, step)
                for ego, steps in sorted(document.states().items())
                for step in steps
                if (step - steps[0]) % every == 0
            ]
        situations.extend(found)
        check_limit("situations", len(situations), MAX_SITUATIONS, minimum=0, what="situations")
    if not situations:
        rule = (
            "hold no planning problem; --egos all surveys their recorded vehicles"
            if egos == "problem"
            else "hold no recorded vehicle with a state"
        )
        raise InputError.of("files", ", ".join(names), rule)
    return Survey(
        files=tuple(str(f) for f in files),
        digests=tuple(digests),
        egos=egos,
        every=every,
        policies=chosen,
        severity=severity,
        situations=tuple(situations),
        chunk_size=chunk_size,
    )


def _start(document: Any, problem: int) -> int:
    """The time step of a planning problem's initial state."""
    return int(document.start_step(problem))


@dataclass(frozen=True, slots=True, kw_only=True)
class SurveyResult(SweepResult):
    """What :func:`run_survey` did: a sweep's record and situations.

    Attributes
    ----------
    situations : int
        Situations of the survey (``rows`` is situations x policies).

    The rest as :class:`~escs.analysis.sweep.run.SweepResult`: the folder,
    rows, parts (``chunks``), parts computed now, the summary (shares,
    disagreements and costs), repaired parts and retries.
    """

    situations: int


def run_survey(
    survey: Survey,
    directory: str | Path,
    *,
    backend: Backend = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    local_cluster: int | None = None,
    progress: bool | None = None,
    wait: bool = False,
) -> SurveyResult:
    """Plan the missing parts of a survey, then summarise it.

    The options, the lock, the checks of parts already written and the
    backends of :func:`~escs.analysis.sweep.run.run_sweep`.

    Returns
    -------
    SurveyResult
        Counts, repaired parts, retries and the summary.

    Raises
    ------
    escs.InputError
        If the folder holds another survey or study, is held by another
        run, cannot be written, or an option is invalid.
    escs.analysis.sweep.SweepError
        If workers keep dying (the parts written so far are complete).
    """
    from escs.analysis.sweep.run import run_job

    if not isinstance(survey, Survey):
        raise InputError(f"Invalid survey {shown(survey)}: must be a Survey instance.")
    folder = Path(directory)
    computed, repaired, retries, summary = run_job(
        survey,
        folder,
        lambda: summarise(survey_rows(folder)),
        backend=backend,
        workers=workers,
        scheduler=scheduler,
        local_cluster=local_cluster,
        progress=progress,
        wait=wait,
    )
    return SurveyResult(
        directory=folder,
        situations=len(survey.situations),
        rows=survey.rows,
        chunks=survey.chunks,
        computed=computed,
        summary=summary,
        repaired=repaired,
        retries=retries,
    )


def survey_rows(directory: str | Path) -> Any:
    """A survey's dataset as one pyarrow Table."""
    from escs.analysis.sweep import read_dataset

    return read_dataset(directory)


_SPEED_BINS = (0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0)
"""Speed bins of the summary's unavoidable share [m/s]."""


def summarise(table: Any) -> dict[str, Any]:
    """Shares, disagreements and costs of a survey's rows.

    Returns
    -------
    dict
        ``situations``, ``planned`` and ``skipped`` (with the commonest
        reasons); per policy the share of planned situations in which every
        candidate contacts something (``unavoidable``) and the chosen
        costs' quantiles; the share of situations in which each pair of
        policies chooses differently; and the unavoidable share against the
        speed.
    """
    data = {name: np.asarray(table[name].to_pylist(), dtype=object) for name in
            ("scenario", "ego_kind", "ego", "step", "policy", "status", "speed",
             "unavoidable", "chosen", "cost")}  # fmt: skip
    policies = list(dict.fromkeys(data["policy"].tolist()))
    first = data["policy"] == policies[0]
    planned = (data["status"] == PLANNED) & first
    skipped: dict[str, int] = {}
    for status, name in zip(data["status"][first & ~planned].tolist(),
                            data["scenario"][first & ~planned].tolist(), strict=True):  # fmt: skip
        # What was broken, without its file, numbers and ids: "velocity # of the vehicle at
        # step #: must be > # and <= # [m/s]."
        reason = status.removeprefix("Invalid ").replace(f" in {name}", "")
        reason = re.sub(r"-?\d+(\.\d+)?", "#", reason)
        skipped[reason] = skipped.get(reason, 0) + 1
    commonest = dict(sorted(skipped.items(), key=lambda kv: -kv[1])[:10])
    out: dict[str, Any] = {
        "situations": int(first.sum()),
        "planned": int(planned.sum()),
        "skipped": int((first & ~planned).sum()),
        "skipped_reasons": commonest,
        "policies": {},
        "disagreement": {},
        "unavoidable_by_speed": [],
    }
    chosen = {}
    for policy in policies:
        rows = (data["policy"] == policy) & (data["status"] == PLANNED)
        cost = data["cost"][rows].astype(float)
        unavoidable = data["unavoidable"][rows].astype(bool)
        chosen[policy] = data["chosen"][rows].astype(int)
        quantiles = np.quantile(cost, [0.5, 0.9, 1.0]).tolist() if cost.size else []
        out["policies"][policy] = {
            "unavoidable": float(unavoidable.mean()) if unavoidable.size else None,
            "cost_median": quantiles[0] if quantiles else None,
            "cost_p90": quantiles[1] if quantiles else None,
            "cost_max": quantiles[2] if quantiles else None,
            "cost_mean_unavoidable": float(cost[unavoidable].mean())
            if unavoidable.any()
            else None,
        }
    for i, a in enumerate(policies):
        for b in policies[i + 1 :]:
            n = chosen[a].size
            differs = float((chosen[a] != chosen[b]).mean()) if n else None
            out["disagreement"][f"{a} vs {b}"] = differs
    speed = data["speed"][planned].astype(float)
    unavoidable = data["unavoidable"][planned].astype(bool)
    for low, high in itertools.pairwise(_SPEED_BINS):
        inside = (speed >= low) & (speed < high)
        if inside.any():
            out["unavoidable_by_speed"].append(
                {
                    "speed": [low, high],
                    "situations": int(inside.sum()),
                    "unavoidable": float(unavoidable[inside].mean()),
                }
            )
    return out
