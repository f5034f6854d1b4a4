"""The motorcycle model of the paper (§III-D), in the curvilinear road frame of DESIGN §2–§3.

States ``x = [n, α, φ, u, w_ψ, w_φ, a_x, a_ψ]`` (lateral offset m, local heading rad, roll rad,
speed m/s, yaw rate rad/s, roll rate rad/s, longitudinal acceleration m/s², yaw acceleration rad/s²);
inputs ``[j_x, j_ψ]`` (m/s³, rad/s³). Time-domain dynamics::

    ṡ   = u cos α / (1 − n κ)         ṅ = u sin α        α̇ = w_ψ − κ ṡ        φ̇ = w_φ
    u̇   = a_x − g·grade·cos α         ẇ_ψ = a_ψ          ȧ_x = j_x            ȧ_ψ = j_ψ
    ẇ_φ = [ h(g sφ − w_ψ u cφ + w_ψ² h sφ cφ) + (I_w/m) w_ψ cφ (w_ψ sφ − u/R)
            + r(h(w_φ² + w_ψ²) sφ − w_ψ u) ] / (ρ_x² + h² + r h cφ)

The roll equation is the planar-road motorcycle roll dynamics with a toroidal tyre of cross-section
radius r and wheel spin gyroscopics (Cossalter, *Motorcycle Dynamics*, 2006, ch. 4; as used in the
paper). The space-domain form divides every rate by ṡ, so distance is the independent variable and
the road arrays are indexed by s.

The functions here build CasADi expressions; they accept CasADi symbols or plain floats.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from curveguard.params import GRAVITY_MPS2, Vehicle

STATE_NAMES = ("n", "heading", "roll", "speed", "yaw_rate", "roll_rate", "accel", "yaw_accel")
"""Names of the state components, in order; also the keys of the scenario JSON's ``state``."""
INPUT_NAMES = ("jerk_x", "jerk_yaw")
"""Names of the inputs, in order."""
VEHICLE_FIELDS = (
    "mass",
    "cog_height",
    "roll_radius",
    "wheel_radius",
    "tyre_radius",
    "wheel_inertia",
    "rider_height",
    "ax_max",
    "ay_max",
)
"""The vehicle fields the planner uses, in the order of its parameter vector."""

NX = len(STATE_NAMES)
NU = len(INPUT_NAMES)


def vehicle_vector(vehicle: Vehicle) -> np.ndarray:
    """The planner's vehicle parameter vector, in :data:`VEHICLE_FIELDS` order."""
    return np.array([getattr(vehicle, f) for f in VEHICLE_FIELDS], dtype=np.float64)


def roll_acceleration(x: Any, veh: Any, g: float = GRAVITY_MPS2) -> Any:
    """ẇ_φ, rad/s², of state ``x`` for vehicle vector ``veh`` (:data:`VEHICLE_FIELDS` order)."""
    _, _, phi, u, w_psi, w_phi = x[0], x[1], x[2], x[3], x[4], x[5]
    m, h, rho_x, R, r, I_w = veh[0], veh[1], veh[2], veh[3], veh[4], veh[5]
    s_phi, c_phi = ca.sin(phi), ca.cos(phi)
    num = (
        h * (g * s_phi - w_psi * u * c_phi + w_psi**2 * h * s_phi * c_phi)
        + (I_w / m) * w_psi * c_phi * (w_psi * s_phi - u / R)
        + r * (h * (w_phi**2 + w_psi**2) * s_phi - w_psi * u)
    )
    return num / (rho_x**2 + h**2 + r * h * c_phi)


def path_speed(x: Any, kappa: Any) -> Any:
    """ṡ = u cos α / (1 − n κ), m/s: how fast the rider advances along the reference line."""
    return x[3] * ca.cos(x[1]) / (1 - x[0] * kappa)


def time_dynamics(x: Any, v: Any, kappa: Any, grade: Any, veh: Any, g: float = GRAVITY_MPS2) -> Any:
    """ẋ, the time derivative of the state (DESIGN §3), as a CasADi column."""
    s_dot = path_speed(x, kappa)
    return ca.vertcat(
        x[3] * ca.sin(x[1]),
        x[4] - kappa * s_dot,
        x[5],
        x[6] - g * grade * ca.cos(x[1]),
        x[7],
        roll_acceleration(x, veh, g),
        v[0],
        v[1],
    )


def space_dynamics(x: Any, v: Any, kappa: Any, grade: Any, veh: Any, g: float = GRAVITY_MPS2) -> Any:
    """x' = dx/ds = ẋ / ṡ, the space-domain dynamics, per metre of reference line."""
    return time_dynamics(x, v, kappa, grade, veh, g) / path_speed(x, kappa)


def gg_usage(x: Any, grade: Any, veh: Any, g: float = GRAVITY_MPS2) -> Any:
    """Use of the g-g ellipse, ((a_x − g·grade·cos α)/a_x,max)² + (u w_ψ / a_y,max)² (≤ 1 is inside)."""
    ax_max, ay_max = veh[7], veh[8]
    return ((x[6] - g * grade * ca.cos(x[1])) / ax_max) ** 2 + (x[3] * x[4] / ay_max) ** 2


def euler_step(
    x0: np.ndarray, v0: np.ndarray, kappa: float, grade: float, veh: np.ndarray, ds: float
) -> np.ndarray:
    """One forward-Euler space step x₁ = x₀ + ds·x'(x₀), numerically (used to check start states)."""
    dx = space_dynamics(ca.DM(x0), ca.DM(v0), kappa, grade, ca.DM(veh))
    return np.asarray(x0, dtype=np.float64) + ds * np.asarray(dx, dtype=np.float64).ravel()
