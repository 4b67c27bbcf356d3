"""Recorded runs: the OptiOdom layout read and validated, simulated runs exported, calibrated."""
import shutil
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from odolab.experiments import recorded, umbmark_experiment
from odolab.kinematics.geometry import DiffDriveGeometry
from odolab.recordings import datasets, optiodom

SQUARES = [datasets.fetch(n) for n in datasets.names() if n.startswith("diff/square/")]
"""The three square recordings, as the package ships them (or as ODOLAB_DATA overrides them)."""


@pytest.mark.parametrize("folder", SQUARES, ids=lambda p: p.name)
def test_umbmark_lowers_the_final_error_several_times_on_real_squares(folder):
    ds = optiodom.read_dataset(folder)
    result = recorded.calibrate(ds, "umbmark")
    assert result.final_pos_rms_before > 0.015                   # centimetres before
    assert result.final_pos_rms_after < result.final_pos_rms_before / 4
    assert result.final_pos_rms_after < 0.008                    # millimetres after


def test_umbmark_finds_one_physical_robot_up_to_the_common_scale():
    """Nominal b 0.200/0.205 and D 0.084/0.085: the estimates agree as b/D, not as b."""
    found = [recorded.calibrate(optiodom.read_dataset(f), "umbmark").geometry for f in SQUARES]
    ratios = [g.wheel_base / np.mean(g.wheel_diameters) for g in found]
    assert max(ratios) - min(ratios) < 0.01 * np.mean(ratios)
    bases = [g.wheel_base for g in found]
    assert max(bases) - min(bases) > 0.002                       # the scale the square cannot see


def test_least_squares_does_at_least_as_well_as_umbmark_on_held_out_runs():
    """Every run predicted by a fit without its CW/CCW pair, pooled over the square recordings."""
    held = recorded.compare_held_out([optiodom.read_dataset(f) for f in SQUARES])
    assert sum(len(e) for e in held.errors["umbmark"].values()) == 6 * len(SQUARES)
    assert held.rms("least_squares") <= held.rms("umbmark") < 0.008
    before = np.vstack([recorded.held_out_errors(optiodom.read_dataset(f), "umbmark")[0] for f in SQUARES])
    assert held.rms("least_squares") < np.sqrt(np.mean(np.sum(before ** 2, axis=1))) / 4


def test_line_spin_on_the_ivanjko_path():
    ds = optiodom.read_dataset(datasets.fetch("diff/ivanjko/250620201618"))
    g = recorded.calibrate(ds, "line_spin").geometry
    assert 0.195 < g.wheel_base < 0.206 and 0.083 < g.wheel_diameters[0] < 0.0845


def test_least_squares_calibrates_the_tricycle():
    for folder in [datasets.fetch(n) for n in datasets.names() if n.startswith("tricyc/square/")]:
        result = recorded.calibrate(optiodom.read_dataset(folder), "least_squares")
        assert result.final_pos_rms_after < result.final_pos_rms_before / 5


def test_simulated_runs_exported_and_read_back_calibrate_the_same(tmp_path):
    true = DiffDriveGeometry(0.1003, 0.0997, 0.556)
    run = umbmark_experiment(true, side=1.0, runs=2, seed=1)
    metadata, runs = optiodom.from_drive_logs(run.logs, DiffDriveGeometry(), 20480, side=1.0)
    memory = optiodom.Dataset("sim", "memory", metadata, runs)
    folder = optiodom.write_dataset(tmp_path, "sim", metadata, runs)
    disk = optiodom.read_dataset(folder)
    for method in ("umbmark", "heading_inversion", "least_squares"):
        a, b = recorded.calibrate(memory, method), recorded.calibrate(disk, method)
        assert a.geometry.wheel_base == pytest.approx(b.geometry.wheel_base, rel=1e-12)
        assert np.allclose(a.geometry.wheel_diameters, b.geometry.wheel_diameters, rtol=1e-12)
    assert recorded.calibrate(disk, "umbmark").geometry.wheel_base == pytest.approx(0.556, abs=0.002)


def _copy(tmp_path):
    src = SQUARES[0]
    dst = tmp_path / src.name
    shutil.copytree(src, dst)
    for f in dst.iterdir():
        f.chmod(0o644)
    return dst


def test_truncated_file_names_file_and_line(tmp_path):
    folder = _copy(tmp_path)
    run = folder / f"{folder.name}_run-03.csv"
    lines = run.read_text().splitlines()
    run.write_text("\n".join(lines[:40]) + "\n" + lines[40][:12] + "\n")
    with pytest.raises(ValueError, match=rf"{run.name}, line 41: expected 6 columns"):
        optiodom.read_dataset(folder)


def test_nan_names_file_and_line(tmp_path):
    folder = _copy(tmp_path)
    run = folder / f"{folder.name}_run-02.csv"
    lines = run.read_text().splitlines()
    parts = lines[9].split(",")
    parts[2] = "NaN"
    lines[9] = ",".join(parts)
    run.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=rf"{run.name}, line 10: y must be a finite number"):
        optiodom.read_dataset(folder)


def test_missing_metadata_field_and_unequal_cw_ccw(tmp_path):
    folder = _copy(tmp_path)
    meta = folder / f"{folder.name}_metadata.csv"
    text = meta.read_text()
    meta.write_text("\n".join(row for row in text.splitlines() if not row.startswith("encRes")) + "\n")
    with pytest.raises(ValueError, match=r"_metadata.csv, line \d+: metadata field 'encRes'"):
        optiodom.read_dataset(folder)
    meta.write_text(text.replace("N,6", "N,5"))
    (folder / f"{folder.name}_run-06.csv").unlink()
    ds = optiodom.read_dataset(folder)
    with pytest.raises(ValueError, match="as many CW runs as CCW runs, got 5"):
        recorded.calibrate(ds, "umbmark")


def test_run_count_and_time_order(tmp_path):
    folder = _copy(tmp_path)
    (folder / f"{folder.name}_run-06.csv").unlink()
    with pytest.raises(ValueError, match="N says 6 runs, the folder holds 5"):
        optiodom.read_dataset(folder)
    folder = _copy(tmp_path / "b")
    run = folder / f"{folder.name}_run-01.csv"
    lines = run.read_text().splitlines()
    lines[5], lines[6] = lines[6], lines[5]
    run.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=rf"{run.name}, line 7: time must increase"):
        optiodom.read_dataset(folder)


def test_datasets_fetch_offline_from_odolab_data_and_verify(monkeypatch, tmp_path):
    source = datasets.fetch("diff/square/230620202042")
    monkeypatch.setenv("ODOLAB_DATA", str(source.parents[2]))
    assert "diff/square/230620202042" in datasets.names()
    folder = datasets.fetch("diff/square/230620202042")
    assert optiodom.read_dataset(folder).metadata.side == 0.75
    with pytest.raises(ValueError, match="unknown dataset"):
        datasets.fetch("diff/square/000")
    # a copy with one changed byte is refused
    copy = tmp_path / "diff" / "square" / "230620202042"
    shutil.copytree(source, copy)
    f = copy / "230620202042_run-01.csv"
    f.chmod(0o644)
    f.write_text(f.read_text().replace("0.05", "0.06", 1))
    monkeypatch.setenv("ODOLAB_DATA", str(tmp_path))
    with pytest.raises(ValueError, match="SHA-256"):
        datasets.fetch("diff/square/230620202042")


def test_every_registered_recording_ships_inside_the_package_and_verifies(monkeypatch, tmp_path):
    """Offline, without ODOLAB_DATA: the package's own copy, unpacked into a fresh cache, verified."""
    monkeypatch.delenv("ODOLAB_DATA", raising=False)
    monkeypatch.setattr(datasets, "cache_folder", lambda: tmp_path)
    for name in datasets.names():
        assert datasets.packaged(name)
        folder = datasets.fetch(name)
        assert folder.is_relative_to(tmp_path) and optiodom.read_dataset(folder).runs
    licence = resources.files("odolab.recordings").joinpath("data", "LICENSE").read_text()
    assert "MIT License" in licence and "Sousa" in licence


def test_a_damaged_packaged_file_is_refused(monkeypatch, tmp_path):
    monkeypatch.delenv("ODOLAB_DATA", raising=False)
    monkeypatch.setattr(datasets, "cache_folder", lambda: tmp_path)
    monkeypatch.setattr(datasets, "registry", lambda: {**REGISTRY, next(iter(REGISTRY)): "0" * 64})
    with pytest.raises(ValueError, match="SHA-256"):
        datasets.fetch(str(Path(next(iter(REGISTRY))).parent))


REGISTRY = datasets.registry()
