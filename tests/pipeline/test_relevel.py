"""One warning decision: the live path, a plan decided on its own (``plan``) and a replay of the
logged frames (the benchmarks') give the same levels on the same plans, for any configuration."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from curveguard.params import WarningThresholds
from curveguard.pipeline.relevel import log_frames, relevel
from curveguard.pipeline.stream import HELD, StreamOptions
from curveguard.sim.ride import SimRoad
from curveguard.sim.rider import RiderStyle
from curveguard.warning import UNKNOWN, WarningConfig, WarningPolicy, assess
from tests.pipeline.test_stream import _frames, road  # noqa: F401  (the fixture)

STYLE = RiderStyle(danger_share=1.0, overspeed=(1.3, 1.3))
OTHER = WarningConfig(
    thresholds=WarningThresholds(caution_mps3=-0.3, danger_mps3=-1.2),
    brake_floor_mps2=1.0,
    act_within_s=3.0,
    hold_brake_mps2=float("inf"),
    policy=WarningPolicy(confirm_s=0.6, clear_after_s=1.0, refractory_s=5.0),
)
AT_PNR = WarningConfig(act_brake_mps2=2.0, act_within_s=2.0)
"""Danger from 2 s before the point of no return for braking at 2 m/s²."""
GRIP = WarningConfig(act_brake_mps2=float("inf"), act_within_s=8.0)
"""Danger from 8 s before the held speed exceeds a grip speed (the time to act of earlier runs)."""


def test_a_replay_gives_what_a_run_under_that_configuration_shows(road: SimRoad) -> None:  # noqa: F811
    times = np.arange(0.0, 24.0, 0.1)
    default = GRIP
    _, run_default = _frames(road, STYLE, times, StreamOptions(warning=default))
    _, run_other = _frames(road, STYLE, times, StreamOptions(warning=OTHER))
    _, run_pnr = _frames(road, STYLE, times, StreamOptions(warning=AT_PNR))
    shown_default = [r.level for r in run_default]
    shown_other = [r.level for r in run_other]
    shown_pnr = [r.level for r in run_pnr]
    # the configurations do warn differently here
    assert shown_default != shown_other and shown_default != shown_pnr and shown_other != shown_pnr
    assert "danger" in shown_default and "danger" in shown_pnr
    log = log_frames(run_default, default, also_brake_mps2=(AT_PNR.act_brake_mps2,))
    assert relevel(log, default).tolist() == shown_default
    assert relevel(log, OTHER).tolist() == shown_other  # the plans do not depend on the warning
    assert relevel(log, AT_PNR).tolist() == shown_pnr  # the time to act for 2 m/s², as logged
    # and back: a run under the point of no return replayed under the default's grip speed
    log_pnr = log_frames(run_pnr, AT_PNR, also_brake_mps2=(float("inf"),))
    assert relevel(log_pnr, AT_PNR).tolist() == shown_pnr
    assert relevel(log_pnr, default).tolist() == shown_default
    # each planned frame's raw level is the rule's on its plan alone, as `curveguard plan` decides it
    planned = [r for r in run_other if r.plan is not None and r.status != HELD]
    assert len(planned) > 50
    for r in planned:
        level = assess(r.plan, OTHER)
        assert (UNKNOWN if level is None else str(level)) == r.raw_level


def test_a_replay_refuses_what_the_logged_plans_cannot_tell(road: SimRoad) -> None:  # noqa: F811
    import pytest

    from curveguard.errors import InputError

    _, run = _frames(road, STYLE, np.arange(8.0, 10.0, 0.1), StreamOptions(warning=GRIP))
    log = log_frames(run, GRIP)
    with pytest.raises(InputError, match="planned down to 20 km/h"):
        relevel(log, replace(GRIP, policy=WarningPolicy(min_speed_mps=10 / 3.6)))
    with pytest.raises(InputError, match="brake window"):
        relevel(log, replace(GRIP, brake_window_s=5.0))
    with pytest.raises(InputError, match="time to act"):
        relevel(log, replace(GRIP, act_accel_for_s=1.0))
    relevel(log, replace(GRIP, act_accel_for_s=1.0), time_to_act_s=np.zeros(log["time"].size))  # given: fine
    with pytest.raises(InputError, match="none for braking at 3 m/s²"):
        relevel(log, WarningConfig(act_brake_mps2=3.0))
    with pytest.raises(InputError, match="none for braking at 2 m/s²"):
        relevel(log, WarningConfig())  # today's default reads a time to act this log lacks
    # a log of an earlier version, without the run's braking: the grip speed's, as those runs had
    old = {k: v for k, v in log.items() if k != "run_act_brake_mps2"}
    assert relevel(old, GRIP).tolist() == relevel(log, GRIP).tolist()
    with pytest.raises(InputError, match="the grip speed itself"):
        relevel(old, WarningConfig(act_brake_mps2=2.0))
    assert relevel({k: v[:0] for k, v in log.items()}, WarningConfig(act_brake_mps2=2.0)).size == 0
    log["status"][0] = "who knows"
    with pytest.raises(InputError, match="does not write"):
        relevel(log, GRIP)


def test_a_replay_gives_the_runs_levels_where_the_position_was_dead_reckoned(road: SimRoad) -> None:  # noqa: F811
    """Frames judged safe from a position dead-reckoned past the last fix are not shown safe; a
    replay under the run's configuration shows them as the run did."""
    from curveguard.params import Vehicle
    from curveguard.pipeline.stream import DEAD_RECKONING
    from curveguard.sim.ride import RideOptions, gps_fixes
    from curveguard.sim.rider import ride_motion
    from tests.pipeline.test_stream import _stream_on

    rng = np.random.default_rng(1)
    motion = ride_motion(road.profile, Vehicle(), RiderStyle(danger_share=0.0, lateral_mps2=2.0), rng)
    fixes = gps_fixes(motion, road, RideOptions(seconds=12.0, video=False, dropouts_per_min=0.0), rng)
    stream = _stream_on(road, Vehicle(), StreamOptions())
    times, run, k = np.arange(0.0, 14.0, 0.1), [], 0
    q = motion.at_time(times)
    for i, t in enumerate(times):
        while k < fixes["time"].size and fixes["time"][k] <= min(t, 3.0):  # the receiver stops at 3 s
            stream.push_fix(fixes["time"][k], fixes["lat"][k], fixes["lon"][k], fixes["speed"][k])
            k += 1
        offset = q["n_m"][i] + stream.camera.height_m * np.sin(q["roll_rad"][i]) - 1.75
        run.append(stream.push_observation(float(t), float(offset), float(q["roll_rad"][i])))
    assert DEAD_RECKONING in {r.status for r in run}
    log = log_frames(run, WarningConfig())
    assert relevel(log, WarningConfig()).tolist() == [r.level for r in run]


def test_a_replay_keeps_frames_clear_ahead_safe_and_refuses_a_stricter_rule(road: SimRoad) -> None:  # noqa: F811
    """Frames the screen called safe without a plan replay as a run under another rule the screen
    applies to shows them; a rule that warns more strictly, whose run would have planned them, is
    refused."""
    import pytest

    from curveguard.errors import InputError
    from curveguard.pipeline.stream import SCREENED
    from curveguard.warning import Screen

    times, calm = np.arange(0.0, 24.0, 0.1), RiderStyle(danger_share=0.0)
    looser = WarningConfig(
        thresholds=WarningThresholds(caution_mps3=-0.3, danger_mps3=-1.2), act_within_s=3.0,
        policy=WarningPolicy(confirm_s=0.6, clear_after_s=1.0, refractory_s=5.0),
    )  # fmt: skip
    _, run = _frames(road, calm, times, StreamOptions(screen=Screen()))
    _, run_looser = _frames(road, calm, times, StreamOptions(screen=Screen(), warning=looser))
    assert SCREENED in {r.status for r in run}
    log = log_frames(run, WarningConfig())
    assert relevel(log, WarningConfig()).tolist() == [r.level for r in run]
    assert relevel(log, looser).tolist() == [r.level for r in run_looser]
    for stricter in (
        WarningConfig(thresholds=WarningThresholds(caution_mps3=-0.05)),
        WarningConfig(hold_brake_mps2=0.2),
    ):
        with pytest.raises(InputError, match="clear ahead"):
            relevel(log, stricter)
