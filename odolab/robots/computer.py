"""A robot's onboard computer: the one interface the drive loop talks to.

The computer is the part of a robot that knows only what a real robot's computer
knows: its encoders' counts, its other sensors, and the *nominal* geometry.
:func:`odolab.drive.drive` runs every robot through the same segment loop, once
per control cycle (:data:`CONTROL_PERIOD`):

1. :meth:`Computer.read` reads the sensors and updates the odometry; it returns
   how far each robot went this cycle *by its own odometry*: the distance along
   its path (m) and its turn (rad), signed;
2. the loop ends segments whose odometric amount is done (like TwinCAT's
   ``MC_MoveRelative``: the robot stops when its encoders say so);
3. :meth:`Computer.command` sets the actuators for the current segment;
4. :meth:`Computer.sample` returns what is logged this cycle.

Every robot class names its computer (``Robot.Computer``), and the ideal
kinematic twins of :mod:`odolab.robots.ideal` are driven by the very same
computers: the twin replaces the physics, never the controller.
"""
from __future__ import annotations

import numpy as np

from odolab.kinematics import odometry
from odolab.kinematics.geometry import scale_factor
from odolab.sensors import Encoders

CONTROL_PERIOD = 0.01
"""The robot computer's cycle time (s): the TwinCAT paper's 10 ms."""


class Computer:
    """The onboard computers of several wheeled robots of one world, vectorised over robots.

    The base class reads two encoders per robot (right, left) and dead-reckons
    with each robot's nominal drive axle (:attr:`nominal_axle`, a
    :class:`~odolab.kinematics.geometry.DiffDriveGeometry`); a subclass adds
    :meth:`command` and whatever it logs beyond counts, odometry and the true pose.

    Parameters
    ----------
    robots : sequence
        Robots of one world with ``wheels`` (indices of their right and left drive
        wheels in ``world.wheels``), ``nominal_axle`` and ``chassis``.
    increments_per_rev : int
        Encoder increments per wheel revolution.
    method : str
        The odometry update rule (see :mod:`odolab.kinematics.odometry`).
    """

    PERIOD = CONTROL_PERIOD
    """The computer's cycle (s): the drive loop calls it once per period."""

    def __init__(self, robots, increments_per_rev, method="midpoint"):
        self.robots = robots
        world = robots[0].world
        self.solver = world.wheels
        self.wheels = np.array([r.wheels for r in robots], dtype=np.intp)       # (K, 2)
        self.encoders = Encoders(self.solver, self.wheels.ravel(), increments_per_rev, world.rng)
        axles = [r.nominal_axle for r in robots]
        diameters = np.array([[a.right_wheel_diameter, a.left_wheel_diameter] for a in axles])
        self.radius = diameters / 2                                            # (K, 2) m
        self.sf = scale_factor(diameters, increments_per_rev)                  # Eq. (14), m/increment
        self.base = np.array([a.wheel_base for a in axles])                    # (K,) m
        self.method = method
        self.pose = np.zeros((len(robots), 3))
        self.rows = [self.solver.body_index(r.chassis) for r in robots]
        self.last = self.counts()

    def counts(self):
        """Encoder counts (K, 2): right, left."""
        return self.encoders.counts().reshape(-1, 2)

    def read(self):
        """Read the encoders and update odometry; return δx (m) and δθ (rad) of this cycle (K,)."""
        counts = self.counts()
        delta = (counts - self.last) * self.sf                                 # wheel travel (m)
        self.last = counts
        dx, dth = odometry.increments(delta[:, 0], delta[:, 1], self.base)    # Eqs. (5)–(6)
        self.pose = odometry.advance(self.pose, dx, dth, self.method)
        return dx, dth

    def command(self, kind, remaining, sign, top, curvature, ahead, twist):
        """Set the actuators for the current segments (arrays (K,)).

        ``kind`` is :data:`~odolab.tracks.STRAIGHT`, ``TURN`` or ``PAUSE``;
        ``remaining`` the odometric amount still to go before the robot stands still
        (m or rad, ≥ 0 until done), ``sign`` its direction (±1), ``top`` its speed
        (m/s or rad/s) and ``curvature`` (1/m, positive to the left); ``ahead`` is
        (this segment's odometric amount left, the next segment's curvature), for a
        computer that steers into the next segment before it begins; ``twist`` (K, 3) is a
        ``"walk"`` segment's walk command (a wheeled robot has none).
        """
        raise NotImplementedError

    def sample(self):
        """What the log keeps this cycle: {channel: array (K, ...)}."""
        return {"counts": self.last, "odometry": self.pose}

    def body_states(self):
        """True states (K, 6) of the robots' chassis: angle, x, y, vx, vy, ω."""
        return self.solver.body_states(self.rows)

    def reference_pose(self, offset, rec=None):
        """True poses (K, 3) of the point ``offset`` (K,) m ahead of each chassis's centre of
        mass (where the robot's logs put it), from the chassis states ``rec`` if given.
        """
        rec = self.body_states() if rec is None else rec
        ang = rec[:, 0]
        return np.array([rec[:, 1] + offset * np.cos(ang), rec[:, 2] + offset * np.sin(ang), ang]).T
