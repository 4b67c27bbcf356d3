"""The ideal kinematic twins of the robots: the same computers, no physics.

What one would write instead of the physics: no bodies, no contacts, no slip.
The twins are driven by the *same* onboard computers as the physical robots
(:class:`~odolab.robots.diffdrive.DiffDriveComputer`,
:class:`~odolab.robots.carlike.CarComputer`: the same encoders, ramps, approach to
the target and throttle), so the difference between a twin and its robot is the
physics alone:

* a differential drive's wheels turn exactly at the motors' reference rates, and
  the robot moves as the unicycle model of its *true* geometry says (Eqs. 3–6);
* a car's rear wheels roll without slip; the motor's torque accelerates the car's
  mass (and the wheels' spin inertia) along its heading, and it turns on the
  bicycle model of its true wheelbase with the true servo's steering angle, which
  slews at the servo's rate; the path's curvature follows it with the servo's settling
  (:data:`~odolab.robots.carlike.SERVO_SETTLE`, a first-order lag: the twin's tyres take up
  no slip angles, which make the physical car's yaw lag more, :func:`~odolab.robots.carlike.response`);
* a quadruped's joints reach the engine's set points at once, and its paws never slip:
  the trunk moves as its support paws say (§4's rules of He & Chen,
  :func:`~odolab.kinematics.legs.stance_increments`, with its true legs), the triangle
  model MBO fits, step by step.

:class:`IdealWorld` offers the computers what a :class:`~odolab.physics.world.World`
does (``wheels`` arrays, body states, a seeded ``rng``, ``step``), so
:func:`odolab.drive.drive` runs it unchanged.  ``odolab bench`` uses the twins to
measure what the physics costs; the notebooks use them as "the ideal robot".
"""
from __future__ import annotations

import numpy as np

from odolab._validate import check_range, check_seed
from odolab.kinematics import odometry
from odolab.kinematics.geometry import NOMINAL_LEGS, CarGeometry, DiffDriveGeometry
from odolab.kinematics.legs import paw_coordinates, stance_increments, support_paws
from odolab.physics.paws import Joints
from odolab.robots.carlike import SERVO_SETTLE, CarBuild, CarComputer, Steering
from odolab.robots.computer import CONTROL_PERIOD
from odolab.robots.diffdrive import DiffDriveBuild, DiffDriveComputer
from odolab.robots.gait import Engine
from odolab.robots.quadruped import QuadrupedComputer


class _IdealWheels:
    """The wheel arrays the computers read and write (as in the physical wheel solver)."""

    def __init__(self):
        self.omega_ref = np.zeros(0)
        self.omega = np.zeros(0)
        self.phi = np.zeros(0)
        self.torque = np.zeros(0)
        self.states = np.zeros((0, 6))          # per body: angle, x, y, vx, vy, ω of its centre
        self.speed = np.zeros(0)                # per body: speed of its reference point (m/s)
        self.steer = np.zeros(0)                # per body: a car's commanded steering angle δ (rad)
        self.servo = np.zeros(0)                # per body: the servo's angle, slewing toward δ (rad)
        self.kappa = np.zeros(0)                # per body: the path's curvature, lagging the servo's (1/m)

    def add(self, n_wheels):
        """Room for ``n_wheels`` more wheels and one more body; return (wheel indices, body row)."""
        first = len(self.phi)
        for name in ("omega_ref", "omega", "phi", "torque"):
            setattr(self, name, np.append(getattr(self, name), np.zeros(n_wheels)))
        self.states = np.vstack([self.states, np.zeros((1, 6))])
        for name in ("speed", "steer", "servo", "kappa"):
            setattr(self, name, np.append(getattr(self, name), 0.0))
        return tuple(range(first, first + n_wheels)), len(self.states) - 1

    def body_states(self, rows=None):
        return self.states.copy() if rows is None else self.states[rows]

    def body_index(self, body):
        return body


class _IdealJoints(Joints):
    """The joint arrays a quadruped's computer reads and writes (as in the paw solver), and the
    twins' trunk states (angle, x, y, vx, vy, ω).
    """

    def __init__(self):
        super().__init__()
        self.states = np.zeros((0, 6))

    def add(self, robot, stance):
        """Room for one more twin, standing with joint angles ``stance``; return its index."""
        self.states = np.vstack([self.states, np.zeros((1, 6))])
        return super().add(robot, stance)

    def body_states(self, rows):
        return self.states[rows]

    def body_index(self, body):
        return body


class IdealWorld:
    """A world without physics for the ideal twins: the same interface the computers use.

    Parameters
    ----------
    dt : float
        Time step (s), in (0, 0.01]; the twins integrate exactly within a step,
        so the computer's own cycle is enough.
    seed : int
        Seed of the world's random generator (encoder phases, sensor noise).
    """

    def __init__(self, dt=CONTROL_PERIOD, seed=0):
        self.dt = check_range("dt", dt, 0.0, CONTROL_PERIOD, low_open=True, unit="s")
        self.rng = np.random.default_rng(check_seed(seed))
        self.time = 0.0
        self.wheels = _IdealWheels()
        self.joints = _IdealJoints()
        self.robots = []
        self._groups = None

    def add(self, robot):
        """Register a twin (its constructor does)."""
        self.robots.append(robot)
        self._groups = None

    def step(self, n=1):
        """Advance every twin by ``n`` steps of :attr:`dt` seconds."""
        if self._groups is None:          # each kind of twin's constants, gathered once, in the order added
            kinds = dict.fromkeys(type(r) for r in self.robots)
            self._groups = [(kind, kind.constants([r for r in self.robots if type(r) is kind])) for kind in kinds]
        for _ in range(n):
            for kind, constants in self._groups:
                kind.step_all(self, constants, self.dt)
            self.time += self.dt


def _place(wheels, row, reference, heading, offset):
    """Put a twin's centre ``offset`` m behind its reference point (x, y) at ``heading``."""
    wheels.states[row, :3] = (heading, reference[0] - offset * np.cos(heading),
                              reference[1] - offset * np.sin(heading))


def _constants(robots, offset):
    """What every twin of a kind needs each step, as arrays: wheels, rows, true radii, offsets."""
    return {"wheels": np.array([r.wheels for r in robots]), "rows": np.array([r.chassis for r in robots]),
            "radius": np.array([[r.true.right_wheel_diameter, r.true.left_wheel_diameter]
                                for r in robots]) / 2,
            "offset": np.array([offset(r) for r in robots])}


def _move(wheels, rows, offset, ds, dth, dt):
    """Move the reference points of bodies ``rows`` by arcs ``ds`` (m), ``dth`` (rad); set velocities."""
    wheels.speed[rows] = ds / dt
    s = wheels.states[rows]
    ref = np.column_stack([s[:, 1] + offset * np.cos(s[:, 0]), s[:, 2] + offset * np.sin(s[:, 0]), s[:, 0]])
    chord = odometry.chord(ds, dth)                                        # Eq. (9): the exact chord
    mid = ref[:, 2] + dth / 2
    ref = ref + np.column_stack([chord * np.cos(mid), chord * np.sin(mid), dth])
    centre = ref[:, :2] - offset[:, None] * np.column_stack([np.cos(ref[:, 2]), np.sin(ref[:, 2])])
    velocity = (centre - s[:, 1:3]) / dt
    wheels.states[rows] = np.column_stack([ref[:, 2], centre, velocity, dth / dt])


class IdealDiffDrive:
    """The differential drive's ideal twin: wheels turn as commanded, no slip.

    Parameters are those of :class:`~odolab.robots.diffdrive.DiffDriveRobot`.
    """

    Computer = DiffDriveComputer

    def __init__(self, world, nominal=DiffDriveGeometry(), true=None, position=(0.0, 0.0), heading=0.0,
                 build=DiffDriveBuild()):
        self.world, self.nominal, self.build = world, nominal, build
        self.true = nominal if true is None else true
        self.nominal_axle = nominal
        self.wheels, self.chassis = world.wheels.add(2)
        _place(world.wheels, self.chassis, position, heading, build.axle_ahead)
        world.add(self)

    @staticmethod
    def constants(robots):
        """The twins' per-robot constants (arrays), with each one's true wheel base (m)."""
        c = _constants(robots, lambda r: r.build.axle_ahead)
        return {**c, "base": np.array([r.true.wheel_base for r in robots])}

    @staticmethod
    def step_all(world, c, dt):
        """Advance the twins by ``dt`` s: wheel rates = the motors' references (exact motors)."""
        wheels, w = world.wheels, c["wheels"]
        wheels.omega[w] = wheels.omega_ref[w]
        travel = wheels.omega[w] * c["radius"] * dt                          # rim travel (m)
        wheels.phi[w] += wheels.omega[w] * dt
        dx, dth = odometry.increments(travel[:, 0], travel[:, 1], c["base"])  # Eqs. (5)–(6), true B
        _move(wheels, c["rows"], c["offset"], dx, dth, dt)


class IdealCar:
    """The car's ideal twin: no slip, bicycle steering through the servo, torque drives the mass.

    Parameters are those of :class:`~odolab.robots.carlike.CarLikeRobot`.
    """

    Computer = CarComputer

    def __init__(self, world, nominal=CarGeometry(), true=None, steering=Steering(), position=(0.0, 0.0),
                 heading=0.0, build=CarBuild()):
        self.world, self.nominal, self.build, self.steering = world, nominal, build, steering
        self.true = nominal if true is None else true
        self.nominal_axle = nominal.rear_axle
        self.wheels, self.chassis = world.wheels.add(2)
        _place(world.wheels, self.chassis, position, heading, -build.cg_ahead)
        world.add(self)

    def steer(self, command):
        """Set the steering command u ∈ [−1, 1]: the true servo slews to its angle."""
        self.world.wheels.steer[self.chassis] = self.steering.angle(command)

    @staticmethod
    def constants(robots):
        """The twins' per-robot constants (arrays), with each car's true tread, wheelbase, mass and spin inertia."""
        c = _constants(robots, lambda r: -r.build.cg_ahead)
        mass = np.array([r.build.mass for r in robots])
        spin = np.array([r.build.spin_inertia for r in robots])
        return {**c, "tread": np.array([r.true.tread for r in robots]),
                "wheelbase": np.array([r.true.wheelbase for r in robots]),
                "rate": np.array([r.steering.rate for r in robots]),
                "mass": mass + spin * (1 / c["radius"] ** 2).sum(axis=1)}   # m + Σ I_w/r²

    @staticmethod
    def step_all(world, c, dt):
        """Advance the twins by ``dt`` s along the headings of their rear axles."""
        wheels, w, rows, radius = world.wheels, c["wheels"], c["rows"], c["radius"]
        speed = wheels.speed[rows] + (wheels.torque[w] / radius).sum(axis=1) / c["mass"] * dt  # m dv = Σ τ/r dt
        slew, servo, kappa = c["rate"] * dt, wheels.servo[rows].copy(), wheels.kappa[rows].copy()
        wheels.servo[rows] += np.clip(wheels.steer[rows] - servo, -slew, slew)
        servo_kappa = np.tan((servo + wheels.servo[rows]) / 2) / c["wheelbase"]     # bicycle model: κ = tan δ / L
        wheels.kappa[rows] += (servo_kappa - kappa) * -np.expm1(-dt / SERVO_SETTLE)   # first-order lag
        ds = speed * dt
        dth = ds * (kappa + wheels.kappa[rows]) / 2                                 # the step's mean curvature
        wheels.omega[w] = np.column_stack([ds + dth * c["tread"] / 2, ds - dth * c["tread"] / 2]) / radius / dt
        wheels.phi[w] += wheels.omega[w] * dt
        _move(wheels, rows, c["offset"], ds, dth, dt)


class IdealQuadruped:
    """The quadruped's ideal twin: exact servos and planted paws, driven by the quadruped's computer.

    Parameters are those of :class:`~odolab.robots.quadruped.Quadruped` (its true ``legs``,
    ``position``, ``heading``); it has no servo wear, knee twist or gearbox play.
    """

    Computer = QuadrupedComputer
    backlash = 0.0
    """No gearbox play: the joint sensors read the joints themselves."""

    def __init__(self, world, position=(0.0, 0.0), heading=0.0, legs=NOMINAL_LEGS):
        self.world, self.legs = world, legs
        self.joints = world.joints
        self.index = self.trunk = self.joints.add(self, Engine(1).targets()[0])
        self.joints.states[self.index, :3] = (heading, *position)
        world.add(self)

    @staticmethod
    def constants(robots):
        """The twins' rows in the joint arrays and their true legs' parameter rows (R, 1, 15)."""
        return {"index": np.array([r.index for r in robots]),
                "legs": np.array([r.legs.to_vector() for r in robots])[:, None, :]}

    @staticmethod
    def step_all(world, c, dt):
        """Advance the twins by ``dt`` s: the joints take their set points, the trunk its support paws' move."""
        joints, i = world.joints, c["index"]
        before, after = joints.q[i], joints.next_targets()[i]
        joints.q_dot[i], joints.q[i] = (after - before) / dt, after
        fore, hind, pair = support_paws(*paw_coordinates(c["legs"], np.stack([before, after], axis=1)))
        planted = pair[:, 1] == pair[:, 0]                                 # no move while the pair changes
        dx, dy, rot = (np.where(planted, a[:, 0], 0.0) for a in stance_increments(fore, hind)[:3])
        s = joints.states[i]
        mean = s[:, 0] + rot / 2                                           # along the step's mean heading
        move = np.column_stack([np.cos(mean) * dx - np.sin(mean) * dy, np.sin(mean) * dx + np.cos(mean) * dy])
        joints.states[i] = np.column_stack([s[:, 0] + rot, s[:, 1:3] + move, move / dt, rot / dt])
