"""Leg kinematics of a trot-gait quadruped: the triangle leg model of He & Chen §3.1.

Every leg has three joints, as on the AIBO: the *rotator* swings the leg fore
and aft, the *abductor* swings it out sideways, the *knee* bends the lower leg.
In the leg frame (origin at the rotator, x forward, y outward, z up) and with
all angles zero the leg hangs straight down::

    knee = Ry(q1) Rx(q2) (L3, 0, -L1)               upper leg: length L1, width L3
    paw  = knee + Ry(q1) Rx(q2) Ry(q3) (0, 0, -L2)  lower leg: length L2

where Ry(a) turns a hanging leg *forward* by a and Rx(b) turns it *outward* by b.
A real knee's axis need not be square to the upper leg: a *knee twist* τ turns it
about the upper leg, Ry(q3) → Rz(τ) Ry(q3) Rz(−τ), so a bent knee also moves the
paw sideways.  MBO's 15-parameter model has no such term (τ = 0 there); the
simulated robots can carry one (:class:`~odolab.robots.quadruped.Quadruped`).
The measured joint angles first get the zero corrections of Eq. (1):
A' = A + A_correction.  Right legs are the mirror images of left legs (y → -y).

Legs are numbered ``FL, FR, HL, HR`` (:data:`LEGS`); the trot gait moves the
diagonal pairs (FL, HR) and (FR, HL) together (:data:`PAIRS`).

Everything is vectorised: joint angles of shape (..., 4, 3) give paws of shape
(..., 4, 3), and a leg model given as a parameter array of shape (S, 15) gives
(S, ..., 4, 3), so an evolutionary search evaluates a whole population at once.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from odolab.kinematics.geometry import N_PARAMETERS, LegGeometry

LEGS = ("FL", "FR", "HL", "HR")
"""Leg order of every (..., 4, ...) array: fore-left, fore-right, hind-left, hind-right."""
PAIRS = ((0, 3), (1, 2))
"""The trot gait's diagonal pairs as (fore leg, hind leg): (FL, HR) and (FR, HL)."""
_FORE = np.array([True, True, False, False])
_SIDE = np.array([1.0, -1.0, 1.0, -1.0])          # +1 left, -1 right (mirror in y)




def _per_leg(p):
    """Split parameter rows (..., 15) into per-leg arrays (..., 4): hips, L1, L3, L2, zeros."""
    fore = _FORE
    hx = np.where(fore, p[..., 0:1], p[..., 3:4])
    hy = np.where(fore, p[..., 1:2], p[..., 4:5]) * _SIDE
    hz = np.where(fore, p[..., 2:3], p[..., 5:6])
    l1 = np.where(fore, p[..., 6:7], p[..., 7:8])
    l3 = np.where(fore, p[..., 8:9], p[..., 9:10])
    l2 = np.where(fore, p[..., 10:11], p[..., 11:12])
    return hx, hy, hz, l1, l3, l2, p[..., 12:15]


def paw_positions(geometry, angles):
    """Paw positions in the body frame (m) from joint angles (rad), by the triangle model.

    ``geometry`` is a :class:`LegGeometry` or a parameter array (S, 15) of S models;
    ``angles`` has shape (..., 4, 3) (leg; joint: rotator, abductor, knee).
    Returns (..., 4, 3) for one model and (S, ..., 4, 3) for S models.
    """
    q = np.asarray(angles, dtype=float)
    if q.shape[-2:] != (4, 3):
        raise ValueError(f"angles must have shape (..., 4, 3), got {q.shape}")
    if isinstance(geometry, LegGeometry):
        return forward_kinematics(geometry.to_vector(), q)
    rows = np.asarray(geometry, dtype=float)
    if rows.ndim != 2 or rows.shape[1] != N_PARAMETERS:
        raise ValueError(f"geometry must be a LegGeometry or an array (S, {N_PARAMETERS}), "
                         f"got shape {rows.shape}")
    return forward_kinematics(rows.reshape(rows.shape[:1] + (1,) * (q.ndim - 2) + rows.shape[1:]), q)


def forward_kinematics(rows, angles, knee_twist=0.0):
    """Paws (..., 4, 3) in m from parameter rows (..., 15) and angles (..., 4, 3) in rad.

    The leading dimensions broadcast against each other: rows (R, 15) with
    angles (R, 4, 3) pair robot r with its own legs.  The sines and cosines of
    the readings are taken once and combined with the zero corrections by the
    angle-sum identities, so many models cost little more than one.
    ``knee_twist`` τ (rad, broadcast against (..., 4)) turns the knee's axis
    about the upper leg; the triangle model itself has τ = 0.
    """
    return np.stack(paw_coordinates(rows, angles, knee_twist), axis=-1)


def paw_coordinates(rows, angles, knee_twist=0.0):
    """:func:`forward_kinematics` as three arrays x, y, z (..., 4), without stacking them."""
    hx, hy, hz, l1, l3, l2, zero = _per_leg(_floats(rows))
    q = _floats(angles)
    cq, sq = np.cos(q), np.sin(q)
    cz, sz = np.cos(zero), np.sin(zero)
    cos_sin = []
    for j in range(3):                            # joint by joint, on contiguous (..., 4) arrays
        c, s = np.ascontiguousarray(cq[..., j]), np.ascontiguousarray(sq[..., j])
        czj, szj = cz[..., j:j + 1], sz[..., j:j + 1]
        cos_sin += [c * czj - s * szj, s * czj + c * szj]   # cos, sin of (A + A_correction), Eq. (1)
    x, y, z = _chain(*cos_sin, l1, l3, l2, knee_twist)
    return hx + x, hy + y * _SIDE.astype(y.dtype), hz + z


def _floats(a):
    """``a`` as a float array, keeping float32 (a search may trade precision for speed)."""
    a = np.asarray(a)
    return a if a.dtype in (np.float32, np.float64) else a.astype(float)


def leg_frame_paw(q1, q2, q3, l1, l3, l2):
    """Paw (x, y, z) in one leg's own frame (m) for joint angles q1, q2, q3 (rad)."""
    return _chain(np.cos(q1), np.sin(q1), np.cos(q2), np.sin(q2), np.cos(q3), np.sin(q3), l1, l3, l2)


def _chain(c1, s1, c2, s2, c3, s3, l1, l3, l2, knee_twist=0.0):
    """The triangle model's chain of rotations, from the joints' cosines and sines."""
    if np.all(np.equal(knee_twist, 0.0)):          # the triangle model: MBO's search runs this branch
        vx = l3 + l2 * s3                         # knee-to-paw plus width, before q2, q1
        vz = -l1 - l2 * c3
        y, zr = -s2 * vz, c2 * vz                 # Rx(q2)
    else:
        vx = l3 + l2 * s3 * np.cos(knee_twist)    # Rz(τ)·(L2 sin q3, 0, −L2 cos q3) + width
        vy = l2 * s3 * np.sin(knee_twist)
        vz = -l1 - l2 * c3
        y, zr = c2 * vy - s2 * vz, s2 * vy + c2 * vz   # Rx(q2)
    return c1 * vx - s1 * zr, y, s1 * vx + c1 * zr   # Ry(q1)


def joint_angles(geometry, paws):
    """Inverse kinematics: joint angles (rad) that put the paws at ``paws`` (m, body frame).

    ``geometry`` is one :class:`LegGeometry`; ``paws`` has shape (..., 4, 3).
    The knee takes the branch with the lower leg swung forward of the upper leg's
    line (q3 ≥ atan(L3/L1)).  A paw out of reach raises ValueError.
    """
    hx, hy, hz, l1, l3, l2, zero = _leg_arrays(geometry)
    p = np.asarray(paws, dtype=float)
    x, y, z = p[..., 0] - hx, (p[..., 1] - hy) * _SIDE, p[..., 2] - hz
    reach2 = x * x + y * y + z * z
    r = np.hypot(l1, l3)
    cos_arg = (reach2 - l1 * l1 - l2 * l2 - l3 * l3) / (2 * l2 * r)
    if np.any(np.abs(cos_arg) > 1.0):
        raise ValueError(f"paw target out of the leg's reach (|p - hip| must be within "
                         f"[{np.min(np.abs(r - l2)):.4f}, {np.max(r + l2):.4f}] m)")
    # L3·sin q3 + L1·cos q3 = r·cos(q3 − φ): take the root with the lower leg swung forward
    q3 = np.arctan2(l3, l1) + np.arccos(cos_arg)
    vx = l3 + l2 * np.sin(q3)
    vz = -l1 - l2 * np.cos(q3)
    q2 = np.arcsin(np.clip(-y / vz, -1.0, 1.0))
    zr = np.cos(q2) * vz
    q1 = np.arctan2(z, x) - np.arctan2(zr, vx)
    q1 = (q1 + np.pi) % (2 * np.pi) - np.pi          # in [−π, π), in the readings' own precision
    return np.stack([q1, q2, q3], axis=-1) - np.asarray(geometry.zero)


@lru_cache(maxsize=64)
def _leg_arrays(geometry):
    """:func:`_per_leg` of one geometry, kept (a walking engine asks for it every step)."""
    return tuple(a[0] for a in _per_leg(geometry.to_vector()[None]))


def support_pair(paws):
    """Which diagonal pair carries the robot (He & Chen §4): 0 for (FL, HR), 1 for (FR, HL).

    ``paws`` (..., 4, 3) in the body frame.  The plane through the paws of FR,
    HL and HR is evaluated under FL: if FL's paw lies below that plane, FL and its
    diagonal partner HR are the support legs, otherwise FR and HL.
    """
    p = np.asarray(paws, dtype=float)
    return support_pair_of(p[..., 0], p[..., 1], p[..., 2])


def support_pair_of(x, y, z):
    """:func:`support_pair` from paw coordinate arrays x, y, z (..., 4)."""
    ax, ay, az = x[..., 1], y[..., 1], z[..., 1]
    ux, uy, uz = x[..., 2] - ax, y[..., 2] - ay, z[..., 2] - az
    vx, vy, vz = x[..., 3] - ax, y[..., 3] - ay, z[..., 3] - az
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx      # normal of the plane
    height = (x[..., 0] - ax) * nx + (y[..., 0] - ay) * ny + (z[..., 0] - az) * nz
    return np.where(height * np.sign(nz) < 0.0, 0, 1)   # below the plane (normal turned up)


def support_paws(x, y, z):
    """The support pair's paws from paw coordinate arrays x, y, z (..., 4): the fore and the hind
    support paw's (x, y) (..., each), and the pair (..., 0 for (FL, HR), 1 for (FR, HL)).
    """
    pair = support_pair_of(x, y, z)
    first = pair == 0                                 # (FL, HR) carries, else (FR, HL)
    fore = (np.where(first, x[..., 0], x[..., 1]), np.where(first, y[..., 0], y[..., 1]))
    hind = (np.where(first, x[..., 3], x[..., 2]), np.where(first, y[..., 3], y[..., 2]))
    return fore, hind, pair


def stance_increments(fore, hind):
    """§4's rules for the trunk's move between consecutive readings of two support paws.

    ``fore`` and ``hind`` are the support paws' (x, y) arrays (..., N) in the body
    frame (m).  The trunk moves by the paws' mean move backwards, and turns by the
    angle from l = P_f(t−1) − P_h(t−1) to c = P_f(t) − P_h(t), taken the other way
    (planted paws seem to turn against the body).  Returns dx, dy (m), dθ (rad) and the
    change of the paws' distance (m), each (..., N − 1).
    """
    (fx, fy), (hx, hy) = fore, hind
    dx = ((fx[..., :-1] - fx[..., 1:]) + (hx[..., :-1] - hx[..., 1:])) / 2
    dy = ((fy[..., :-1] - fy[..., 1:]) + (hy[..., :-1] - hy[..., 1:])) / 2
    lx, ly = fx[..., :-1] - hx[..., :-1], fy[..., :-1] - hy[..., :-1]     # l = P_f(t-1) - P_h(t-1)
    cx, cy = fx[..., 1:] - hx[..., 1:], fy[..., 1:] - hy[..., 1:]         # c = P_f(t) - P_h(t)
    rot = np.arctan2(cx * ly - cy * lx, cx * lx + cy * ly)               # angle from c back to l
    stretch = np.hypot(cx, cy) - np.hypot(lx, ly)
    return dx, dy, rot, stretch
