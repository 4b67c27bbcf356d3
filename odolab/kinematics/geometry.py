"""Every robot's geometry, in one place: what a robot is (true) or is believed to be (nominal).

* :class:`DiffDriveGeometry`: two driven wheels on one axle (the TwinCAT robot);
* :class:`CarGeometry`: a car-like robot, whose rear axle *is* a differential drive
  (:attr:`CarGeometry.rear_axle`) with the front axle steering it;
* :class:`LegGeometry`: the quadruped's triangle leg model (He & Chen §3.1).

Lengths in m, angles in rad.  Each class declares its parameters' ranges once
(``BOUNDS``); a value outside raises a ValueError naming it.
"""
from __future__ import annotations

from dataclasses import astuple, dataclass, fields

import numpy as np

from odolab._validate import Range, bounded, check_finite, check_range

_DIAMETER = Range(0.01, 1.0, "m")


def scale_factor(wheel_diameter, increments_per_rev):
    """Eq. (14) of the TwinCAT paper: wheel travel per encoder increment, SF = π·D / N (m).

    Parameters
    ----------
    wheel_diameter : float or array
        Wheel diameter D (m).
    increments_per_rev : int
        Encoder increments N per wheel revolution.

    Returns
    -------
    float or array
        m per increment.

    >>> round(float(scale_factor(0.100, 20480)) * 1000, 6)    # the paper's 0.015340 mm/increment
    0.01534
    """
    return np.pi * np.asarray(wheel_diameter, dtype=float) / increments_per_rev


class _EncoderWheels:
    """What a geometry with two encoder wheels (``right_wheel_diameter``, ``left_wheel_diameter``, m) knows."""

    @property
    def mean_wheel_diameter(self):
        """Mean of the two encoder wheels' diameters (m): the differential drive's, the car's rear wheels."""
        return (self.right_wheel_diameter + self.left_wheel_diameter) / 2.0


@dataclass(frozen=True)
@bounded(right_wheel_diameter=_DIAMETER, left_wheel_diameter=_DIAMETER,
         wheel_base=Range(0.05, 3.0, "m"))
class DiffDriveGeometry(_EncoderWheels):
    """Kinematic geometry of a differential-drive robot (all in m).

    The defaults are the TwinCAT paper's nominal values: wheel diameter 100 mm,
    wheel base (distance between the wheels' contact points) 550 mm.
    """

    right_wheel_diameter: float = 0.100
    left_wheel_diameter: float = 0.100
    wheel_base: float = 0.550


@dataclass(frozen=True)
@bounded(wheelbase=Range(0.05, 5.0, "m"), tread=Range(0.05, 5.0, "m"),
         right_wheel_diameter=_DIAMETER, left_wheel_diameter=_DIAMETER)
class CarGeometry(_EncoderWheels):
    """Kinematic geometry of the car (m): the car paper's nominal values by default.

    ``wheelbase`` L (rear to front axle), ``tread`` b (between the rear
    wheels' contact points), rear wheel diameters.
    """

    wheelbase: float = 0.31
    tread: float = 0.30
    right_wheel_diameter: float = 0.1005
    left_wheel_diameter: float = 0.1005

    @property
    def rear_axle(self):
        """The rear axle as the differential drive it is: its wheels, with the tread as wheel base.

        >>> CarGeometry().rear_axle
        DiffDriveGeometry(right_wheel_diameter=0.1005, left_wheel_diameter=0.1005, wheel_base=0.3)
        """
        return DiffDriveGeometry(self.right_wheel_diameter, self.left_wheel_diameter, self.tread)

    ERROR_FACTOR = Range(0.5, 2.0, low_open=True)
    """The range of E_b and E_d that :meth:`with_errors` takes."""

    def with_errors(self, E_b=1.0, E_d=1.0):
        """The geometry with tread × E_b and D_R/D_L = E_d, keeping the mean diameter.

        ``E_b = b_true / b_nominal`` and ``E_d = D_R / D_L``, the car paper's Eq. (1).
        """
        self.ERROR_FACTOR.check("E_b", E_b)
        self.ERROR_FACTOR.check("E_d", E_d)
        d = self.mean_wheel_diameter
        return CarGeometry(self.wheelbase, self.tread * E_b, 2 * d * E_d / (E_d + 1), 2 * d / (E_d + 1))


@dataclass(frozen=True)
class LegGeometry:
    """The parameterised triangle model (He & Chen §3.1), lengths in m, angles in rad.

    The paper lists: rotator positions (six parameters: fore and hind x, y, z,
    mirrored left/right), fore and hind upper-leg lengths L1 and widths L3,
    fore and hind lower-leg lengths L2, and the zero corrections of rotator,
    abductor and knee (its "rotation angle correction of the knee" is, in this
    leg, the same additive knee offset, so the two are one parameter here):
    15 parameters in all, in the order of :meth:`to_vector`.
    """

    BOUNDS = {"upper": Range(0.02, 0.2, "m"), "width": Range(-0.05, 0.05, "m"),
              "lower": Range(0.02, 0.2, "m"), "zero": Range(-0.5, 0.5, "rad")}
    """Allowed range of every entry of the tuple fields that have one."""

    hip_fore: tuple = (0.065, 0.0625, 0.0)
    """Fore-left rotator in the body frame (x forward, y left, z up) (m)."""
    hip_hind: tuple = (-0.065, 0.0625, 0.0)
    """Hind-left rotator in the body frame (m)."""
    upper: tuple = (0.0695, 0.0695)
    """Upper-leg length L1, fore and hind (m)."""
    width: tuple = (0.009, 0.009)
    """Upper-leg width L3 (the knee's forward offset), fore and hind (m)."""
    lower: tuple = (0.0714, 0.0765)
    """Lower-leg length L2, fore and hind (m)."""
    zero: tuple = (0.0, 0.0, 0.0)
    """Zero corrections of rotator, abductor and knee, added to every reading (rad)."""

    def __post_init__(self):
        """Each field as a tuple of its size, every value finite and in its range."""
        for f, size in zip(fields(self), (3, 3, 2, 2, 2, 3), strict=True):
            value = getattr(self, f.name)
            if np.shape(value) != (size,):
                raise ValueError(f"{f.name} must hold {size} numbers, got {value!r}")
            object.__setattr__(self, f.name, tuple(check_finite(f.name, v) for v in value))
        for name, allowed in self.BOUNDS.items():
            for v in getattr(self, name):
                allowed.check(name, v)

    def to_vector(self):
        """The 15 parameters as one array (m and rad)."""
        return np.concatenate([np.asarray(v, dtype=float) for v in astuple(self)])

    @classmethod
    def from_vector(cls, p):
        """Inverse of :meth:`to_vector`."""
        p = np.asarray(p, dtype=float)
        if p.shape != (N_PARAMETERS,):
            raise ValueError(f"a leg model has {N_PARAMETERS} parameters, got shape {p.shape}")
        return cls(tuple(p[0:3]), tuple(p[3:6]), tuple(p[6:8]), tuple(p[8:10]),
                   tuple(p[10:12]), tuple(p[12:15]))

    def perturbed(self, upper=0.0, lower=0.0, zero=(0.0, 0.0, 0.0), hip=(0.0, 0.0, 0.0)):
        """A copy with errors added: segment lengths scaled by (1 + ``upper``/``lower``)
        on every leg, joint ``zero`` offsets (rad) and a ``hip`` offset (m) of every rotator.
        """
        check_range("upper", upper, -0.3, 0.3)
        check_range("lower", lower, -0.3, 0.3)
        hip = np.asarray(hip, dtype=float)
        return LegGeometry(tuple(np.add(self.hip_fore, hip)), tuple(np.add(self.hip_hind, hip)),
                           tuple(np.multiply(self.upper, 1 + upper)), self.width,
                           tuple(np.multiply(self.lower, 1 + lower)),
                           tuple(np.add(self.zero, zero)))


PARAMETER_NAMES = (
    "hip fore x", "hip fore y", "hip fore z", "hip hind x", "hip hind y", "hip hind z",
    "L1 fore", "L1 hind", "L3 fore", "L3 hind", "L2 fore", "L2 hind",
    "zero rotator", "zero abductor", "zero knee",
)
"""Names of the :meth:`LegGeometry.to_vector` entries, in order."""
N_PARAMETERS = len(PARAMETER_NAMES)
NOMINAL_LEGS = LegGeometry()
"""The nominal (data-sheet) leg geometry, close to the AIBO ERS-7's."""
