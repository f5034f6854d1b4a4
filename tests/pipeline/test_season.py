"""A ride as ridden: curve passes against their grip speed, warning onsets, the ride's row, the g-g
envelope, on cases worked by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curveguard.pipeline.season import curve_passes, gg_points, onset_counts, summarise_ride
from curveguard.report.season import envelope
from curveguard.road.curves import Curve


def timeline(speed: float, kappa: float, accel: float = 0.0) -> dict[str, np.ndarray]:
    s = np.arange(0.0, 101.0, 1.0)
    k = np.where((s >= 40) & (s <= 60), kappa, 0.0)
    return {
        "time": s / speed, "s": s, "speed": np.full(s.size, speed), "accel": np.full(s.size, accel),
        "curvature": k, "lat": np.linspace(45, 45.001, s.size), "lon": np.full(s.size, 6.0),
        "level": np.array(["safe"] * s.size, dtype=object),
        "utc": np.datetime64("2026-06-01T10:00:00", "ms") + (1000 * s / speed).astype("timedelta64[ms]"),
    }  # fmt: skip


def test_a_pass_at_the_grip_speed_has_ratio_one_and_usage_one() -> None:
    ay, kappa = 7.0, 1 / 50
    grip = math.sqrt(ay * 50)  # 18.7 m/s
    tl = timeline(grip, kappa)
    (p,) = curve_passes(tl, [Curve(40.0, 60.0, kappa, grip)], ax_max_mps2=4.0, ay_max_mps2=ay)
    assert p.speed_ratio == pytest.approx(1.0) and p.peak_usage == pytest.approx(1.0)
    assert p.radius_m == pytest.approx(50.0) and p.grip_speed_mps == pytest.approx(grip)
    # braking at 2 m/s² through it at 0.9 of the grip speed: (2/4)² + 0.9⁴
    tl = timeline(0.9 * grip, kappa, accel=-2.0)
    (p,) = curve_passes(tl, [Curve(40.0, 60.0, kappa, grip)], ax_max_mps2=4.0, ay_max_mps2=ay)
    assert p.speed_ratio == pytest.approx(0.9) and p.peak_usage == pytest.approx(0.25 + 0.9**4)


def test_a_curve_the_ride_never_reaches_is_no_pass() -> None:
    tl = timeline(10.0, 0.02)
    assert curve_passes(tl, [Curve(500.0, 520.0, 0.02, 18.7)], ax_max_mps2=4.0, ay_max_mps2=7.0) == []


def test_onsets_count_each_rise_once() -> None:
    levels = np.array(
        ["safe", "caution", "caution", "danger", "caution", "safe", "danger", "unknown", "danger"]
    )
    assert onset_counts(levels) == {"caution": 1, "danger": 3}


def test_the_rides_row() -> None:
    kappa = 1 / 50
    tl = timeline(20.0, kappa)  # above the grip speed 18.7 m/s
    tl["level"][[10, 11, 30]] = ["caution", "danger", "danger"]
    passes = curve_passes(tl, [Curve(40.0, 60.0, kappa, 18.7)], ax_max_mps2=4.0, ay_max_mps2=7.0)
    row = summarise_ride("r", tl, passes)
    assert row.start_utc == "2026-06-01T10:00:00Z" and row.km == pytest.approx(0.1)
    assert row.minutes == pytest.approx(5 / 60) and row.curves == 1 and row.dangerous == 1
    assert (row.caution, row.danger) == (1, 2) and row.judged_share == 1.0
    assert row.fastest_ratio == pytest.approx(20 / math.sqrt(350)) and row.fastest_speed_kmh == pytest.approx(
        72
    )


def test_gg_points_and_the_envelope_of_a_circle() -> None:
    tl = timeline(10.0, 0.03, accel=-1.0)
    lat, lon = gg_points(tl)
    assert lat.max() == pytest.approx(3.0) and np.all(lon == -1.0)
    th = np.linspace(-math.pi, math.pi, 2400, endpoint=False)
    centres, radii = envelope(3.0 * np.cos(th), 3.0 * np.sin(th))
    assert centres.size == 24 and np.allclose(radii, 3.0)
