"""The warning: one decision from a plan to a level (:mod:`~curveguard.warning.rule`), one policy
from the plans' levels to what the rider is shown (:mod:`~curveguard.warning.policy`), one
configuration of both (:class:`WarningConfig`)."""

from curveguard.warning.kinematics import time_to_brake_s, time_to_overspeed_s
from curveguard.warning.levels import UNKNOWN, Level, level_codes
from curveguard.warning.policy import WarningPolicy, WarningState
from curveguard.warning.rule import (
    PlanFacts,
    WarningConfig,
    assess,
    holds_danger,
    plan_facts,
    plan_level,
    time_to_act_s,
)
from curveguard.warning.screen import (
    Screen,
    ScreenFacts,
    clear_ahead,
    screen_facts,
    screens_under,
    steady_speed_mps,
)

__all__ = [
    "UNKNOWN",
    "Level",
    "PlanFacts",
    "Screen",
    "ScreenFacts",
    "WarningConfig",
    "WarningPolicy",
    "WarningState",
    "assess",
    "clear_ahead",
    "holds_danger",
    "level_codes",
    "plan_facts",
    "plan_level",
    "screen_facts",
    "screens_under",
    "steady_speed_mps",
    "time_to_act_s",
    "time_to_brake_s",
    "time_to_overspeed_s",
]
