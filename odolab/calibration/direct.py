"""Direct calibration of a walking robot: a fitted map from walk command to actual speed.

This is the baseline of the quadruped paper ("German Team 2004", after the
rUNSWift polynomial fit): from training walks of one constant command each,
fit for every axis a polynomial from the commanded to the actual mean speed
(forward and turn: degree 2, sideways: degree 1, as the training commands per
axis allow) *through the origin*, so an axis that was not commanded moves by
exactly nothing, as the paper's GT04 reports; then report as odometry the mapped
command integrated over time.  :func:`fit` and :func:`path` work on any sampled speed signal, so the
same kind of map can be fitted to and applied on the commands (the paper's
baseline) or the walking engine's internal ramped speed (a stronger variant
that knows the engine's latency and ramps).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import Polynomial

from odolab.calibration.result import NAN, Calibration
from odolab.kinematics.odometry import integrate_body
from odolab.sensors import JOINT_PERIOD

DEGREES = (2, 1, 2)
"""Polynomial degree of the map of forward speed, sideways speed and turn rate."""


@dataclass(frozen=True)
class DirectMap:
    """Commanded → actual speed, one polynomial per axis (m/s, m/s, rad/s)."""

    axes: tuple

    def speed(self, command):
        """Actual twist predicted for commands (..., 3) in SI units."""
        command = np.asarray(command, dtype=float)
        return np.stack([p(command[..., i]) for i, p in enumerate(self.axes)], axis=-1)


def fit(speeds, dt, measured, degrees=DEGREES):
    """Fit the map to training walks by linear least squares.

    ``speeds`` is one sampled speed signal (N_i, 3) per walk (m/s, rad/s) —
    the commands for the paper's baseline, the engine's internal speed for the
    stronger variant — held for ``dt`` s each; ``measured`` (n, 3) the
    displacements (m, m, rad) measured after the walks.  Per axis the
    coefficients a_k (k = 1 … degree: no constant term, so zero command maps to zero
    speed) of actual = Σ a_k·v^k solve Σ_k a_k ∫ v_i^k dt = measured_i in the least-squares
    sense (for walks of one constant command: actual mean speed = measured / duration).
    """
    measured = np.asarray(measured, dtype=float)
    if measured.shape != (len(speeds), 3):
        raise ValueError(f"measured must be ({len(speeds)}, 3) for {len(speeds)} walks, got {measured.shape}")
    speeds = [np.asarray(s, dtype=float) for s in speeds]
    axes = []
    for i, degree in enumerate(degrees):
        design = np.array([[np.sum(s[:, i] ** k) * dt for k in range(1, degree + 1)] for s in speeds])
        coef, _, rank, _ = np.linalg.lstsq(design, measured[:, i], rcond=None)   # Σ_k a_k ∫v^k dt = S
        if rank < degree:
            raise ValueError(f"a degree-{degree} map of axis {i} through the origin needs walks at "
                             f"{degree} distinct non-zero speeds, got rank {rank}")
        axes.append(Polynomial(np.r_[0.0, coef]))
    return DirectMap(tuple(axes))


def path(direct_map, speeds, dt):
    """Odometry poses (N + 1, 3) from sampled speed signals (N, 3) held for ``dt`` s each."""
    twist = direct_map.speed(speeds) * dt
    return integrate_body(twist[:, 0], twist[:, 1], twist[:, 2])


def _fit_walks(name, training, signal):
    """The map of ``signal`` (a walk log's sampled ``command`` or ``engine_speed``) fitted to the
    training walks' camera readings, as the one Calibration (E_b and E_d: no wheels to have them).
    """
    if not training or not all(hasattr(log, signal) and hasattr(log, "measured") for log in training):
        raise ValueError(f"training must be walk logs with {signal!r} and 'measured', got {training!r}")
    return Calibration(name, NAN, None, fit([getattr(log, signal) for log in training], JOINT_PERIOD,
                                            [log.measured for log in training]), details={"signal": signal})


def fit_command(training):
    """GT04's map (the paper's baseline) fitted to training walks: commanded → actual speed."""
    return _fit_walks("direct", training, "command")


def fit_engine_speed(training):
    """The stronger variant: the engine's internal (ramped) speed → actual speed."""
    return _fit_walks("direct_engine", training, "engine_speed")
