"""Test paths as drive programs, and the robot computer that drives them.

A program is a tuple of :class:`Segment`: drive straight a distance, turn in
place an angle, or pause.  Like TwinCAT's ``MC_MoveRelative``, each segment is
measured by the robot's own odometry: the robot stops when *its encoders* say
it has gone 1 m (or turned 1080°), whatever the wheels really did.  Between
segments the speed follows a ramp and an approach law v = √(2·a·remaining), so
the robot lands on the odometric target without overshoot.

:func:`drive` runs any mix of programs on many robots of one world at once
(independent trials in one space), and logs what each robot's computer saw
(encoder counts, odometric pose) next to the truth (the pose of the pen).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from tqdm.auto import tqdm

from odolab import odometry
from odolab._validate import check_range
from odolab.robots.diffdrive import ramp_motors
from odolab.sensors import Encoders, scale_factor

CONTROL_PERIOD = 0.01
"""The robot computer's cycle time (s): the paper's 10 ms."""

STRAIGHT, TURN, PAUSE = 0, 1, 2
_KINDS = {"straight": STRAIGHT, "turn": TURN, "pause": PAUSE}
_MIN_SPEED = {STRAIGHT: 0.002, TURN: 0.005}   # creep speed at the end (m/s, rad/s)


@dataclass(frozen=True)
class Segment:
    """One move of a program.

    ``kind`` is ``"straight"`` (``amount`` in m of path, negative backwards,
    ``speed`` in m/s, and ``curvature`` in 1/m, positive to the left, for an
    arc), ``"turn"`` (in place, ``amount`` in rad, positive counter-clockwise,
    ``speed`` in rad/s) or ``"pause"`` (``amount`` in s).
    """

    kind: str
    amount: float
    speed: float = 0.0
    curvature: float = 0.0

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise ValueError(f"kind must be one of {tuple(_KINDS)}, got {self.kind!r}")
        check_range("amount", self.amount, -1e4, 1e4)
        if self.kind == "pause":
            check_range("amount", self.amount, 0.0, 1e4, unit="s")
        else:
            check_range("speed", self.speed, 0.0, 10.0, low_open=True)
        check_range("curvature", self.curvature, -100.0, 100.0, unit="1/m")

    def duration(self):
        """Rough duration at full speed (s), for time limits and progress bars."""
        return self.amount if self.kind == "pause" else abs(self.amount) / self.speed


SETTLE = Segment("pause", 1.0)
"""A pause after a move, so the robot stands still before it is measured."""


def line(length=1.0, speed=0.025):
    """The paper's linear test: drive ``length`` m straight at ``speed`` m/s."""
    check_range("length", length, 0.0, 100.0, low_open=True, unit="m")
    check_range("speed", speed, 0.0, 2.0, low_open=True, unit="m/s")
    return (Segment("straight", length, speed), SETTLE)


def spin(angle=3 * 2 * np.pi, rate=0.182):
    """The paper's angular test: turn in place ``angle`` rad at ``rate`` rad/s."""
    check_range("angle", angle, -100.0, 100.0, unit="rad")
    check_range("rate", rate, 0.0, 5.0, low_open=True, unit="rad/s")
    return (Segment("turn", angle, rate), SETTLE)


def circle(radius=0.5, speed=0.3, turns=1.0):
    """Drive ``turns`` times around a circle of ``radius`` m (counter-clockwise if > 0)."""
    check_range("radius", abs(radius), 0.01, 100.0, unit="m")
    check_range("turns", turns, 0.0, 20.0, low_open=True)
    return (Segment("straight", 2 * np.pi * abs(radius) * turns, speed, 1.0 / radius), SETTLE)


def square(side=4.0, direction="cw", speed=0.2, turn_rate=0.3):
    """UMBmark's square (Borenstein & Feng): four sides of ``side`` m, turning on the spot.

    ``direction`` is ``"cw"`` (right turns) or ``"ccw"``; the robot starts at a
    corner heading along the first side and ends where its odometry says it started.
    """
    check_range("side", side, 0.0, 100.0, low_open=True, unit="m")
    if direction not in ("cw", "ccw"):
        raise ValueError(f"direction must be 'cw' or 'ccw', got {direction!r}")
    quarter = (-np.pi / 2) if direction == "cw" else (np.pi / 2)
    move = (Segment("straight", side, speed), Segment("pause", 0.3),
            Segment("turn", quarter, turn_rate), Segment("pause", 0.3))
    return move * 4 + (SETTLE,)


@dataclass(frozen=True)
class DriveLog:
    """What one robot did during a program, sampled every control cycle.

    ``time`` (n,) in s; ``counts`` (n, 2) encoder increments (right, left);
    ``odometry`` (n, 3) the computer's pose; ``pose`` (n, 3) the true pose of the
    axle midpoint, where the pen is (m, m, rad).
    """

    time: np.ndarray
    counts: np.ndarray
    odometry: np.ndarray
    pose: np.ndarray


def _program_arrays(programs):
    n = max(len(p) for p in programs)
    kind = np.full((len(programs), n + 1), PAUSE)
    amount, speed, curvature = (np.zeros((len(programs), n + 1)) for _ in range(3))
    for i, program in enumerate(programs):
        for j, seg in enumerate(program):
            kind[i, j], amount[i, j], speed[i, j], curvature[i, j] = (
                _KINDS[seg.kind], seg.amount, seg.speed, seg.curvature)
    return kind, amount, speed, curvature, np.array([len(p) for p in programs])


class _Computer:
    """The onboard computers of several robots, vectorised over robots."""

    def __init__(self, robots, increments_per_rev, method):
        self.robots = robots
        world = robots[0].world
        self.traction = world.traction
        self.wheels = np.array([r.wheels for r in robots], dtype=np.intp)       # (K, 2)
        self.encoders = Encoders(self.traction, self.wheels.ravel(), increments_per_rev, world.rng)
        nom = [r.nominal for r in robots]
        self.radius = np.array([[g.right_wheel_diameter, g.left_wheel_diameter] for g in nom]) / 2
        self.sf = scale_factor(2 * self.radius, increments_per_rev)
        self.base = np.array([g.wheel_base for g in nom])
        self.ramp = np.array([r.build.motor_acceleration for r in robots]) * CONTROL_PERIOD
        self.decel = 0.5 * np.array([r.build.motor_acceleration for r in robots]) * self.radius.min(1)
        self.method = method
        self.pose = np.zeros((len(robots), 3))
        self.rows = [self.traction.body_index(r.chassis) for r in robots]
        self.axle = np.array([r.build.axle_ahead for r in robots])
        self.last = self.counts()

    def counts(self):
        return self.encoders.counts().reshape(-1, 2)

    def read(self):
        """Read the encoders and update odometry; return counts, δx (m), δθ (rad)."""
        counts = self.counts()
        delta = (counts - self.last) * self.sf
        self.last = counts
        self.pose = odometry.step(self.pose, delta[:, 0], delta[:, 1], self.base, self.method)
        dx, dth = odometry.increments(delta[:, 0], delta[:, 1], self.base)
        return counts, dx, dth

    def command(self, kind, remaining, sign, top, curvature):
        """Set the wheel-rate references for the current segments."""
        straight, turn = kind == STRAIGHT, kind == TURN
        decel = np.where(turn, self.decel / (self.base / 2), self.decel)
        creep = np.where(turn, _MIN_SPEED[TURN], _MIN_SPEED[STRAIGHT])
        speed = np.minimum(np.maximum(np.sqrt(2 * decel * np.maximum(remaining, 0.0)), creep), np.maximum(top, creep))
        v, half = sign * speed, self.base / 2
        right = np.where(turn, v * half, v * (1 + curvature * half))   # Eq. (3), m/s
        left = np.where(turn, -v * half, v * (1 - curvature * half))   # Eq. (4)
        moving = (straight | turn)[:, None]
        target = np.stack([right, left], axis=1) * moving / self.radius
        ramp_motors(self.traction, self.wheels, target, self.ramp[:, None])

    def true_pose(self):
        """True axle-midpoint poses of all robots (K, 3)."""
        rec = self.traction.body_states(self.rows)
        ang, a = rec[:, 0], self.axle
        return np.stack([rec[:, 1] + a * np.cos(ang), rec[:, 2] + a * np.sin(ang), ang], axis=1)


def drive(robots, programs, *, increments_per_rev, method="midpoint", progress=False):
    """Drive ``robots`` (of one world) through ``programs`` (one each); return DriveLogs.

    ``increments_per_rev`` is the encoders' resolution per wheel turn, ``method``
    the odometry update rule (see :mod:`odolab.odometry`).  ``progress`` shows a
    progress bar over simulated time.
    """
    if len(robots) != len(programs) or not robots:
        raise ValueError(f"need one program per robot, got {len(robots)} robots "
                         f"and {len(programs)} programs")
    world = robots[0].world
    computer = _Computer(robots, increments_per_rev, method)
    kind_tab, amount_tab, speed_tab, curv_tab, length = _program_arrays(programs)
    k = np.arange(len(robots))
    state = {"seg": np.zeros(len(robots), dtype=int), "done": np.zeros(len(robots))}
    log = {"time": [], "counts": [], "odometry": [], "pose": []}

    def cycle(t):
        seg, done = state["seg"], state["done"]
        if not np.any(seg < length):
            return False
        counts, dx, dth = computer.read()
        kind = kind_tab[k, seg]
        done += np.where(kind == STRAIGHT, dx, np.where(kind == TURN, dth, CONTROL_PERIOD))
        amount = amount_tab[k, seg]
        remaining = np.abs(amount) - np.where(amount < 0, -1.0, 1.0) * done
        finished = (remaining <= 0.0) & (seg < length)
        seg += finished
        done[finished] = 0.0
        kind, amount = kind_tab[k, seg], amount_tab[k, seg]
        remaining = np.where(finished, np.abs(amount), remaining)
        computer.command(kind, remaining, np.where(amount < 0, -1.0, 1.0), speed_tab[k, seg],
                         curv_tab[k, seg])
        for name, value in zip(log, (t, counts, computer.pose, computer.true_pose())):
            log[name].append(value)
        return True

    _control_loop(world, _time_limit(programs), progress, cycle)
    arrays = {name: np.array(values) for name, values in log.items()}
    return [DriveLog(arrays["time"], arrays["counts"][:, i], arrays["odometry"][:, i],
                     arrays["pose"][:, i]) for i in range(len(robots))]


def _time_limit(programs):
    """Simulated seconds after which a run is declared stuck."""
    return 2.0 * max(sum(s.duration() for s in p) for p in programs) + 30.0


def _control_loop(world, limit, progress, cycle):
    """Call ``cycle(t)`` every control period and step the world, until it returns False.

    ``t`` is the simulated time since the start (s); a progress bar over
    simulated time is shown if ``progress``; past ``limit`` s it raises.
    """
    substeps = max(1, int(round(CONTROL_PERIOD / world.dt)))
    bar = tqdm(total=round(limit / 2), unit="sim s", disable=not progress, leave=False)
    t0 = world.time
    while cycle(world.time - t0):
        world.step(substeps)
        bar.update(min(1, round(world.time - t0) - bar.n))
        if world.time - t0 > limit:
            raise RuntimeError(f"the programs did not finish within {limit:.0f} s of simulated time")
    bar.close()


# -- the car-like robot's programs and computer ---------------------------------------

def stadium(straight=1.5, radius=0.75, direction="ccw", speed=1.0):
    """The test track shaped like a 400 m running track, for the car-like robot.

    Two straights of ``straight`` m joined by two semicircles of ``radius`` m
    (about the rear axle midpoint), driven ``"ccw"`` (left turns) or ``"cw"``
    at ``speed`` m/s, once round.  The paper starts CCW runs heading 0 and CW
    runs heading π (Eqs. 3–4); the start pose is the experiment's business.
    """
    check_range("straight", straight, 0.0, 100.0, unit="m")
    check_range("radius", radius, 0.1, 100.0, unit="m")
    if direction not in ("cw", "ccw"):
        raise ValueError(f"direction must be 'cw' or 'ccw', got {direction!r}")
    curvature = (1.0 if direction == "ccw" else -1.0) / radius
    half = (Segment("straight", max(straight, 1e-9), speed),
            Segment("straight", np.pi * radius, speed, curvature))
    return half * 2 + (SETTLE,)


@dataclass(frozen=True)
class CarLog:
    """What one car did during a program, sampled every control cycle.

    ``time`` (n,) s; ``counts`` (n, 2) rear encoder increments (right, left);
    ``pose`` (n, 3) true pose of the rear axle midpoint (m, m, rad);
    ``gyro`` (n,) the gyro's yaw-rate samples (rad/s).
    """

    time: np.ndarray
    counts: np.ndarray
    pose: np.ndarray
    gyro: np.ndarray


class _CarComputer:
    """The onboard computers of several cars: encoders, gyro, steering and throttle."""

    def __init__(self, cars, steering_belief, increments_per_rev, gyro):
        self.cars = cars
        world = cars[0].world
        self.traction = world.traction
        self.wheels = np.array([c.wheels for c in cars], dtype=np.intp)
        self.encoders = Encoders(self.traction, self.wheels.ravel(), increments_per_rev, world.rng)
        nominal_d = np.array([[c.nominal.right_wheel_diameter, c.nominal.left_wheel_diameter]
                              for c in cars])
        self.sf = scale_factor(nominal_d, increments_per_rev)
        self.radius = nominal_d.mean(1) / 2
        self.wheelbase = np.array([c.nominal.wheelbase for c in cars])
        self.stall = np.array([c.build.stall_torque for c in cars])
        self.free = np.array([c.build.free_speed for c in cars])
        self.ramp = np.array([c.build.throttle_rate for c in cars]) * CONTROL_PERIOD
        self.belief = steering_belief
        self.gyro = gyro
        self.rows = [self.traction.body_index(c.chassis) for c in cars]
        self.rear = np.array([c.build.cg_ahead for c in cars])
        self.last = self.counts()
        self.throttle = np.zeros(len(cars))

    def counts(self):
        return self.encoders.counts().reshape(-1, 2)

    def read(self):
        """Encoder counts and the distance (m, nominal) each car moved since the last cycle."""
        counts = self.counts()
        moved = (counts - self.last) * self.sf
        distance = (moved[:, 0] + moved[:, 1]) / 2
        self.last = counts
        return counts, distance

    def steer(self, which, curvature):
        """Steer cars ``which`` for path curvatures (1/m) through the believed servo map."""
        for i, k in zip(which, curvature):
            self.cars[i].steer(self.belief.command(np.arctan(self.wheelbase[i] * k)))

    def motors(self, speed):
        """Open-loop throttle for ``speed`` (m/s, 0 brakes); DC motor torque via open differentials."""
        target = speed / (self.radius * self.free)
        self.throttle = np.minimum(target, self.throttle + self.ramp)   # the ESC's soft start
        wheels = self.traction.omega[self.wheels]
        voltage = self.throttle - (wheels[:, 0] + wheels[:, 1]) / (2 * self.free)
        torque = self.stall * np.minimum(np.maximum(voltage, -1.0), 1.0)
        self.traction.torque[self.wheels] = (torque / 2)[:, None]

    def sense(self):
        """True rear-axle poses (K, 3) and gyro samples (K,)."""
        rec = self.traction.body_states(self.rows)
        ang = rec[:, 0]
        pose = np.stack([rec[:, 1] - self.rear * np.cos(ang), rec[:, 2] - self.rear * np.sin(ang), ang], axis=1)
        return pose, self.gyro.read(rec[:, 5])


def drive_cars(cars, programs, *, steering_belief, increments_per_rev, gyro, progress=False):
    """Drive ``cars`` (of one world) through ``programs``; return a CarLog per car.

    Segments end when the car's *encoders* (with nominal diameters) say their
    length is done; curvatures become steering commands through
    ``steering_belief``, the :class:`~odolab.robots.carlike.Steering` map the
    computer believes in (from the preliminary calibration).
    """
    if len(cars) != len(programs) or not cars:
        raise ValueError(f"need one program per car, got {len(cars)} cars and {len(programs)} programs")
    world = cars[0].world
    computer = _CarComputer(cars, steering_belief, increments_per_rev, gyro)
    kind_tab, amount_tab, speed_tab, curv_tab, length = _program_arrays(programs)
    k = np.arange(len(cars))
    state = {"seg": np.zeros(len(cars), dtype=int), "done": np.zeros(len(cars))}
    computer.steer(k, curv_tab[k, 0])
    log = {"time": [], "counts": [], "pose": [], "gyro": []}

    def cycle(t):
        seg, done = state["seg"], state["done"]
        if not np.any(seg < length):
            return False
        counts, distance = computer.read()
        done += np.where(kind_tab[k, seg] == PAUSE, CONTROL_PERIOD, np.abs(distance))
        finished = (done >= np.abs(amount_tab[k, seg])) & (seg < length)
        if finished.any():
            seg += finished
            done[finished] = 0.0
            computer.steer(np.flatnonzero(finished), curv_tab[finished, seg[finished]])
        moving = kind_tab[k, seg] == STRAIGHT
        computer.motors(np.where(moving, np.sign(amount_tab[k, seg]) * speed_tab[k, seg], 0.0))
        pose, rate = computer.sense()
        for name, value in zip(log, (t, counts, pose, rate)):
            log[name].append(value)
        return True

    _control_loop(world, _time_limit(programs), progress, cycle)
    arrays = {name: np.array(values) for name, values in log.items()}
    return [CarLog(arrays["time"], arrays["counts"][:, i], arrays["pose"][:, i], arrays["gyro"][:, i])
            for i in range(len(cars))]


def distance_to_stadium(xy, straight, radius, direction="ccw"):
    """Distance (m) of points (n, 2), in the track frame, from the stadium's centre line.

    Track frame: start at the origin; CCW runs along +x and turns left, CW runs
    along −x and turns right (both curves lie at 0 ≤ y ≤ 2ρ).
    """
    x, y = np.asarray(xy, dtype=float).T
    if direction == "cw":
        x = -x
    cx = np.clip(x, 0.0, straight)                     # nearest point on the axis segment
    return np.abs(np.hypot(x - cx, y - radius) - radius)
