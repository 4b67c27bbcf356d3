"""The apps: a run gives a result, re-enables its button, and follows the sliders; a slider move
previews the ideal twin's path at once, in the same figure, without running the physics.
"""
import io
import re

import numpy as np
import pytest

from odolab.course import DriveApp, TrackApp
from odolab.course.live import BACKENDS, LiveFigure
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
    from odolab.course import LineSpinApp
    app = LineSpinApp(errors={"wheel_base": -1.0}, backend="image")
    app.test.value = "spin 360°"
    app.run()
    error = float(app.status.value.split("%Error ")[1].split(" %")[0])
    assert -1.2 < error < -0.8                                # a 1 % short wheel base turns ~1 % too far
    app.errors["wheel_base"].value = -2.0                     # the preview: the twin's heading runs ahead
    _, ahead = app._preview.get_data()
    assert app._preview.get_visible() and 6.0 < ahead[-1] < 8.5      # ≈ 2 % of 360°
    app.test.value = "line 1 m"                               # a new test: no physical run yet, its preview
    x, _ = app._preview.get_data()
    assert len(app._true.get_data()[0]) == 0 and app._preview.get_visible() and 0.99 < x[-1] < 1.01


def test_a_run_redraws_the_figure_only_when_its_data_leave_the_view(monkeypatch):
    live = LiveFigure(backend="image")
    ax = live.axes[0]
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    (line,) = ax.plot([], [], animated=True, label="data")
    live.draw()
    draws = []
    monkeypatch.setattr(live, "draw", lambda: draws.append(ax.get_xlim()))
    line.set_data([0.1, 0.8], [0.2, 0.5])                     # inside, and filling the view: a blit
    live.update()
    assert draws == []
    line.set_data([0.0, 3.0], [0.0, 0.5])                     # out of the view: new limits, a full draw
    live.update()
    assert len(draws) == 1 and draws[0][1] >= 3.0
    line.set_data([0.0, 0.1], [0.0, 0.05])                    # a tenth of the view: a closer one, down to
    live.update()                                             # the limits set by hand, the least it shows
    assert len(draws) == 2 and draws[1] == pytest.approx((0.0, 1.0), abs=0.01)


def test_walk_app_previews_its_twin_and_says_what_it_cannot_walk():
    from odolab.calibration import mbo
    from odolab.course import WalkApp
    from odolab.experiments import walks as wk
    app = WalkApp(backend="image")
    log = app.run()
    assert "MBO with the nominal legs is off by" in app.status.value
    off = float(re.search(r"off by ([\d.]+) mm", app.status.value).group(1))
    assert off >= 1.0                               # the default walk shows what its legs do to MBO
    assert len(app._paws[0].get_offsets()) and len(app._paws[1].get_offsets())      # both pairs' footprints
    app.errors["lower"].value = 4.0                           # the preview: the twin with the new legs
    x, y = app._preview.get_data()
    expected = mbo.path(app.true_legs(), wk.ideal_angles(app.instructions()))
    assert app._preview.get_visible() and np.allclose(np.c_[x, y], expected[:, :2])
    assert app.result is log                                  # no physics yet
    app.command["theta"].value = 90.0                         # a drive-panel change previews too
    assert app._preview.get_data()[1][-1] > 0.01


def test_an_app_says_in_its_status_line_what_went_wrong_in_a_callback(monkeypatch):
    app = DriveApp(backend="image")

    def refuse():
        raise ValueError("speed must be in (0, 2] m/s, got 3.0")
    monkeypatch.setattr(app, "simulate", refuse)
    app.button.click()                                        # the button's callback: no traceback
    assert app.status.value.startswith("⚠ speed must be") and not app.button.disabled
    with pytest.raises(ValueError, match="speed must be"):    # from a cell it raises
        app.run()


def test_an_ipympl_app_leaves_the_notebooks_backend_alone():
    """Importing ipympl makes it matplotlib's backend; a live app must not turn the notebook's later
    static figures into widgets (a fresh interpreter: ipympl's import runs once per process).
    """
    import subprocess
    import sys
    code = ("import matplotlib; matplotlib.use('agg'); import matplotlib.pyplot as plt\n"
            "from odolab.course.live import LiveFigure\n"
            "LiveFigure(backend='ipympl').draw()\n"
            "print(matplotlib.get_backend(), type(plt.figure().canvas).__name__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["agg", "FigureCanvasAgg"]


def test_a_sliders_rounding_echo_neither_previews_nor_runs():
    app = DriveApp(backend="image", errors={"right_wheel_diameter": 0.4})
    app.run()
    app.mu.value = 0.8000000000000002                                     # what a view sends back
    app.errors["right_wheel_diameter"].value = 0.4000000000000001
    assert not app._preview.get_visible() and app.run_count == 1
    app.errors["right_wheel_diameter"].value = 0.45                       # a real step previews
    assert app._preview.get_visible()


def _vermillion_pixels(canvas):
    rgba = np.asarray(canvas.buffer_rgba()).astype(int)
    return int(np.sum((abs(rgba[..., 0] - 213) < 8) & (abs(rgba[..., 1] - 94) < 8) & (rgba[..., 2] < 8)))


def test_a_full_render_asked_for_by_the_browser_shows_the_moving_artists():
    """The view of ipympl asks for a full render when it comes up (refresh, draw) or resizes; a full
    render leaves animated artists out, so the data must be painted over it before it is sent.
    """
    live = LiveFigure(backend="ipympl")
    (line,) = live.axes[0].plot([0, 1], [0, 1], color="#D55E00", lw=4, animated=True)
    live.draw()
    assert _vermillion_pixels(live.figure.canvas) > 200        # our own draw paints the data
    live.figure.canvas.handle_refresh(None)                     # what the view sends when it comes up
    live.figure.canvas.handle_draw(None)                        # and the full render that follows
    assert _vermillion_pixels(live.figure.canvas) > 200        # (0 when a full render left them out)
    live.figure.canvas.manager.resize(500, 400)                 # a view that resizes the figure
    live.figure.canvas.handle_draw(None)
    assert _vermillion_pixels(live.figure.canvas) > 200
    line.set_data([0, 1], [1, 0])
    live.blit()                                                 # and a blit after it still moves the data
    assert _vermillion_pixels(live.figure.canvas) > 200


@pytest.mark.parametrize("backend", BACKENDS)
def test_saving_a_live_figure_leaves_its_later_frames_as_a_full_render_draws_them(backend):
    """A learner may save an app's figure (or ipympl make its first frame: a savefig): a saving
    render draws the moving artists itself, and kept as the background it showed every later
    blit the data twice and a moved line also where it was (seen: a browser's first look, CI).
    PDF and SVG, whose canvases keep no pixels, raised AttributeError from matplotlib.
    """
    live = LiveFigure(backend=backend)
    (line,) = live.axes[0].plot([0, 1], [0, 1], color="#D55E00", lw=4, animated=True)
    live.axes[0].set(xlim=(0, 1), ylim=(0, 1))
    live.draw()
    for fmt in ("png", "pdf", "svg"):
        live.figure.savefig(io.BytesIO(), format=fmt)
    line.set_data([0, 1], [0.9, 0.9])
    live.blit()
    blitted = np.asarray(live.figure.canvas.buffer_rgba()).copy()
    live.draw()                                                 # a full render of the same state
    assert np.array_equal(blitted, np.asarray(live.figure.canvas.buffer_rgba()))


def test_the_track_apps_titles_and_labels_fit_in_its_figure():
    """The titles and axis labels are set after the figure's first layout: every full render lays it out anew."""
    app = TrackApp(runs=1, backend="image")
    app.run()
    figure = app.figure.figure
    renderer = figure.canvas.get_renderer()
    texts = [t for ax in figure.axes for t in (ax.title, ax.xaxis.label, ax.yaxis.label) if t.get_text()]
    assert len(texts) >= 8
    for text in texts:
        box = text.get_window_extent(renderer)
        assert figure.bbox.x0 <= box.x0 and box.x1 <= figure.bbox.x1 + 0.5, text.get_text()
        assert figure.bbox.y0 <= box.y0 and box.y1 <= figure.bbox.y1 + 0.5, text.get_text()


def _inside(ax, points):
    (x0, y0), (x1, y1) = ax.viewLim.get_points()
    return len(points) and all(x0 <= x <= x1 and y0 <= y <= y1 for x, y in points)


def test_a_benchs_hypothesis_stays_in_view_after_a_run():
    """The benches' line-and-spin and lap panels have a categorical x axis set by hand: a run's new
    limits keep it, so the hypothesis's markers (and the measurements) stay where they are drawn.
    """
    from odolab.course.mystery import MysteryRobot, _answers, _truth
    from odolab.course.runner import ExperimentRunner, LapRunner
    truth, robot = _truth(5, "diffdrive"), MysteryRobot(5)
    nominal = robot.nominal
    errors = {name: (getattr(truth, name) / getattr(nominal, name) - 1) * 100
              for name in ("right_wheel_diameter", "left_wheel_diameter", "wheel_base")}
    bench = ExperimentRunner(robot, backend="image", errors=errors)
    bench.experiment.value = "line 1 m (3 runs)"
    bench.run()
    percent = bench.figure.axes[1]
    assert percent.get_xlim() == (-0.6, 1.6) and _inside(percent, bench._predicted["line"].get_offsets())
    car = MysteryRobot(5, "carlike")
    answers = _answers(5, "carlike")
    laps = LapRunner(car, backend="image", errors={k: (answers[k] - 1) * 100 for k in ("E_b", "E_d")})
    laps.run()
    ax = laps.figure.axes[0]
    predicted = [c for c in ax.collections if c.get_label() == "your hypothesis"][0].get_offsets()
    assert ax.get_xlim() == (-0.6, 1.6) and _inside(ax, predicted) and len(predicted) == 2


def _miss_mm(app):
    return float(re.search(r"the preview ends ([\d.]+) mm", app.status.value).group(1))


@pytest.mark.parametrize("path", list(DriveApp.PATHS))
def test_a_run_tells_how_far_the_preview_ends_from_it(path):
    """Beside each run, the status says what its preview is worth: the distance from the preview's
    end (for the settings just run) to the end of the physical path drawn.
    """
    app = DriveApp(backend="image", errors={"right_wheel_diameter": 1.0, "wheel_base": -2.0})
    app.path.value = path
    app.run()
    x, y = app.preview_path()
    tx, ty = app._true.get_data()
    assert _miss_mm(app) == pytest.approx(np.hypot(x[-1] - tx[-1], y[-1] - ty[-1]) * 1000, abs=0.5)
    app.mu.value = 0.05                                   # an icy floor: the physics slips, the twin cannot
    app.run()
    assert _miss_mm(app) > 10


def test_the_track_and_line_spin_apps_tell_their_previews_miss_too():
    from odolab.course import LineSpinApp
    app = TrackApp(runs=1, backend="image")
    app.run()
    x, y = app.preview_path()
    true_lap = app.result.paths("ccw", app.METHODS)[0]
    assert _miss_mm(app) == pytest.approx(np.hypot(x[-1] - true_lap[-1, 0], y[-1] - true_lap[-1, 1]) * 1000, abs=0.5)
    spin = LineSpinApp(backend="image", errors={"wheel_base": -1.0})
    spin.test.value = "spin 360°"
    spin.run()
    _, ahead = spin.preview_path()
    _, run = spin._true.get_data()
    told = float(re.search(r"the preview ends ([\d.]+) ° in heading", spin.status.value).group(1))
    assert told == pytest.approx(abs(ahead[-1] - run[-1]), abs=0.05)


def test_a_bench_does_not_judge_the_learners_hypothesis():
    from odolab.course.mystery import MysteryRobot
    from odolab.course.runner import ExperimentRunner
    bench = ExperimentRunner(MysteryRobot(5), backend="image")
    bench.run()
    assert bench.status.value.startswith("run 1 · ") and "preview ends" not in bench.status.value


def test_every_app_is_in_the_registry_in_its_own_module_and_previews_its_demo_slider():
    """The common checks every live app passes: the registry (``odolab.course.apps()``) knows it, it
    subclasses the public base, it lives in a module of its own (the capstone's two benches share
    one), and after a run, moving the slider its demonstration names redraws the preview.
    """
    import inspect

    from odolab import course
    from odolab.course.app import App
    classes = course.apps()
    assert [c.NAME for c in classes] == ["drive", "line_spin", "track", "walk", "capstone", "capstone_car"]
    modules = {c.__module__ for c in classes}
    assert len(modules) == len(classes) - 1 and "odolab.course.widgets" not in modules
    for cls in classes:
        assert issubclass(cls, App) and inspect.getmodule(cls).__name__.startswith("odolab.course.")
        app = cls.demo()
        slider = app.demo_slider()
        assert slider.description == cls.DEMO_SLIDER
        app.run()                                            # a bench previews what was measured: one run
        before = np.asarray(app.figure.figure.canvas.buffer_rgba()).copy()
        slider.value = slider.value + 5 * slider.step      # no event loop here: the move previews at once
        after = np.asarray(app.figure.figure.canvas.buffer_rgba())
        assert (before != after).any(axis=-1).sum() > 50, cls.NAME   # the frame shows the preview
