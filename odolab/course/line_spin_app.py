"""The TwinCAT protocol's live app (notebook 02): the 1 m line and the spins, with the robot's errors."""
from __future__ import annotations

import ipywidgets as w
import numpy as np

from odolab import tracks
from odolab.calibration import twincat
from odolab.course import plots
from odolab.course.app import LAYOUT, PREVIEW, STYLE, App, error_panel_diffdrive
from odolab.course.live import LiveFigure
from odolab.errors import DiffDriveErrors
from odolab.experiments import drive_once
from odolab.experiments.diffdrive import ideal_counts, ideal_path
from odolab.kinematics.geometry import DiffDriveGeometry


class LineSpinApp(App):
    """The TwinCAT paper's tests, one run at a time: the 1 m line and the 360° and 1080° spins.

    The figure shows what each test measures: for the line, how far the robot strays sideways
    (mm) along the way; for a spin, how far its true heading runs ahead of the odometry's (°).
    The status line gives the run's %Error as the paper's tables do.  The preview is exact for
    the ideal twin (see :class:`DriveApp`).  ``app.result`` holds the last DriveLog.
    """

    NAME = "line_spin"
    DEMO_SLIDER = "wheel base (%)"

    TESTS = {"line 1 m": lambda v: tracks.line(1.0, v), "spin 360°": lambda v: tracks.spin(2 * np.pi, 4 * v),
             "spin 1080°": lambda v: tracks.spin(6 * np.pi, 4 * v)}

    def __init__(self, seed=0, backend=None, errors=None):
        self.seed = seed
        self.errors = error_panel_diffdrive()
        self.test = w.Dropdown(options=list(self.TESTS), description="test", style=STYLE, layout=LAYOUT)
        self.speed = w.FloatSlider(value=0.2, min=0.025, max=0.5, step=0.025, description="speed (m/s)",
                                   style=STYLE, layout=LAYOUT)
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
        """The sliders' and the drive panel's values (what a run depends on)."""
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
        """The ideal twin's path (x, y arrays, m) for the sliders' current values."""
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


