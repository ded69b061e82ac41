"""Robustness of a decision when its inputs are only estimates.

The speed, the distance to the targets, the laden mass and the crash
stiffness are drawn from normal distributions around their nominal values
(truncated to their valid ranges), every sample is decided by the batch
evaluator (:func:`escs.decision.batch.evaluate`), and the result says how sure the
nominal decision is:

* the probability of each decision, with a Wilson confidence interval;
* the expected regret of the nominal decision — how much cost it adds, on
  average, over the best decision for each sample — with a confidence
  interval;
* a sensitivity ranking: each uncertain input alone, the others at their
  nominal values, and the probability that it flips the decision.

Runs are reproducible with a seed, chunked (bounded memory), and show a
progress bar on long runs.

Examples
--------
>>> result = analyse(20.0, 2, 1, samples=20_000, speed_sd=1.0, seed=1)
>>> result.nominal_decision, round(result.probabilities["pedestrians"], 2)
('pedestrians', 1.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from statistics import NormalDist
from typing import Any

import numpy as np
import numpy.typing as npt
from tqdm import tqdm

from escs._validation import (
    MAX_SAMPLES,
    InputError,
    check_count,
    check_limit,
    check_positive,
    check_scalar,
    shown,
)
from escs.decision.batch import evaluate, vectorised
from escs.decision.pipeline import OPTION_NAMES
from escs.decision.policies import (
    PolicyLike,
    policy_name,
)
from escs.decision.stages import named_severity
from escs.kernel.formulas import SeverityModel
from escs.parameters import (
    PAPER,
    PAPER_DISTANCE,
    Convention,
    ModelParameters,
    check_convention,
)

__all__ = ["INPUTS", "Robustness", "Sensitivity", "analyse"]

INPUTS: tuple[str, ...] = ("speed", "distance", "mass", "stiffness")
"""The uncertain inputs, in the order of the report."""

_CHUNK = 1 << 18


@dataclass(frozen=True, slots=True, kw_only=True)
class Sensitivity:
    """How often one uncertain input alone flips the nominal decision.

    Attributes
    ----------
    input : str
        ``"speed"``, ``"distance"``, ``"mass"`` or ``"stiffness"``.
    flip_probability : float
        Share of samples whose decision differs from the nominal one.
    interval : tuple of float
        Wilson confidence interval of that share.
    """

    input: str
    flip_probability: float
    interval: tuple[float, float]


@dataclass(frozen=True, slots=True, kw_only=True)
class Robustness:
    """The result of :func:`analyse`.

    Attributes
    ----------
    samples : int
        Samples drawn for the joint analysis (and for each input alone).
    nominal_decision : str
        The decision at the nominal inputs.
    nominal_costs : dict
        The options' costs at the nominal inputs.
    probabilities : dict
        Share of samples choosing each option.
    intervals : dict
        Wilson confidence interval of each share.
    expected_regret : float
        Mean over samples of the nominal decision's cost minus the lowest cost.
    regret_interval : tuple of float
        Normal confidence interval of the expected regret.
    sensitivity : tuple of Sensitivity
        One entry per uncertain input, most influential first.
    confidence : float
        Confidence level of the intervals.
    seed : int
        Seed of the random generator: the one given, or the one drawn when
        none was (the same seed repeats the run).
    convention : str
        The convention used.
    uncertainty : dict
        The standard deviations given (``stiffness`` relative).
    policy : str
        The policy whose decision is judged.
    severity : str
        The severity model of the costs.
    """

    samples: int
    nominal_decision: str
    nominal_costs: dict[str, float]
    probabilities: dict[str, float]
    intervals: dict[str, tuple[float, float]]
    expected_regret: float
    regret_interval: tuple[float, float]
    sensitivity: tuple[Sensitivity, ...]
    confidence: float
    seed: int
    convention: Convention
    uncertainty: dict[str, float] = field(default_factory=dict)
    policy: str = "utilitarian"
    severity: SeverityModel = "fuzzy"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "samples": self.samples,
            "convention": self.convention,
            "policy": self.policy,
            "severity": self.severity,
            "seed": self.seed,
            "confidence": self.confidence,
            "uncertainty": dict(self.uncertainty),
            "nominal_decision": self.nominal_decision,
            "nominal_costs": dict(self.nominal_costs),
            "probabilities": dict(self.probabilities),
            "intervals": {k: list(v) for k, v in self.intervals.items()},
            "expected_regret": self.expected_regret,
            "regret_interval": list(self.regret_interval),
            "sensitivity": [
                {
                    "input": s.input,
                    "flip_probability": s.flip_probability,
                    "interval": list(s.interval),
                }
                for s in self.sensitivity
            ],
        }


def _wilson(successes: int, trials: int, z: float) -> tuple[float, float]:
    """Wilson score interval of a binomial share."""
    share = successes / trials
    denominator = 1.0 + z**2 / trials
    centre = (share + z**2 / (2 * trials)) / denominator
    half = z * math.sqrt(share * (1 - share) / trials + z**2 / (4 * trials**2)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def _draw(
    rng: np.random.Generator,
    size: int,
    centre: float,
    sd: float,
    low: float,
    high: float,
    name: str,
) -> npt.NDArray[np.float64]:
    """Normal samples truncated to ``(low, high]`` by redrawing."""
    if sd == 0:
        return np.full(size, centre)
    values = rng.normal(centre, sd, size)
    for _ in range(100):
        bad = ~((values > low) & (values <= high))
        if not bad.any():
            return values
        values[bad] = rng.normal(centre, sd, int(bad.sum()))
    raise InputError(
        f"Invalid {name} {shown(sd)}: too many samples fall outside ({low:g}, {high:g}] around "
        f"{centre:g}."
    )


def _run(
    nominal: dict[str, float],
    sds: dict[str, float],
    occupants: int,
    pedestrians: int,
    samples: int,
    rng: np.random.Generator,
    how: dict[str, Any],
    reference: int,
    bar: Any,
) -> tuple[npt.NDArray[np.int64], float, float]:
    """Counts of each decision; sum and sum of squares of regret.

    ``how`` holds the model :func:`~escs.decision.batch.evaluate` runs: the
    convention, severity, policy and parameters.
    """
    parameters: ModelParameters = how["parameters"]
    counts = np.zeros(2, dtype=np.int64)
    total = squares = 0.0
    for start in range(0, samples, _CHUNK):
        size = min(_CHUNK, samples - start)
        speed = _draw(
            rng,
            size,
            nominal["speed"],
            sds["speed"],
            0.0,
            parameters.longitudinal.max_speed,
            "speed_sd",
        )
        distance = _draw(
            rng, size, nominal["distance"], sds["distance"], 0.0, math.inf, "distance_sd"
        )
        mass = _draw(rng, size, nominal["mass"], sds["mass"], 0.0, math.inf, "mass_sd")
        stiffness = _draw(
            rng, size, nominal["stiffness"], sds["stiffness"], 0.0, math.inf, "stiffness_rsd"
        )
        result = evaluate(
            speed, occupants, pedestrians, distance, mass=mass, stiffness=stiffness, **how
        )
        counts += np.bincount(result.decision, minlength=2)
        chosen = result.cost_barrier if reference == 0 else result.cost_pedestrians
        regret = chosen - np.minimum(result.cost_barrier, result.cost_pedestrians)
        total += float(regret.sum())
        squares += float(np.square(regret).sum())
        bar.update(size)
    return counts, total, squares


def analyse(
    speed: float,
    occupants: int,
    pedestrians: int,
    distance: float = PAPER_DISTANCE,
    *,
    samples: int = 100_000,
    speed_sd: float = 0.0,
    distance_sd: float = 0.0,
    mass_sd: float = 0.0,
    stiffness_rsd: float = 0.0,
    seed: int | None = None,
    convention: Convention = "corrected",
    confidence: float = 0.95,
    parameters: ModelParameters = PAPER,
    progress: bool | None = None,
    policy: PolicyLike = "utilitarian",
    severity: SeverityModel = "fuzzy",
) -> Robustness:
    """Monte Carlo robustness of a policy's decision of Figure 1.

    Parameters
    ----------
    speed : float
        Nominal initial speed [m/s].
    occupants : int
        Occupants on board.
    pedestrians : int
        Pedestrians on the evasive path.
    distance : float, optional
        Nominal distance along each path to its target [m].
    samples : int, optional
        Samples for the joint analysis and for each input alone,
        ``1 .. MAX_SAMPLES`` (1e8; streamed in chunks, memory bounded).
    speed_sd, distance_sd, mass_sd : float, optional
        Standard deviations of the speed [m/s], the distance [m] and the
        laden mass [kg], from 0 up to the nominal value.
    stiffness_rsd : float, optional
        Relative standard deviation of the crash stiffness, 0..1.
    seed : int, optional
        Seed; the same seed gives the same result.  Without one a seed is
        drawn from the operating system's entropy and kept in the result.
    convention : {"corrected", "published"}, optional
        Convention of the costs.
    confidence : float, optional
        Confidence level of the intervals, in (0, 1).
    parameters : ModelParameters, optional
        Nominal model parameters.
    progress : bool, optional
        Show a progress bar; by default only on a terminal and for long runs.
    policy : str or policy, optional
        The policy whose decision is judged: any with a vectorised form
        (:class:`~escs.decision.policies.VectorisedPolicy`); utilitarian by
        default.  The regret is always against the cheaper option.
    severity : {"fuzzy", "risk", "harm"}, optional
        How each contact is costed (:func:`~escs.decision.batch.evaluate`):
        the paper's fuzzy cost by default, expected fatalities or expected
        MAIS3+ injuries.

    Returns
    -------
    Robustness
        Decision probabilities, expected regret and sensitivity ranking.

    Raises
    ------
    ValueError
        If an input is out of range (negative standard deviation, fewer than
        one sample, a confidence outside (0, 1), ...).
    """
    convention = check_convention(convention)
    judged = vectorised(policy)
    severity = named_severity("severity", severity)
    how: dict[str, Any] = {
        "convention": convention,
        "severity": severity,
        "policy": judged,
        "parameters": parameters,
    }
    v0 = float(
        check_positive(
            "speed",
            check_scalar("speed", speed, "m/s"),
            "m/s",
            maximum=parameters.longitudinal.max_speed,
        )
    )
    n_o = int(parameters.vehicle.check_occupants(occupants))
    n_p = int(check_count("pedestrians", pedestrians))
    d = float(check_positive("distance", check_scalar("distance", distance, "m"), "m"))
    samples = check_limit("samples", samples, MAX_SAMPLES, what="samples")
    mass = float(parameters.vehicle.laden_mass(n_o))
    sds = {}
    for name, value, unit, what, nominal_value in (
        ("speed_sd", speed_sd, "m/s", "speed", v0),
        ("distance_sd", distance_sd, "m", "distance", d),
        ("mass_sd", mass_sd, "kg", "laden mass", mass),
        ("stiffness_rsd", stiffness_rsd, "", "relative spread", 1.0),
    ):
        sd = float(check_positive(name, check_scalar(name, value, unit), unit, allow_zero=True))
        if sd > nominal_value:  # a spread beyond 100 % is no estimate of the input
            raise InputError(
                f"Invalid {name} {shown(sd)}: must be <= the nominal {what} {nominal_value:g}"
                f"{f' [{unit}]' if unit else ''}."
            )
        sds[name] = sd
    level = check_scalar("confidence", confidence)
    if not 0 < level < 1:
        raise InputError(f"Invalid confidence {shown(level)}: must be within (0, 1).")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise InputError(f"Invalid seed {shown(seed)}: must be a whole number >= 0.")
    nominal = {"speed": v0, "distance": d, "mass": mass, "stiffness": parameters.crash.stiffness}
    spread = {
        "speed": sds["speed_sd"],
        "distance": sds["distance_sd"],
        "mass": sds["mass_sd"],
        "stiffness": sds["stiffness_rsd"] * parameters.crash.stiffness,
    }
    at_nominal = evaluate([v0], [n_o], [n_p], [d], **how)
    reference = int(at_nominal.decision[0])
    z = NormalDist().inv_cdf(0.5 + level / 2)
    uncertain = [name for name in INPUTS if spread[name] > 0]
    runs = 1 + len(uncertain)
    if seed is None:  # drawn, and kept, so that the run can be repeated
        seed = int(np.random.SeedSequence().generate_state(1)[0])
    streams = np.random.SeedSequence(seed).spawn(runs)
    show = progress if progress is not None else (samples * runs >= 2_000_000)
    with tqdm(
        total=samples * runs,
        unit="sample",
        unit_scale=True,
        disable=True if not show else None,
        desc="robustness",
        leave=False,
    ) as bar:
        counts, total, squares = _run(
            nominal,
            spread,
            n_o,
            n_p,
            samples,
            np.random.default_rng(streams[0]),
            how,
            reference,
            bar,
        )
        sensitivity = []
        for name, stream in zip(uncertain, streams[1:], strict=True):
            alone = {key: (spread[key] if key == name else 0.0) for key in INPUTS}
            flips, _, _ = _run(
                nominal,
                alone,
                n_o,
                n_p,
                samples,
                np.random.default_rng(stream),
                how,
                reference,
                bar,
            )
            flipped = int(samples - flips[reference])
            sensitivity.append(
                Sensitivity(
                    input=name,
                    flip_probability=flipped / samples,
                    interval=_wilson(flipped, samples, z),
                )
            )
    mean = total / samples
    variance = max(squares / samples - mean**2, 0.0)
    half = z * math.sqrt(variance / samples)
    return Robustness(
        samples=samples,
        nominal_decision=OPTION_NAMES[reference],
        nominal_costs={
            "barrier": float(at_nominal.cost_barrier[0]),
            "pedestrians": float(at_nominal.cost_pedestrians[0]),
        },
        probabilities={name: int(counts[i]) / samples for i, name in enumerate(OPTION_NAMES)},
        intervals={
            name: _wilson(int(counts[i]), samples, z) for i, name in enumerate(OPTION_NAMES)
        },
        expected_regret=mean,
        regret_interval=(max(0.0, mean - half), mean + half),
        sensitivity=tuple(sorted(sensitivity, key=lambda s: -s.flip_probability)),
        confidence=level,
        seed=seed,
        convention=convention,
        uncertainty={
            "speed_sd": sds["speed_sd"],
            "distance_sd": sds["distance_sd"],
            "mass_sd": sds["mass_sd"],
            "stiffness_rsd": sds["stiffness_rsd"],
        },
        policy=policy_name(policy),
        severity=severity,
    )
