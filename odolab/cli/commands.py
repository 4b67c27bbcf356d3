"""What each subcommand of ``odolab`` does: one function per subcommand, given the parsed arguments.

Each returns a JSON-ready object with ``--json`` (the result's own ``to_dict()``, with what
the command was asked: its seed, the truth it was given) and text without; a ValueError becomes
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
from odolab.course import classroom, editions, tables
from odolab.experiments import line_spin_protocol, umbmark_experiment
from odolab.experiments import recorded as recorded_experiments
from odolab.experiments.quadruped import quadruped_protocol
from odolab.experiments.seeds import seed_study
from odolab.experiments.track import track_protocol
from odolab.experiments.walks import WalkSetup
from odolab.kinematics.geometry import DiffDriveGeometry
from odolab.recordings import datasets
from odolab.recordings.optiodom import read_dataset


def _progress(args):
    """Show progress bars on a terminal, never in --json mode or into a pipe."""
    return not args.json and sys.stderr.isatty()


def line_spin(args):
    """``odolab line-spin``: the TwinCAT paper's protocol on the robot the options describe."""
    true = DiffDriveGeometry(args.true_right_wheel_diameter_mm / 1000 if args.true_right_wheel_diameter_mm
                             else args.true_wheel_diameter_mm / 1000,
                             args.true_left_wheel_diameter_mm / 1000 if args.true_left_wheel_diameter_mm
                             else args.true_wheel_diameter_mm / 1000,
                             args.true_wheel_base_mm / 1000)
    result = line_spin_protocol(true, runs=args.runs, seed=args.seed, progress=_progress(args))
    summary = {**result.to_dict(), "seed": args.seed}
    if args.json:
        return summary
    text = [tables.format_test(title, table) for title, table in result.tables()]
    text.append(f"Calibrated: wheel diameter {summary['calibrated_wheel_diameter_mm']:.2f} mm "
                f"(true {true.mean_wheel_diameter * 1000:.2f}), wheel base "
                f"{summary['calibrated_wheel_base_mm']:.2f} mm (true {true.wheel_base * 1000:.2f}); "
                f"{result.elapsed_s:.1f} s")
    return "\n\n".join(text)


def paper_twincat(args):
    """``odolab paper twincat``: Eqs. (14)–(16) recomputed from the paper's own tables."""
    p = twincat.paper_corrections()
    summary = p.to_dict()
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
    """``odolab umbmark``: UMBmark's squares each way, the correction, and the squares again."""
    true = DiffDriveGeometry(args.true_right_wheel_diameter_mm / 1000,
                             args.true_left_wheel_diameter_mm / 1000,
                             args.true_wheel_base_mm / 1000)
    start = time.perf_counter()
    run = umbmark_experiment(true, side=args.side_m, runs=args.runs, seed=args.seed,
                             progress=_progress(args))
    elapsed = time.perf_counter() - start
    est = run.estimate
    before, after = run.final_pos_rms_before, run.final_pos_rms_after
    summary = {**run.to_dict(),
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
    """``odolab track``: the car's servo calibrated, laps each way, every track method judged."""
    result = track_protocol(args.true_eb, args.true_ed, straight=args.straight_m, radius=args.radius_m,
                            runs=args.runs, speed=args.speed_mps, noise=args.noise, seed=args.seed,
                            steering_offset=np.radians(args.steering_offset_deg),
                            orientation=args.orientation, progress=_progress(args))
    summary = result.to_dict()
    if args.json:
        return summary
    return tables.format_track(result) + f"\n\n{result.elapsed_s:.1f} s"


def quadruped(args):
    """``odolab quadruped``: the quadruped paper's protocol, for one seed or (``--seeds``) several."""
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
    return {**result.to_dict(), "seed": seed}


def paper_car(args):
    """``odolab paper car``: Table 2's E_b and E_d recomputed from Table 1 of the car paper."""
    p = paper_car_corrections(args.radius_m)
    c = p.calibration
    summary = p.to_dict()
    if args.json:
        return summary
    return "\n".join([f"From Table 1 of paper 001 (ρ = {args.radius_m} m): α = {summary['alpha_deg']:+.3f}°, "
                      f"β = {summary['beta_deg']:+.3f}°, E_b = {c.E_b:.4f}, E_d = {c.E_d:.4f} "
                      "(Table 2: 1.0351, 1.0426)", "Notes:"] + [f"  - {n}" for n in p.notes])


def student_edition(args):
    """``odolab course student-edition``: the notebooks without solutions or outputs."""
    written = editions.write_student_edition(args.out_dir)
    return {"written": [str(p) for p in written]} if args.json else \
        f"the student edition: {len(written)} notebooks in {args.out_dir} (no solutions, no outputs)"


def nbgrader_course(args):
    """``odolab course nbgrader``: the course as an nbgrader course folder."""
    written = classroom.write_course(args.course_dir)
    if args.json:
        return {"course_dir": args.course_dir, "assignments": [p.parent.name for p in written]}
    return "\n".join([f"an nbgrader course in {args.course_dir}: {len(written)} assignments in source/, "
                      f"its secret in {classroom.SECRET_FILE} (keep it out of what students get)", "next, inside it:",
                      *(f"  nbgrader generate_assignment {p.parent.name}" for p in written)])


def capstone_seeds(args):
    """``odolab course capstone-seeds``: each student's capstone seed, from the class secret."""
    from odolab.course import assessment
    key = classroom.capstone_key(bytes.fromhex((Path(args.course_dir) / classroom.SECRET_FILE).read_text().strip()))
    seeds = {student: assessment.student_seed(key, student) for student in args.students}
    return seeds if args.json else "\n".join(["student_id,capstone_seed", *(f"{s},{n}" for s, n in seeds.items())])


def tidy(args):
    """``odolab course tidy``: executed notebooks stripped of what changes from run to run."""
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
    """``odolab bench``: the kit's speed as ratios measured in one run."""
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
    """``odolab data list``: the shipped recordings' names."""
    rows = [{"name": n, "shipped": datasets.packaged(n)} for n in datasets.names()]
    return rows if args.json else "\n".join(f"{r['name']}" + ("" if r["shipped"] else "  (downloaded on first use)")
                                            for r in rows)


def data_path(args):
    """``odolab data path``: where a shipped recording is on this machine."""
    if args.name not in datasets.names():
        raise ValueError(f"NAME {args.name!r} is not a known recording (see `odolab data list`)")
    path = str(datasets.fetch(args.name))
    return {"name": args.name, "path": path} if args.json else path


def log(args):
    """``odolab log``: a registered recorded-run method fitted to a recording (OptiOdom layout)."""
    dataset = read_dataset(_dataset_folder(args.dataset_dir))
    c = recorded_experiments.calibrate(dataset, args.method)
    held = recorded_experiments.cross_validate(dataset, args.method) if args.cross_validate else None
    summary = {"dataset": dataset.name, "robot": dataset.metadata.robot, **c.to_dict(),
               "wheel_base_m": c.geometry.wheel_base, "wheel_diameters_m": list(c.geometry.wheel_diameters),
               "steering_offset_rad": c.geometry.steering_offset}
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
