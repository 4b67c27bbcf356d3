"""The capstone: a robot with hidden systematic errors, and a grader.

``MysteryRobot(seed, kind)`` is a differential-drive robot (``kind="diffdrive"``)
or a car (``kind="carlike"``) whose true geometry is drawn from the seed the
learner chooses.  The object keeps only the seed, the kind and how many
experiments it has run: the truth is drawn afresh, from a salted generator,
inside each experiment, so no attribute of the robot holds the answer.  Every
experiment runs with a new seed (the n-th experiment's, fixed by the robot's
seed), so repeats differ as real runs do, and a check on fresh runs is fresh.
Experiments return only what a lab measures (odometry, ruler and protractor
readings, UMBmark end points, encoder counts and Stargazer poses), never the true
pose, and each is written to the robot's :attr:`~MysteryRobot.log`: what was run, with
what belief, as which experiment, and what was measured.  The graded course replays
that log and grades from it (:mod:`odolab.course.assessment`).

:func:`grade` compares the learner's estimates with the hidden truth and counts
the attempts for each robot (seed and kind) in this Python session.  Within the
first :data:`FEEDBACK_ATTEMPTS` it says which estimate is off; after that only
whether all pass — unlimited per-estimate verdicts would let anyone find the
truth by bisection, without an experiment.
"""
from __future__ import annotations

import dataclasses
from collections import Counter

import numpy as np

from odolab._validate import check_finite, check_seed
from odolab.course.exercises import Check
from odolab.experiments.diffdrive import run_tests, square_errors
from odolab.experiments.laps import track_runs
from odolab.experiments.track import steering_calibration
from odolab.kinematics.geometry import CarGeometry, DiffDriveGeometry
from odolab.robots.carlike import Steering

KINDS = ("diffdrive", "carlike")
TOLERANCES = {"diffdrive": {"right_wheel_diameter": 0.002, "left_wheel_diameter": 0.002, "wheel_base": 0.003},
              "carlike": {"E_b": 0.003, "E_d": 0.003}}
"""Largest relative error of each estimate that passes (0.002 = 0.2 %)."""
FEEDBACK_ATTEMPTS = 3
"""Attempts per robot whose verdict names the estimates that are off."""
_SALT = 0x0D0_1AB
_ATTEMPTS = Counter()


def _truth(seed, kind):
    """The hidden geometry of robot ``seed`` (drawn, never stored).

    The errors are drawn large enough that the plan matters.  Differential drive: the wheels'
    common scale is 0.5–1.5 % off (only a straight line sees it: a calibration without one misses
    the 0.2 % tolerance), their ratio 2–4 % and the wheel base 3–6 % (first-order UMBmark needs a
    second round).  Car: E_b 2.5–5 % and E_d 1.5–4 % off, where the small-angle method's
    second-order error exceeds the 0.3 % tolerance.  Every sign is random.
    """
    rng = np.random.default_rng([seed, _SALT, KINDS.index(kind)])
    signs = rng.choice([-1.0, 1.0], 3)
    if kind == "diffdrive":
        n = DiffDriveGeometry()
        common, ratio, base = signs * rng.uniform([0.005, 0.02, 0.03], [0.015, 0.04, 0.06])
        return DiffDriveGeometry(n.right_wheel_diameter * (1 + common + ratio / 2),
                                 n.left_wheel_diameter * (1 + common - ratio / 2), n.wheel_base * (1 + base))
    e_b, e_d = 1 + signs[:2] * rng.uniform([0.025, 0.015], [0.05, 0.04])
    return CarGeometry().with_errors(float(e_b), float(e_d))


def _answers(seed, kind):
    true = _truth(seed, kind)
    if kind == "diffdrive":
        return {"right_wheel_diameter": true.right_wheel_diameter, "left_wheel_diameter": true.left_wheel_diameter,
                "wheel_base": true.wheel_base}
    n = CarGeometry()
    return {"E_b": true.tread / n.tread, "E_d": true.right_wheel_diameter / true.left_wheel_diameter}


class MysteryRobot:
    """A robot of hidden geometry, drawn from ``seed`` (an integer ≥ 0).

    ``kind`` is ``"diffdrive"`` or ``"carlike"``; :attr:`nominal` is what its
    data sheet says (and what its odometry uses unless told otherwise).
    """

    def __init__(self, seed, kind="diffdrive"):
        check_seed(seed)
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
        self.seed, self.kind = int(seed), kind
        self.experiments = 0
        """How many experiments this robot has run (each one's seed follows from it)."""
        self.log = []
        """Every experiment run, in order: :class:`Experiment` s (and the graded attempts)."""
        self.nominal = DiffDriveGeometry() if kind == "diffdrive" else CarGeometry()
        self._steering = None                     # the car's servo calibration, once it is done

    def __repr__(self):
        """The robot's seed and kind: what the learner may see (not its geometry)."""
        return f"MysteryRobot(seed={self.seed}, kind={self.kind!r})"

    def _fresh_seed(self):
        """The next experiment's own seed: repeats differ, and the robot's seed fixes them all."""
        self.experiments += 1
        return int(np.random.SeedSequence([self.seed, _SALT, self.experiments]).generate_state(1)[0])

    def _need(self, kind):
        if self.kind != kind:
            raise ValueError(f"this experiment needs a {kind} robot; this one is {self.kind!r}")

    def run_tests(self, tests, runs=3, nominal=None, progress=False):
        """Line and spin tests (differential drive): see :func:`odolab.experiments.run_tests`.

        ``tests`` are ``("line", length_m, speed_mps)`` or ``("spin", angle_rad, rate_radps)``;
        the results hold the odometry and the ruler's or protractor's reading of each run.
        """
        self._need("diffdrive")
        tests, belief, n = tuple(tuple(t) for t in tests), nominal or self.nominal, self.experiments + 1
        results = run_tests(tests, belief, _truth(self.seed, self.kind), runs=runs, seed=self._fresh_seed(),
                            progress=progress)
        results = [dataclasses.replace(r, logs=()) for r in results]          # the readings, not the true path
        self._record(n, "run_tests", {"tests": tests, "runs": runs, "nominal": belief},
                     [[(t.odometry, t.measured) for t in r.trials] for r in results])
        return results

    def umbmark(self, side=2.0, runs=3, nominal=None, progress=False):
        """UMBmark squares (differential drive): end-point errors (true − odometry) of the CW
        and the CCW runs, arrays (runs, 2) in m, in each run's start frame.
        """
        self._need("diffdrive")
        belief, n = nominal or self.nominal, self.experiments + 1
        cw, ccw, _ = square_errors(belief, _truth(self.seed, self.kind), side, runs, seed=self._fresh_seed(),
                                   progress=progress)
        self._record(n, "umbmark", {"side": side, "runs": runs, "nominal": belief}, [cw.tolist(), ccw.tolist()])
        return cw, ccw

    def track(self, runs=10, straight=1.5, radius=0.75, progress=False):
        r"""Laps of the stadium track each way (car): :class:`~odolab.experiments.laps.TrackRun`\ s
        with their Stargazer readings, after the steering servo's calibration (the first call
        calibrates it, an experiment of its own; later laps use that calibration, as a lab does).
        """
        self._need("carlike")
        true, n = _truth(self.seed, self.kind), self.experiments + 1
        if self._steering is None:
            self._steering = steering_calibration(Steering(), self.nominal, true, seed=self._fresh_seed()).belief
        laps = track_runs(true, self.nominal, belief=self._steering, straight=straight, radius=radius,
                          runs=runs, seed=self._fresh_seed(), progress=progress)
        laps = [dataclasses.replace(lap, log=dataclasses.replace(lap.log, pose=None)) for lap in laps]
        self._record(n, "track", {"runs": runs, "straight": straight, "radius": radius},
                     [(lap.direction, (lap.log.counts[-1] - lap.log.counts[0]).tolist(), lap.start.tolist(),
                       lap.end.tolist()) for lap in laps])
        return laps

    def _record(self, n, call, args, measured):
        self.log.append(Experiment(n, call, args, measured))


@dataclasses.dataclass(frozen=True)
class Experiment:
    """One entry of a robot's log: the ``n``-th experiment (its first seed's number), the
    method called with ``args`` (``call``), and what it ``measured`` (lists of numbers: the readings it returned).
    """

    n: int
    call: str
    args: dict
    measured: list


def grade(robot, **estimates):
    """Check estimates of a :class:`MysteryRobot`'s hidden geometry; the verdict names the attempt.

    This is the self-check of self-study; a graded course grades from the robot's log instead
    (:func:`odolab.course.assessment.assess`).

    Differential drive: ``right_wheel_diameter``, ``left_wheel_diameter`` and
    ``wheel_base`` in m.  Car: ``E_b`` (true tread / nominal) and ``E_d`` (D_R / D_L).
    Each passes within :data:`TOLERANCES`.  Up to attempt :data:`FEEDBACK_ATTEMPTS`
    for this robot the verdict says which estimates did not; later only whether all did.
    A call that does not give exactly the estimates asked for is not an attempt.
    """
    if not isinstance(robot, MysteryRobot):
        raise ValueError(f"robot must be a MysteryRobot, got {robot!r}")
    tolerances = TOLERANCES[robot.kind]
    missing = sorted(set(tolerances) - set(estimates))
    extra = sorted(set(estimates) - set(tolerances))
    if missing or extra:
        return Check(False, f"give exactly {sorted(tolerances)}" + (f"; missing {missing}" if missing else "")
                     + (f"; unknown {extra}" if extra else "") + " (not counted as an attempt).")
    values = {name: check_finite(name, estimates[name]) for name in tolerances}
    robot.log.append(Experiment(robot.experiments, "grade", dict(values), []))
    _ATTEMPTS[robot.seed, robot.kind] += 1
    attempt = _ATTEMPTS[robot.seed, robot.kind]
    head = f"self-check, attempt {attempt} for {robot!r}: "
    truth = _answers(robot.seed, robot.kind)
    wrong = [name for name, tol in tolerances.items() if abs(values[name] / truth[name] - 1) > tol]
    if not wrong:
        return Check(True, head + "every estimate is within tolerance (" + ", ".join(
            f"{n} {values[n]:.6g}" for n in tolerances) + ").")
    if attempt > FEEDBACK_ATTEMPTS:
        return Check(False, head + f"not every estimate is within tolerance. (Which one is said only in the "
                                   f"first {FEEDBACK_ATTEMPTS} attempts: design an experiment that tells you.)")
    return Check(False, head + "; ".join(f"{n} is off by more than {tolerances[n]:.1%}" for n in wrong)
                 + ". Which experiment would see that error better?")
