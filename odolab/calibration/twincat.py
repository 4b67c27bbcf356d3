"""The TwinCAT paper's corrections (``003_b2c613f3fa987374.txt``, §4).

* Eq. (14)  SF = π·D / increments per wheel turn (see :data:`~odolab.sensors.INCREMENTS_PER_REV_TWINCAT`)
* Eq. (15)  SF_corrected = SF / (1 + %Error)      from the 1 m line test
* Eq. (16)  B_corrected = B · (1 + %Error)        from the 1080° spin test

with %Error = (odometry − measured) / measured, as the paper's tables compute
it (Table 1: −9.5 mm / 1009.5 mm = −0.94 %).  With that definition both
corrections are exact, not first-order: SF/(1 + %Error) = SF·measured/odometry,
and B·(1 + %Error) = B·odometry/measured, which is what a wheel that really
travelled "measured" while the encoders said "odometry" needs.

:func:`paper_corrections` recomputes the paper's numbers from its own tables.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from odolab._validate import check_range
from odolab.calibration.result import Calibration
from odolab.kinematics.geometry import DiffDriveGeometry, scale_factor
from odolab.sensors import INCREMENTS_PER_REV_TWINCAT


def percent_error(odometry, measured):
    """The tables' %Error as a fraction: (odometry − measured) / measured.

    Table 1, test 1 of the paper (mm):

    >>> round(float(percent_error(1000.0, 1009.5)) * 100, 2)
    -0.94
    """
    measured = np.asarray(measured, dtype=float)
    if np.any(measured == 0) or not np.all(np.isfinite(measured)):
        raise ValueError(f"measured values must be finite and non-zero, got {measured!r}")
    return (np.asarray(odometry, dtype=float) - measured) / measured


def _check_fraction(value):
    return check_range("error_fraction", value, -0.5, 0.5, low_open=True)


def corrected_scale_factor(sf, error_fraction):
    """Eq. (15): the scale factor after a line test, SF' = SF / (1 + %Error).

    Parameters
    ----------
    sf : float
        The scale factor before (m/increment).
    error_fraction : float
        The line test's mean %Error as a fraction (−1.02 % → −0.0102), in (−0.5, 0.5).

    Returns
    -------
    float
        The corrected scale factor (m/increment).

    The paper's Table 1 (mean −1.02 %) takes 0.015340 to its 0.015498 mm/increment:

    >>> round(corrected_scale_factor(0.015340e-3, -0.0102) * 1e3, 6)
    0.015498
    """
    check_range("sf", sf, 0.0, 1.0, low_open=True, unit="m/increment")
    return sf / (1.0 + _check_fraction(error_fraction))


def rescaled(geometry, error_fraction):
    """A line test's correction of a whole geometry: both wheels *and* the wheel base ÷ (1 + %Error).

    After UMBmark has the wheels' ratio and the wheel base right relative to the
    wheels (a square sees only b/D), the 1 m line's %Error gives the common scale,
    Eq. (15) applied to every length: turning (D/b) stays as UMBmark left it.

    >>> g = rescaled(DiffDriveGeometry(0.1, 0.1, 0.55), 0.01)
    >>> round(g.right_wheel_diameter * 1000, 4), round(g.wheel_base * 1000, 3)
    (99.0099, 544.554)
    """
    scale = 1.0 / (1.0 + _check_fraction(error_fraction))              # Eq. (15): SF' = SF / (1 + %Error)
    return DiffDriveGeometry(geometry.right_wheel_diameter * scale, geometry.left_wheel_diameter * scale,
                             geometry.wheel_base * scale)


def corrected_wheel_base(wheel_base, error_fraction):
    """Eq. (16): the wheel base after a spin test, B' = B · (1 + %Error).

    Parameters
    ----------
    wheel_base : float
        The wheel base before (m).
    error_fraction : float
        The spin test's mean %Error as a fraction, in (−0.5, 0.5).

    Returns
    -------
    float
        The corrected wheel base (m).

    The paper's Table 4 (mean −0.84 %) takes 550 mm to its 545.38 mm:

    >>> round(corrected_wheel_base(0.550, -0.0084) * 1000, 2)
    545.38
    """
    check_range("wheel_base", wheel_base, 0.0, 10.0, low_open=True, unit="m")
    return wheel_base * (1.0 + _check_fraction(error_fraction))


def corrected_geometry(geometry, line_error=0.0, spin_error=0.0):
    """The protocol's corrections of a whole geometry: both wheel diameters by Eq. (15) from the
    line test's mean %Error (TwinCAT's one SF for both wheels, D' = D / (1 + %Error)), the wheel
    base by Eq. (16) from the spin test's (B' = B · (1 + %Error)); errors as fractions.

    >>> g = corrected_geometry(DiffDriveGeometry(0.1, 0.1, 0.55), line_error=-0.0102, spin_error=-0.0084)
    >>> round(g.right_wheel_diameter * 1000, 2), round(g.wheel_base * 1000, 2)
    (101.03, 545.38)
    """
    factor = corrected_scale_factor(1.0, line_error)                    # Eq. (15): D ∝ SF
    return DiffDriveGeometry(geometry.right_wheel_diameter * factor, geometry.left_wheel_diameter * factor,
                             corrected_wheel_base(geometry.wheel_base, spin_error))            # Eq. (16)


@dataclass(frozen=True)
class LineSpinTests:
    """What the protocol's corrections fit: the geometry the first tests ran with, the line test's
    mean %Error and the 1080° spin test's, run after the line's correction (fractions).
    """

    nominal: DiffDriveGeometry
    line_error: float
    spin_error: float


def fit_line_spin(tests):
    """The TwinCAT paper's two corrections (a :class:`LineSpinTests`) as the one Calibration:
    Eq. (15) from the line, then Eq. (16) from the spin on the line-corrected wheels.

    >>> c = fit_line_spin(LineSpinTests(DiffDriveGeometry(0.1, 0.1, 0.55), -0.0102, -0.0084))
    >>> c.method, round(c.E_b, 4), c.E_d, round(c.geometry.wheel_base * 1000, 2)
    ('line_spin', 0.9916, 1.0, 545.38)
    """
    if not isinstance(tests, LineSpinTests):
        raise ValueError(f"tests must be a LineSpinTests (the nominal, the line's and the spin's error), got {tests!r}")
    after_line = corrected_geometry(tests.nominal, line_error=tests.line_error)       # Eq. (15)
    calibrated = corrected_geometry(after_line, spin_error=tests.spin_error)          # Eq. (16)
    nominal = tests.nominal
    return Calibration("line_spin", calibrated.wheel_base / nominal.wheel_base,     # E_b; E_d: D_R/D_L found
                       calibrated.right_wheel_diameter / calibrated.left_wheel_diameter, calibrated,
                       details={"after_line": after_line, "nominal": nominal})


def wheel_diameter_for(sf, increments_per_rev=INCREMENTS_PER_REV_TWINCAT):
    """Eq. (14) read backwards: the wheel diameter (m) a scale factor (m/increment) implies."""
    return sf * increments_per_rev / np.pi


# The paper's tables: (odometry, measured) per test; mm for lines, degrees for spins.
PAPER_TABLES = {
    "table1_line": ((1000.0, 1009.5), (1000.0, 1011.0), (1000.0, 1010.5)),
    "table2_line_after": ((1000.0, 1000.0), (1000.0, 1000.0), (1000.0, 1000.5)),
    "table3_spin360": ((360.0, 363.1), (360.0, 362.9), (360.0, 361.8)),
    "table4_spin1080": ((1080.0, 1089.1), (1080.0, 1090.0), (1080.0, 1088.5)),
    "table5_spin1080_after": ((1080.0, 1079.2), (1080.0, 1079.8), (1080.0, 1080.1)),
}
PAPER_PUBLISHED = {
    "table1_mean_pct": -1.02, "table2_mean_pct": -0.02, "table3_mean_pct": -0.72,
    "table4_mean_pct": -0.84, "table5_mean_pct": 0.03,
    "scale_factor_mm_per_inc_before": 0.015340, "scale_factor_mm_per_inc_after": 0.015498,
    "wheel_base_mm_after": 545.38,
}


PAPER_SCATTER_TESTS = {"table1_line": "line", "table2_line_after": "line", "table3_spin360": "spin360",
                       "table4_spin1080": "spin1080", "table5_spin1080_after": "spin1080"}
"""Which of the protocol's tests each of the paper's tables repeats."""


def paper_scatter():
    """Each table's sample standard deviation (ddof 1) of its three measured values (mm or degrees).

    >>> {name: round(sd, 2) for name, sd in paper_scatter().items()}["table1_line"]
    0.76
    """
    return {name: float(np.std(np.array(rows)[:, 1], ddof=1)) for name, rows in PAPER_TABLES.items()}


@dataclass(frozen=True)
class PaperCorrections:
    """The paper's corrections recomputed from its tables (mm, mm/increment, %)."""

    mean_pct: dict
    scale_factor_mm_per_inc_before: float
    scale_factor_mm_per_inc_after: float
    wheel_diameter_mm_after: float
    wheel_base_mm_after: float
    notes: tuple

    def to_dict(self):
        """The corrections as JSON (``odolab paper twincat --json``), beside the paper's printed values."""
        return {"scale_factor_mm_per_inc_before": self.scale_factor_mm_per_inc_before,
                "scale_factor_mm_per_inc_after": self.scale_factor_mm_per_inc_after,
                "wheel_diameter_mm_after": self.wheel_diameter_mm_after,
                "wheel_base_mm_after": self.wheel_base_mm_after,
                "mean_pct": self.mean_pct, "published": PAPER_PUBLISHED, "notes": list(self.notes)}


def _mean_pct(rows):
    odo, meas = np.array(rows).T
    return float(np.mean(percent_error(odo, meas)) * 100)


def paper_corrections():
    """Recompute Eqs. (14)–(16) from the paper's Tables 1–5, and list what disagrees."""
    mean_pct = {name: _mean_pct(rows) for name, rows in PAPER_TABLES.items()}
    sf_before = scale_factor(0.100, INCREMENTS_PER_REV_TWINCAT)            # m / increment
    sf_after = corrected_scale_factor(sf_before, mean_pct["table1_line"] / 100)
    base_after = corrected_wheel_base(0.550, mean_pct["table4_spin1080"] / 100)
    printed_eq14 = np.pi * 100.0 / (4 * 200) * 5
    t5 = np.array(PAPER_TABLES["table5_spin1080_after"])
    notes = (
        f"Eq. (14) as printed, π·D/(4·e)·i with e = 200 and i = 5, gives {printed_eq14:.4f} mm/increment, "
        f"not 0.015340; 0.015340 = π·100/20480, i.e. 20480 increments per wheel turn "
        "(a 1024-line encoder in quadrature behind the gear ratio 5: π·D/(4·e·i) with e = 1024).",
        "%Error in Tables 1–5 is relative to the measured value (Table 1, test 1: −9.5/1009.5 = −0.94 %), "
        "which makes Eqs. (15) and (16) exact; relative to the odometry it would read −0.95 %.",
        f"The text calls Table 5's mean error 0.03°; the table gives {np.mean(t5[:, 0] - t5[:, 1]):+.1f}° "
        f"({mean_pct['table5_spin1080_after']:+.3f} %).",
        f"The corrected SF {sf_after * 1e3:.6f} mm/increment implies a wheel diameter of "
        f"{wheel_diameter_for(sf_after) * 1e3:.2f} mm ('around 101.0 mm').",
    )
    return PaperCorrections(mean_pct, sf_before * 1e3, sf_after * 1e3,
                            wheel_diameter_for(sf_after) * 1e3, base_after * 1e3, notes)
