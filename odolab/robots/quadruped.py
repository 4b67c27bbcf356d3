"""A trot-gait quadruped: a pymunk trunk carried by four servo-driven legs.

Seen from above the trunk is one pymunk body.  Each leg is a chain of three
joints (rotator, abductor, knee, see :mod:`odolab.kinematics.legs`) whose angles
are the robot's state; the leg's mass is neglected next to the trunk's.  The
walking engine (:mod:`odolab.robots.gait`) moves the joints' servos, and the paws
push the trunk through friction-limited contacts
(:class:`~odolab.physics.paws.PawSolver`): a paw slips beyond μ·N, a leg yields
beyond what its servos can push, and the joint sensors see it.  Neither slip nor
servo lag is scripted.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymunk

from odolab._validate import check_range
from odolab.kinematics.geometry import NOMINAL_LEGS, LegGeometry
from odolab.kinematics.legs import forward_kinematics
from odolab.physics.contacts import ROBOT_GROUP
from odolab.physics.paws import PawSolver
from odolab.robots.gait import Engine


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
    build : QuadrupedBuild
    """

    def __init__(self, world, position=(0.0, 0.0), heading=0.0, legs=NOMINAL_LEGS, wear=1.0,
                 knee_twist=0.0, build=QuadrupedBuild()):
        if not isinstance(legs, LegGeometry):
            raise ValueError(f"legs must be a LegGeometry, got {legs!r}")
        self.wear = check_range("wear", wear, 0.5, 1.0, low_open=True)
        self.knee_twist = check_range("knee_twist", knee_twist, -0.3, 0.3, unit="rad")
        self.world, self.legs, self.build = world, legs, build
        self.trunk = pymunk.Body(build.mass, pymunk.moment_for_box(build.mass, (build.length, build.width)))
        self.trunk.position = tuple(position)
        self.trunk.angle = float(heading)
        box = pymunk.Poly.create_box(self.trunk, (build.length, build.width))
        box.filter = pymunk.ShapeFilter(group=ROBOT_GROUP)
        world.space.add(self.trunk, box)
        self._legs = PawSolver.of(world)
        if self._legs.engine is None:
            self._legs.engine = Engine(0)
        self.index = self._legs.add(self)

    def walk(self, command):
        """Give the walking engine a command (vx m/s, vy m/s, ω rad/s), taken at the next half-cycle."""
        self._legs.engine.set_command(self.index, command)

    @property
    def joint_angles(self):
        """Joint angles (4, 3) in rad as the joint sensors would read them without noise."""
        return self._legs.q[self.index].copy()

    @property
    def engine_speed(self):
        """The walking engine's internal twist (vx, vy, ω) of the current half-cycle."""
        return self._legs.engine.speed[self.index].copy()

    def pose(self):
        """True pose (x m, y m, θ rad) of the trunk."""
        p = self.trunk.position
        return np.array([p.x, p.y, self.trunk.angle])

    def paws(self):
        """True paw positions (4, 3) in the body frame (m)."""
        return forward_kinematics(self.legs.to_vector(), self._legs.q[self.index], self.knee_twist)

    def contacts(self):
        """Which paws (FL, FR, HL, HR) were on the floor in the last step."""
        return self._legs.contact[self.index].copy()
