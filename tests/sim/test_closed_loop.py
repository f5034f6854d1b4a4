# ruff: noqa: F811  (the road fixture is imported from tests/pipeline/test_stream.py)
"""The closed loop: a rider who reacts to the danger warning. Checked against the open loop it
starts from (the same levels up to his first braking), against the measure's own closed-form
braking (an independent computation), and on the question it exists to answer: a curve approached
far too fast, warned in time, is ridden within grip by the rider who reacts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curveguard.errors import InputError
from curveguard.params import Vehicle
from curveguard.pipeline.measure import braked_speed, measure_ride
from curveguard.pipeline.stream import FrameResult, RideStream, SensorFeed, StreamOptions
from curveguard.sim.closed_loop import ClosedLoopRide, ReactingRider, ride_closed_loop
from curveguard.sim.ride import RideOptions, SimRoad, gps_fixes, truth_tables
from curveguard.sim.rider import RiderStyle, ride_motion
from tests.pipeline.test_stream import _stream_on, road  # noqa: F401  (the fixture)

VEHICLE = Vehicle()


def _stream(road: SimRoad) -> RideStream:
    return _stream_on(road, VEHICLE, StreamOptions())


def _ride(road: SimRoad, style: RiderStyle) -> tuple[dict, dict, SensorFeed, float]:
    rng = np.random.default_rng(1)
    motion = ride_motion(road.profile, VEHICLE, style, rng)
    seconds = float(motion.time_s[-1]) - 1.0
    opts = RideOptions(seconds=seconds, video=False, dropouts_per_min=0.0, rider=style)
    fixes = gps_fixes(motion, road, opts, rng)
    truth, curves = truth_tables(motion, road, opts)
    return truth, curves, SensorFeed(fixes["time"], fixes["lat"], fixes["lon"], fixes["speed"]), seconds


def _open_loop(road: SimRoad, truth: dict, feed: SensorFeed, seconds: float) -> list[FrameResult]:
    stream, out = _stream(road), []
    for k in range(0, truth["time"].size, 3):
        t = float(truth["time"][k])
        if t > seconds:
            break
        feed.feed(stream, t)
        out.append(stream.push_observation(t, float(truth["offset_m"][k]), float(truth["roll"][k])))
    return out


@pytest.fixture(scope="module")
def too_fast(road: SimRoad) -> tuple[dict, dict, list[FrameResult], ClosedLoopRide]:
    truth, curves, feed, seconds = _ride(road, RiderStyle(danger_share=1.0, overspeed=(1.3, 1.3)))
    open_frames = _open_loop(road, truth, feed, seconds)
    feed = SensorFeed(feed.fix_time_s, feed.lat, feed.lon, feed.speed_mps)
    closed = ride_closed_loop(_stream(road), truth, curves, feed, ReactingRider(), seconds)
    return truth, curves, open_frames, closed


def test_the_warned_rider_rides_the_too_fast_curve_within_grip(too_fast) -> None:
    _, curves, _, closed = too_fast
    assert curves["peak_grip"][0] > 1.2  # far too fast as first ridden
    ridden = closed.curves_as_ridden(curves, VEHICLE)
    assert ridden["peak_grip"][0] <= 1.0
    assert ridden["entry_time"][0] > curves["entry_time"][0]  # he arrives later, slower
    first = closed.reactions[0]
    assert first.curve == 0 and first.brake_s == pytest.approx(first.onset_s + 1.5, abs=0.04)
    assert first.why in ("cleared", "grip speed")


def test_the_levels_are_the_open_loops_until_he_brakes(too_fast) -> None:
    _, _, open_frames, closed = too_fast
    brake = closed.reactions[0].brake_s
    before = [(a, b) for a, b in zip(open_frames, closed.frames, strict=False) if a.time_s <= brake]
    assert len(before) > 50
    for a, b in before:
        assert (a.level, a.s_m, a.speed_mps, a.status) == (b.level, b.s_m, b.speed_mps, b.status)


def test_his_braking_is_the_measures_braking(too_fast) -> None:
    truth, _, _, closed = too_fast
    r = closed.reactions[0]
    t, s, u = closed.truth["time"], closed.truth["s"], closed.truth["speed"]
    k0 = int(np.searchsorted(t, r.brake_s))
    k1 = int(np.searchsorted(t, r.release_s))
    a0 = float(np.interp(t[k0], truth["time"], truth["accel"]))
    expect = braked_speed(float(s[k0]), float(u[k0]), a0, 2.0, s[k0:k1])
    own = np.interp(s[k0:k1], truth["s"], truth["speed"])
    np.testing.assert_allclose(u[k0:k1], np.minimum(expect, own), atol=0.05)
    # and he never changes speed at once: no harder than his own ride or D, no quicker than it or his
    # recovery
    a = closed.truth["accel"]
    assert a.min() >= min(truth["accel"].min(), -2.0) - 0.1
    assert a.max() <= max(truth["accel"].max(), 1.5) + 0.1


def test_a_ride_without_danger_is_ridden_as_before(road: SimRoad) -> None:
    truth, curves, feed, seconds = _ride(road, RiderStyle(danger_share=0.0, lateral_mps2=2.0, brake_mps2=1.5))
    closed = ride_closed_loop(_stream(road), truth, curves, feed, ReactingRider(), seconds)
    assert closed.reactions == ()
    n = closed.truth["time"].size
    np.testing.assert_array_equal(closed.truth["s"], truth["s"][:n])
    ridden = closed.curves_as_ridden(curves, VEHICLE)
    # the usage from the 30 Hz samples agrees with the simulator's own on its grid
    np.testing.assert_allclose(ridden["peak_grip"], curves["peak_grip"], rtol=0.05)


@pytest.mark.parametrize("field,value", [("reaction_s", -1.0), ("decel_mps2", 0.0), ("ramp_s", math.inf)])
def test_an_impossible_rider_is_refused(field: str, value: float) -> None:
    with pytest.raises(InputError, match=field):
        ReactingRider(**{field: value})


def test_an_approach_warned_in_time_by_the_measure_is_made_safe_and_his_braking_keeps_the_ellipse(
    too_fast,
) -> None:
    truth, curves, open_frames, closed = too_fast
    times = np.array([f.time_s for f in open_frames])
    levels = np.array([f.level for f in open_frames])
    m = measure_ride(times, levels, truth, curves, VEHICLE.ay_max, VEHICLE.ax_max)
    (first, *_) = m.approaches
    assert first.curve == 0 and first.in_time  # the measure says a reacting rider could mend it
    assert closed.curves_as_ridden(curves, VEHICLE)["peak_grip"][0] <= 1.0  # and he did
    t = closed.truth["time"]
    usage = (closed.truth["accel"] / VEHICLE.ax_max) ** 2 + (
        closed.truth["speed"] * closed.truth["yaw_rate"] / VEHICLE.ay_max
    ) ** 2
    for r in closed.reactions:
        braking = (t > r.brake_s) & (t <= (r.release_s if math.isfinite(r.release_s) else t[-1]))
        assert usage[braking].max() <= 1.0 + 1e-6
