"""The warning measure (DESIGN §8) on a ride with a known answer: 20 m/s held towards an arc of
radius 40 m (grip speed √(7·40) ≈ 16.73 m/s) that begins at s = 300 m, entered at 15 s."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curveguard.pipeline.measure import measure_ride, no_return_time, summarise, wilson_interval

AY = 7.0


@pytest.fixture()
def truth() -> dict[str, np.ndarray]:
    t = np.arange(0.0, 60.0, 0.01)
    s = 20.0 * t
    return {"time": t, "s": s, "speed": np.full(t.size, 20.0), "accel": np.zeros(t.size),
            "curvature": np.where((s >= 300.0) & (s <= 400.0), 1 / 40.0, 0.0)}  # fmt: skip


def _pnr(decel: float) -> float:
    """Independently: after the 0.5 s ramp from 0 to −D (Δu = −D/4, Δs = 10 − D/12) the speed
    falls as u² = u1² − 2·D·x; the arc must be met at √280."""
    u1, s1 = 20.0 - decel / 4, 10.0 - decel / 12
    return (300.0 - (s1 + (u1**2 - AY * 40.0) / (2 * decel))) / 20.0


def test_the_point_of_no_return_is_where_braking_at_d_just_meets_the_grip_speed(truth) -> None:
    for decel in (2.0, 4.0):
        t_pnr = no_return_time(truth, 300.0, 400.0, 15.0, 20.0, decel, AY)
        assert t_pnr == pytest.approx(_pnr(decel), abs=0.011)
    # slow enough to take the arc: never past it, the exit is returned
    slow = {**truth, "speed": np.full(truth["time"].size, 15.0)}
    assert no_return_time(slow, 300.0, 400.0, 15.0, 20.0, 2.0, AY) == 20.0
    # slow enough, but braking at 5 m/s² (beyond a_x,max = 4) inside the arc from 17 s: nothing
    # done after that instant mends it, so that is the point of no return
    hard = {**slow, "accel": np.where((truth["time"] >= 17.0) & (truth["time"] < 18.0), -5.0, 0.0)}
    assert no_return_time(hard, 300.0, 400.0, 15.0, 20.0, 2.0, AY) == pytest.approx(17.0, abs=0.011)


def test_a_warning_before_the_reaction_margin_is_in_time_and_one_elsewhere_is_a_nuisance(truth) -> None:
    curves = {"curve": np.array([0]), "start_s": np.array([300.0]), "end_s": np.array([400.0]),
              "entry_time": np.array([15.0]), "exit_time": np.array([20.0]),
              "peak_grip": np.array([1.4])}  # fmt: skip
    frames = np.arange(0.0, 60.0, 0.1)
    levels = np.where((frames >= 10.0) & (frames < 14.0), "danger", "safe")
    levels[(frames >= 40.0) & (frames < 41.0)] = "danger"
    m = measure_ride(frames, levels, truth, curves, AY)
    (a,) = m.approaches
    assert a.warnable and a.in_time and a.floor and not a.missed
    assert a.lead_s == pytest.approx(_pnr(2.0) - 10.0, abs=0.02)
    assert m.nuisance == 1 and m.onsets == 2 and m.onsets_in_danger == 1
    assert m.clear_km == pytest.approx(0.8, abs=0.01)  # 40 s at 20 m/s outside the approach
    # after t_PNR(2) − 1.5 s ≈ 11.75 s and after t_PNR(4) − 1 s ≈ 13.0 s
    late = np.where((frames >= 13.2) & (frames < 14.0), "danger", "safe")
    (b,) = measure_ride(frames, late, truth, curves, AY).approaches
    assert not b.in_time and not b.missed and not b.floor
    out = summarise([m, measure_ride(frames, late, truth, curves, AY)])
    assert out["in_time"] == 1 and out["late"] == 1 and out["warnable_dangerous"] == 2
    assert out["nuisance_per_100km"] == pytest.approx(100 / 1.6, rel=0.02)


def test_an_approach_too_early_to_warn_is_listed_not_scored(truth) -> None:
    # frames from 10 s on: t_PNR(2) − 1.5 s ≈ 11.75 s is within the first 5 s, nothing could warn it
    curves = {"curve": np.array([0]), "start_s": np.array([300.0]), "end_s": np.array([400.0]),
              "entry_time": np.array([15.0]), "exit_time": np.array([20.0]),
              "peak_grip": np.array([1.4])}  # fmt: skip
    frames = np.arange(10.0, 60.0, 0.1)
    m = measure_ride(frames, np.full(frames.size, "danger"), truth, curves, AY)
    assert m.approaches == () and m.unscored == (0,) and m.warned_3s == 0
    out = summarise([m])
    assert (
        out["warnable_dangerous"] == 0 and out["unwarnable_dangerous"] == 1 and out["in_time_share"] is None
    )


def test_a_danger_before_a_dangerous_curve_beyond_the_frames_is_no_nuisance(truth) -> None:
    curves = {"curve": np.array([0]), "start_s": np.array([300.0]), "end_s": np.array([400.0]),
              "entry_time": np.array([15.0]), "exit_time": np.array([20.0]),
              "peak_grip": np.array([1.4])}  # fmt: skip
    frames = np.arange(0.0, 12.0, 0.1)  # the frames end before the curve's exit
    levels = np.where(frames >= 10.0, "danger", "safe")
    m = measure_ride(frames, levels, truth, curves, AY)
    assert m.nuisance == 0 and m.approaches == ()


def test_wilson_interval_matches_the_closed_form() -> None:
    lo, hi = wilson_interval(95, 100)
    assert (round(lo, 4), round(hi, 4)) == (0.8882, 0.9785)
    assert wilson_interval(10, 10)[1] == 1.0 and math.isnan(wilson_interval(0, 0)[0])
    with pytest.raises(ValueError, match="needs 0 <= k <= n"):
        wilson_interval(3, 2)


def test_braking_into_a_tightening_curve_is_eased_by_the_ellipse_as_an_independent_ode_says() -> None:
    """30 m/s towards a curve whose curvature grows linearly from 0 at 300 m to 1/40 at 400 m and
    stays so to 450 m. Braking at 2 m/s² must ease as the rider leans, so the point of no return is
    earlier than for braking at 2 m/s² all the way in; here found with scipy's ODE solver on
    du/ds = −min(D, a_x·√(1 − (u²κ/a_y)²))/u after the 0.5 s ramp, and a root finder."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    ax, decel, u0 = 4.0, 2.0, 30.0
    t = np.arange(0.0, 40.0, 0.01)
    s = u0 * t
    kappa = np.clip((s - 300.0) / 100.0, 0.0, 1.0) / 40.0 * (s <= 450.0)
    truth = {"time": t, "s": s, "speed": np.full(t.size, u0), "accel": np.zeros(t.size), "curvature": kappa}

    def worst(s_brake: float, eased: bool) -> float:
        """max u²κ/a_y over the curve for braking that starts at s_brake."""

        def du(x: float, u: np.ndarray) -> np.ndarray:
            k = float(np.interp(x, s, kappa))
            room = ax * math.sqrt(max(1.0 - (u[0] ** 2 * k / AY) ** 2, 0.0)) if eased else decel
            return np.array([-min(decel, room) / max(u[0], 0.1)])

        def stopped(x: float, u: np.ndarray) -> float:
            return float(u[0]) - 0.5

        stopped.terminal = True  # type: ignore[attr-defined]
        x0 = s_brake + 0.5 * u0 - decel / 12  # after the ramp on the straight: Δu = −D/4
        sol = solve_ivp(du, (x0, 450.0), [u0 - decel / 4], max_step=0.5, rtol=1e-9, atol=1e-9,
                        dense_output=True, events=stopped)  # fmt: skip
        xs = np.linspace(300.0, min(450.0, sol.t[-1]), 3001)
        return float((sol.sol(xs)[0] ** 2 * np.interp(xs, s, kappa) / AY).max())

    s_eased = brentq(lambda x: worst(x, True) - 1.0, 0.0, 280.0, xtol=1e-3)
    s_full = brentq(lambda x: worst(x, False) - 1.0, 0.0, 280.0, xtol=1e-3)
    t_pnr = no_return_time(truth, 300.0, 450.0, 10.0, 15.0, decel, AY, ax)
    assert t_pnr == pytest.approx(s_eased / u0, abs=0.03)
    assert s_full / u0 - t_pnr > 0.2  # braking that ignored the ellipse would call it later
