"""Joint servos and paw/floor contacts of every quadruped of a world, solved at once.

Each step, for every quadruped (see :mod:`odolab.robots.quadruped`):

1. the joints' targets are the next set point of the frame the robots' computer sent
   (:meth:`PawSolver.follow`; held once the frame is used up);
2. each joint's servo moves toward its target at a rate ``gain·error``, capped at
   the servo's top speed (both scaled by the servo's ``wear``), integrated exactly over
   the step (:func:`servo_rate`);
3. the paws that touch the floor (the lower diagonal pair, plus any paw within the
   build's ``contact_tolerance`` of it, so all four when standing) share the weight: the
   support pair fully, a paw above them less the higher it is (none at the tolerance),
   so a paw takes its load as it comes down, not all at once in one step;
4. for every paw on the floor, the solver finds the horizontal impulse that would
   keep the paw still on the floor while the leg moves it relative to the trunk.
   That impulse pushes the trunk and is bounded twice: by friction (μ·N·dt:
   beyond it the paw **slips**) and by what the leg's servos can push
   (``servo_force``·dt: beyond it the leg **yields** and its joints lag).

Projected Jacobi with mass splitting over the paws (as :mod:`odolab.physics.wheels`
solves wheels), vectorised over every paw of every quadruped.  Vectors are 2D
(x, y) arrays here: a paw's offset r from the trunk's centre and its impulse p.
"""
from __future__ import annotations

import numpy as np

from odolab.kinematics.legs import forward_kinematics, support_pair
from odolab.physics.bodies import batch_order
from odolab.physics.contacts import GRAVITY, friction_circle, friction_force

_ITERATIONS = 3
"""Jacobi sweeps per step."""
_EPS = 1e-6
"""Finite-difference step of the legs' Jacobian (rad)."""
_NUDGES = np.vstack([np.zeros(3), np.eye(3) * _EPS])
"""The joints as they are, then each moved by :data:`_EPS` rad (:meth:`PawSolver._paws_and_jacobian`)."""


class Joints:
    """The joints of every quadruped of a world, as their computer sees them.

    :attr:`q` and :attr:`q_dot` (R, 4, 3) are the joints' angles (rad) and rates (rad/s);
    :meth:`follow` takes the computer's frame of set points, one per coming step, and
    :meth:`next_targets` hands out the next one (the last is held once the frame is used up).
    The physical :class:`PawSolver` and the ideal twins' joints
    (:mod:`odolab.robots.ideal`) are both.
    """

    def __init__(self):
        self.robots = []
        self.q = np.zeros((0, 4, 3))
        self.q_dot = np.zeros((0, 4, 3))
        self.targets = np.zeros((0, 4, 3))
        """The joints' current targets (R, 4, 3) in rad: what each servo moves toward."""
        self._frame = []

    def add(self, robot, stance):
        """Register ``robot`` standing with joint angles ``stance`` (4, 3) in rad, its targets; return its index."""
        self.robots.append(robot)
        q0 = np.asarray(stance, dtype=float).reshape(1, 4, 3)
        self.q = np.concatenate([self.q, q0])
        self.targets = np.concatenate([self.targets, q0])
        self.q_dot = np.concatenate([self.q_dot, np.zeros((1, 4, 3))])
        return len(self.robots) - 1

    def follow(self, frame):
        """Take a frame of joint set points (n, R, 4, 3) in rad: one for each of the next n steps."""
        frame = np.asarray(frame, dtype=float)
        if frame.ndim != 4 or frame.shape[1:] != self.targets.shape:
            raise ValueError(f"frame must be (steps, {len(self.robots)}, 4, 3) joint targets, got shape {frame.shape}")
        self._frame = list(frame)

    def next_targets(self):
        """The joint targets (R, 4, 3) of the coming step: the frame's next set point, or the last one held."""
        if self._frame:
            self.targets = self._frame.pop(0)
        return self.targets


class PawSolver(Joints):
    """Joint servos and paw/floor contacts of every quadruped in one world."""

    def __init__(self, world):
        super().__init__()
        self.world = world
        self.contact = np.zeros((0, 4), dtype=bool)
        self.share = np.zeros((0, 4))
        """Each paw's weight in the load sharing (R, 4): 1 at the support pair's height, 0 at the tolerance above."""
        self.slip = np.zeros((0, 4))
        self._warm = np.zeros((0, 4, 2))
        self._dirty = False

    @classmethod
    def of(cls, world):
        """The world's leg solver, created and registered on first use."""
        for solver in world.solvers:
            if isinstance(solver, cls):
                return solver
        solver = cls(world)
        world.solvers.append(solver)
        return solver

    def add(self, robot, stance):
        """Register ``robot`` standing with joint angles ``stance`` (4, 3) in rad, its targets; return its index."""
        index = super().add(robot, stance)
        self.contact = np.concatenate([self.contact, np.ones((1, 4), dtype=bool)])
        self.share = np.concatenate([self.share, np.ones((1, 4))])
        self.slip = np.concatenate([self.slip, np.zeros((1, 4))])
        self._warm = np.concatenate([self._warm, np.zeros((1, 4, 2))])
        self._dirty = True
        return index

    def body_index(self, body):
        """Row of ``body`` in :meth:`body_states`."""
        return batch_order(self.world.space)[body.id]

    def body_states(self, rows):
        """States (len(rows), 6) of the bodies ``rows``: angle, x, y, vx, vy, ω."""
        return self.world.bodies.read()[rows]

    def _build(self):
        """Map trunks to batch records and freeze the per-robot constants."""
        order = batch_order(self.world.space)
        self._body = np.array([order[r.trunk.id] for r in self.robots], dtype=np.intp)
        self._n_bodies = len(order)
        self._rows = np.array([r.legs.to_vector() for r in self.robots])
        self._twist = np.array([[r.knee_twist] for r in self.robots])
        b = [r.build for r in self.robots]
        wear = np.array([r.wear for r in self.robots])
        self._gain = (np.array([x.servo_gain for x in b]) * wear)[:, None, None]
        self._rate = (np.array([x.servo_rate for x in b]) * wear)[:, None, None]
        self._force = np.array([x.servo_force for x in b])[:, None]
        self._tolerance = np.array([x.contact_tolerance for x in b])[:, None]
        self._weight = np.array([x.mass for x in b]) * GRAVITY
        self._inv_mass = 1.0 / np.array([r.trunk.mass for r in self.robots])
        self._inv_moment = 1.0 / np.array([r.trunk.moment for r in self.robots])
        self._dirty = False

    def apply(self, dt):
        """Servo commands, contacts and the trunk impulses of one step."""
        if not self.robots:
            return
        if self._dirty:
            self._build()
        targets = self.next_targets()
        rec = self.world.bodies.read().copy()
        q_dot = servo_rate(targets - self.q, self._gain, self._rate, dt)
        paws, jac = self._paws_and_jacobian()
        u_cmd = np.einsum("rlij,rlj->rli", jac, q_dot)                  # body frame, m/s
        self.contact = self._contacts(paws)
        body = rec[self._body]
        c, s = np.cos(body[:, 0])[:, None], np.sin(body[:, 0])[:, None]
        r = _rotate(paws[..., :2], c, s)
        u_world = _rotate(u_cmd, c, s)
        vel, om, yielded = self._solve(body, r, u_world, dt)
        u_actual = np.where(yielded[..., None], -(vel[:, None] + _cross(om, r)), u_world)
        du = _rotate(u_actual - u_world, c, -s)                          # back to body frame
        self.q_dot = q_dot + np.where(self.contact[..., None], _solve_rows(jac, du), 0.0)
        rec[self._body, 3:5], rec[self._body, 5] = vel, om
        self.world.bodies.write(rec[:, 3:6])

    def integrate(self, dt):
        """Move the joints by one step of their rates."""
        self.q = self.q + self.q_dot * dt

    def _paws_and_jacobian(self):
        """The paws (R, 4, 3) at the current angles and d(paw x, y)/d(joint angles) of every leg,
        (R, 4, 2, 3), by forward differences: the four leg poses in one evaluation.
        """
        poses = forward_kinematics(self._rows, self.q + _NUDGES[:, None, None, :], self._twist)   # (4, R, 4, 3)
        paws = poses[0]
        return paws, np.moveaxis((poses[1:, ..., :2] - paws[..., :2]) / _EPS, 0, -1)

    def _contacts(self, paws):
        """Paws on the floor: the support pair and any paw within the tolerance above it (sets :attr:`share`)."""
        pair = support_pair(paws)
        legs = np.where(pair[:, None] == 0, [0, 3], [1, 2])
        z_support = np.take_along_axis(paws[..., 2], legs, axis=1).mean(axis=1, keepdims=True)
        self.share = np.clip(1.0 - (paws[..., 2] - z_support) / self._tolerance, 0.0, 1.0)   # 1 → 0 over it
        return self.share > 0.0

    def _solve(self, body, r, u_world, dt):
        """Projected Jacobi over the paws on the floor, each paw seeing its share of the trunk
        (mass splitting); returns trunk velocities and yield flags.
        """
        world = self.world
        n_contact = self.contact.sum(axis=1, keepdims=True)
        load = self._weight[:, None] * self.share / self.share.sum(axis=1, keepdims=True)   # N = m·g·share/Σshare
        friction = friction_force(world, load, body[:, None, 1:3] + r)           # μ·N at each paw
        limit = np.minimum(friction, self._force) * dt * self.contact
        im, ii = self._inv_mass[:, None] * n_contact, self._inv_moment[:, None] * n_contact  # mass splitting
        kxx = im + ii * r[..., 1] ** 2                 # K = n/m·I₂ + n/I·(r⊥ r⊥ᵀ), r⊥ = (−r_y, r_x)
        kyy = im + ii * r[..., 0] ** 2
        kxy = -ii * r[..., 0] * r[..., 1]
        det = kxx * kyy - kxy * kxy
        vel, om = body[:, 3:5].copy(), body[:, 5].copy()
        impulse = friction_circle(self._warm * self.contact[..., None], limit)
        vel, om = _push(vel, om, r, impulse, self._inv_mass, self._inv_moment)
        for _ in range(_ITERATIONS * world.sweeps):
            g = vel[:, None] + _cross(om, r) + u_world   # paw speed over the floor: v + ω×r + u_leg
            gx, gy = g[..., 0], g[..., 1]
            dp = -_pair(kyy * gx - kxy * gy, kxx * gy - kxy * gx) / det[..., None]  # −K⁻¹ g
            new = friction_circle(impulse + dp, limit)
            vel, om = _push(vel, om, r, new - impulse, self._inv_mass, self._inv_moment)
            impulse = new
        self._warm = impulse
        saturated = np.hypot(impulse[..., 0], impulse[..., 1]) >= limit * (1 - 1e-9)
        yielded = self.contact & saturated & (self._force < friction)
        ground = vel[:, None] + _cross(om, r) + u_world
        self.slip = np.where(self.contact & ~yielded, np.hypot(ground[..., 0], ground[..., 1]), 0.0)
        return vel, om, yielded


def servo_rate(error, gain, rate, dt):
    """Mean rate (rad/s) over a step of ``dt`` s of servos ``error`` (rad) from a target held for
    the step, each moving at ``gain``·error (1/s) capped at ``rate`` (rad/s): the exact solution of
    ė = −min(gain·|e|, rate)·sign(e), so a step of 4 ms moves a joint as four of 1 ms do.

    >>> round(float(servo_rate(np.array(1.0), 50.0, 7.0, 0.004)), 9)   # at the cap all step: 7 rad/s
    7.0
    >>> round(float(servo_rate(np.array(0.01), 50.0, 7.0, 0.004) / 0.01), 4)   # (1 − e^(−0.2))/0.004 s
    45.3173
    """
    a = np.abs(error)
    capped = np.clip((a - rate / gain) / rate, 0.0, dt)              # s at the cap, until |e| = rate/gain
    left = (a - rate * capped) * np.exp(-gain * (dt - capped))       # then |e|·exp(−gain·t)
    return np.sign(error) * (a - left) / dt


def _pair(x, y):
    """2D vectors (..., 2) from their components: ``np.stack([x, y], axis=-1)``, in a third of its time."""
    out = np.empty(np.broadcast_shapes(np.shape(x), np.shape(y)) + (2,))
    out[..., 0], out[..., 1] = x, y
    return out


def _rotate(v, c, s):
    """Rotate 2D vectors (..., 2) by the angle whose cos and sin are c, s (broadcast)."""
    return _pair(c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1])


def _cross(om, r):
    """ω × r for a rate ω (R,) and offsets r (R, ..., 2)."""
    om = om.reshape(om.shape + (1,) * (r.ndim - 2))
    return _pair(-om * r[..., 1], om * r[..., 0])


def _push(vel, om, r, p, inv_mass, inv_moment):
    """Apply the impulses p (R, 4, 2) of every paw at offsets r (R, 4, 2) to trunk velocities."""
    return (vel + p.sum(axis=1) * inv_mass[:, None],                                  # Δv = Σp / m
            om + (r[..., 0] * p[..., 1] - r[..., 1] * p[..., 0]).sum(axis=1) * inv_moment)  # Δω = Σ r×p / I


def _solve_rows(jac, du):
    """Smallest joint-rate change (R, 4, 3) with jac · Δq̇ = du: the pseudo-inverse of each 2×3 Jacobian."""
    jjt = np.einsum("rlij,rlkj->rlik", jac, jac)
    return np.einsum("rlji,rlj->rli", jac, np.linalg.solve(jjt, du[..., None])[..., 0])
