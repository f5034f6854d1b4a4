import matplotlib.pyplot as plt

from curveguard.report.plots import plan_figure, save_figure


def test_plan_figure_has_the_four_panels(case80, tmp_path):
    fig = plan_figure(case80)
    axes = [ax for ax in fig.axes if ax.get_ylabel() and "curvature" not in ax.get_ylabel()]
    assert [ax.get_ylabel().split()[0] for ax in axes] == ["speed", "roll", "n", "jerk"]
    # the thresholds are drawn on the jerk panel
    ys = sorted(line.get_ydata()[0] for line in axes[3].get_lines()[1:])
    assert ys == [-0.5, -0.1]
    path = save_figure(fig, tmp_path / "plan.png")
    assert path.stat().st_size > 10_000
    plt.close("all")


def test_ride_figure_sets_the_roll_against_the_lean_the_road_asks_for():
    import numpy as np

    from curveguard.report.plots import ride_figure

    # 20 m/s through a right-hand arc of radius 80 m: the road asks for atan(400/(80·9.81)) = 27.0°
    n = 50
    timeline = {
        "time": np.arange(n) * 0.1, "speed": np.full(n, 20.0), "speed_limit": np.full(n, 25.0),
        "roll": np.full(n, np.radians(26.0)), "lane_offset": np.zeros(n), "jerk_now": np.zeros(n),
        "curvature": np.full(n, 1 / 80), "level": np.array(["safe"] * n),
    }  # fmt: skip
    fig = ride_figure(timeline)
    roll_axis = next(ax for ax in fig.axes if ax.get_ylabel() == "roll (deg)")
    rnet, road = roll_axis.get_lines()[:2]
    assert np.allclose(rnet.get_ydata(), 26.0)
    assert np.allclose(road.get_ydata(), np.degrees(np.arctan(400 / (80 * 9.81))))
    plt.close("all")
