"""The apps: a run gives a result, re-enables its button, and follows the sliders; a slider move
previews the ideal twin's path at once, in the same figure, without running the physics."""
import numpy as np
import pytest

from odolab.course.live import BACKENDS, LiveFigure
from odolab.course.widgets import DriveApp, TrackApp
from odolab.drive import drive
from odolab.robots.ideal import IdealDiffDrive, IdealWorld


def test_drive_app_follows_its_sliders():
    app = DriveApp()
    app.path.value = "line 2 m"
    straight = app.run()
    app.errors["right_wheel_diameter"].value = 2.0
    curved = app.run()
    assert not app.button.disabled
    assert abs(curved.pose[-1, 1] - curved.pose[0, 1]) > 10 * abs(straight.pose[-1, 1] - straight.pose[0, 1])
    assert "final position error" in app.status.value


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_slider_move_previews_the_ideal_twin_in_the_same_figure(backend):
    app = DriveApp(backend=backend)
    result, widget = app.run(), app.figure.widget
    app.errors["wheel_base"].value = -2.0                     # the observer previews; no physics
    assert app.result is result and app.figure.widget is widget
    x, y = app._preview.get_data()
    assert app._preview.get_visible() and len(x) > 100
    world = IdealWorld(seed=0)                                # the twin itself, with the slider's robot
    (twin,) = drive([IdealDiffDrive(world, true=app.true_geometry())], [app.PATHS[app.path.value](app.speed.value)],
                    increments_per_rev=20480, method="midpoint")
    assert np.allclose(np.c_[x, y], twin.pose[:, :2] - twin.pose[0, :2], atol=1e-4)
    app.run()                                                 # the physics replaces the preview
    assert not app._preview.get_visible() and app.result is not result


def test_track_app_reruns_with_new_errors():
    app = TrackApp(runs=1)
    first = app.run()
    app.errors["tread"].value = -3.0
    second = app.run()
    assert not app.button.disabled
    assert second.truth["E_b"] != first.truth["E_b"]
    assert abs(second.calibrations["exact"].E_b - second.truth["E_b"]) < 5e-3      # one lap each way


def test_track_app_previews_a_lap_of_the_twin():
    app = TrackApp(runs=1, backend="image")
    app.run()
    before = app.figure.widget.value
    app.errors["tread"].value = 5.0
    x, y = app._preview.get_data()
    assert app.figure.widget.value != before                  # the figure changed without a run
    assert -1.0 < np.min(x) and np.max(x) < 4.0 and -0.1 < np.min(y) and np.max(y) < 1.7   # on the stadium


def test_live_figure_rejects_an_unknown_backend():
    with pytest.raises(ValueError, match="backend must be one of"):
        LiveFigure(backend="svg")


def test_line_spin_app_previews_and_reports_the_papers_percent_error():
    from odolab.course.widgets import LineSpinApp
    app = LineSpinApp(errors={"wheel_base": -1.0}, backend="image")
    app.test.value = "spin 360°"
    app.run()
    error = float(app.status.value.split("%Error ")[1].split(" %")[0])
    assert -1.2 < error < -0.8                                # a 1 % short wheel base turns ~1 % too far
    app.errors["wheel_base"].value = -2.0                     # the preview: the twin's heading runs ahead
    _, ahead = app._preview.get_data()
    assert app._preview.get_visible() and 6.0 < ahead[-1] < 8.5      # ≈ 2 % of 360°
    app.test.value = "line 1 m"
    assert not app._preview.get_visible() and len(app._true.get_data()[0]) == 0   # a new test: a clean figure
