"""The car paper's preliminary steering calibration (its Fig. 7), and the track's noise settings.

Each car drives half a circle at a constant steering command; the pose sensor
records it, a least-squares circle is fitted to its steady part, δ = atan(L/R)
per command, and a straight line command → angle becomes the map the car's
computer believes in.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from odolab import tracks
from odolab._validate import Range, bounded, check_range
from odolab.drive import drive
from odolab.kinematics.geometry import CarGeometry
from odolab.physics.world import World
from odolab.robots.carlike import CarLikeRobot, Steering
from odolab.sensors import INCREMENTS_PER_REV_CAR, Gyro, Stargazer

SPACING = 6.0
"""Distance (m) between the start points of cars that share a world."""
DT = 0.01
"""Physics time step (s) of the cars' worlds: one step per 10 ms control cycle."""
SWEEPS = 4
"""Contact-solver sweeps per step of the cars' worlds: with four, four soft tyres on one chassis give
noiseless laps whose E_b and E_d move by less than 1e-4 under 8× the sweeps and half the step (one
sweep left 1.5e-4, two 1.3e-4 in the paper's E_b on one track); the protocol costs 30 % more."""


@dataclass(frozen=True)
@bounded(placement_xy=Range(0.0, 0.1, "m"), placement_theta=Range(0.0, 0.2, "rad"), roughness=Range(0.0, 0.5),
         steer_jitter=Range(0.0, 0.1, "rad"), stargazer_xy=Range(0.0, 0.05, "m"),
         stargazer_theta=Range(0.0, 0.1, "rad"), gyro_bias=Range(0.0, 0.1, "rad/s"),
         gyro_noise=Range(0.0, 0.5, "rad/s"), texture=Range(0.0, 0.02))
class TrackNoise:
    """Non-systematic errors of the track experiment (SI units, standard deviations).

    ``placement_*``: how exactly the car is put on the start line; ``roughness``:
    normal-load bumps of the floor; ``steer_jitter``: the servo's deadband error
    per steering command; ``stargazer_*``: the pose sensor's repeatability;
    ``gyro_*``: the gyro's bias and sample noise; ``texture``: how much the rear wheels'
    rolling radius varies over the floor (see :class:`~odolab.physics.contacts.FloorTexture`).
    """

    placement_xy: float = 0.005
    placement_theta: float = np.radians(0.5)
    roughness: float = 0.2
    steer_jitter: float = 0.003
    stargazer_xy: float = 0.001
    stargazer_theta: float = np.radians(0.5)
    gyro_bias: float = 0.002
    gyro_noise: float = 0.01
    texture: float = 0.005


NOISE = {"default": TrackNoise(),
         "none": TrackNoise(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)}
"""Named noise settings: the CLI's ``--noise none|default``."""


def noise_setting(noise):
    """A :class:`TrackNoise` from itself or from a name of :data:`NOISE`."""
    if isinstance(noise, TrackNoise):
        return noise
    if noise not in NOISE:
        raise ValueError(f"noise must be one of {tuple(NOISE)} or a TrackNoise, got {noise!r}")
    return NOISE[noise]


@dataclass(frozen=True)
class SteeringFit:
    """The preliminary steering calibration: commands, fitted radii (m), angles (rad), the map."""

    commands: np.ndarray
    radii: np.ndarray
    angles: np.ndarray
    belief: Steering


def fit_circle(xy):
    """Least-squares circle through points (n, 2): centre (m) and radius (m)."""
    xy = np.asarray(xy, dtype=float)
    if xy.ndim != 2 or xy.shape[1] != 2 or len(xy) < 3:
        raise ValueError(f"fit_circle needs at least three (x, y) points, got shape {xy.shape}")
    centre0 = xy.mean(axis=0)
    fit = optimize.least_squares(lambda p: np.hypot(*(xy - p[:2]).T) - p[2],
                                 [*centre0, np.hypot(*(xy - centre0).T).mean()])
    return fit.x[:2], abs(fit.x[2])


def steering_calibration(steering, nominal=CarGeometry(), true=None, commands=(-1.0, -0.5, 0.5, 1.0),
                         speed=1.0, noise="default", seed=0):
    """Fig. 7: drive constant-command circles and fit the command → angle map.

    ``steering`` is the true servo; the result's ``belief`` is what the car's
    computer will use.  Each car drives half a circle per command; the pose
    sensor records it and a circle is fitted to its steady part.
    """
    noise = noise_setting(noise)
    check_range("speed", speed, 0.05, 3.0, unit="m/s")
    world = World(dt=DT, roughness=noise.roughness, seed=seed, texture=noise.texture, sweeps=SWEEPS)
    cars = [CarLikeRobot(world, nominal, true, steering, position=(0.0, SPACING * i))
            for i in range(len(commands))]
    # A reference map whose inverse returns each command for the curvature we program.
    reference = Steering()
    curvatures = np.tan(reference.angle(np.asarray(commands))) / nominal.wheelbase
    programs = [(tracks.Segment("straight", np.pi / abs(k), speed, k),) for k in curvatures]   # half a circle
    logs = drive(cars, programs, increments_per_rev=INCREMENTS_PER_REV_CAR, steering_belief=reference,
                 gyro=Gyro(world.rng, noise.gyro_bias, noise.gyro_noise))
    sg = Stargazer(world.rng, noise.stargazer_xy, noise.stargazer_theta)
    radii, angles = [], []
    for log, u in zip(logs, commands, strict=True):
        _, r = fit_circle(sg.read(_steady(log))[:, :2])
        radii.append(r)
        angles.append(np.sign(u) * np.arctan(nominal.wheelbase / r))
    gain, offset = np.polyfit(commands, angles, 1)
    belief = Steering(gain=float(gain), offset=float(offset), rate=steering.rate, torque=steering.torque)
    return SteeringFit(np.asarray(commands, float), np.array(radii), np.array(angles), belief)


def _steady(log):
    """Poses of a constant-command run at steady speed: moving at ≥ 90 % of its top
    speed, past the first third of that stretch (the start transient).
    """
    v = np.hypot(*np.diff(log.pose[:, :2], axis=0).T) / np.diff(log.time)
    moving = np.flatnonzero(v >= 0.9 * v.max())
    return log.pose[moving[len(moving) // 3:]]
