"""The shown warning level: rises at once, clears after a hold, refractory against alarm fatigue; the
time the rider has before his present acceleration takes a curve too fast."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curveguard.errors import InputError
from curveguard.warning import (
    Level,
    WarningConfig,
    WarningPolicy,
    WarningState,
    time_to_act_s,
    time_to_brake_s,
    time_to_overspeed_s,
)

D, C, S = Level.DANGER, Level.CAUTION, Level.SAFE


def run(policy: WarningPolicy, raws: list[Level], dt: float = 0.1, speed: float = 20.0) -> list[str]:
    w = WarningState(policy)
    return [str(w.update(k * dt, r, speed)) for k, r in enumerate(raws)]


def test_rises_at_once_and_clears_after_the_hold() -> None:
    shown = run(WarningPolicy(confirm_s=0.0, clear_after_s=0.3), [S, D, S, S, S, S, S])
    assert shown == ["safe", "danger", "danger", "danger", "danger", "safe", "safe"]


def test_a_flicker_shorter_than_the_hold_does_not_clear() -> None:
    shown = run(WarningPolicy(confirm_s=0.0, clear_after_s=0.3), [D, S, S, D, S, S, S, S])
    assert shown[:5] == ["danger"] * 5 and shown[-1] == "safe"


def test_refractory_turns_a_quick_second_danger_into_caution() -> None:
    raws = [D, S, S, S] + [S] * 5 + [D]
    assert run(WarningPolicy(confirm_s=0.0, clear_after_s=0.2, refractory_s=2.0), raws)[-1] == "caution"
    assert run(WarningPolicy(confirm_s=0.0, clear_after_s=0.2, refractory_s=0.0), raws)[-1] == "danger"


def test_no_warning_when_stopped_and_bad_policy_refused() -> None:
    assert run(WarningPolicy(), [D, D], speed=1.0) == ["safe", "safe"]
    # none below 20 km/h by default: 19 km/h stays safe, 21 km/h is warned
    confirm_now = WarningPolicy(confirm_s=0.0)
    assert run(confirm_now, [D, D], speed=19.0 / 3.6) == ["safe", "safe"]
    assert run(confirm_now, [D, D], speed=21.0 / 3.6) == ["danger", "danger"]
    with pytest.raises(InputError, match="clear_after_s"):
        WarningPolicy(clear_after_s=-1.0)


def test_a_single_frame_does_not_raise_an_alarm() -> None:
    policy = WarningPolicy(confirm_s=0.25, clear_after_s=0.3)
    assert run(policy, [S, D, S, S]) == ["safe"] * 4
    # Frames 0.1 s apart: asked for from t = 0.1, shown once held 0.25 s, at t = 0.4.
    assert run(policy, [S, D, D, D, D]) == ["safe"] * 4 + ["danger"]
    assert run(policy, [S, D, C, C, C]) == ["safe"] * 4 + ["caution"]


def test_time_to_overspeed_on_an_arc_of_known_radius() -> None:
    """A 100 m straight, then an arc of radius 40 m: grip speed √(7·40) = 16.73 m/s."""
    s = np.arange(0.0, 300.0, 1.0)
    kappa = np.where(s >= 100.0, 1 / 40.0, 0.0)
    grip = math.sqrt(7.0 * 40.0)
    # steady below the grip speed: never; steady above: the arc's start at the present speed
    assert time_to_overspeed_s(s, kappa, grip - 0.1, 0.0, 7.0) == math.inf
    assert time_to_overspeed_s(s, kappa, 20.0, 0.0, 7.0) == pytest.approx(100.0 / 20.0)
    # accelerating from below: u² = u0² + 2·a·s passes the grip speed at s* = (v² − u0²)/(2a) > 100 m
    u0, a = 5.0, 1.0
    s_star = (grip**2 - u0**2) / (2 * a)
    assert time_to_overspeed_s(s, kappa, u0, a, 7.0) == pytest.approx(math.ceil(s_star) / u0)
    # already in the arc too fast: now
    assert time_to_overspeed_s(s[100:], kappa[100:], 18.0, 0.0, 7.0) == 0.0


def _hold_then_brake_fits(s, kappa, u0, a0, hold_s, brake, ay_max=7.0, dt=1e-3) -> bool:
    """Ride it in small time steps: hold a0 for ``hold_s``, then brake; never above a grip speed."""
    x, u, t = 0.0, u0, 0.0
    grip = np.sqrt(ay_max / np.maximum(np.abs(kappa), 1e-9))
    while x < s[-1] and u > 0:
        if u > np.interp(x, s, grip) + 1e-6:
            return False
        a = a0 if t < hold_s else -brake
        x, u, t = x + u * dt, u + a * dt, t + dt
    return True


@pytest.mark.parametrize(
    "u0,a0,brake", [(20.0, 0.0, 2.0), (15.0, 1.0, 2.0), (24.0, -0.5, 3.0), (12.0, 1.5, 2.0)]
)
def test_time_to_brake_is_the_last_moment_a_hold_then_brake_fits(u0: float, a0: float, brake: float) -> None:
    """An arc of radius 40 m after 150 m: the returned hold time fits (ridden in 1 ms steps), a
    tenth of a second more does not."""
    s = np.arange(0.0, 400.0, 0.5)
    kappa = np.where(s >= 150.0, 1 / 40.0, 0.0)
    hold = time_to_brake_s(s, kappa, u0, a0, 7.0, brake)
    assert 0.0 < hold < math.inf
    assert _hold_then_brake_fits(s, kappa, u0, a0, hold - 0.01, brake)
    assert not _hold_then_brake_fits(s, kappa, u0, a0, hold + 0.1, brake)
    assert time_to_brake_s(s, kappa, u0, a0, 7.0, 2 * brake) > hold  # braking harder leaves more


def test_the_warning_configuration_refuses_a_bad_time_to_act_or_floor() -> None:
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(InputError, match="act_within_s"):
            WarningConfig(act_within_s=bad)
    with pytest.raises(InputError, match="brake_floor_mps2"):
        WarningConfig(brake_floor_mps2=-0.5)
    assert WarningConfig(act_within_s=math.inf).act_within_s == math.inf
    for bad in (-1.0, math.nan):
        with pytest.raises(InputError, match="act_accel_for_s"):
            WarningConfig(act_accel_for_s=bad)
    with pytest.raises(InputError, match="unknown limit"):
        WarningConfig(limits=("grip",))
    for bad in (0.0, -2.0, math.nan):
        with pytest.raises(InputError, match="act_brake_mps2"):
            WarningConfig(act_brake_mps2=bad)
    with pytest.raises(InputError, match="0 or inf"):
        WarningConfig(act_brake_mps2=2.0, act_accel_for_s=1.0)


@pytest.mark.parametrize("a0", [1.0, 0.0, -0.2])
def test_the_time_to_act_for_a_braking_is_its_point_of_no_return(a0: float) -> None:
    """With ``act_brake_mps2`` the time to act is the hold-then-brake time at that braking; the
    rider's acceleration is kept only where ``act_accel_for_s`` is inf (a deceleration always)."""
    s = np.arange(0.0, 400.0, 0.5)
    kappa = np.where(s >= 150.0, 1 / 40.0, 0.0)
    holds = WarningConfig(act_brake_mps2=2.0)
    keeps = WarningConfig(act_brake_mps2=2.0, act_accel_for_s=math.inf)
    coasting = time_to_brake_s(s, kappa, 20.0, min(a0, 0), 7.0, 2.0)
    assert time_to_act_s(s, kappa, 20.0, a0, 7.0, holds) == coasting
    assert time_to_act_s(s, kappa, 20.0, a0, 7.0, keeps) == time_to_brake_s(s, kappa, 20.0, a0, 7.0, 2.0)
    assert time_to_act_s(s, kappa, 20.0, a0, 7.0, WarningConfig()) == coasting  # the default's b is 2
    # b inf: the time before the held speed is too fast, later than any point of no return
    over = time_to_act_s(s, kappa, 20.0, a0, 7.0, WarningConfig(act_brake_mps2=math.inf))
    assert over == time_to_overspeed_s(s, kappa, 20.0, a0, 7.0, 0.0)
    assert over > time_to_act_s(s, kappa, 20.0, a0, 7.0, holds)


def test_a_held_danger_stays_until_the_plan_stops_braking_hard() -> None:
    w = WarningState(WarningPolicy(confirm_s=0.0, clear_after_s=0.0))
    frames = [(D, False), (S, True), (C, True), (S, False)]  # (raw, the plan still brakes hard)
    assert [str(w.update(0.1 * k, r, 20.0, hold)) for k, (r, hold) in enumerate(frames)] == [
        "danger", "danger", "danger", "safe",
    ]  # fmt: skip
    # below the minimum speed nothing is warned, held or not; a hold raises nothing by itself
    w = WarningState(WarningPolicy(confirm_s=0.0, clear_after_s=0.0))
    assert str(w.update(0.0, D, 20.0)) == "danger" and str(w.update(0.1, S, 3.0, True)) == "safe"
    assert str(WarningState().update(0.0, S, 20.0, True)) == "safe"
