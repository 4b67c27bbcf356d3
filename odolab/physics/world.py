"""The physics world: a top-down pymunk space with a floor that has friction.

Seen from above there is no gravity in the plane; gravity only presses wheels
(or paws) onto the floor, and the floor's friction coefficient μ bounds what a
contact can transmit (μ·N).  The world owns

* one :class:`pymunk.Space` stepped with a fixed time step ``dt`` (s),
* the floor: a default μ and rectangular :class:`FloorPatch` regions with their own μ,
* one seeded :class:`numpy.random.Generator` that every noise source draws from,
* its bodies as one :class:`~odolab.physics.bodies.BodyBatch` (read and written in one call),
* the :class:`~odolab.physics.wheels.WheelSolver` that turns wheel/floor contacts
  into friction-limited impulses on the pymunk bodies (and, once a quadruped is
  added, the :class:`~odolab.physics.paws.PawSolver` that does the same for paws).
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
import pymunk

from odolab._validate import check_finite, check_range, check_seed
from odolab.physics.bodies import BodyBatch
from odolab.physics.contacts import FloorTexture
from odolab.physics.wheels import WheelSolver


@dataclass(frozen=True)
class Numerics:
    """How finely the worlds made now are solved: every ``dt`` × ``step``, every contact
    solver's sweeps per step × ``sweeps``.  The defaults are the kit's; :func:`refined`
    makes finer worlds, to check that a result does not depend on them.
    """

    step: float = 1.0
    sweeps: int = 1


_NUMERICS = [Numerics()]


@contextmanager
def refined(step=0.5, sweeps=8):
    """Within this block, worlds step ``step`` × their ``dt`` and solve contacts with ``sweeps`` × the sweeps.

    >>> with refined(step=0.5, sweeps=8):
    ...     world = World(dt=0.01)
    >>> world.dt, world.sweeps, World(dt=0.01).dt, World(dt=0.01).sweeps
    (0.005, 8, 0.01, 1)
    """
    check_range("step", step, 0.0, 1.0, low_open=True)
    if int(sweeps) != sweeps or sweeps < 1:
        raise ValueError(f"sweeps must be a whole number >= 1, got {sweeps!r}")
    _NUMERICS.append(Numerics(float(step), int(sweeps)))
    try:
        yield _NUMERICS[-1]
    finally:
        _NUMERICS.pop()


@dataclass(frozen=True)
class FloorPatch:
    """A rectangle of floor with its own friction coefficient.

    Coordinates in m (world frame); ``mu`` is the Coulomb friction coefficient
    between tyre and floor (dimensionless, 0 < μ ≤ 2).
    """

    x_min: float
    y_min: float
    x_max: float
    y_max: float
    mu: float

    def __post_init__(self):
        """Finite corners with x_min < x_max and y_min < y_max, and μ in (0, 2]."""
        for name in ("x_min", "y_min", "x_max", "y_max"):
            check_finite(name, getattr(self, name))
        check_range("mu", self.mu, 0.0, 2.0, low_open=True)
        if self.x_max <= self.x_min or self.y_max <= self.y_min:
            raise ValueError(
                f"FloorPatch needs x_min < x_max and y_min < y_max, got "
                f"x=[{self.x_min}, {self.x_max}], y=[{self.y_min}, {self.y_max}]"
            )


class World:
    """A top-down pymunk world with a fixed time step and a frictional floor.

    Parameters
    ----------
    dt : float
        Physics time step (s), in (0, 0.02].
    mu : float
        Friction coefficient of the floor outside every patch, in (0, 2].
    patches : sequence of FloorPatch
        Regions of the floor with their own μ; a later patch wins where two overlap.
    roughness : float
        Relative standard deviation of the normal load that floor bumps cause
        (0 = perfectly flat floor, at most 0.5).  Drawn afresh every ``dt`` as given,
        also in a :func:`refined` world that steps more finely (it holds them), so that
        a finer step meets the same bumps.
    texture : float
        Relative standard deviation of the wheels' effective rolling radius over the floor's
        texture (a fixed random field, see :class:`~odolab.physics.contacts.FloorTexture`),
        in [0, 0.02]; 0 = an ideal floor.
    texture_length : float
        Correlation length of the texture (m), in [0.005, 1].
    seed : int
        Seed of the world's single random generator :attr:`rng`.
    sweeps : int
        Sweeps per step of every contact solver, in [1, 64].
    """

    def __init__(self, dt=0.005, mu=0.8, patches=(), roughness=0.0, seed=0, texture=0.0, texture_length=0.05,
                 sweeps=1):
        check_range("dt", dt, 0.0, 0.02, low_open=True)
        check_range("mu", mu, 0.0, 2.0, low_open=True)
        check_range("roughness", roughness, 0.0, 0.5)
        check_range("texture", texture, 0.0, 0.02)
        check_range("texture_length", texture_length, 0.005, 1.0, unit="m")
        check_seed(seed)
        if int(sweeps) != sweeps or not 1 <= sweeps <= 64:
            raise ValueError(f"sweeps must be a whole number in [1, 64], got {sweeps!r}")
        numerics = _NUMERICS[-1]
        self.bump_period = float(dt)
        """How long (s) the floor's bumps last: the ``dt`` asked for, however finely it is stepped."""
        self._bumps = {}
        self.dt = float(dt) * numerics.step
        self.sweeps = int(sweeps) * numerics.sweeps
        """Sweeps per step of every contact solver (× the :func:`refined` block's)."""
        self.mu = float(mu)
        self.patches = tuple(patches)
        for patch in self.patches:
            if not isinstance(patch, FloorPatch):
                raise ValueError(f"patches must hold FloorPatch objects, got {patch!r}")
        self._patch_box = np.array([[p.x_min, p.y_min, p.x_max, p.y_max] for p in self.patches]).reshape(-1, 4)
        self._patch_mu = np.array([p.mu for p in self.patches])
        self.roughness = float(roughness)
        self.rng = np.random.default_rng(seed)
        self.texture = FloorTexture(self.rng, texture, texture_length) if texture > 0 else None
        """The floor's texture (None for an ideal floor)."""
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.time = 0.0
        self.bodies = BodyBatch(self.space)
        self.wheels = WheelSolver(self)
        self.solvers = [self.wheels]
        """Contact solvers stepped in order: each has ``apply(dt)`` before and
        ``integrate(dt)`` after pymunk's step (the wheels', then the paws')."""

    def bumps(self, shape):
        """Standard normal draws of ``shape`` for the floor's bumps, new once every :attr:`bump_period`
        (one set per shape: each contact solver has its own), so they do not depend on the step.
        """
        period = int(np.floor(self.time / self.bump_period + 1e-9))
        held = self._bumps.get(shape)
        if held is None or held[0] != period:
            held = self._bumps[shape] = (period, self.rng.standard_normal(shape))
        return held[1]

    def friction_at(self, xy):
        """Friction coefficient μ of the floor at points ``xy`` (array (n, 2), m)."""
        xy = np.asarray(xy, dtype=float)
        if not self.patches:
            return np.full(xy.shape[0], self.mu)
        x, y = xy[:, :1], xy[:, 1:]
        x_min, y_min, x_max, y_max = self._patch_box.T
        inside = (x >= x_min) & (x <= x_max) & (y >= y_min) & (y <= y_max)        # (n, patches)
        last = (inside * np.arange(1, len(self.patches) + 1)).max(axis=1) - 1        # the last one wins
        return np.where(last >= 0, self._patch_mu[last], self.mu)

    def step(self, n=1):
        """Advance the world by ``n`` fixed steps of :attr:`dt` seconds."""
        for _ in range(n):
            for solver in self.solvers:
                solver.apply(self.dt)
            self.space.step(self.dt)
            for solver in self.solvers:
                solver.integrate(self.dt)
            self.time += self.dt
