"""The differential-drive robot's live app (notebooks 00 and 01): drive a path, see both paths."""
from __future__ import annotations

import ipywidgets as w
import numpy as np

from odolab import tracks
from odolab.course import plots
from odolab.course.app import LAYOUT, PREVIEW, STYLE, App, error_panel_diffdrive
from odolab.course.live import LiveFigure
from odolab.errors import DiffDriveErrors
from odolab.experiments import drive_once
from odolab.experiments.diffdrive import ideal_counts, ideal_path
from odolab.kinematics.geometry import DiffDriveGeometry


class DriveApp(App):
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

    NAME = "drive"
    DEMO_SLIDER = "wheel base (%)"

    PATHS = {
        "circle r 0.4 m (ccw)": lambda v: tracks.circle(0.4, v),
        "square 1 m (ccw)": lambda v: tracks.square(1.0, "ccw", v, 4 * v),
        "line 2 m": lambda v: tracks.line(2.0, v),
        "spin 360°": lambda v: tracks.spin(2 * np.pi, 4 * v),
    }

    def __init__(self, seed=0, backend=None, errors=None):
        self.seed = seed
        self.errors = error_panel_diffdrive()
        self.path = w.Dropdown(options=list(self.PATHS), description="path", style=STYLE,
                               layout=LAYOUT)
        self.speed = w.FloatSlider(value=0.5, min=0.05, max=1.5, step=0.05, description="speed (m/s)",
                                   style=STYLE, layout=LAYOUT)
        self.mu = w.FloatSlider(value=0.8, min=0.05, max=1.0, step=0.05, description="floor μ",
                                style=STYLE, layout=LAYOUT)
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
        """The sliders' and the drive panel's values (what a run depends on)."""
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


