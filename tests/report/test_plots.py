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
