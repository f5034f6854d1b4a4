"""GPS readers on real files (a Garmin GPX, GoPro GPMF streams) and on files written by the tests in
each format's own specification (NMEA 0183 with checksums, FIT with its CRC, CSV)."""

import datetime as dt
import struct

import numpy as np
import pytest

from curveguard.errors import GpsError
from curveguard.sources.gps import clean, read_gps
from tests.conftest import DATA

GPMF = DATA / "gpmf"


def test_real_gpx_drive():
    trace = read_gps(DATA / "gps" / "around-visnjan-with-car.gpx")
    assert len(trace) == 104
    assert trace.utc0 == dt.datetime(2020, 12, 18, 6, 15, 50, tzinfo=dt.UTC)
    assert np.nanmin(trace.ele_m) == pytest.approx(196, abs=1) and np.nanmax(trace.ele_m) == pytest.approx(
        242, abs=1
    )
    assert np.all(np.diff(trace.time_s) > 0)
    # 2.7 km along the fixes
    lat, lon = np.radians(trace.lat), np.radians(trace.lon)
    d = 6371e3 * np.hypot(np.diff(lat), np.diff(lon) * np.cos(lat[:-1]))
    assert d.sum() == pytest.approx(2700, rel=0.05)


@pytest.mark.parametrize(
    ("name", "n", "seconds", "lat"),
    [("hero5.raw", 18, 0.94, 33.1265), ("hero7.raw", 308, 16.9, 42.3426), ("hero11.raw", 110, 10.9, 42.4262)],
)
def test_gopro_gpmf_streams(name, n, seconds, lat):
    trace = read_gps(GPMF / name)
    assert len(trace) == n
    assert trace.time_s[-1] == pytest.approx(seconds, abs=0.05)
    assert trace.lat[0] == pytest.approx(lat, abs=1e-4)
    assert np.all(np.diff(trace.time_s) > 0)
    assert trace.imu is not None and trace.imu.accel.shape[0] > 100
    # gravity dominates the accelerometer of a camera at rest or riding: |a| near 9.8 m/s²
    assert np.median(np.linalg.norm(trace.imu.accel, axis=1)) == pytest.approx(9.81, rel=0.15)
    assert trace.utc0 is not None and trace.utc0.year >= 2017


def test_gpmf_without_gps_or_fix():
    with pytest.raises(GpsError, match="no GPS samples"):
        read_gps(GPMF / "karma.raw")
    trace = read_gps(GPMF / "hero6.raw")  # the camera had no satellite lock
    with pytest.raises(GpsError, match="no usable GPS fix"):
        clean(trace)


def nmea(body: str) -> str:
    checksum = 0
    for ch in body:
        checksum ^= ord(ch)
    return f"${body}*{checksum:02X}"


def test_nmea_rmc_and_gga(tmp_path):
    lines = []
    for k in range(5):
        t = f"1200{k:02d}.00"
        lat_min = 45 * 60 + 0.001 * k  # 45° + k·1.85 m north
        pos = f"{int(lat_min // 60):02d}{lat_min % 60:07.4f},N,00700.0000,E"
        lines.append(nmea(f"GPGGA,{t},{pos},1,08,0.9,{500 + k}.0,M,47.0,M,,"))
        lines.append(nmea(f"GPRMC,{t},A,{pos},{10 + k:.1f},90.0,131226,,,A"))
    lines.insert(3, "$GPRMC,garbage*00")  # a bad checksum is skipped
    path = tmp_path / "ride.nmea"
    path.write_text("\n".join(lines) + "\n")
    trace = read_gps(path)
    assert len(trace) == 5
    assert trace.utc0 == dt.datetime(2026, 12, 13, 12, 0, 0, tzinfo=dt.UTC)
    np.testing.assert_allclose(trace.time_s, np.arange(5))
    np.testing.assert_allclose(trace.speed_mps, (10 + np.arange(5)) * 1852 / 3600)
    np.testing.assert_allclose(trace.ele_m, 500 + np.arange(5))
    np.testing.assert_allclose(trace.hdop, 0.9)
    assert trace.lat[1] - trace.lat[0] == pytest.approx(0.001 / 60)


def _fit_crc(data: bytes, crc: int = 0) -> int:
    table = [0x0000, 0xCC01, 0xD801, 0x1400, 0xF001, 0x3C00, 0x2800, 0xE401,
             0xA001, 0x6C00, 0x7800, 0xB401, 0x5000, 0x9C01, 0x8801, 0x4400]  # fmt: skip
    for byte in data:
        for nibble in (byte & 0xF, byte >> 4):
            tmp = table[crc & 0xF]
            crc = ((crc >> 4) & 0x0FFF) ^ tmp ^ table[nibble]
    return crc


def write_fit(path, fixes):
    """A FIT activity file (Garmin FIT SDK protocol 1.0): one 'record' definition, then one data
    message per fix (time, lat, lon in semicircles, altitude scale 5 offset 500, speed mm/s)."""
    epoch = dt.datetime(1989, 12, 31, tzinfo=dt.UTC)
    fields = [(253, 4, 0x86), (0, 4, 0x85), (1, 4, 0x85), (2, 2, 0x84), (6, 2, 0x84)]
    body = bytes([0x40, 0, 0]) + struct.pack("<HB", 20, len(fields))
    body += b"".join(struct.pack("<BBB", *f) for f in fields)
    for when, lat, lon, alt, speed in fixes:
        body += bytes([0x00]) + struct.pack(
            "<IiiHH",
            int((when - epoch).total_seconds()),
            round(lat * 2**31 / 180),
            round(lon * 2**31 / 180),
            round((alt + 500) * 5),
            round(speed * 1000),
        )
    header = struct.pack("<BBHI4s", 14, 0x10, 2093, len(body), b".FIT")
    header += struct.pack("<H", _fit_crc(header))
    data = header + body
    path.write_bytes(data + struct.pack("<H", _fit_crc(data)))
    return path


def test_fit_records(tmp_path):
    t0 = dt.datetime(2026, 6, 1, 8, 0, tzinfo=dt.UTC)
    fixes = [(t0 + dt.timedelta(seconds=k), 46.0 + 1e-4 * k, 8.0, 400.0 + k, 12.5) for k in range(10)]
    trace = read_gps(write_fit(tmp_path / "ride.fit", fixes))
    assert len(trace) == 10 and trace.utc0 == t0
    np.testing.assert_allclose(trace.lat, [f[1] for f in fixes], atol=1e-7)
    np.testing.assert_allclose(trace.ele_m, [f[3] for f in fixes], atol=0.2)
    np.testing.assert_allclose(trace.speed_mps, 12.5, atol=1e-3)


def test_csv_seconds_and_iso(tmp_path):
    a = tmp_path / "a.csv"
    a.write_text("time,lat,lon,ele,speed\n0,45.0,7.0,100,10\n1.5,45.0001,7.0,101,11\n")
    t = read_gps(a)
    assert t.time_s.tolist() == [0.0, 1.5] and t.utc0 is None and t.speed_mps.tolist() == [10.0, 11.0]
    b = tmp_path / "b.csv"
    b.write_text("time,lat,lon\n2026-01-01T10:00:00Z,45,7\n2026-01-01T10:00:02Z,45.0001,7\n")
    t = read_gps(b)
    assert t.time_s.tolist() == [0.0, 2.0] and t.utc0 == dt.datetime(2026, 1, 1, 10, tzinfo=dt.UTC)


def test_clean_reports_what_it_drops(tmp_path):
    path = tmp_path / "messy.csv"
    rows = [
        "time,lat,lon",
        "0,45,7",
        "1,45.0001,7",
        "1,45.0001,7",
        "0.5,45.0002,7",
        "2,nan,7",
        "3,0,0",
        "20,45.0003,7",
    ]
    path.write_text("\n".join(rows) + "\n")
    trace, report = clean(read_gps(path), gap_s=5.0)
    assert len(trace) == 3
    assert (report.invalid, report.duplicates, report.backwards) == (2, 1, 1)
    assert report.gaps == [(1.0, 20.0)]
    assert "3 of 7 fixes kept" in report.summary()


@pytest.mark.parametrize(
    ("name", "content", "needle"),
    [
        (
            "truncated.gpx",
            '<?xml version="1.0"?><gpx version="1.1"><trk><trkseg><trkpt lat="45" lon="7"><time>2020',
            "not a readable GPX",
        ),
        (
            "notime.gpx",
            '<gpx version="1.1" creator="t"><trk><trkseg><trkpt lat="45" lon="7"/></trkseg></trk></gpx>',
            "no <time>",
        ),
        ("empty.csv", "", "empty"),
        ("cols.csv", "t,x,y\n0,1,2\n", "needs columns"),
        ("ride.xyz", "data", "unknown GPS format"),
        ("noise.nmea", "hello\nworld\n", "no valid NMEA"),
        ("broken.fit", "\x0e\x10garbage", "not a readable FIT"),
        ("broken.raw", "DEVC\x00\x01\xff\xffshort", "truncated"),
    ],
)
def test_bad_files_are_one_clear_error(tmp_path, name, content, needle):
    path = tmp_path / name
    path.write_bytes(content.encode("latin-1"))
    with pytest.raises(GpsError, match=needle) as err:
        read_gps(path)
    assert "\n" not in str(err.value)


def test_an_undeclared_windows_1252_gpx_reads_as_its_utf8_twin(tmp_path):
    """Older exporters write accented names in Windows-1252 without saying so, which XML reads as
    malformed UTF-8: the file is read as that code page, the same points as the UTF-8 file, wherever
    in the file the names lie; a stray byte in a number, or a file broken for another reason, is
    still one clear error."""
    real = (DATA / "gps" / "around-visnjan-with-car.gpx").read_text(encoding="utf-8")
    body = real.split("?>", 1)[1]  # no declaration: XML's default, UTF-8
    last = body.rindex("<time>")  # a comment on the last point, past GDAL's first 8 KB
    named = body[:last] + "<cmt>café – arrivée</cmt>" + body[last:]
    named = named.replace("<trk>", "<trk><name>Col de l’Échelle</name>", 1)
    assert len(named.encode("utf-8")) > 10_000 and named.index("café") > 9_000
    (tmp_path / "utf8.gpx").write_text(named, encoding="utf-8")
    (tmp_path / "cp1252.gpx").write_bytes(named.encode("cp1252"))
    a, b = read_gps(tmp_path / "utf8.gpx"), read_gps(tmp_path / "cp1252.gpx")
    np.testing.assert_array_equal(a.lat, b.lat)
    np.testing.assert_array_equal(a.time_s, b.time_s)
    assert a.utc0 == b.utc0 and len(a) == len(b) == 104
    for name, data in (
        ("broken.gpx", named[: len(named) // 2].encode("cp1252")),
        ("number.gpx", named.replace('lat="45', 'lat="4\N{MICRO SIGN}5', 1).encode("cp1252")),
    ):
        (tmp_path / name).write_bytes(data)
        with pytest.raises(GpsError, match="not a readable GPX") as err:
            read_gps(tmp_path / name)
        assert "\n" not in str(err.value) and "vsimem" not in str(err.value)


def test_a_gpx_cut_short_past_its_first_kilobytes_is_refused(tmp_path):
    """GDAL checks only the start of a file when it opens it and reads no points, without an error,
    from a file that breaks further on: such a file is refused in one line, not read as empty."""
    data = (DATA / "gps" / "around-visnjan-with-car.gpx").read_bytes()
    for cut in (3_000, 10_000):
        path = tmp_path / f"cut{cut}.gpx"
        path.write_bytes(data[:cut])
        with pytest.raises(GpsError, match="not a readable GPX") as err:
            read_gps(path)
        assert "\n" not in str(err.value)


def _payloads(raw: bytes) -> list[bytes]:
    """The top-level DEVC payloads of a raw GPMF stream (one per MP4 sample in a GoPro file)."""
    out, pos = [], 0
    while pos + 8 <= len(raw):
        size, repeat = raw[pos + 5], struct.unpack(">H", raw[pos + 6 : pos + 8])[0]
        length = 8 + ((size * repeat + 3) & ~3)
        out.append(raw[pos : pos + length])
        pos += length
    return out


def test_gopro_mp4_telemetry_track(tmp_path):
    from tests.sources.mp4 import gpmf_mp4

    raw = (GPMF / "hero7.raw").read_bytes()
    video = tmp_path / "GX010001.MP4"
    video.write_bytes(gpmf_mp4(_payloads(raw)))
    from_mp4, from_raw = read_gps(video), read_gps(GPMF / "hero7.raw")
    np.testing.assert_array_equal(from_mp4.lat, from_raw.lat)
    # timed by the container (one payload a second) instead of by GPS time: the same within 0.1 s
    np.testing.assert_allclose(from_mp4.time_s, from_raw.time_s, atol=0.1)
    assert from_mp4.imu is not None and from_mp4.imu.gyro.shape == from_raw.imu.gyro.shape
    karma = tmp_path / "karma.mp4"
    karma.write_bytes(gpmf_mp4(_payloads((GPMF / "karma.raw").read_bytes())))
    with pytest.raises(GpsError, match="no GPS samples"):
        read_gps(karma)
    fake = tmp_path / "fake.mp4"
    fake.write_bytes(b"\x00\x00\x00\x18ftypisom" + b"\x00" * 40)
    with pytest.raises(GpsError, match=r"not a readable video|no GoPro telemetry"):
        read_gps(fake)


@pytest.mark.parametrize("name", ["hero7", "hero11"])
def test_a_gopro_that_finds_the_satellites_late_keeps_its_clock(tmp_path, name):
    # the real clip's payloads after 3 s of filming without GPS (accelerometer only), as a camera
    # writes them before its first fix: the trace starts at its first fix, 3 s into the container's
    # clock, and the IMU samples stay on the trace's clock (GPS5 by its payloads, GPS9 by its stamps)
    from tests.sources.gpmf_write import payload
    from tests.sources.mp4 import gpmf_mp4

    raw = (GPMF / f"{name}.raw").read_bytes()
    before = [payload(None, np.tile([0.0, 0.0, 9.8], (200, 1))) for _ in range(3)]
    late_mp4, on_time_mp4 = tmp_path / "late.mp4", tmp_path / "on_time.mp4"
    late_mp4.write_bytes(gpmf_mp4(before + _payloads(raw)))
    on_time_mp4.write_bytes(gpmf_mp4(_payloads(raw)))
    late, on_time = read_gps(late_mp4), read_gps(on_time_mp4)
    assert late.utc0 == on_time.utc0 is not None  # the first fix's UTC, however late it came
    # GPS5 is timed by its payloads; GPS9 by its own stamps, which on the HERO11 clip run up to
    # 0.4 s from its payloads' one-second starts (the median difference places them)
    tol = 1e-9 if name == "hero7" else 0.3
    assert on_time.clock_s == pytest.approx(0.0, abs=tol)
    assert late.clock_s == pytest.approx(on_time.clock_s + 3.0)
    np.testing.assert_allclose(late.time_s, on_time.time_s, atol=1e-9)
    assert late.imu is not None and on_time.imu is not None
    assert late.imu.accel_time_s[0] == pytest.approx(-late.clock_s)
    n = on_time.imu.accel_time_s.size
    np.testing.assert_allclose(late.imu.accel_time_s[-n:], on_time.imu.accel_time_s, atol=1e-9)
    # a raw stream has no container: its payloads are timed a second each, the GPS still 3 s late
    late_raw = tmp_path / "late.raw"
    late_raw.write_bytes(b"".join(before) + raw)
    from_raw = read_gps(late_raw)
    assert from_raw.clock_s is None
    assert from_raw.imu is not None and from_raw.imu.accel_time_s[0] == pytest.approx(-late.clock_s)
    np.testing.assert_allclose(from_raw.time_s, on_time.time_s, atol=0.1)


def test_gps9_samples_before_the_first_fix_carry_no_time(tmp_path):
    # the real HERO11 clip with its first payload's GPS9 samples as a camera writes them before
    # its first fix: no fix, and no time (days and seconds 0, year 2000): they are timed by their
    # payload, and the fixes after them keep their own times and UTC
    from curveguard.sources.gps import clean
    from tests.sources.mp4 import gpmf_mp4

    raw = bytearray((GPMF / "hero11.raw").read_bytes())
    pos = raw.index(b"GPS9")
    size, repeat = raw[pos + 5], struct.unpack(">H", raw[pos + 6 : pos + 8])[0]
    for k in range(repeat):
        sample = pos + 8 + size * k
        raw[sample + 20 : sample + 28] = bytes(8)  # days since 2000, seconds of the day
        raw[sample + 30 : sample + 32] = bytes(2)  # fix
    patched, original = tmp_path / "patched.mp4", tmp_path / "original.mp4"
    patched.write_bytes(gpmf_mp4(_payloads(bytes(raw))))
    original.write_bytes(gpmf_mp4(_payloads((GPMF / "hero11.raw").read_bytes())))
    before, whole = read_gps(patched), read_gps(original)
    assert before.time_s.max() < 12.0  # no fix timed from the year 2000
    kept, _ = clean(before)
    assert np.all(np.diff(kept.time_s) > 0)
    assert kept.time_s.size == whole.time_s.size - repeat
    # on the container's clock (the trace's own starts at its first sample, here one without a fix)
    np.testing.assert_allclose(kept.time_s + kept.clock_s, whole.time_s[repeat:] + whole.clock_s, atol=0.15)
    # the UTC of the container's 0 (the first sample's, less its time on that clock)
    utc_at_zero = [t.utc0 - dt.timedelta(seconds=t.clock_s) for t in (before, whole)]
    assert abs((utc_at_zero[0] - utc_at_zero[1]).total_seconds()) < 0.15


@pytest.mark.parametrize(
    ("text", "utc"),
    [
        ("2024-05-01T10:00:00.250Z", dt.datetime(2024, 5, 1, 10, 0, 0, 250000, tzinfo=dt.UTC)),
        ("2024-05-01T12:45:00+02:45", dt.datetime(2024, 5, 1, 10, 0, tzinfo=dt.UTC)),
        ("2024/05/01 10:00:00", dt.datetime(2024, 5, 1, 10, 0, tzinfo=dt.UTC)),  # GDAL < 3.7's form
    ],
)
def test_gdal_time_strings_are_read_as_utc(text: str, utc: dt.datetime) -> None:
    from curveguard.sources.gpx import _utc

    assert _utc(text) == utc
