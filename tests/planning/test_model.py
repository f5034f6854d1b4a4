"""The model against an independent transcription of DESIGN §3 in plain numpy."""

import math

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

from curveguard.params import GRAVITY_MPS2, Vehicle
from curveguard.planning import model

V = Vehicle()


def roll_acc_numpy(phi, u, w_psi, w_phi, v=V, g=GRAVITY_MPS2):
    h, rho, R, r, Iw, m = (
        v.cog_height,
        v.roll_radius,
        v.wheel_radius,
        v.tyre_radius,
        v.wheel_inertia,
        v.mass,
    )
    s, c = math.sin(phi), math.cos(phi)
    num = (
        h * (g * s - w_psi * u * c + w_psi**2 * h * s * c)
        + (Iw / m) * w_psi * c * (w_psi * s - u / R)
        + r * (h * (w_phi**2 + w_psi**2) * s - w_psi * u)
    )
    return num / (rho**2 + h**2 + r * h * c)


def steady_roll(u, kappa, n=1.75, v=V):
    """Roll at which ẇ_φ = 0 on an arc at constant speed (independent root finding)."""
    w_psi = kappa * u / (1 - n * kappa)
    return brentq(lambda p: roll_acc_numpy(p, u, w_psi, 0.0, v), -1.4, 1.4)


def test_roll_equation_matches_independent_formula():
    veh = model.vehicle_vector(V)
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = rng.normal(size=8) * [1, 0.2, 0.5, 5, 0.3, 0.5, 1, 1] + [1.5, 0, 0, 20, 0, 0, 0, 0]
        got = float(model.roll_acceleration(ca.DM(x), ca.DM(veh)))
        assert got == pytest.approx(roll_acc_numpy(x[2], x[3], x[4], x[5]), rel=1e-12, abs=1e-12)


def test_space_dynamics_is_time_dynamics_over_path_speed():
    x = np.array([1.0, 0.05, 0.2, 18.0, 0.1, 0.05, -1.0, 0.02])
    v = np.array([0.3, -0.1])
    veh = model.vehicle_vector(V)
    kappa, grade = 0.01, -0.04
    xt = np.asarray(model.time_dynamics(ca.DM(x), ca.DM(v), kappa, grade, ca.DM(veh))).ravel()
    xs = np.asarray(model.space_dynamics(ca.DM(x), ca.DM(v), kappa, grade, ca.DM(veh))).ravel()
    s_dot = x[3] * math.cos(x[1]) / (1 - x[0] * kappa)
    np.testing.assert_allclose(xs, xt / s_dot, rtol=1e-12)
    # u̇ = a_x − g·grade·cos α: downhill (grade < 0) speeds the bike up
    assert xt[3] == pytest.approx(-1.0 - GRAVITY_MPS2 * grade * math.cos(0.05))
    # α̇ = w_ψ − κ ṡ
    assert xt[1] == pytest.approx(0.1 - kappa * s_dot)


def test_steady_state_roll_is_near_the_point_mass_lean():
    # tan φ ≈ u²κ/g for a point mass; the tyre's width (r) and the wheels' gyroscopics (I_w) ask for
    # more lean. Dropping the small w_ψ² terms of the roll equation at steady state gives
    # tan φ ≈ (u²κ/g)·(1 + I_w/(m R h) + r/(h cos φ)).
    v = V
    for u, kappa in [(15.0, 1 / 50), (22.0, 1 / 100), (25.0, -1 / 150)]:
        phi = steady_roll(u, kappa, n=0.0)
        ideal = u**2 * kappa / GRAVITY_MPS2
        corrected = ideal * (1 + v.wheel_inertia / (v.mass * v.wheel_radius * v.cog_height)
                             + v.tyre_radius / (v.cog_height * math.cos(phi)))  # fmt: skip
        assert np.sign(phi) == np.sign(kappa)
        assert abs(phi) > abs(math.atan(ideal))
        assert math.tan(phi) == pytest.approx(corrected, rel=0.02)


def test_gg_usage():
    veh = model.vehicle_vector(V)
    x = np.array([0, 0, 0, 10.0, 0.35, 0, 2.0, 0])
    got = float(model.gg_usage(ca.DM(x), 0.0, ca.DM(veh)))
    assert got == pytest.approx((2.0 / 4.0) ** 2 + (3.5 / 7.0) ** 2)
