"""The walking engine: walk commands C(x, y, θ) into trot-gait paw targets.

A walk command is a body twist: forward and sideways speed (m/s) and turn rate
(rad/s).  The engine works in half-cycles of :attr:`Gait.half_period` s: in each
one a diagonal pair of legs is on the floor (stance) while the other pair swings.

What makes the robot's motion differ from the command, as on a real engine:

* **latency**: a new command is taken at the next half-cycle boundary;
* **ramps**: the engine's internal speed moves toward the command by at most
  ``acceleration·half_period`` per half-cycle (speeding up) or
  ``deceleration·half_period`` (slowing down);
* **blended strides**: a stance leg moves from where its swing landed (planned
  with the previous speed) to where the current speed wants it to leave.

The paw targets are turned into joint targets by inverse kinematics of the
*nominal* leg geometry: the engine knows the data sheet, not the true legs.
Vectorised over every quadruped of a world.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from odolab._validate import check_range
from odolab.kinematics.geometry import NOMINAL_LEGS
from odolab.kinematics.legs import PAIRS, joint_angles
from odolab.sensors import JOINT_PERIOD

LIMITS = (0.35, 0.25, np.radians(200.0))
"""Largest |forward| (m/s), |sideways| (m/s) and |turn| (rad/s) command of the gait."""


@dataclass(frozen=True)
class Gait:
    """Trot-gait settings (SI units)."""

    half_period: float = 0.256
    """Duration of one stance (= one swing) phase (s): a whole number of the computer's frames
    (32 of :data:`~odolab.sensors.JOINT_PERIOD`), as on a real engine, so every half-cycle has the
    same number of steps.  (At 0.25 s, 62.5 steps of 4 ms, the half-cycles alternated 62 and 63
    steps, the two diagonals walked differently, and a straight trot yawed 0.43° in 6 s.)"""
    height: float = 0.115
    """Rotator height above the floor while standing (m)."""
    lift: float = 0.02
    """Paw lift at mid-swing (m)."""
    stance_x: tuple = (0.07, -0.06)
    """Neutral paw x of fore and hind legs in the body frame (m)."""
    stance_y: float = 0.075
    """Neutral |y| of every paw in the body frame (m)."""
    acceleration: tuple = (0.25, 0.25, np.radians(150.0))
    """Ramp limit while speeding up: m/s², m/s², rad/s²."""
    deceleration: tuple = (1.5, 1.5, np.radians(600.0))
    """Ramp limit while slowing down: m/s², m/s², rad/s²."""
    max_stride: float = 0.1
    """Longest paw stroke per stance phase (m)."""

    def __post_init__(self):
        """A half-cycle must be a whole number of the computer's frames."""
        frames = self.half_period / JOINT_PERIOD
        if not (frames >= 1 and abs(frames - round(frames)) < 1e-9):
            raise ValueError(f"half_period must be a whole number of {JOINT_PERIOD} s frames, "
                             f"got {self.half_period!r} s")

    def neutral(self):
        """Neutral paw positions (4, 2) in the body frame (m)."""
        x = np.repeat(self.stance_x, 2)
        y = self.stance_y * np.array([1.0, -1.0, 1.0, -1.0])
        return np.column_stack([x, y])


def check_command(command, gait=Gait()):
    """Validate a walk command (vx m/s, vy m/s, ω rad/s) and return it as an array."""
    c = np.asarray(command, dtype=float)
    if c.shape != (3,):
        raise ValueError(f"command must be (vx, vy, omega), got {command!r}")
    for name, value, limit in zip(("command vx", "command vy", "command omega"), c, LIMITS, strict=True):
        check_range(name, value, -limit, limit, unit="m/s or rad/s")
    stride = np.hypot(*np.moveaxis(_strokes(c[None], gait), -1, 0)).max() * 2
    if stride > gait.max_stride:
        raise ValueError(f"command {tuple(c)} needs a paw stroke of {stride:.3f} m per stance; "
                         f"the gait allows at most {gait.max_stride} m")
    return c


def _strokes(twist, gait):
    """Half the paw stroke per stance of each leg, (R, 4, 2) in m, for twists (R, 3)."""
    n = gait.neutral()
    vx, vy, w = twist[:, 0, None], twist[:, 1, None], twist[:, 2, None]
    return np.stack([vx - w * n[:, 1], vy + w * n[:, 0]], axis=-1) * (gait.half_period / 2)


class Engine:
    """The walking engines of ``n`` robots, stepped together.

    :attr:`command` (n, 3) is what each robot was told; :attr:`speed` (n, 3)
    is the engine's internal (ramped) twist of the current half-cycle.
    """

    def __init__(self, n=0, gait=Gait(), legs=NOMINAL_LEGS):
        self.gait, self.legs = gait, legs
        self.command = np.zeros((n, 3))
        self.speed = np.zeros((n, 3))
        self.phase = np.zeros(n)                  # position in the half-cycle, 0..1
        self.stance_pair = np.zeros(n, dtype=int)
        self.walking = np.zeros(n, dtype=bool)
        neutral = np.broadcast_to(gait.neutral(), (n, 4, 2))
        self.start = neutral.copy()
        self.end = neutral.copy()

    def add(self):
        """Add one standing robot's engine."""
        neutral = self.gait.neutral()[None]
        self.command = np.vstack([self.command, np.zeros((1, 3))])
        self.speed = np.vstack([self.speed, np.zeros((1, 3))])
        self.phase = np.append(self.phase, 0.0)
        self.stance_pair = np.append(self.stance_pair, 0)
        self.walking = np.append(self.walking, False)
        self.start = np.concatenate([self.start, neutral])
        self.end = np.concatenate([self.end, neutral])

    def targets(self):
        """Joint targets (n, 4, 3) in rad for the current paw targets."""
        return joint_angles(self.legs, self._paws())

    def set_command(self, index, command):
        """Tell robot ``index`` a new walk command (validated, SI units)."""
        self.command[index] = check_command(command, self.gait)

    def step(self, dt):
        """Advance every engine by ``dt`` s and return joint targets (n, 4, 3) in rad."""
        starting = ~self.walking & np.any(self.command != 0.0, axis=1)
        self.walking |= starting
        self.phase[self.walking] += dt / self.gait.half_period
        boundary = starting | (self.phase >= 1.0 - 1e-9)          # a whole number of steps, less rounding
        if boundary.any():
            self._boundary(boundary, starting)
        return self.targets()

    def _boundary(self, mask, starting):
        """Start a new half-cycle: swap the pairs, ramp the speed, plan the strokes."""
        self.phase[mask & ~starting] = np.maximum(self.phase[mask & ~starting] - 1.0, 0.0)
        self.phase[starting] = 0.0
        self.stance_pair[mask & ~starting] ^= 1
        self.start[mask] = self.end[mask]
        old = self.speed[mask]
        self.speed[mask] = _ramp(old, self.command[mask], self.gait)
        idle = np.all(self.speed[mask] == 0.0, axis=1) & np.all(old == 0.0, axis=1) & ~starting[mask]
        stroke = _strokes(self.speed[mask], self.gait)
        stance = _stance_mask(self.stance_pair[mask])
        n = self.gait.neutral()
        self.end[mask] = np.where(stance[..., None], n - stroke, n + stroke)
        rows = np.flatnonzero(mask)[idle]
        self.walking[rows] = False
        self.phase[rows] = 0.0

    def _paws(self):
        """Paw targets (n, 4, 3) in the body frame: linear stance, raised cosine swing."""
        s = np.minimum(self.phase, 1.0)[:, None]
        stance = _stance_mask(self.stance_pair) & self.walking[:, None]
        swing = ~_stance_mask(self.stance_pair) & self.walking[:, None]
        blend = np.where(swing, (1 - np.cos(np.pi * s)) / 2, s)
        xy = self.start + (self.end - self.start) * blend[..., None]
        z = -self.gait.height + np.where(swing, self.gait.lift * np.sin(np.pi * s), 0.0)
        z = np.broadcast_to(z, stance.shape)
        return np.concatenate([xy, z[..., None]], axis=-1)


def _stance_mask(pair):
    """(n, 4) True for the legs of each robot's stance pair."""
    legs = np.array(PAIRS)[pair]                  # (n, 2)
    mask = np.zeros(pair.shape + (4,), dtype=bool)
    np.put_along_axis(mask, legs, True, axis=-1)
    return mask


def _ramp(speed, command, gait):
    """One half-cycle's ramp of the internal twist toward the command."""
    speeding_up = (np.abs(command) > np.abs(speed)) & (command * speed >= 0.0)
    limit = np.where(speeding_up, gait.acceleration, gait.deceleration) * gait.half_period
    return speed + np.clip(command - speed, -limit, limit)
