"""The car lab's live app (notebook 03): errors on the stadium track, the protocol, the methods."""
from __future__ import annotations

import dataclasses
import html

import ipywidgets as w
import numpy as np

from odolab.course import plots, tables
from odolab.course.app import LAYOUT, PREVIEW, STYLE, App, percent_slider
from odolab.course.live import LiveFigure
from odolab.errors import CarErrors
from odolab.experiments.laps import no_slip_lap, segment_overruns, track_runs
from odolab.experiments.track import steering_calibration, track_protocol
from odolab.kinematics.geometry import CarGeometry
from odolab.robots.carlike import Steering


class TrackApp(App):
    """The car on the stadium track: inject errors, run the protocol, compare the methods.

    Error panel: tread and each rear wheel's diameter (%), steering offset (°);
    drive panel: noise, speed, laps per direction; ``errors`` ({slider name: %}) sets the
    sliders before they are shown.  ``app.result`` holds the last
    :class:`~odolab.experiments.track.TrackResult`.  The preview is the ideal
    twin's CCW lap, segment by segment (:func:`~odolab.experiments.laps.no_slip_lap`):
    the same commands from the same steering fit, no slip.
    """

    NAME = "track"
    DEMO_SLIDER = "tread (%)"

    @classmethod
    def demo(cls):
        """One lap each way."""
        return cls(runs=1)

    METHODS = ("uncalibrated", "small_angle", "exact")

    def __init__(self, seed=0, runs=10, backend=None, errors=None):
        self.seed = seed
        self.errors = {"tread": percent_slider("tread (%)", 3.5, -6.0, 6.0, 0.1),
                       "right_wheel_diameter": percent_slider("right wheel Ø (%)", 2.1, -4.0, 4.0),
                       "left_wheel_diameter": percent_slider("left wheel Ø (%)", -2.1, -4.0, 4.0)}
        self.offset = w.FloatSlider(value=0.0, min=-3.0, max=3.0, step=0.1, description="steering offset (°)",
                                    style=STYLE, layout=LAYOUT)
        self.noise = w.Dropdown(options=["default", "none"], description="noise", style=STYLE, layout=LAYOUT)
        self.speed = w.FloatSlider(value=1.0, min=0.3, max=3.5, step=0.1, description="speed (m/s)",
                                   style=STYLE, layout=LAYOUT)
        self.runs = w.IntSlider(value=runs, min=1, max=30, description="laps each way", style=STYLE,
                                layout=LAYOUT)
        self._fits, self._overruns, self._data = {}, {}, None
        figure = LiveFigure(1, 3, figsize=(15.0, 4.4), backend=backend)
        (self._preview,) = figure.axes[2].plot([], [], **PREVIEW)
        self._start(figure, [self.offset, self.noise, self.speed, self.runs], errors)
        figure.draw()

    def settings(self):
        """The sliders' and the drive panel's values (what a run depends on)."""
        return (tuple(s.value for s in self.errors.values()), self.offset.value, self.noise.value,
                self.speed.value, self.runs.value)

    def true_geometry(self):
        """The car the sliders describe (CarGeometry, m)."""
        return CarErrors(**{k: s.value / 100 for k, s in self.errors.items()}).apply(CarGeometry())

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
        :func:`~odolab.experiments.laps.no_slip_lap`, with the overruns of one twin lap per speed.
        """
        speed = self.speed.value
        if speed not in self._overruns:                 # one twin lap per speed, then reused
            (_, lap) = track_runs(CarGeometry(), runs=1, speed=speed, noise="none", model="kinematic")
            self._overruns[speed] = segment_overruns(lap)
        belief = dataclasses.replace(self._steering_fit().belief, slip=0.0)   # the twin's tyres do not slip
        path = no_slip_lap(self.true_geometry(), steering=Steering(offset=np.radians(self.offset.value)),
                           belief=belief, overruns=self._overruns[speed], speed=speed)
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


