"""The plan's comfort (``curveguard.planning.comfort``): the steady speed is the cost's own minimum,
and the solver, given a rider's comfort weights, takes a long steady curve at his lateral
acceleration."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from curveguard.errors import InputError
from curveguard.params import GRAVITY_MPS2, CostWeights, Vehicle
from curveguard.planning import Planner, PlannerOptions, PlanProblem, RiderState
from curveguard.planning.comfort import comfort_weights, steady_lateral_mps2, steady_speed_mps
from curveguard.planning.model import STATE_NAMES
from curveguard.road.profile import RoadProfile


@pytest.mark.parametrize("kappa", [1 / 30, 1 / 150, 1 / 600])
@pytest.mark.parametrize("weights", [CostWeights(), CostWeights(accel=0.5, time=2.0)])
def test_the_steady_speed_is_where_the_cost_per_metre_is_least(kappa: float, weights: CostWeights) -> None:
    veh = Vehicle()

    def cost(u: float) -> float:  # the OCP's stage cost per metre on a steady curve (DESIGN §3)
        return weights.time / u + weights.accel * (u * u * kappa / veh.ay_max) ** 2

    best = minimize_scalar(
        cost, bounds=(0.5, np.sqrt(veh.ay_max / kappa)), method="bounded", options={"xatol": 1e-6}
    )
    assert float(steady_speed_mps(kappa, veh, weights)) == pytest.approx(best.x, rel=1e-4)


@pytest.mark.parametrize("lateral", [1.5, 2.72, 4.5, 6.0])
@pytest.mark.parametrize("radius", [40.0, 100.0, 300.0])
def test_comfort_weights_give_the_lateral_back_at_their_radius(lateral: float, radius: float) -> None:
    veh, base = Vehicle(ay_max=7.5), CostWeights(time=1.5, jerk_x=0.2)
    w = comfort_weights(lateral, veh, base, radius_m=radius)
    assert steady_lateral_mps2(radius, veh, w) == pytest.approx(lateral, rel=1e-9)
    assert (w.time, w.jerk_x, w.jerk_yaw) == (base.time, base.jerk_x, base.jerk_yaw)
    # a rider who corners harder is planned with a lighter price on the ellipse
    assert comfort_weights(lateral * 1.1, veh, base, radius_m=radius).accel < w.accel


@pytest.mark.parametrize("lateral", [0.0, -1.0, math.nan, math.inf, 7.0, 9.0])
def test_a_comfort_the_vehicle_cannot_give_is_refused(lateral: float) -> None:
    with pytest.raises(InputError, match="comfortable lateral"):
        comfort_weights(lateral, Vehicle(), CostWeights())


def test_the_planner_takes_a_steady_curve_at_the_riders_comfort() -> None:
    """A 400 m arc of 100 m radius, entered at each rider's steady speed and lean: through the middle
    of the arc the solved plan's lateral acceleration u·w_ψ averages the rider's comfort within 6 %
    (the full model uses the lane and rolls into the arc; the steady cost sees neither), 4 m/s² for
    a rider of 4 m/s² and 2.7 for the paper's weights: far more apart than either is off."""
    ds, radius = 2.0, 100.0
    n = int(400 / ds) + 1
    road = RoadProfile.uniform(
        ds_m=ds, curvature=np.full(n, 1 / radius), grade=np.zeros(n), width_m=np.full(n, 3.5),
        speed_limit_mps=np.full(n, 40.0),
    )  # fmt: skip
    veh = Vehicle()
    planner = Planner(PlannerOptions(max_iter=400))
    middle = slice(int(150 / ds), int(350 / ds))  # past the entry's transient, before the end
    speed_at, yaw_at = STATE_NAMES.index("speed"), STATE_NAMES.index("yaw_rate")
    means = []
    for weights, comfort in ((CostWeights(), 2.72), (comfort_weights(4.0, veh, CostWeights()), 4.0)):
        u_c = float(steady_speed_mps(1 / radius, veh, weights))
        start = RiderState(
            n=1.75, speed=u_c, roll=math.atan(u_c**2 / radius / GRAVITY_MPS2), yaw_rate=u_c / radius
        )
        sol = planner.solve(PlanProblem(road, start, veh, weights))
        assert sol.solved
        lateral = float(np.mean(sol.states[middle, speed_at] * sol.states[middle, yaw_at]))
        assert lateral == pytest.approx(comfort, rel=0.06)
        means.append(lateral)
    assert means[1] > 1.3 * means[0]
