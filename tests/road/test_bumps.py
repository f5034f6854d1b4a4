from dataclasses import replace

import numpy as np
from scipy.interpolate import make_interp_spline

from curveguard.road.bumps import CurveBump, curve_bumps, narrowed, rings


def _line(kappa_ccw: np.ndarray, ds: float = 0.1):
    """Splines x(t), y(t) of the line with counter-clockwise curvature ``kappa_ccw`` every ``ds``."""
    heading = np.concatenate([[0.0], np.cumsum(kappa_ccw[:-1] * ds)])
    x = np.concatenate([[0.0], np.cumsum(np.cos(heading[:-1]) * ds)])
    y = np.concatenate([[0.0], np.cumsum(np.sin(heading[:-1]) * ds)])
    t = np.arange(kappa_ccw.size) * ds
    return make_interp_spline(t, x), make_interp_spline(t, y), float(t[-1])


def _raised_cosine(t: np.ndarray, start: float, length: float, peak: float) -> np.ndarray:
    u = np.clip((t - start) / length, 0.0, 1.0)
    return peak * 0.5 * (1.0 - np.cos(2 * np.pi * u))


def test_a_curve_is_a_bump_and_a_spike_of_noise_is_not():
    t = np.arange(0.0, 400.0, 0.1)
    curve = _raised_cosine(t, 50.0, 80.0, 0.02)  # turns 0.8 rad
    spike = _raised_cosine(t, 300.0, 6.0, 0.01)  # sharper than 250 m, but turns 0.03 rad
    [bump] = curve_bumps(*_line(curve + spike))
    assert bump.start_m < 90.0 < bump.end_m
    assert bump.width_m == 40.0
    assert bump.sign == 1.0


def test_a_counter_curve_inside_a_bump_is_ringing():
    t = np.arange(0.0, 200.0, 0.1)
    bump = CurveBump(start_m=50.0, end_m=130.0, peak=0.02, width_m=40.0, sign=1.0)
    clean = _raised_cosine(t, 50.0, 80.0, 0.02)
    assert not rings(bump, *_line(clean)[:2])
    wobbly = clean - _raised_cosine(t, 60.0, 10.0, 0.02)  # turns the wrong way at 65 m
    assert rings(bump, *_line(wobbly)[:2])


def test_narrowed_keeps_the_first_peak_and_never_widens():
    t = np.arange(0.0, 200.0, 0.1)
    wide = CurveBump(start_m=40.0, end_m=140.0, peak=0.01, width_m=50.0)
    [sharper] = narrowed([wide], *_line(_raised_cosine(t, 60.0, 60.0, 0.03))[:2])
    assert sharper.peak == 0.01
    assert sharper.width_m == 30.0
    [same] = narrowed([replace(wide, width_m=20.0)], *_line(_raised_cosine(t, 60.0, 60.0, 0.03))[:2])
    assert same.width_m == 20.0
