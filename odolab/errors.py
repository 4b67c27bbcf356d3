"""What a learner can inject: systematic and non-systematic errors.

*Systematic* errors are differences between a robot's true geometry and the
nominal geometry its computer believes in; they bias every run the same way
and calibration can remove them (the geometries themselves live in
:mod:`odolab.kinematics.geometry`).  *Non-systematic* errors differ from run to
run (floor bumps, slip, measurement noise); calibration cannot remove them, it
can only average over them.  Both are small frozen dataclasses.
"""
from __future__ import annotations

from dataclasses import dataclass

from odolab._validate import Range, bounded
from odolab.kinematics.geometry import CarGeometry, DiffDriveGeometry

_RELATIVE = Range(-0.2, 0.2)


@dataclass(frozen=True)
@bounded(right_wheel_diameter=_RELATIVE, left_wheel_diameter=_RELATIVE, wheel_base=_RELATIVE)
class DiffDriveErrors:
    """Systematic errors as relative deviations: true = nominal × (1 + error).

    ``right_wheel_diameter=0.01`` makes the right wheel 1 % larger than nominal;
    ``wheel_base=-0.0084`` makes the wheel base 0.84 % shorter (the paper's case).
    Each lies in [−0.2, 0.2].
    """

    right_wheel_diameter: float = 0.0
    left_wheel_diameter: float = 0.0
    wheel_base: float = 0.0

    def apply(self, nominal: DiffDriveGeometry) -> DiffDriveGeometry:
        """The true geometry of a robot whose computer believes ``nominal``."""
        return DiffDriveGeometry(
            right_wheel_diameter=nominal.right_wheel_diameter * (1 + self.right_wheel_diameter),
            left_wheel_diameter=nominal.left_wheel_diameter * (1 + self.left_wheel_diameter),
            wheel_base=nominal.wheel_base * (1 + self.wheel_base),
        )


@dataclass(frozen=True)
@bounded(tread=_RELATIVE, right_wheel_diameter=_RELATIVE, left_wheel_diameter=_RELATIVE)
class CarErrors:
    """The car's systematic errors as relative deviations: true = nominal × (1 + error).

    ``tread=0.035`` makes the rear axle's tread 3.5 % wider than nominal (E_b = 1.035);
    each rear wheel's diameter has its own.  Each lies in [−0.2, 0.2].  (The paper's
    own pair, E_b and E_d with the mean diameter kept, is :meth:`CarGeometry.with_errors
    <odolab.kinematics.geometry.CarGeometry.with_errors>`.)
    """

    tread: float = 0.0
    right_wheel_diameter: float = 0.0
    left_wheel_diameter: float = 0.0

    def apply(self, nominal: CarGeometry) -> CarGeometry:
        """The true geometry of a car whose computer believes ``nominal`` (the wheelbase is exact)."""
        return CarGeometry(nominal.wheelbase, nominal.tread * (1 + self.tread),
                           nominal.right_wheel_diameter * (1 + self.right_wheel_diameter),
                           nominal.left_wheel_diameter * (1 + self.left_wheel_diameter))


@dataclass(frozen=True)
@bounded(roughness=Range(0.0, 0.5), mu=Range(0.0, 2.0, low_open=True), texture=Range(0.0, 0.02),
         texture_length=Range(0.005, 1.0, "m"))
class FloorNoise:
    """Non-systematic disturbances from the floor.

    ``roughness`` is the relative standard deviation of each wheel's normal load
    (bumps that unload a wheel for a step), in [0, 0.5]; ``mu`` the floor's
    friction coefficient, in (0, 2]; ``texture`` the relative standard deviation of a
    wheel's effective rolling radius over the floor (dust, seams, unevenness: a fixed
    random field with correlation length ``texture_length`` m, drawn from the seed), in
    [0, 0.02].  The texture makes repeated runs differ: each meets another part of the floor.
    The default 0.003, with :class:`MeasurementNoise`'s defaults, makes each of the line and
    spin tests scatter like the TwinCAT paper's Tables 1–5, within a factor of 2
    (:func:`odolab.experiments.scatter`, notebook 02).
    """

    roughness: float = 0.0
    mu: float = 0.8
    texture: float = 0.003
    texture_length: float = 0.05


@dataclass(frozen=True)
@bounded(ruler_sigma=Range(0.0, 0.01, "m"), ruler_resolution=Range(0.0, 0.01, "m"),
         protractor_sigma=Range(0.0, 0.1, "rad"), protractor_resolution=Range(0.0, 0.1, "rad"))
class MeasurementNoise:
    """How well a person measures the pen drawing on the floor.

    ``ruler_sigma`` (m) is the standard deviation of locating a line end,
    ``ruler_resolution`` (m) the ruler's graduation (0.5 mm in the paper);
    ``protractor_sigma`` (rad) the standard deviation of reading the angle
    between two drawn lines, ``protractor_resolution`` (rad) its graduation.  The defaults
    (0.25 mm per end, 0.5 mm graduation; 0.57°, 0.1° graduation) are chosen with the floor's
    texture so that the tests scatter like the paper's (see :class:`FloorNoise`).
    """

    ruler_sigma: float = 0.00025
    ruler_resolution: float = 0.0005
    protractor_sigma: float = 0.01
    protractor_resolution: float = 0.0017453292519943296


EXACT_MEASUREMENT = MeasurementNoise(0.0, 0.0, 0.0, 0.0)
"""A perfect ruler and protractor: for tests that need the truth itself."""
