"""The command line: JSON keys, tables, and one-line errors with exit status 2."""
import argparse
import functools
import json
import shlex
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from odolab.cli import build_parser, main


def _run(*args):
    return subprocess.run([sys.executable, "-m", "odolab", *args], capture_output=True, text=True)


def test_paper_twincat_json(capsys):
    assert main(["paper", "twincat", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["scale_factor_mm_per_inc_before"] == pytest.approx(0.015340, abs=5e-7)
    assert out["scale_factor_mm_per_inc_after"] == pytest.approx(0.015498, abs=5e-7)
    assert out["wheel_base_mm_after"] == pytest.approx(545.38, abs=0.05)


def test_line_spin_json_recovers_other_values(capsys):
    assert main(["line-spin", "--true-wheel-diameter-mm", "99.2", "--true-wheel-base-mm", "561",
                 "--seed", "5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("calibrated_wheel_diameter_mm", "calibrated_wheel_base_mm", "linear_error_pct_before",
                "linear_error_pct_after", "angular_error_pct_before", "angular_error_pct_after",
                "elapsed_s"):
        assert key in out
    assert out["calibrated_wheel_diameter_mm"] == pytest.approx(99.2, abs=0.1)
    assert out["calibrated_wheel_base_mm"] == pytest.approx(561.0, abs=0.5)
    assert out["linear_error_pct_before"] == pytest.approx(100 * (1 - 99.2 / 100) / (99.2 / 100), abs=0.15)
    assert abs(out["linear_error_pct_after"]) < 0.1 and abs(out["angular_error_pct_after"]) < 0.1   # two graduations


@pytest.mark.parametrize("args, needle", [
    (["line-spin", "--true-wheel-diameter-mm", "-3"], "--true-wheel-diameter-mm"),
    (["line-spin", "--true-wheel-diameter-mm", "0"], "--true-wheel-diameter-mm"),
    (["line-spin", "--true-wheel-base-mm", "nan"], "--true-wheel-base-mm"),
    (["line-spin", "--runs", "0"], "--runs"),
    (["line-spin", "--frobnicate"], "unrecognized arguments"),
    (["paper", "nonsense"], "invalid choice"),
])
def test_bad_input_is_one_line_and_exit_2(args, needle):
    proc = _run(*args)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    last = proc.stderr.strip().splitlines()[-1]
    assert needle in last


def test_library_value_errors_become_one_line_messages():
    """Wheels three times nominal: Eq. (15) cannot correct −66 %, and says so in one line."""
    proc = _run("line-spin", "--true-wheel-diameter-mm", "300", "--runs", "1")
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines() == [proc.stderr.strip()]
    assert "error_fraction" in proc.stderr


def test_track_json_has_every_method(capsys):
    assert main(["track", "--runs", "2", "--noise", "none", "--straight-m", "2.5", "--radius-m", "0.7",
                 "--true-eb", "0.97", "--true-ed", "1.03", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["truth"] == {"E_b": pytest.approx(0.97), "E_d": pytest.approx(1.03)}
    assert set(out["methods"]) == {"uncalibrated", "small_angle", "paper", "exact", "least_squares", "gyro_exact"}
    assert set(out["lap_end_offset_m"]) == {"cw", "ccw"}
    assert all(abs(v) < 0.3 for v in out["lap_end_offset_m"].values())

    assert set(out["t_tests"]) == {"small_angle_vs_paper", "exact_vs_paper"}
    for m in out["methods"].values():
        assert {"E_b", "E_d", "position_rmse_m", "orientation_rmse_deg"} <= set(m)
    assert out["methods"]["exact"]["E_b"] == pytest.approx(0.97, abs=1e-3)
    assert out["methods"]["exact"]["E_d"] == pytest.approx(1.03, abs=1e-3)
    assert out["elapsed_s"] > 0


def test_track_refuses_a_bend_tighter_than_the_steering_reaches(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["track", "--runs", "1", "--noise", "none", "--radius-m", "0.6"])
    assert exit_.value.code == 2 and "radius must be in [0.64" in capsys.readouterr().err


def test_paper_car_json(capsys):
    assert main(["paper", "car", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["E_b"] == pytest.approx(1.0356, abs=1e-4)
    assert out["alpha_deg"] == pytest.approx(6.4, abs=1e-9)
    assert out["radius_m"] == 0.75
    assert out["rmse_rows"]["before"]["sqrt_sum_of_squares"] == pytest.approx(1.69, abs=0.005)


@pytest.mark.parametrize("args, needle", [
    (["track", "--radius-m", "-1"], "--radius-m"),
    (["track", "--true-eb", "0"], "--true-eb"),
    (["track", "--runs", "0"], "--runs"),
    (["track", "--noise", "loud"], "--noise"),
])
def test_track_bad_input(args, needle):
    proc = _run(*args)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert needle in proc.stderr.strip().splitlines()[-1]


def test_bench_reports_ratios_measured_in_one_run_and_survives_a_failing_part(monkeypatch, capsys):
    """One part raises (as notebook 05's download did offline): its error is reported in one line, every
    other figure is still printed as JSON, and the exit status says that something failed.
    """
    from odolab.cli import commands
    bench = commands._bench_module()

    def offline():
        raise ConnectionError("Failed to resolve 'raw.githubusercontent.com'\n(a long traceback)")
    monkeypatch.setattr(bench, "_quadruped_steps", offline)
    monkeypatch.setattr(bench, "REPEAT", 1)                 # one of each: the figures' shape is tested here,
    monkeypatch.setattr(bench, "APP_REPEAT", 1)             # not their best, and one run of each test
    monkeypatch.setattr(bench, "line_spin_protocol", functools.partial(bench.line_spin_protocol, runs=1))
    monkeypatch.setattr(commands, "_bench_module", lambda: bench)
    # the convergence figures themselves are tested in test_convergence.py; here the one world's dt
    def figures(runs, generations):
        dt = bench.World(dt=0.01).dt
        return {name: dt for name in bench.CONVERGENCE_BOUNDS}, [types.SimpleNamespace(true=np.array([dt, 0.0, 0.0]))]
    monkeypatch.setattr(bench, "convergence_figures", figures)
    assert main(["bench", "--runs", "2", "--generations", "2", "--no-notebooks", "--json"]) == 1
    figures = json.loads(capsys.readouterr().out)
    assert figures["errors"] == {"quadruped_steps": "ConnectionError: Failed to resolve 'raw.githubusercontent.com'"}
    assert figures["robot_steps_per_s"]["quadruped"] is None and figures["over_bare_pymunk"]["quadruped"] is None
    for robot in ("diffdrive", "carlike"):
        rate, bare = figures["robot_steps_per_s"][robot], figures["bare_pymunk_steps_per_s"][robot]
        assert rate > 0 and bare > 0
        assert figures["over_bare_pymunk"][robot] == pytest.approx(bare / rate)
    assert figures["track_protocol_s"] > figures["track_laps_s"] > 0
    assert figures["quadruped_s"] > 0 and figures["widget_interaction_s"] > 0
    for app in ("drive", "line_spin", "track", "walk", "capstone", "capstone_car"):   # a preview: the twin, no physics
        assert 0 < figures["widget_preview_s"][app] < figures["widget_run_s"][app]
    for robot in ("diffdrive", "carlike"):
        assert figures["over_kinematic"][robot] > 0
        assert figures["kinematic_s"]["line_spin" if robot == "diffdrive" else "track_protocol"] > 0
    assert "FAILED quadruped_steps: ConnectionError" in bench.format_report(figures)
    converged = figures["convergence"]
    assert set(converged["shift"]) == set(bench.CONVERGENCE_BOUNDS)
    assert converged["shift"]["track_exact_E_b"] == pytest.approx(0.005)     # the step halved: 0.01 → 0.005
    assert converged["quadruped_walks"]["rms_mm"] == pytest.approx(5.0)      # the walk's end moved by as much
    assert "track_exact_E_b" in bench.format_report(figures)


def test_log_json_on_a_real_square(capsys):
    from odolab.recordings import datasets
    folder = datasets.fetch("diff/square/230620202042")
    assert main(["log", str(folder), "--method", "umbmark", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("E_b", "E_d", "wheel_base_m", "wheel_diameters_m", "final_pos_rms_before_m",
                "final_pos_rms_after_m"):
        assert key in out
    assert len(out["wheel_diameters_m"]) == 2
    assert out["final_pos_rms_after_m"] < out["final_pos_rms_before_m"] / 4


def test_log_bad_folder_is_one_line(tmp_path):
    proc = _run("log", "/nonexistent/dataset")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "neither a folder nor a known recording" in proc.stderr.strip().splitlines()[-1]
    proc = _run("log", str(tmp_path))                                # a folder, but not a dataset
    assert proc.returncode == 2 and "metadata file not found" in proc.stderr.strip().splitlines()[-1]


def test_version_and_the_shipped_recordings(capsys):
    from importlib.metadata import version
    run = _run("--version")
    assert run.returncode == 0 and run.stdout.strip() == f"odolab {version('odolab')}"
    assert main(["data", "list", "--json"]) == 0
    names = [row["name"] for row in json.loads(capsys.readouterr().out)]
    assert "diff/square/230620202042" in names
    assert main(["data", "path", "diff/square/230620202042"]) == 0
    folder = capsys.readouterr().out.strip()
    assert (Path(folder) / "230620202042_metadata.csv").is_file()
    assert main(["log", "diff/square/230620202042", "--json"]) == 0           # a shipped name, not a folder
    assert json.loads(capsys.readouterr().out)["dataset"] == "230620202042"
    bad = _run("data", "path", "diff/nothing/1")
    assert bad.returncode == 2 and "not a known recording" in bad.stderr and "Traceback" not in bad.stderr


def test_a_closed_pipe_ends_quietly():
    run = subprocess.run(f"{sys.executable} -m odolab paper car --json | head -c 20", shell=True,
                         capture_output=True, text=True)
    assert run.returncode == 0 and run.stdout.startswith("{") and run.stderr == ""


def test_help_gives_the_defaults():
    run = _run("track", "--help")
    assert run.returncode == 0 and "(default: 0.75)" in run.stdout and "(default: 30)" in run.stdout


def test_umbmark_json_says_its_truth_seed_and_time(capsys):
    assert main(["umbmark", "--runs", "1", "--side-m", "1", "--seed", "4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["seed"] == 4 and out["elapsed_s"] > 0 and set(out["truth"]) == {"wheel_diameters_mm", "wheel_base_mm"}


def _subcommands(parser, path=()):
    """(command words, parser) for every subcommand, groups included."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield (*path, name), sub
                yield from _subcommands(sub, (*path, name))


def test_every_subcommand_has_a_description_and_an_example_that_parses():
    commands = list(_subcommands(build_parser()))
    assert len(commands) >= 17
    for words, sub in commands:
        assert sub.description and sub.description[0].isupper(), words
        assert sub.epilog.startswith("example: odolab "), words
        example = shlex.split(sub.epilog.removeprefix("example: odolab "))
        assert tuple(example[:len(words)]) == words, (words, example)
        build_parser().parse_args(example)           # argparse exits on an example that does not parse


def test_help_says_what_each_registered_method_fits():
    """The registry's labels (they were in no table, legend or help) name every method's fit."""
    from odolab.calibration.registry import RECORDED, TRACK
    for command, family in (("track", TRACK), ("log", RECORDED)):
        text = " ".join(_run(command, "--help").stdout.split())
        for name, entry in family.items():
            assert f"{name}: {entry.label}" in text, (command, name)


def test_help_shows_the_example():
    run = _run("log", "--help")
    assert run.returncode == 0 and "example: odolab log diff/square/" in run.stdout


def test_every_progress_bar_is_labelled():
    """Each tqdm bar the kit shows says what it counts (``desc``), not a bare counter."""
    import ast

    import odolab
    calls = []
    for path in Path(odolab.__file__).parent.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", "")) == "tqdm":
                calls.append((path.name, {k.arg for k in node.keywords}))
    assert {name for name, _ in calls} >= {"drive.py", "mbo.py"}    # the one drive loop's, MBO's search
    assert all("desc" in keywords for _, keywords in calls), calls


@pytest.mark.parametrize("option, name", [("--straight-m", "straight"), ("--radius-m", "radius"),
                                          ("--speed-mps", "speed")])
def test_the_track_command_takes_the_ranges_the_library_declares(option, name):
    """One declaration (``tracks.STADIUM``): the command line refuses just outside it, as the
    library does, and says the range.
    """
    from odolab import tracks
    allowed = tracks.STADIUM[name]
    with pytest.raises(ValueError, match=name):                 # the track itself refuses it too
        tracks.stadium(**{name: allowed.high * 1.01})
    proc = _run("track", option, f"{allowed.high * 1.01:g}", "--runs", "1")
    assert proc.returncode == 2 and f"{allowed.high:g}" in proc.stderr and "Traceback" not in proc.stderr
    parser = build_parser()
    assert parser.parse_args(["track", option, f"{allowed.high:g}"]) is not None


def test_every_result_gives_its_json_through_one_to_dict():
    """What ``--json`` prints is the result's own ``to_dict()`` (the CLI adds only what it was
    asked: seeds, the truth it was given); every one is strict JSON, no NaN.
    """
    from odolab.calibration import twincat
    from odolab.calibration.carlike import paper_car
    from odolab.calibration.result import Calibration
    from odolab.experiments import line_spin_protocol
    from odolab.experiments.track import track_protocol
    from odolab.kinematics.geometry import DiffDriveGeometry
    results = [twincat.paper_corrections(), paper_car(0.8),
               track_protocol(runs=2, noise="none", model="kinematic"),
               line_spin_protocol(DiffDriveGeometry(0.1002, 0.1002, 0.552), runs=1, model="kinematic")]
    for result in results:
        json.dumps(result.to_dict(), allow_nan=False)
    assert results[1].to_dict()["radius_m"] == 0.8
    assert results[2].to_dict()["runs_per_direction"] == 2 and results[3].to_dict()["runs"] == 1
    assert Calibration("m", 1.0, None, None).to_dict() == {
        "method": "m", "E_b": 1.0, "E_d": None, "final_pos_rms_before_m": None, "final_pos_rms_after_m": None}


def test_the_clis_json_is_the_results_own(capsys):
    from odolab.calibration import twincat
    from odolab.calibration.carlike import paper_car
    for words, result in ((["paper", "car", "--radius-m", "0.8"], paper_car(0.8)),
                          (["paper", "twincat"], twincat.paper_corrections())):
        assert main([*words, "--json"]) == 0
        assert json.loads(capsys.readouterr().out) == json.loads(json.dumps(result.to_dict()))


@pytest.mark.parametrize("words, option, outside, allowed", [
    (["track"], "--steering-offset-deg", "12", "[-11.4592, 11.4592] °"),   # Steering's ±0.2 rad
    (["track"], "--true-eb", "2.5", "(0.5, 2]"),                           # CarGeometry.with_errors'
    (["line-spin"], "--true-wheel-base-mm", "10", "[50, 3000] mm"),       # DiffDriveGeometry's, in mm
    (["quadruped"], "--floor-mu", "0", "(0, 2]"),                          # a floor's μ
])
def test_the_command_line_takes_the_ranges_the_library_declares_in_its_units(words, option, outside, allowed):
    """The options' ranges were typed again in the parser (±10° where the servo takes ±11.46°,
    E_b in [0.8, 1.2] where the car takes (0.5, 2], μ from 0.01): now read from the library.
    """
    proc = _run(*words, option, outside)
    assert proc.returncode == 2 and allowed in proc.stderr and "Traceback" not in proc.stderr


def test_the_track_commands_defaults_are_the_papers_table_2_and_the_protocols():
    import inspect

    from odolab.calibration.carlike import PAPER_TABLE2
    from odolab.experiments.track import track_protocol
    args = build_parser().parse_args(["track"])
    defaults = inspect.signature(track_protocol).parameters
    assert (args.true_eb, args.true_ed) == PAPER_TABLE2["proposed"] == (defaults["E_b"].default,
                                                                       defaults["E_d"].default)
