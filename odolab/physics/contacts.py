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
    random factor 1 + roughness·ξ (ξ standard normal, the factor at least 0), drawn afresh
    every bump period (:meth:`~odolab.physics.world.World.bumps`).
    """
    if world.roughness > 0.0:
        load = load * np.maximum(1.0 + world.roughness * world.bumps(np.shape(load)), 0.0)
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


class FloorTexture:
    """A floor's texture: where a wheel rolls, it covers a little more or less ground per turn.

    Dust, seams, carpet pile and the floor's own unevenness make a wheel's effective rolling
    radius vary along its path: r_eff = r (1 + ε(x, y)).  ε is a Gaussian random field with
    standard deviation ``sigma`` and correlation length ``length`` (m), the sum of ``modes``
    plane waves of random direction and phase (wave numbers around 2π/``length``), drawn once
    from the world's generator: the floor is fixed, and robots that take other routes, or start
    a little elsewhere, meet other parts of it.

    >>> import numpy as np
    >>> texture = FloorTexture(np.random.default_rng(0), sigma=0.002, length=0.05)
    >>> values = texture.at(np.random.default_rng(1).uniform(0, 20, (20000, 2)))
    >>> bool(abs(values.std() - 0.002) < 2e-4), bool(abs(values.mean()) < 1e-4)
    (True, True)
    """

    def __init__(self, rng, sigma, length, modes=32):
        self.sigma, self.length = float(sigma), float(length)
        angle = rng.uniform(0.0, 2 * np.pi, modes)
        k = 2 * np.pi / self.length * rng.uniform(0.5, 1.5, modes)
        self._k = np.stack([k * np.cos(angle), k * np.sin(angle)])       # (2, modes) 1/m
        self._phase = rng.uniform(0.0, 2 * np.pi, modes)
        self._amplitude = self.sigma * np.sqrt(2.0 / modes)

    def at(self, xy):
        """ε at points (..., 2) (m): the relative change of a wheel's rolling radius there."""
        xy = np.asarray(xy, dtype=float)
        return self._amplitude * np.cos(xy @ self._k + self._phase).sum(axis=-1)   # σ √(2/M) Σ cos(k·p + φ)
