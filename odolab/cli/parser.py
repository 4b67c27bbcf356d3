"""The ``odolab`` command's parser: every subcommand, its options and their ranges.

The ranges and the papers' defaults are the library's where it declares them
(:data:`odolab.tracks.STADIUM`, a settings type's ``BOUNDS``, ``CarGeometry.ERROR_FACTOR``,
the car paper's Table 2); each
subcommand runs one function of :mod:`odolab.cli.commands`.
"""
from __future__ import annotations

import argparse
import math

from odolab._validate import Range
from odolab.calibration.carlike import PAPER_RADIUS, PAPER_TABLE2
from odolab.calibration.registry import RECORDED, TRACK
from odolab.cli import commands
from odolab.experiments.walks import FLOOR_MU, FLOORS, WalkSetup
from odolab.kinematics.geometry import CarGeometry, DiffDriveGeometry
from odolab.robots.carlike import Steering
from odolab.tracks import STADIUM

DESCRIPTION = "The command line: ``odolab …`` or ``python -m odolab …``."


def _methods_help(family):
    """The registry's methods of ``family``, each with what it fits (``Method.label``)."""
    return "; ".join(f"{name}: {entry.label}" for name, entry in family.items()).replace("%", "%%")


def _number(low, high, unit):
    """An argparse type: a finite float in [low, high] (in ``unit``)."""
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not math.isfinite(value) or not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{text} is outside [{low:g}, {high:g}] {unit}")
        return value
    return parse


def _within(allowed, scale=1.0, unit=None):
    """An argparse type for a library's :class:`~odolab._validate.Range`, the option in ``unit``
    (the range's own, or ``scale`` of them: mm for m, ° for rad): the CLI takes what the library does.
    """
    shown = Range(allowed.low * scale, allowed.high * scale, allowed.unit if unit is None else unit,
                  allowed.low_open, allowed.high_open)

    def parse(text):
        try:
            return shown.check("the value", float(text))
        except ValueError as why:
            raise argparse.ArgumentTypeError(f"{text}: {why}".replace(f", got {float(text)!r}", "")) from None
    return parse


def _count(low, high):
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{text} is outside [{low}, {high}]")
        return value
    return parse


class _HELP(argparse.HelpFormatter):
    """``--help`` gives each option's default (where it has one and its help does not say it)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if not any(action.default is v for v in (None, False, argparse.SUPPRESS)) and "default" not in text \
                and action.option_strings:
            text += (" " if text else "") + "(default: %(default)s)"
        return text


def _command(sub, name, summary, description, example, run=None):
    """A subcommand with its one-line ``summary``, a ``description`` (default: the summary) and an example;
    a subcommand that runs (``run``: a function of :mod:`odolab.cli.commands`; a group has none) takes
    ``--json`` too.
    """
    parser = sub.add_parser(name, help=summary, description=description or summary[0].upper() + summary[1:] + ".",
                            epilog=f"example: {example}")
    if run is not None:
        parser.add_argument("--json", action="store_true", help="print one JSON object instead of text")
        parser.set_defaults(run=run)
    return parser


def build_parser():
    """The argument parser of the ``odolab`` command."""
    from importlib.metadata import version
    parser = argparse.ArgumentParser(prog="odolab", description=DESCRIPTION, formatter_class=_HELP)
    parser.add_argument("--version", action="version", version=f"odolab {version('odolab')}")
    sub = parser.add_subparsers(dest="command", required=True)
    _diffdrive(sub)
    _recordings(sub)
    _bench(sub)
    _papers(sub)
    _track(sub)
    _course(sub)
    _quadruped(sub)
    _with_defaults(parser)
    return parser


def _diffdrive(sub):
    """The differential drive's protocols: the TwinCAT paper's line and spin, and UMBmark."""
    diameter = _within(DiffDriveGeometry.BOUNDS["right_wheel_diameter"], 1000.0, "mm")
    base = _within(DiffDriveGeometry.BOUNDS["wheel_base"], 1000.0, "mm")
    ls = _command(sub, "line-spin", "the TwinCAT paper's 1 m line and 1080° spin protocol",
                  "The differential-drive robot drives the 1 m line and spins 1080° each way; Eqs. (14)–(16) "
                  "correct its wheel diameter and wheel base, and the tests are repeated.",
                  "odolab line-spin --true-wheel-diameter-mm 99.2 --true-wheel-base-mm 561 --seed 5",
                  run=commands.line_spin)
    ls.add_argument("--true-wheel-diameter-mm", type=diameter, default=101.0, metavar="D",
                    help="true diameter of both wheels (default 101.0: the paper's 1 %% error)")
    ls.add_argument("--true-right-wheel-diameter-mm", type=diameter, metavar="D",
                    help="true right wheel diameter (overrides --true-wheel-diameter-mm)")
    ls.add_argument("--true-left-wheel-diameter-mm", type=diameter, metavar="D",
                    help="true left wheel diameter (overrides --true-wheel-diameter-mm)")
    ls.add_argument("--true-wheel-base-mm", type=base, default=545.38, metavar="B",
                    help="true wheel base (default 545.38: the paper's −0.84 %%)")
    ls.add_argument("--runs", type=_count(1, 20), default=3, help="runs per test (default 3)")
    ls.add_argument("--seed", type=_count(0, 2**32 - 1), default=0, help="random seed")

    um = _command(sub, "umbmark", "UMBmark squares (Borenstein & Feng) on the same robot",
                  "Squares driven CW and CCW; the centres of gravity of their end points give E_b and E_d.",
                  "odolab umbmark --side-m 2 --runs 5 --json", run=commands.umbmark)
    um.add_argument("--true-right-wheel-diameter-mm", type=diameter, default=100.2, metavar="D")
    um.add_argument("--true-left-wheel-diameter-mm", type=diameter, default=99.8, metavar="D")
    um.add_argument("--true-wheel-base-mm", type=base, default=555.0, metavar="B")
    um.add_argument("--side-m", type=_number(0.5, 20.0, "m"), default=4.0)
    um.add_argument("--runs", type=_count(1, 20), default=5, help="runs per direction (default 5)")
    um.add_argument("--seed", type=_count(0, 2**32 - 1), default=0)


def _recordings(sub):
    """The real robots' recordings: calibrate one, list them, find one."""
    lg = _command(sub, "log", "calibrate a recorded dataset (OptiOdom layout)",
                  "A real robot's recorded runs (a shipped recording or a folder in the OptiOdom layout) "
                  "calibrated by one method, with the end-position error before and after.",
                  "odolab log diff/square/230620202042 --method umbmark --cross-validate", run=commands.log)
    lg.add_argument("dataset_dir", metavar="DATASET",
                    help="a folder <id>/ with <id>_metadata.csv, or a shipped recording's name (odolab data list)")
    lg.add_argument("--method", choices=tuple(RECORDED), default="least_squares", help=_methods_help(RECORDED))
    lg.add_argument("--cross-validate", action="store_true",
                    help="also fit without each CW/CCW pair (or run) and test on it")

    da = _command(sub, "data", "the real robots' recordings the kit ships (OptiOdom)",
                  "The OptiOdom recordings the course uses: their names, and where they are.",
                  "odolab data path diff/square/230620202042")
    da_sub = da.add_subparsers(dest="data", required=True)
    _command(da_sub, "list", "every recording's name", None, "odolab data list --json", run=commands.data_list)
    dp = _command(da_sub, "path", "the local folder of a recording (unpacked on first use)", None,
                  "odolab data path diff/square/230620202042", run=commands.data_path)
    dp.add_argument("name", metavar="NAME", help="a name from `odolab data list`")


def _bench(sub):
    """The benchmark."""
    be = _command(sub, "bench", "time the protocols; simulation vs bare pymunk stepping",
                  "Each protocol, app and notebook timed in one run, as ratios to a baseline measured in the "
                  "same run; the solver's convergence; the notebooks need a source checkout.",
                  "odolab bench --runs 10 --no-notebooks --json", run=commands.bench)
    be.add_argument("--runs", type=_count(1, 200), default=30, help="track laps per direction")
    be.add_argument("--generations", type=_count(1, 1000), default=60,
                    help="generations of the quadruped's evolutionary search (default 60)")
    be.add_argument("--no-notebooks", action="store_true", help="do not time the notebooks")


def _papers(sub):
    """The papers' own tables, recomputed."""
    paper = _command(sub, "paper", "recompute a paper's corrections from its own tables", None,
                     "odolab paper car --json")
    paper_sub = paper.add_subparsers(dest="paper", required=True)
    _command(paper_sub, "twincat", "Eqs. (14)–(16) from Tables 1–5 of the TwinCAT paper", None,
             "odolab paper twincat --json", run=commands.paper_twincat)
    pc = _command(paper_sub, "car", "Eqs. (8)–(9) from Table 1 of the car-like paper", None,
                  "odolab paper car --radius-m 0.7554", run=commands.paper_car)
    pc.add_argument("--radius-m", type=_number(0.1, 100.0, "m"), default=PAPER_RADIUS)


def _track(sub):
    """The car-like robot on the stadium track."""
    tr = _command(sub, "track", "the car-like robot on the stadium track, CW and CCW",
                  "The car's servo calibrated, then laps each way; every method's E_b and E_d, judged on fresh "
                  "laps, with paired tests. The methods: " + _methods_help(TRACK) + ".",
                  "odolab track --true-eb 1.02 --true-ed 0.98 --runs 10 --noise none", run=commands.track)
    paper_eb, paper_ed = PAPER_TABLE2["proposed"]
    tr.add_argument("--true-eb", type=_within(CarGeometry.ERROR_FACTOR), default=paper_eb, metavar="X",
                    help="true tread / nominal tread (default: the paper's 1.0351)")
    tr.add_argument("--true-ed", type=_within(CarGeometry.ERROR_FACTOR), default=paper_ed, metavar="Y",
                    help="true D_R / D_L (default: the paper's 1.0426)")
    tr.add_argument("--straight-m", type=_within(STADIUM["straight"]), default=1.5, metavar="L")
    tr.add_argument("--radius-m", type=_within(STADIUM["radius"]), default=0.75, metavar="R",
                    help="the bends' radius; at least what the steering reaches (0.64 m for the paper's car)")
    tr.add_argument("--runs", type=_count(1, 200), default=30, metavar="N", help="runs per direction")
    tr.add_argument("--speed-mps", type=_within(STADIUM["speed"]), default=1.0, metavar="V")
    tr.add_argument("--noise", choices=("none", "default"), default="default")
    tr.add_argument("--steering-offset-deg", type=_within(Steering.BOUNDS["offset"], 180 / math.pi, "°"),
                    default=0.0)
    tr.add_argument("--orientation", choices=("stargazer", "gyro"), default=None,
                    help="where every method's orientation errors come from (default: each method's own, "
                         "the gyro's for gyro_exact)")
    tr.add_argument("--seed", type=_count(0, 2**32 - 1), default=0, metavar="S")


def _course(sub):
    """The course's editions, its nbgrader course and its capstone seeds."""
    co = _command(sub, "course", "the course's editions", None, "odolab course student-edition my-class")
    co_sub = co.add_subparsers(dest="course", required=True)
    se = _command(co_sub, "student-edition", "write the notebooks as a class receives them",
                  "The course's notebooks with every solution removed and every output cleared.",
                  "odolab course student-edition my-class", run=commands.student_edition)
    se.add_argument("out_dir", metavar="OUT_DIR", help="a new or empty folder")
    ng = _command(co_sub, "nbgrader", "write the course as an nbgrader course (source/ and its config)",
                  "An nbgrader course from the same notebooks: answer regions, locked autograded tests with "
                  "hidden cases drawn from a fresh course secret.",
                  "odolab course nbgrader odometry-2027", run=commands.nbgrader_course)
    ng.add_argument("course_dir", metavar="COURSE_DIR", help="a new or empty folder")
    cs = _command(co_sub, "seeds", "each student's capstone seed, to hand out (CSV)", None,
                  "odolab course seeds odometry-2027 alice bob", run=commands.capstone_seeds)
    cs.add_argument("course_dir", metavar="COURSE_DIR", help="a course written by `odolab course nbgrader`")
    cs.add_argument("students", nargs="+", metavar="STUDENT_ID", help="nbgrader's student ids")
    td = _command(co_sub, "tidy", "hide the solution cells of the full edition and drop their output", None,
                  "odolab course tidy notebooks/03_car_on_the_track.ipynb", run=commands.tidy)
    td.add_argument("notebooks", nargs="*", metavar="NOTEBOOK", help="default: every notebook of the course")


def _quadruped(sub):
    """The quadruped paper's protocol."""
    qd = _command(sub, "quadruped", "the quadruped paper: direct calibration vs model-based odometry",
                  "The quadruped walks the paper's training and test walks; its legs are fitted by evolution "
                  "(MBO) and compared with the direct speed maps.",
                  "odolab quadruped --generations 15 --seeds 3", run=commands.quadruped)
    qd.add_argument("--floor", choices=sorted(FLOORS), default="carpet", help="a named floor (default carpet)")
    qd.add_argument("--floor-mu", type=_within(FLOOR_MU), metavar="M",
                    help="friction coefficient of the floor (overrides --floor)")
    qd.add_argument("--generations", type=_count(1, 1000), default=60, metavar="G",
                    help="generations of the evolutionary search (default 60)")
    qd.add_argument("--backlash", type=_within(WalkSetup.BOUNDS["backlash"]), default=WalkSetup.backlash, metavar="RAD",
                    help="each joint gearbox's play, which MBO's leg model lacks (0: none)")
    qd.add_argument("--knee-twist", type=_within(WalkSetup.BOUNDS["knee_twist"]), default=WalkSetup.knee_twist,
                    metavar="RAD",
                    help="each knee axis's twist about its upper leg, which MBO's leg model lacks (0: none)")
    qd.add_argument("--seed", type=_count(0, 2**32 - 1), default=0, metavar="S")
    qd.add_argument("--seeds", type=_count(1, 100), default=1, metavar="N",
                    help="run the protocol for N seeds from --seed: each ratio per seed, its median and range, "
                         "and a Wilcoxon test per walk group")


def _with_defaults(parser):
    """Every parser and subparser says each option's default in ``--help``."""
    parser.formatter_class = _HELP
    for action in parser._actions:                  # argparse keeps its actions and subparsers here
        if action.option_strings and action.help is None \
                and not any(action.default is v for v in (None, False, argparse.SUPPRESS)):
            action.help = "(default: %(default)s)"
        for sub in getattr(action, "choices", None).values() if isinstance(action, argparse._SubParsersAction) \
                else ():
            _with_defaults(sub)
