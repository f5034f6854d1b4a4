import pytest

from curveguard.errors import InputError
from curveguard.params import Camera, CostWeights, Vehicle, WarningThresholds


def test_defaults_are_those_of_the_design():
    v = Vehicle()
    assert (v.mass, v.cog_height, v.roll_radius, v.wheel_radius, v.tyre_radius) == (
        270,
        0.64,
        0.36,
        0.30,
        0.07,
    )
    assert (v.wheel_inertia, v.rider_height, v.ax_max, v.ay_max) == (1.4, 1.5, 4.0, 7.0)
    assert Camera().height_m == 1.1  # the camera height h_c is the camera's
    w = CostWeights()
    assert (w.time, w.accel, w.jerk_x, w.jerk_yaw) == (1.0, 0.1, 0.1, 1.0)
    t = WarningThresholds()
    assert (t.caution_mps3, t.danger_mps3) == (-0.1, -0.5)


def test_bad_parameters_are_refused():
    with pytest.raises(InputError, match="mass"):
        Vehicle(mass=-1)
    with pytest.raises(InputError, match="below the caution"):
        WarningThresholds(caution_mps3=-0.5, danger_mps3=-0.1)
    with pytest.raises(InputError, match="unknown Vehicle"):
        Vehicle.from_dict({"mass": 200, "colour": 1})
    with pytest.raises(InputError, match="must be a number"):
        CostWeights.from_dict({"time": True})
    assert Vehicle.from_dict({"mass": 200}).mass == 200.0
