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

from typing import TYPE_CHECKING

__version__ = "0.1.0"

# Names load on first use (PEP 562), so that ``import escs`` costs about what
# ``import numpy`` costs: SciPy, Numba and the model load with the first call.
_EXPORTS = {
    "InputError": "escs._validation",
    "RunError": "escs._validation",
    "deformation_cost": "escs.cost",
    "factorial_squared": "escs.cost",
    "pedestrian_cost": "escs.cost",
    "utility_cost": "escs.cost",
    "barrier_crash": "escs.crash",
    "fit_stiffness": "escs.crash",
    "peak_deformation": "escs.crash",
    "braking_outcome": "escs.dynamics",
    "impact_speed": "escs.dynamics",
    "simulate": "escs.dynamics",
    "stopping_distance": "escs.dynamics",
    "CONVENTIONS": "escs.parameters",
    "PAPER": "escs.parameters",
    "CrashModel": "escs.parameters",
    "FuzzyUniverse": "escs.parameters",
    "LongitudinalControl": "escs.parameters",
    "ModelParameters": "escs.parameters",
    "Vehicle": "escs.parameters",
    "Decision": "escs.pipeline",
    "OptionOutcome": "escs.pipeline",
    "Scenario": "escs.pipeline",
    "decide": "escs.pipeline",
    "evaluate_options": "escs.pipeline",
    "POLICIES": "escs.policies",
    "Choice": "escs.policies",
    "Deontological": "escs.policies",
    "Utilitarian": "escs.policies",
    "reproduce": "escs.reproduction",
    "memberships": "escs.severity",
    "Study": "escs.study",
    "run_study": "escs.study",
    "evaluate": "escs.batch",
}

if TYPE_CHECKING:  # what type checkers and IDEs see
    from escs._validation import InputError, RunError
    from escs.batch import evaluate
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


def __getattr__(name: str) -> object:
    """Load a public name of ``escs`` on first use."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'escs' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})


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
