"""Baselines for surf_env: the paper's ODE controller as a policy, a theta~-nudging extension,
no control and random policies, the evaluation by the paper's positional error (4.1)/(4.2), the
Table 1 sweep and stable-baselines3 training. See baselines/README.md for the commands."""

from .metrics import PAPER_TARGETS, mean_over_targets, positional_error
from .nudge_policy import NudgePolicy
from .ode_policy import OdeLaw, OdePolicy
from .simple_policies import ConstantPolicy, RandomPolicy

__all__ = [
    "PAPER_TARGETS",
    "ConstantPolicy",
    "NudgePolicy",
    "OdeLaw",
    "OdePolicy",
    "RandomPolicy",
    "mean_over_targets",
    "positional_error",
]
