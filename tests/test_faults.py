"""Fault injection against the command line: each fault a user can meet (a signal, a folder in use,
an output folder that cannot be used, outputs that would replace inputs, damaged files, a ride
mostly not judged) gives the exit status, the one-line message and the output folder it should.
Signals go to the curveguard process itself."""

from __future__ import annotations

import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from curveguard._io import OutputFolder
from tests.planning.test_scenario import run_cli

CLI = [sys.executable, "-m", "curveguard.cli"]
EARLIER = {"timeline.parquet": "earlier", "timeline.csv": "earlier", "warnings.csv": "earlier",
           "report.html": "earlier", "overlay.mp4": "earlier"}  # fmt: skip
"""An earlier run's outputs, standing in the folder a new run writes to."""


def one_error_line(stderr: str, *words: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("curveguard: error: "), stderr
    for word in words:
        assert word in lines[0], stderr
    return lines[0]


def outputs(folder: Path) -> dict[str, str]:
    """The files under their final names (hidden temporaries and the lock left out)."""
    return {p.name: p.read_text(errors="replace") for p in folder.iterdir() if not p.name.startswith(".")}


def _signals_default() -> None:
    """In the child before it starts: SIGINT and SIGTERM at their defaults. A job that a shell
    without job control runs in the background (CI's, often) starts with SIGINT ignored, and so
    would the analysis it starts, which then rightly keeps ignoring it, as every program does; the
    test is of a signal that reaches curveguard."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_DFL)


def sig_state(pid: int, sig: int) -> str:
    """Whether process ``pid`` ignores, blocks or catches ``sig``, from /proc (Linux): what a
    failure of the signal test says about the child it signalled."""
    try:
        lines = Path(f"/proc/{pid}/status").read_text().splitlines()
    except OSError as exc:
        return f"signal state unknown ({exc})"
    fields = dict(line.split(":\t", 1) for line in lines if ":\t" in line)
    bit = 1 << (sig - 1)
    names = [k for k in ("SigIgn", "SigBlk", "SigCgt") if k in fields]
    return ", ".join(f"{k} {bool(int(fields[k], 16) & bit)}" for k in names)


def hidden(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def sim_ride(out: Path, seconds: float) -> Path:
    args = ["--seconds", str(seconds), "--width", "160", "--height", "90", "--fps", "10", "--seed", "3"]
    res = run_cli("sim", "ride", "--out", str(out), *args)
    assert res.returncode == 0, res.stderr
    return out


@pytest.fixture(scope="module")
def long_ride(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """40 s: long enough that an analysis is still running when it is interrupted."""
    return sim_ride(tmp_path_factory.mktemp("long_ride"), 40)


@pytest.fixture(scope="module")
def short_ride(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return sim_ride(tmp_path_factory.mktemp("short_ride"), 6)


def keep_fixes(gpx: str, n: int) -> str:
    """The GPX with only its first ``n`` track points."""
    points = re.findall(r"<trkpt.*?</trkpt>\s*", gpx, flags=re.S)
    return gpx.replace("".join(points), "".join(points[:n]))


def analyze(ride: Path, out: Path, *extra: str) -> list[str]:
    return [*CLI, "analyze", str(ride), "--map", str(ride / "map.osm"), "--out", str(out), *extra]


@pytest.mark.parametrize(("sig", "status", "said"), [(signal.SIGINT, 130, "interrupted (SIGINT)"),
                                                     (signal.SIGTERM, 143, "stopped (SIGTERM)")])  # fmt: skip
def test_a_signal_during_the_analysis_stops_it_and_leaves_the_earlier_outputs(
    long_ride: Path, tmp_path: Path, sig: int, status: int, said: str
) -> None:
    out = tmp_path / "analysis"
    out.mkdir()
    for name, text in EARLIER.items():
        (out / name).write_text(text)
    proc = subprocess.Popen(
        analyze(long_ride, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=_signals_default,
    )  # fmt: skip
    try:
        # the overlay's writer opens once the map, the models and the alignment are done: from there
        # on the frames are being decoded, read and planned
        started = time.monotonic()
        while proc.poll() is None and not any(n.startswith("..overlay.mp4") for n in hidden(out)):
            time.sleep(0.05)
        seen = f"staged overlay seen: {proc.poll() is None} after {time.monotonic() - started:.1f} s"
        time.sleep(1.0)
        running = proc.poll() is None
        seen += f"; the child's {sig_state(proc.pid, sig)}"
        proc.send_signal(sig)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    told = f"{seen}; running when signalled: {running}\nstdout:\n{stdout}\nstderr:\n{stderr}"
    assert proc.returncode == status, f"{told}\nhidden: {hidden(out)}"
    lines = stderr.strip().splitlines()
    assert lines[-1] == f"curveguard: {said}; outputs not finished were not written"
    assert "Traceback" not in stderr
    assert outputs(out) == EARLIER
    assert hidden(out) == [".curveguard.lock"]


def test_a_second_run_into_a_folder_in_use_is_refused(short_ride: Path, tmp_path: Path) -> None:
    out = tmp_path / "analysis"
    with OutputFolder(out):  # another run holds it
        res = subprocess.run(analyze(short_ride, out), capture_output=True, text=True, timeout=300)
        assert outputs(out) == {}
    assert res.returncode == 2
    one_error_line(res.stderr, "in use by another curveguard run", "another --out")


def test_an_unusable_output_folder_is_refused_before_the_map_is_read(
    short_ride: Path, tmp_path: Path
) -> None:
    a_file = tmp_path / "a_file"
    a_file.write_text("not a folder")
    missing_map = ["--map", str(tmp_path / "no_such_map.osm")]
    for out, words in (
        (a_file, ("is a file, not a folder",)),
        (Path("/proc/curveguard-out"), ("cannot write in",)),
    ):
        res = run_cli("analyze", str(short_ride), *missing_map, "--out", str(out))
        assert res.returncode == 2
        one_error_line(res.stderr, *words)
    assert a_file.read_text() == "not a folder"


def test_the_ride_is_analysed_and_says_how_much_was_judged(short_ride: Path, tmp_path: Path) -> None:
    out = tmp_path / "analysis"
    out.mkdir()
    (out / "overlay.mp4").write_text("an earlier run's")
    res = subprocess.run(
        analyze(short_ride, out, "--no-overlay"), capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 0, res.stderr
    assert re.search(r"judged \d+ % of the ride, unknown \d+ %", " ".join(res.stdout.split()))
    # the set is this run's: the earlier overlay, which this run does not write, is gone
    assert sorted(outputs(out)) == ["report.html", "timeline.csv", "timeline.parquet", "warnings.csv"]


def test_a_ride_whose_gps_stops_early_is_said_mostly_unknown_and_never_safe_after(
    short_ride: Path, tmp_path: Path
) -> None:
    ride = tmp_path / "ride"
    shutil.copytree(short_ride, ride)
    (ride / "ride.gpx").write_text(keep_fixes((short_ride / "ride.gpx").read_text(), 3))
    out = tmp_path / "analysis"
    res = subprocess.run(analyze(ride, out, "--no-overlay"), capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    said = " ".join(res.stdout.split())
    assert "the GPS covers only 0–2 s of the video's 0–6 s" in said
    assert res.stderr.strip().startswith("curveguard: warning: ") and "could not be judged" in res.stderr
    table = pq.read_table(out / "timeline.parquet").to_pydict()
    after = [lvl for t, lvl in zip(table["time"], table["level"], strict=True) if t > 2.0 + 1.5]
    assert after and "safe" not in after  # dead reckoning past the last fix is not judged safe
    strict = subprocess.run(analyze(ride, out, "--no-overlay", "--strict"), capture_output=True, text=True,
                            timeout=300)  # fmt: skip
    assert strict.returncode == 2
    one_error_line(strict.stderr, "could not be judged", "--strict")
    assert "report.html" in outputs(out)  # kept, to see why


def monaco_traces(folder: Path) -> tuple[Path, Path]:
    """A simulated drive through Monaco as ``ride.csv`` and as ``ride.gpx`` (the same stem), the
    GPX with an invalid fix (0, 0) as its second."""
    import numpy as np

    from curveguard.road.osm import read_osm
    from curveguard.sim.traces import drive, random_route

    net = read_osm(MONACO)
    rng = np.random.default_rng(11)
    trace = drive(net, random_route(net, rng, 800, 1500), rng, sigma_m=4).trace
    folder.mkdir(parents=True, exist_ok=True)
    fixes = list(zip(trace.time_s, trace.lat, trace.lon, strict=True))
    csv_file = folder / "ride.csv"
    csv_file.write_text("time,lat,lon\n" + "".join(f"{t},{a:.7f},{b:.7f}\n" for t, a, b in fixes))
    points = [(f"{a:.7f}", f"{b:.7f}", t) for t, a, b in fixes]
    points.insert(1, ("0", "0", (fixes[0][0] + fixes[1][0]) / 2))
    gpx = folder / "ride.gpx"
    gpx.write_text(
        "<?xml version='1.0'?><gpx version='1.1' xmlns='http://www.topografix.com/GPX/1/1'><trk><trkseg>"
        + "".join(f"<trkpt lat='{a}' lon='{b}'><time>{utc(t)}</time></trkpt>" for a, b, t in points)
        + "</trkseg></trk></gpx>"
    )
    return gpx, csv_file


def utc(t: float) -> str:
    return f"2025-06-21T08:{int(t) // 60:02d}:{t % 60:06.3f}Z"


MONACO = Path(__file__).parent / "data" / "monaco.osm.pbf"


def test_match_never_replaces_an_input(tmp_path: Path) -> None:
    _, csv_file = monaco_traces(tmp_path)
    before = csv_file.read_text()
    res = run_cli("match", "--map", str(MONACO), str(csv_file), "--out", str(tmp_path))
    assert res.returncode == 2
    one_error_line(res.stderr, "would replace the input", "ride.csv")
    assert csv_file.read_text() == before


def test_match_indexes_the_files_fixes_and_keeps_same_stems_apart(tmp_path: Path) -> None:
    gpx, csv_file = monaco_traces(tmp_path / "in")
    out = tmp_path / "out"
    res = run_cli("match", "--map", str(MONACO), str(gpx), str(csv_file), "--out", str(out))
    assert res.returncode == 0, res.stderr
    expected = [f"{p.name}{s}" for p in (gpx, csv_file) for s in (".csv", ".route.csv", ".geojson")]
    assert sorted(outputs(out)) == sorted([*expected, "summary.csv"])
    rows = (out / "ride.gpx.csv").read_text().splitlines()[1:]
    assert [int(r.split(",")[0]) for r in rows] == list(range(gpx.read_text().count("<trkpt")))
    assert rows[1].split(",")[1:] == ["", "", "", "", ""]  # the invalid fix: a row of its own, empty
    assert rows[2].split(",")[1] != ""


def test_damaged_inputs_get_one_line(tmp_path: Path, short_ride: Path) -> None:
    empty_pbf = tmp_path / "empty.osm.pbf"
    empty_pbf.write_bytes(b"")
    res = run_cli(
        "match", "--map", str(empty_pbf), str(short_ride / "ride.gpx"), "--out", str(tmp_path / "m")
    )
    assert res.returncode == 2
    one_error_line(res.stderr, "is empty")
    gpx = (short_ride / "ride.gpx").read_text()
    points = re.findall(r"<trkpt.*?</trkpt>\s*", gpx, flags=re.S)
    backwards = tmp_path / "backwards.gpx"
    backwards.write_text(gpx.replace("".join(points), "".join(reversed(points))))
    res = run_cli("match", "--map", str(short_ride / "map.osm"), str(backwards), "--out", str(tmp_path / "m"))
    assert res.returncode == 2
    one_error_line(res.stderr, "times run backwards")
    empty_gpx = tmp_path / "empty.gpx"
    empty_gpx.write_text("")
    res = run_cli("match", "--map", str(short_ride / "map.osm"), str(empty_gpx), "--out", str(tmp_path / "m"))
    assert res.returncode == 2
    one_error_line(res.stderr, "empty")
    bad_toml = tmp_path / "ride"
    shutil.copytree(short_ride, bad_toml)
    (bad_toml / "ride.toml").write_text("[camera\n")
    res = run_cli("analyze", str(bad_toml), "--map", str(short_ride / "map.osm"))
    assert res.returncode == 2
    one_error_line(res.stderr, "ride.toml", "not valid TOML")
    assert not (bad_toml / "analysis").exists()


def test_the_command_line_says_its_version_and_refuses_unknown_commands() -> None:
    from importlib.metadata import version

    res = run_cli("--version")
    assert res.returncode == 0 and res.stdout.strip() == f"curveguard {version('curveguard')}"
    res = run_cli("analyse")
    assert res.returncode == 2 and "No such command" in res.stderr
