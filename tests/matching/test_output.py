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
