"""The one segment loop: drive programs → each robot's computer → its robot → the logs.

:func:`drive` runs any mix of programs (:mod:`odolab.tracks`) on many robots of one
world at once (independent trials in one space, or in one ideal kinematic world
of :mod:`odolab.robots.ideal`).  Every control cycle the robots' computer reads
its sensors and says how far each robot went *by its odometry*; a segment ends
when that odometric amount is done, whatever the wheels really did (a pause or a
walk when its time is up); then the computer commands the next cycle and the log
records what it saw (encoder counts, odometric pose, gyro; a legged robot's joint
readings) next to the truth.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from tqdm.auto import tqdm

from odolab.tracks import KINDS, PAUSE, STRAIGHT, TURN, WALK

TIME_TOLERANCE = 1e-9
"""How close (s) to its end a walk segment counts as done: its end is a sum of durations, the
cycles' times a sum of periods, and the two may differ in the last digit."""
_NO_LENGTH = 1e-6
"""Segments shorter than this (m or rad) are looked past when a computer anticipates the next one."""


@dataclass(frozen=True)
class DriveLog:
    """What one robot did during a program, sampled every control cycle.

    ``time`` (n,) in s; ``counts`` (n, 2) encoder increments (right, left);
    ``odometry`` (n, 3) the computer's pose (m, m, rad); ``pose`` (n, 3) the true
    pose of the robot's reference point (the axle midpoint, where the pen is; a
    car's rear axle midpoint); ``gyro`` (n,) yaw-rate samples (rad/s) of a robot
    that has a gyro, else None.
    """

    time: np.ndarray
    counts: np.ndarray
    odometry: np.ndarray
    pose: np.ndarray
    gyro: np.ndarray | None = None


class _Programs:
    """The programs of K robots as tables (K, segments), and where each robot is in its own."""

    def __init__(self, programs, period):
        n = max(len(p) for p in programs)
        self.period = period
        self.kind = np.full((len(programs), n + 1), PAUSE)
        self.amount, self.speed, self.curvature = (np.zeros((len(programs), n + 1)) for _ in range(3))
        self.twist = np.zeros((len(programs), n + 1, 3))
        for i, program in enumerate(programs):
            for j, seg in enumerate(program):
                self.kind[i, j], self.amount[i, j], self.speed[i, j], self.curvature[i, j] = (
                    KINDS[seg.kind], seg.amount, seg.speed, seg.curvature)
                self.twist[i, j] = seg.twist
                if seg.kind == "pause" and j:                 # a pause holds the steering it follows: a car
                    self.curvature[i, j] = self.curvature[i, j - 1]   # brakes to its stop on its curve
        self.length = np.array([len(p) for p in programs])
        self.sign = np.where(self.amount < 0, -1.0, 1.0)
        self.run_out = self._run_out()
        self.following = self._following()
        self.k = np.arange(len(programs))
        self.seg = np.zeros(len(programs), dtype=int)
        self.done = np.zeros(len(programs))
        self._select()
        self.remaining = np.abs(self.amount[:, 0])

    def _run_out(self):
        """(K, segments): how far the motion goes on after each segment without a stop (m or rad):
        the following segments of the same kind and direction (a track's straights and arcs).
        """
        run_out = np.zeros_like(self.amount)
        self.goes_on = np.zeros(self.amount.shape, dtype=bool)
        for j in range(self.amount.shape[1] - 2, -1, -1):
            self.goes_on[:, j] = ((self.kind[:, j + 1] == self.kind[:, j]) & (self.kind[:, j] != PAUSE)
                                  & (self.sign[:, j + 1] == self.sign[:, j]))
            run_out[:, j] = np.where(self.goes_on[:, j], np.abs(self.amount[:, j + 1]) + run_out[:, j + 1], 0.0)
        return run_out

    def _following(self):
        """(K, segments): the curvature (1/m) of the motion after each segment, past any segment of no
        length that it goes on through (a stadium's straights of length 0, 1e-9 m: a circle's lap).
        """
        following = np.zeros_like(self.curvature)
        for j in range(self.amount.shape[1] - 2, -1, -1):
            skip = self.goes_on[:, j] & (np.abs(self.amount[:, j + 1]) < _NO_LENGTH) & self.goes_on[:, j + 1]
            following[:, j] = np.where(skip, following[:, j + 1], self.curvature[:, j + 1])
        return following

    def _select(self):
        """Each robot's current segment's entries, looked up once per segment change."""
        k, seg = self.k, self.seg
        self.now = (self.kind[k, seg], np.abs(self.amount[k, seg]), self.sign[k, seg], self.speed[k, seg],
                    self.curvature[k, seg], self.run_out[k, seg], self.twist[k, seg])

    def running(self):
        return bool(np.any(self.seg < self.length))

    def advance(self, distance, turn, elapsed):
        """Count this cycle's signed odometric progress (a pause one period, a walk the ``elapsed``
        time since the last cycle, s); move on where a segment is done.
        """
        kind, amount, sign = self.now[:3]
        timed = np.where(kind == WALK, elapsed, self.period)
        self.done += np.where(kind == STRAIGHT, distance, np.where(kind == TURN, turn, timed))
        remaining = amount - sign * self.done
        finished = (remaining <= np.where(kind == WALK, TIME_TOLERANCE, 0.0)) & (self.seg < self.length)
        if finished.any():
            # what the last cycle went past the end counts toward the next segment where the motion
            # goes on (a track's straights and arcs), so the segments' lengths add up to the program's
            overshoot = np.where(finished & self.goes_on[self.k, self.seg], -remaining, 0.0)
            self.seg += finished
            self._select()
            self.done[finished] = self.now[2][finished] * overshoot[finished]
            remaining = np.where(finished, self.now[1] - overshoot, remaining)
        self.remaining = remaining

    def current(self):
        """kind, the odometric amount still to go before the robot must stand still (this
        segment's and the run-out after it), sign, top speed and curvature of every robot,
        what lies ahead (the odometric amount left of this segment and the next one's curvature)
        and the walk command (twist, (K, 3)).
        """
        kind, _, sign, speed, curvature, run_out, twist = self.now
        following = self.following[self.k, self.seg]
        return kind, self.remaining + run_out, sign, speed, curvature, (self.remaining, following), twist


def drive(robots, programs, *, progress=False, **computer_options):
    """Drive ``robots`` (of one world, all of one class) through ``programs`` (one each).

    Parameters
    ----------
    robots : sequence
        Robots of one world; their class names the computer that drives them
        (``type(robot).Computer``).
    programs : sequence of tuple of Segment
        One drive program per robot (see :mod:`odolab.tracks`).
    progress : bool
        Show a progress bar over simulated time.
    **computer_options
        Passed to the computer: a wheeled robot's ``increments_per_rev`` (encoder
        increments per wheel revolution) and ``method`` (the odometry rule), a car's
        ``steering_belief`` and ``gyro``, a quadruped's ``sensors``.

    Returns
    -------
    list of DriveLog
        One per robot, in order (of the computer's ``LOG`` class, if it names one: a
        quadruped's :class:`~odolab.robots.quadruped.JointLog`).
    """
    if len(robots) != len(programs) or not robots:
        raise ValueError(f"need one program per robot, got {len(robots)} robots "
                         f"and {len(programs)} programs")
    world = robots[0].world
    computer = type(robots[0]).Computer(robots, **computer_options)
    table = _Programs(programs, computer.PERIOD)
    time, samples = [], []

    def cycle(t):
        if not table.running():
            return False
        table.advance(*computer.read(), t - time[-1] if time else 0.0)
        computer.command(*table.current())
        time.append(t)
        samples.append(computer.sample())
        return True

    _control_loop(world, computer.PERIOD, max(sum(s.duration() for s in p) for p in programs), progress, cycle)
    arrays = {name: np.array([s[name] for s in samples]) for name in samples[0]}
    log = getattr(computer, "LOG", DriveLog)
    return [log(np.array(time), **{name: a[:, i] for name, a in arrays.items()}) for i in range(len(robots))]


def _control_loop(world, period, duration, progress, cycle):
    """Call ``cycle(t)`` every control ``period`` (s) and step the world, until it returns False.

    ``t`` is the simulated time since the start (s); ``duration`` is how long the programs take
    at full speed (s): a progress bar over simulated time counts to it if ``progress`` (and
    stays full for the approach to the last end); past twice it and 30 s more, the run is
    declared stuck and it raises.
    """
    substeps = max(1, int(round(period / world.dt)))
    limit = 2.0 * duration + 30.0
    total = max(1, math.ceil(duration))
    bar = tqdm(total=total, desc="simulating", unit="sim s", disable=not progress, leave=False)
    t0 = world.time
    while cycle(world.time - t0):
        world.step(substeps)
        bar.update(max(0, min(total, round(world.time - t0)) - bar.n))
        if world.time - t0 > limit:
            raise RuntimeError(f"the programs did not finish within {limit:.0f} s of simulated time")
    bar.close()
