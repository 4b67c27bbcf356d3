"""ipywidgets apps for the notebooks: the same controls for the same things.

Every lab uses the same three parts: an **error-injection panel** (sliders in
%), a **drive panel** (what to drive, how fast, on what floor) and a **run
button** that disables itself while the simulation runs.  The apps keep their
last result in ``app.result`` so a notebook can check it with an assertion.

The apps are live: each keeps one figure (:class:`~odolab.course.live.LiveFigure`)
and updates its artists in place.  Moving an error slider draws at once a
*preview*, the path of the ideal kinematic twin (the same drive computer, no
physics: :mod:`odolab.robots.ideal`) over the last physical run; when the slider
rests for :data:`SETTLE_S` (or Run is pressed) the physics runs and replaces the
preview.  ``app.preview()`` and ``app.run()`` are what the sliders and the button
call, so a notebook, a test and ``odolab bench`` drive the same code path.
"""
from __future__ import annotations

import asyncio
import html

import ipywidgets as w
import numpy as np

from odolab import tracks
from odolab.calibration import mbo, twincat
from odolab.course import plots, tables
from odolab.course.live import LiveFigure
from odolab.errors import DiffDriveErrors
from odolab.experiments import drive_once
from odolab.experiments import quadruped as qx
from odolab.experiments.diffdrive import ideal_counts, ideal_path
from odolab.experiments.track import no_slip_lap, segment_overruns, steering_calibration, track_protocol, track_runs
from odolab.kinematics.geometry import NOMINAL_LEGS, CarGeometry, DiffDriveGeometry
from odolab.robots.carlike import Steering
from odolab.robots.gait import check_command

_STYLE = {"description_width": "11em"}
_LAYOUT = w.Layout(width="30em")
SETTLE_S = 0.4
"""Seconds a slider must rest before the physics re-runs on its own."""
PREVIEW_GAP_S = 0.05
"""While a slider is dragged, previews are drawn at most this often (the last value always is)."""
PREVIEW = {"color": "0.45", "ls": "--", "lw": 1.4, "label": "ideal twin (preview)", "animated": True}


def percent_slider(description, value=0.0, low=-3.0, high=3.0, step=0.05):
    """A slider for a relative error in %; it reports every move while dragged (``continuous_update``)."""
    return w.FloatSlider(value=value, min=low, max=high, step=step, description=description,
                         readout_format="+.2f", style=_STYLE, layout=_LAYOUT, continuous_update=True)


def error_panel_diffdrive():
    """Sliders for a differential drive's systematic errors (%): right, left wheel, wheel base."""
    return {
        "right_wheel_diameter": percent_slider("right wheel Ø (%)"),
        "left_wheel_diameter": percent_slider("left wheel Ø (%)"),
        "wheel_base": percent_slider("wheel base (%)"),
    }


def _running_loop():
    """The kernel's event loop while a widget message is handled, else None."""
    try:
        return asyncio.get_running_loop()
    except RuntimeError:
        return None


def _float_echo(change):
    """Whether a value change is only rounding: a slider's view snaps a float to its step in
    floating point (0.8 → 0.8000000000000002) and sends it back when it first shows."""
    old, new = change["old"], change["new"]
    return isinstance(old, float) and isinstance(new, float) and abs(new - old) <= 1e-9 * max(1.0, abs(old))


def run_button(description="Run"):
    """The run button of every app."""
    return w.Button(description=description, button_style="primary", icon="play")


class _App:
    """What every app shares: a live figure, a preview on every slider move, a physics run on
    Run or when the sliders rest, a status line ("run n · what it found · how far the preview
    ends from it").  Subclasses give ``settings()``, ``simulate()``, ``draw_result()`` (which
    returns the status's summary) and ``preview_path()``; the figure's physical curve is the
    ``_true`` line, against which the preview's accuracy is told (:meth:`preview_miss`)."""

    def _start(self, figure, controls, errors=None):
        for name, value in (errors or {}).items():     # before any view exists: nothing to race with
            if name not in self.errors:
                raise ValueError(f"errors must name sliders of {sorted(self.errors)}, got {name!r}")
            self.errors[name].value = value
        self.figure = figure
        self.button = run_button()
        self.status = w.HTML()
        self.table = w.HTML()                     # an app's table, as preformatted text
        self.result, self._ran, self.run_count = None, None, 0
        self._timer = self._trailing = None
        self._last_preview = -np.inf
        self.button.on_click(lambda _: self._safely(self.run))
        for control in (*self.errors.values(), *controls):      # any change previews, then settles
            control.observe(self._moved, names="value")
        self.widget = w.VBox([w.HTML("<b>Errors</b>"), *self.errors.values(), w.HTML("<b>Drive</b>"),
                              *controls, self.button, self.status, figure.widget, self.table])

    def run(self):
        """Simulate and redraw; the button is disabled meanwhile.  Returns the result."""
        for pending in (self._timer, self._trailing):    # this run answers every pending move
            if pending is not None:
                pending.cancel()
        self._timer = self._trailing = None
        self.button.disabled = True
        self.status.value = "running the physics…"
        try:
            self._ran = self.settings()
            self.result = self.simulate()
            self.run_count += 1
            parts = (f"run {self.run_count}", self.draw_result(), self.preview_miss())   # the number: a new run
            self.status.value = " · ".join(part for part in parts if part)
            self._hide_preview()
            self.figure.update()
        finally:
            self.button.disabled = False
        return self.result

    def preview_miss(self):
        """How far the preview for the settings just run ends from the physics' run: what the
        preview is worth, told beside it (the twin has no slip, and previews model it in part)."""
        x, y = self.preview_path()
        tx, ty = self._true.get_data()
        return f"the preview ends {np.hypot(x[-1] - tx[-1], y[-1] - ty[-1]) * 1000:.0f} mm from this run's path"

    def preview(self):
        """Draw the ideal twin's path for the sliders' current values over the last run."""
        x, y = self.preview_path()
        self._preview.set_data(x, y)
        self._preview.set_visible(True)
        self.figure.blit()
        return x, y

    def _hide_preview(self):
        """The physics has landed (or a setting was refused): the preview goes."""
        self._preview.set_visible(False)

    def _moved(self, change):
        if _float_echo(change):                   # a browser's slider snapping the value to its step
            return
        loop = _running_loop()
        if loop is None:                          # a script or a test: preview at once, run() is explicit
            self._safely(self.preview)
            return
        if loop.time() - self._last_preview >= PREVIEW_GAP_S:
            self._preview_now()
        elif self._trailing is None:              # throttled: the latest value is drawn a moment later
            self._trailing = loop.call_later(PREVIEW_GAP_S, self._preview_now)
        if self._timer is not None:
            self._timer.cancel()
        self._timer = loop.call_later(SETTLE_S, self._settled)   # the physics once the sliders rest

    def _preview_now(self):
        self._trailing = None
        self._safely(self.preview)
        self._last_preview = _running_loop().time()

    def _settled(self):
        self._timer = None
        if self.settings() != self._ran:          # a notebook's own run() may have done it already
            self._safely(self.run)

    def _safely(self, action):
        """``action()`` for a slider or the button: settings the robot cannot do are said in the
        status line (a call from a cell raises them as it should)."""
        try:
            return action()
        except ValueError as error:
            self._hide_preview()
            self.status.value = f"⚠ {html.escape(str(error))}"
            return None

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)


class DriveApp(_App):
    """Drive the differential-drive robot along a test path and watch both paths.

    The panel injects wheel-diameter and wheel-base errors; the drive panel
    chooses the path (a circle of 0.4 m radius, the first because it drives in a quarter of a
    second of computing; a 1 m square; a 2 m line; one turn on the spot), the speed and the
    floor's μ; ``errors`` ({slider name: %}) sets the sliders before they are shown.
    ``app.result`` holds the last :class:`~odolab.drive.DriveLog`.
    The preview is exact for the ideal twin: its encoders log the same counts
    whatever its true geometry (:func:`~odolab.experiments.diffdrive.ideal_counts`),
    so each slider move only re-integrates them (:func:`~odolab.experiments.diffdrive.ideal_path`).
    """

    PATHS = {
        "circle r 0.4 m (ccw)": lambda v: tracks.circle(0.4, v),
        "square 1 m (ccw)": lambda v: tracks.square(1.0, "ccw", v, 4 * v),
        "line 2 m": lambda v: tracks.line(2.0, v),
        "spin 360°": lambda v: tracks.spin(2 * np.pi, 4 * v),
    }

    def __init__(self, seed=0, backend=None, errors=None):
        self.seed = seed
        self.errors = error_panel_diffdrive()
        self.path = w.Dropdown(options=list(self.PATHS), description="path", style=_STYLE,
                               layout=_LAYOUT)
        self.speed = w.FloatSlider(value=0.5, min=0.05, max=1.5, step=0.05, description="speed (m/s)",
                                   style=_STYLE, layout=_LAYOUT)
        self.mu = w.FloatSlider(value=0.8, min=0.05, max=1.0, step=0.05, description="floor μ",
                                style=_STYLE, layout=_LAYOUT)
        self._counts = {}
        figure = LiveFigure(figsize=(6.0, 4.5), backend=backend)
        ax = figure.axes[0]
        (self._true,) = ax.plot([], [], color=plots.COLORS["true"], lw=2, label="true path (pen)", animated=True)
        (self._odometry,) = ax.plot([], [], color=plots.COLORS["odometry"], lw=1.5, ls="--", label="odometry",
                                    animated=True)
        (self._preview,) = ax.plot([], [], **PREVIEW)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(loc="best", fontsize="small")
        self._start(figure, [self.path, self.speed, self.mu], errors)
        figure.draw()

    def settings(self):
        return (tuple(s.value for s in self.errors.values()), self.path.value, self.speed.value, self.mu.value)

    def true_geometry(self):
        """The robot the sliders describe (DiffDriveGeometry, m)."""
        errors = DiffDriveErrors(**{k: s.value / 100 for k, s in self.errors.items()})
        return errors.apply(DiffDriveGeometry())

    def simulate(self):
        """Run the chosen path with the panel's settings; return the DriveLog."""
        program = self.PATHS[self.path.value](self.speed.value)
        return drive_once(program, self.true_geometry(), mu=self.mu.value, seed=self.seed)

    def preview_path(self):
        """The ideal twin's true path (x, y arrays, m) for the sliders' current errors."""
        key = (self.path.value, self.speed.value)
        if key not in self._counts:               # one twin run per path and speed, then reused
            self._counts[key] = ideal_counts(self.PATHS[key[0]](key[1]))
        path = ideal_path(self._counts[key], self.true_geometry())
        return path[:, 0], path[:, 1]

    def draw_result(self):
        """The paths of the last run, and its final position error."""
        log = self.result
        true = log.pose - log.pose[0]
        end_error = np.hypot(*(true[-1, :2] - log.odometry[-1, :2]))
        summary = f"final position error: {end_error * 1000:.1f} mm"
        self._true.set_data(true[:, 0], true[:, 1])
        self._odometry.set_data(log.odometry[:, 0], log.odometry[:, 1])
        return summary


class LineSpinApp(_App):
    """The TwinCAT paper's tests, one run at a time: the 1 m line and the 360° and 1080° spins.

    The figure shows what each test measures: for the line, how far the robot strays sideways
    (mm) along the way; for a spin, how far its true heading runs ahead of the odometry's (°).
    The status line gives the run's %Error as the paper's tables do.  The preview is exact for
    the ideal twin (see :class:`DriveApp`).  ``app.result`` holds the last DriveLog.
    """

    TESTS = {"line 1 m": lambda v: tracks.line(1.0, v), "spin 360°": lambda v: tracks.spin(2 * np.pi, 4 * v),
             "spin 1080°": lambda v: tracks.spin(6 * np.pi, 4 * v)}

    def __init__(self, seed=0, backend=None, errors=None):
        self.seed = seed
        self.errors = error_panel_diffdrive()
        self.test = w.Dropdown(options=list(self.TESTS), description="test", style=_STYLE, layout=_LAYOUT)
        self.speed = w.FloatSlider(value=0.2, min=0.025, max=0.5, step=0.025, description="speed (m/s)",
                                   style=_STYLE, layout=_LAYOUT)
        self._counts = {}
        figure = LiveFigure(figsize=(6.0, 4.0), backend=backend)
        ax = figure.axes[0]
        (self._true,) = ax.plot([], [], color=plots.COLORS["true"], lw=2, label="physical robot", animated=True)
        (self._preview,) = ax.plot([], [], **PREVIEW)
        ax.axhline(0, color="0.6", lw=0.8)
        ax.legend(loc="best", fontsize="small")
        self.test.observe(lambda _: self._relabel(), names="value")
        self._start(figure, [self.test, self.speed], errors)
        self._relabel()

    def _relabel(self):
        ax = self.figure.axes[0]
        line = self.test.value.startswith("line")
        ax.set_xlabel("distance along the line (m)" if line else "odometry's heading (°)")
        ax.set_ylabel("sideways (mm)" if line else "true − odometry heading (°)")
        self._true.set_data([], [])
        self._preview.set_visible(False)
        self.figure.draw()

    def settings(self):
        return (tuple(s.value for s in self.errors.values()), self.test.value, self.speed.value)

    def true_geometry(self):
        """The robot the sliders describe (DiffDriveGeometry, m)."""
        return DiffDriveErrors(**{k: s.value / 100 for k, s in self.errors.items()}).apply(DiffDriveGeometry())

    def _curve(self, true, odometry):
        """What the figure plots for poses (n, 3) of the truth and of the odometry, both from the start."""
        if self.test.value.startswith("line"):
            return true[:, 0], true[:, 1] * 1000
        return np.degrees(odometry[:, 2]), np.degrees(true[:, 2] - odometry[:, 2])

    def simulate(self):
        """One run of the chosen test with the panel's robot; return its DriveLog."""
        return drive_once(self.TESTS[self.test.value](self.speed.value), self.true_geometry(), seed=self.seed)

    def preview_path(self):
        key = (self.test.value, self.speed.value)
        if key not in self._counts:
            self._counts[key] = ideal_counts(self.TESTS[key[0]](key[1]))
        counts = self._counts[key]
        return self._curve(ideal_path(counts, self.true_geometry()), ideal_path(counts, DiffDriveGeometry()))

    def preview_miss(self):
        """How far the preview's curve ends from the run's: sideways (mm) on the line, in heading (°) on a spin."""
        _, y = self.preview_path()
        _, ty = self._true.get_data()
        unit = "mm sideways" if self.test.value.startswith("line") else "° in heading"
        return f"the preview ends {abs(y[-1] - ty[-1]):.1f} {unit} from this run"

    def draw_result(self):
        """The run's curve and its %Error (odometry − measured, over measured: the paper's tables)."""
        log = self.result
        true = log.pose - log.pose[0]
        self._true.set_data(*self._curve(true, log.odometry))
        if self.test.value.startswith("line"):
            odometry, measured, unit, scale = np.hypot(*log.odometry[-1, :2]), np.hypot(*true[-1, :2]), "mm", 1000
        else:
            odometry, measured, unit, scale = log.odometry[-1, 2], true[-1, 2], "°", np.degrees(1.0)
        error = float(twincat.percent_error(odometry, measured)) * 100
        return (f"odometry {odometry * scale:.1f} {unit}, true {measured * scale:.1f} {unit}: "
                f"%Error {error:+.2f} %")


class TrackApp(_App):
    """The car on the stadium track: inject errors, run the protocol, compare the methods.

    Error panel: tread and each rear wheel's diameter (%), steering offset (°);
    drive panel: noise, speed, laps per direction; ``errors`` ({slider name: %}) sets the
    sliders before they are shown.  ``app.result`` holds the last
    :class:`~odolab.experiments.track.TrackResult`.  The preview is the ideal
    twin's CCW lap, segment by segment (:func:`~odolab.experiments.track.no_slip_lap`):
    the same commands from the same steering fit, no slip.
    """

    METHODS = ("uncalibrated", "small_angle", "exact")

    def __init__(self, seed=0, runs=10, backend=None, errors=None):
        self.seed = seed
        self.errors = {"tread": percent_slider("tread (%)", 3.5, -6.0, 6.0, 0.1),
                       "right_wheel_diameter": percent_slider("right wheel Ø (%)", 2.1, -4.0, 4.0),
                       "left_wheel_diameter": percent_slider("left wheel Ø (%)", -2.1, -4.0, 4.0)}
        self.offset = w.FloatSlider(value=0.0, min=-3.0, max=3.0, step=0.1, description="steering offset (°)",
                                    style=_STYLE, layout=_LAYOUT)
        self.noise = w.Dropdown(options=["default", "none"], description="noise", style=_STYLE, layout=_LAYOUT)
        self.speed = w.FloatSlider(value=1.0, min=0.3, max=3.5, step=0.1, description="speed (m/s)",
                                   style=_STYLE, layout=_LAYOUT)
        self.runs = w.IntSlider(value=runs, min=1, max=30, description="laps each way", style=_STYLE,
                                layout=_LAYOUT)
        self._fits, self._overruns, self._data = {}, {}, None
        figure = LiveFigure(1, 3, figsize=(15.0, 4.4), backend=backend)
        (self._preview,) = figure.axes[2].plot([], [], **PREVIEW)
        self._start(figure, [self.offset, self.noise, self.speed, self.runs], errors)
        figure.draw()

    def settings(self):
        return (tuple(s.value for s in self.errors.values()), self.offset.value, self.noise.value,
                self.speed.value, self.runs.value)

    def true_geometry(self):
        """The car the sliders describe (CarGeometry, m)."""
        n = CarGeometry()
        e = {k: s.value / 100 for k, s in self.errors.items()}
        return CarGeometry(n.wheelbase, n.tread * (1 + e["tread"]),
                           n.right_wheel_diameter * (1 + e["right_wheel_diameter"]),
                           n.left_wheel_diameter * (1 + e["left_wheel_diameter"]))

    def _steering_fit(self):
        offset = np.radians(self.offset.value)
        key = (offset, self.noise.value)
        if key not in self._fits:                       # the servo did not change: reuse its fit
            self._fits[key] = steering_calibration(Steering(offset=offset), noise=self.noise.value,
                                                   seed=self.seed)
        return self._fits[key]

    def simulate(self):
        """Run the protocol with the panels' settings; return the TrackResult."""
        fit = self._steering_fit()
        return track_protocol(true=self.true_geometry(), runs=self.runs.value, speed=self.speed.value,
                              noise=self.noise.value, seed=self.seed, steering_offset=np.radians(self.offset.value),
                              steering_fit=fit, one_world=True)

    def preview_path(self):
        """The ideal twin's CCW lap (x, y arrays in the track frame, m) for the sliders' current values:
        :func:`~odolab.experiments.track.no_slip_lap`, with the overruns of one twin lap per speed."""
        speed = self.speed.value
        if speed not in self._overruns:                 # one twin lap per speed, then reused
            (_, lap) = track_runs(CarGeometry(), runs=1, speed=speed, noise="none", model="kinematic")
            self._overruns[speed] = segment_overruns(lap)
        path = no_slip_lap(self.true_geometry(), steering=Steering(offset=np.radians(self.offset.value)),
                           belief=self._steering_fit().belief, overruns=self._overruns[speed], speed=speed)
        return path[:, 0], path[:, 1]

    def draw_result(self):
        """The methods' table, the final-position clouds and one lap's paths, updated in place."""
        exact = self.result.errors["exact"]
        summary = (f"position RMSE after exact calibration: {exact.position_rmse * 1000:.0f} mm "
                   f"({self.result.elapsed_s:.1f} s)")
        self.table.value = f"<pre>{html.escape(tables.format_track(self.result))}</pre>"
        clouds = [self.result.errors[name] for name in self.METHODS]
        points = [e.position[e.cw if cw else ~e.cw] for cw in (True, False) for e in clouds]
        true_path, paths = self.result.paths("ccw", self.METHODS)
        lines = [true_path, *paths.values()]
        if self._data is None:                          # the first result: the figure's artists
            self._draw_first(points, lines)
        for artist, xy in zip(self._data[:len(points)], points, strict=True):
            artist.set_offsets(xy[:, :2])
        for artist, xy in zip(self._data[len(points):], lines, strict=True):
            artist.set_data(xy[:, 0], xy[:, 1])
        return summary

    def _draw_first(self, points, lines):
        """The three panels of notebook 03's figures, their data artists animated (then only moved)."""
        cw, ccw, track = self.figure.axes
        for ax in (cw, ccw, track):
            ax.cla()
        plots.final_position_clouds(cw, self.result, "cw", self.METHODS)
        plots.final_position_clouds(ccw, self.result, "ccw", self.METHODS)
        plots.track_paths(track, *self.result.paths("ccw", self.METHODS), title="CCW: odometry by method")
        (self._preview,) = track.plot([], [], **PREVIEW)
        self._data = [*cw.collections, *ccw.collections, *(line for line in track.lines
                                                         if line.get_label() not in ("", PREVIEW["label"])
                                                         and not line.get_label().startswith("_"))]
        for artist in self._data:
            artist.set_animated(True)
        self._true = self._data[len(points)]            # the true CCW lap: what the preview sketches
        self.figure.draw()


class WalkApp(_App):
    """The quadruped's walk: inject leg errors, command a walk, see where the support paws stood.

    Error panel: upper (L1) and lower (L2) leg lengths (%) and the rotator's and the knee's zero
    offsets (°) of the true legs (the defaults are notebook 04's ``TRUE_LEGS``); drive panel: the
    walk command {C(x mm/s, y mm/s, θ °/s), T s} and the floor.  The figure shows the trunk's
    true path, MBO's odometry with the *nominal* legs (what an uncalibrated robot believes) and
    the support pairs' footprints.  The preview is the quadruped's ideal twin
    (:func:`~odolab.experiments.quadruped.ideal_angles`): the engine's joint targets, the same
    for any legs, walked by the triangle model of the sliders' legs — no slip, no servo lag, no
    knee twist or play, which is what the physics adds when it lands.
    ``app.result`` holds the last :class:`~odolab.experiments.quadruped.WalkLog`.
    """

    PAIR_STYLE = ({"marker": "^", "color": plots.COLORS["ccw"], "label": "support pair FL + HR"},
                  {"marker": "o", "color": plots.COLORS["cw"], "label": "support pair FR + HL"})

    def __init__(self, seed=0, backend=None, errors=None):
        self.seed = seed
        true = qx.TRUE_LEGS
        nominal = NOMINAL_LEGS
        self.errors = {
            "upper": percent_slider("upper leg L1 (%)", round((true.upper[0] / nominal.upper[0] - 1) * 100, 2),
                                    -10.0, 10.0, 0.5),
            "lower": percent_slider("lower leg L2 (%)", round((true.lower[0] / nominal.lower[0] - 1) * 100, 2),
                                    -10.0, 10.0, 0.5),
            "rotator_zero": _degree_slider("rotator zero (°)", np.degrees(true.zero[0] - nominal.zero[0])),
            "knee_zero": _degree_slider("knee zero (°)", np.degrees(true.zero[2] - nominal.zero[2])),
        }
        self.command = {name: w.FloatSlider(value=value, min=low, max=high, step=step, description=text,
                                            style=_STYLE, layout=_LAYOUT)
                        for name, text, value, low, high, step in (
                            ("x", "forward (mm/s)", 200.0, -250.0, 300.0, 10.0),
                            ("y", "sideways (mm/s)", 0.0, -200.0, 200.0, 10.0),
                            ("theta", "turn (°/s)", 0.0, -180.0, 180.0, 10.0),
                            ("duration", "for (s)", 2.0, 0.5, 5.0, 0.25))}   # 1 s is mostly the ramp
        self.floor = w.Dropdown(options=list(qx.FLOORS), description="floor", style=_STYLE, layout=_LAYOUT)
        self._angles = {}
        figure = LiveFigure(figsize=(6.0, 4.5), backend=backend)
        ax = figure.axes[0]
        (self._true,) = ax.plot([], [], color=plots.COLORS["true"], lw=2, label="trunk, true path", animated=True)
        (self._odometry,) = ax.plot([], [], color=plots.COLORS["odometry"], lw=1.5, ls="--",
                                    label="MBO, nominal legs", animated=True)
        self._paws = [ax.scatter([], [], s=18, animated=True, **style) for style in self.PAIR_STYLE]
        (self._preview,) = ax.plot([], [], **PREVIEW)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(loc="best", fontsize="small")
        self._start(figure, [*self.command.values(), self.floor], errors)
        figure.draw()

    def settings(self):
        return (tuple(s.value for s in self.errors.values()), tuple(s.value for s in self.command.values()),
                self.floor.value)

    def true_legs(self):
        """The legs the sliders describe (LegGeometry)."""
        e = {k: s.value for k, s in self.errors.items()}
        zero = (np.radians(e["rotator_zero"]), 0.0, np.radians(e["knee_zero"]))
        return NOMINAL_LEGS.perturbed(upper=e["upper"] / 100, lower=e["lower"] / 100, zero=zero)

    def instructions(self):
        """The walk command as one instruction, {C(x mm/s, y mm/s, θ °/s), T ms} (a ValueError if the
        gait cannot walk it)."""
        c = self.command
        instruction = qx.paper_instruction((c["x"].value, c["y"].value, c["theta"].value),
                                           c["duration"].value * 1000)
        check_command(instruction.command)
        return (instruction,)

    def setup(self):
        return qx.WalkSetup(floor=self.floor.value, legs=self.true_legs())

    def simulate(self):
        """Walk the command with the sliders' legs; return its WalkLog."""
        (log,) = qx.walk([("app", self.instructions())], self.setup(), seed=self.seed)
        return log

    def preview_path(self):
        """The ideal twin's trunk path (x, y arrays, m) for the sliders' legs."""
        instructions = self.instructions()
        if instructions not in self._angles:            # the engine's targets, once per command
            self._angles[instructions] = qx.ideal_angles(instructions)
        path = mbo.path(self.true_legs(), self._angles[instructions])
        return path[:, 0], path[:, 1]

    def draw_result(self):
        """The trunk's path, MBO's with the nominal legs, the footprints, and MBO's end error."""
        log = self.result
        odometry = mbo.path(NOMINAL_LEGS, log.angles)
        self._true.set_data(log.pose[:, 0], log.pose[:, 1])
        self._odometry.set_data(odometry[:, 0], odometry[:, 1])
        points, pair = qx.footprints(log, self.setup())
        for k, paws in enumerate(self._paws):
            paws.set_offsets(points[pair == k])
        miss, walked = odometry[-1] - log.true, np.hypot(*log.true[:2])
        return (f"walked {walked * 1000:.0f} mm, turned {np.degrees(log.true[2]):+.1f}°; "
                f"MBO with the nominal legs is off by {np.hypot(*miss[:2]) * 1000:.1f} mm "
                f"({np.hypot(*miss[:2]) / max(walked, 1e-9):.1%} of the walk) and {np.degrees(miss[2]):+.1f}°")


def _degree_slider(description, value, limit=6.0):
    """A slider for an angle error in degrees."""
    return w.FloatSlider(value=round(float(value), 1), min=-limit, max=limit, step=0.1, description=description,
                         readout_format="+.1f", style=_STYLE, layout=_LAYOUT, continuous_update=True)
