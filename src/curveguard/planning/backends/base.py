"""What a solver backend is: the one seam between the transcribed problem and a solver.

As in rockit, the problem (:mod:`curveguard.planning.ocp`) is declared apart from the solver; a
backend owns everything solver-specific — its options, what it can honour (a deadline, a dual warm
start), where it prints, and how its own return status maps to :class:`SolveStatus` — so that a
third solver is one new module and one line in the registry (:mod:`curveguard.planning.backends`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal, Protocol

from curveguard.planning.status import SolveStatus

if TYPE_CHECKING:
    from curveguard.planning.ocp import PlannerOptions, Transcription

Mode = Literal["cold", "warm", "step"]
"""What a solve starts from and how far it goes: ``cold`` (from the road-only guess, to convergence),
``warm`` (from the shifted previous plan, to convergence), ``step`` (from the shifted previous plan,
a bounded number of real-time iteration steps; only backends that :attr:`~SolverBackend.steps`)."""


class SolverBackend(Protocol):
    """A CasADi ``nlpsol`` plugin (or one per :data:`Mode`) behind the planner."""

    @property
    def name(self) -> str:
        """The name users choose it by (``--solver NAME``, ``PlannerOptions.solver``)."""
        ...

    @property
    def warm_duals(self) -> bool:
        """Whether a warm start may pass the previous solution's multipliers (else the primal only)."""
        ...

    @property
    def native_stdout(self) -> bool:
        """Whether its native code prints to stdout (the planner sends that to stderr)."""
        ...

    @property
    def steps(self) -> bool:
        """Whether a warm start first takes real-time iteration steps (mode ``step``), with a full
        warm solve only where they have not converged."""
        ...

    def plugin(self, mode: Mode) -> str:
        """The CasADi ``nlpsol`` plugin for a solve of this mode."""
        ...

    def check(self, options: PlannerOptions) -> None:
        """Raise :class:`~curveguard.errors.InputError` for options it cannot honour."""
        ...

    def nlp_options(self, tr: Transcription, mode: Mode) -> dict[str, Any]:
        """The ``nlpsol`` options for this transcription and mode."""
        ...

    def status(self, stats: dict[str, Any], mode: Mode) -> SolveStatus:
        """How a solve of this mode ended, from CasADi's ``stats()`` of the run."""
        ...
