"""PNG plots and the data behind them, on shipped problems."""

import struct

import numpy as np
import pytest

from feasplan.report.figures import figure_data
from feasplan.report.png import draw, plot_png


@pytest.fixture(scope="module")
def results(shipped_plans):
    wanted = {"exit-2r-waypoints", "approach-2r-jerk-limited", "ur5-escape-wrist", "puma560-wrist-exit",
              "infeasible-outward", "exit-elbow3-line"}
    return {name: result for name, (_, result) in shipped_plans.items() if name in wanted}


def _png_size(png: bytes) -> tuple[int, int]:
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", png[16:24])
    return width, height


def test_figure_data_follows_the_kinematics(results):
    """The tip path is the forward kinematics of the planned q; the skeleton's last point is
    the tip; an approach's joint distance to q_singular ends below the arrival tolerance."""
    for res in results.values():
        data = figure_data(res)
        if res.status == "infeasible":
            assert data is None
            continue
        robot = res.request.robot
        k = len(data.t) // 2
        if data.spatial:
            np.testing.assert_allclose(data.tip[k], robot.tip_pose(data.q[k])[0], atol=1e-12)
        else:
            np.testing.assert_allclose(data.tip[k, :2], robot.fk(data.q[k])[:2], atol=1e-12)
        np.testing.assert_allclose(data.skeletons[-1][-1], data.tip[-1], atol=1e-9)
        if data.task == "approach":
            assert data.joint_distance[-1] < 1e-6 and data.joint_distance[0] > 0.1
    assert [p[0] for p in figure_data(results["puma560-wrist-exit"]).phases] == ["self_motion", "exit"]
    assert "waypoints" in figure_data(results["exit-2r-waypoints"]).marks


def test_pngs_fit_the_robot(results):
    """3-D task path for spatial arms, 2-D for planar ones; a jerk panel only with jerk
    limits; the title is the whole name; the PNG parses."""
    width, height = _png_size(plot_png(results["ur5-escape-wrist"]))  # the whole path to bytes, once
    assert width > 800 and height > 800
    assert plot_png(results["infeasible-outward"]) is None
    for name, res in results.items():
        if res.status == "infeasible":
            continue
        data = figure_data(res)
        fig = draw(data)
        kinds = {ax.name for ax in fig.axes}
        assert ("3d" in kinds) == data.spatial
        titles = [ax.get_title() for ax in fig.axes]
        assert any("jerk" in t for t in titles) == (data.limits["jerk"] is not None)
        assert name in fig._suptitle.get_text()
        legends = [text.get_text() for ax in fig.axes if ax.get_legend() for text in ax.get_legend().get_texts()]
        phase_labels = [t for t in legends if t.endswith(" s") and "–" in t]
        assert len(phase_labels) == len(data.phases)  # the shaded bands are named, with their times
        if data.phases:
            assert phase_labels[0].startswith(data.phases[0][0].replace("_", " ") + ": 0–")
        import matplotlib.pyplot as plt

        plt.close(fig)


def test_log_axes_have_labelled_decades(results):
    """The task-error axis spans whole decades (at least two) so its ticks are labelled."""
    data = figure_data(results["approach-2r-jerk-limited"])
    fig = draw(data)
    ax = next(a for a in fig.axes if a.get_title().startswith("task error"))
    lo, hi = ax.get_ylim()
    assert hi / lo >= 100 and np.isclose(np.log10(lo), round(np.log10(lo)))
    import matplotlib.pyplot as plt

    plt.close(fig)
