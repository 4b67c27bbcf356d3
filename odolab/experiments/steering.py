"""The car paper's preliminary steering calibration (its Fig. 7), and the track's noise settings.

Each car drives half a circle at a constant steering command and speed; the pose
sensor records it, a least-squares circle is fitted to its steady part, and the
map command → angle (a straight line, with the tyres' slip at speed) that best
gives the circles' radii becomes the map the car's computer believes in.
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
from odolab.robots.carlike import BRAKE, CarLikeRobot, Steering, steering_angle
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
    """The preliminary steering calibration: per circle its command, speed (m/s), fitted radius (m)
    and the bicycle angle atan(L/R) (rad), and the map fitted to them.
    """

    commands: np.ndarray
    speeds: np.ndarray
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
                         speeds=(1.0, 2.0), noise="default", seed=0):
    """Fig. 7, at two speeds: drive constant-command circles and fit the command → angle map.

    ``steering`` is the true servo; the result's ``belief`` is what the car's
    computer will use.  Each car runs up to one of the ``speeds`` (m/s) on a straight,
    then drives half a circle at one command (:func:`circle_program`); the pose sensor
    records it and a circle is fitted to its steady part (the radii of Fig. 7).  The map
    is fitted to what a lap needs: the pose sensor's heading against the encoders' travel,
    the turn per metre the car's computer counts (it ends each bend by its encoders), at the
    encoders' speed.  The paper fits δ = gain·u + offset at one speed.  Its car, like any,
    runs wider the faster it goes, as its tyres take up slip angles, so the kit also fits
    the slip per sideways acceleration (:func:`~odolab.robots.carlike.steering_angle`): the
    map then holds at other speeds, and laps driven faster or slower than the circles
    still turn their 360°.
    """
    noise = noise_setting(noise)
    grid = [(u, check_range("speeds", v, 0.05, 3.0, unit="m/s")) for v in speeds for u in commands]
    world = World(dt=DT, roughness=noise.roughness, seed=seed, texture=noise.texture, sweeps=SWEEPS)
    cars = [CarLikeRobot(world, nominal, true, steering, position=(0.0, SPACING * i)) for i in range(len(grid))]
    # A reference map whose inverse returns each command for the curvature we program.
    reference = Steering()
    programs = [circle_program(np.tan(reference.angle(u)) / nominal.wheelbase, v) for u, v in grid]
    logs = drive(cars, programs, increments_per_rev=INCREMENTS_PER_REV_CAR, steering_belief=reference,
                 gyro=Gyro(world.rng, noise.gyro_bias, noise.gyro_noise))
    sg = Stargazer(world.rng, noise.stargazer_xy, noise.stargazer_theta)
    steady = [_steady(log, program) for log, program in zip(logs, programs, strict=True)]
    radii = np.array([fit_circle(sg.read(log.pose[part])[:, :2])[1] for log, part in zip(logs, steady, strict=True)])
    measured = np.array([_encoder_speed(log, part) for log, part in zip(logs, steady, strict=True)])
    turning = np.array([_turn_per_encoder_metre(sg.read(log.pose[part])[:, 2], log.odometry[part])
                        for log, part in zip(logs, steady, strict=True)])
    u = np.array([u for u, _ in grid])
    belief = _fit_map(u, measured, turning, nominal.wheelbase, steering)
    return SteeringFit(u, measured, radii, np.sign(u) * np.arctan(nominal.wheelbase / radii), belief)


def circle_program(curvature, speed):
    """One circle of the steering calibration: a straight run-up to ``speed`` (m/s; the car's soft
    start reaches 99 % of 0.5, 1, 1.5, 2 m/s in 0.24, 0.62, 1.03, 1.57 m), half a circle of
    ``curvature`` (1/m), and the braking, on the same circle, beyond it.
    """
    half = np.pi / abs(curvature)
    run_up, braking = 0.25 + speed ** 2 / 2, speed ** 2 / (2 * BRAKE) + 0.1
    return (tracks.Segment("straight", run_up, speed), tracks.Segment("straight", half, speed, curvature),
            tracks.Segment("straight", braking, speed, curvature))


def _steady(log, program):
    """The samples (a slice) of the half circle, from its first eighth of a turn on (the car's yaw
    settling after the turn-in) to its end, by the encoders' travel (m).
    """
    travel = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(log.odometry[:, :2], axis=0).T))])
    run_up, half, _ = (seg.amount for seg in program)
    start, end = np.searchsorted(travel, [run_up + half / 8, run_up + half])
    return slice(int(start), int(end))


def _turn_per_encoder_metre(headings, odometry):
    """The slope (rad/m) of the pose sensor's ``headings`` against the encoders' travel (from the
    ``odometry`` poses): the curvature the car drives per metre its computer counts.
    """
    travel = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(odometry[:, :2], axis=0).T))])
    return float(np.polyfit(travel, np.unwrap(headings), 1)[0])


def _encoder_speed(log, part):
    """The encoders' mean speed (m/s) over the samples ``part``: what the computer's steering sees."""
    od, t = log.odometry[part], log.time[part]
    return float(np.hypot(*np.diff(od[:, :2], axis=0).T).sum() / (t[-1] - t[0]))


def _fit_map(commands, speeds, curvatures, wheelbase, steering):
    """The :class:`Steering` belief whose gain, offset and slip best give each circle's measured
    curvature (1/m) at its command and speed: gain·u + offset = steering_angle(κ, v, L, slip).
    """
    def residuals(p):
        return p[0] * commands + p[1] - steering_angle(curvatures, speeds, wheelbase, p[2])
    bounds = ([1e-6, -0.2, -0.05], [1.2, 0.2, 0.05])                 # Steering's ranges
    gain, offset, slip = optimize.least_squares(residuals, [steering.gain, 0.0, 0.0], bounds=bounds).x
    return Steering(gain=float(gain), offset=float(offset), rate=steering.rate, torque=steering.torque,
                    slip=float(slip))
