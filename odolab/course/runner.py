"""The capstone's experiment benches: run the mystery robots' experiments, and fit them by eye.

Notebook 06's robots hide their geometry.  :class:`ExperimentRunner` is a lab bench for the
differential drive: choose an experiment (the 1 m line, the 360° spin, UMBmark's squares) and
what the robot's odometry believes (the data sheet, or your hypothesis), press Run, and the
measurements join the figure and the lab log; :class:`LapRunner` drives the car's laps and
shows their orientation errors.  The sliders are not errors to inject but **your hypothesis** of the
robot's true geometry (% of the data sheet): moving one draws at once what the ideal twin of
that hypothetical robot would measure in every experiment run so far (hollow markers).  When
the markers sit on the measurements, the hypothesis explains them; the grader still wants the
numbers from your own calibration.  An experiment costs the robot a run, so the physics runs
on Run only, never on its own.
"""
from __future__ import annotations

import html

import ipywidgets as w
import numpy as np

from odolab import tracks
from odolab.calibration import twincat
from odolab.course import plots
from odolab.course.app import LAYOUT, STYLE, App, percent_slider
from odolab.course.live import LiveFigure
from odolab.course.mystery import MysteryRobot
from odolab.errors import DiffDriveErrors
from odolab.experiments.diffdrive import ideal_counts, ideal_path
from odolab.experiments.laps import no_slip_lap, segment_overruns, track_runs
from odolab.experiments.track import pose_errors

EXPERIMENTS = {
    "line 1 m (3 runs)": ("line", 1.0, 0.2),
    "spin 360° (3 runs)": ("spin", 2 * np.pi, 0.8),
    "squares 2 m CW and CCW (3 each)": ("square", 2.0, None),
}
"""The runner's experiments: (kind, length m or angle rad, speed m/s or rad/s)."""
RUNS = 3
HOLLOW = {"s": 90, "facecolors": "none", "linewidths": 1.6, "animated": True}


def _programs(kind, amount, speed):
    """The drive programs of one experiment (the squares: CW then CCW, as UMBmark drives them)."""
    if kind == "square":
        return [tracks.square(amount, "cw"), tracks.square(amount, "ccw")]
    return [tracks.line(amount, speed) if kind == "line" else tracks.spin(amount, speed)]


class _Bench(App):
    """What both benches share: the hypothesis stays drawn after a run, and nothing runs by itself."""

    def preview_miss(self):
        """Nothing: a bench's preview is the learner's hypothesis, not a sketch of the run, and how far
        it ends from the run is the learner's to judge.
        """
        return None

    def _hide_preview(self):
        self.preview()                                  # the hypothesis stays, with the new measurements

    def _settled(self):
        self._timer = None                              # an experiment runs on Run only


class ExperimentRunner(_Bench):
    """Run the experiments of a :class:`~odolab.course.mystery.MysteryRobot` (differential drive)
    and compare them, live, with what your hypothesis of its geometry predicts.

    ``app.result`` is the last experiment's measurement; ``app.log`` every one so far.
    """

    NAME = "capstone"
    DEMO_SLIDER = "right wheel Ø (%)"

    @classmethod
    def demo(cls):
        """The bench of the differential-drive robot of seed 0."""
        return cls(MysteryRobot(0))

    def __init__(self, robot, backend=None, errors=None):
        if not isinstance(robot, MysteryRobot) or robot.kind != "diffdrive":
            raise ValueError(f"robot must be a differential-drive MysteryRobot, got {robot!r}")
        self.robot = robot
        self.errors = {"right_wheel_diameter": percent_slider("right wheel Ø (%)", 0.0, -4.0, 4.0, 0.02),
                       "left_wheel_diameter": percent_slider("left wheel Ø (%)", 0.0, -4.0, 4.0, 0.02),
                       "wheel_base": percent_slider("wheel base (%)", 0.0, -6.0, 6.0, 0.02)}
        self.experiment = w.Dropdown(options=list(EXPERIMENTS), description="experiment", style=STYLE,
                                     layout=LAYOUT)
        self.belief = w.Dropdown(options=["data sheet", "my hypothesis"], description="odometry believes",
                                 style=STYLE, layout=LAYOUT)
        self.log, self._measured, self._counts = [], {}, {}
        figure = LiveFigure(1, 2, figsize=(10.0, 4.2), backend=backend)
        squares, percent = figure.axes
        self._points = {"square cw": squares.scatter([], [], marker="x", color=plots.COLORS["cw"], label="CW",
                                                     animated=True),
                        "square ccw": squares.scatter([], [], marker="x", color=plots.COLORS["ccw"], label="CCW",
                                                      animated=True),
                        "line": percent.scatter([], [], marker="x", color=plots.COLORS["true"], animated=True,
                                                label="measured"),
                        "spin": percent.scatter([], [], marker="x", color=plots.COLORS["true"], animated=True)}
        self._predicted = {"square": squares.scatter([], [], color="0.45", label="your hypothesis", **HOLLOW),
                           "line": percent.scatter([], [], color="0.45", label="your hypothesis", **HOLLOW),
                           "spin": percent.scatter([], [], color="0.45", **HOLLOW)}
        (self._preview,) = squares.plot([], [], visible=False)   # the hypothesis is drawn as markers
        squares.axhline(0, color="0.6", lw=0.8)
        squares.axvline(0, color="0.6", lw=0.8)
        squares.set(xlabel="end point x, true − odometry (mm)", ylabel="end point y (mm)",
                    title="UMBmark squares")
        squares.set_aspect("equal", adjustable="datalim")
        percent.axhline(0, color="0.6", lw=0.8)
        percent.set(xlim=(-0.6, 1.6), xticks=[0, 1], xticklabels=["line 1 m", "spin 360°"],
                    ylabel="%Error, (odometry − measured) / measured", title="line and spin")
        for ax in (squares, percent):
            ax.legend(loc="upper right", fontsize="small")
        self._start(figure, [self.experiment, self.belief], errors)
        self.status.value = "choose an experiment and press Run"
        figure.draw()

    def settings(self):
        """The hypothesis sliders, the experiment chosen and the belief it runs with (what a run depends on)."""
        return (tuple(s.value for s in self.errors.values()), self.experiment.value, self.belief.value)

    def hypothesis(self):
        """The robot the sliders describe (DiffDriveGeometry, m)."""
        errors = DiffDriveErrors(**{k: s.value / 100 for k, s in self.errors.items()})
        return errors.apply(self.robot.nominal)

    def _belief(self):
        return self.robot.nominal if self.belief.value == "data sheet" else self.hypothesis()

    def simulate(self):
        """Run the chosen experiment on the robot with the chosen belief; return its measurement."""
        kind, amount, speed = EXPERIMENTS[self.experiment.value]
        belief = self._belief()
        if kind == "square":
            cw, ccw = self.robot.umbmark(side=amount, runs=RUNS, nominal=belief)
            values = (cw, ccw)
        else:
            (test,) = self.robot.run_tests([(kind, amount, speed)], runs=RUNS, nominal=belief)
            values = np.array([t.percent_error for t in test.trials])          # %
        return {"experiment": self.experiment.value, "kind": kind, "belief": belief, "values": values}

    def draw_result(self):
        """The measurement joins the figure and the lab log."""
        m = self.result
        self._measured[m["kind"]] = m
        self.log.append(m)
        if m["kind"] == "square":
            for name, values in zip(("square cw", "square ccw"), m["values"], strict=True):
                self._points[name].set_offsets(values * 1000)
            summary = ", ".join(f"{d} mean ({v[:, 0].mean() * 1000:+.1f}, {v[:, 1].mean() * 1000:+.1f}) mm"
                                for d, v in zip(("CW", "CCW"), m["values"], strict=True))
        else:
            x = 0.0 if m["kind"] == "line" else 1.0
            self._points[m["kind"]].set_offsets(np.c_[np.full(RUNS, x), m["values"]])
            summary = "%Error " + ", ".join(f"{v:+.3f}" for v in m["values"]) + " %"
        believed = "data sheet" if m["belief"] == self.robot.nominal else "hypothesis " + _geometry(m["belief"])
        summary = f"{m['experiment']}, odometry believing the {believed}: {summary}"
        self.table.value = "<pre>" + "\n".join(
            f"{i + 1:2d}. {html.escape(entry['experiment'])}: belief "
            f"{'data sheet' if entry['belief'] == self.robot.nominal else _geometry(entry['belief'])}"
            for i, entry in enumerate(self.log)) + "</pre>"
        return summary

    def preview(self):
        """What the twin of the hypothesis would measure in every experiment run so far (hollow markers)."""
        hypothesis = self.hypothesis()
        for kind, artist in self._predicted.items():
            m = self._measured.get(kind)
            artist.set_offsets(np.zeros((0, 2)) if m is None else self._prediction(m, hypothesis))
        self.figure.blit()
        return self._predicted

    def _prediction(self, measurement, hypothesis):
        """Marker positions of the ideal twin of ``hypothesis`` in one experiment, with its belief."""
        kind, amount, speed = EXPERIMENTS[measurement["experiment"]]
        belief = measurement["belief"]
        key = (measurement["experiment"], belief)
        if key not in self._counts:                     # the twin's counts: the same for any true geometry
            self._counts[key] = [ideal_counts(p, nominal=belief) for p in _programs(kind, amount, speed)]
        ends = [(ideal_path(c, hypothesis)[-1], ideal_path(c, belief)[-1]) for c in self._counts[key]]
        if kind == "square":                            # UMBmark's end points: true − odometry (mm)
            return np.array([(true[:2] - odometry[:2]) * 1000 for true, odometry in ends])
        true, odometry = ends[0]
        if kind == "line":
            error = twincat.percent_error(np.hypot(*odometry[:2]), np.hypot(*true[:2]))
        else:
            error = twincat.percent_error(odometry[2], true[2])
        return [[0.0 if kind == "line" else 1.0, float(error) * 100]]



class LapRunner(_Bench):
    """The capstone's car: laps of the stadium track each way (after the robot's own steering
    calibration), and the orientation errors a hypothesis of its E_b and E_d predicts.

    The figure shows each lap's final orientation error, odometry − Stargazer (°), the car
    paper's own measurement: the tread's error turns the CW and the CCW laps' odometry apart
    (each lap's turns are wrong by the same factor, and they turn opposite ways), the wheels'
    ratio turns both the same way (a drift per metre driven).  The hollow markers are the ideal twin's errors for the
    sliders' hypothesis (:func:`~odolab.experiments.laps.no_slip_lap`: no slip, and a servo
    calibrated exactly).  The physical laps scatter, their tyres slip and their servo's
    calibration is not exact, so even the true E_b and E_d leave the markers off the laps'
    means by up to about a degree (0.3–0.9° for the robots of seeds 5, 11, 42 and 2026).  Every
    Run adds laps to the data, as a lab's runs add up: ``app.result`` holds the last laps,
    ``app.all_laps`` every one so far.
    """

    NAME = "capstone_car"
    DEMO_SLIDER = "E_b − 1: tread (%)"

    @classmethod
    def demo(cls):
        """The lap bench of the car of seed 0."""
        return cls(MysteryRobot(0, "carlike"))

    def __init__(self, robot, backend=None, errors=None):
        if not isinstance(robot, MysteryRobot) or robot.kind != "carlike":
            raise ValueError(f"robot must be a car-like MysteryRobot, got {robot!r}")
        self.robot = robot
        self.errors = {"E_b": percent_slider("E_b − 1: tread (%)", 0.0, -5.0, 5.0, 0.02),
                       "E_d": percent_slider("E_d − 1: D_R/D_L (%)", 0.0, -4.0, 4.0, 0.02)}
        self.laps = w.IntSlider(value=2, min=1, max=10, description="laps each way", style=STYLE, layout=LAYOUT)
        self.log, self.all_laps, self._overruns = [], [], None
        figure = LiveFigure(figsize=(6.0, 4.2), backend=backend)
        ax = figure.axes[0]
        self._points = {d: ax.scatter([], [], marker="x", color=plots.COLORS[d], label=f"{d.upper()} laps",
                                      animated=True) for d in ("cw", "ccw")}
        self._predicted = ax.scatter([], [], color="0.45", label="your hypothesis", **HOLLOW)
        (self._preview,) = ax.plot([], [], visible=False)
        ax.axhline(0, color="0.6", lw=0.8)
        ax.set(xlim=(-0.6, 1.6), xticks=[0, 1], xticklabels=["CW laps", "CCW laps"],
               ylabel="orientation error, odometry − Stargazer (°)", title="where the odometry turned")
        ax.legend(loc="upper right", fontsize="small")
        self._start(figure, [self.laps], errors)
        self.status.value = "press Run to drive the laps"
        figure.draw()

    def settings(self):
        """The hypothesis sliders and the laps each way (what a run depends on)."""
        return (tuple(s.value for s in self.errors.values()), self.laps.value)

    def hypothesis(self):
        """The car the sliders describe (CarGeometry)."""
        return self.robot.nominal.with_errors(1 + self.errors["E_b"].value / 100, 1 + self.errors["E_d"].value / 100)

    def simulate(self):
        """The robot's laps each way; return its TrackRuns."""
        return self.robot.track(runs=self.laps.value)

    def draw_result(self):
        """The new laps' orientation errors join the figure; the log says what was run."""
        self.all_laps += self.result
        errors = pose_errors(self.all_laps, self.robot.nominal)
        self.log.append(len(self.result) // 2)
        means = []
        for x, (d, artist) in enumerate(self._points.items()):
            degrees = np.degrees(errors.orientation[errors.cw == (d == "cw")])
            artist.set_offsets(np.c_[np.full(len(degrees), float(x)), degrees])
            means.append(f"{d.upper()} {degrees.mean():+.2f}°")
        lines = (f"{i + 1:2d}. {n} laps each way" for i, n in enumerate(self.log))
        self.table.value = "<pre>" + "\n".join(lines) + "</pre>"
        return f"{len(self.all_laps) // 2} laps each way so far, mean orientation errors " + ", ".join(means)

    def preview(self):
        """The ideal twin's orientation errors for the hypothesis (hollow markers), once laps were driven."""
        if self.result is None:
            return self._predicted
        if self._overruns is None:                      # the twin's overruns at the laps' speed, once
            cw, ccw = track_runs(self.robot.nominal, runs=1, noise="none", model="kinematic")
            self._overruns = {"cw": segment_overruns(cw), "ccw": segment_overruns(ccw)}
        predicted = []
        for x, d in enumerate(("cw", "ccw")):
            laps = [no_slip_lap(self.hypothesis(), self.robot.nominal, direction=d, overruns=self._overruns[d],
                                believed=believed)[-1, 2] for believed in (False, True)]
            predicted.append((float(x), np.degrees(laps[1] - laps[0])))
        self._predicted.set_offsets(predicted)
        self.figure.blit()
        return self._predicted


def _geometry(g):
    """A belief in a short line (mm)."""
    return (f"D_R {g.right_wheel_diameter * 1000:.3f}, D_L {g.left_wheel_diameter * 1000:.3f}, "
            f"b {g.wheel_base * 1000:.2f} mm")
