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
    from curveguard.planning.ocp import PlannerOptions, Transcription


@dataclass(frozen=True)
class Fatrop:
    name: str = "fatrop"
    warm_duals: bool = False
    native_stdout: bool = True

    def check(self, options: PlannerOptions) -> None:
        if math.isfinite(options.deadline_s):
            raise InputError("FATROP takes no deadline here: use IPOPT for a live loop")

    def nlp_options(self, tr: Transcription, warm: bool) -> dict[str, Any]:
        from curveguard.planning import model
        from curveguard.planning.ocp import N_TERMINAL, NV, SLACK_NAMES

        N = tr.N
        return {
            "print_time": False,
            "structure_detection": "manual",
            "N": N,
            "nx": [model.NX] * (N + 1),
            "nu": [NV] * N + [len(SLACK_NAMES)],
            "ng": [model.NX] + [tr.n_path] * (N - 1) + [tr.n_path + N_TERMINAL],
            "fatrop.print_level": 0,
            "fatrop.max_iter": tr.options.max_iter,
            "fatrop.tol": tr.options.tol,
        }

    def status(self, stats: dict[str, Any]) -> SolveStatus:
        if stats.get("success"):
            return SolveStatus.OPTIMAL
        if "iter" in str(stats.get("return_status", "")).lower():
            return SolveStatus.ITERATION_LIMIT
        return SolveStatus.FAILED


FATROP = Fatrop()
