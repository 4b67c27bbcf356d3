"""The one result type every calibration method returns."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

NAN = float("nan")


@dataclass(frozen=True)
class Calibration:
    """A calibration method's result: its estimate, the geometry to use, and what it measured.

    Attributes
    ----------
    method : str
        The method's name in :mod:`odolab.calibration.registry`.
    E_b : float
        Wheel base (tread) found / nominal.
    E_d : float or None
        Right / left wheel diameter found (None for a single traction wheel).
    geometry : object
        The corrected geometry the odometry should use (of the nominal's type).
    alpha, beta : float
        The car paper's orientation errors (rad), or the method's analogue; NaN if none.
    final_pos_rms_before, final_pos_rms_after : float
        Root mean square over the fitted runs of the final position error (m) with the
        nominal and with the corrected geometry; NaN where the method does not compute it.
    details : dict
        What else the method computed (radius R, confidence intervals, the nominal, …).
    """

    method: str
    E_b: float
    E_d: float | None
    geometry: object
    alpha: float = NAN
    beta: float = NAN
    final_pos_rms_before: float = NAN
    final_pos_rms_after: float = NAN
    details: dict = field(default_factory=dict)

    def to_dict(self):
        """The estimate as JSON: the method, E_b, E_d and the fitted runs' final position RMS
        (m) before and after (None where the method does not compute it, JSON has no NaN).
        """
        def number(x):
            return None if x is None or math.isnan(x) else float(x)
        return {"method": self.method, "E_b": number(self.E_b), "E_d": number(self.E_d),
                "final_pos_rms_before_m": number(self.final_pos_rms_before),
                "final_pos_rms_after_m": number(self.final_pos_rms_after)}
