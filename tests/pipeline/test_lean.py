"""The lean of a ride without a camera (``pipeline.lean``), against known motions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curveguard.params import GRAVITY_MPS2
from curveguard.pipeline.lean import LEAN_GPS, LEAN_GYRO, LEAN_LOGGER, TrackLean, gps_lean_rad


def test_the_gps_lean_is_the_steady_turn_lean() -> None:
    lean = TrackLean()
    assert lean.source == LEAN_GPS
    assert lean.at(0.0, 15.0, -1 / 50.0) == pytest.approx(-math.atan(225 / 50 / GRAVITY_MPS2))


def test_the_gyroscope_carries_a_quick_lean_the_track_lags_and_the_track_removes_its_bias() -> None:
    """A lean that steps up within 0.5 s, seen by the gyroscope with a 0.02 rad/s bias, while the
    track's lean (here the truth a second late, as a filtered GPS speed and curvature give it) is
    the slow reference: the filter follows the step at once and does not drift."""
    dt = 0.1
    t = np.arange(0.0, 60.0, dt)
    truth = np.radians(30.0) * np.clip((t - 10.0) / 0.5, 0.0, 1.0)
    rate = np.gradient(truth, t) + 0.02
    lean = TrackLean(gyro=(t + dt, rate))  # a window's mean is known at its end
    assert lean.source == LEAN_GYRO
    g = GRAVITY_MPS2
    phi = []
    for k, tk in enumerate(t):
        late = truth[max(k - 10, 0)]  # the track's lean a second late
        phi.append(lean.at(float(tk), 20.0, math.tan(late) * g / 400.0))
    phi_a = np.asarray(phi)
    after = (t > 10.6) & (t < 12.0)
    late_lean = np.array([truth[max(k - 10, 0)] for k in range(t.size)])
    track_error = np.abs(late_lean[after] - truth[after]).max()  # the track alone: 30° off here
    assert np.abs(phi_a[after] - truth[after]).max() < min(np.radians(8.0), track_error / 3)
    # the gyroscope's bias leaves a steady 0.02 rad/s · τ = 2.3° and does not build up
    assert abs(phi_a[-1] - truth[-1]) == pytest.approx(0.02 * lean.tau_s, abs=0.005)
    assert abs(phi_a[-1] - phi_a[t.size // 2]) < 1e-3


def test_a_loggers_lean_is_taken_as_given() -> None:
    t = np.arange(0.0, 10.0, 0.01)
    lean = TrackLean(logger=(t, np.radians(10.0) * np.sin(t)))
    assert lean.source == LEAN_LOGGER
    assert lean.at(2.0, 20.0, 0.0) == pytest.approx(np.radians(10.0) * math.sin(2.0), abs=1e-4)
    assert lean.at(20.0, 20.0, 0.01) == pytest.approx(gps_lean_rad(20.0, 0.01))  # beyond it: the track
