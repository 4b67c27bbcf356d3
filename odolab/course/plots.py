"""Matplotlib figures with one look across the course.

Colours are the Okabe–Ito palette (safe for colour-blind readers); the true
path and the odometric path have the same colour in every notebook.  Axes are
in m or mm, rad or degrees, and say so.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from odolab.calibration.registry import TRACK, WALKS

COLORS = {
    "true": "#000000",          # black: what really happened (the pen line)
    "odometry": "#E69F00",      # orange: what the robot's computer believes
    "calibrated": "#0072B2",    # blue: odometry after calibration
    "cw": "#D55E00",            # vermillion: clockwise runs
    "ccw": "#009E73",           # bluish green: counter-clockwise runs
    "paper": "#CC79A7",         # reddish purple: the paper's published values
    "extra": "#56B4E9",         # sky blue
}
"""Okabe–Ito colours by meaning."""


def new_axes(width=6.0, height=4.5, **kwargs):
    """A figure with one axes, sized for a notebook."""
    fig, ax = plt.subplots(figsize=(width, height), **kwargs)
    return fig, ax


def paths(ax, log, *, label_true="true path (pen)", label_odometry="odometry", odometry=None):
    """Draw the true and the odometric path of one :class:`~odolab.drive.DriveLog` (m).

    ``odometry`` replaces the log's own odometric poses (for example a
    re-integration with other parameters) and is drawn in the calibrated colour.
    """
    ax.plot(log.pose[:, 0] - log.pose[0, 0], log.pose[:, 1] - log.pose[0, 1],
            color=COLORS["true"], lw=2, label=label_true)
    ax.plot(log.odometry[:, 0], log.odometry[:, 1], color=COLORS["odometry"], lw=1.5, ls="--",
            label=label_odometry)
    if odometry is not None:
        ax.plot(odometry[:, 0], odometry[:, 1], color=COLORS["calibrated"], lw=1.5, ls=":",
                label="odometry, calibrated")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best")
    return ax


def test_bars(ax, kit, paper=None, title=""):
    """%Error of each run of a test (bars), the kit's beside the paper's."""
    n = len(kit.trials)
    x = np.arange(n)
    width = 0.38 if paper is not None else 0.6
    ax.bar(x - (width / 2 if paper is not None else 0), [t.percent_error for t in kit.trials],
           width, color=COLORS["odometry"], label="simulation")
    if paper is not None:
        ax.bar(x + width / 2, paper, width, color=COLORS["paper"], label="paper")
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set_xticks(x, [f"Test {i + 1}" for i in range(n)])
    ax.set_ylabel("%Error (%)")
    ax.set_title(title)
    ax.legend(loc="best")
    return ax


def estimate_spread(ax, estimates, truth=None, unit=""):
    """Repeated estimates of one quantity ({label: values}): every trial as a dot, and the mean
    ± one standard deviation as an error bar, so the spread shows beside the bias.
    """
    for i, values in enumerate(estimates.values()):
        v = np.asarray(values, dtype=float)
        ax.plot(np.full(v.size, i) + np.linspace(-0.12, 0.12, v.size), v, "o", ms=4, alpha=0.6,
                color=COLORS["odometry"])
        ax.errorbar(i + 0.3, v.mean(), yerr=v.std(ddof=1) if v.size > 1 else 0.0, fmt="s", capsize=5,
                    color=COLORS["calibrated"], label="mean ± 1 s.d." if i == 0 else None)
    if truth is not None:
        ax.axhline(truth, color=COLORS["true"], lw=1, ls="--", label="truth")
    ax.set_xticks(range(len(estimates)), list(estimates))
    ax.set_ylabel(unit)
    ax.legend(loc="best", fontsize="small")
    return ax


def umbmark_clouds(ax, run):
    """UMBmark's final position errors (mm), CW and CCW, before and after correction."""
    for errors, key, marker, when in ((run.cw_errors, "cw", "o", "before"),
                                      (run.ccw_errors, "ccw", "o", "before"),
                                      (run.cw_errors_after, "cw", "x", "after"),
                                      (run.ccw_errors_after, "ccw", "x", "after")):
        ax.scatter(errors[:, 0] * 1000, errors[:, 1] * 1000, color=COLORS[key], marker=marker,
                   label=f"{key.upper()} {when}")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.axvline(0, color="0.6", lw=0.8)
    ax.set_xlabel("final error x (mm)")
    ax.set_ylabel("final error y (mm)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best")
    return ax


def integrator_errors(ax, speed, yaw_rate, cycle_times, errors):
    """Relative displacement error of each odometry rule against the cycle time.

    ``errors`` maps a method name to an array of errors (dimensionless) per
    cycle time (s).
    """
    styles = {"euler": COLORS["cw"], "midpoint": COLORS["odometry"], "arc": COLORS["calibrated"]}
    for method, values in errors.items():
        ax.loglog(np.asarray(cycle_times) * 1000, np.maximum(values, 1e-17), marker="o",
                  color=styles.get(method, COLORS["extra"]), label=method)
    ax.set_xlabel("cycle time (ms)")
    ax.set_ylabel("relative error of one cycle's displacement")
    ax.set_title(f"{speed} m/s, {yaw_rate} rad/s")
    ax.legend(loc="best")
    return ax


METHOD_COLORS = {name: entry.color for name, entry in TRACK.items()}
"""One colour per calibration method (the registry's), the same in every car-lab figure."""


def final_position_clouds(ax, result, direction, methods=("uncalibrated", "small_angle", "exact")):
    """Figs. 8–9: final position errors (odometry − Stargazer, m) of every run of one direction."""
    for name in methods:
        e = result.errors[name]
        sel = e.cw if direction == "cw" else ~e.cw
        ax.scatter(e.position[sel, 0], e.position[sel, 1], s=14, color=METHOD_COLORS[name], label=name)
    ax.axhline(0, color="0.6", lw=0.8)
    ax.axvline(0, color="0.6", lw=0.8)
    ax.set_xlabel("final position error x (m)")
    ax.set_ylabel("final position error y (m)")
    ax.set_title(f"{direction.upper()} runs")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize="small")
    return ax


def track_paths(ax, true_path, paths, title=""):
    """Fig. 10: a lap's true path and each method's odometry ({method: poses (n, 3)}, m)
    (:meth:`~odolab.experiments.track.TrackResult.paths` gives them).
    """
    ax.plot(true_path[:, 0], true_path[:, 1], color=COLORS["true"], lw=2, label="true path")
    for name, path in paths.items():
        ax.plot(path[:, 0], path[:, 1], color=METHOD_COLORS[name], lw=1.4, ls="--", label=name)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize="small")
    return ax


def sweep(ax, sizes, residuals, quantity="E_b", linestyle="-", suffix=""):
    """Signed residual (estimate − truth) of each method against the injected error size (%),
    on a symmetric-log axis (linear within ±1e-5), so a sign shows; ``suffix`` labels the model.
    """
    for name, values in residuals.items():
        ax.plot(np.asarray(sizes) * 100, values, marker="o" if linestyle == "-" else ".", ls=linestyle,
                color=METHOD_COLORS[name], label=name + suffix)
    ax.set_yscale("symlog", linthresh=1e-5)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("injected error (%)")
    ax.set_ylabel(f"{quantity} estimate − truth")
    ax.legend(loc="best", fontsize="x-small")
    return ax


def log_paths(ax, truth, paths):
    """A recorded run: its ground truth (n, 3) and the odometry of each named path ({label: (n, 3)}, m)
    (:func:`~odolab.experiments.recorded.odometry_paths` gives them).
    """
    ax.plot(truth[:, 0], truth[:, 1], color=COLORS["true"], lw=2, label="ground truth")
    styles = (COLORS["odometry"], COLORS["calibrated"], COLORS["ccw"], COLORS["cw"], COLORS["paper"])
    for (label, path), color in zip(paths.items(), styles, strict=False):   # as many styles as it needs
        ax.plot(path[:, 0], path[:, 1], color=color, lw=1.4, ls="--", label=label)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize="small")
    return ax


# -- the quadruped lab -------------------------------------------------------------

QUADRUPED_COLORS = {name: entry.color for name, entry in WALKS.items()}
"""Colours of the quadruped's odometry methods (the registry's)."""
QUADRUPED_LABELS = {name: entry.label for name, entry in WALKS.items()}
"""Their labels (the registry's)."""


def gait_diagram(ax, angles, legs=None, dt=None, seconds=2.0):
    """Paw heights (mm) of the four legs computed from joint readings, support pair shaded.

    The lower diagonal pair is the support pair of §4; its phases are shaded
    grey for (FL, HR) and white for (FR, HL).
    """
    from odolab.kinematics.geometry import NOMINAL_LEGS
    from odolab.kinematics.legs import LEGS, paw_positions, support_pair
    from odolab.sensors import JOINT_PERIOD
    legs = NOMINAL_LEGS if legs is None else legs
    dt = JOINT_PERIOD if dt is None else dt
    n = min(len(angles), int(round(seconds / dt)) + 1)
    paws = paw_positions(legs, angles[:n])
    t = np.arange(n) * dt
    pair = support_pair(paws)
    ax.fill_between(t, 0, 1, where=pair == 0, step="mid", color="0.85", transform=ax.get_xaxis_transform(),
                    label="support: FL + HR")
    styles = ("-", "--", ":", "-.")
    for leg, (name, style) in enumerate(zip(LEGS, styles, strict=True)):
        ax.plot(t, paws[:, leg, 2] * 1000, ls=style, color="k" if leg in (0, 3) else COLORS["cw"], label=name)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("paw height in the body frame (mm)")
    ax.legend(loc="upper right", fontsize="small", ncol=5)
    return ax


def walk_paths(ax, log, paths):
    """A walk seen from above (m): the true path, each method's odometry ({method: poses (n, 3)},
    :func:`~odolab.experiments.quadruped.odometry_paths` gives them) and the camera's reading.
    """
    ax.plot(log.pose[:, 0], log.pose[:, 1], color=COLORS["true"], lw=2.2, label="true path")
    for name, p in paths.items():
        ax.plot(p[:, 0], p[:, 1], color=QUADRUPED_COLORS[name], lw=1.5, ls="--", label=QUADRUPED_LABELS[name])
    ax.plot(*log.measured[:2], marker="x", color=COLORS["true"], ms=9, ls="none", label="camera reading")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize="small")
    return ax


def case_errors(ax, cases, methods=("direct", "direct_engine", "mbo")):
    """Combined error ‖diag(1, 1, 10)·ΔS‖ (mm, 10 mm per degree) of each test walk and method."""
    x = np.arange(len(cases))
    width = 0.8 / len(methods)
    for i, m in enumerate(methods):
        ax.bar(x + (i - (len(methods) - 1) / 2) * width, [c.error(m)["combined"] for c in cases], width,
               color=QUADRUPED_COLORS[m], label=QUADRUPED_LABELS[m])
    ax.set_xticks(x, [c.name for c in cases], rotation=60, ha="right", fontsize="small")
    ax.set_ylabel("combined error (mm, 10 mm per °)")
    ax.legend(loc="upper left", fontsize="small")
    return ax


def parameter_moves(ax, moves, truth=None):
    """What the search moved: fitted − nominal per leg-model parameter (mm or mrad).

    ``moves`` maps a label to a {parameter: change} dict (m, rad); ``truth`` is
    the injected true − nominal, drawn as black ticks.
    """
    names = list(next(iter(moves.values())))
    x = np.arange(len(names))
    width = 0.8 / len(moves)
    colors = (COLORS["calibrated"], COLORS["ccw"], COLORS["cw"], COLORS["extra"], COLORS["paper"])
    for i, ((label, move), color) in enumerate(zip(moves.items(), colors, strict=False)):
        ax.bar(x + (i - (len(moves) - 1) / 2) * width, [move[n] * 1000 for n in names], width,
               color=color, label=label)
    if truth is not None:
        ax.plot(x, [truth[n] * 1000 for n in names], "k_", ms=16, mew=2.5, ls="none", label="injected truth")
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set_xticks(x, names, rotation=60, ha="right", fontsize="small")
    ax.set_ylabel("fitted − nominal (mm or mrad)")
    ax.legend(loc="best", fontsize="small")
    return ax


def footprints(ax, log, legs=None, seconds=3.0):
    """A walk seen from above (m): where the paws were, support paws as footprints.

    Paws are placed by the leg model ``legs`` (default nominal) from the joint
    readings, on the true trunk pose.  A paw in its support phase stands still
    on the floor, so its samples pile up into a footprint; swinging paws draw
    thin arcs.  The trunk is outlined at the start and at the end.
    """
    from matplotlib.patches import Polygon

    from odolab.kinematics.geometry import NOMINAL_LEGS
    from odolab.kinematics.legs import LEGS, PAIRS, paw_positions, support_pair
    from odolab.sensors import JOINT_PERIOD
    legs = NOMINAL_LEGS if legs is None else legs
    n = min(len(log.angles), int(round(seconds / JOINT_PERIOD)) + 1)
    paws = paw_positions(legs, log.angles[:n])
    x, y, th = log.pose[:n].T
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    wx = x[:, None] + c * paws[..., 0] - s * paws[..., 1]
    wy = y[:, None] + s * paws[..., 0] + c * paws[..., 1]
    support = np.zeros((n, 4), dtype=bool)
    pair = support_pair(paws)
    for p, legs_of_pair in enumerate(PAIRS):
        support[np.ix_(pair == p, list(legs_of_pair))] = True
    for leg in range(len(LEGS)):
        ax.plot(wx[:, leg], wy[:, leg], color="0.75", lw=0.6)
        ax.plot(wx[support[:, leg], leg], wy[support[:, leg], leg], ".", ms=3,
                color=COLORS["calibrated"] if leg in PAIRS[0] else COLORS["cw"])
    corners = np.array([[0.1, 0.06], [0.1, -0.06], [-0.1, -0.06], [-0.1, 0.06]])
    for i, shade in ((0, "0.6"), (n - 1, "0.0")):
        rot = np.array([[np.cos(th[i]), -np.sin(th[i])], [np.sin(th[i]), np.cos(th[i])]])
        ax.add_patch(Polygon(corners @ rot.T + (x[i], y[i]), closed=True, fill=False, color=shade, lw=1))
    ax.plot(x, y, color=COLORS["true"], lw=1.5, label="trunk centre")
    ax.plot([], [], ".", color=COLORS["calibrated"], label="footprints of FL, HR")
    ax.plot([], [], ".", color=COLORS["cw"], label="footprints of FR, HL")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.legend(loc="upper left", fontsize="small", ncol=3)
    return ax
