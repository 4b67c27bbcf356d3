"""Ideal kinematic models of the wheeled robots: what one would write instead of the physics.

No bodies, no contacts, no slip: the true wheels turn exactly as commanded and
the robot moves exactly as its true geometry says (the unicycle model of
Eqs. 3–6 for the differential drive, the bicycle model with Ackermann rear
wheels for the car).  The robots' computers are the same as in
:mod:`odolab.tracks` — quantised encoders, segments that end on the *odometric*
distance or turn — vectorised over all robots with numpy.

They exist so that ``odolab bench`` can measure what the real physics costs, as
a ratio of protocol times in one run (``model="kinematic"`` in
:func:`~odolab.experiments.run_tests` and
:func:`~odolab.experiments.track.track_runs`).  They are not the simulation.
"""
from __future__ import annotations

import numpy as np

from odolab import odometry
from odolab.tracks import (CONTROL_PERIOD, PAUSE, STRAIGHT, TURN, CarLog, DriveLog, _program_arrays,
                           _time_limit)


class _Wheels:
    """Ideal wheel angles (K, 2) read by quantised encoders with a random start phase."""

    def __init__(self, n, increments_per_rev, rng):
        self.phi = np.zeros((n, 2))
        self.per_rad = increments_per_rev / (2 * np.pi)
        self.phase = rng.random((n, 2))

    def counts(self):
        return np.floor(self.phase + self.phi * self.per_rad).astype(np.int64)


def _arc(pose, ds, dth):
    """Move poses (K, 3) by arc length ds (m) and turn dth (rad), exactly."""
    chord = odometry.chord(ds, dth)
    mid = pose[:, 2] + dth / 2
    return pose + np.column_stack([chord * np.cos(mid), chord * np.sin(mid), dth])


def drive(nominal, true, programs, *, increments_per_rev, rng, method="midpoint"):
    """Differential drives of geometry ``true`` whose computers believe ``nominal``; DriveLogs."""
    n = len(programs)
    kind_tab, amount_tab, speed_tab, curv_tab, length = _program_arrays(programs)
    k = np.arange(n)
    seg, done = np.zeros(n, dtype=int), np.zeros(n)
    r_nom = np.array([nominal.right_wheel_diameter, nominal.left_wheel_diameter]) / 2
    r_true = np.array([true.right_wheel_diameter, true.left_wheel_diameter]) / 2
    sf = 2 * np.pi * r_nom / increments_per_rev
    wheels = _Wheels(n, increments_per_rev, rng)
    last = wheels.counts()
    pose, odo = np.zeros((n, 3)), np.zeros((n, 3))
    log = {"time": [], "counts": [], "odometry": [], "pose": []}
    t = 0.0
    limit = _time_limit(programs)
    while np.any(seg < length) and t < limit:
        counts = wheels.counts()
        delta = (counts - last) * sf
        last = counts
        odo = odometry.step(odo, delta[:, 0], delta[:, 1], nominal.wheel_base, method)
        dx, dth = odometry.increments(delta[:, 0], delta[:, 1], nominal.wheel_base)
        kind = kind_tab[k, seg]
        done += np.abs(np.where(kind == STRAIGHT, dx, np.where(kind == TURN, dth, CONTROL_PERIOD)))
        finished = (done >= np.abs(amount_tab[k, seg])) & (seg < length)
        seg += finished
        done[finished] = 0.0
        kind, sign = kind_tab[k, seg], np.sign(amount_tab[k, seg])
        v, half = sign * speed_tab[k, seg], nominal.wheel_base / 2
        right = np.where(kind == TURN, v * half, v * (1 + curv_tab[k, seg] * half))
        left = np.where(kind == TURN, -v * half, v * (1 - curv_tab[k, seg] * half))
        rate = np.column_stack([right, left]) * ((kind == STRAIGHT) | (kind == TURN))[:, None] / r_nom
        for name, value in zip(log, (t, counts, odo, pose)):
            log[name].append(value)
        travel = rate * r_true * CONTROL_PERIOD
        wheels.phi += rate * CONTROL_PERIOD
        pose = _arc(pose, travel.mean(axis=1), (travel[:, 0] - travel[:, 1]) / true.wheel_base)
        t += CONTROL_PERIOD
    arrays = {name: np.array(values) for name, values in log.items()}
    return [DriveLog(arrays["time"], arrays["counts"][:, i], arrays["odometry"][:, i], arrays["pose"][:, i])
            for i in range(n)]


def drive_cars(nominal, true, programs, starts, *, increments_per_rev, gyro, rng):
    """Cars of geometry ``true`` (ideal steering) from poses ``starts`` (K, 3); CarLogs."""
    n = len(programs)
    kind_tab, amount_tab, speed_tab, curv_tab, length = _program_arrays(programs)
    k = np.arange(n)
    seg, done = np.zeros(n, dtype=int), np.zeros(n)
    d_nom = np.array([nominal.right_wheel_diameter, nominal.left_wheel_diameter])
    r_true = np.array([true.right_wheel_diameter, true.left_wheel_diameter]) / 2
    sf = np.pi * d_nom / increments_per_rev
    wheels = _Wheels(n, increments_per_rev, rng)
    last = wheels.counts()
    pose = np.array(starts, dtype=float)
    log = {"time": [], "counts": [], "pose": [], "gyro": []}
    t = 0.0
    limit = _time_limit(programs)
    while np.any(seg < length) and t < limit:
        counts = wheels.counts()
        distance = ((counts - last) * sf).mean(axis=1)
        last = counts
        done += np.where(kind_tab[k, seg] == PAUSE, CONTROL_PERIOD, np.abs(distance))
        finished = (done >= np.abs(amount_tab[k, seg])) & (seg < length)
        seg += finished
        done[finished] = 0.0
        moving = kind_tab[k, seg] == STRAIGHT
        ds = np.where(moving, np.sign(amount_tab[k, seg]) * speed_tab[k, seg], 0.0) * CONTROL_PERIOD
        # the computer steers for the curvature with the nominal wheelbase; the true car turns
        # with its own: tan δ = L_nominal κ, κ_true = tan δ / L_true
        kappa = np.tan(np.arctan(nominal.wheelbase * curv_tab[k, seg])) / true.wheelbase
        dth = ds * kappa
        for name, value in zip(log, (t, counts, pose, gyro.read(dth / CONTROL_PERIOD))):
            log[name].append(value)
        travel = np.column_stack([ds + dth * true.tread / 2, ds - dth * true.tread / 2])
        wheels.phi += travel / r_true
        pose = _arc(pose, ds, dth)
        t += CONTROL_PERIOD
    arrays = {name: np.array(values) for name, values in log.items()}
    return [CarLog(arrays["time"], arrays["counts"][:, i], arrays["pose"][:, i], arrays["gyro"][:, i])
            for i in range(n)]
