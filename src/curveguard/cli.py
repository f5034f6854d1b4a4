"""The ``curveguard`` command line: parse, call the library, map errors to exit codes.

Every failure a user can cause is printed as one line, ``curveguard: error: …``, on stderr, with a
non-zero exit status (2 for bad input, 3 for a solver that could not run).
"""

from __future__ import annotations

import csv
import json
import math
import signal
import sys
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from curveguard._io import OutputFolder, atomic_open
from curveguard.errors import CurveguardError, InputError
from curveguard.planning import Planner, PlannerOptions, PlanSolution
from curveguard.planning.backends import backend, names
from curveguard.planning.scenario import load_scenario_file, parse_scenario, solution_to_json

app = typer.Typer(
    name="curveguard",
    help="Curve warning for motorcycles: plan the road ahead and warn when it needs hard braking now.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
from curveguard.cli_learn import register as _register_learning  # noqa: E402
from curveguard.cli_sim import dataset_app, sim_app  # noqa: E402

app.add_typer(sim_app, name="sim")
app.add_typer(dataset_app, name="dataset")
_register_learning(app)
err = Console(stderr=True)
out = Console()


def _version(value: bool) -> None:
    if value:
        from importlib.metadata import version

        out.print(f"curveguard {version('curveguard')}", markup=False, highlight=False)
        raise typer.Exit()


@app.callback()
def _root(
    _show_version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit."),
    ] = False,
) -> None:
    """Curve warning for motorcycles: plan the road ahead and warn when it needs hard braking now."""


_LEVEL_STYLE = {"safe": "bold green", "caution": "bold yellow", "danger": "bold red"}


def _finite(obj: Any) -> Any:
    """JSON has no NaN: non-finite numbers become null."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_finite(v) for v in obj]
    return obj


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


def _write_json(data: dict[str, Any], path: Path) -> None:
    with atomic_open(path) as fh:
        json.dump(_finite(data), fh, indent=1)
        fh.write("\n")


def _plot(sol: PlanSolution, level: str, thresholds: Any, path: Path, title: str) -> None:
    from curveguard.report.plots import plan_figure, save_figure

    save_figure(plan_figure(sol, level, thresholds, title=title), path)


_WARNING_HELP = (
    "A warning setting KEY=VALUE (repeatable): danger_mps3, caution_mps3, brake_floor_mps2, "
    "brake_window_s, act_within_s, act_accel_for_s, limits=lane_left,lane_right,gg, … (DESIGN §5)."
)


@app.command()
def plan(
    scenario: Annotated[Path, typer.Option("--scenario", help="Scenario JSON (DESIGN §4).")],
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as one JSON object.")] = False,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Write the plan's figure (PNG, SVG, PDF).")
    ] = None,
    solver: Annotated[str, typer.Option(help=f"NLP solver: {' or '.join(names())}.")] = "ipopt",
    warning: Annotated[list[str] | None, typer.Option("--warning", help=_WARNING_HELP)] = None,
) -> None:
    """Solve one optimal control problem and class its warning level."""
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
        sys.stdout.write(json.dumps(_finite(solution_to_json(sol, level))) + "\n")
    else:
        out.print(_summary(sol, level, f"plan: {scenario}"))
        if plot is not None:
            out.print(f"figure written to {plot}", markup=False)


@app.command()
def demo(
    out_dir: Annotated[Path, typer.Option("--out", help="Folder for the ride and its analysis.")] = Path(
        "out/demo"
    ),
    seconds: Annotated[float, typer.Option(help="Length of the simulated ride, s.")] = 60.0,
    warning: Annotated[list[str] | None, typer.Option("--warning", help=_WARNING_HELP)] = None,
) -> None:
    """The main job on the embedded default: a simulated ride on the bundled Écrins mountain road,
    analysed end to end (video, LNet/RNet, map matching, road profile, planning, warnings)."""
    from curveguard.pipeline.demo import run_demo
    from curveguard.warning.rule import WarningConfig, overrides_from_text

    given = overrides_from_text(warning)
    WarningConfig.from_dict(given)  # bad settings fail here, before any work
    result = run_demo(out_dir, seconds=seconds, warning=given)
    q, m = result["quality"], result["measure"]
    analysis = result["analysis"]
    table = Table(
        title="curveguard demo: a simulated ride on the Écrins mountain road (IGN)", show_header=False
    )
    table.add_row(
        "ride",
        f"{analysis.results[-1].time_s:.0f} s, {analysis.route.profile.length_m / 1000:.2f} km, "
        f"seed {result['seed']}",
    )
    table.add_row(
        "warnings shown",
        f"{len(analysis.warnings)} ({sum(w['level'] == 'danger' for w in analysis.warnings)} danger)",
    )
    table.add_row(
        "dangerous approaches (truth)",
        f"{m['warnable_dangerous']} warnable ({m['unwarnable_dangerous']} too early to warn); "
        f"danger in time, while braking at 2 m/s² after 1.5 s still mends them: {m['in_time']}; "
        f"late: {m['late']}; missed: {m['missed']}",
    )
    lead = m["lead_s_p5_median_p95"]
    table.add_row("median lead before the point of no return", f"{lead[1]:.1f} s" if lead else "–")
    table.add_row(
        "nuisance dangers",
        f"{m['nuisance']} over {m['clear_km']:.2f} km away from every dangerous or grey approach; "
        f"clearly safe approaches warned: {m['safe_warned']} of {m['clearly_safe_approaches']}",
    )
    table.add_row("judged", analysis.coverage.line())
    table.add_row("earlier measure", f"warned ≥ 3 s before entry: {q.warned} of {q.dangerous}")
    table.add_row("time per stage", ", ".join(f"{k} {v:.1f} s" for k, v in analysis.timings_s.items()))
    out.print(table)
    report, ride = escape(str(result["paths"]["report.html"])), escape(str(result["ride"]))
    out.print(f"report: [bold]{report}[/]  (ride folder: {ride})")


def _parse_via(text: str) -> tuple[float, float]:
    """``LAT,LON`` in degrees → (lon, lat)."""
    try:
        lat_s, lon_s = text.split(",")
        lat, lon = float(lat_s), float(lon_s)
    except ValueError:
        raise InputError(f"--via wants LAT,LON in degrees, got {text!r}") from None
    if not (-90 <= lat <= 90 and -180 <= lon <= 180):
        raise InputError(f"--via {text!r} is not a position on Earth (LAT,LON in degrees)")
    return lon, lat


@app.command()
def profile(
    map_file: Annotated[
        Path, typer.Option("--map", help="OSM file (.osm.pbf, .osm, .osm.bz2) or GIS line layer.")
    ],
    out_csv: Annotated[
        Path, typer.Option("--out", help="CSV to write: s,lat,lon,curvature,grade,width,speed_limit,way_id.")
    ],
    via: Annotated[
        list[str] | None,
        typer.Option("--via", help="A point the route passes, LAT,LON (give two or more, in order)."),
    ] = None,
    gps: Annotated[
        Path | None, typer.Option("--gps", help="A GPS track to match; its route is profiled.")
    ] = None,
    dem: Annotated[
        Path | None, typer.Option("--dem", help="Elevation model (GeoTIFF, ESRI ASCII, SRTM .hgt).")
    ] = None,
    ds: Annotated[float, typer.Option("--ds", help="Step between stations, m.")] = 1.0,
    country: Annotated[
        str | None, typer.Option(help="Country (ISO 3166-1 alpha-2) for default limits and traffic side.")
    ] = None,
    advisory: Annotated[
        bool, typer.Option("--advisory", help="Use tagged advisory speeds where lower than the limit.")
    ] = False,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Figure of the route and its profile (PNG, SVG, PDF).")
    ] = None,
) -> None:
    """The road profile along a route through the given points (SI units in the CSV)."""
    from curveguard.road.elevation import Dem
    from curveguard.road.maps import load_map
    from curveguard.road.route import profile_along, route_via

    if not ds > 0:
        raise InputError(f"--ds must be a positive number of metres, got {ds}")
    if (gps is None) == (not via):
        raise InputError("give the route either as --via points or as a --gps track (one of the two)")
    points = [_parse_via(v) for v in via or []]
    net = load_map(map_file, country=country)
    elevation = Dem.read(dem) if dem is not None else None
    note = ""
    if gps is not None:
        from curveguard.matching.along import profile_along_trace
        from curveguard.sources.gps import clean, read_gps

        trace, _ = clean(read_gps(gps))
        route, note = profile_along_trace(net, trace, ds_m=ds, dem=elevation, use_advisory=advisory)
    else:
        route = profile_along(net, route_via(net, points), ds_m=ds, dem=elevation, use_advisory=advisory)
    table = route.table()
    with atomic_open(out_csv) as fh:
        fh.write(",".join(table) + "\n")
        cols = list(table.values())
        for i in range(len(cols[0])):
            fh.write(
                f"{cols[0][i]:.2f},{cols[1][i]:.7f},{cols[2][i]:.7f},{cols[3][i]:.6f},{cols[4][i]:.5f},"
                f"{cols[5][i]:.2f},{cols[6][i]:.3f},{int(cols[7][i])}\n"
            )
    if plot is not None:
        from curveguard.report.plots import profile_figure, save_figure

        save_figure(profile_figure(route, title=map_file.name), plot)
    p = route.profile
    radius = 1 / max(float(np.abs(p.curvature).max()), 1e-9)
    out.print(
        f"{p.length_m:.0f} m, {p.n_samples} stations every {ds:g} m; tightest radius {radius:.0f} m; "
        f"smoothed for {route.jitter_note}; grade from {route.grade_source}"
        f"{' (no elevation data: flat)' if route.grade_source == 'flat' else ''}"
        f"{'; left-hand traffic, mirrored' if route.mirrored else ''}{'; ' + note if note else ''}"
        f" → {out_csv}",
        markup=False,
    )


@app.command("match")
def match_cmd(
    gps_files: Annotated[
        list[Path], typer.Argument(help="GPS files (GPX, FIT, NMEA, CSV, GoPro MP4 or raw GPMF).")
    ],
    map_file: Annotated[Path, typer.Option("--map", help="OSM file or GIS line layer.")],
    out_dir: Annotated[
        Path, typer.Option("--out", help="Folder for <stem>.csv, <stem>.route.csv, <stem>.geojson.")
    ],
    country: Annotated[str | None, typer.Option(help="Country (ISO alpha-2) for default limits.")] = None,
    sigma: Annotated[
        float | None, typer.Option(help="GPS noise σ, m (estimated from each trace if not given).")
    ] = None,
    radius: Annotated[float, typer.Option(help="Search radius for candidate roads, m.")] = 50.0,
) -> None:
    """Map-match GPS traces: per trace the matched edge of every fix and the route in travel order.
    Traces that share a stem are written under their whole file names; no output replaces an input."""
    from curveguard.matching.hmm import MatchParams
    from curveguard.matching.output import MATCH_SUFFIXES, output_names, write_match
    from curveguard.road.maps import load_map

    names = output_names(gps_files)
    files = [f"{n}{suffix}" for n in names for suffix in MATCH_SUFFIXES]
    files += ["summary.csv"] if len(gps_files) > 1 else []
    with OutputFolder(out_dir, protect=(*gps_files, map_file)) as folder:
        for name in files:
            folder.check_name(name)  # refused before any work where it would replace an input
        net = load_map(map_file, country=country)
        params = MatchParams(radius_m=radius, sigma_m=sigma)
        failures = 0
        summary = [("trace", "status", "fixes", "matched", "message")]
        for path, name in zip(gps_files, names, strict=True):
            targets = tuple(folder.stage(f"{name}{suffix}") for suffix in MATCH_SUFFIXES)
            try:
                fixes, matched, note = write_match(net, path, targets, params)  # type: ignore[arg-type]
                folder.commit()
                summary.append((path.name, "ok", str(fixes), str(matched), note))
                said = f"{path.name}: {matched} of {fixes} fixes matched; {note} → {out_dir / name}.csv"
                out.print(said, markup=False)
            except CurveguardError as exc:
                failures += 1
                summary.append((path.name, "failed", "", "", str(exc)))
                err.print(f"curveguard: error: {exc}", markup=False, highlight=False, soft_wrap=True)
                folder.discard()
        if len(gps_files) > 1:
            with atomic_open(folder.stage("summary.csv")) as fh:
                csv.writer(fh, lineterminator="\n").writerows(summary)
            folder.commit()
    if failures:
        raise typer.Exit(2)


INTERRUPTED = {130: "interrupted (SIGINT)", 143: "stopped (SIGTERM)"}


def _terminate(_signum: int, _frame: object) -> None:
    """SIGTERM as an orderly exit (status 143): the blocks that write outputs clean up behind it."""
    raise SystemExit(143)


def main() -> None:
    """Entry point: run the app, turning every user-facing error into one line and an exit code.
    (Usage errors are reported by the command-line parser itself, with exit status 2.) Ctrl-C
    exits 130 and SIGTERM 143, each with one line; neither leaves anything under an output's name
    that was not finished."""
    if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
        signal.signal(signal.SIGTERM, _terminate)
    try:
        app()
    except CurveguardError as exc:
        err.print(f"curveguard: error: {exc}", markup=False, highlight=False, soft_wrap=True)
        sys.exit(exc.exit_code)
    except SystemExit as exc:
        if exc.code in INTERRUPTED:
            said = f"curveguard: {INTERRUPTED[exc.code]}; outputs not finished were not written"
            err.print(said, markup=False, highlight=False, soft_wrap=True)
        raise


if __name__ == "__main__":
    main()
