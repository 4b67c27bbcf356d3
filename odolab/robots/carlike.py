"""A car-like robot (a remote-controlled model car) built from pymunk bodies.

* the **chassis** is one pymunk body; its frame has x forward, y to the left,
  origin at the centre of mass;
* two **front wheels** are bodies on kingpins (:class:`pymunk.PivotJoint`);
  each is steered by a servo, a :class:`pymunk.RotaryLimitJoint` whose angle
  follows the Ackermann angle of the command at the servo's slew rate
  (``max_bias``) and torque (``max_force``);
* two **rear wheels** on one driven axle with an **open differential**: a DC
  motor's torque is split equally between them, whatever their speeds.

All four tyres touch the floor through :class:`~odolab.physics.wheels.WheelSolver`
(friction-limited, so the car understeers and slides when it is driven too
fast for a curve).  Encoders count the rear wheels' rotation.

The reference point of the car, where its logs give its pose, is the midpoint
of the rear axle (what the paper's odometry tracks).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymunk

from odolab._validate import Range, bounded
from odolab.kinematics.geometry import CarGeometry
from odolab.kinematics.odometry import wrap_angle
from odolab.physics.contacts import GRAVITY, ROBOT_GROUP
from odolab.robots.computer import CONTROL_PERIOD, Computer
from odolab.tracks import STRAIGHT

BRAKE = 1.0
"""Deceleration (m/s²) of the car computer's approach to a segment's end: v = √(2·a·remaining)."""
SPEED_GAIN = 4.0
"""Gain of the throttle's speed feedback (dimensionless): u = (v + K·(v − v_encoders)) / (r·ω_free)."""
SERVO_SETTLE = 0.02
"""Time constant (s) of the steering servo's position loop near its target: it slews at its
rate limit, then settles within a few of these (pymunk's joints default to 0.16 s, a soft servo)."""
SLIP_LAG = 2.0
"""How many times its tyres' slip per sideways acceleration (s²/m) a car's yaw lags its servo (s per
m/s): the tyres build their slip angles as the chassis yaws, more slowly the faster it goes."""
_CREEP = 0.02
"""Slowest speed (m/s) of the approach, so the car never stalls short of the end."""


@dataclass(frozen=True)
@bounded(gain=Range(0.0, 1.2, "rad", low_open=True), offset=Range(-0.2, 0.2, "rad"),
         slip=Range(-0.05, 0.05, "rad·s²/m"))
class Steering:
    """The steering servo's map from command u ∈ [−1, 1] to the virtual (bicycle) angle.

    δ = gain·u + offset (rad); ``rate`` is the servo's slew rate (rad/s) and
    ``torque`` its torque limit (N·m).  ``slip`` is a belief's own: the tyres' slip angle
    per unit of sideways acceleration (rad per m/s²) that the car's computer steers for
    (:func:`steering_angle`); the preliminary calibration fits it, the true servo ignores it.
    """

    gain: float = 0.45
    offset: float = 0.0
    rate: float = 4.0
    torque: float = 5.0
    slip: float = 0.0

    def angle(self, command):
        """Virtual steering angle (rad) for a command in [−1, 1]."""
        return self.gain * np.clip(command, -1.0, 1.0) + self.offset

    def command(self, angle):
        """The command that gives ``angle`` (rad), clipped to [−1, 1]."""
        return np.clip((angle - self.offset) / self.gain, -1.0, 1.0)


@dataclass(frozen=True)
@bounded(mass=Range(0.2, 100.0, "kg"), stall_torque=Range(0.0, 100.0, "N·m", low_open=True),
         free_speed=Range(1.0, 1000.0, "rad/s"), cornering_stiffness=Range(1.0, 100.0, "1/rad"))
class CarBuild:
    """Mass, layout, tyres and motor of the model car (SI units).

    ``cg_ahead`` is how far the centre of mass lies ahead of the rear axle (m).
    The DC motor gives ``stall_torque`` (N·m at the axle) falling linearly to 0
    at ``free_speed`` (rad/s of the axle); the throttle scales the voltage,
    and the speed controller raises it at ``throttle_rate`` (1/s) at most (a soft start;
    it cuts it at once).  A tyre's cornering stiffness is ``cornering_stiffness`` (1/rad)
    times its load: its sideways force per radian of slip angle (rubber tyres: 10–20).
    """

    mass: float = 3.0
    length: float = 0.45
    width: float = 0.30
    cg_ahead: float = 0.14
    wheel_mass: float = 0.08
    spin_inertia: float = 2e-4
    rolling_resistance: float = 0.015
    stall_torque: float = 1.0
    free_speed: float = 80.0
    throttle_rate: float = 0.5
    cornering_stiffness: float = 15.0


def steering_angle(curvature, speed, wheelbase, slip):
    """Virtual steering angle δ (rad) that drives the rear axle's midpoint on ``curvature`` (1/m)
    at ``speed`` (m/s) when each tyre runs at the slip angle α = slip·v²·κ (rad; ``slip`` in
    rad per m/s², 0 for rolling without slip).

    With both axles' velocities turned by α from their wheels' planes, the turning centre lies
    where their normals meet: R = L·cos(δ − α)/sin δ, so tan δ = L·κ·cos α / (1 − L·κ·sin α);
    with α = 0 it is the bicycle's tan δ = L·κ.

    >>> float(steering_angle(1 / 0.75, 2.0, 0.31, 0.0)) == float(np.arctan(0.31 / 0.75))
    True
    >>> round(float(np.degrees(steering_angle(1 / 0.75, 2.0, 0.31, 1 / (15 * 9.81)))), 2)
    22.75
    """
    k = np.asarray(curvature, dtype=float)
    alpha = slip * np.square(speed) * k                           # α = slip·v²·κ
    return np.arctan(wheelbase * k * np.cos(alpha) / (1 - wheelbase * k * np.sin(alpha)))


def response(speed, slip):
    """How long (s) a car's yaw lags its steering servo's slew at ``speed`` (m/s): the servo's settling
    (:data:`SERVO_SETTLE`) and its tyres building their slip angles, ``slip`` (rad per m/s², see
    :func:`steering_angle`) times :data:`SLIP_LAG` times the speed.  With the slip the kit's car's
    calibration fits (0.0065) it gives 26, 33, 39, 46 ms at 0.5, 1, 1.5, 2 m/s; the car's turning
    then comes 4 to 11 ms later than the lead this gives, at the turn-in and the turn-out alike (at
    2 m/s the turn-in 11 ms, the turn-out 4 ms), so each bend keeps its whole turn.

    >>> round(float(response(1.0, 0.0065)), 4)
    0.033
    """
    return SERVO_SETTLE + SLIP_LAG * slip * np.abs(speed)


def throttle_lag(build, wheel_radius):
    """Time constant T (s) of the car's speed under its throttle's feedback: with the motor's
    τ = τ_stall·(u − ω/ω_free) and u = (v_c + K·(v_c − v))/(r·ω_free), the car's speed follows the
    command as m_e·dv/dt = τ_stall·(1 + K)·(v_c − v)/(r²·ω_free), m_e its mass and the rear wheels'
    spin inertia (m + 2·I/r²): T = m_e·r²·ω_free / (τ_stall·(1 + K)).  On its braking approach the
    computer commands a·T less than the speed it wants, so its car, which trails the command by
    a·T, stops on the line (without it the kit's car ran 3 cm past it).

    >>> round(throttle_lag(CarBuild(), 0.1005 / 2), 4)
    0.1276
    """
    effective_mass = build.mass + 2 * build.spin_inertia / wheel_radius ** 2
    return effective_mass * wheel_radius ** 2 * build.free_speed / (build.stall_torque * (1 + SPEED_GAIN))


def ackermann(delta, wheelbase, track):
    """Ackermann angles (right, left) of the front wheels for a virtual angle δ (rad)."""
    delta = np.asarray(delta, dtype=float)
    k = np.tan(delta) / wheelbase                       # curvature of the rear axle midpoint
    return np.arctan(wheelbase * k / (1 + k * track / 2)), np.arctan(wheelbase * k / (1 - k * track / 2))


class CarComputer(Computer):
    """The cars' computers: rear encoders, a gyro, the steering servo and the throttle.

    Curvatures become steering commands through ``steering_belief``, the
    :class:`Steering` map the computer believes in (from the preliminary
    calibration, Fig. 7), with the nominal wheelbase and the tyres' slip at the
    encoders' speed (:func:`steering_angle`; tan δ = L·κ without slip), re-set each
    cycle as the car's speed changes.  The steering is open loop, as in the paper; the
    throttle holds the segment's speed from the encoders and brakes on the approach law
    v = √(2·a·remaining) − a·T (:data:`BRAKE`, :func:`throttle_lag`), so the car stops
    where its odometry says the lap ends, as a real test's car does, its wheels still
    turned for the bend it ends in.
    The gyro reads the chassis's mean yaw rate over each control cycle.  Before each bend
    the computer turns in early (:meth:`_anticipated`), as a driver does.
    """

    def __init__(self, cars, increments_per_rev, *, steering_belief, gyro, method="midpoint"):
        super().__init__(cars, increments_per_rev, method)
        self.wheel_radius = self.radius.mean(1)
        self.wheelbase = np.array([c.nominal.wheelbase for c in cars])
        self.stall = np.array([c.build.stall_torque for c in cars])
        self.free = np.array([c.build.free_speed for c in cars])
        self.ramp = np.array([c.build.throttle_rate for c in cars]) * CONTROL_PERIOD
        self.lag = np.array([throttle_lag(c.build, r) for c, r in zip(cars, self.wheel_radius, strict=True)])
        self.rear = -np.array([c.build.cg_ahead for c in cars])
        self.belief, self.gyro = steering_belief, gyro
        self.throttle = np.zeros(len(cars))
        self.steering = np.full(len(cars), np.nan)
        self.angle = np.full(len(cars), np.nan)                 # the virtual angle last sent (rad)
        self.measured = np.zeros(len(cars))
        self.heading = self.body_states()[:, 0].copy()

    def read(self):
        """Read the rear encoders, update odometry, and keep their speed (m/s) for the throttle."""
        dx, dth = super().read()
        self.measured = dx / CONTROL_PERIOD                     # the encoders' speed (m/s)
        return dx, dth

    def command(self, kind, remaining, sign, top, curvature, ahead, twist):
        """Steer for the segment's curvature (turning in before a bend) and set the throttle on the braking approach."""
        curvature, share = self._anticipated(curvature, *ahead)
        angle = steering_angle(curvature, self.measured, self.wheelbase, self.belief.slip)
        slew = share * self.belief.rate * CONTROL_PERIOD             # a turn-in due within the cycle
        angle = np.where(np.isnan(self.angle), angle, self.angle + np.clip(angle - self.angle, -slew, slew))
        steering = self.belief.command(angle)
        for i in np.flatnonzero(steering != self.steering):
            self.robots[i].steer(steering[i])
        self.steering, self.angle = steering, angle
        approach = np.sqrt(2 * BRAKE * np.maximum(remaining, 0.0)) - BRAKE * self.lag   # v = √(2·a·rem) − a·T
        speed = np.minimum(top, np.maximum(approach, _CREEP))
        self.motors(np.where(kind == STRAIGHT, sign * speed, 0.0))

    def _anticipated(self, curvature, left, following):
        """The curvature to steer for, and the share of the coming cycle to slew toward it (1 but for a
        turn-in due within the cycle): the next segment's once this one has less left (m) than the
        car covers in half the servo's travel to it plus its response lag (:func:`response`), as a
        driver turns in before a bend, so that the car's turning is centred on the segments'
        junction and each curve gets its whole turn (also the lap's last, which ends at the stop).
        Where that point falls within the coming cycle's travel, the servo is sent only as far as
        it slews in the part of the cycle past the point, as though commanded there.
        """
        travel = np.abs(np.arctan(self.wheelbase * following) - np.arctan(self.wheelbase * curvature))
        v = np.abs(self.measured)
        lead = v * (travel / self.belief.rate / 2 + response(v, self.belief.slip))   # v · (Δδ/(2·rate) + τ)
        cycle = np.maximum(v * CONTROL_PERIOD, 1e-12)                   # the coming cycle's travel (m)
        share = np.clip((lead + cycle - left) / cycle, 0.0, 1.0)
        return np.where(share > 0.0, following, curvature), np.where(share > 0.0, share, 1.0)

    def motors(self, speed):
        """Throttle for ``speed`` (m/s; 0 brakes to a stop): feed-forward plus the encoders' speed
        error, a negative throttle braking; DC motor torque through the open differential.
        """
        target = (speed + SPEED_GAIN * (speed - self.measured)) / (self.wheel_radius * self.free)
        self.throttle = np.minimum(target, np.maximum(self.throttle, 0.0) + self.ramp)   # the ESC's soft start
        wheels = self.solver.omega[self.wheels]
        voltage = self.throttle - (wheels[:, 0] + wheels[:, 1]) / (2 * self.free)
        torque = self.stall * np.minimum(np.maximum(voltage, -1.0), 1.0)   # τ = τ_stall (u − ω/ω_free)
        self.solver.torque[self.wheels] = (torque / 2)[:, None]

    def sample(self):
        """What the log keeps this cycle, with the gyro's yaw rate (rad/s) of the last cycle."""
        rec = self.body_states()
        rate = wrap_angle(rec[:, 0] - self.heading) / CONTROL_PERIOD     # mean yaw rate of the last cycle
        self.heading = rec[:, 0].copy()
        return {**super().sample(), "pose": self.reference_pose(self.rear, rec), "gyro": self.gyro.read(rate)}


class CarLikeRobot:
    """A model car in a :class:`~odolab.physics.world.World`.

    Parameters
    ----------
    world : World
    nominal, true : CarGeometry
        What the car's computer believes, and the physical car (default: nominal).
    steering : Steering
        The true servo map (with its offset error); the computer's belief is
        its own business (see :mod:`odolab.calibration.carlike`).
    position, heading : start pose of the rear axle midpoint (m, rad).
    build : CarBuild
    """

    Computer = CarComputer
    """The car's onboard computer (one per world: it drives every car of a batch)."""

    def __init__(self, world, nominal=CarGeometry(), true=None, steering=Steering(),
                 position=(0.0, 0.0), heading=0.0, build=CarBuild()):
        for name, value in (("nominal", nominal), ("true", true if true is not None else nominal)):
            if not isinstance(value, CarGeometry):
                raise ValueError(f"{name} must be a CarGeometry, got {value!r}")
        self.world, self.nominal, self.build, self.steering = world, nominal, build, steering
        self.true = nominal if true is None else true
        self.nominal_axle = nominal.rear_axle
        self._build_bodies(np.asarray(position, dtype=float), float(heading))

    def _build_bodies(self, position, heading):
        b, t = self.build, self.true
        self.chassis = pymunk.Body(b.mass, pymunk.moment_for_box(b.mass, (b.length, b.width)))
        self._rear = pymunk.Vec2d(-b.cg_ahead, 0.0)
        self.chassis.angle = heading
        self.chassis.position = tuple(position - np.array(self._rear.rotated(heading)))
        box = pymunk.Poly.create_box(self.chassis, (b.length, b.width))
        box.filter = pymunk.ShapeFilter(group=ROBOT_GROUP)
        self.world.space.add(self.chassis, box)
        front_x = t.wheelbase - b.cg_ahead
        front_load = b.mass * GRAVITY * b.cg_ahead / t.wheelbase / 2     # moments about the rear axle
        rear_load = b.mass * GRAVITY / 2 - front_load
        solver = self.world.wheels
        self.front, self.servos = [], []
        for side in (-1.0, 1.0):                        # right, left
            kingpin = pymunk.Vec2d(front_x, side * t.tread / 2)
            wheel = pymunk.Body(b.wheel_mass, pymunk.moment_for_box(b.wheel_mass, (0.1, 0.04)))
            wheel.position = self.chassis.local_to_world(kingpin)
            wheel.angle = heading
            pin = pymunk.PivotJoint(self.chassis, wheel, wheel.position)
            servo = pymunk.RotaryLimitJoint(self.chassis, wheel, 0.0, 0.0)
            servo.max_bias = self.steering.rate
            servo.error_bias = float(np.exp(-1.0 / SERVO_SETTLE))   # error left after 1 s: e^(−1/τ)
            servo.max_force = self.steering.torque
            self.world.space.add(wheel, pin, servo)
            self.front.append(wheel)
            self.servos.append(servo)
            solver.add_wheel(self.chassis, tuple(kingpin), (1.0, 0.0), 0.5 * t.mean_wheel_diameter,
                               5e-5, front_load, b.rolling_resistance * front_load * 0.05,
                               axis_body=wheel, cornering_stiffness=b.cornering_stiffness * front_load)
        self.wheels = tuple(
            solver.add_wheel(self.chassis, (-b.cg_ahead, side * t.tread / 2), (1.0, 0.0), d / 2,
                               b.spin_inertia, rear_load, b.rolling_resistance * rear_load * d / 2,
                               cornering_stiffness=b.cornering_stiffness * rear_load)
            for side, d in ((-1.0, t.right_wheel_diameter), (1.0, t.left_wheel_diameter)))

    # -- driving ------------------------------------------------------------------
    def steer(self, command):
        """Set the steering command u ∈ [−1, 1]; the servos move the wheels there."""
        right, left = ackermann(self.steering.angle(command), self.true.wheelbase, self.true.tread)
        for servo, angle in zip(self.servos, (right, left), strict=True):
            servo.min = servo.max = float(angle)
