"""FATROP: a structure-exploiting interior-point solver for optimal control (ships in CasADi's
wheel). It reads the stage structure of the transcription (§3 layout: per stage the gap, then the
path constraints); it takes a primal warm start only, and no deadline.

>>> FATROP.status({"success": True, "return_status": "Success"})
<SolveStatus.OPTIMAL: 'optimal'>
>>> FATROP.status({"success": False, "return_status": "Maximum iterations reached"})
<SolveStatus.ITERATION_LIMIT: 'iteration limit'>
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from curveguard.errors import InputError
from curveguard.planning.status import SolveStatus

if TYPE_CHECKING:
    from curveguard.planning.backends.base import Mode
    from curveguard.planning.ocp import PlannerOptions, Transcription


@dataclass(frozen=True)
class Fatrop:
    name: str = "fatrop"
    warm_duals: bool = False
    steps: bool = False
    native_stdout: bool = True

    def check(self, options: PlannerOptions) -> None:
        if math.isfinite(options.deadline_s):
            raise InputError("FATROP takes no deadline here: use IPOPT for a live loop")

    def nlp_options(self, tr: Transcription, mode: Mode) -> dict[str, Any]:
        return {
            "print_time": False,
            "structure_detection": "manual",
            **tr.stages,
            "fatrop.print_level": 0,
            "fatrop.max_iter": tr.options.max_iter,
            "fatrop.tol": tr.options.tol,
        }

    def plugin(self, mode: Mode) -> str:
        return self.name

    def status(self, stats: dict[str, Any], mode: Mode = "cold") -> SolveStatus:
        if stats.get("success"):
            return SolveStatus.OPTIMAL
        if "iter" in str(stats.get("return_status", "")).lower():
            return SolveStatus.ITERATION_LIMIT
        return SolveStatus.FAILED


FATROP = Fatrop()
