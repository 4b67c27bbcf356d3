"""The quadruped's live app (notebook 04): leg errors, a walk, the support paws' footprints."""
from __future__ import annotations

import ipywidgets as w
import numpy as np

from odolab.calibration import mbo
from odolab.course import plots
from odolab.course.app import LAYOUT, PREVIEW, STYLE, App, degree_slider, percent_slider
from odolab.course.live import LiveFigure
from odolab.experiments import walks as wk
from odolab.kinematics.geometry import NOMINAL_LEGS
from odolab.robots.gait import check_command


class WalkApp(App):
    """The quadruped's walk: inject leg errors, command a walk, see where the support paws stood.

    Error panel: upper (L1) and lower (L2) leg lengths (%) and the rotator's and the knee's zero
    offsets (°) of the true legs (the defaults are notebook 04's ``TRUE_LEGS``); drive panel: the
    walk command {C(x mm/s, y mm/s, θ °/s), T s} and the floor.  The figure shows the trunk's
    true path, MBO's odometry with the *nominal* legs (what an uncalibrated robot believes) and
    the support pairs' footprints.  The preview is the quadruped's ideal twin
    (:func:`~odolab.experiments.walks.ideal_angles`): the engine's joint targets, the same
    for any legs, walked by the triangle model of the sliders' legs — no slip, no servo lag, no
    knee twist or play, which is what the physics adds when it lands.
    ``app.result`` holds the last :class:`~odolab.experiments.walks.WalkLog`.
    """

    NAME = "walk"
    DEMO_SLIDER = "lower leg L2 (%)"

    PAIRSTYLE = ({"marker": "^", "color": plots.COLORS["ccw"], "label": "support pair FL + HR"},
                  {"marker": "o", "color": plots.COLORS["cw"], "label": "support pair FR + HL"})

    def __init__(self, seed=0, backend=None, errors=None):
        self.seed = seed
        true = wk.TRUE_LEGS
        nominal = NOMINAL_LEGS
        self.errors = {
            "upper": percent_slider("upper leg L1 (%)", round((true.upper[0] / nominal.upper[0] - 1) * 100, 2),
                                    -10.0, 10.0, 0.5),
            "lower": percent_slider("lower leg L2 (%)", round((true.lower[0] / nominal.lower[0] - 1) * 100, 2),
                                    -10.0, 10.0, 0.5),
            "rotator_zero": degree_slider("rotator zero (°)", np.degrees(true.zero[0] - nominal.zero[0])),
            "knee_zero": degree_slider("knee zero (°)", np.degrees(true.zero[2] - nominal.zero[2])),
        }
        self.command = {name: w.FloatSlider(value=value, min=low, max=high, step=step, description=text,
                                            style=STYLE, layout=LAYOUT)
                        for name, text, value, low, high, step in (
                            ("x", "forward (mm/s)", 200.0, -250.0, 300.0, 10.0),
                            ("y", "sideways (mm/s)", 0.0, -200.0, 200.0, 10.0),
                            ("theta", "turn (°/s)", 0.0, -180.0, 180.0, 10.0),
                            ("duration", "for (s)", 2.0, 0.5, 5.0, 0.25))}   # 1 s is mostly the ramp
        self.floor = w.Dropdown(options=list(wk.FLOORS), description="floor", style=STYLE, layout=LAYOUT)
        self._angles = {}
        figure = LiveFigure(figsize=(6.0, 4.5), backend=backend)
        ax = figure.axes[0]
        (self._true,) = ax.plot([], [], color=plots.COLORS["true"], lw=2, label="trunk, true path", animated=True)
        (self._odometry,) = ax.plot([], [], color=plots.COLORS["odometry"], lw=1.5, ls="--",
                                    label="MBO, nominal legs", animated=True)
        self._paws = [ax.scatter([], [], s=18, animated=True, **style) for style in self.PAIRSTYLE]
        (self._preview,) = ax.plot([], [], **PREVIEW)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(loc="best", fontsize="small")
        self._start(figure, [*self.command.values(), self.floor], errors)
        figure.draw()

    def settings(self):
        """The sliders' and the drive panel's values (what a run depends on)."""
        return (tuple(s.value for s in self.errors.values()), tuple(s.value for s in self.command.values()),
                self.floor.value)

    def true_legs(self):
        """The legs the sliders describe (LegGeometry)."""
        e = {k: s.value for k, s in self.errors.items()}
        zero = (np.radians(e["rotator_zero"]), 0.0, np.radians(e["knee_zero"]))
        return NOMINAL_LEGS.perturbed(upper=e["upper"] / 100, lower=e["lower"] / 100, zero=zero)

    def instructions(self):
        """The walk command as one instruction, {C(x mm/s, y mm/s, θ °/s), T ms} (a ValueError if the
        gait cannot walk it).
        """
        c = self.command
        instruction = wk.paper_instruction((c["x"].value, c["y"].value, c["theta"].value),
                                           c["duration"].value * 1000)
        check_command(instruction.command)
        return (instruction,)

    def setup(self):
        """The lab the sliders describe: the floor chosen and the true legs (a WalkSetup)."""
        return wk.WalkSetup(floor=self.floor.value, legs=self.true_legs())

    def simulate(self):
        """Walk the command with the sliders' legs; return its WalkLog."""
        (log,) = wk.walk([("app", self.instructions())], self.setup(), seed=self.seed)
        return log

    def preview_path(self):
        """The ideal twin's trunk path (x, y arrays, m) for the sliders' legs."""
        instructions = self.instructions()
        if instructions not in self._angles:            # the engine's targets, once per command
            self._angles[instructions] = wk.ideal_angles(instructions)
        path = mbo.path(self.true_legs(), self._angles[instructions])
        return path[:, 0], path[:, 1]

    def draw_result(self):
        """The trunk's path, MBO's with the nominal legs, the footprints, and MBO's end error."""
        log = self.result
        odometry = mbo.path(NOMINAL_LEGS, log.angles)
        self._true.set_data(log.pose[:, 0], log.pose[:, 1])
        self._odometry.set_data(odometry[:, 0], odometry[:, 1])
        points, pair = wk.footprints(log, self.setup())
        for k, paws in enumerate(self._paws):
            paws.set_offsets(points[pair == k])
        miss, walked = odometry[-1] - log.true, np.hypot(*log.true[:2])
        return (f"walked {walked * 1000:.0f} mm, turned {np.degrees(log.true[2]):+.1f}°; "
                f"MBO with the nominal legs is off by {np.hypot(*miss[:2]) * 1000:.1f} mm "
                f"({np.hypot(*miss[:2]) / max(walked, 1e-9):.1%} of the walk) and {np.degrees(miss[2]):+.1f}°")


