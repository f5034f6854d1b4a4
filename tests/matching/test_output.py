"""The files of a match run: ``summary.csv`` read back row by row."""

from __future__ import annotations

import csv
from pathlib import Path

from curveguard.matching.output import SUMMARY_COLUMNS, MatchOutcome, write_match_summary


def test_the_summary_reads_back_one_row_per_trace(tmp_path: Path) -> None:
    outcomes = [
        MatchOutcome("ride.gpx", True, 812, 790, "2 fixes dropped, 1 gap"),
        MatchOutcome("broken.gpx", False, message='broken.gpx: not a GPX file ("<gpx><trk>")'),
    ]
    path = write_match_summary(tmp_path / "summary.csv", outcomes)
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == list(SUMMARY_COLUMNS) == ["trace", "status", "fixes", "matched", "message"]
    assert rows[1] == ["ride.gpx", "ok", "812", "790", "2 fixes dropped, 1 gap"]
    assert rows[2] == ["broken.gpx", "failed", "", "", 'broken.gpx: not a GPX file ("<gpx><trk>")']
    text = path.read_text()
    assert "\r" not in text and text.count("\n") == 3  # "\n" line ends, as before
    assert not list(tmp_path.glob(".*.tmp*"))


def test_the_geojson_text_is_the_encoders(tmp_path: Path) -> None:
    """The template writer gives ``json.dumps``'s bytes, on a matched Monaco drive and where a
    number is not finite (then the encoder itself writes it)."""
    import dataclasses
    import json

    import numpy as np

    from curveguard.matching.hmm import MatchParams
    from curveguard.matching.matcher import match
    from curveguard.matching.output import geojson, geojson_text
    from curveguard.road.osm import read_osm
    from curveguard.sim.traces import drive, random_route
    from tests.conftest import DATA

    net = read_osm(DATA / "monaco.osm.pbf")
    rng = np.random.default_rng(11)
    trace = drive(net, random_route(net, rng, 1500, 3000), rng, 12.0, 1.0, 5.0, 0.02).trace
    result = match(net, trace, MatchParams())
    assert result.route.size and result.matched.any()
    text = geojson_text(net, trace, result, np.arange(len(trace)) * 2)
    assert text == json.dumps(geojson(net, trace, result, np.arange(len(trace)) * 2))
    assert json.loads(text)["features"][-1]["properties"] == {"kind": "route"}
    odd = dataclasses.replace(trace, time_s=np.r_[trace.time_s[:-1], np.nan])
    assert geojson_text(net, odd, result) == json.dumps(geojson(net, odd, result))
    assert "NaN" in geojson_text(net, odd, result)
