"""Every body of a space read, and its velocity written back, in one :mod:`pymunk.batch` call.

Reading a pymunk body's properties one at a time from Python costs far more than
Chipmunk's own step, so the solvers never do: they read all bodies as one array
(rows in the order the bodies were added to the space) and write all velocities back.
"""
from __future__ import annotations

import numpy as np
import pymunk.batch as pb

_F = pb.BodyFields
_READ = _F.POSITION | _F.ANGLE | _F.VELOCITY | _F.ANGULAR_VELOCITY
_WRITE = _F.VELOCITY | _F.ANGULAR_VELOCITY
COLUMNS = ("angle", "x", "y", "vx", "vy", "omega")
"""The columns of :meth:`BodyBatch.read`: rad, m, m, m/s, m/s, rad/s."""


def batch_order(space):
    """{body id: row} of the records :mod:`pymunk.batch` reads and writes for ``space``."""
    ids = pb.Buffer()
    pb.get_space_bodies(space, _F.BODY_ID, ids)
    return {bid: i for i, bid in enumerate(memoryview(ids.int_buf()).cast("P"))}


class BodyBatch:
    """One space's bodies as arrays: :meth:`read` their states, :meth:`write` their velocities."""

    def __init__(self, space):
        self.space = space
        self._read_buf, self._write_buf = pb.Buffer(), pb.Buffer()

    def read(self):
        """States (n, 6) of every body, columns :data:`COLUMNS`.

        The array is a view of a buffer the next read overwrites: copy what must be kept.
        """
        self._read_buf.clear()
        pb.get_space_bodies(self.space, _READ, self._read_buf)
        return np.frombuffer(self._read_buf.float_buf(), dtype=np.float64).reshape(-1, 6)

    def write(self, velocities):
        """Set every body's (vx, vy, ω) from an array (n, 3) in the order of :meth:`read`."""
        self._write_buf.set_float_buf(np.ascontiguousarray(velocities, dtype=np.float64).ravel())
        pb.set_space_bodies(self.space, _WRITE, self._write_buf)
