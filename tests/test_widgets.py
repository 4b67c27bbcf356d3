"""The apps: a run gives a result, re-enables its button, and follows the sliders."""
from odolab.course.widgets import DriveApp, TrackApp


def test_drive_app_follows_its_sliders():
    app = DriveApp()
    app.path.value = "line 2 m"
    straight = app.run()
    app.errors["right_wheel_diameter"].value = 2.0
    curved = app.run()
    assert not app.button.disabled
    assert abs(curved.pose[-1, 1] - curved.pose[0, 1]) > 10 * abs(straight.pose[-1, 1] - straight.pose[0, 1])
    assert "final position error" in app.status.value


def test_track_app_reruns_with_new_errors():
    app = TrackApp(runs=1)
    first = app.run()
    app.errors["tread"].value = -3.0
    second = app.run()
    assert not app.button.disabled and app.progress.value == 2
    assert second.truth["E_b"] != first.truth["E_b"]
    assert abs(second.calibrations["exact"].E_b - second.truth["E_b"]) < 5e-3      # one lap each way
