"""What every floor contact shares: gravity, the loads, and Coulomb's friction circle.

A wheel or a paw presses on the floor with a normal load N; the floor's μ at the
contact bounds the horizontal impulse it can pass in one step to μ·N·dt.  Both
contact solvers (:mod:`~odolab.physics.wheels`, :mod:`~odolab.physics.paws`) use
these, so the friction law is written once.
"""
from __future__ import annotations

import numpy as np

GRAVITY = 9.81
"""Standard gravity (m/s²): it presses the wheels and paws onto the floor."""
ROBOT_GROUP = 1
"""Collision group of every robot shape: robots never collide with each other."""


def static_loads(mass, points, g=GRAVITY):
    """Normal loads (N) of three contacts that carry a body at rest.

    Parameters
    ----------
    mass : float
        The body's mass (kg).
    points : array (3, 2)
        The three contact points (m) relative to the centre of mass.
    g : float
        Gravity (m/s²).

    Returns
    -------
    array (3,)
        Loads that balance the weight ``mass·g`` and its moments about both axes.

    >>> static_loads(1.0, [(1, 0), (-1, 1), (-1, -1)], g=4.0).tolist()
    [2.0, 1.0, 1.0]
    """
    pts = np.asarray(points, dtype=float)
    if pts.shape != (3, 2):
        raise ValueError(f"points must be three (x, y) contact points, got shape {pts.shape}")
    a = np.vstack([np.ones(3), pts[:, 0], pts[:, 1]])
    loads = np.linalg.solve(a, [mass * g, 0.0, 0.0])      # ΣN = m·g, Σx·N = 0, Σy·N = 0
    if np.any(loads <= 0):
        raise ValueError(f"the centre of mass lies outside the contact triangle (loads {loads} N)")
    return loads


def friction_force(world, load, xy):
    """The largest friction force μ·N (N) at contacts with loads ``load`` (N) at points ``xy`` (…, 2).

    The floor's roughness (see :class:`~odolab.physics.world.World`) scales each load by a
    fresh random factor 1 + roughness·ξ (ξ standard normal, the factor at least 0).
    """
    if world.roughness > 0.0:
        load = load * np.maximum(1.0 + world.roughness * world.rng.standard_normal(np.shape(load)), 0.0)
    xy = np.asarray(xy, dtype=float)
    mu = world.friction_at(xy.reshape(-1, 2)).reshape(np.shape(load)) if world.patches else world.mu
    return mu * load


def friction_circle(p, limit):
    """Impulses ``p`` (…, 2) scaled back onto the friction circle |p| ≤ ``limit`` (…).

    >>> friction_circle(np.array([[3.0, 4.0], [0.3, 0.4]]), np.array([1.0, 1.0])).tolist()
    [[0.6000000000000001, 0.8], [0.3, 0.4]]
    """
    size = np.hypot(p[..., 0], p[..., 1])
    return p * np.minimum(1.0, limit / np.maximum(size, 1e-300))[..., None]     # p · min(1, limit/|p|)
