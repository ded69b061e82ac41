"""Ethical Steering Control System (ESCS) of Pickering & Burnham.

Predicts, for each path an automated vehicle could take when a collision
can no longer be avoided, the impact speed (kinematic bicycle model with
emergency braking), the injury severity (pedestrian impact speed; vehicle
peak deformation from a lumped-parameter crash model), maps both onto fuzzy
severity sets A..E, turns them into a common utility cost and lets an
ethical policy choose.

Examples
--------
>>> import escs
>>> decision = escs.decide(escs.Scenario(speed=20.0, occupants=2, pedestrians=2))
>>> decision.decision, decision.convention
('pedestrians', 'corrected')
"""

from escs._validation import InputError, RunError
from escs.cost import deformation_cost, factorial_squared, pedestrian_cost, utility_cost
from escs.crash import barrier_crash, fit_stiffness, peak_deformation
from escs.dynamics import braking_outcome, impact_speed, simulate, stopping_distance
from escs.parameters import (
    CONVENTIONS,
    PAPER,
    CrashModel,
    FuzzyUniverse,
    LongitudinalControl,
    ModelParameters,
    Vehicle,
)
from escs.pipeline import Decision, OptionOutcome, Scenario, decide, evaluate_options
from escs.policies import POLICIES, Choice, Deontological, Utilitarian
from escs.reproduction import reproduce
from escs.severity import memberships
from escs.study import Study, run_study

__version__ = "0.1.0"


def __getattr__(name: str) -> object:
    """Load ``escs.evaluate`` on first use (Numba compiles it)."""
    if name == "evaluate":
        from escs.batch import evaluate

        return evaluate
    raise AttributeError(f"module 'escs' has no attribute {name!r}")


__all__ = [
    "CONVENTIONS",
    "PAPER",
    "POLICIES",
    "Choice",
    "CrashModel",
    "Decision",
    "Deontological",
    "FuzzyUniverse",
    "InputError",
    "LongitudinalControl",
    "ModelParameters",
    "OptionOutcome",
    "RunError",
    "Scenario",
    "Study",
    "Utilitarian",
    "Vehicle",
    "__version__",
    "barrier_crash",
    "braking_outcome",
    "decide",
    "deformation_cost",
    "evaluate",
    "evaluate_options",
    "factorial_squared",
    "fit_stiffness",
    "impact_speed",
    "memberships",
    "peak_deformation",
    "pedestrian_cost",
    "reproduce",
    "run_study",
    "simulate",
    "stopping_distance",
    "utility_cost",
]
