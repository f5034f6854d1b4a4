"""Many rides at once: each ride analysed as a task on Dask distributed (a ``LocalCluster`` of
single-threaded worker processes by default, or the cluster at a scheduler's address: the same
code), into ``OUT/<ride>/``; then the season's table and page from every ride's outputs.

Resumable: a ride's folder is committed at once with its ``ride.json`` (the summary row, every
curve's pass, :mod:`curveguard.pipeline.season`, and the settings it was analysed with), so a ride
whose ``ride.json`` exists with the same settings is complete and is not analysed again. One ride
that fails is reported in one line and the rest go on; the table lists it with its error. Dask is
used rather than a process pool of our own because a set of rides outgrows one machine:
``--scheduler`` sends the same tasks to a cluster.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from curveguard._io import OutputFolder, atomic_open
from curveguard.errors import CurveguardError, OutputError
from curveguard.pipeline.analyze import AnalyzeOptions

RIDE_JSON = "ride.json"
SUMMARY_CSV = "summary.csv"
SEASON_HTML = "season.html"


@dataclass(frozen=True)
class RideTask:
    """What one ride's task needs (picklable: it travels to a worker)."""

    name: str
    ride: Path
    out_dir: Path
    map_path: Path
    dem_path: Path | None = None
    options: AnalyzeOptions = field(default_factory=AnalyzeOptions)
    overlay: bool = False

    def settings(self) -> dict[str, str]:
        """What the analysis depends on: the ride's files (name, size, time of change), the map, the
        DEM, the options and the version; a stored ride with other settings is redone."""
        from importlib.metadata import version

        files = [self.ride] if self.ride.is_file() else sorted(p for p in self.ride.iterdir() if p.is_file())
        stamp = ";".join(f"{p.name}:{p.stat().st_size}:{p.stat().st_mtime_ns}" for p in files)
        dem = "" if self.dem_path is None else str(self.dem_path.resolve())
        return {
            "ride": str(self.ride.resolve()), "files": stamp, "map": str(self.map_path.resolve()), "dem": dem,
            "options": repr(self.options), "overlay": str(self.overlay), "version": version("curveguard"),
        }  # fmt: skip

    def done(self) -> bool:
        record = read_ride_record(self.out_dir)
        return record is not None and record.get("settings") == self.settings()


@dataclass(frozen=True)
class RideOutcome:
    name: str
    status: str
    """"analysed", "done earlier" or "failed"."""
    out_dir: Path
    error: str = ""


def analyze_one(task: RideTask) -> RideOutcome:
    """Analyse one ride into its folder, with its ``ride.json``; an error becomes a failed outcome
    (one line), never an exception, so that the batch goes on."""
    if task.done():
        return RideOutcome(task.name, "done earlier", task.out_dir)
    try:
        _analyze(task)
    except CurveguardError as exc:  # the user's input: its own one line
        return RideOutcome(task.name, "failed", task.out_dir, _first_line(exc))
    except Exception as exc:  # anything else fails this ride alone, named by its type
        return RideOutcome(task.name, "failed", task.out_dir, f"{type(exc).__name__}: {_first_line(exc)}")
    return RideOutcome(task.name, "analysed", task.out_dir)


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _analyze(task: RideTask) -> None:
    from curveguard.pipeline.analyze import analyze_ride
    from curveguard.pipeline.season import curve_passes, summarise_ride
    from curveguard.report.outputs import analysis_folder, write_outputs
    from curveguard.report.overlay import overlay_to
    from curveguard.road.curves import find_curves
    from curveguard.sources.ride import find_ride

    ride = find_ride(task.ride)
    vehicle = ride.config.vehicle
    with analysis_folder(task.out_dir, ride) as folder:
        sink = overlay_to(folder.stage("overlay.mp4")) if task.overlay and ride.video is not None else None
        analysis = analyze_ride(
            task.ride, task.map_path, task.dem_path, options=task.options, frame_sink=sink, progress=False
        )
        write_outputs(analysis, folder)
        tl = analysis.timeline()
        curves = find_curves(analysis.route.profile, vehicle)
        passes = curve_passes(tl, curves, ax_max_mps2=vehicle.ax_max, ay_max_mps2=vehicle.ay_max)
        row = summarise_ride(task.name, tl, passes)
        record = {
            "summary": row.to_dict(),
            "passes": [asdict(p) for p in passes],
            "vehicle": {"ax_max_mps2": vehicle.ax_max, "ay_max_mps2": vehicle.ay_max},
            "source": str(task.ride),
            "settings": task.settings(),
        }
        with open(folder.stage(RIDE_JSON), "w", encoding="utf-8") as fh:
            json.dump(_finite(record), fh, indent=1, allow_nan=False)
            fh.flush()
            os.fsync(fh.fileno())
        folder.commit()


def run_tasks(
    tasks: list[RideTask],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    processes: bool = True,
    on_done: Callable[[RideOutcome], None] | None = None,
) -> list[RideOutcome]:
    """Each task on Dask distributed, in the order they finish; ``on_done`` hears each outcome.
    ``workers``: the ``LocalCluster``'s single-threaded workers (default: one per core);
    ``scheduler``: a running cluster's address instead; ``processes=False``: threads in this
    process (a cluster of one, for tests and small sets)."""
    from dask.distributed import Client, LocalCluster, as_completed

    todo = [t for t in tasks if not t.done()]
    done = [RideOutcome(t.name, "done earlier", t.out_dir) for t in tasks if t not in todo]
    for outcome in done:
        if on_done:
            on_done(outcome)
    if not todo:
        return done
    n = max(1, min(workers or len(os.sched_getaffinity(0)) or 1, len(todo)))
    cluster = None
    try:
        if scheduler is None:
            cluster = LocalCluster(
                n_workers=n, threads_per_worker=1, processes=processes, dashboard_address=None
            )
        client = Client(scheduler or cluster)
    except (OSError, TimeoutError, ValueError) as exc:
        if cluster is not None:
            cluster.close()
        where = f"the scheduler at {scheduler}" if scheduler else "a local Dask cluster"
        raise OutputError(f"could not start {where}: {_first_line(exc)}") from None
    try:
        with client:
            futures = {client.submit(analyze_one, t, pure=False): t for t in todo}
            for fut in as_completed(futures):
                try:
                    outcome = fut.result()
                except Exception as exc:  # a worker lost: that ride fails, the rest go on
                    t = futures[fut]
                    why = f"{type(exc).__name__}: {_first_line(exc)}"
                    outcome = RideOutcome(t.name, "failed", t.out_dir, why)
                done.append(outcome)
                if on_done:
                    on_done(outcome)
    finally:
        if cluster is not None:
            cluster.close()
    return done


def _finite(value: Any) -> Any:
    """``value`` with NaN and ±∞ as None (JSON's null): a ``ride.json`` other tools can read."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return value


RECORD_KEYS = ("summary", "passes", "vehicle", "settings")


def read_ride_record(out_dir: Path) -> dict[str, Any] | None:
    """A ride's ``ride.json`` (None where there is none or it cannot be read)."""
    path = out_dir / RIDE_JSON
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    complete = isinstance(record, dict) and all(k in record for k in RECORD_KEYS)
    return record if complete else None


SUMMARY_COLUMNS = (
    "ride", "status", "start_utc", "km", "minutes", "curves", "dangerous", "caution", "danger",
    "judged_share", "fastest_ratio", "fastest_radius_m", "fastest_speed_kmh", "error",
)  # fmt: skip
"""The columns of ``summary.csv``: one row per ride (DESIGN §5)."""


def write_summary(path: Path, outcomes: list[RideOutcome]) -> list[dict[str, Any]]:
    """``summary.csv`` (atomically), one row per ride in name order; returns the rows."""
    import csv

    rows = []
    for o in sorted(outcomes, key=lambda o: o.name):
        record = read_ride_record(o.out_dir) if o.status != "failed" else None
        error = o.error or ("" if record is not None else f"{o.out_dir / RIDE_JSON}: missing or incomplete")
        row: dict[str, Any] = {"ride": o.name, "status": "failed" if record is None else "ok", "error": error}
        if record is not None:
            row.update(record["summary"])
        rows.append(row)
    with atomic_open(path) as fh:
        w = csv.DictWriter(fh, fieldnames=SUMMARY_COLUMNS, lineterminator="\n", extrasaction="ignore")
        w.writeheader()
        for row in rows:
            w.writerow({k: _cell(row.get(k, "")) for k in SUMMARY_COLUMNS})
    return rows


def _cell(value: Any) -> Any:
    """A table cell: a number to 4 decimals, nothing for an unknown one (NaN, None)."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    return f"{value:.4f}".rstrip("0").rstrip(".") if isinstance(value, float) else value


def season_folder(out_dir: Path) -> OutputFolder:
    """The batch's own folder: its table and page are its outputs (rides' folders lie inside)."""
    return OutputFolder(out_dir, owned=(SUMMARY_CSV, SEASON_HTML))


def analyze_season(
    rides: list[Path],
    out_dir: Path,
    map_path: Path,
    dem_path: Path | None = None,
    *,
    options: AnalyzeOptions | None = None,
    overlay: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    on_start: Callable[[int], None] | None = None,
    on_done: Callable[[RideOutcome], None] | None = None,
) -> tuple[list[RideOutcome], dict[str, Path]]:
    """Every ride among ``rides`` (:func:`curveguard.sources.ride.find_rides`) analysed into
    ``out_dir/<ride>/`` as a task on Dask (:func:`run_tasks`), then ``summary.csv`` and
    ``season.html`` written together; returns the outcomes and those two paths. ``on_start`` hears
    the number of rides before any work; the folder is checked and locked first."""
    from curveguard.report.season import write_season_page
    from curveguard.sources.ride import find_rides

    out_dir, map_path = out_dir.resolve(), map_path.resolve()  # the same paths on every worker
    dem_path = None if dem_path is None else dem_path.resolve()
    found = find_rides(rides, skip=out_dir)
    opts = options or AnalyzeOptions()
    tasks = [
        RideTask(name, path.resolve(), out_dir / name, map_path, dem_path, opts, overlay)
        for name, path in found.items()
    ]
    with season_folder(out_dir) as folder:
        if on_start:
            on_start(len(tasks))
        outcomes = run_tasks(tasks, workers=workers, scheduler=scheduler, on_done=on_done)
        rows = write_summary(folder.stage(SUMMARY_CSV), outcomes)
        write_season_page(folder.stage(SEASON_HTML), rows, out_dir)
        paths = folder.commit()
    return outcomes, paths
