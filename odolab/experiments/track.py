"""The car-like robot on the stadium track (paper ``001``).

1. **Steering calibration** (the paper's Fig. 7): constant-command circles, a
   least-squares circle fit to each recorded path, δ = atan(L/R) per command,
   and a straight-line map command → angle for the car's computer.
2. **Runs**: N laps CW and N laps CCW (:mod:`odolab.experiments.laps`).
3. **Calibration** by every method of the ``TRACK`` family of
   :mod:`odolab.calibration.registry`, and
   4. **evaluation** as in the paper's Tables 1–4: each run's encoder log is
   re-integrated with each method's geometry and compared with the Stargazer.
"""
from __future__ import annotations

import functools
import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from odolab import tracks
from odolab._validate import check_positive_int
from odolab.calibration import carlike as cal
from odolab.calibration.registry import TRACK
from odolab.experiments.laps import check_reach, lap_turn, to_track_frame, track_of, track_runs, true_turn
from odolab.experiments.steering import SteeringFit, noise_setting, steering_calibration
from odolab.kinematics import reintegration
from odolab.kinematics.geometry import CarGeometry
from odolab.kinematics.odometry import position_rms
from odolab.robots.carlike import Steering
from odolab.sensors import INCREMENTS_PER_REV_CAR

RESOLUTION = {"position": 0.001, "orientation": np.radians(0.5)}
"""What the Stargazer resolves (its repeatability: ±1 mm, ±0.5°), in m and rad."""


class PairedTest(NamedTuple):
    """A paired comparison of two methods over the same laps: t, degrees of freedom and p of the
    t-test (None where the differences scatter less than the Stargazer resolves), the mean
    difference, its 95 % interval and the laps' differences' standard deviation (m or rad).
    """

    t: float | None
    df: int
    p: float | None
    mean: float
    low: float
    high: float
    sd: float


@dataclass(frozen=True)
class PoseErrors:
    """Final pose errors (odometry − Stargazer) of every run for one geometry.

    ``position`` (n, 2) m in the track frame, ``orientation`` (n,) rad;
    ``cw`` selects the CW runs.
    """

    position: np.ndarray
    orientation: np.ndarray
    cw: np.ndarray

    def mean_position_error(self, direction):
        """|mean error vector| of one direction (m), as the paper's Table 3."""
        sel = self.cw if direction == "cw" else ~self.cw
        return float(np.hypot(*self.position[sel].mean(axis=0)))

    def mean_orientation_error(self, direction):
        """Mean orientation error of one direction (rad)."""
        sel = self.cw if direction == "cw" else ~self.cw
        return float(self.orientation[sel].mean())

    @property
    def position_rmse(self):
        """Root mean square over all runs of the final position error (m)."""
        return position_rms(self.position)

    @property
    def orientation_rmse(self):
        """Root mean square over all runs of the final orientation error (rad)."""
        return float(np.sqrt(np.mean(self.orientation**2)))

    @property
    def paper_position_rmse(self):
        """The paper's 'RMSE': √(CW² + CCW²) of the two directions' mean errors (m)."""
        return float(np.hypot(self.mean_position_error("cw"), self.mean_position_error("ccw")))

    @property
    def paper_orientation_rmse(self):
        """The paper's orientation 'RMSE': √(CW² + CCW²) of the mean errors (rad)."""
        return float(np.hypot(self.mean_orientation_error("cw"), self.mean_orientation_error("ccw")))


def pose_errors(runs, geometry):
    """Re-integrate every run with ``geometry`` and compare with the Stargazer's end reading."""
    counts = [r.log.counts for r in runs]
    starts = np.array([r.start for r in runs])
    final = reintegration.reintegrate(counts, starts, geometry, INCREMENTS_PER_REV_CAR)
    position = np.array([to_track_frame(r, f[:2]) - to_track_frame(r, r.end[:2])
                         for r, f in zip(runs, final, strict=True)])
    turned = np.array([true_turn(r) for r in runs])
    orientation = (final[:, 2] - starts[:, 2]) - turned
    return PoseErrors(position, orientation, np.array([r.direction == "cw" for r in runs]))


def laps_summary(runs, nominal, straight=None, radius=None, orientation="stargazer"):
    """The runs reduced to what the track methods fit (:class:`~odolab.calibration.carlike.Laps`).

    ``straight`` and ``radius`` (m) are the runs' own track (:func:`~odolab.experiments.laps.track_of`).

    ``orientation`` is where the true heading changes come from: the Stargazer's start and
    end readings (``"stargazer"``) or the gyro's integral (``"gyro"``).
    """
    if orientation not in ("stargazer", "gyro"):
        raise ValueError(f"orientation must be 'stargazer' or 'gyro', got {orientation!r}")
    cw = [r for r in runs if r.direction == "cw"]
    ccw = [r for r in runs if r.direction == "ccw"]
    if not cw or not ccw:
        raise ValueError("need at least one CW and one CCW run")
    straight, radius = track_of(runs, straight, radius)
    base = pose_errors(runs, nominal)
    theta = {d: base.mean_orientation_error(d) for d in ("cw", "ccw")}
    if orientation == "gyro":
        theta = {d: _odometric_turn(rs, nominal) - np.mean([true_turn(r, "gyro") for r in rs])
                 for d, rs in (("cw", cw), ("ccw", ccw))}
    by = {"cw": cw, "ccw": ccw}
    return cal.Laps(nominal, straight, radius, INCREMENTS_PER_REV_CAR, theta,
                    {"cw": base.position[base.cw].mean(0), "ccw": base.position[~base.cw].mean(0)},
                    {d: np.mean([r.log.counts[-1] - r.log.counts[0] for r in rs], axis=0) for d, rs in by.items()},
                    {d: np.mean([true_turn(r, orientation) for r in rs]) for d, rs in by.items()},
                    [r.log.counts for r in runs], np.array([r.start for r in runs]),
                    np.array([_end_unwrapped(r) for r in runs]))


def calibrate_all(runs, nominal, straight=None, radius=None, orientation=None):
    """Every method of the registry's ``TRACK`` family on the same runs; a dict by name.

    Each method fits the laps with its own heading source (``Method.headings``), or every
    method with ``orientation`` (``"stargazer"`` or ``"gyro"``) where it is given.
    """
    laps = functools.cache(lambda headings: laps_summary(runs, nominal, straight, radius, headings))
    return {name: entry.fit(laps(orientation or entry.headings)) for name, entry in TRACK.items()}


def _odometric_turn(runs, geometry):
    sf = reintegration.rear_scale_factors(geometry, INCREMENTS_PER_REV_CAR)
    return float(np.mean([((r.log.counts[-1] - r.log.counts[0]) * sf * [1, -1]).sum() / geometry.tread
                          for r in runs]))


def _end_unwrapped(run):
    return np.array([*run.end[:2], run.start[2] + true_turn(run)])


@dataclass(frozen=True)
class TrackResult:
    """The whole track protocol: truth, steering fit, laps, and every method's outcome.

    ``runs`` are the calibration laps (Table 1 and Fig. 10 show them); every method is
    judged on ``fresh`` laps of the same car with new seeds (``errors``: its pose errors
    there, Tables 3–4 and Figs. 8–9), never on the laps it was fitted to.
    """

    truth: dict
    straight: float
    radius: float
    steering: SteeringFit
    runs: tuple
    fresh: tuple
    calibrations: dict
    errors: dict
    elapsed_s: float

    def table1(self):
        """Table 1: mean final poses (x m, y m, θ °) per direction, as the paper's.

        ``"stargazer"``: where the car really ended (relative to its start, in
        the track frame; θ is the heading change less the lap's ±360°);
        ``"before"``: where the uncalibrated odometry says it ended.
        """
        errors = pose_errors(self.runs, self.calibrations["uncalibrated"].geometry)
        out = {"stargazer": {}, "before": {}}
        for direction in ("cw", "ccw"):
            runs = [r for r in self.runs if r.direction == direction]
            sel = errors.cw if direction == "cw" else ~errors.cw
            true_xy = np.array([to_track_frame(r, r.end[:2]) for r in runs])
            true_th = np.array([true_turn(r) - lap_turn(direction) for r in runs])
            odo_xy = true_xy + errors.position[sel]
            odo_th = true_th + errors.orientation[sel]
            for key, xy, th in (("stargazer", true_xy, true_th), ("before", odo_xy, odo_th)):
                out[key][direction] = (*xy.mean(axis=0), float(np.degrees(th.mean())))
        return out

    def lap_end_offset(self, direction):
        """Mean distance (m) of the calibration laps' true final positions past the start line
        (negative: short), along the direction the lap started in, from the Stargazer's readings.
        """
        runs = [r for r in self.runs if r.direction == direction]
        along = 1.0 if direction == "ccw" else -1.0                 # CCW laps start along +x, CW along −x
        return float(np.mean([along * to_track_frame(r, r.end[:2])[0] for r in runs]))

    def paths(self, direction, methods=("uncalibrated", "small_angle", "exact")):
        """Fig. 10's lines for the first run of ``direction``: its true path (n, 3) and
        {method: the odometric path (n, 3) with that method's geometry} (m, rad).
        """
        run = next(r for r in self.runs if r.direction == direction)
        odometry = {name: reintegration.odometry_path(run.log.counts, run.start, self.calibrations[name].geometry,
                                            INCREMENTS_PER_REV_CAR) for name in methods}
        return run.log.pose - run.origin, odometry

    def to_dict(self):
        """The protocol's figures as JSON (``odolab track --json``): every method's E_b and E_d with
        its pose errors on the fresh laps, and the paired tests of Table 4.
        """
        methods = {}
        for name, c in self.calibrations.items():
            e = self.errors[name]
            methods[name] = {"E_b": c.E_b, "E_d": c.E_d, "position_rmse_m": e.position_rmse,
                             "orientation_rmse_deg": float(np.degrees(e.orientation_rmse)),
                             "paper_position_rmse_m": e.paper_position_rmse,
                             "paper_orientation_rmse_deg": float(np.degrees(e.paper_orientation_rmse))}
            if "ci95" in c.details:
                methods[name]["ci95"] = c.details["ci95"]
        tests = {}
        for a, b in (("small_angle", "paper"), ("exact", "paper")):
            try:
                tests[f"{a}_vs_{b}"] = {f"{q}_{d}": test._asdict() for (q, d), test in self.t_tests(a, b).items()}
            except ValueError as why:
                tests[f"{a}_vs_{b}"] = {"skipped": str(why)}
        return {"truth": self.truth, "track": {"straight_m": self.straight, "radius_m": self.radius},
                "lap_end_offset_m": {d: self.lap_end_offset(d) for d in ("cw", "ccw")},
                "runs_per_direction": sum(r.direction == "cw" for r in self.runs), "methods": methods,
                "evaluated_on": "fresh laps (new seeds), not the calibration laps",
                "t_tests": tests, "elapsed_s": self.elapsed_s}

    def t_tests(self, a="small_angle", b="exact"):
        """Paired comparisons of method ``a`` against ``b``, per direction (scipy.stats.ttest_rel).

        Returns {(quantity, direction): :class:`PairedTest`} for the position error magnitude (m)
        and the orientation error (rad), as the paper's Table 4, each with the mean difference
        a − b and its 95 % interval.  Where the laps' differences scatter by less than the
        Stargazer resolves (:data:`RESOLUTION`), no t-test is made (t and p are None): the
        differences are then the same lap after lap, and a t statistic only measures how small
        their scatter is.
        """
        from scipy import stats  # here, not at the top: scipy.stats is slow to import
        out = {}
        for direction in ("cw", "ccw"):
            ea, eb = self.errors[a], self.errors[b]
            sel = ea.cw if direction == "cw" else ~ea.cw
            if sel.sum() < 2:
                raise ValueError(f"a paired t-test needs at least 2 runs per direction, got {sel.sum()}")
            pairs = {"position": (np.hypot(*ea.position[sel].T), np.hypot(*eb.position[sel].T)),
                     "orientation": (ea.orientation[sel], eb.orientation[sel])}
            for quantity, (x, y) in pairs.items():
                d = x - y
                n = len(d)
                sd = float(d.std(ddof=1))
                half = stats.t.ppf(0.975, n - 1) * sd / np.sqrt(n)                  # t₀.₉₇₅ · s / √n
                mean = float(d.mean())
                test = (None, None)
                if sd >= RESOLUTION[quantity]:
                    res = stats.ttest_rel(x, y)
                    test = (float(res.statistic), float(res.pvalue))
                out[(quantity, direction)] = PairedTest(test[0], n - 1, test[1], mean, mean - half, mean + half, sd)
        return out


def track_protocol(E_b=1.0351, E_d=1.0426, *, straight=1.5, radius=0.75, runs=30, speed=1.0,
                   noise="default", seed=0, steering_offset=0.0, orientation=None,
                   nominal=CarGeometry(), true=None, steering_fit=None, progress=False, model="physics",
                   one_world=False):
    """The car paper's protocol: steering calibration, N + N laps, every method, the evaluation.

    Parameters
    ----------
    E_b, E_d : float
        The injected errors (Eq. 1: tread × E_b, D_R/D_L = E_d, mean diameter kept nominal).
    straight, radius : float
        The track: straight length S and curve radius ρ (m).
    runs : int
        Laps each way, in [1, 500] (the paper: 30).
    speed : float
        m/s.
    noise : str or TrackNoise
        A name of :data:`~odolab.experiments.steering.NOISE` or the non-systematic errors themselves.
    seed : int
        Seeds every random draw.
    steering_offset : float
        The servo's offset error (rad).
    orientation : {None, "stargazer", "gyro"}
        Where every method's orientation errors come from; None: each method's own
        (``Method.headings``: the Stargazer's, the gyro's for ``gyro_exact``).
    nominal, true : CarGeometry
        The computer's belief, and (replacing ``E_b``/``E_d``, for per-wheel errors) the car.
    steering_fit : SteeringFit, optional
        Reuse an earlier steering calibration of the same servo.
    progress : bool
        Show a progress bar.
    model : {"physics", "kinematic"}
        The pymunk car, or its ideal twin (same computer; no steering calibration: its steering is exact).
    one_world : bool
        Drive the laps and the fresh laps side by side in one world (2N cars each way: the
        same draws of placement, servo and sensors per car, each car on its own stretch of
        floor), in half the control cycles; the live app uses it.  Default: two worlds.

    Returns
    -------
    TrackResult
        The truth, the steering fit, the laps, each method's Calibration and its pose errors.
    """
    start = time.perf_counter()
    for name, value in (("straight", straight), ("radius", radius), ("speed", speed)):
        tracks.STADIUM[name].check(name, value)
    check_positive_int("runs", runs, 500)
    noise = noise_setting(noise)                    # once: the servo's fit and the laps get the TrackNoise
    if true is None:
        true = nominal.with_errors(E_b, E_d)
    truth = {"E_b": true.tread / nominal.tread, "E_d": true.right_wheel_diameter / true.left_wheel_diameter}
    steering = Steering(offset=steering_offset)
    check_reach(radius, true, steering)
    seeds = np.random.SeedSequence(seed).generate_state(3)
    if model == "kinematic":
        fit = steering_fit or SteeringFit(*np.zeros((4, 0)), steering)
    else:
        fit = steering_fit or steering_calibration(steering, nominal, true, noise=noise, seed=int(seeds[0]))
    def drive_laps(n, seed):
        return track_runs(true, nominal, steering=steering, belief=fit.belief, straight=straight, radius=radius,
                          runs=n, speed=speed, noise=noise, seed=int(seed), progress=progress, model=model)
    if one_world:
        check_positive_int("runs", runs, 250)
        both = drive_laps(2 * runs, seeds[1])                 # CW 2N, then CCW 2N
        laps = both[:runs] + both[2 * runs:3 * runs]
        fresh = both[runs:2 * runs] + both[3 * runs:]
    else:
        laps, fresh = (drive_laps(runs, s) for s in seeds[1:])
    calibrations = calibrate_all(laps, nominal, straight, radius, orientation)
    errors = {name: pose_errors(fresh, c.geometry) for name, c in calibrations.items()}
    return TrackResult(truth, straight, radius, fit, tuple(laps), tuple(fresh), calibrations,
                       errors, time.perf_counter() - start)


def estimate_spread(runs, nominal, straight=None, radius=None, laps=(1, 5), method="exact"):
    """How much a method's E_b and E_d scatter when fitted on n laps each way instead of all.

    The CW and the CCW ``runs`` are split, in order, into disjoint groups of n laps each
    way (the k-th group pairs the k-th n CW laps with the k-th n CCW laps); ``method`` (a
    name of :data:`~odolab.calibration.registry.TRACK`) is fitted on every group.
    Returns ``{n: (E_b array, E_d array)}``, one estimate per group.
    """
    if method not in TRACK:
        raise ValueError(f"method must be one of {tuple(TRACK)}, got {method!r}")
    cw = [r for r in runs if r.direction == "cw"]
    ccw = [r for r in runs if r.direction == "ccw"]
    out = {}
    for n in laps:
        check_positive_int("laps", n, min(len(cw), len(ccw)))
        fits = [TRACK[method].fit(laps_summary(cw[k:k + n] + ccw[k:k + n], nominal, straight, radius,
                                               TRACK[method].headings))
                for k in range(0, min(len(cw), len(ccw)) - n + 1, n)]
        out[n] = (np.array([f.E_b for f in fits]), np.array([f.E_d for f in fits]))
    return out


@functools.lru_cache(maxsize=32)
def _noiseless_steering(E_b, E_d, seed):
    """The map the preliminary steering calibration fits, without noise, to the car of these errors
    (kept: each track of a sweep drives the same cars).
    """
    nominal = CarGeometry()
    return steering_calibration(Steering(), nominal, nominal.with_errors(E_b, E_d), noise="none", seed=seed).belief


def error_sweep(sizes=(0.005, 0.01, 0.02, 0.04, 0.08), *, straight=1.5, radius=0.75, speed=1.0, seed=0,
                model="physics"):
    """Each method's signed residual (estimate − truth) as the injected errors grow (no noise, one
    lap each way), on the pymunk car or (``model="kinematic"``) its ideal twin.

    For each size s the car gets E_b = 1 + s and E_d = 1 + s; the pymunk car's steering is
    calibrated first, as the protocol's is (noiseless: :func:`steering_calibration`).  Returns
    ``(sizes, {"E_b": {method: residuals}, "E_d": {method: residuals}})``.
    """
    nominal = CarGeometry()
    methods = [m for m, entry in TRACK.items() if m != "uncalibrated" and entry.headings == "stargazer"]
    out = {"E_b": {m: [] for m in methods}, "E_d": {m: [] for m in methods}}
    for size in sizes:
        truth = {"E_b": 1 + size, "E_d": 1 + size}
        true = nominal.with_errors(truth["E_b"], truth["E_d"])
        belief = _noiseless_steering(truth["E_b"], truth["E_d"], seed) if model == "physics" else None
        laps = track_runs(true, nominal, belief=belief, straight=straight, radius=radius, runs=1, speed=speed,
                          noise="none", seed=seed, model=model)
        for name, c in calibrate_all(laps, nominal, straight, radius).items():
            if name in out["E_b"]:
                out["E_b"][name].append(c.E_b - truth["E_b"])
                out["E_d"][name].append(c.E_d - truth["E_d"])
    return np.asarray(sizes), {q: {m: np.array(v) for m, v in d.items()} for q, d in out.items()}
