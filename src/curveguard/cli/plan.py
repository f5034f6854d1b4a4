"""``curveguard plan``: one optimal-control solve and its warning level."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from curveguard.cli._common import WARNING_HELP, finite
from curveguard.planning.backends import backend, names

if TYPE_CHECKING:
    from curveguard.planning import PlanSolution

styled = Console()
_LEVEL_STYLE = {"safe": "bold green", "caution": "bold yellow", "danger": "bold red"}


def _summary(sol: PlanSolution, level: str, title: str) -> Table:
    table = Table(title=title, show_header=False)
    table.add_column("key", style="bold")
    table.add_column("value")
    table.add_row("level", f"[{_LEVEL_STYLE.get(level, 'bold')}]{level}[/]")
    table.add_row("status", f"{sol.status} ({sol.solver_status})" if sol.solver_status else sol.status)
    table.add_row("jerk now j_x*(0)", f"{sol.jerk_now_mps3:+.3f} m/s³")
    table.add_row("lowest jerk", f"{sol.jerk_min_mps3:+.3f} m/s³")
    table.add_row("travel time", f"{sol.travel_time_s:.2f} s over {sol.s_m[-1]:.0f} m")
    table.add_row("objective", f"{sol.objective:.4f}")
    table.add_row("peak roll", f"{math.degrees(float(abs(sol.state('roll')).max())):.1f}°")
    table.add_row("solve", f"{sol.solve_time_s * 1000:.0f} ms, {sol.iterations} iterations")
    broken = {k: v for k, v in sol.violations.items() if v > 0}
    table.add_row("limits broken", ", ".join(f"{k} by {v:.3g}" for k, v in broken.items()) or "none")
    return table


def _plot(sol: PlanSolution, level: str, thresholds: Any, path: Path, title: str) -> None:
    from curveguard.report.plots import plan_figure, save_figure

    save_figure(plan_figure(sol, level, thresholds, title=title), path)


def plan(
    scenario: Annotated[Path, typer.Option("--scenario", help="Scenario JSON (DESIGN §4).")],
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as one JSON object.")] = False,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Write the plan's figure (PNG, SVG, PDF).")
    ] = None,
    solver: Annotated[str, typer.Option(help=f"NLP solver: {' or '.join(names())}.")] = "ipopt",
    warning: Annotated[list[str] | None, typer.Option("--warning", help=WARNING_HELP)] = None,
) -> None:
    """Solve one optimal control problem and class its warning level."""
    from curveguard.planning import Planner, PlannerOptions
    from curveguard.planning.scenario import load_scenario_file, parse_scenario
    from curveguard.warning import UNKNOWN, WarningConfig, assess
    from curveguard.warning.rule import overrides_from_text

    backend(solver)  # an unknown name fails here, with the choices
    config = WarningConfig.from_dict(overrides_from_text(warning))
    problem, options = parse_scenario(load_scenario_file(scenario), PlannerOptions(solver=solver))
    sol = Planner(options).solve(problem)
    judged = assess(sol, config)
    level = UNKNOWN if judged is None else str(judged)
    if plot is not None:
        _plot(sol, level, config.thresholds, plot, scenario.stem)
    if as_json:
        from curveguard.planning.scenario import solution_to_json

        sys.stdout.write(json.dumps(finite(solution_to_json(sol, level))) + "\n")
    else:
        styled.print(_summary(sol, level, f"plan: {scenario}"))
        if plot is not None:
            styled.print(f"figure written to {plot}", markup=False)


def register(app: typer.Typer, panel: str) -> None:
    app.command("plan", rich_help_panel=panel)(plan)
