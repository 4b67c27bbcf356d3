"""The command line: ``odolab …`` or ``python -m odolab …``.

Each experiment runs headless and prints the paper's tables (mm, degrees, %),
or with ``--json`` one JSON object (the keys are documented per command).
Bad input ends with a one-line message and exit status 2, never a traceback.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from odolab.calibration import twincat
from odolab.calibration.carlike import PAPER_RADIUS, paper_car
from odolab.calibration.mbo import to_paper_units
from odolab.calibration.registry import RECORDED
from odolab.course import classroom, editions, tables
from odolab.experiments import line_spin_protocol, umbmark_experiment
from odolab.experiments import recorded as recorded_experiments
from odolab.experiments.quadruped import FLOORS, WalkSetup, quadruped_protocol
from odolab.experiments.seeds import seed_study
from odolab.experiments.track import track_protocol
from odolab.kinematics.geometry import DiffDriveGeometry, scale_factor
from odolab.recordings import datasets
from odolab.recordings.optiodom import read_dataset
from odolab.sensors import INCREMENTS_PER_REV_TWINCAT
from odolab.tracks import STADIUM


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


def _within(allowed):
    """An argparse type for a library's :class:`~odolab._validate.Range`: the CLI takes what the library does."""
    return _number(allowed.low, allowed.high, allowed.unit)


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


def _progress(args):
    """Show progress bars on a terminal, never in --json mode or into a pipe."""
    return not args.json and sys.stderr.isatty()


def _line_spin(args):
    true = DiffDriveGeometry(args.true_right_wheel_diameter_mm / 1000 if args.true_right_wheel_diameter_mm
                             else args.true_wheel_diameter_mm / 1000,
                             args.true_left_wheel_diameter_mm / 1000 if args.true_left_wheel_diameter_mm
                             else args.true_wheel_diameter_mm / 1000,
                             args.true_wheel_base_mm / 1000)
    result = line_spin_protocol(true, runs=args.runs, seed=args.seed, progress=_progress(args))
    cal = result.calibrated
    summary = {
        "true_wheel_diameters_mm": [true.right_wheel_diameter * 1000, true.left_wheel_diameter * 1000],
        "true_wheel_base_mm": true.wheel_base * 1000,
        "calibrated_wheel_diameter_mm": cal.mean_wheel_diameter * 1000,
        "calibrated_wheel_base_mm": cal.wheel_base * 1000,
        "scale_factor_mm_per_inc_after": scale_factor(cal.mean_wheel_diameter * 1000,
                                                      INCREMENTS_PER_REV_TWINCAT),
        "linear_error_pct_before": result.table1.mean_percent_error,
        "linear_error_pct_after": result.table2.mean_percent_error,
        "angular_error_pct_360": result.table3.mean_percent_error,
        "angular_error_pct_before": result.table4.mean_percent_error,
        "angular_error_pct_after": result.table5.mean_percent_error,
        "runs": args.runs,
        "seed": args.seed,
        "elapsed_s": result.elapsed_s,
    }
    if args.json:
        return summary
    text = [tables.format_test(title, table) for title, table in result.tables()]
    text.append(f"Calibrated: wheel diameter {summary['calibrated_wheel_diameter_mm']:.2f} mm "
                f"(true {true.mean_wheel_diameter * 1000:.2f}), wheel base "
                f"{summary['calibrated_wheel_base_mm']:.2f} mm (true {true.wheel_base * 1000:.2f}); "
                f"{result.elapsed_s:.1f} s")
    return "\n\n".join(text)


def _paper_twincat(args):
    p = twincat.paper_corrections()
    summary = {
        "scale_factor_mm_per_inc_before": p.scale_factor_mm_per_inc_before,
        "scale_factor_mm_per_inc_after": p.scale_factor_mm_per_inc_after,
        "wheel_diameter_mm_after": p.wheel_diameter_mm_after,
        "wheel_base_mm_after": p.wheel_base_mm_after,
        "mean_pct": p.mean_pct,
        "published": twincat.PAPER_PUBLISHED,
        "notes": list(p.notes),
    }
    if args.json:
        return summary
    lines = ["Corrections from the paper's own tables (003, Tables 1–5):",
             f"  SF before  {p.scale_factor_mm_per_inc_before:.6f} mm/inc (paper 0.015340)",
             f"  SF after   {p.scale_factor_mm_per_inc_after:.6f} mm/inc (paper 0.015498), "
             f"wheel diameter {p.wheel_diameter_mm_after:.2f} mm",
             f"  B after    {p.wheel_base_mm_after:.2f} mm (paper 545.38)",
             "  mean %Error per table: " + ", ".join(f"{k} {v:+.3f}" for k, v in p.mean_pct.items()),
             "Notes:"] + [f"  - {n}" for n in p.notes]
    return "\n".join(lines)


def _umbmark(args):
    true = DiffDriveGeometry(args.true_right_wheel_diameter_mm / 1000,
                             args.true_left_wheel_diameter_mm / 1000,
                             args.true_wheel_base_mm / 1000)
    start = time.perf_counter()
    run = umbmark_experiment(true, side=args.side_m, runs=args.runs, seed=args.seed,
                             progress=_progress(args))
    elapsed = time.perf_counter() - start
    est = run.estimate
    before, after = run.final_pos_rms_before, run.final_pos_rms_after
    summary = {"E_d": est.E_d, "E_b": est.E_b, "alpha_deg": math.degrees(est.alpha),
               "beta_deg": math.degrees(est.beta),
               "wheel_diameters_mm": [est.geometry.right_wheel_diameter * 1000,
                                      est.geometry.left_wheel_diameter * 1000],
               "wheel_base_mm": est.geometry.wheel_base * 1000,
               "final_pos_rms_before_m": before, "final_pos_rms_after_m": after,
               "truth": {"wheel_diameters_mm": [args.true_right_wheel_diameter_mm, args.true_left_wheel_diameter_mm],
                         "wheel_base_mm": args.true_wheel_base_mm},
               "seed": args.seed, "elapsed_s": elapsed}
    if args.json:
        return summary
    return (f"UMBmark ({args.runs} × {args.side_m:g} m squares each way): α = {summary['alpha_deg']:+.3f}°, "
            f"β = {summary['beta_deg']:+.3f}°, E_d = {est.E_d:.5f}, E_b = {est.E_b:.5f}\n"
            f"  corrected: D_R {summary['wheel_diameters_mm'][0]:.3f} mm, D_L "
            f"{summary['wheel_diameters_mm'][1]:.3f} mm, b {summary['wheel_base_mm']:.2f} mm\n"
            f"  final position error (RMS over runs): {before * 1000:.1f} mm before, "
            f"{after * 1000:.1f} mm after")


def _track(args):
    result = track_protocol(args.true_eb, args.true_ed, straight=args.straight_m, radius=args.radius_m,
                            runs=args.runs, speed=args.speed_mps, noise=args.noise, seed=args.seed,
                            steering_offset=np.radians(args.steering_offset_deg),
                            orientation=args.orientation, progress=_progress(args))
    methods = {}
    for name, c in result.calibrations.items():
        e = result.errors[name]
        methods[name] = {"E_b": c.E_b, "E_d": c.E_d, "position_rmse_m": e.position_rmse,
                         "orientation_rmse_deg": float(np.degrees(e.orientation_rmse)),
                         "paper_position_rmse_m": e.paper_position_rmse,
                         "paper_orientation_rmse_deg": float(np.degrees(e.paper_orientation_rmse))}
        if "ci95" in c.details:
            methods[name]["ci95"] = c.details["ci95"]
    tests = {}
    for a, b in (("small_angle", "paper"), ("exact", "paper")):
        try:
            tests[f"{a}_vs_{b}"] = {f"{q}_{d}": test._asdict() for (q, d), test in result.t_tests(a, b).items()}
        except ValueError as why:
            tests[f"{a}_vs_{b}"] = {"skipped": str(why)}
    summary = {"truth": result.truth, "track": {"straight_m": result.straight, "radius_m": result.radius},
               "lap_end_offset_m": {d: result.lap_end_offset(d) for d in ("cw", "ccw")},
               "runs_per_direction": args.runs, "methods": methods,
               "evaluated_on": "fresh laps (new seeds), not the calibration laps",
               "t_tests": tests, "elapsed_s": result.elapsed_s}
    if args.json:
        return summary
    return tables.format_track(result) + f"\n\n{result.elapsed_s:.1f} s"


def _case_json(case):
    out = {"name": case.name, "group": case.group}
    for m in ("measured", "true", "direct", "direct_engine", "mbo", "mbo_nominal"):
        out[m] = [float(v) for v in to_paper_units(getattr(case, m))]
    out["errors"] = {m: case.error(m) for m in ("direct", "direct_engine", "mbo", "mbo_nominal")}
    out["mbo_over_direct"] = case.ratio()
    out["mbo_over_direct_engine"] = case.ratio("direct_engine")
    return out


def _quadruped(args):
    setup = WalkSetup(floor=args.floor_mu if args.floor_mu is not None else args.floor, backlash=args.backlash,
                      knee_twist=args.knee_twist)
    if args.seeds > 1:
        return _quadruped_seeds(args, setup)
    result = quadruped_protocol(setup, seed=args.seed, maxiter=args.generations, progress=_progress(args))
    summary = _quadruped_json(result, args.seed)
    if args.json:
        return summary
    return tables.format_quadruped(result) + f"\n\n{result.elapsed_s:.1f} s"


def _quadruped_seeds(args, setup):
    study = seed_study(setup, seed=args.seed, seeds=args.seeds, maxiter=args.generations, progress=_progress(args))
    figures = study.to_dict()
    if not args.json:
        return tables.format_seed_study(figures)
    return {"per_seed": [{**_quadruped_json(r, s), "ratios": ratios}
                         for s, r, ratios in zip(study.seeds, study.results, figures["per_seed"], strict=True)],
            "summary": {key: figures[key] for key in ("seeds", "generations", "summary", "paired_tests")}}


def _quadruped_json(result, seed):
    """One protocol's figures, as ``odolab quadruped --json`` gives them."""
    setup = result.setup
    table2 = [c for c in result.cases if c.name.startswith("{")]
    table3 = [c for c in result.cases if not c.name.startswith("{")]
    return {
        "units": "displacements (x mm, y mm, θ degrees) in the start frame; errors against the truth",
        "floor_mu": setup.mu, "backlash_rad": setup.backlash, "knee_twist_rad": setup.knee_twist, "seed": seed,
        "training_samples": [{"name": log.name, "measured": [float(v) for v in to_paper_units(log.measured)]}
                             for log in result.training],
        "experiment1": [_case_json(c) for c in table2],
        "experiment2": [_case_json(c) for c in table3],
        "mbo_over_direct": result.mbo_over_direct,
        "mbo_over_direct_engine": result.mbo_over_direct_engine,
        "fitted_legs_minus_nominal": result.fit.moved(),
        "fitness_mm2": {"nominal": result.fit.nominal_fitness, "fitted": result.fit.fitness},
        "elapsed_s": result.elapsed_s,
    }


def _paper_car(args):
    p = paper_car(args.radius_m)
    c = p.calibration
    summary = {"E_b": c.E_b, "E_d": c.E_d, "alpha_deg": float(np.degrees(c.alpha)),
               "beta_deg": float(np.degrees(c.beta)), "radius_m": args.radius_m,
               "theta_cw_deg": p.theta_cw_deg, "theta_ccw_deg": p.theta_ccw_deg,
               "E_b_range_from_rounding": list(p.E_b_range), "published": {"E_b": 1.0351, "E_d": 1.0426},
               "rmse_rows": p.rmse_rows, "notes": list(p.notes)}
    if args.json:
        return summary
    return "\n".join([f"From Table 1 of paper 001 (ρ = {args.radius_m} m): α = {summary['alpha_deg']:+.3f}°, "
                      f"β = {summary['beta_deg']:+.3f}°, E_b = {c.E_b:.4f}, E_d = {c.E_d:.4f} "
                      "(Table 2: 1.0351, 1.0426)", "Notes:"] + [f"  - {n}" for n in p.notes])


def _student_edition(args):
    written = editions.write_student_edition(args.out_dir)
    return {"written": [str(p) for p in written]} if args.json else \
        f"the student edition: {len(written)} notebooks in {args.out_dir} (no solutions, no outputs)"


def _nbgrader_course(args):
    written = classroom.write_course(args.course_dir)
    if args.json:
        return {"course_dir": args.course_dir, "assignments": [p.parent.name for p in written]}
    return "\n".join([f"an nbgrader course in {args.course_dir}: {len(written)} assignments in source/, "
                      f"its secret in {classroom.SECRET_FILE} (keep it out of what students get)", "next, inside it:",
                      *(f"  nbgrader generate_assignment {p.parent.name}" for p in written)])


def _capstone_seeds(args):
    from odolab.course import assessment
    key = classroom.capstone_key(bytes.fromhex((Path(args.course_dir) / classroom.SECRET_FILE).read_text().strip()))
    seeds = {student: assessment.student_seed(key, student) for student in args.students}
    return seeds if args.json else "\n".join(["student_id,capstone_seed", *(f"{s},{n}" for s, n in seeds.items())])


def _tidy(args):
    paths = args.notebooks or sorted(editions.course_folder().glob("*.ipynb"))
    for path in paths:
        editions.write(editions.tidy(editions.read(path)), path)
    return {"tidied": [str(p) for p in paths]} if args.json else \
        f"{len(paths)} notebooks: solution cells hidden, without output, ignored by nbval"


def _bench_module():
    """``benchmarks/bench.py`` of the source checkout this package runs from (it is not installed)."""
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench.py"
    if not path.is_file():
        raise ValueError(f"odolab bench measures a source checkout: {path} is not there")
    spec = importlib.util.spec_from_file_location("odolab_bench", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _bench(args):
    bench = _bench_module()
    figures = bench.run(runs=args.runs, generations=args.generations, notebooks=not args.no_notebooks)
    args.failed = bool(figures["errors"])             # every figure is still printed; the status says so
    return figures if args.json else bench.format_report(figures)


def _dataset_folder(text):
    """A dataset folder, or the name of a recording the kit knows (``odolab data list``)."""
    if Path(text).is_dir():
        return Path(text)
    if text in datasets.names():
        return datasets.fetch(text)
    raise ValueError(f"DATASET {text!r} is neither a folder nor a known recording (see `odolab data list`)")


def _data_list(args):
    rows = [{"name": n, "shipped": datasets.packaged(n)} for n in datasets.names()]
    return rows if args.json else "\n".join(f"{r['name']}" + ("" if r["shipped"] else "  (downloaded on first use)")
                                            for r in rows)


def _data_path(args):
    if args.name not in datasets.names():
        raise ValueError(f"NAME {args.name!r} is not a known recording (see `odolab data list`)")
    path = str(datasets.fetch(args.name))
    return {"name": args.name, "path": path} if args.json else path


def _log(args):
    dataset = read_dataset(_dataset_folder(args.dataset_dir))
    c = recorded_experiments.calibrate(dataset, args.method)
    held = recorded_experiments.cross_validate(dataset, args.method) if args.cross_validate else None
    summary = {"dataset": dataset.name, "robot": dataset.metadata.robot, "method": args.method,
               "E_b": c.E_b, "E_d": c.E_d, "wheel_base_m": c.geometry.wheel_base,
               "wheel_diameters_m": list(c.geometry.wheel_diameters),
               "steering_offset_rad": c.geometry.steering_offset,
               "final_pos_rms_before_m": c.final_pos_rms_before,
               "final_pos_rms_after_m": c.final_pos_rms_after}
    if held:
        summary["held_out_rms_before_m"], summary["held_out_rms_after_m"] = held
    if args.json:
        return summary
    d = ", ".join(f"{x * 1000:.3f}" for x in c.geometry.wheel_diameters)
    text = (f"{dataset.name} ({dataset.metadata.robot}, {len(dataset.runs)} runs), {args.method}: "
            f"wheel base {c.geometry.wheel_base * 1000:.2f} mm, diameters {d} mm"
            + (f", steering offset {math.degrees(c.geometry.steering_offset):+.2f}°"
               if dataset.metadata.robot == "tricyc" else "")
            + f"\n  final position RMS over the runs: {c.final_pos_rms_before * 1000:.1f} mm before, "
            f"{c.final_pos_rms_after * 1000:.1f} mm after")
    if held:
        text += f"\n  on held-out runs: {held[0] * 1000:.1f} mm before, {held[1] * 1000:.1f} mm after"
    return text


def _command(sub, name, summary, description, example):
    """A subcommand with its one-line ``summary``, a ``description`` (default: the summary) and an example."""
    return sub.add_parser(name, help=summary, description=description or summary[0].upper() + summary[1:] + ".",
                          epilog=f"example: {example}")


def build_parser():
    """The argument parser of the ``odolab`` command."""
    from importlib.metadata import version
    parser = argparse.ArgumentParser(prog="odolab", description=__doc__.splitlines()[0], formatter_class=_HELP)
    parser.add_argument("--version", action="version", version=f"odolab {version('odolab')}")
    sub = parser.add_subparsers(dest="command", required=True)
    diameter = _number(10.0, 1000.0, "mm")
    base = _number(50.0, 3000.0, "mm")

    ls = _command(sub, "line-spin", "the TwinCAT paper's 1 m line and 1080° spin protocol",
                  "The differential-drive robot drives the 1 m line and spins 1080° each way; Eqs. (14)–(16) "
                  "correct its wheel diameter and wheel base, and the tests are repeated.",
                  "odolab line-spin --true-wheel-diameter-mm 99.2 --true-wheel-base-mm 561 --seed 5")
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
    ls.add_argument("--json", action="store_true", help="print one JSON object")
    ls.set_defaults(run=_line_spin)

    um = _command(sub, "umbmark", "UMBmark squares (Borenstein & Feng) on the same robot",
                  "Squares driven CW and CCW; the centres of gravity of their end points give E_b and E_d.",
                  "odolab umbmark --side-m 2 --runs 5 --json")
    um.add_argument("--true-right-wheel-diameter-mm", type=diameter, default=100.2, metavar="D")
    um.add_argument("--true-left-wheel-diameter-mm", type=diameter, default=99.8, metavar="D")
    um.add_argument("--true-wheel-base-mm", type=base, default=555.0, metavar="B")
    um.add_argument("--side-m", type=_number(0.5, 20.0, "m"), default=4.0)
    um.add_argument("--runs", type=_count(1, 20), default=5, help="runs per direction (default 5)")
    um.add_argument("--seed", type=_count(0, 2**32 - 1), default=0)
    um.add_argument("--json", action="store_true")
    um.set_defaults(run=_umbmark)

    lg = _command(sub, "log", "calibrate a recorded dataset (OptiOdom layout)",
                  "A real robot's recorded runs (a shipped recording or a folder in the OptiOdom layout) "
                  "calibrated by one method, with the end-position error before and after.",
                  "odolab log diff/square/230620202042 --method umbmark --cross-validate")
    lg.add_argument("dataset_dir", metavar="DATASET",
                    help="a folder <id>/ with <id>_metadata.csv, or a shipped recording's name (odolab data list)")
    lg.add_argument("--method", choices=tuple(RECORDED), default="least_squares")
    lg.add_argument("--cross-validate", action="store_true",
                    help="also fit without each CW/CCW pair (or run) and test on it")
    lg.add_argument("--json", action="store_true")
    lg.set_defaults(run=_log)

    da = _command(sub, "data", "the real robots' recordings the kit ships (OptiOdom)",
                  "The OptiOdom recordings the course uses: their names, and where they are.",
                  "odolab data path diff/square/230620202042")
    da_sub = da.add_subparsers(dest="data", required=True)
    dl = _command(da_sub, "list", "every recording's name", None, "odolab data list --json")
    dl.add_argument("--json", action="store_true")
    dl.set_defaults(run=_data_list)
    dp = _command(da_sub, "path", "the local folder of a recording (unpacked on first use)", None,
                  "odolab data path diff/square/230620202042")
    dp.add_argument("name", metavar="NAME", help="a name from `odolab data list`")
    dp.add_argument("--json", action="store_true")
    dp.set_defaults(run=_data_path)

    be = _command(sub, "bench", "time the protocols; simulation vs bare pymunk stepping",
                  "Each protocol, app and notebook timed in one run, as ratios to a baseline measured in the "
                  "same run; the solver's convergence; the notebooks need a source checkout.",
                  "odolab bench --runs 10 --no-notebooks --json")
    be.add_argument("--runs", type=_count(1, 200), default=30, help="track laps per direction")
    be.add_argument("--generations", type=_count(1, 1000), default=60,
                    help="generations of the quadruped's evolutionary search (default 60)")
    be.add_argument("--no-notebooks", action="store_true", help="do not time the notebooks")
    be.add_argument("--json", action="store_true")
    be.set_defaults(run=_bench)

    paper = _command(sub, "paper", "recompute a paper's corrections from its own tables", None,
                     "odolab paper car --json")
    paper_sub = paper.add_subparsers(dest="paper", required=True)
    tc = _command(paper_sub, "twincat", "Eqs. (14)–(16) from Tables 1–5 of the TwinCAT paper", None,
                  "odolab paper twincat --json")
    tc.add_argument("--json", action="store_true")
    tc.set_defaults(run=_paper_twincat)
    pc = _command(paper_sub, "car", "Eqs. (8)–(9) from Table 1 of the car-like paper", None,
                  "odolab paper car --radius-m 0.7554")
    pc.add_argument("--radius-m", type=_number(0.1, 100.0, "m"), default=PAPER_RADIUS)
    pc.add_argument("--json", action="store_true")
    pc.set_defaults(run=_paper_car)

    tr = _command(sub, "track", "the car-like robot on the stadium track, CW and CCW",
                  "The car's servo calibrated, then laps each way; every method's E_b and E_d, judged on fresh "
                  "laps, with paired tests.",
                  "odolab track --true-eb 1.02 --true-ed 0.98 --runs 10 --noise none")
    tr.add_argument("--true-eb", type=_number(0.8, 1.2, ""), default=1.0351, metavar="X",
                    help="true tread / nominal tread (default: the paper's 1.0351)")
    tr.add_argument("--true-ed", type=_number(0.8, 1.2, ""), default=1.0426, metavar="Y",
                    help="true D_R / D_L (default: the paper's 1.0426)")
    tr.add_argument("--straight-m", type=_within(STADIUM["straight"]), default=1.5, metavar="L")
    tr.add_argument("--radius-m", type=_within(STADIUM["radius"]), default=0.75, metavar="R",
                    help="the bends' radius; at least what the steering reaches (0.64 m for the paper's car)")
    tr.add_argument("--runs", type=_count(1, 200), default=30, metavar="N", help="runs per direction")
    tr.add_argument("--speed-mps", type=_within(STADIUM["speed"]), default=1.0, metavar="V")
    tr.add_argument("--noise", choices=("none", "default"), default="default")
    tr.add_argument("--steering-offset-deg", type=_number(-10.0, 10.0, "°"), default=0.0)
    tr.add_argument("--orientation", choices=("stargazer", "gyro"), default="stargazer",
                    help="where the orientation errors come from")
    tr.add_argument("--seed", type=_count(0, 2**32 - 1), default=0, metavar="S")
    tr.add_argument("--json", action="store_true")
    tr.set_defaults(run=_track)

    co = _command(sub, "course", "the course's editions", None, "odolab course student-edition my-class")
    co_sub = co.add_subparsers(dest="course", required=True)
    se = _command(co_sub, "student-edition", "write the notebooks as a class receives them",
                  "The course's notebooks with every solution removed and every output cleared.",
                  "odolab course student-edition my-class")
    se.add_argument("out_dir", metavar="OUT_DIR", help="a new or empty folder")
    se.add_argument("--json", action="store_true")
    se.set_defaults(run=_student_edition)
    ng = _command(co_sub, "nbgrader", "write the course as an nbgrader course (source/ and its config)",
                  "An nbgrader course from the same notebooks: answer regions, locked autograded tests with "
                  "hidden cases drawn from a fresh course secret.",
                  "odolab course nbgrader odometry-2027")
    ng.add_argument("course_dir", metavar="COURSE_DIR", help="a new or empty folder")
    ng.add_argument("--json", action="store_true")
    ng.set_defaults(run=_nbgrader_course)
    cs = _command(co_sub, "seeds", "each student's capstone seed, to hand out (CSV)", None,
                  "odolab course seeds odometry-2027 alice bob")
    cs.add_argument("course_dir", metavar="COURSE_DIR", help="a course written by `odolab course nbgrader`")
    cs.add_argument("students", nargs="+", metavar="STUDENT_ID", help="nbgrader's student ids")
    cs.add_argument("--json", action="store_true")
    cs.set_defaults(run=_capstone_seeds)
    td = _command(co_sub, "tidy", "hide the solution cells of the full edition and drop their output", None,
                  "odolab course tidy notebooks/03_car_on_the_track.ipynb")
    td.add_argument("notebooks", nargs="*", metavar="NOTEBOOK", help="default: every notebook of the course")
    td.add_argument("--json", action="store_true")
    td.set_defaults(run=_tidy)

    qd = _command(sub, "quadruped", "the quadruped paper: direct calibration vs model-based odometry",
                  "The quadruped walks the paper's training and test walks; its legs are fitted by evolution "
                  "(MBO) and compared with the direct speed maps.",
                  "odolab quadruped --generations 15 --seeds 3")
    qd.add_argument("--floor", choices=sorted(FLOORS), default="carpet", help="a named floor (default carpet)")
    qd.add_argument("--floor-mu", type=_number(0.01, 2.0, ""), metavar="M",
                    help="friction coefficient of the floor (overrides --floor)")
    qd.add_argument("--generations", type=_count(1, 1000), default=60, metavar="G",
                    help="generations of the evolutionary search (default 60)")
    qd.add_argument("--backlash", type=_number(0.0, 0.1, "rad"), default=WalkSetup.backlash, metavar="RAD",
                    help="each joint gearbox's play, which MBO's leg model lacks (0: none)")
    qd.add_argument("--knee-twist", type=_number(-0.3, 0.3, "rad"), default=WalkSetup.knee_twist, metavar="RAD",
                    help="each knee axis's twist about its upper leg, which MBO's leg model lacks (0: none)")
    qd.add_argument("--seed", type=_count(0, 2**32 - 1), default=0, metavar="S")
    qd.add_argument("--seeds", type=_count(1, 100), default=1, metavar="N",
                    help="run the protocol for N seeds from --seed: each ratio per seed, its median and range, "
                         "and a Wilcoxon test per walk group")
    qd.add_argument("--json", action="store_true")
    qd.set_defaults(run=_quadruped)
    _with_defaults(parser)
    return parser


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


def main(argv=None):
    """Run the command line; return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        out = args.run(args)
    except ValueError as err:
        parser.exit(2, f"odolab: error: {err}\n")
    try:
        print(json.dumps(out, indent=2) if args.json else out, flush=True)
    except BrokenPipeError:                        # `odolab … | head`: the reader has all it wanted
        sys.stdout = open(os.devnull, "w")         # (Python's advice: no second error at exit)
    return 1 if getattr(args, "failed", False) else 0
