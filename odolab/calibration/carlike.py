"""Calibrating a car-like robot's tread and rear-wheel diameters on the stadium track.

The car's odometry (paper ``001``) is differential-drive odometry on the rear
axle: nominal tread b_n, nominal diameters D_n.  The errors are Eq. (1):
E_b = b_true / b_n and E_d = D_R / D_L.  Four methods, each returning a
:class:`~odolab.calibration.result.Calibration`:

``paper``          Eqs. (8)–(9) exactly as published, from the final orientation errors;
``exact``          the kit's inversion: the heading change of a run is *linear* in the
                   wheel travels, θ = (π/Re)(D_R·N_R − D_L·N_L)/b, so the total encoder
                   counts N and the true heading change of a CW and a CCW lap give
                   D_R/b and D_L/b by a 2 × 2 linear solve, with no model of the path
                   and no approximation (the common scale is fixed by keeping the mean
                   diameter nominal, as the paper's E_d also leaves it open);
``small_angle``    a position-error method in the spirit of Lee's and of UMBmark: the
                   first-order (small-angle) perturbation of the path gives the final
                   position errors δp_CCW = (2ρ, −S)·[κ(S + πρ) + πε] and
                   δp_CW = (2ρ, S)·[κ(S + πρ) − πε] (derivation in notebook 03), with
                   κ ≈ (1 − E_d)/b_n and ε ≈ E_b − 1;
``least_squares``  beyond the paper: E_b and E_d fitted to every run's final pose with
                   ``scipy.optimize.least_squares``, with 95 % confidence intervals.

What the published equations assume (derived in notebook 03, checked by
:func:`orientation_errors`): the lap's orientation errors are
θ_CCW = P·u/b_n + 2π(E_b·w − 1) and θ_CW = P·u/b_n − 2π(E_b·w − 1), with P the
path length, u = D_n(1/D_R − 1/D_L), w = D_n(1/D_R + 1/D_L)/2.  Eqs. (8)–(9)
follow exactly when w = 1 (D_n is the *harmonic* mean of D_R and D_L) and
γ = (π/2)β, i.e. S = 2ρ; their E_d also replaces the odometric arc by a chord.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy import optimize

from odolab._validate import check_range
from odolab.calibration.result import Calibration
from odolab.kinematics import odometry, reintegration
from odolab.kinematics.geometry import CarGeometry


def corrected_geometry(nominal, E_b, E_d):
    """The geometry the odometry should use: tread × E_b, D_R/D_L = E_d, mean diameter kept."""
    return nominal.with_errors(E_b, E_d)


def _check_theta(name, value):
    return check_range(name, value, -2 * np.pi, 2 * np.pi, unit="rad")


def paper(theta_cw, theta_ccw, radius, nominal=CarGeometry()):
    """Eqs. (8)–(9) of the car paper as published, from the laps' mean final orientation errors.

    Parameters
    ----------
    theta_cw, theta_ccw : float
        Mean final orientation error (odometry − truth, rad) of the CW and the CCW laps.
    radius : float
        The track's curve radius ρ (m).
    nominal : CarGeometry
        The geometry the odometry used.

    Returns
    -------
    Calibration
        E_b = (π + α)/π and E_d = (R − b/2)/(R + b/2), R = ρ/sin(β/2); α, β (rad) and R (m).
        β = 0 gives R = ∞ and E_d = 1 (the limit), not a division by zero.

    The paper's Table 1 (θ_CW = −74.8°, θ_CCW = −49.2°, ρ = 0.75 m):

    >>> c = paper(np.radians(-74.8), np.radians(-49.2), 0.75)
    >>> round(c.E_b, 4), round(c.E_d, 4)
    (1.0356, 1.0429)
    """
    theta_cw, theta_ccw = _check_theta("theta_cw", theta_cw), _check_theta("theta_ccw", theta_ccw)
    check_range("radius", radius, 0.0, 1000.0, low_open=True, unit="m")
    alpha = (theta_cw - theta_ccw) / -4.0                          # Eq. (8)
    beta = (theta_cw + theta_ccw) / (2 * (2 + np.pi))
    e_b = (np.pi + alpha) / np.pi                                   # Eq. (9)
    half = nominal.tread / 2
    s = np.sin(beta / 2)
    # E_d = (R − b/2)/(R + b/2) with R = ρ/sin(β/2), written without dividing by sin(β/2)
    e_d = (radius - half * s) / (radius + half * s)
    big_r = np.inf if s == 0 else radius / s
    return Calibration("paper", float(e_b), float(e_d), corrected_geometry(nominal, e_b, e_d),
                       float(alpha), float(beta), details={"R_m": float(big_r)})


def paper_second_order(E_b, E_d):
    """What Eq. (9) adds to E_b on an ideal stadium lap: E_b·(w − 1), w = (E_d + 1)² / (4·E_d).

    Eq. (8) reads half the CW − CCW heading difference as π·(E_b − 1), but the
    odometry turns by E_b·w per radian, where w is the mean of the two wheels'
    scales D_n/D_R and D_n/D_L (their diameters' mean being nominal).  w − 1 ≈
    (E_d − 1)²/4, so the paper's E_b is off by a *second-order* term (the
    exact inversion has none):

    >>> round(float(paper_second_order(1.08, 1.08)), 5)     # errors of 8 %
    0.0016
    """
    w = (np.asarray(E_d) + 1) ** 2 / (4 * np.asarray(E_d))     # w = (E_d + 1)² / (4 E_d)
    return np.asarray(E_b) * (w - 1)


def paper_encoder_ended(E_b, E_d, radius, nominal=CarGeometry()):
    """What Eq. (9) gives for E_b on an ideal lap whose curves the encoders end (the kit's laps).

    A curve ended when the odometry has gone πρ is πρ/f long, f = w + κ·b·u/4 the odometry's metres
    per true metre (u = D_n(1/D_R − 1/D_L), w the wheels' mean scale, b = E_b·b_n the true tread):
    the CCW curve is shorter than the CW one, and in Eq. (8)'s α the difference cancels what the
    closed lap's E_b·(w − 1) adds.  With d = b·u/(4ρ), and r_R·r_L = w:

    E_b,paper = 1 + (E_b − 1)·w / (w² − d²),  off by ≈ −(E_b − 1)(w − 1): fourth order.

    >>> round(float(paper_encoder_ended(1.08, 1.08, 0.75)) - 1.08, 7)      # errors of 8 %
    -0.0001128
    """
    E_b, E_d = np.asarray(E_b, dtype=float), np.asarray(E_d, dtype=float)
    r_right, r_left = (E_d + 1) / (2 * E_d), (E_d + 1) / 2                 # D_n/D_R, D_n/D_L
    w = (r_right + r_left) / 2
    d = E_b * nominal.tread * (r_right - r_left) / (4 * radius)
    return 1 + (E_b - 1) * w / (w * w - d * d)


def solve_headings(counts_cw, counts_ccw, turn_cw, turn_ccw, increments_per_rev, mean_diameter):
    """The exact orientation-error inversion: (D_R, D_L, b) from two opposite laps.

    A run's heading change is linear in its wheel travels whatever the path,
    Δθ = (π/Re)(D_R·N_R − D_L·N_L)/b, so the total increments (right, left) of
    a CW and a CCW run and their true heading changes (rad) give D_R/b and
    D_L/b by a 2 × 2 solve; ``mean_diameter`` (m) fixes the common scale.
    """
    a = np.pi / increments_per_rev * np.array([[counts_cw[0], -counts_cw[1]],
                                               [counts_ccw[0], -counts_ccw[1]]], dtype=float)
    if abs(np.linalg.det(a)) < 1e-12 * np.abs(a).max() ** 2:
        raise ValueError("the CW and CCW laps must turn in opposite directions (their counts "
                         "give a singular system)")
    x, y = np.linalg.solve(a, [turn_cw, turn_ccw])                 # D_R/b, D_L/b
    if x <= 0 or y <= 0:
        raise ValueError(f"the laps imply non-positive diameters (D_R/b = {x:.4g}, D_L/b = {y:.4g})")
    tread = 2 * mean_diameter / (x + y)
    return float(x * tread), float(y * tread), float(tread)


def exact(counts_cw, counts_ccw, turn_cw, turn_ccw, increments_per_rev, nominal=CarGeometry()):
    """The kit's exact inversion from total encoder counts and true heading changes.

    ``counts_*`` are the lap's total increments (right, left) (means over the
    runs are fine: the model is linear); ``turn_*`` the true heading change of
    the lap (rad, about −2π for CW and 2π for CCW, from the Stargazer or a gyro).
    See :func:`solve_headings`.
    """
    d_r, d_l, tread = solve_headings(counts_cw, counts_ccw, turn_cw, turn_ccw, increments_per_rev,
                                     nominal.mean_wheel_diameter)
    e_d, e_b = d_r / d_l, tread / nominal.tread
    return Calibration("exact", float(e_b), float(e_d), corrected_geometry(nominal, e_b, e_d),
                       details={"D_R_over_b": d_r / tread, "D_L_over_b": d_l / tread})


def small_angle(error_cw, error_ccw, straight, radius, nominal=CarGeometry()):
    """First-order (small-angle) calibration from mean final position errors.

    ``error_cw``/``error_ccw`` are odometry − truth final positions (m) in the
    track frame: origin at the start, CCW starting along +x, CW along −x.
    """
    check_range("straight", straight, 0.0, 1000.0, unit="m")
    check_range("radius", radius, 0.0, 1000.0, low_open=True, unit="m")
    d_ccw = np.array([2 * radius, -straight])
    d_cw = np.array([2 * radius, straight])
    a = float(np.dot(error_ccw, d_ccw) / np.dot(d_ccw, d_ccw))    # κ(S + πρ) + πε
    c = float(np.dot(error_cw, d_cw) / np.dot(d_cw, d_cw))        # κ(S + πρ) − πε
    kappa = (a + c) / (2 * (straight + np.pi * radius))
    eps = (a - c) / (2 * np.pi)
    e_b, e_d = 1.0 + eps, 1.0 - kappa * nominal.tread
    return Calibration("small_angle", float(e_b), float(e_d), corrected_geometry(nominal, e_b, e_d),
                       float(np.pi * eps), float(kappa * straight),
                       details={"kappa_per_m": kappa, "epsilon": eps})


def orientation_errors(E_b, E_d, straight, radius, nominal=CarGeometry(), true_mean_diameter=None):
    """The exact odometry model's lap orientation errors (θ_CW, θ_CCW) in rad.

    For a car that really drives the ideal track (two straights of ``straight``
    m, two semicircles of ``radius`` m, exactly 2π of turning).  With
    ``true_mean_diameter`` (m) the true diameters' arithmetic mean; default nominal.
    """
    d = nominal.mean_wheel_diameter if true_mean_diameter is None else true_mean_diameter
    d_r, d_l = 2 * d * E_d / (E_d + 1), 2 * d / (E_d + 1)
    u = nominal.mean_wheel_diameter * (1 / d_r - 1 / d_l)
    w = nominal.mean_wheel_diameter * (1 / d_r + 1 / d_l) / 2
    path = 2 * straight + 2 * np.pi * radius
    turn = 2 * np.pi * (E_b * w - 1)
    return path * u / nominal.tread - turn, path * u / nominal.tread + turn


def least_squares(counts, starts, ends, increments_per_rev, nominal=CarGeometry(),
                  sigma_xy=0.001, sigma_theta=np.radians(0.5), start=(1.0, 1.0)):
    """Fit E_b and E_d to every run's final pose (Stargazer ``ends``), with 95 % intervals.

    ``counts``: list of (m_i, 2) encoder logs; ``starts``/``ends``: (n, 3)
    measured start and end poses, the end headings unwrapped (start + true
    turn).  Residuals are weighted by the sensor's σ; ``start`` is the first
    guess (E_b, E_d): a lap's heading residual wraps at ±π, so a guess far
    from the truth can end in a wrong minimum — start from :func:`exact`.
    """
    starts, ends = np.asarray(starts, float), np.asarray(ends, float)
    steps = reintegration.count_steps(counts)

    def residuals(p):
        final = reintegration.final_poses(steps, starts, corrected_geometry(nominal, *p), increments_per_rev)
        dth = odometry.wrap_angle(final[:, 2] - ends[:, 2])
        return np.concatenate([(final[:, :2] - ends[:, :2]).ravel() / sigma_xy, dth / sigma_theta])

    fit = optimize.least_squares(residuals, x0=list(start), bounds=([0.5, 0.5], [2.0, 2.0]),
                                 x_scale=[0.01, 0.01])
    dof = max(1, fit.fun.size - 2)
    s2 = 2 * fit.cost / dof
    cov = np.linalg.pinv(fit.jac.T @ fit.jac) * s2
    from scipy import stats  # here, not at the top: scipy.stats is slow to import
    half = stats.t.ppf(0.975, dof) * np.sqrt(np.diag(cov))
    e_b, e_d = fit.x
    ci = {"E_b": (float(e_b - half[0]), float(e_b + half[0])),
          "E_d": (float(e_d - half[1]), float(e_d + half[1]))}
    return Calibration("least_squares", float(e_b), float(e_d), corrected_geometry(nominal, e_b, e_d),
                       details={"ci95": ci, "nfev": int(fit.nfev)})


# -- the family's common shape: every method fits a Laps -------------------------------------

@dataclass(frozen=True)
class Laps:
    """What the track methods are given: the laps' measurements, reduced once for all of them.

    ``theta`` and ``position_error`` are the mean final orientation (rad) and position
    (m, track frame) errors, odometry − truth, with the nominal geometry, by direction
    (``"cw"``, ``"ccw"``); ``counts_total`` the mean total increments (right, left) of a
    lap and ``turn`` its mean true heading change (rad); ``counts``, ``starts`` and
    ``ends`` every run's count log, measured start pose and end pose with its heading
    unwrapped (start + true turn).
    """

    nominal: CarGeometry
    straight: float
    radius: float
    increments_per_rev: int
    theta: dict
    position_error: dict
    counts_total: dict
    turn: dict
    counts: list
    starts: np.ndarray
    ends: np.ndarray


def _laps(laps):
    if not isinstance(laps, Laps):
        raise ValueError(f"laps must be a Laps (see odolab.experiments.track.laps_summary), got {laps!r}")
    return laps


def fit_uncalibrated(laps):
    """The nominal geometry itself: the baseline every method is compared with."""
    return Calibration("uncalibrated", 1.0, 1.0, _laps(laps).nominal)


def fit_small_angle(laps):
    """:func:`small_angle` on the laps' mean final position errors."""
    laps = _laps(laps)
    return small_angle(laps.position_error["cw"], laps.position_error["ccw"], laps.straight, laps.radius,
                       laps.nominal)


def fit_paper(laps):
    """:func:`paper` (Eqs. 8–9) on the laps' mean final orientation errors."""
    laps = _laps(laps)
    return paper(laps.theta["cw"], laps.theta["ccw"], laps.radius, laps.nominal)


def fit_exact(laps):
    """:func:`exact` on the laps' mean total counts and true turns."""
    laps = _laps(laps)
    return exact(laps.counts_total["cw"], laps.counts_total["ccw"], laps.turn["cw"], laps.turn["ccw"],
                 laps.increments_per_rev, laps.nominal)


def fit_gyro_exact(laps):
    """:func:`fit_exact` on laps whose true turns are the onboard gyro's integral, not the
    Stargazer's (the registry gives it such laps: ``headings="gyro"``); no landmark needed.
    """
    return replace(fit_exact(laps), method="gyro_exact")


def fit_least_squares(laps):
    """:func:`least_squares` on every run's final pose, started from :func:`fit_exact`."""
    first = fit_exact(laps)
    return least_squares(laps.counts, laps.starts, laps.ends, laps.increments_per_rev, laps.nominal,
                         start=(first.E_b, first.E_d))


# -- the paper's own numbers ------------------------------------------------------------------

PAPER_TABLE1 = {
    "stargazer": {"cw": (0.03, 0.05, 3.0), "ccw": (0.04, -0.04, -2.1)},
    "before": {"cw": (-1.06, -0.35, -71.8), "ccw": (-0.43, 1.10, -51.3)},
}
"""Table 1 of paper 001: mean final poses (x m, y m, θ °)."""
PAPER_TABLE2 = {"lee": (0.9969, 1.0298), "proposed": (1.0351, 1.0426)}
"""Table 2: (E_b, E_d) of Lee's method and of the proposed method."""
PAPER_TABLE3 = {"before": ((1.16, -74.8), (1.23, -53.4), (1.69, 91.9)),
                "lee": ((0.39, -18.4), (0.08, 3.3), (0.39, 18.7)),
                "proposed": ((0.09, 3.2), (0.08, 2.9), (0.12, 4.3))}
"""Table 3: (position m, orientation °) for CW, CCW and the 'RMSE' row."""
PAPER_TABLE4 = {("position", "cw"): 15.986, ("position", "ccw"): 4.579,
                ("orientation", "cw"): -49.246, ("orientation", "ccw"): 26.458}
"""Table 4: t of the paired t-tests of Lee's method against the proposed one, 29 degrees of freedom."""
PAPER_LAPS = 30
"""Laps per direction in the paper's evaluation (Table 4's 29 degrees of freedom)."""


def paper_lap_scatter():
    """How much Lee's minus the proposed method's error scatters from lap to lap, as Table 4 implies.

    A paired t over n laps is t = d̄ / (s_d / √n), so s_d = |d̄| √n / |t|, with d̄ the difference of
    Table 3's mean errors.  Table 3 rounds to 0.01 m and 0.1°, so d̄ is known to ±0.01 m and ±0.1°
    (the CCW positions, 0.08 and 0.08 m, only to (0, 0.01] m, the sign t gives).  Returns
    {(quantity, direction): (d̄, s_d low, s_d high)} in m or degrees.

    >>> {k: tuple(round(x, 3) for x in v) for k, v in paper_lap_scatter().items()}[("orientation", "cw")]
    (-21.6, 2.391, 2.414)
    """
    out = {}
    for (quantity, direction), t in PAPER_TABLE4.items():
        row, column = ("cw", "ccw").index(direction), ("position", "orientation").index(quantity)
        digits = 2 if quantity == "position" else 1                                        # Table 3's rounding
        mean = round(PAPER_TABLE3["lee"][row][column] - PAPER_TABLE3["proposed"][row][column], digits)   # d̄
        step = 10.0 ** -digits
        low, high = (0.0, step) if mean == 0 else (abs(mean) - step, abs(mean) + step)
        scale = np.sqrt(PAPER_LAPS) / abs(t)                                                # s_d = |d̄| √n / |t|
        out[(quantity, direction)] = (mean, float(low * scale), float(high * scale))
    return out


PAPER_RADIUS = 0.75
"""The track radius ρ (m) the kit assumes for the paper: Table 1's orientation errors with
Table 2's E_d give ρ ≈ 0.75 m through Eq. (9), and (S + πρ) ≈ 3.8 m with S = 2ρ."""


@dataclass(frozen=True)
class PaperCar:
    """Eqs. (8)–(9) applied to the paper's Table 1, and how its 'RMSE' row was computed."""

    calibration: Calibration
    theta_cw_deg: float
    theta_ccw_deg: float
    E_b_range: tuple
    rmse_rows: dict
    notes: tuple
    radius: float = PAPER_RADIUS
    """The track's curve radius ρ assumed (m): the paper does not give it."""

    def to_dict(self):
        """The recomputation as JSON (``odolab paper car --json``): °, beside Table 2's values."""
        c = self.calibration
        return {"E_b": c.E_b, "E_d": c.E_d, "alpha_deg": float(np.degrees(c.alpha)),
                "beta_deg": float(np.degrees(c.beta)), "radius_m": self.radius,
                "theta_cw_deg": self.theta_cw_deg, "theta_ccw_deg": self.theta_ccw_deg,
                "E_b_range_from_rounding": list(self.E_b_range),
                "published": dict(zip(("E_b", "E_d"), PAPER_TABLE2["proposed"], strict=True)),
                "rmse_rows": self.rmse_rows, "notes": list(self.notes)}


def paper_car(radius=PAPER_RADIUS):
    """Recompute Table 2's orientation-method E_b and E_d from Table 1 (ρ = ``radius`` m)."""
    sg, before = PAPER_TABLE1["stargazer"], PAPER_TABLE1["before"]
    theta = {d: before[d][2] - sg[d][2] for d in ("cw", "ccw")}          # odometry − Stargazer (°)
    result = paper(np.radians(theta["cw"]), np.radians(theta["ccw"]), radius)
    # Each of the four θ entries is rounded to 0.1°: α is known to ±0.2°/4.
    half = np.radians(0.2 / 4)
    e_b_range = ((np.pi + result.alpha - half) / np.pi, (np.pi + result.alpha + half) / np.pi)
    rows = {name: {"paper": vals[2][0], "sqrt_sum_of_squares": float(np.hypot(vals[0][0], vals[1][0])),
                   "root_mean_square": float(np.sqrt((vals[0][0] ** 2 + vals[1][0] ** 2) / 2)),
                   "paper_deg": vals[2][1], "sqrt_sum_of_squares_deg": float(np.hypot(vals[0][1], vals[1][1]))}
            for name, vals in PAPER_TABLE3.items()}
    notes = (
        f"Orientation errors from Table 1 (odometry − Stargazer): θ_CW = {theta['cw']:+.1f}°, "
        f"θ_CCW = {theta['ccw']:+.1f}°; Table 3 lists θ_CCW = −53.4°, i.e. −51.3 − 2.1: "
        "the sign of the Stargazer's CCW heading differs between the two tables.",
        f"Eq. (8)–(9) give E_b = {result.E_b:.4f} (Table 1's rounding allows {e_b_range[0]:.4f}–"
        f"{e_b_range[1]:.4f}); Table 2 prints {PAPER_TABLE2['proposed'][0]}.",
        f"E_d needs the track radius, which the paper does not give: ρ = {radius} m gives "
        f"E_d = {result.E_d:.4f} (Table 2: {PAPER_TABLE2['proposed'][1]}).",
        "The 'RMSE' row of Table 3 is √(CW² + CCW²) of the two directions' mean errors "
        f"(before: √(1.16² + 1.23²) = {rows['before']['sqrt_sum_of_squares']:.2f} m, "
        f"√(74.8² + 53.4²) = {rows['before']['sqrt_sum_of_squares_deg']:.1f}°), not a root *mean* square "
        f"({rows['before']['root_mean_square']:.2f} m) and not over the 60 runs.",
    )
    return PaperCar(result, theta["cw"], theta["ccw"], e_b_range, rows, notes, radius)
