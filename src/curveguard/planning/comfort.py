"""How fast the plan's cost lets it take a curve, and the cost weight that makes that a given rider's.

The planner's cost per metre (DESIGN §3) holds ``q_t/u`` for time and ``q_a·gg`` for the g-g usage
gg = (a_x/a_x,max)² + (a_y/a_y,max)². On a steady curve of curvature κ (a_x = 0, a_y = u²κ) the cost
per metre ``f(u) = q_t/u + q_a·(u²κ/a_y,max)²`` is least where ``f'(u) = 0``:

    u_c(κ) = (q_t·a_y,max² / (4·q_a·κ²))^(1/5),

capped at the grip speed √(a_y,max/|κ|). Its lateral acceleration u_c²κ grows as κ^(1/5): the paper's
weights (q_t = 1, q_a = 0.1, a_y,max = 7 m/s²) ride a 100 m radius at 16.5 m/s, 2.72 m/s², a 50 m
one at 3.1 m/s² and a 200 m one at 2.4 m/s². The vehicle's limits a_x,max and a_y,max are physical
(the constraint gg ≤ 1); q_a is the plan's **comfort**: how much of the ellipse the planned rider
is willing to use. :func:`comfort_weights` sets it from a rider's own comfortable lateral
acceleration (:class:`curveguard.pipeline.rider_profile.RiderProfile`), inverting u_c at a
reference radius:

    u_c(κ_ref)²·κ_ref = a_c   ⇔   q_a = q_t·a_y,max²·√κ_ref / (4·a_c^(5/2)).

One weight prices both axes of the ellipse, so a rider who corners harder is also planned to brake
and accelerate harder (the simulated and estimated riders' braking grows with their cornering).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curveguard.errors import InputError
from curveguard.params import CostWeights, Vehicle

REFERENCE_RADIUS_M = 100.0
"""The radius at which :func:`comfort_weights` matches the plan's steady lateral acceleration to the
rider's, m."""


def steady_speed_mps(curvature: ArrayLike, vehicle: Vehicle, weights: CostWeights) -> NDArray[np.float64]:
    """The speed at which the plan's cost per metre on a steady curve is least (module docstring),
    ``(q_t·a_y,max² / (4·q_a·κ²))^(1/5)``, capped at the grip speed √(a_y,max/|κ|); inf where κ = 0.

    At q_t = 1, q_a = 0.1, a_y,max = 7 m/s²: a 100 m radius is taken at (49/(0.4·10⁻⁴))^(1/5) ≈ 16.5 m/s,
    a lateral acceleration of 2.7 m/s²; without a price on usage the plan rides at grip:

    >>> [round(float(u), 1) for u in steady_speed_mps([0.01, 0.0], Vehicle(), CostWeights())]
    [16.5, inf]
    >>> round(float(steady_speed_mps(0.01, Vehicle(), CostWeights(accel=0.0))), 2)  # √(7·100)
    26.46
    """
    kappa = np.abs(np.asarray(curvature, dtype=np.float64))
    with np.errstate(divide="ignore"):
        grip = np.sqrt(vehicle.ay_max / kappa)
        if weights.accel <= 0.0:
            return grip
        if weights.time <= 0.0:  # nothing asks the plan to move on: it keeps no speed anywhere
            return np.zeros_like(kappa)
        steady = (weights.time * vehicle.ay_max**2 / (4.0 * weights.accel * kappa**2)) ** 0.2
    return np.minimum(steady, grip)


def _check_radius(radius_m: float) -> None:
    if not (math.isfinite(radius_m) and radius_m > 0):
        raise InputError(f"a curve radius must be a positive finite number of metres, not {radius_m!r}")


def steady_lateral_mps2(radius_m: float, vehicle: Vehicle, weights: CostWeights) -> float:
    """The plan's lateral acceleration on a steady curve of ``radius_m`` (m > 0), u_c²/R, m/s².

    >>> round(steady_lateral_mps2(100.0, Vehicle(), CostWeights()), 2)
    2.72
    """
    _check_radius(radius_m)
    return float(steady_speed_mps(1.0 / radius_m, vehicle, weights)) ** 2 / radius_m


def comfort_weights(
    lateral_mps2: float,
    vehicle: Vehicle,
    weights: CostWeights,
    radius_m: float = REFERENCE_RADIUS_M,
) -> CostWeights:
    """``weights`` with q_a such that the plan takes a steady curve of ``radius_m`` at the lateral
    acceleration ``lateral_mps2`` (m/s², in (0, a_y,max)): q_a = q_t·a_y,max²/(4·a_c^(5/2)·√R).

    The paper's weights are a rider of 2.72 m/s² at 100 m; one of 4.5 is planned with a lighter price
    on usage, one of 2 with a heavier one, and the round trip gives the lateral back:

    >>> veh, w = Vehicle(), CostWeights()
    >>> round(comfort_weights(steady_lateral_mps2(100.0, veh, w), veh, w).accel, 6)
    0.1
    >>> [round(comfort_weights(a, veh, w).accel, 4) for a in (2.0, 4.5)]
    [0.2166, 0.0285]
    >>> round(steady_lateral_mps2(100.0, veh, comfort_weights(4.5, veh, w)), 6)
    4.5
    >>> comfort_weights(7.5, veh, w)
    Traceback (most recent call last):
    ...
    curveguard.errors.InputError: a comfortable lateral acceleration of 7.5 m/s² is not below ...
    """
    _check_radius(radius_m)
    if isinstance(lateral_mps2, bool) or not (
        isinstance(lateral_mps2, int | float) and math.isfinite(lateral_mps2) and lateral_mps2 > 0
    ):
        raise InputError(
            f"a comfortable lateral acceleration must be a positive number of m/s², not {lateral_mps2!r}"
        )
    if lateral_mps2 >= vehicle.ay_max:
        raise InputError(
            f"a comfortable lateral acceleration of {lateral_mps2:g} m/s² is not below the vehicle's grip "
            f"(a_y,max = {vehicle.ay_max:g} m/s²)"
        )
    if weights.time <= 0.0:
        raise InputError("the plan's comfort needs a positive time weight q_t (nothing else moves it on)")
    q_a = weights.time * vehicle.ay_max**2 / (4.0 * lateral_mps2**2.5 * math.sqrt(radius_m))
    return replace(weights, accel=q_a)
