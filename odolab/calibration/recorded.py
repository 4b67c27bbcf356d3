"""Calibrating recorded robots (OptiOdom logs, or the simulator's exports).

Every method is a function ``fit_<name>(dataset, runs)`` that returns the one
:class:`~odolab.calibration.result.Calibration`, its geometry the :class:`LogGeometry` it found
(the registry, :mod:`odolab.calibration.registry`, lists them; :mod:`odolab.experiments.recorded`
runs them, on all runs or held out):

``umbmark``        Borenstein & Feng's square formulas (:mod:`~odolab.calibration.umbmark`);
``heading_inversion``  the orientation-error idea for a differential drive, solved exactly: a
                   run's heading change is linear in its wheel travels, so the final headings
                   of the CW and CCW squares give D_R/b and D_L/b by a 2 × 2 linear solve
                   (:func:`~odolab.calibration.carlike.solve_headings`; the linear formulation
                   of odometry calibration is Antonelli, Chiaverini & Fusco, IEEE T-RO 2005).
                   It is in the spirit of Jung & Chung's orientation-error method but is not
                   their published formulas;
``line_spin``      the TwinCAT paper's Eqs. (15)–(16) on a straight-and-spin (Ivanjko) path;
``least_squares``  every sample of every run against the ground truth, and each run's
                   final position with the weight :data:`END_WEIGHT`, with
                   ``scipy.optimize.least_squares`` (diameters and wheel base; for the
                   tricycle its traction wheel, wheel base and steering offset).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from odolab.calibration import twincat
from odolab.calibration.carlike import solve_headings
from odolab.calibration.result import Calibration
from odolab.calibration.umbmark import umbmark
from odolab.kinematics import odometry
from odolab.kinematics.geometry import DiffDriveGeometry, scale_factor
from odolab.kinematics.odometry import in_start_frame, position_rms

HEADING_SCALE = 1.0
"""Metres of position residual that one radian of heading residual weighs in least squares."""
END_WEIGHT = 10.0
"""How much more a run's final position weighs in least squares than a sample along the way
(per residual, after scaling both blocks to the same count).  The samples along the way pin the
common scale of the wheels, which a closed path's end cannot see; the final positions are what
a square test measures, and on the OptiOdom squares fitting them cuts the held-out error by
about a third against the trajectory alone (see the closing note of issue 5)."""


@dataclass(frozen=True)
class LogGeometry:
    """What a log's odometry uses: diameters (m; right, left — or the traction wheel),
    wheel base (m), steering offset (rad, tricycle).
    """

    wheel_diameters: tuple
    wheel_base: float
    steering_offset: float = 0.0


def nominal_geometry(metadata):
    """The geometry a dataset's metadata states."""
    return LogGeometry(tuple(metadata.wheel_diameters), metadata.wheel_base, metadata.steering_offset)


def displacements(run, metadata, geometry):
    """Per-sample (δx, δθ) of a run's odometry with ``geometry`` (m, rad)."""
    inc = run.odometry_input[1:]
    if metadata.robot == "diff":
        d = scale_factor(geometry.wheel_diameters, metadata.increments_per_rev) * inc      # Eq. (14)
        return odometry.increments(d[:, 0], d[:, 1], geometry.wheel_base)
    ds = scale_factor(geometry.wheel_diameters[0], metadata.increments_per_rev) * inc[:, 0]
    steer = inc[:, 1] + geometry.steering_offset
    return ds * np.cos(steer), ds * np.sin(steer) / geometry.wheel_base


def dead_reckon(run, metadata, geometry):
    """The run's odometric poses (n, 3), started at its first ground-truth pose."""
    dx, dth = displacements(run, metadata, geometry)
    return odometry.integrate(dx + dth / 2, dx - dth / 2, 1.0, "midpoint", start=tuple(run.pose[0]))


def final_errors(runs, metadata, geometry):
    """True − odometric final positions (n, 2), in each run's start frame (m)."""
    return np.array([in_start_frame(run.pose[-1, :2] - dead_reckon(run, metadata, geometry)[-1, :2],
                                    (0.0, 0.0, run.pose[0, 2])) for run in runs])


def final_pos_rms(runs, metadata, geometry):
    """Root mean square over ``runs`` of the final position error (m)."""
    return position_rms(final_errors(runs, metadata, geometry))


def _true_turn(run):
    return float(np.unwrap(run.pose[:, 2])[-1] - run.pose[0, 2])


def fit_umbmark(dataset, runs):
    """UMBmark on recorded squares: Borenstein & Feng's formulas from the final position errors
    of the CW and the CCW runs (the first and second half of ``runs``) against the ground truth.

    Parameters
    ----------
    dataset : odolab.recordings.optiodom.Dataset
        A square dataset (its metadata gives the side, m, and the nominal geometry).
    runs : list of LogRun
        The runs to fit, CW then CCW, as many of each.

    Returns
    -------
    Calibration
        Its geometry a LogGeometry: the corrected wheel diameters (m) and wheel base (m).
    """
    side = square_side(dataset)
    cw, ccw = halves(runs, dataset.path)
    m = dataset.metadata
    nominal = DiffDriveGeometry(*m.wheel_diameters, m.wheel_base)
    g = umbmark(final_errors(cw, m, nominal_geometry(m)), final_errors(ccw, m, nominal_geometry(m)),
                side, nominal).geometry
    return _calibration("umbmark", dataset, runs, LogGeometry((g.right_wheel_diameter, g.left_wheel_diameter),
                                                              g.wheel_base))


def fit_heading_inversion(dataset, runs):
    """The CW and CCW squares' true heading changes inverted exactly: each is linear in the mean
    encoder counts n, θ = π(D_R·n_R − D_L·n_L)/(N·b) with N increments per revolution, so the two
    give D_R/b and D_L/b by a 2 × 2 solve (:func:`~odolab.calibration.carlike.solve_headings`),
    the mean diameter kept nominal.

    Parameters
    ----------
    dataset : odolab.recordings.optiodom.Dataset
        A square dataset.
    runs : list of LogRun
        CW runs then CCW runs, as many of each.

    Returns
    -------
    Calibration
        Its geometry a LogGeometry: wheel diameters (m) and wheel base (m).
    """
    square_side(dataset)
    cw, ccw = halves(runs, dataset.path)
    m = dataset.metadata
    totals = [np.mean([r.odometry_input[1:].sum(axis=0) for r in rs], axis=0) for rs in (cw, ccw)]
    turns = [np.mean([_true_turn(r) for r in rs]) for rs in (cw, ccw)]
    d_r, d_l, b = solve_headings(*totals, *turns, m.increments_per_rev, np.mean(m.wheel_diameters))
    return _calibration("heading_inversion", dataset, runs, LogGeometry((d_r, d_l), b))


def fit_line_spin(dataset, runs):
    """The TwinCAT paper's two corrections on recorded runs: the straight runs' mean %Error
    scales both diameters (Eq. 15), then the spins' mean %Error with the scaled diameters
    corrects the wheel base (Eq. 16).

    Parameters
    ----------
    dataset : odolab.recordings.optiodom.Dataset
        A dataset with straight runs (true turn under 0.5 rad) and spins (over 2 rad).
    runs : list of LogRun
        The runs to fit.

    Returns
    -------
    Calibration
        Its geometry a LogGeometry: wheel diameters (m) and wheel base (m).
    """
    m = dataset.metadata
    nominal = nominal_geometry(m)
    lines = [r for r in runs if abs(_true_turn(r)) < 0.5]
    spins = [r for r in runs if abs(_true_turn(r)) > 2.0]
    if not lines or not spins:
        raise ValueError(f"{dataset.path}: line_spin needs straight runs and spins on the spot")
    # the tables' way: the mean of each run's %Error (spins may go either way)
    odo = [np.hypot(*(dead_reckon(r, m, nominal)[-1, :2] - r.pose[0, :2])) for r in lines]
    true = [np.hypot(*(r.pose[-1, :2] - r.pose[0, :2])) for r in lines]
    factor = twincat.corrected_scale_factor(1.0, np.mean(twincat.percent_error(odo, true)))  # Eq. (15)
    scaled = LogGeometry(tuple(d * factor for d in nominal.wheel_diameters), nominal.wheel_base)
    odo_turn = [dead_reckon(r, m, scaled)[-1, 2] - r.pose[0, 2] for r in spins]
    true_turn = [_true_turn(r) for r in spins]
    error = np.mean(twincat.percent_error(odo_turn, true_turn))
    return _calibration("line_spin", dataset, runs,
                        LogGeometry(scaled.wheel_diameters, twincat.corrected_wheel_base(nominal.wheel_base, error)))


def fit_least_squares(dataset, runs, every=10):
    """Every ``every``-th sample of every run and each run's final position (weighted by
    :data:`END_WEIGHT`) against the ground truth, fitted with ``scipy.optimize.least_squares``:
    scales of the diameters and of the wheel base, and for the tricycle its steering offset.

    Parameters
    ----------
    dataset : odolab.recordings.optiodom.Dataset
        Any recorded dataset (differential drive or tricycle).
    runs : list of LogRun
        The runs to fit.
    every : int
        Keep one sample in this many along each run.

    Returns
    -------
    Calibration
        Its geometry a LogGeometry: wheel diameters (m), wheel base (m) and steering offset (rad).
    """
    m = dataset.metadata
    nominal = nominal_geometry(m)
    k = len(nominal.wheel_diameters)

    def geometry(p):
        offset = nominal.steering_offset + (p[k + 1] if m.robot == "tricyc" else 0.0)
        return LogGeometry(tuple(d * s for d, s in zip(nominal.wheel_diameters, p[:k], strict=True)),
                           nominal.wheel_base * p[k], offset)

    def residuals(p):
        g = geometry(p)
        out = []
        for r in runs:
            odo = dead_reckon(r, m, g)[::every]
            out += [(r.pose[::every, :2] - odo[:, :2]).ravel(),
                    HEADING_SCALE * (np.unwrap(r.pose[::every, 2]) - odo[:, 2])]
        path = np.concatenate(out)
        end = final_errors(runs, m, g).ravel()
        return np.concatenate([path, END_WEIGHT * np.sqrt(path.size / end.size) * end])

    x0 = np.ones(k + 1) if m.robot == "diff" else np.r_[np.ones(k + 1), 0.0]
    # Converged to the last stable digits (central differences, tight tolerances): the default
    # stops ~1e-6 short of the minimum, and where it stops depends on the CPU's rounding.
    fit = optimize.least_squares(residuals, x0, x_scale=0.01, jac="3-point", xtol=1e-12, ftol=1e-12,
                                 gtol=1e-12)
    return _calibration("least_squares", dataset, runs, geometry(fit.x))


def _calibration(method, dataset, runs, geometry):
    """The one result of a fit to ``runs``: E_b and E_d against the metadata's nominal geometry
    (E_d None for a single traction wheel), and the runs' final position RMS (m) before and after.
    """
    m = dataset.metadata
    nominal = nominal_geometry(m)
    d = geometry.wheel_diameters
    return Calibration(method, geometry.wheel_base / nominal.wheel_base, d[0] / d[1] if len(d) == 2 else None,
                       geometry, final_pos_rms_before=final_pos_rms(runs, m, nominal),
                       final_pos_rms_after=final_pos_rms(runs, m, geometry), details={"nominal": nominal})


def halves(runs, path):
    """A square dataset's CW runs and CCW runs (the first and the second half of ``runs``)."""
    if len(runs) % 2 or not runs:
        raise ValueError(f"{path}: a square needs as many CW runs as CCW runs, got {len(runs)} runs")
    return runs[: len(runs) // 2], runs[len(runs) // 2:]


def square_side(dataset):
    """The side (m) of a dataset's square path; a ValueError for any other path."""
    if dataset.metadata.side is None:
        raise ValueError(f"{dataset.path}: this method needs a square path (metadata field L)")
    return dataset.metadata.side
