"""The live engine against the offline analysis, and its faults, on the host clock given explicitly
(no sockets, no sleeping: each datum "arrives" at its own time on the ride's clock)."""

from __future__ import annotations

import datetime as dt
import math
from pathlib import Path

import pytest

from curveguard.live.engine import GPS_LOST, OFF_MAP, LiveEngine, LiveOptions
from curveguard.live.imu import ImuDecoder
from curveguard.live.nmea import Fix, make_decoder
from curveguard.live.replay import ride_events
from curveguard.live.road import PLANNED, planned_road
from curveguard.live.run import LiveConfig
from curveguard.live.sound import onset
from curveguard.pipeline.analyze import Analysis
from curveguard.pipeline.stream import offline_planner
from curveguard.road.maps import load_map
from curveguard.sources.gps import clean, read_gps
from curveguard.warning import UNKNOWN
from tests.live.conftest import LIVE_STREAM


def _engine(ride: Path, planned: bool) -> LiveEngine:
    net = load_map(ride / "map.osm")
    road = planned_road(net, clean(read_gps(ride / "ride.gpx"))[0]) if planned else None
    planner = offline_planner(solver=LiveConfig.solver)  # the live path's own
    return LiveEngine(net, planner, planned=road, imu=True, stream=LIVE_STREAM)


def _run(engine: LiveEngine, ride: Path, protocol: str, until_s: float = math.inf) -> list:
    """Every line of the ride handed over at its own time; the frames computed."""
    events, _ = ride_events(ride, protocol)
    gps, imu = make_decoder(protocol), ImuDecoder()
    frames = []
    for e in events:
        if e.time_s > until_s:
            break
        for line in e.payload.decode().splitlines():
            if e.kind == "gps":
                fix = gps.feed(line)
                if fix is not None:
                    engine.add_fix(fix, e.time_s)
            else:
                sample = imu.feed(line)
                if sample is not None:
                    engine.add_imu(sample, e.time_s)
        frames += engine.poll(e.time_s)
    return frames


@pytest.mark.parametrize("protocol", ["gpsd"])  # NMEA: over the sockets, tests/live/test_run.py
def test_a_ride_fed_as_it_came_gives_the_analysis_levels(
    live_ride: Path, live_analysis: Analysis, protocol: str
) -> None:
    engine = _engine(live_ride, planned=True)
    frames = _run(engine, live_ride, protocol)
    offline = live_analysis.results
    assert engine.road is not None and engine.road.kind == PLANNED
    assert len(frames) >= len(offline) - 1
    pairs = list(zip(offline, frames, strict=False))
    assert all(abs(a.time_s - f.time_s) < 1e-9 for a, f in pairs)  # the same frame clock
    assert [a.level for a, _ in pairs] == [f.level for _, f in pairs]
    assert {a.level for a in offline} >= {"safe", "caution"}  # the ride has something to agree on
    assert engine.counts.late == 0 and engine.counts.waited_out == 0
    if protocol == "gpsd":  # full precision in: the very same plans
        assert all(a.jerk_now_mps3 == f.result.jerk_now_mps3 or math.isnan(a.jerk_now_mps3) for a, f in pairs)


def test_the_most_probable_path_follows_a_single_road(live_ride: Path, live_analysis: Analysis) -> None:
    engine = _engine(live_ride, planned=False)
    frames = _run(engine, live_ride, "gpsd")
    assert engine.counts.roads_built >= 1 and engine.road is not None
    judged = [f for f in frames if f.level != UNKNOWN]
    assert len(judged) > 0.8 * len(frames)
    same = sum(a.level == f.level for a, f in zip(live_analysis.results, frames, strict=False))
    assert same > 0.7 * len(frames)  # another road profile (no track elevation, other ends): close, not equal


def test_gps_lost_is_unknown_within_two_seconds_and_said_once(live_ride: Path) -> None:
    engine = _engine(live_ride, planned=True)
    frames = _run(engine, live_ride, "gpsd", until_s=12.0)
    last_fix = engine.clock(12.0)  # the last fix's time: it arrived at 12.0 on this clock
    assert any(f.result is not None and f.result.gps_valid for f in frames)
    # nothing more arrives: the host clock runs on, the frames tick on it
    after = []
    for k in range(1, 60):
        after += engine.poll(12.0 + 0.1 * k)
    assert after, "frames must go on without fixes"
    lost = [f for f in after if f.status == GPS_LOST]
    assert lost and lost[0].time_s <= last_fix + 2.0 + 1e-9
    assert all(f.level == UNKNOWN for f in lost)
    assert all(f.level != "safe" for f in after if f.time_s > last_fix + 1.6)
    tones = []
    prev = frames[-1]
    for f in after:
        tones.append(onset(prev.level, f.level, prev.status, f.status, GPS_LOST))
        prev = f
    assert [t for t in tones if t == UNKNOWN] == [UNKNOWN]


def test_a_rider_off_the_map_is_told_so(live_ride: Path) -> None:
    planner = offline_planner(solver=LiveConfig.solver)
    engine = LiveEngine(load_map(live_ride / "map.osm"), planner, stream=LIVE_STREAM)
    t0 = dt.datetime(2025, 6, 21, 8, 0, tzinfo=dt.UTC)
    frames = []
    for k in range(6):  # riding north 20 m/s, 5 km from the road
        fix = Fix(t0 + dt.timedelta(seconds=k), 45.1 + k * 20 / 111e3, 6.5, 20.0, 0.0)
        engine.add_fix(fix, float(k))
        frames += engine.poll(float(k))
    assert frames and all(f.level == UNKNOWN for f in frames)
    assert any(f.status.startswith(OFF_MAP) for f in frames)


def test_data_for_a_frame_already_computed_are_counted_late(live_ride: Path) -> None:
    engine = _engine(live_ride, planned=True)
    _run(engine, live_ride, "gpsd", until_s=4.0)
    assert engine.utc0 is not None
    engine.add_fix(Fix(engine.utc0 + dt.timedelta(seconds=1.5), 45.0, 6.0, 20.0, 0.0), 4.0)
    assert engine.counts.late == 1


def test_options_are_checked() -> None:
    with pytest.raises(Exception, match="positive"):
        LiveOptions(rate_hz=0.0)


def test_behind_its_frames_the_loop_plans_only_the_newest(live_ride: Path) -> None:
    engine = _engine(live_ride, planned=True)
    _run(engine, live_ride, "gpsd", until_s=5.0)  # on time
    planned_before = engine.counts.frames - engine.counts.skipped
    events, _ = ride_events(live_ride, "gpsd")
    gps, imu = make_decoder("gpsd"), ImuDecoder()
    for e in events:  # the next 3 s arrive while the loop was busy: all at 8.0 s
        if 5.0 < e.time_s <= 8.0:
            for line in e.payload.decode().splitlines():
                if e.kind == "gps" and (fix := gps.feed(line)) is not None:
                    engine.add_fix(fix, 8.0)
                elif e.kind == "imu" and (sample := imu.feed(line)) is not None:
                    engine.add_imu(sample, 8.0)
    late = engine.poll(8.0)
    assert len(late) >= 25
    assert all(f.status in ("behind", "unknown") or f.level == UNKNOWN for f in late[:-1])
    assert late[-1].status not in ("behind",) and late[-1].result is not None
    assert engine.counts.skipped == len(late) - 1 and planned_before > 0
