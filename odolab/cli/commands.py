"""What each subcommand of ``odolab`` does: one function per subcommand, given the parsed arguments.

Each returns a JSON-ready object with ``--json`` and text without; a ValueError becomes
:func:`odolab.cli.main`'s one-line message.  The options and their ranges are in
:mod:`odolab.cli.parser`.
"""
from __future__ import annotations

import importlib.util
import math
import sys
import time
from pathlib import Path

import numpy as np

from odolab.calibration import twincat
from odolab.calibration.carlike import paper_car as paper_car_corrections
from odolab.calibration.mbo import to_paper_units
from odolab.course import classroom, editions, tables
from odolab.experiments import line_spin_protocol, umbmark_experiment
from odolab.experiments import recorded as recorded_experiments
from odolab.experiments.quadruped import quadruped_protocol
from odolab.experiments.seeds import seed_study
from odolab.experiments.track import track_protocol
from odolab.experiments.walks import WalkSetup
from odolab.kinematics.geometry import DiffDriveGeometry, scale_factor
from odolab.recordings import datasets
from odolab.recordings.optiodom import read_dataset
from odolab.sensors import INCREMENTS_PER_REV_TWINCAT


def _progress(args):
    """Show progress bars on a terminal, never in --json mode or into a pipe."""
    return not args.json and sys.stderr.isatty()


def line_spin(args):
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


def paper_twincat(args):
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


def umbmark(args):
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


def track(args):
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


def quadruped(args):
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


def paper_car(args):
    p = paper_car_corrections(args.radius_m)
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


def student_edition(args):
    written = editions.write_student_edition(args.out_dir)
    return {"written": [str(p) for p in written]} if args.json else \
        f"the student edition: {len(written)} notebooks in {args.out_dir} (no solutions, no outputs)"


def nbgrader_course(args):
    written = classroom.write_course(args.course_dir)
    if args.json:
        return {"course_dir": args.course_dir, "assignments": [p.parent.name for p in written]}
    return "\n".join([f"an nbgrader course in {args.course_dir}: {len(written)} assignments in source/, "
                      f"its secret in {classroom.SECRET_FILE} (keep it out of what students get)", "next, inside it:",
                      *(f"  nbgrader generate_assignment {p.parent.name}" for p in written)])


def capstone_seeds(args):
    from odolab.course import assessment
    key = classroom.capstone_key(bytes.fromhex((Path(args.course_dir) / classroom.SECRET_FILE).read_text().strip()))
    seeds = {student: assessment.student_seed(key, student) for student in args.students}
    return seeds if args.json else "\n".join(["student_id,capstone_seed", *(f"{s},{n}" for s, n in seeds.items())])


def tidy(args):
    paths = args.notebooks or sorted(editions.course_folder().glob("*.ipynb"))
    for path in paths:
        editions.write(editions.tidy(editions.read(path)), path)
    return {"tidied": [str(p) for p in paths]} if args.json else \
        f"{len(paths)} notebooks: solution cells hidden, without output, ignored by nbval"


def _bench_module():
    """``benchmarks/bench.py`` of the source checkout this package runs from (it is not installed)."""
    path = Path(__file__).resolve().parents[2] / "benchmarks" / "bench.py"
    if not path.is_file():
        raise ValueError(f"odolab bench measures a source checkout: {path} is not there")
    spec = importlib.util.spec_from_file_location("odolab_bench", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def bench(args):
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


def data_list(args):
    rows = [{"name": n, "shipped": datasets.packaged(n)} for n in datasets.names()]
    return rows if args.json else "\n".join(f"{r['name']}" + ("" if r["shipped"] else "  (downloaded on first use)")
                                            for r in rows)


def data_path(args):
    if args.name not in datasets.names():
        raise ValueError(f"NAME {args.name!r} is not a known recording (see `odolab data list`)")
    path = str(datasets.fetch(args.name))
    return {"name": args.name, "path": path} if args.json else path


def log(args):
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
