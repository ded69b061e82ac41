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
>>> decision.chosen_name, decision.convention
('pedestrians', 'corrected')
"""

from typing import TYPE_CHECKING

__version__ = "0.1.0"

# Names load on first use (PEP 562), so that ``import escs`` costs about what
# ``import numpy`` costs: SciPy, Numba and the model load with the first call.
_EXPORTS = {
    "InputError": "escs._validation",
    "RunError": "escs._validation",
    "deformation_cost": "escs.model.cost",
    "factorial_squared": "escs.model.cost",
    "pedestrian_cost": "escs.model.cost",
    "utility_cost": "escs.model.cost",
    "barrier_crash": "escs.model.crash",
    "fit_stiffness": "escs.model.crash",
    "peak_deformation": "escs.model.crash",
    "braking_outcome": "escs.model.dynamics",
    "impact_speed": "escs.model.dynamics",
    "simulate": "escs.model.dynamics",
    "stopping_distance": "escs.model.dynamics",
    "CONVENTIONS": "escs.parameters",
    "PAPER": "escs.parameters",
    "CrashModel": "escs.parameters",
    "FuzzyUniverse": "escs.parameters",
    "LongitudinalControl": "escs.parameters",
    "ModelParameters": "escs.parameters",
    "Vehicle": "escs.parameters",
    "Decision": "escs.decision.pipeline",
    "OptionOutcome": "escs.decision.pipeline",
    "Scenario": "escs.decision.pipeline",
    "decide": "escs.decision.pipeline",
    "evaluate_options": "escs.decision.pipeline",
    "POLICIES": "escs.decision.policies",
    "Choice": "escs.decision.policies",
    "Deontological": "escs.decision.policies",
    "Utilitarian": "escs.decision.policies",
    "OptionLike": "escs.decision.policies",
    "OptionView": "escs.decision.policies",
    "available_policies": "escs.decision.policies",
    "choose": "escs.decision.policies",
    "resolve_policy": "escs.decision.policies",
    "VectorisedPolicy": "escs.decision.policies",
    "vectorised_policies": "escs.decision.policies",
    "ContactFacts": "escs.decision.stages",
    "CrashResult": "escs.decision.stages",
    "STAGES": "escs.decision.stages",
    "reproduce": "escs.analysis.reproduction",
    "memberships": "escs.model.severity",
    "Study": "escs.analysis.study",
    "run_study": "escs.analysis.study",
    "evaluate": "escs.decision.batch",
    "Maximin": "escs.decision.policies",
    "Evaluation": "escs.decision.batch",
    "plan": "escs.planning.planner",
    "plan_reference": "escs.planning.planner",
    "Plan": "escs.planning.planner",
    "PlanScenario": "escs.planning.planner",
    "Candidate": "escs.planning.planner",
    "Contact": "escs.planning.planner",
    "Obstacle": "escs.planning.planner",
    "Road": "escs.planning.planner",
    "steering_grid": "escs.planning.planner",
    "figure_1_scenario": "escs.planning.planner",
    "load_scenario": "escs.planning.scenario_file",
    "parse_scenario": "escs.planning.scenario_file",
    "load_commonroad": "escs.planning.commonroad",
    "CommonRoadSituation": "escs.planning.commonroad",
    "Trajectory": "escs.planning.trajectory",
    "load_candidates": "escs.planning.trajectory",
    "lane_changes": "escs.planning.maneuvers",
    "analyse": "escs.analysis.robustness",
    "Robustness": "escs.analysis.robustness",
    "SweepGrid": "escs.analysis.sweep",
    "SweepResult": "escs.analysis.sweep",
    "load_grid": "escs.analysis.sweep",
    "parse_grid": "escs.analysis.sweep",
    "run_sweep": "escs.analysis.sweep",
    "read_dataset": "escs.analysis.sweep",
    "Survey": "escs.analysis.survey",
    "SurveyResult": "escs.analysis.survey",
    "plan_survey": "escs.analysis.survey",
    "run_survey": "escs.analysis.survey",
    "survey_rows": "escs.analysis.survey",
    "CommonRoadDocument": "escs.planning.commonroad",
    "parse_commonroad": "escs.planning.commonroad",
    "read_commonroad": "escs.planning.commonroad",
    "situation_of": "escs.planning.commonroad",
}

if TYPE_CHECKING:  # what type checkers and IDEs see
    from escs._validation import InputError, RunError
    from escs.analysis.reproduction import reproduce
    from escs.analysis.robustness import Robustness, analyse
    from escs.analysis.study import Study, run_study
    from escs.analysis.survey import Survey, SurveyResult, plan_survey, run_survey, survey_rows
    from escs.analysis.sweep import (
        SweepGrid,
        SweepResult,
        load_grid,
        parse_grid,
        read_dataset,
        run_sweep,
    )
    from escs.decision.batch import Evaluation, evaluate
    from escs.decision.pipeline import Decision, OptionOutcome, Scenario, decide, evaluate_options
    from escs.decision.policies import (
        POLICIES,
        Choice,
        Deontological,
        Maximin,
        OptionLike,
        OptionView,
        Utilitarian,
        VectorisedPolicy,
        available_policies,
        choose,
        resolve_policy,
        vectorised_policies,
    )
    from escs.decision.stages import STAGES, ContactFacts, CrashResult
    from escs.model.cost import deformation_cost, factorial_squared, pedestrian_cost, utility_cost
    from escs.model.crash import barrier_crash, fit_stiffness, peak_deformation
    from escs.model.dynamics import braking_outcome, impact_speed, simulate, stopping_distance
    from escs.model.severity import memberships
    from escs.parameters import (
        CONVENTIONS,
        PAPER,
        CrashModel,
        FuzzyUniverse,
        LongitudinalControl,
        ModelParameters,
        Vehicle,
    )
    from escs.planning.commonroad import (
        CommonRoadDocument,
        CommonRoadSituation,
        load_commonroad,
        parse_commonroad,
        read_commonroad,
        situation_of,
    )
    from escs.planning.planner import (
        Candidate,
        Contact,
        Obstacle,
        Plan,
        PlanScenario,
        Road,
        figure_1_scenario,
        plan,
        plan_reference,
        steering_grid,
    )
    from escs.planning.scenario_file import load_scenario, parse_scenario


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
    "STAGES",
    "Candidate",
    "Choice",
    "CommonRoadDocument",
    "CommonRoadSituation",
    "Contact",
    "ContactFacts",
    "CrashModel",
    "CrashResult",
    "Decision",
    "Deontological",
    "Evaluation",
    "FuzzyUniverse",
    "InputError",
    "LongitudinalControl",
    "Maximin",
    "ModelParameters",
    "Obstacle",
    "OptionLike",
    "OptionOutcome",
    "OptionView",
    "Plan",
    "PlanScenario",
    "Road",
    "Robustness",
    "RunError",
    "Scenario",
    "Study",
    "Survey",
    "SurveyResult",
    "SweepGrid",
    "SweepResult",
    "Trajectory",
    "Utilitarian",
    "VectorisedPolicy",
    "Vehicle",
    "__version__",
    "analyse",
    "available_policies",
    "barrier_crash",
    "braking_outcome",
    "choose",
    "decide",
    "deformation_cost",
    "evaluate",
    "evaluate_options",
    "factorial_squared",
    "figure_1_scenario",
    "fit_stiffness",
    "impact_speed",
    "lane_changes",
    "load_candidates",
    "load_commonroad",
    "load_grid",
    "load_scenario",
    "memberships",
    "parse_commonroad",
    "parse_grid",
    "parse_scenario",
    "peak_deformation",
    "pedestrian_cost",
    "plan",
    "plan_reference",
    "plan_survey",
    "read_commonroad",
    "read_dataset",
    "reproduce",
    "resolve_policy",
    "run_study",
    "run_survey",
    "run_sweep",
    "simulate",
    "situation_of",
    "steering_grid",
    "stopping_distance",
    "survey_rows",
    "utility_cost",
    "vectorised_policies",
]
