"""What a robot (or the person running the experiment) can know.

* :class:`Encoders` count quantised wheel rotation: the robot's computer sees
  whole increments, never the distance a wheel really travelled.
* :class:`Gyro` reads the yaw rate with a bias and white noise.
* :class:`Stargazer` reads the absolute pose of a robot standing still.
* :class:`Ruler` and :class:`Protractor` are the paper's measurement of the pen
  drawing: a length read to the ruler's graduation, an angle read between two
  drawn lines, each with the reading noise of a person.

Every random draw comes from the world's single generator, so a seed fixes them.
"""
from __future__ import annotations

import numpy as np

from odolab._validate import check_positive_int, check_range
from odolab.errors import MeasurementNoise
from odolab.kinematics.odometry import wrap_angle

INCREMENTS_PER_REV_TWINCAT = 20480
"""Encoder increments per *wheel* revolution that make the paper's scale factor
consistent: SF = π·100 mm / 20480 = 0.015340 mm/increment (Eq. 14).  20480 is a
1024-line motor encoder read in quadrature (4096 increments per motor turn)
behind the gear ratio of 5, so Eq. (14) holds as SF = π·D / (4·e·i) with e = 1024
and i = 5; as printed, SF = π·D/(4·e)·i with the stepper's e = 200 steps gives
1.96 mm, 128 times the paper's value."""


INCREMENTS_PER_REV_CAR = 1200
"""The car-like paper's rear-wheel encoders: 1200 pulses per wheel revolution."""


class Encoders:
    """Incremental encoders on wheels of a world's wheel arrays (``world.wheels``: the physical
    :class:`~odolab.physics.wheels.WheelSolver`, or an ideal twin's).

    ``wheels`` are wheel indices in those arrays; ``increments_per_rev``
    counts per wheel revolution.  Each encoder starts at a random phase within
    one increment, as a real one does.
    """

    def __init__(self, solver, wheels, increments_per_rev, rng):
        self.increments_per_rev = check_positive_int("increments_per_rev", increments_per_rev, 10**7)
        self._solver = solver
        self._wheels = np.asarray(wheels, dtype=np.intp)
        self._phase = rng.random(len(self._wheels))
        self._zero = np.floor(self._phase + self._turns())

    def _turns(self):
        return self._solver.phi[self._wheels] * (self.increments_per_rev / (2 * np.pi))

    def counts(self):
        """Increments counted since the start (integers, as an int64 array)."""
        return (np.floor(self._phase + self._turns()) - self._zero).astype(np.int64)


class Gyro:
    """Yaw-rate gyros: true rate + bias + white noise (rad/s).

    ``bias`` in rad/s (the same for every sample); ``noise`` is the standard
    deviation of one sample (rad/s).  :meth:`read` works on arrays, so one
    object serves a whole batch of robots.
    """

    def __init__(self, rng, bias=0.0, noise=0.0):
        self.bias = check_range("bias", bias, -1.0, 1.0, unit="rad/s")
        self.noise = check_range("noise", noise, 0.0, 1.0, unit="rad/s")
        self._rng = rng

    def read(self, yaw_rate):
        """Samples for the true yaw rates ``yaw_rate`` (rad/s, any shape)."""
        yaw_rate = np.asarray(yaw_rate, dtype=float)
        return yaw_rate + self.bias + self.noise * self._rng.standard_normal(yaw_rate.shape)


class Stargazer:
    """An absolute pose sensor like the paper's Stargazer: static readings of (x, y, θ).

    ``sigma_xy`` (m) and ``sigma_theta`` (rad) are the standard deviations of
    one reading (the paper states a repeatability of ±1 mm and ±0.5°).
    """

    def __init__(self, rng, sigma_xy=0.001, sigma_theta=np.radians(0.5)):
        self._rng = rng
        self.sigma_xy = check_range("sigma_xy", sigma_xy, 0.0, 1.0, unit="m")
        self.sigma_theta = check_range("sigma_theta", sigma_theta, 0.0, 1.0, unit="rad")

    def read(self, poses):
        """Readings of true poses (..., 3) taken while the robot stands still."""
        poses = np.asarray(poses, dtype=float)
        noise = self._rng.standard_normal(poses.shape) * np.array(
            [self.sigma_xy, self.sigma_xy, self.sigma_theta])
        return poses + noise


def _read_scale(value, sigma, resolution, rng):
    noisy = value + sigma * rng.standard_normal(np.shape(value))
    return np.round(noisy / resolution) * resolution if resolution > 0 else noisy


class Ruler:
    """Measures the length of a straight pen line between its two ends (m)."""

    def __init__(self, rng, noise: MeasurementNoise = MeasurementNoise()):
        self._rng, self.noise = rng, noise

    def measure(self, start, end):
        """Length (m) from ``start`` to ``end`` (arrays (..., 2) in m), as read."""
        true = np.hypot(*(np.asarray(end, float) - np.asarray(start, float)).T)
        return _read_scale(true, 2**0.5 * self.noise.ruler_sigma, self.noise.ruler_resolution, self._rng)


class Protractor:
    """Measures the angle between the wheel-axis lines drawn before and after a spin.

    A protractor sees the angle only modulo a full turn; the experimenter adds
    the whole turns they watched the robot make (``turns``), as the paper does
    for its 1080° test.
    """

    def __init__(self, rng, noise: MeasurementNoise = MeasurementNoise()):
        self._rng, self.noise = rng, noise

    def measure(self, rotation, commanded):
        """Rotation (rad) as read, for a true ``rotation`` and the ``commanded`` one (rad)."""
        rotation = np.asarray(rotation, dtype=float)
        residual = wrap_angle(rotation - commanded)
        read = _read_scale(residual, self.noise.protractor_sigma,
                           self.noise.protractor_resolution, self._rng)
        return commanded + read


class Camera(Stargazer):
    """An overhead camera reading a robot's pose, as in the quadruped paper.

    Defaults are the paper's accuracy, used as standard deviations: ±2 cm
    and ±5°.  The experimenter counts the whole turns they watched, so the
    heading is read unwrapped (as :class:`Protractor` does).
    """

    def __init__(self, rng, sigma_xy=0.02, sigma_theta=np.radians(5.0)):
        super().__init__(rng, sigma_xy, sigma_theta)


class JointSensors:
    """Joint-angle sensors of a legged robot: quantised readings with white noise.

    ``resolution`` (rad) is the quantum of one reading and ``noise`` (rad) the
    standard deviation of its noise; the paper's AIBO reads every joint every
    :data:`JOINT_PERIOD` s.
    """

    def __init__(self, rng, resolution=0.001, noise=0.002):
        self._rng = rng
        self.resolution = check_range("resolution", resolution, 0.0, 0.1, unit="rad")
        self.noise = check_range("noise", noise, 0.0, 0.1, unit="rad")

    def read(self, angles):
        """Readings of the true joint angles ``angles`` (rad, any shape)."""
        return _read_scale(np.asarray(angles, dtype=float), self.noise, self.resolution, self._rng)


JOINT_PERIOD = 0.008
"""Sampling period of the AIBO's joint sensors (s): t_u = 8 ms (He & Chen, Fig. 1)."""
