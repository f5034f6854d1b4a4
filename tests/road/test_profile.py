import numpy as np
import pytest

from curveguard.errors import RoadProfileError
from curveguard.road import RoadProfile
from tests.conftest import uniform_road


def test_validation_names_the_problem():
    ok = dict(curvature=[0, 0, 0], grade=[0, 0, 0], width_m=[3, 3, 3], speed_limit_mps=[10, 10, 10])
    RoadProfile.uniform(1.0, **ok)
    cases = {
        "non-finite": dict(ok, curvature=[0, np.nan, 0]),
        "width must be positive": dict(ok, width_m=[3, -1, 3]),
        "speed limit must be positive": dict(ok, speed_limit_mps=[10, 0, 10]),
        "expected 3": dict(ok, grade=[0, 0]),
        "tighter than half the lane": dict(ok, curvature=[0, 1.0, 0]),
    }
    for needle, kwargs in cases.items():
        with pytest.raises(RoadProfileError, match=needle):
            RoadProfile.uniform(1.0, **kwargs)
    with pytest.raises(RoadProfileError, match="increase strictly"):
        RoadProfile(np.array([0.0, 1.0, 1.0]), *(np.zeros(3),) * 2, np.ones(3), np.ones(3))


def test_resample_interpolates_and_keeps_the_lower_limit():
    road = RoadProfile.uniform(10.0, [0, 0.01, 0.01], [0, 0.02, 0], [3, 3.5, 3.5], [20, 20, 10])
    r = road.resample(2.5)
    assert r.n_samples == 9
    np.testing.assert_allclose(r.s_m, np.arange(9) * 2.5)
    np.testing.assert_allclose(r.curvature[:5], [0, 0.0025, 0.005, 0.0075, 0.01])
    np.testing.assert_allclose(r.grade[4], 0.02)
    # between 20 and 10 m/s the lower limit holds; at the station itself its own value
    np.testing.assert_allclose(r.speed_limit_mps, [20, 20, 20, 20, 20, 10, 10, 10, 10])


def test_ahead_is_relative_and_pads_only_when_asked():
    road = uniform_road(100, curvature=np.linspace(0, 0.01, 101))
    a = road.ahead(40.0, 20.0, 0.5)
    assert a.s_m[0] == 0 and a.s_m[-1] == pytest.approx(20.0)
    np.testing.assert_allclose(a.curvature, np.linspace(0.004, 0.006, 41), atol=1e-12)
    with pytest.raises(RoadProfileError, match="outside the road profile"):
        road.ahead(90.0, 20.0, 1.0)
    padded = road.ahead(90.0, 20.0, 1.0, pad=True)
    assert padded.curvature[-1] == pytest.approx(0.01)
    assert padded.n_samples == 21


def test_mirrored_flips_only_curvature():
    road = uniform_road(10, curvature=0.01, grade=0.03)
    m = road.mirrored()
    np.testing.assert_array_equal(m.curvature, -road.curvature)
    np.testing.assert_array_equal(m.grade, road.grade)
    np.testing.assert_array_equal(m.mirrored().curvature, road.curvature)


def test_arrays_are_read_only():
    road = uniform_road(5)
    with pytest.raises(ValueError):
        road.curvature[0] = 1.0
