"""Along-track filter and route projection against known motion."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curveguard._filters import LowPass
from curveguard.pipeline.estimate import AlongTrackFilter, EstimatorOptions, RouteProjector


def test_filter_tracks_a_constant_acceleration_through_noise() -> None:
    rng = np.random.default_rng(0)
    f = AlongTrackFilter(EstimatorOptions(gps_sigma_m=3.0))
    for k in range(120):
        t = float(k)
        f.update(t, 15.0 * t + 0.05 * t * t + rng.normal(0, 3.0))
        if k < 2:  # an acceleration needs three fixes
            assert not f.state(t + 0.5)[3]
    s, u, a, valid = f.state(119.5)
    assert valid
    assert s == pytest.approx(15 * 119.5 + 0.05 * 119.5**2, abs=6.0)
    assert u == pytest.approx(15 + 0.1 * 119.5, abs=1.5)
    assert a == pytest.approx(0.1, abs=0.3)
    assert not f.state(119.0 + 10.0)[3]  # a long gap: no longer valid
    # after the gap the filter starts again from the fixes, whatever its stale prediction said
    for k in range(3):
        f.update(140.0 + k, 5000.0 + 20.0 * k, 20.0)
    s, u, _, valid = f.state(142.0)
    assert valid and s == pytest.approx(5040.0, abs=1.0) and u == pytest.approx(20.0, abs=0.5)


def test_projector_finds_the_arc_length_and_respects_the_window() -> None:
    # A hairpin: out along y = 0, back along y = 10.
    s = np.arange(0.0, 231.0)
    x = np.where(s <= 100, s, np.where(s <= 130, 100 + 5 * np.sin((s - 100) / 30 * math.pi), 230 - s))
    y = np.where(s <= 100, 0.0, np.where(s <= 130, 5 - 5 * np.cos((s - 100) / 30 * math.pi), 10.0))
    proj = RouteProjector(s, x, y)
    assert proj.project(40.0, 1.0)[0] == pytest.approx(40.0, abs=0.1)
    # The same place seen on the way back (s ≈ 190) when the search is held near there.
    s_back, d = proj.project(40.0, 4.0, 150.0, 230.0)
    assert s_back == pytest.approx(190.0, abs=0.1) and d == pytest.approx(6.0, abs=0.1)
    # A fix 6 m off the outward leg, nearer the leg back (4 m): the prediction (s ≈ 40, ± 5 m) keeps
    # it on the outward leg, at the same arc length; without it, the nearest leg wins.
    assert proj.project(40.0, 6.0)[0] == pytest.approx(190.0, abs=0.1)
    s_out, d_out = proj.project(40.0, 6.0, 0.0, 230.0, prior=(41.0, 5.0, 4.0))
    assert s_out == pytest.approx(40.0, abs=0.1) and d_out == pytest.approx(6.0, abs=0.1)
    # a prediction far from every piece of route near the fix does not drag it along the road
    assert proj.project(40.0, 1.0, prior=(60.0, 5.0, 4.0))[0] == pytest.approx(40.0, abs=0.1)


def test_low_pass_settles_and_measures_the_rate() -> None:
    lp = LowPass(tau_s=0.2)
    for k in range(200):
        lp(0.5 * k * 0.05, k * 0.05)
    assert lp.rate == pytest.approx(0.5, abs=0.02)
    assert lp.value == pytest.approx(0.5 * 199 * 0.05 - 0.5 * 0.2, abs=0.02)  # lags by rate·τ


def test_singer_transition_matches_its_closed_form() -> None:
    # Singer (1970): a decays as e^(−t/τ); u gains τ(1 − e^(−t/τ))·a; Var of a: q·τ/2·(1 − e^(−2t/τ)).
    from curveguard.pipeline.estimate import transition

    dt, tau, q = 0.7, 1.5, 0.4
    F, Q = transition(dt, q, tau)
    e = math.exp(-dt / tau)
    assert F[2, 2] == pytest.approx(e)
    assert F[1, 2] == pytest.approx(tau * (1 - e))
    assert F[0, 2] == pytest.approx(tau**2 * (e - 1 + dt / tau))
    assert Q[2, 2] == pytest.approx(q * tau / 2 * (1 - e * e))
    assert np.allclose(Q, Q.T) and np.all(np.linalg.eigvalsh(Q) > -1e-12)
    # A braking that ends is forgotten between fixes: after 1 s the predicted a is e^(−1/τ) of it.
    f = AlongTrackFilter(EstimatorOptions(accel_tau_s=1.0))
    f.update(0.0, 0.0, 10.0)
    assert f.x is not None
    f.x[2] = -2.0
    assert f.state(1.0)[2] == pytest.approx(-2.0 * math.exp(-1.0))


def _ride_with_braking(seconds: float = 90.0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Times (10 Hz), arc length, speed and acceleration of a ride that accelerates, brakes and
    cruises (piecewise constant acceleration, integrated exactly)."""
    t = np.arange(0.0, seconds, 0.1)
    a = np.select([t % 30 < 8, t % 30 < 14], [1.0, -2.0], 0.0)
    u = 15.0 + np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * 0.1)])
    s = np.concatenate([[0.0], np.cumsum(0.5 * (u[1:] + u[:-1]) * 0.1)])
    return t, s, u, a


@pytest.mark.parametrize("bias", [0.0, 0.4])
def test_accelerometer_holds_the_acceleration_between_fixes_and_finds_its_bias(bias: float) -> None:
    t, s, u, a = _ride_with_braking()
    rng = np.random.default_rng(2)
    opts = EstimatorOptions()
    errors = {}
    for use_imu in (False, True):
        f = AlongTrackFilter(opts)
        err = []
        for k in range(t.size):
            if k % 10 == 0:  # 1 Hz fixes with the receiver's speed
                f.update(t[k], s[k] + rng.normal(0, 3.0), u[k] + rng.normal(0, 0.4))
            elif use_imu:  # 10 Hz means of 10 samples with 1 m/s² of vibration each
                f.update_accel(
                    t[k],
                    a[k] + bias + rng.normal(0, 1.0 / math.sqrt(10)),
                    opts.imu_noise_mps2 / math.sqrt(10),
                )
            _, _, a_est, ok = f.state(t[k])
            if ok and t[k] > 20:
                err.append(a_est - a[k])
        errors[use_imu] = float(np.sqrt(np.mean(np.square(err))))
        if use_imu:
            assert f.bias_mps2 == pytest.approx(bias, abs=0.15)
    assert errors[True] < 0.5 * errors[False]


def test_accelerometer_before_the_first_fix_or_out_of_order_is_ignored() -> None:
    f = AlongTrackFilter(EstimatorOptions())
    f.update_accel(0.0, 3.0, 0.3)
    assert f.x is None and math.isnan(f.bias_mps2)
    f.update(1.0, 0.0, 10.0)
    f.update_accel(2.0, 1.0, 0.3)
    before = f.x.copy()
    f.update_accel(1.5, 5.0, 0.3)  # older than the filter's time
    f.update_accel(2.5, math.nan, 0.3)
    assert (f.x == before).all()


def test_without_accelerometer_the_bias_stays_apart() -> None:
    """Fixes alone give the same (s, u, a) whatever the bias's prior: it is not seen by them."""
    t, s, u, _ = _ride_with_braking(30.0)
    states = []
    for prior in (0.1, 2.0):
        f = AlongTrackFilter(EstimatorOptions(imu_bias_sigma_mps2=prior))
        for k in range(0, t.size, 10):
            f.update(t[k], s[k], u[k])
        states.append(f.state(t[-1]))
    assert states[0] == pytest.approx(states[1], abs=1e-9)


def test_an_outlier_without_a_speed_is_not_a_fix() -> None:
    f = AlongTrackFilter(EstimatorOptions())
    for k in range(10):
        f.update(float(k), 15.0 * k)
    for k in range(10, 13):  # fixes 500 m off the prediction, gated out, and no receiver speed
        f.update(float(k), 15.0 * k + 500.0)
    assert f.last_fix_t == 9.0
    assert f.state(12.5)[0] == pytest.approx(15.0 * 12.5, abs=2.0)  # not pulled by them
    assert not f.state(13.5)[3]  # more than 4 s after the last usable fix
