"""Every calibration method, in one table per family: a new method is a function and one line here.

Experiments run every method of a family on the same data, plots colour them,
and the command line offers them, all from these tables; the common tests
(``tests/test_calibration_common.py``) check every entry.

* :data:`TRACK`: the car paper's family, fitted to the laps of the stadium track
  (``fit(laps)`` with a :class:`~odolab.calibration.carlike.Laps` whose heading changes come
  from the method's ``headings``: the Stargazer's readings, or the onboard gyro's integral);
* :data:`RECORDED`: methods for recorded runs of a real (or exported) robot
  (``fit(dataset, runs)``, its Calibration's geometry a :class:`~odolab.calibration.recorded.LogGeometry`);
* :data:`LINE_SPIN`: the TwinCAT paper's corrections, fitted to its tests
  (``fit(tests)`` with a :class:`~odolab.calibration.twincat.LineSpinTests`);
* :data:`SQUARES`: UMBmark on simulated squares (``fit(squares)`` with a
  :class:`~odolab.calibration.umbmark.Squares`);
* :data:`WALKS`: the quadruped paper's family, fitted to training walks (``fit(training)``,
  walk logs; the geometry a :class:`~odolab.calibration.direct.DirectMap` or the fitted legs;
  a ``search`` method also takes the evolutionary search's ``seed``, ``maxiter``, ``popsize``
  and ``progress``).

Every fit returns the one :class:`~odolab.calibration.result.Calibration`; :data:`FAMILIES`
names every table.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from odolab.calibration import carlike, direct, mbo, recorded, twincat, umbmark


@dataclass(frozen=True)
class Method:
    """A registered method: its fit function, a label for tables and legends, a colour.

    ``diff_only`` marks a method that needs a differential drive (two driven wheels);
    ``headings`` says where a track method's true heading changes come from (``"stargazer"``
    or ``"gyro"``, :func:`~odolab.experiments.track.laps_summary`); ``search`` marks a fit
    that also takes an evolutionary search's settings.
    """

    fit: Callable
    label: str
    color: str
    diff_only: bool = False
    headings: str = "stargazer"
    search: bool = False


# Okabe–Ito colours (safe for colour-blind readers), the same for a method in every figure.
TRACK = {
    "uncalibrated": Method(carlike.fit_uncalibrated, "uncalibrated (nominal)", "#E69F00"),
    "small_angle": Method(carlike.fit_small_angle, "position errors, small angle", "#D55E00"),
    "paper": Method(carlike.fit_paper, "orientation errors, Eqs. (8)–(9)", "#CC79A7"),
    "exact": Method(carlike.fit_exact, "orientation errors, exact inversion", "#0072B2"),
    "least_squares": Method(carlike.fit_least_squares, "least squares on final poses", "#009E73"),
    "gyro_exact": Method(carlike.fit_gyro_exact, "orientation errors, exact inversion, gyro headings", "#56B4E9",
                         headings="gyro"),
}
"""The car paper's family: fit(laps) -> Calibration."""

RECORDED = {
    "umbmark": Method(recorded.fit_umbmark, "UMBmark (Borenstein & Feng)", "#D55E00", diff_only=True),
    "heading_inversion": Method(recorded.fit_heading_inversion, "final headings, exact linear inversion", "#CC79A7",
                         diff_only=True),
    "line_spin": Method(recorded.fit_line_spin, "line and spin, Eqs. (15)–(16)", "#56B4E9", diff_only=True),
    "least_squares": Method(recorded.fit_least_squares, "least squares on the whole runs", "#009E73"),
}
"""Methods for recorded runs: fit(dataset, runs) -> Calibration."""

LINE_SPIN = {
    "line_spin": Method(twincat.fit_line_spin, "line and spin, Eqs. (15)–(16)", "#56B4E9", diff_only=True),
}
"""The TwinCAT paper's family: fit(tests) -> Calibration."""

SQUARES = {
    "umbmark": Method(umbmark.fit_umbmark, "UMBmark (Borenstein & Feng)", "#D55E00", diff_only=True),
}
"""UMBmark on squares: fit(squares) -> Calibration."""

WALKS = {
    "mbo_nominal": Method(mbo.fit_nominal, "MBO, nominal legs", "#E69F00"),
    "direct": Method(direct.fit_command, "direct (GT04: command mapped)", "#CC79A7"),
    "direct_engine": Method(direct.fit_engine_speed, "direct (engine speed mapped)", "#56B4E9"),
    "mbo": Method(mbo.fit_walks, "MBO, calibrated", "#0072B2", search=True),
}
"""The quadruped paper's family: fit(training) -> Calibration."""

FAMILIES = {"TRACK": TRACK, "RECORDED": RECORDED, "LINE_SPIN": LINE_SPIN, "SQUARES": SQUARES, "WALKS": WALKS}
"""Every family's table, by name."""


def method(family, name):
    """The registered method ``name`` of ``family`` (a table above); a ValueError naming the choices."""
    if name not in family:
        raise ValueError(f"method must be one of {tuple(family)}, got {name!r}")
    return family[name]
