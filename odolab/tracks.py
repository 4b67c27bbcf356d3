"""Drive programs: the paths a test drives, as sequences of segments.

A program is a tuple of :class:`Segment`: drive straight (or along an arc) a
distance, turn in place an angle, or pause.  Like TwinCAT's ``MC_MoveRelative``,
each segment is measured by the robot's own odometry (see :mod:`odolab.drive`,
the loop that runs them): the robot stops when *its encoders* say it has gone
1 m (or turned 1080°), whatever the wheels really did.  A legged robot's walk is
timed instead: a ``"walk"`` segment holds a walk command (a body twist) for a
duration, as the quadruped paper's instructions {C(x, y, θ), T} do.

A new track is a function here that returns segments; the drive loop already
knows every kind.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from odolab._validate import Range, check_range

STRAIGHT, TURN, PAUSE, WALK = 0, 1, 2, 3
"""The segment kinds, as the drive loop's tables hold them."""
KINDS = {"straight": STRAIGHT, "turn": TURN, "pause": PAUSE, "walk": WALK}
TIMED = ("pause", "walk")
"""The kinds whose ``amount`` is a duration (s), not an odometric distance or angle."""


@dataclass(frozen=True)
class Segment:
    """One move of a program.

    ``kind`` is ``"straight"`` (``amount`` in m of path, negative backwards,
    ``speed`` in m/s, and ``curvature`` in 1/m, positive to the left, for an
    arc), ``"turn"`` (in place, ``amount`` in rad, positive counter-clockwise,
    ``speed`` in rad/s), ``"pause"`` (``amount`` in s) or ``"walk"`` (``amount``
    in s, ``twist`` the walk command: forward and sideways speed in m/s and turn
    rate in rad/s, in the robot's frame).
    """

    kind: str
    amount: float
    speed: float = 0.0
    curvature: float = 0.0
    twist: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        """A known kind and an amount in range (a pause's or a walk's in s, ≥ 0); a twist of three numbers."""
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {tuple(KINDS)}, got {self.kind!r}")
        check_range("amount", self.amount, -1e4, 1e4)
        if self.kind in TIMED:
            check_range("amount", self.amount, 0.0, 1e4, unit="s")
        else:
            check_range("speed", self.speed, 0.0, 10.0, low_open=True)
        check_range("curvature", self.curvature, -100.0, 100.0, unit="1/m")
        twist = tuple(float(c) for c in np.ravel(self.twist))
        if len(twist) != 3:
            raise ValueError(f"twist must be (vx m/s, vy m/s, omega rad/s), got {self.twist!r}")
        for name, value in zip(("twist vx", "twist vy", "twist omega"), twist, strict=True):
            check_range(name, value, -10.0, 10.0, unit="m/s or rad/s")
        object.__setattr__(self, "twist", twist)

    def duration(self):
        """Rough duration at full speed (s), for time limits and progress bars."""
        return self.amount if self.kind in TIMED else abs(self.amount) / self.speed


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


STADIUM = {"straight": Range(0.0, 50.0, "m"), "radius": Range(0.2, 50.0, "m"), "speed": Range(0.05, 5.0, "m/s")}
"""The stadium track's settings, declared once: what :func:`stadium`, the track protocol
(:func:`~odolab.experiments.track.track_protocol`) and ``odolab track`` accept (m, m/s)."""


def stadium(straight=1.5, radius=0.75, direction="ccw", speed=1.0):
    """The test track shaped like a 400 m running track, for the car-like robot.

    Two straights of ``straight`` m joined by two semicircles of ``radius`` m
    (about the rear axle midpoint), driven ``"ccw"`` (left turns) or ``"cw"``
    at ``speed`` m/s, once round.  The paper starts CCW runs heading 0 and CW
    runs heading π (Eqs. 3–4); the start pose is the experiment's business.
    """
    for name, value in (("straight", straight), ("radius", radius), ("speed", speed)):
        STADIUM[name].check(name, value)
    if direction not in ("cw", "ccw"):
        raise ValueError(f"direction must be 'cw' or 'ccw', got {direction!r}")
    curvature = (1.0 if direction == "ccw" else -1.0) / radius
    half = (Segment("straight", max(straight, 1e-9), speed),
            Segment("straight", np.pi * radius, speed, curvature))
    return half * 2 + (SETTLE,)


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
