"""``curveguard live`` over real local sockets: a replayed ride through the TCP and UDP sources and
the parsers gives the offline analysis's levels; bad lines are skipped and counted; the record is
a ride folder ``analyze`` reads; the dashboard follows the ride in a real browser."""

from __future__ import annotations

import json
import math
import socket
import threading
from pathlib import Path

import pytest

from curveguard.live.replay import ReplayServer, ride_events
from curveguard.live.run import LiveConfig, run_live
from curveguard.pipeline.analyze import Analysis
from tests.browser import local_page
from tests.live.conftest import LIVE_STREAM


def _replay_config(ride: Path, server: ReplayServer, **kw: object) -> LiveConfig:
    base = dict(
        map_path=ride / "map.osm", gps=server.gps_url, imu="udp://127.0.0.1:0", route=ride / "ride.gpx",
        sound="off", status_line=False, clock_rate=server.speed, plan_hz=1.0 / LIVE_STREAM.plan_period_s,
        # a loaded machine must not change what is compared
        deadline_s=10.0, wait_s=3.0, catch_up=False, keep_frames=True,
    )  # fmt: skip
    base.update(kw)
    return LiveConfig(**base)  # type: ignore[arg-type]


def test_a_replayed_ride_gives_the_analysis_levels_and_a_record_analyze_reads(
    live_ride: Path, live_analysis: Analysis, tmp_path: Path
) -> None:
    server = ReplayServer(live_ride, speed=2.0, protocol="nmea")
    summary = run_live(_replay_config(live_ride, server, record=tmp_path / "rec"), replay=server)
    offline = live_analysis.results
    assert summary.frames >= len(offline) - 1
    pairs = list(zip(offline, summary.results, strict=False))
    differ = [(a.time_s, a.level, f.level) for a, f in pairs if a.level != f.level and not f.missed_deadline]
    assert differ == []
    assert summary.counts["late"] == 0 and summary.counts["malformed_gps_lines"] == 0, summary.counts
    riding = [tone for t, tone in summary.tones if t <= offline[-1].time_s]
    assert riding and set(riding) <= {"caution", "danger"}
    after = [tone for t, tone in summary.tones if t > offline[-1].time_s]
    assert after in ([], ["unknown"])  # the replay's end: the GPS lost
    # the record: a ride folder without a camera, analysed like any other
    from curveguard.pipeline.analyze import analyze_ride

    names = sorted(p.name for p in (tmp_path / "rec").iterdir())
    assert names == ["gps.nmea", "imu.csv", "levels.csv"]
    again = analyze_ride(tmp_path / "rec", live_ride / "map.osm", progress=False)
    assert abs(len(again.results) - len(offline)) <= 1
    levels = (tmp_path / "rec" / "levels.csv").read_text().splitlines()
    assert len(levels) == summary.frames + 1 and levels[0].startswith("utc,time,level,status")


def test_the_live_planner_gives_the_converged_levels(live_ride: Path, live_analysis: Analysis) -> None:
    """The live path's real-time iterations against IPOPT's converged plans, frame by frame, on the
    same ride analysed offline: the same levels."""
    from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride

    converged = analyze_ride(
        live_ride, live_ride / "map.osm", options=AnalyzeOptions(stream=LIVE_STREAM), progress=False
    )
    assert LiveConfig.solver == "rti"
    pairs = list(zip(converged.results, live_analysis.results, strict=True))
    assert [a.level for a, _ in pairs] == [b.level for _, b in pairs]
    planned = [(a, b) for a, b in pairs if math.isfinite(a.jerk_now_mps3) and math.isfinite(b.jerk_now_mps3)]
    assert len(planned) > 10
    assert max(abs(a.jerk_now_mps3 - b.jerk_now_mps3) for a, b in planned) < 0.02


def _serve_once(payload: bytes) -> tuple[socket.socket, threading.Thread]:
    """A TCP server on 127.0.0.1 that sends ``payload`` to its first client and keeps it open."""
    server = socket.create_server(("127.0.0.1", 0))
    done = threading.Event()

    def run() -> None:
        conn, _ = server.accept()
        with conn:
            conn.sendall(payload)
            done.wait(60.0)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.done = done  # type: ignore[attr-defined]
    return server, thread


def test_malformed_sentences_are_skipped_and_counted(live_ride: Path) -> None:
    events, _ = ride_events(live_ride, "nmea")
    garbage = [b"$GPRMC,garbage*00", b"\x00\xff\xfe binary noise", b"$GPGGA,123519,4807.038,N*47"]
    lines: list[bytes] = []
    for k, e in enumerate(e for e in events if e.kind == "gps"):
        lines.append(e.payload)
        lines.append(garbage[k % 3] + b"\r\n")
    server, thread = _serve_once(b"".join(lines))
    port = server.getsockname()[1]
    try:
        config = LiveConfig(
            live_ride / "map.osm", f"tcp://127.0.0.1:{port}", route=live_ride / "ride.gpx", sound="off",
            status_line=False, seconds=12.0, deadline_s=10.0, catch_up=False, plan_hz=2.0, keep_frames=True,
        )  # fmt: skip
        summary = run_live(config)
    finally:
        thread.done.set()  # type: ignore[attr-defined]
        thread.join(5.0)
        server.close()
    fixes = sum(e.kind == "gps" for e in events)
    assert summary.counts["malformed_gps_lines"] == fixes
    assert summary.counts["fixes"] == fixes
    assert summary.levels.get("safe", 0) + summary.levels.get("caution", 0) > 0.5 * summary.frames


def test_the_command_line_runs_a_replay(live_ride: Path, tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from curveguard.cli import app

    out = tmp_path / "summary.json"
    args = [
        "live", "--map", str(live_ride / "map.osm"), "--replay", str(live_ride), "--speed", "4",
        "--seconds", "6", "--sound", "off", "--no-status", "--summary-json", str(out), "--plan-hz", "2",
    ]  # fmt: skip
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    data = json.loads(out.read_text())
    assert data["frames"] >= 60 and "latency_p99_ms" in data
    assert "frames (" in result.output


@pytest.mark.parametrize(
    ("args", "said"),
    [
        (["--map", "MAP"], "--gps"),
        (["--map", "MAP", "--gps", "bogus://x"], "bogus://x"),
        (["--map", "MAP", "--gps", "tcp://127.0.0.1:1", "--plan-hz", "50"], "--plan-hz"),
        (["--map", "nowhere.osm", "--gps", "tcp://127.0.0.1:1"], "map not found"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(live_ride: Path, args: list[str], said: str) -> None:
    import subprocess
    import sys

    args = [str(live_ride / "map.osm") if a == "MAP" else a for a in args]
    run = subprocess.run(
        [sys.executable, "-m", "curveguard.cli", "live", *args, "--sound", "off", "--no-status"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert run.returncode == 2, run.stderr
    assert said in run.stderr and len(run.stderr.strip().splitlines()) == 1


def test_the_dashboard_follows_a_replayed_ride_in_a_browser(live_ride: Path, live_analysis: Analysis) -> None:
    from curveguard.live.dashboard import Dashboard

    ride_levels = {r.level for r in live_analysis.results}
    assert {"safe", "caution"} <= ride_levels
    with local_page() as (page, requests, errors):
        dashboard = Dashboard(0)
        server = ReplayServer(live_ride, speed=2.0, protocol="gpsd")
        config = _replay_config(live_ride, server)
        result: dict[str, object] = {}
        stop = threading.Event()
        thread = threading.Thread(
            target=lambda: result.update(
                summary=run_live(config, replay=server, dashboard=dashboard, stop=stop)
            ),
            daemon=True,
        )
        thread.start()
        try:
            _wait_for_url(dashboard)
            page.goto(dashboard.url)
            seen = set()
            for level in ("safe", "caution"):  # the ride's own levels, in its order
                page.wait_for_function(f"() => document.body.dataset.level === '{level}'", timeout=60_000)
                seen.add(level)
            assert seen <= ride_levels
        finally:
            stop.set()
            thread.join(120.0)
        assert "summary" in result
        assert requests == []
        assert [e for e in errors if "WebSocket connection to" not in e] == []


def _wait_for_url(dashboard: object) -> None:
    import time

    for _ in range(600):
        if getattr(dashboard, "running", False):
            return
        time.sleep(0.05)
    raise AssertionError("the dashboard did not start")


def test_over_the_sockets_a_gps_that_stops_is_lost_within_two_seconds(live_ride: Path) -> None:
    server = ReplayServer(live_ride, speed=4.0, protocol="nmea")
    stopped: dict[str, float] = {}

    def cut(frame: object) -> None:  # the receiver goes silent 6 s into the ride
        t = getattr(frame, "time_s", 0.0)
        if t >= 6.0 and "at" not in stopped:
            stopped["at"] = t
            server.stop()

    config = _replay_config(live_ride, server, catch_up=True, wait_s=0.3)
    summary = run_live(config, replay=server, on_frame=cut)
    last_fix = max(f.time_s for f in summary.results if f.result is not None and f.result.gps_valid)
    after = [f for f in summary.results if f.time_s > last_fix]
    lost = [f for f in after if f.status == "GPS lost"]
    assert lost, "the frames go on by the clock and say the GPS is lost"
    assert lost[0].time_s <= last_fix + 2.0 + 1e-9
    assert all(f.level == "unknown" for f in lost)
    assert "unknown" in [tone for _, tone in summary.tones]


def test_over_the_sockets_a_rider_off_the_map_is_told_so(live_ride: Path) -> None:
    import datetime as dt

    from curveguard.live.nmea import rmc_sentence

    t0 = dt.datetime(2025, 6, 21, 8, 0, tzinfo=dt.UTC)
    lines = [
        rmc_sentence(t0 + dt.timedelta(seconds=k), 45.1 + k * 20 / 111e3, 6.5, 20.0, 0.0).encode() + b"\r\n"
        for k in range(8)
    ]
    server, thread = _serve_once(b"".join(lines))
    try:
        config = LiveConfig(
            live_ride / "map.osm", f"tcp://127.0.0.1:{server.getsockname()[1]}", sound="off",
            status_line=False, seconds=5.0, keep_frames=True,
        )  # fmt: skip
        summary = run_live(config)
    finally:
        thread.done.set()  # type: ignore[attr-defined]
        thread.join(5.0)
        server.close()
    assert summary.frames and set(summary.levels) == {"unknown"}
    assert any(f.status.startswith("off the map") for f in summary.results)


def test_a_comfort_beyond_grip_is_refused_before_any_source_opens(live_ride: Path, tmp_path: Path) -> None:
    import subprocess
    import sys

    rider = tmp_path / "rider.toml"
    rider.write_text("[rider]\nlateral_mps2 = 7.5\nbrake_mps2 = 2\naccel_mps2 = 1\n")
    args = ["--map", str(live_ride / "map.osm"), "--gps", "tcp://127.0.0.1:1", "--rider", str(rider)]
    run = subprocess.run(
        [sys.executable, "-m", "curveguard.cli", "live", *args, "--sound", "off", "--no-status"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert run.returncode == 2, run.stderr
    said = f"{rider}: the rider's profile: a comfortable lateral acceleration of 7.5 m/s² is not below"
    assert run.stderr.strip().splitlines()[0].startswith(f"curveguard: error: {said}")
    assert len(run.stderr.strip().splitlines()) == 1
