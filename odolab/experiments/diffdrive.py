"""The differential-drive protocols: the TwinCAT paper and UMBmark.

The differential-drive lab follows the TwinCAT paper (``003``, §4):

1. **Line test** (Table 1): drive 1 m by odometry at 0.025 m/s, three times;
   measure the pen line with a ruler.
2. Correct the scale factor, Eq. (15), and **repeat** the line test (Table 2).
3. **Spin tests**: 360° (Table 3) and 1080° (Table 4) in place at 0.182 rad/s;
   measure the angle between the drawn wheel-axis lines with a protractor.
4. Correct the wheel base from the 1080° test, Eq. (16), and **repeat** (Table 5).

Independent runs of a step share one world (many robots in one space, which
never touch).  UMBmark's squares are here too, as the classic reference.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from odolab import tracks
from odolab._validate import check_positive_int, check_range
from odolab.calibration import registry, twincat
from odolab.calibration.result import Calibration
from odolab.calibration.umbmark import Squares
from odolab.drive import drive
from odolab.errors import FloorNoise, MeasurementNoise
from odolab.kinematics.geometry import DiffDriveGeometry, scale_factor
from odolab.kinematics.odometry import from_counts, in_start_frame, position_rms
from odolab.physics.world import World
from odolab.robots.diffdrive import DiffDriveRobot
from odolab.robots.ideal import IdealDiffDrive, IdealWorld
from odolab.sensors import INCREMENTS_PER_REV_TWINCAT, Protractor, Ruler

ROBOT_SPACING = 3.0
"""Distance (m) between the start points of robots that share a world."""


@dataclass(frozen=True)
class Trial:
    """One run of a test: what the odometry said and what was measured (m or rad)."""

    odometry: float
    measured: float

    @property
    def error(self):
        """Odometry − measured (m or rad), the paper's 'Error' column."""
        return self.odometry - self.measured

    @property
    def percent_error(self):
        """The paper's '%Error': error relative to the measured value, in %."""
        return float(twincat.percent_error(self.odometry, self.measured) * 100)


@dataclass(frozen=True)
class TestResult:
    """Several runs of one test; ``kind`` is ``"line"`` (m) or ``"spin"`` (rad)."""

    kind: str
    commanded: float
    trials: tuple
    logs: tuple = ()

    @property
    def mean_percent_error(self):
        """Mean of the runs' %Error (%), as the paper's 'Average' row."""
        return float(np.mean([t.percent_error for t in self.trials]))

    def rows(self):
        """The paper's table: (label, odometry, measured, error, %error) in mm or degrees."""
        scale = 1000.0 if self.kind == "line" else np.degrees(1.0)
        rows = [(f"Test {i + 1}", t.odometry * scale, t.measured * scale, t.error * scale,
                 t.percent_error) for i, t in enumerate(self.trials)]
        mean = np.mean([r[1:4] for r in rows], axis=0)
        rows.append(("Average", *mean, self.mean_percent_error))
        return rows

    @property
    def unit(self):
        """Unit of the table's columns: ``"mm"`` or ``"deg"``."""
        return "mm" if self.kind == "line" else "deg"


@dataclass(frozen=True)
class Setup:
    """Everything about a lab session that is not the robot's own geometry.

    ``floor`` and ``measurement`` are the non-systematic errors; ``method`` is
    the odometry update rule; ``dt`` the physics time step (s).
    """

    floor: FloorNoise = FloorNoise()
    measurement: MeasurementNoise = MeasurementNoise()
    method: str = "midpoint"
    dt: float = 0.01
    increments_per_rev: int = INCREMENTS_PER_REV_TWINCAT


def paper_table(name):
    """One of the TwinCAT paper's Tables 1–5 as a :class:`TestResult` (SI units).

    ``name`` is a key of :data:`odolab.calibration.twincat.PAPER_TABLES`.
    """
    if name not in twincat.PAPER_TABLES:
        raise ValueError(f"name must be one of {tuple(twincat.PAPER_TABLES)}, got {name!r}")
    rows = np.array(twincat.PAPER_TABLES[name])
    kind = "line" if "line" in name else "spin"
    scale = 1e-3 if kind == "line" else np.radians(1.0)
    trials = tuple(Trial(o * scale, m * scale) for o, m in rows)
    return TestResult(kind, rows[0, 0] * scale, trials)


def drive_once(program, true=None, nominal=DiffDriveGeometry(), *, mu=0.8, patches=(),
               roughness=0.0, seed=0, setup=Setup()):
    """Drive one robot through ``program`` (see :mod:`odolab.tracks`); return its DriveLog.

    ``true`` is the physical geometry (default: the nominal one); ``mu``,
    ``patches`` and ``roughness`` describe the floor (see :class:`~odolab.physics.world.World`).
    """
    world = World(dt=setup.dt, mu=mu, patches=patches, roughness=roughness, seed=seed,
                  texture=setup.floor.texture, texture_length=setup.floor.texture_length)
    robot = DiffDriveRobot(world, nominal, true)
    (log,) = drive([robot], [program], increments_per_rev=setup.increments_per_rev, method=setup.method)
    return log


def ideal_counts(program, nominal=DiffDriveGeometry(), setup=Setup()):
    """The encoder log (n, 2) of the ideal twin driving ``program`` (see :mod:`odolab.tracks`).

    The twin's wheels turn exactly as its computer commands and never slip, and the
    computer sees only its encoders, so this log is the same whatever the robot's true
    geometry: :func:`ideal_path` turns it into any true geometry's path at once.
    """
    world = IdealWorld(seed=0)
    (log,) = drive([IdealDiffDrive(world, nominal)], [program], increments_per_rev=setup.increments_per_rev,
                   method=setup.method)
    return log.counts


def ideal_path(counts, true, increments_per_rev=INCREMENTS_PER_REV_TWINCAT):
    """The true axle path (n, 3) of an ideal robot of geometry ``true`` whose encoders logged ``counts``:
    each wheel's travel, counts × π·D_true/N (Eq. 14), integrated along exact arcs (Eqs. 5–10).
    """
    sf = scale_factor(np.array([true.right_wheel_diameter, true.left_wheel_diameter]), increments_per_rev)
    return from_counts(counts, sf, true.wheel_base, "arc")


MODELS = ("physics", "kinematic")
"""What moves the robots: the pymunk physics, or the ideal kinematic twin (same computer)."""


def _drive_batch(programs, nominal, true, seed, setup, progress, model):
    """Drive one robot per program, side by side in one world; return (logs, the world's rng)."""
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    if model == "physics":
        world = World(dt=setup.dt, mu=setup.floor.mu, roughness=setup.floor.roughness, seed=seed,
                      texture=setup.floor.texture, texture_length=setup.floor.texture_length)
        robots = [DiffDriveRobot(world, nominal, true, position=(0.0, ROBOT_SPACING * i),
                                 caster_angle=world.rng.uniform(-np.pi, np.pi)) for i in range(len(programs))]
    else:
        world = IdealWorld(seed=seed)
        robots = [IdealDiffDrive(world, nominal, true, position=(0.0, ROBOT_SPACING * i))
                  for i in range(len(programs))]
    logs = drive(robots, programs, increments_per_rev=setup.increments_per_rev, method=setup.method,
                 progress=progress)
    return logs, world.rng


def run_tests(tests, nominal, true, *, runs=3, seed=0, setup=Setup(), progress=False, model="physics"):
    """Run each test ``runs`` times, all robots side by side in one world.

    Parameters
    ----------
    tests : sequence of tuple
        ``("line", length_m, speed_mps)`` or ``("spin", angle_rad, rate_radps)``.
    nominal, true : DiffDriveGeometry
        What the robot's computer believes, and the physical robot.
    runs : int
        Repetitions of each test, in [1, 100].
    seed : int
        Seeds every random draw (caster angles, encoder phases, the ruler's and protractor's readings).
    setup : Setup
        Time step, encoders, odometry rule, floor and measurement noise.
    progress : bool
        Show a progress bar.
    model : {"physics", "kinematic"}
        The pymunk robot, or its ideal twin (:mod:`odolab.robots.ideal`: the same computer, no physics).

    Returns
    -------
    list of TestResult
        One per test: each run's odometric and measured length (m) or rotation (rad), and the logs.
    """
    check_positive_int("runs", runs, 100)
    programs, kinds = [], []
    for kind, amount, speed in tests:
        if kind not in ("line", "spin"):
            raise ValueError(f"test kind must be 'line' or 'spin', got {kind!r}")
        program = tracks.line(amount, speed) if kind == "line" else tracks.spin(amount, speed)
        programs += [program] * runs
        kinds.append(kind)
    logs, rng = _drive_batch(programs, nominal, true, seed, setup, progress, model)
    ruler = Ruler(rng, setup.measurement)
    protractor = Protractor(rng, setup.measurement)
    results = []
    for i, (kind, amount, _) in enumerate(tests):
        chunk = logs[i * runs:(i + 1) * runs]
        if kind == "line":
            trials = [Trial(float(np.hypot(*log.odometry[-1, :2])),
                            float(ruler.measure(log.pose[0, :2], log.pose[-1, :2]))) for log in chunk]
        else:
            trials = [Trial(float(log.odometry[-1, 2]),
                            float(protractor.measure(log.pose[-1, 2] - log.pose[0, 2], amount)))
                      for log in chunk]
        results.append(TestResult(kind, amount, tuple(trials), tuple(chunk)))
    return results


@dataclass(frozen=True)
class LineSpinResult:
    """The whole TwinCAT protocol: Tables 1–5 and the corrected geometry."""

    true: DiffDriveGeometry
    nominal: DiffDriveGeometry
    table1: TestResult
    table2: TestResult
    table3: TestResult
    table4: TestResult
    table5: TestResult
    after_line: DiffDriveGeometry
    calibration: Calibration
    elapsed_s: float

    @property
    def calibrated(self):
        """The corrected geometry: Eq. (15)'s wheels and Eq. (16)'s wheel base (the calibration's)."""
        return self.calibration.geometry

    def tables(self):
        """The five tables, as (title, TestResult) pairs in the paper's order."""
        return (("Table 1: linear test, before correction", self.table1),
                ("Table 2: linear test, after correction", self.table2),
                ("Table 3: 360° spin test", self.table3),
                ("Table 4: 1080° spin test, before correction", self.table4),
                ("Table 5: 1080° spin test, after correction", self.table5))

    def to_dict(self):
        """The protocol's figures as JSON (``odolab line-spin --json``): mm, mm/increment, %."""
        true, cal = self.true, self.calibrated
        return {
            "true_wheel_diameters_mm": [true.right_wheel_diameter * 1000, true.left_wheel_diameter * 1000],
            "true_wheel_base_mm": true.wheel_base * 1000,
            "calibrated_wheel_diameter_mm": cal.mean_wheel_diameter * 1000,
            "calibrated_wheel_base_mm": cal.wheel_base * 1000,
            "scale_factor_mm_per_inc_after": scale_factor(cal.mean_wheel_diameter * 1000, INCREMENTS_PER_REV_TWINCAT),
            "linear_error_pct_before": self.table1.mean_percent_error,
            "linear_error_pct_after": self.table2.mean_percent_error,
            "angular_error_pct_360": self.table3.mean_percent_error,
            "angular_error_pct_before": self.table4.mean_percent_error,
            "angular_error_pct_after": self.table5.mean_percent_error,
            "runs": len(self.table1.trials),
            "elapsed_s": self.elapsed_s,
        }


def line_spin_protocol(true, nominal=DiffDriveGeometry(), *, runs=3, seed=0, line_length=1.0,
                       line_speed=0.025, spin_rate=0.182, setup=Setup(), progress=False, model="physics"):
    """Run the TwinCAT paper's whole protocol (§4) on a robot of geometry ``true``.

    Parameters
    ----------
    true, nominal : DiffDriveGeometry
        The physical robot, and what its computer believes at the start.
    runs : int
        Repetitions of each test (the paper: 3).
    seed : int
        Seeds every random draw.
    line_length, line_speed, spin_rate : float
        The tests: m, m/s and rad/s (the paper: 1 m at 0.025 m/s, spins at 0.182 rad/s).
    setup, progress, model
        As in :func:`run_tests`.

    Returns
    -------
    LineSpinResult
        Tables 1–5 and the corrected geometry: the scale factor by Eq. (15) (both wheels
        alike, TwinCAT's one SF, as the paper does) and the wheel base by Eq. (16).
    """
    start = time.perf_counter()
    check_range("line_length", line_length, 0.05, 20.0, unit="m")
    seeds = np.random.SeedSequence(seed).generate_state(3)
    turn1, turn3 = 2 * np.pi, 6 * np.pi
    (t1,) = run_tests([("line", line_length, line_speed)], nominal, true, runs=runs,
                      seed=int(seeds[0]), setup=setup, progress=progress, model=model)
    after_line = twincat.corrected_geometry(nominal, line_error=t1.mean_percent_error / 100)   # Eq. (15)
    t2, t3, t4 = run_tests([("line", line_length, line_speed), ("spin", turn1, spin_rate),
                            ("spin", turn3, spin_rate)], after_line, true, runs=runs,
                           seed=int(seeds[1]), setup=setup, progress=progress, model=model)
    calibration = registry.LINE_SPIN["line_spin"].fit(twincat.LineSpinTests(
        nominal, t1.mean_percent_error / 100, t4.mean_percent_error / 100))        # Eqs. (15) then (16)
    (t5,) = run_tests([("spin", turn3, spin_rate)], calibration.geometry, true, runs=runs,
                      seed=int(seeds[2]), setup=setup, progress=progress, model=model)
    return LineSpinResult(true, nominal, t1, t2, t3, t4, t5, after_line, calibration,
                          time.perf_counter() - start)


@dataclass(frozen=True)
class UMBmarkRun:
    """UMBmark squares before and after its correction (errors true − odometry, m)."""

    side: float
    cw_errors: np.ndarray
    ccw_errors: np.ndarray
    estimate: Calibration
    cw_errors_after: np.ndarray
    ccw_errors_after: np.ndarray
    logs: tuple

    @property
    def final_pos_rms_before(self):
        """Root mean square over all runs of the final position error before correction (m)."""
        return position_rms(np.vstack([self.cw_errors, self.ccw_errors]))

    @property
    def final_pos_rms_after(self):
        """The same after UMBmark's correction (m)."""
        return position_rms(np.vstack([self.cw_errors_after, self.ccw_errors_after]))

    def to_dict(self):
        """The estimate and the squares' errors as JSON (``odolab umbmark --json``): °, mm, m."""
        est = self.estimate
        return {"E_d": est.E_d, "E_b": est.E_b, "alpha_deg": math.degrees(est.alpha),
                "beta_deg": math.degrees(est.beta),
                "wheel_diameters_mm": [est.geometry.right_wheel_diameter * 1000,
                                       est.geometry.left_wheel_diameter * 1000],
                "wheel_base_mm": est.geometry.wheel_base * 1000,
                "final_pos_rms_before_m": self.final_pos_rms_before, "final_pos_rms_after_m": self.final_pos_rms_after}


def square_errors(nominal, true, side, runs, seed=0, setup=Setup(), progress=False, model="physics"):
    """UMBmark's squares: ``runs`` CW then ``runs`` CCW squares of ``side`` m in one world
    (``model="kinematic"``: the ideal twins'), as in :func:`run_tests`.

    Returns the end-point errors (true − odometry, arrays (runs, 2) in m, each in its
    run's start frame) of the CW and of the CCW runs, and the DriveLogs.
    """
    programs = [tracks.square(side, "cw")] * runs + [tracks.square(side, "ccw")] * runs
    logs, _ = _drive_batch(programs, nominal, true, seed, setup, progress, model)
    errors = np.array([in_start_frame(log.pose[-1, :2], log.pose[0]) - log.odometry[-1, :2] for log in logs])
    return errors[:runs], errors[runs:], tuple(logs)


def umbmark_experiment(true, nominal=DiffDriveGeometry(), *, side=4.0, runs=5, seed=0,
                       setup=Setup(), progress=False):
    """UMBmark (Borenstein & Feng): squares each way, the correction, and the squares repeated with it.

    Parameters
    ----------
    true, nominal : DiffDriveGeometry
        The physical robot, and what its computer believes.
    side : float
        The square's side (m).
    runs : int
        Squares each way, in [1, 100].
    seed, setup, progress
        As in :func:`run_tests`.

    Returns
    -------
    UMBmarkRun
        The end-point errors (true − odometry, m) before and after, and the estimate (E_d, E_b).
    """
    check_positive_int("runs", runs, 100)
    seeds = np.random.SeedSequence(seed).generate_state(2)
    cw, ccw, logs = square_errors(nominal, true, side, runs, int(seeds[0]), setup, progress)
    estimate = registry.SQUARES["umbmark"].fit(Squares(cw, ccw, side, nominal))
    cw2, ccw2, _ = square_errors(estimate.geometry, true, side, runs, int(seeds[1]), setup, progress)
    return UMBmarkRun(side, cw, ccw, estimate, cw2, ccw2, logs)
