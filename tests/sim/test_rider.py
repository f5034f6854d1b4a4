"""The simulated rider against the model and its own rules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curveguard.params import GRAVITY_MPS2, Vehicle
from curveguard.planning.model import roll_acceleration, vehicle_vector
from curveguard.sim.rider import (
    Curve,
    RiderMotion,
    RiderStyle,
    balanced_roll,
    find_curves,
    grip_usage,
    no_return_s,
    ride_motion,
    steady_roll,
)
from curveguard.sim.roads import Segment, random_road, road_from_segments


def test_steady_roll_zeroes_the_models_roll_acceleration() -> None:
    veh = Vehicle()
    u = np.array([10.0, 20.0, 25.0])
    w = np.array([0.2, -0.3, 0.35])
    phi = steady_roll(u, w, veh)
    for ui, wi, p in zip(u, w, phi, strict=True):
        x = [0.0, 0.0, p, ui, wi, 0.0, 0.0, 0.0]
        assert float(roll_acceleration(x, vehicle_vector(veh))) == pytest.approx(0.0, abs=1e-9)
    # Thin tyres, no gyroscopics: g·sin φ − w·u·cos φ + w²·h·sin φ·cos φ = 0, solved by bisection.
    from scipy.optimize import brentq

    thin = Vehicle(tyre_radius=0.0, wheel_inertia=0.0)
    h = thin.cog_height
    for ui, wi, p in zip(u, w, steady_roll(u, w, thin), strict=True):
        f = lambda q, ui=ui, wi=wi: (  # noqa: E731
            GRAVITY_MPS2 * math.sin(q) - wi * ui * math.cos(q) + wi * wi * h * math.sin(q) * math.cos(q)
        )
        assert p == pytest.approx(brentq(f, -1.4, 1.4, xtol=1e-14), abs=1e-10)
        assert abs(p) == pytest.approx(math.atan(abs(ui * wi) / GRAVITY_MPS2), abs=0.02)


def test_balanced_roll_leans_in_before_a_step_in_yaw_rate() -> None:
    # A small step of the yaw rate at t0 = 10 s, speed constant: linearised, the bounded roll is
    # φ_ss·½e^(ω(t − t0)) before the step and φ_ss(1 − ½e^(−ω(t − t0))) after, ω² = g h/(ρ² + h² + r h).
    veh = Vehicle()
    t = np.linspace(0.0, 20.0, 4001)
    u = np.full(t.size, 15.0)
    w = np.where(t >= 10.0, 0.02, 0.0)
    phi = balanced_roll(t, u, w, veh, dt_s=0.005)  # the step is resolved to within 2.5 ms
    phi_ss = float(steady_roll(np.array([15.0]), np.array([0.02]), veh)[0])
    h, r, rho = veh.cog_height, veh.tyre_radius, veh.roll_radius
    omega = math.sqrt(GRAVITY_MPS2 * h / (rho**2 + h**2 + r * h))
    for dt in (-0.6, -0.3, -0.1, 0.1, 0.3, 0.6):
        want = 0.5 * math.exp(omega * dt) if dt < 0 else 1 - 0.5 * math.exp(-omega * dt)
        assert np.interp(10.0 + dt, t, phi) == pytest.approx(want * phi_ss, rel=0.015)
    # and it obeys the model's roll equation between the samples, by independent finite differences
    rate, acc = np.gradient(phi, t), np.gradient(np.gradient(phi, t), t)
    inner = (np.abs(t - 10.0) > 0.05) & (t > 0.1) & (t < 19.9)
    x = [0.0, 0.0, phi[inner], u[inner], w[inner], rate[inner]]
    model = np.asarray(roll_acceleration(x, vehicle_vector(veh))).ravel()
    assert np.abs(acc[inner] - model).max() < 0.01 * omega**2 * phi_ss


def test_curves_of_a_known_road() -> None:
    road = road_from_segments(
        [Segment(200.0), Segment(100.0, 1 / 50.0), Segment(200.0), Segment(80.0, -1 / 100.0), Segment(200.0)]
    )
    curves = find_curves(road, Vehicle())
    assert [c.peak_curvature > 0 for c in curves] == [True, False]
    # The 20 m ramp starts at 190 m and passes 1/400 m⁻¹ an eighth of the way up.
    assert curves[0].start_m == pytest.approx(190 + 20 * 50 / 400, abs=1)
    assert curves[0].allowed_mps == pytest.approx(math.sqrt(7.0 * 50))


def test_rider_stays_in_lane_brakes_comfortably_and_is_reproducible() -> None:
    road = random_road(3000.0, seed=11)
    style = RiderStyle(danger_share=0.0)
    a = ride_motion(road, Vehicle(), style, np.random.default_rng(3))
    b = ride_motion(road, Vehicle(), style, np.random.default_rng(3))
    assert np.array_equal(a.speed_mps, b.speed_mps) and np.array_equal(a.n_m, b.n_m)
    assert (a.n_m >= 0.45 - 1e-9).all() and (a.n_m <= road.width_m - 0.45 + 1e-9).all()
    decel = -np.diff(a.speed_mps**2) / (2 * np.diff(a.s_m))
    assert decel.max() <= style.brake_mps2 + 1e-6
    assert np.all(np.diff(a.time_s) > 0)
    assert not any(c.too_fast for c in a.curves)


def test_too_fast_approaches_enter_above_the_allowed_speed() -> None:
    road = road_from_segments(
        [Segment(400.0), Segment(120.0, 1 / 40.0), Segment(400.0)], speed_limit_mps=25.0
    )
    m = ride_motion(road, Vehicle(), RiderStyle(danger_share=1.0), np.random.default_rng(0))
    (curve,) = m.curves
    assert curve.too_fast
    entry = np.interp(curve.start_m, m.s_m, m.speed_mps)
    assert entry > curve.allowed_mps
    safe = ride_motion(road, Vehicle(), RiderStyle(danger_share=0.0), np.random.default_rng(0))
    assert np.interp(curve.start_m, safe.s_m, safe.speed_mps) < curve.allowed_mps
    # as ridden, the too-fast approach needs more grip than the vehicle has; the comfortable one not
    inside = (m.s_m >= curve.start_m) & (m.s_m <= curve.end_m)
    assert grip_usage(m, Vehicle())[inside].max() > 1.0
    assert grip_usage(safe, Vehicle())[inside].max() < 0.5


def test_a_late_braker_keeps_his_speed_and_passes_his_point_of_no_return_before_the_curve() -> None:
    # R = 40 m after a 600 m straight at 25 m/s, entered at 1.1 × √(7·40) m/s: braking late (at
    # 6 m/s²) he is still at the straight's speed 3 s before the entry, and braking comfortably from
    # the entry on no longer keeps within grip; slowing comfortably to the same entry speed he could.
    road = road_from_segments(
        [Segment(600.0), Segment(120.0, 1 / 40.0), Segment(400.0)], speed_limit_mps=25.0, ramp_m=40.0
    )
    for share in (0.0, 1.0):
        style = RiderStyle(danger_share=1.0, overspeed=(1.1, 1.1), late_brake_share=share)
        m = ride_motion(road, Vehicle(), style, np.random.default_rng(0))
        (curve,) = m.curves
        entry_t = float(np.interp(curve.start_m, m.s_m, m.time_s))
        before = m.time_s < entry_t
        speed_3s = float(np.interp(entry_t - 3.0, m.time_s, m.speed_mps))
        back = no_return_s(m, road, curve, 2.0, 7.0)
        inside = (m.s_m >= curve.start_m) & (m.s_m <= curve.end_m)
        assert grip_usage(m, Vehicle())[inside].max() > 1.0
        if share:
            assert speed_3s == pytest.approx(25.0, abs=0.05)
            assert -m.accel_mps2[before].min() > 5.0
            assert back > 1.0
        else:
            assert speed_3s < 24.5
            assert -m.accel_mps2[before].min() <= 2.0 + 1e-3
            assert back < 0.0


@pytest.mark.parametrize("seed", [2, 3])
def test_a_too_fast_intent_that_cannot_get_up_to_speed_is_dropped(seed: int) -> None:
    # Every curve that slows the rider is meant to be taken too fast; where the approach is too
    # short to get above the allowed speed by the entry, the curve is ridden as any other.
    road = random_road(3000.0, seed=seed)
    m = ride_motion(road, Vehicle(), RiderStyle(danger_share=1.0), np.random.default_rng(seed))
    meant = [
        c for c in find_curves(road, Vehicle())
        if c.allowed_mps < 1.2 * np.interp(c.start_m, road.s_m, road.speed_limit_mps)
    ]  # fmt: skip
    fast = [c for c in m.curves if c.too_fast]
    assert 0 < len(fast) < len(meant)
    for c in fast:
        assert np.interp(c.start_m, m.s_m, m.speed_mps) > c.allowed_mps


def test_the_riders_acceleration_changes_gradually() -> None:
    # A switch from +1.5 to −2 m/s² smoothed by a Gaussian of σ = 0.3 s peaks near 3.5/(0.3·√(2π))
    # = 4.7 m/s³; at once (σ = 0) the jerk is only bounded by the grid. The bounds of the
    # acceleration hold either way.
    road = random_road(3000.0, seed=11)
    jerk = {}
    for sigma in (0.0, 0.3):
        style = RiderStyle(danger_share=0.0, accel_change_s=sigma)
        m = ride_motion(road, Vehicle(), style, np.random.default_rng(3))
        jerk[sigma] = float(np.abs(np.gradient(m.accel_mps2, m.time_s)).max())
        assert m.accel_mps2.max() <= style.accel_mps2 * 1.02
        assert m.accel_mps2.min() >= -style.brake_mps2 * 1.02
    assert jerk[0.3] < 3.5 / (0.3 * math.sqrt(2 * math.pi)) * 1.1
    assert jerk[0.0] > 5 * jerk[0.3]


@pytest.mark.parametrize("field,value", [("late_brake_share", 1.5), ("accel_change_s", -0.1)])
def test_rider_style_rejects_values_out_of_range(field: str, value: float) -> None:
    from curveguard.errors import InputError

    with pytest.raises(InputError, match=field):
        RiderStyle(**{field: value})


def test_grip_usage_of_a_steady_turn_is_its_lateral_share() -> None:
    # R = 40 m at 12 m/s: a_y = 3.6 m/s², no braking: usage (3.6 / 7)²
    s = np.linspace(0.0, 100.0, 11)
    m = RiderMotion(s, s / 12, np.full(11, 1.75), np.zeros(11), np.full(11, 12.0), np.zeros(11),
                    np.full(11, 12.0 / 40.0), np.zeros(11), ())  # fmt: skip
    np.testing.assert_allclose(grip_usage(m, Vehicle(ay_max=7.0)), (3.6 / 7.0) ** 2)


def test_point_of_no_return_of_a_steady_approach() -> None:
    """At a steady 20 m/s towards an arc of radius 40 m (grip speed √(7·40) m/s, no ramp) braking at
    b still makes it from d = (20² − 7·40)/(2b) before the arc: 30 m (1.5 s) at 2 m/s², 15 m (0.75 s)
    at 4 m/s²; at 15 m/s, below the grip speed, there is no such point."""
    road = road_from_segments(
        [Segment(300.0), Segment(100.0, 1 / 40.0), Segment(100.0)], ds_m=0.5, ramp_m=0.0
    )
    curve = Curve(300.0, 400.0, 1 / 40.0, math.sqrt(280.0), True)
    s = road.s_m
    for speed, brake, expected in ((20.0, 2.0, 1.5), (20.0, 4.0, 0.75), (15.0, 2.0, math.nan)):
        z = np.zeros(s.size)
        m = RiderMotion(s, s / speed, z + 1.75, z, z + speed, z, z, z, (curve,))
        got = no_return_s(m, road, curve, brake, 7.0)
        if math.isnan(expected):
            assert math.isnan(got)
        else:
            assert got == pytest.approx(expected, abs=0.51 / speed)  # one station


@pytest.mark.parametrize("seed", [0, 1, 3])
def test_rider_keeps_contact_point_and_head_inside_the_lane(seed: int) -> None:
    # DESIGN §3's roll-dependent limits, max(0, −φ h_r) ≤ n ≤ b_r − max(0, φ h_r), as ridden: a rider
    # who cuts the curves leans his head over the lane's edge unless he keeps his line in.
    veh = Vehicle()
    road = random_road(3000.0, seed=seed, width_m=2.6 + 0.2 * seed)
    m = ride_motion(road, veh, RiderStyle(danger_share=0.4, cut_m=0.8), np.random.default_rng(seed))
    b = np.interp(m.s_m, road.s_m, road.width_m)
    head = m.roll_rad * veh.rider_height
    beyond = np.maximum(np.maximum(0.0, -head) - m.n_m, m.n_m + np.maximum(0.0, head) - b)
    assert beyond.max() < -0.1
    assert np.abs(m.roll_rad).max() > 0.3  # the roads do lean the rider far
