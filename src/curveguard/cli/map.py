"""``curveguard profile | match``: the road from the map, and GPS traces matched onto it."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from curveguard._io import OutputFolder
from curveguard.cli._common import err, out
from curveguard.errors import CurveguardError, InputError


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
    from curveguard.road.route import profile_along, route_via, write_profile_csv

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
    write_profile_csv(out_csv, route)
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
    from curveguard.matching.output import (
        MATCH_SUFFIXES,
        MatchOutcome,
        output_names,
        write_match,
        write_match_summary,
    )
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
        outcomes: list[MatchOutcome] = []
        for path, name in zip(gps_files, names, strict=True):
            fixes_csv, route_csv, geojson = (folder.stage(f"{name}{suffix}") for suffix in MATCH_SUFFIXES)
            try:
                fixes, matched, note = write_match(net, path, (fixes_csv, route_csv, geojson), params)
                folder.commit()
                outcomes.append(MatchOutcome(path.name, True, fixes, matched, note))
                said = f"{path.name}: {matched} of {fixes} fixes matched; {note} → {out_dir / name}.csv"
                out.print(said, markup=False)
            except CurveguardError as exc:
                failures += 1
                outcomes.append(MatchOutcome(path.name, False, message=str(exc)))
                err.print(f"curveguard: error: {exc}")
                folder.discard()
        if len(gps_files) > 1:
            write_match_summary(folder.stage("summary.csv"), outcomes)
            folder.commit()
    if failures:
        raise typer.Exit(2)


def register(app: typer.Typer, panel: str) -> None:
    app.command("profile", rich_help_panel=panel)(profile)
    app.command("match", rich_help_panel=panel)(match_cmd)
