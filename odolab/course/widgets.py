"""ipywidgets apps for the notebooks: the same controls for the same things.

Every lab uses the same three parts: an **error-injection panel** (sliders in
%), a **drive panel** (what to drive, how fast, on what floor) and a **run
button** that disables itself while the simulation runs and shows a progress
bar.  The apps keep their last result in ``app.result`` so a notebook can
check it with an assertion.
"""
from __future__ import annotations

import ipywidgets as w
import matplotlib.pyplot as plt
import numpy as np

from odolab import tracks
from odolab.course import plots, tables
from odolab.errors import DiffDriveErrors
from odolab.experiments import drive_once
from odolab.experiments.track import steering_calibration, track_protocol
from odolab.kinematics.geometry import CarGeometry, DiffDriveGeometry
from odolab.robots.carlike import Steering

_STYLE = {"description_width": "11em"}
_LAYOUT = w.Layout(width="30em")


def percent_slider(description, value=0.0, low=-3.0, high=3.0, step=0.05):
    """A slider for a relative error in %."""
    return w.FloatSlider(value=value, min=low, max=high, step=step, description=description,
                         readout_format="+.2f", style=_STYLE, layout=_LAYOUT)


def error_panel_diffdrive():
    """Sliders for a differential drive's systematic errors (%): right, left wheel, wheel base."""
    return {
        "right_wheel_diameter": percent_slider("right wheel Ø (%)"),
        "left_wheel_diameter": percent_slider("left wheel Ø (%)"),
        "wheel_base": percent_slider("wheel base (%)"),
    }


def run_button(description="Run"):
    """The run button of every app."""
    return w.Button(description=description, button_style="primary", icon="play")


class _App:
    """What every app shares: a run button that is disabled while it runs, a status line."""

    def run(self):
        """Simulate and redraw; the button is disabled meanwhile.  Returns the result."""
        self.button.disabled = True
        self.status.value = "running…"
        try:
            self.result = self.simulate()
            with self.output:
                self.output.clear_output(wait=True)
                self.show()
        finally:
            self.button.disabled = False
        return self.result

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)


class DriveApp(_App):
    """Drive the differential-drive robot along a test path and watch both paths.

    The panel injects wheel-diameter and wheel-base errors; the drive panel
    chooses the path (1 m square, 1 m line, one turn on the spot), the speed
    and the floor's μ.  ``app.result`` holds the last :class:`~odolab.tracks.DriveLog`.
    """

    PATHS = {
        "square 1 m (ccw)": lambda v: tracks.square(1.0, "ccw", v, 4 * v),
        "line 2 m": lambda v: tracks.line(2.0, v),
        "spin 360°": lambda v: tracks.spin(2 * np.pi, 4 * v),
    }

    def __init__(self, seed=0):
        self.seed = seed
        self.errors = error_panel_diffdrive()
        self.path = w.Dropdown(options=list(self.PATHS), description="path", style=_STYLE,
                               layout=_LAYOUT)
        self.speed = w.FloatSlider(value=0.2, min=0.05, max=1.5, step=0.05, description="speed (m/s)",
                                   style=_STYLE, layout=_LAYOUT)
        self.mu = w.FloatSlider(value=0.8, min=0.05, max=1.0, step=0.05, description="floor μ",
                                style=_STYLE, layout=_LAYOUT)
        self.button = run_button()
        self.status = w.HTML()
        self.output = w.Output()
        self.button.on_click(lambda _: self.run())
        self.result = None
        self.widget = w.VBox([w.HTML("<b>Errors</b>"), *self.errors.values(),
                              w.HTML("<b>Drive</b>"), self.path, self.speed, self.mu,
                              self.button, self.status, self.output])

    def simulate(self):
        """Run the chosen path with the panel's settings; return the DriveLog."""
        errors = DiffDriveErrors(**{k: s.value / 100 for k, s in self.errors.items()})
        program = self.PATHS[self.path.value](self.speed.value)
        return drive_once(program, errors.apply(DiffDriveGeometry()), mu=self.mu.value,
                          seed=self.seed)

    def show(self):
        """The paths of the last run, and its final position error."""
        end_error = np.hypot(*(self.result.pose[-1, :2] - self.result.pose[0, :2]
                               - self.result.odometry[-1, :2]))
        self.status.value = f"final position error: {end_error * 1000:.1f} mm"
        fig, ax = plots.new_axes()
        plots.paths(ax, self.result)
        plt.show()


class TrackApp(_App):
    """The car on the stadium track: inject errors, run the protocol, compare the methods.

    Error panel: tread and each rear wheel's diameter (%), steering offset (°);
    drive panel: noise, speed, laps per direction.  ``app.result`` holds the
    last :class:`~odolab.experiments.track.TrackResult`.
    """

    def __init__(self, seed=0, runs=10):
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
        self.button = run_button()
        self.progress = w.IntProgress(value=0, min=0, max=2, description="progress", style=_STYLE)
        self.status = w.HTML()
        self.output = w.Output()
        self.button.on_click(lambda _: self.run())
        self.result = None
        self._fits = {}
        self.widget = w.VBox([w.HTML("<b>Errors</b>"), *self.errors.values(), self.offset,
                              w.HTML("<b>Drive</b>"), self.noise, self.speed, self.runs,
                              self.button, self.progress, self.status, self.output])

    def true_geometry(self):
        """The car the sliders describe (CarGeometry, m)."""
        n = CarGeometry()
        e = {k: s.value / 100 for k, s in self.errors.items()}
        return CarGeometry(n.wheelbase, n.tread * (1 + e["tread"]),
                           n.right_wheel_diameter * (1 + e["right_wheel_diameter"]),
                           n.left_wheel_diameter * (1 + e["left_wheel_diameter"]))

    def simulate(self):
        """Run the protocol with the panels' settings; return the TrackResult."""
        self.progress.value = 0
        offset = np.radians(self.offset.value)
        key = (offset, self.noise.value)
        if key not in self._fits:                       # the servo did not change: reuse its fit
            self._fits[key] = steering_calibration(Steering(offset=offset), noise=self.noise.value,
                                                   seed=self.seed)
        self.progress.value = 1
        return track_protocol(true=self.true_geometry(), runs=self.runs.value, speed=self.speed.value,
                              noise=self.noise.value, seed=self.seed, steering_offset=offset,
                              steering_fit=self._fits[key])

    def show(self):
        """The methods' table, the final-position clouds and one lap's paths."""
        self.progress.value = 2
        exact = self.result.errors["exact"]
        self.status.value = (f"position RMSE after exact calibration: {exact.position_rmse * 1000:.0f} mm "
                             f"({self.result.elapsed_s:.1f} s)")
        print(tables.format_track(self.result))
        fig, ax = plt.subplots(1, 3, figsize=(15, 4.4))
        plots.final_position_clouds(ax[0], self.result, "cw")
        plots.final_position_clouds(ax[1], self.result, "ccw")
        plots.track_paths(ax[2], *self.result.paths("ccw"), title="CCW: odometry by method")
        plt.show()
