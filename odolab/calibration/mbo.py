"""Model-based odometry (MBO) of He & Chen: legs, support paws and an evolutionary fit.

Odometry (§4): the paws are computed from the joint-angle readings by the leg
model (:func:`odolab.kinematics.legs.paw_positions`), the lower diagonal pair is the
support pair (:func:`odolab.kinematics.legs.support_pair`), and between two readings with
the same support pair

* translation: R_trans = (f_trans + h_trans) / 2, with f_trans = P_f(t-1) − P_f(t)
  and h_trans = P_h(t-1) − P_h(t) the moves of the fore and hind support paws;
* rotation: the angle from c = P_f(t) − P_h(t) back to l = P_f(t-1) − P_h(t-1)
  (the paws stand still, so the body turns the other way than they appear to);

and nothing when the support pair changes.  The body-frame increments are
dead-reckoned with :func:`odolab.kinematics.odometry.integrate_body`.

Calibration (§3.2): the 15 leg-model parameters are searched with
:func:`scipy.optimize.differential_evolution` to minimise Eq. (4) summed over
the training walks.  Everything is vectorised over a population of models, so
the search evaluates each generation with numpy on the recorded angles and
never re-simulates.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import differential_evolution
from tqdm.auto import tqdm

from odolab._validate import check_positive_int
from odolab.calibration.result import NAN, Calibration
from odolab.kinematics.geometry import N_PARAMETERS, NOMINAL_LEGS, PARAMETER_NAMES, LegGeometry
from odolab.kinematics.legs import paw_coordinates, stance_increments, support_paws
from odolab.kinematics.odometry import body_displacement, integrate_body

WEIGHTS = np.array([1.0, 1.0, 10.0])
"""Eq. (4)'s weights on (x mm, y mm, θ degrees): a degree counts as 10 mm."""


def _support_paws(geometry, angles):
    """Fore and hind support paws (x, y) (..., N) each, and the support pair (..., N)."""
    if isinstance(geometry, LegGeometry):
        x, y, z = paw_coordinates(geometry.to_vector(), angles)
    else:
        rows = np.asarray(geometry)
        x, y, z = paw_coordinates(rows[:, None, :], angles)
    return support_paws(x, y, z)


def support_pairs(geometry, angles):
    """The support pair at every joint reading by §4's plane rule: 0 where FL and HR carry the
    trunk, 1 where FR and HL do; ``geometry`` a :class:`LegGeometry` (or rows as for
    :func:`increments`), ``angles`` (N, 4, 3) joint readings in rad.  Returns an array (N,).
    """
    return _support_paws(geometry, angles)[2]


def increments(geometry, angles):
    """Body-frame increments (dx, dy, dθ) between joint readings, §4's rules.

    ``geometry`` is a :class:`LegGeometry` or parameter rows (S, 15); ``angles``
    (N, 4, 3) joint readings in rad.  Returns three arrays (N − 1,) — or
    (S, N − 1) for S models — in m and rad, and the support-length change per
    reading (m) and where the support pair stayed the same, for :func:`rigidity`.
    """
    fore, hind, pair = _support_paws(geometry, angles)
    same = pair[..., 1:] == pair[..., :-1]
    dx, dy, rot, stretch = stance_increments(fore, hind)
    return dx * same, dy * same, rot * same, stretch * same, same


def rigidity(stretch, same):
    """ω of Eq. (4): how far the support paws disagree with one rigid body (mm²).

    Two paws planted under a rigid body keep their distance, whatever the body
    does; a wrong leg model makes the computed distance drift during a stance.
    ω is the sum over stance phases of the squared drift over the phase, from
    the per-reading changes ``stretch`` (..., N − 1) in m and ``same`` (True where
    the support pair did not change).  (The fore-minus-hind *displacement* is no
    such measure: in a turn it is the rotation itself.)
    """
    s = np.where(same, stretch, 0.0) * 1000.0
    cum = np.concatenate([np.zeros(s.shape[:-1] + (1,)), np.cumsum(s, axis=-1)], axis=-1)
    t = np.arange(s.shape[-1])
    start = np.maximum.accumulate(np.where(same, 0, t + 1), axis=-1)     # cum index where the phase began
    base = np.take_along_axis(cum, start, axis=-1)
    ends = np.concatenate([~same[..., 1:], np.ones(same.shape[:-1] + (1,), bool)], axis=-1)
    drift = np.where(ends & same, cum[..., 1:] - base, 0.0)
    return (drift ** 2).sum(-1)


def path(geometry, angles):
    """MBO poses (N, 3) — or (S, N, 3) — in the start frame (m, rad) from joint readings."""
    dx, dy, dth, _, _ = increments(geometry, angles)
    return integrate_body(dx, dy, dth)


def displacement(geometry, angles):
    """Final MBO displacement (x m, y m, θ rad) of one walk."""
    return path(geometry, angles)[..., -1, :]


def to_paper_units(s):
    """(x m, y m, θ rad) → (x mm, y mm, θ degrees), the units of Eq. (4) and Tables 2–3."""
    s = np.asarray(s, dtype=float)
    return np.concatenate([s[..., :2] * 1000.0, np.degrees(s[..., 2:3])], axis=-1)


def fitness(geometry, walks, measured):
    """Eq. (4) summed over walks: ‖W (S° − S)‖² + ω, in mm² (W = diag(1, 1, 10)).

    ``walks`` is a sequence of joint-reading arrays (N_i, 4, 3); ``measured``
    (n, 3) the displacements S° (m, rad).  ``geometry`` may be S parameter rows,
    which gives S fitness values.
    """
    total = 0.0
    for angles, target in zip(walks, np.asarray(measured, dtype=float), strict=True):
        dx, dy, dth, stretch, same = increments(geometry, angles)
        s = body_displacement(dx, dy, dth)
        error = (to_paper_units(target) - to_paper_units(s)) * WEIGHTS
        total = total + (error ** 2).sum(-1) + rigidity(stretch, same)
    return total


def default_bounds(nominal=NOMINAL_LEGS):
    """Search box around the nominal model: hips ±1 cm, L1 and L2 ±20 %, L3 ±1 cm, zeros ±0.1 rad."""
    p = nominal.to_vector()
    half = np.concatenate([np.full(6, 0.01), 0.2 * p[6:8], np.full(2, 0.01), 0.2 * p[10:12],
                           np.full(3, 0.1)])
    return np.column_stack([p - half, p + half])


@dataclass(frozen=True)
class MBOFit:
    """Result of :func:`calibrate`: the fitted leg model and how the search went."""

    legs: LegGeometry
    """The fitted leg model."""
    fitness: float
    """Eq. (4) summed over the training walks at the optimum (mm²)."""
    nominal_fitness: float
    """The same for the nominal model (mm²)."""
    generations: int
    evaluations: int
    seed: int

    def moved(self, nominal=NOMINAL_LEGS):
        """{parameter name: fitted − nominal} (m or rad)."""
        return dict(zip(PARAMETER_NAMES, self.legs.to_vector() - nominal.to_vector(), strict=True))


def calibrate(walks, measured, *, seed=0, maxiter=60, popsize=8, nominal=NOMINAL_LEGS, progress=False):
    """Fit the leg model to training walks by differential evolution (§3.2).

    ``walks``: joint-reading arrays (N_i, 4, 3); ``measured``: their measured
    displacements (n, 3) in m and rad.  ``seed`` fixes the search;
    ``maxiter`` generations of ``popsize × 15`` models each.  With
    ``progress`` a progress bar counts the generations.
    """
    check_positive_int("maxiter", maxiter, 10_000)
    check_positive_int("popsize", popsize, 100)
    walks = [np.asarray(w, dtype=float) for w in walks]
    measured = np.asarray(measured, dtype=float)
    if len(walks) == 0 or measured.shape != (len(walks), 3):
        raise ValueError(f"measured must be ({len(walks)}, 3) for {len(walks)} walks, got {measured.shape}")
    bar = tqdm(total=maxiter, desc="differential evolution", unit="gen", disable=not progress, leave=False)

    walks32 = [w.astype(np.float32) for w in walks]          # halves the memory traffic

    def f(x):
        return fitness(x.T.astype(np.float32), walks32, measured)

    def step(intermediate_result):
        bar.update(1)

    result = differential_evolution(f, default_bounds(nominal), seed=seed, maxiter=maxiter, popsize=popsize,
                                    tol=1e-10, vectorized=True, updating="deferred", polish=False,
                                    x0=nominal.to_vector(), callback=step)
    bar.close()
    return MBOFit(LegGeometry.from_vector(result.x), float(result.fun),
                  float(fitness(nominal.to_vector()[None], walks, measured)[0]), int(result.nit),
                  int(result.nfev), seed)



def fit_nominal(training):
    """No calibration: MBO with the data sheet's legs (:data:`~odolab.kinematics.geometry.NOMINAL_LEGS`)."""
    if not training or not all(hasattr(log, "angles") for log in training):
        raise ValueError(f"training must be walk logs with 'angles', got {training!r}")
    return Calibration("mbo_nominal", NAN, None, NOMINAL_LEGS)


def fit_walks(training, *, seed=0, maxiter=60, popsize=8, progress=False):
    """MBO's leg model fitted to training walks (their joint readings and camera readings) by
    :func:`calibrate`, as the one Calibration: the legs its geometry, the search in ``details["fit"]``.
    """
    if not training or not all(hasattr(log, "angles") and hasattr(log, "measured") for log in training):
        raise ValueError(f"training must be walk logs with 'angles' and 'measured', got {training!r}")
    result = calibrate([log.angles for log in training], [log.measured for log in training],
                       seed=seed, maxiter=maxiter, popsize=popsize, progress=progress)
    return Calibration("mbo", NAN, None, result.legs, details={"fit": result})


def combined_error(reference, odometry):
    """The error measure behind the paper's Tables 2–3 (its Eq. (6) is missing from the text).

    ‖W·(reference − odometry)‖ with W = diag(1, 1, 10) on (mm, mm, °), the weights
    of Eq. (4); both arguments in paper units (..., 3).  Divided by ‖W·reference‖
    it gives the "error rate" column; the ratio of two methods' errors is the
    "rate proportion" column.  This reading reproduces the published columns
    (see :data:`PAPER_TABLE2` and the tests).
    """
    d = (np.asarray(reference, dtype=float) - np.asarray(odometry, dtype=float)) * WEIGHTS
    return np.linalg.norm(d, axis=-1)


PAPER_TABLE2 = (
    # instruction, measured, GT04, MBO, error rate of MBO, MBO/GT04  (mm, mm, °)
    ("{(300,0,0),6000}", (2050, 90, 5), (1850, 0, 0), (2046, -58, -2.7), 0.08, 0.74),
    ("{(300,0,0),6000}", (2060, 200, 10), (1850, 0, 0), (2040, 67, 0.4), 0.08, 0.53),
    ("{(300,0,60),6000}", (110, 80, 415), (21, 0, 364), (129, 72, 414.2), 0.005, 0.04),
    ("{(300,0,60),6000}", (-80, 100, 420), (21, 0, 364), (91, 92, 412.6), 0.04, 0.32),
    ("{(-250,0,0),6000}", (-1050, -40, 0), (-1500, 0, 0), (-1198, -45, -0.7), 0.14, 0.32),
    ("{(-250,0,0),6000}", (-1080, 0, -10), (-1500, 0, 0), (-1180, -52, -5.9), 0.11, 0.27),
    ("{(0,200,0),4000}", (0, 870, 10), (0, 811, 0), (-45, 850, 3.5), 0.09, 0.70),
    ("{(0,200,0),4000}", (-50, 860, 7), (0, 811, 0), (-62, 833, 12.5), 0.07, 0.63),
    ("{(0,0,130),4000}", (-40, 80, 470), (0, 0, 524), (2, 12, 475.2), 0.02, 0.18),
    ("{(0,0,130),4000}", (10, 10, 475), (0, 0, 524), (-37, -1, 441), 0.07, 0.76),
    ("{(0,0,130),4000}", (-10, 15, 445), (0, 0, 511), (-30, 3, 443), 0.007, 0.05),
)
"""Table 2 of He & Chen as published (the last row's instruction is blank there)."""
PAPER_TABLE3 = (
    # sequence, measured, GT04, MBO, MBO/GT04
    ("Ψ1", (2050, 90, 5), (450, 0, 0), (612, -17, -1.3), 0.43),
    ("Ψ2", (675, 30, 3), (600, 0, 0), (670, 47, 2.2), 0.48),
    ("Ψ3", (-10, -5, -6), (0, 0, 290), (-10, -2, -13.1), 0.02),
    ("Ψ4", (-15, 20, 60), (0, 0, 50), (-12, 8, 50.1), 0.99),
    ("Ψ5", (130, 760, 0), (529, 919, 0), (141, 959, 8.0), 0.46),
)
"""Table 3 of He & Chen as published.  Its Ψ1 "measured" row repeats Table 2's
first row (2 s of walking at ≤ 300 mm/s cannot cover 2 m), and its headings mix
conventions: GT04's Ψ4 reads 50° for 410° of commanded turning (wrapped to
(−180°, 180°]) while Ψ3's 290° is not wrapped."""


__all__ = ["increments", "rigidity", "path", "displacement", "fitness", "calibrate", "MBOFit",
           "combined_error", "PAPER_TABLE2", "PAPER_TABLE3",
           "default_bounds", "to_paper_units", "WEIGHTS", "N_PARAMETERS"]
