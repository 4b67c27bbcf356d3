"""A trot-gait quadruped: a pymunk trunk carried by four servo-driven legs.

Seen from above the trunk is one pymunk body.  Each leg is a chain of three
joints (rotator, abductor, knee, see :mod:`odolab.kinematics.legs`) whose angles
are the robot's state; the leg's mass is neglected next to the trunk's.  The
robot's onboard computer, :class:`QuadrupedComputer`, runs the walking engine
(:mod:`odolab.robots.gait`) and sends the joints' servos their targets; the paws
push the trunk through friction-limited contacts
(:class:`~odolab.physics.paws.PawSolver`): a paw slips beyond μ·N, a leg yields
beyond what its servos can push, and the joint sensors see it.  Neither slip nor
servo lag is scripted.  :func:`odolab.drive.drive` walks it, as it drives the
wheeled robots: a walk instruction is a ``"walk"`` segment (:mod:`odolab.tracks`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pymunk

from odolab._validate import check_range
from odolab.kinematics.geometry import NOMINAL_LEGS, LegGeometry
from odolab.kinematics.legs import forward_kinematics
from odolab.physics.contacts import ROBOT_GROUP
from odolab.physics.paws import PawSolver
from odolab.robots.gait import Engine
from odolab.sensors import JOINT_PERIOD, JointSensors
from odolab.tracks import WALK


@dataclass(frozen=True)
class QuadrupedBuild:
    """Physical constants of the quadruped (SI units), close to an AIBO ERS-7."""

    mass: float = 1.65
    """Total mass (kg)."""
    length: float = 0.2
    """Trunk length (m), for its moment of inertia and drawing."""
    width: float = 0.12
    """Trunk width (m)."""
    servo_gain: float = 50.0
    """Joint servo gain (1/s): rate = gain × angle error."""
    servo_rate: float = 7.0
    """Joint servo top speed (rad/s)."""
    servo_force: float = 4.0
    """Largest horizontal push the servos of one leg exert at its paw (N)."""
    contact_tolerance: float = 0.002
    """A paw within this height (m) of the support pair's paws touches the floor too."""


@dataclass(frozen=True)
class JointLog:
    """What one quadruped did during a program, sampled every :data:`~odolab.sensors.JOINT_PERIOD` s.

    ``time`` (n,) in s; ``angles`` (n, 4, 3) the joint sensors' readings (rad); ``engine_speed``
    and ``command`` (n, 3) the engine's internal twist and the walk command (m/s, m/s, rad/s);
    ``pose`` (n, 3) the trunk's true pose (x m, y m, θ rad) in the world.
    """

    time: np.ndarray
    angles: np.ndarray = field(repr=False)
    engine_speed: np.ndarray = field(repr=False)
    command: np.ndarray = field(repr=False)
    pose: np.ndarray = field(repr=False)


SETTLED = 1e-6
"""A joint slower than this (rad/s) is at rest: its gearbox's play stays on the side it was pushed to
(a servo settling toward its target crawls at ever smaller rates, whose sign its last bits decide)."""


class QuadrupedComputer:
    """The onboard computers of every quadruped of a world: walking engine, joint sensors, servos.

    Each cycle (:data:`PERIOD`, the AIBO's 8 ms frame) a robot on a ``"walk"`` segment is
    given its walk command (any other segment stands it still); the engine, which knows only
    the nominal legs, runs over the cycle, and the servos get the frame's joint set points,
    one per physics step (:meth:`~odolab.physics.paws.Joints.follow`).  The log keeps the
    joint sensors' readings, the engine's twist and the command at the start of each cycle,
    and the trunk's true pose.

    Parameters
    ----------
    robots : sequence of Quadruped
        Every quadruped of one world, in the order they were added.
    sensors : JointSensors, optional
        The joint sensors (default: the kit's, drawing from the world's generator).
    """

    PERIOD = JOINT_PERIOD
    """The computer's cycle (s): the joint sensors' sampling period."""
    LOG = JointLog
    """What :func:`odolab.drive.drive` returns for a quadruped."""

    def __init__(self, robots, sensors=None):
        world = robots[0].world
        self.world, self.joints = world, robots[0].joints
        if [r.index for r in robots] != list(range(len(self.joints.robots))):
            raise ValueError("a quadruped's computer drives every quadruped of its world, in the order added")
        self.sensors = JointSensors(world.rng) if sensors is None else sensors
        self.engine = Engine(len(robots))
        self.play = np.array([r.backlash for r in robots])[:, None, None] / 2           # rad
        self.steps = max(1, int(round(self.PERIOD / world.dt)))
        self.rows = [self.joints.body_index(r.trunk) for r in robots]
        self._twist = np.full((len(robots), 3), np.nan)
        self._engine = None
        self._side = np.zeros((len(robots), 4, 3))
        """Which side of its gearbox's play each joint last moved to (−1, 0 at the start, +1)."""

    def read(self):
        """No odometric progress: a quadruped's segments are timed (arrays (K,) of zeros)."""
        zero = np.zeros(len(self.rows))
        return zero, zero

    def command(self, kind, remaining, sign, top, curvature, ahead, twist):
        """Give each engine its walk command where it changed; run the engines over the cycle and
        send the servos the frame of joint targets.
        """
        twist = np.where((kind == WALK)[:, None], twist, 0.0)
        for i in np.flatnonzero(np.any(twist != self._twist, axis=1)):
            self.engine.set_command(i, twist[i])
        self._twist = twist
        self._engine = {"engine_speed": self.engine.speed.copy(), "command": self.engine.command.copy()}
        self.joints.follow([self.engine.step(self.world.dt) for _ in range(self.steps)])

    def sample(self):
        """The joint sensors' readings (on each gearbox's motor side), the engine, and the true trunk pose."""
        joints = self.joints
        moving = np.abs(joints.q_dot) > SETTLED                              # at rest, a joint stays where it
        self._side = np.where(moving, np.sign(joints.q_dot), self._side)     # last pushed its play
        motor_side = joints.q + self.play * self._side                       # the gearbox's play
        angles = self.sensors.read(motor_side)
        state = joints.body_states(self.rows)                            # angle, x, y, ...
        return {"angles": angles, **self._engine, "pose": state[:, [1, 2, 0]]}


class Quadruped:
    """A quadruped in a :class:`~odolab.physics.world.World`.

    Parameters
    ----------
    world : World
    position : (float, float)
        Start position of the trunk's centre (m).
    heading : float
        Start heading (rad).
    legs : LegGeometry
        The *true* leg geometry (the engine and the odometry only know the nominal one).
    wear : float
        Servo condition in (0.5, 1]: gain and top speed are multiplied by it.
    knee_twist : float
        Twist τ of every knee's axis about its upper leg (rad, |τ| ≤ 0.3), a term the
        triangle model lacks (see :mod:`odolab.kinematics.legs`); 0 by default.
    backlash : float
        Play of each joint's gearbox (rad, in [0, 0.1]): the joint sensor sits on the motor
        side, so it reads the leg's angle off by half the play, in the direction the joint moves.
    build : QuadrupedBuild
    """

    Computer = QuadrupedComputer
    """The robot's onboard computer (one per world: it walks every quadruped of it)."""

    def __init__(self, world, position=(0.0, 0.0), heading=0.0, legs=NOMINAL_LEGS, wear=1.0,
                 knee_twist=0.0, backlash=0.0, build=QuadrupedBuild()):
        if not isinstance(legs, LegGeometry):
            raise ValueError(f"legs must be a LegGeometry, got {legs!r}")
        self.wear = check_range("wear", wear, 0.5, 1.0, low_open=True)
        self.knee_twist = check_range("knee_twist", knee_twist, -0.3, 0.3, unit="rad")
        self.backlash = check_range("backlash", backlash, 0.0, 0.1, unit="rad")
        self.world, self.legs, self.build = world, legs, build
        self.trunk = pymunk.Body(build.mass, pymunk.moment_for_box(build.mass, (build.length, build.width)))
        self.trunk.position = tuple(position)
        self.trunk.angle = float(heading)
        box = pymunk.Poly.create_box(self.trunk, (build.length, build.width))
        box.filter = pymunk.ShapeFilter(group=ROBOT_GROUP)
        world.space.add(self.trunk, box)
        self.joints = PawSolver.of(world)
        """The world's paw solver: this robot's joints are its row :attr:`index`."""
        self.index = self.joints.add(self, Engine(1).targets()[0])    # standing on the engine's neutral stance

    @property
    def joint_angles(self):
        """True joint angles (4, 3) in rad (the leg side of each gearbox)."""
        return self.joints.q[self.index].copy()

    def pose(self):
        """True pose (x m, y m, θ rad) of the trunk."""
        p = self.trunk.position
        return np.array([p.x, p.y, self.trunk.angle])

    def paws(self):
        """True paw positions (4, 3) in the body frame (m)."""
        return forward_kinematics(self.legs.to_vector(), self.joints.q[self.index], self.knee_twist)

    def contacts(self):
        """Which paws (FL, FR, HL, HR) were on the floor in the last step."""
        return self.joints.contact[self.index].copy()
