"""A differential-drive robot built from pymunk bodies.

The chassis is one pymunk body (the two drive wheels are mounted on it on
fixed axles, so they share its planar motion); a caster is a second body on a
swivel (:class:`pymunk.PivotJoint`) that trails behind its pivot.  All three
wheels touch the floor through :class:`~odolab.physics.wheels.WheelSolver`.
Its onboard computer, :class:`DiffDriveComputer`, is here too.

Frames: the chassis frame has x forward and y to the left, its origin at the
centre of mass.  The *reference point* of the robot, where the paper's pen is
fixed, is the midpoint of the drive axle (``axle_ahead`` of the centre of
mass); drive logs give its true pose (x, y, θ) in m and rad.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymunk

from odolab._validate import Range, bounded
from odolab.kinematics.geometry import DiffDriveGeometry
from odolab.physics.contacts import ROBOT_GROUP, static_loads
from odolab.robots.computer import CONTROL_PERIOD, Computer
from odolab.tracks import STRAIGHT, TURN

_CREEP = {STRAIGHT: 0.002, TURN: 0.005}
"""Slowest speed of the approach to a segment's end (m/s, rad/s): it never stalls short."""


@dataclass(frozen=True)
@bounded(mass=Range(0.5, 500.0, "kg"), motor_torque=Range(0.0, 1000.0, "N·m", low_open=True),
         motor_acceleration=Range(0.0, 1000.0, "rad/s²", low_open=True),
         spin_inertia=Range(0.0, 10.0, "kg·m²", low_open=True))
class DiffDriveBuild:
    """Mass and layout of the physical robot (SI units).

    ``axle_ahead`` is how far the drive axle lies ahead of the centre of mass
    (m), ``caster_behind`` how far behind it the caster's swivel lies (m), and
    ``caster_trail`` how far the caster wheel trails behind its swivel (m).
    ``spin_inertia`` is the inertia of one wheel with its gearbox and motor
    rotor, seen at the wheel (kg·m²); ``motor_torque`` the motor's torque limit
    at the wheel (N·m); ``motor_acceleration`` the ramp of its speed reference
    (rad/s² at the wheel); ``motor_position_gain`` (1/s) how firmly the
    stepper holds the angle it was told to be at (0 for a velocity servo).
    """

    mass: float = 30.0
    length: float = 0.70
    width: float = 0.50
    axle_ahead: float = 0.10
    caster_behind: float = 0.32
    caster_trail: float = 0.04
    caster_mass: float = 0.3
    caster_radius: float = 0.025
    caster_rolling_resistance: float = 0.02
    spin_inertia: float = 0.004
    motor_torque: float = 6.0
    motor_acceleration: float = 20.0
    motor_position_gain: float = 20.0


class DiffDriveComputer(Computer):
    """The differential drives' computers: speed ramps and a braking approach to each target.

    Between segments the wheel-rate references follow the motors' acceleration
    ramp, and each segment ends on the approach law v = √(2·a·remaining), so the
    robot lands on its odometric target without overshoot.  The wheel rates come
    from the nominal geometry: Eqs. (3)–(4) of the TwinCAT paper.
    """

    def __init__(self, robots, increments_per_rev, method="midpoint"):
        super().__init__(robots, increments_per_rev, method)
        acceleration = np.array([r.build.motor_acceleration for r in robots])    # rad/s² at the wheel
        self.ramp = acceleration * CONTROL_PERIOD
        self.decel = 0.5 * acceleration * self.radius.min(1)                    # m/s², with a margin
        self.axle = np.array([r.build.axle_ahead for r in robots])

    def command(self, kind, remaining, sign, top, curvature, ahead, twist):
        """The wheels' rate references of Eqs. (3)–(4) on the braking approach, within the motors' ramp."""
        straight, turn = kind == STRAIGHT, kind == TURN
        decel = np.where(turn, self.decel / (self.base / 2), self.decel)
        creep = np.where(turn, _CREEP[TURN], _CREEP[STRAIGHT])
        approach = np.sqrt(2 * decel * np.maximum(remaining, 0.0))              # v = √(2·a·remaining)
        speed = np.minimum(np.maximum(approach, creep), np.maximum(top, creep))
        v, half = sign * speed, self.base / 2
        right = np.where(turn, v * half, v * (1 + curvature * half))   # Eq. (3), m/s
        left = np.where(turn, -v * half, v * (1 - curvature * half))   # Eq. (4)
        moving = (straight | turn)[:, None]
        target = np.stack([right, left], axis=1) * moving / self.radius
        ref = self.solver.omega_ref[self.wheels]
        self.solver.omega_ref[self.wheels] = ref + np.clip(target - ref, -self.ramp[:, None], self.ramp[:, None])

    def sample(self):
        """What the log keeps this cycle, with the true pose of the axle midpoint (the pen)."""
        return {**super().sample(), "pose": self.reference_pose(self.axle)}


class DiffDriveRobot:
    """A differential-drive robot in a :class:`~odolab.physics.world.World`.

    Parameters
    ----------
    world : World
        The world the robot's bodies are added to.
    nominal : DiffDriveGeometry
        What the robot's computer believes (used to turn speed commands into
        wheel rates, and by odometry).  Default: the paper's 100 mm / 550 mm.
    true : DiffDriveGeometry, optional
        The physical geometry; defaults to ``nominal``.
    position : (float, float)
        Start position of the axle midpoint (m).
    heading : float
        Start heading (rad).
    build : DiffDriveBuild
        Mass, layout and motors.
    caster_angle : float
        Start angle of the caster's swivel relative to trailing straight (rad).
    """

    Computer = DiffDriveComputer
    """The robot's onboard computer (one per world: it drives every robot of a batch)."""

    def __init__(self, world, nominal=DiffDriveGeometry(), true=None, position=(0.0, 0.0),
                 heading=0.0, build=DiffDriveBuild(), caster_angle=0.0):
        if not isinstance(nominal, DiffDriveGeometry):
            raise ValueError(f"nominal must be a DiffDriveGeometry, got {nominal!r}")
        true = nominal if true is None else true
        if not isinstance(true, DiffDriveGeometry):
            raise ValueError(f"true must be a DiffDriveGeometry, got {true!r}")
        self.world, self.nominal, self.true, self.build = world, nominal, true, build
        self.nominal_axle = nominal
        self._place_bodies(np.asarray(position, dtype=float), float(heading), caster_angle)
        self._add_wheels()

    # -- construction -------------------------------------------------------
    def _place_bodies(self, position, heading, caster_angle):
        b = self.build
        moment = pymunk.moment_for_box(b.mass, (b.length, b.width))
        self.chassis = pymunk.Body(b.mass, moment)
        rot = pymunk.Vec2d(1, 0).rotated(heading)
        self._axle = pymunk.Vec2d(b.axle_ahead, 0.0)
        self.chassis.position = tuple(position - np.array(self._axle.rotated(heading)))
        self.chassis.angle = heading
        box = pymunk.Poly.create_box(self.chassis, (b.length, b.width))
        box.filter = pymunk.ShapeFilter(group=ROBOT_GROUP)
        pivot_local = pymunk.Vec2d(-b.caster_behind, 0.0)
        pivot = self.chassis.local_to_world(pivot_local)
        self.caster = pymunk.Body(b.caster_mass, pymunk.moment_for_circle(b.caster_mass, 0, b.caster_radius))
        self.caster.angle = heading + caster_angle
        self.caster.position = pivot - rot.rotated(caster_angle) * b.caster_trail
        swivel = pymunk.PivotJoint(self.chassis, self.caster, pivot)
        self.world.space.add(self.chassis, box, self.caster, swivel)

    def _add_wheels(self):
        b, t = self.build, self.true
        axle_x = b.axle_ahead
        contacts = [(axle_x, -t.wheel_base / 2), (axle_x, t.wheel_base / 2),
                    (-b.caster_behind - b.caster_trail, 0.0)]
        loads = static_loads(b.mass + b.caster_mass, contacts)
        solver = self.world.wheels
        self.wheels = tuple(
            solver.add_wheel(self.chassis, contacts[i], (1.0, 0.0), d / 2, b.spin_inertia,
                               loads[i], b.motor_torque, b.motor_position_gain)
            for i, d in enumerate((t.right_wheel_diameter, t.left_wheel_diameter)))
        self.caster_wheel = solver.add_wheel(
            self.caster, (0.0, 0.0), (1.0, 0.0), b.caster_radius, 1e-5, loads[2],
            b.caster_rolling_resistance * loads[2] * b.caster_radius)
        self.loads = loads

    # -- truth ------------------------------------------------------------------
    def wheel_angles(self):
        """True rotation angles of the (right, left) wheels since the start (rad)."""
        return self.world.wheels.phi[list(self.wheels)].copy()
