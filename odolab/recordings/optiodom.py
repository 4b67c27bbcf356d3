"""Recorded robot runs in the OptiOdom layout: read, validate, write.

The layout (as in the OptiOdom project's ``data/<robot>/<path>/<id>/``)::

    <id>_metadata.csv   one field per line: name, then its values
        type      diff | tricyc
        ngear     gear ratio between motor and wheel
        encRes    encoder increments per motor revolution
        Li        wheel base (m): between the wheels (diff), or to the steered wheel (tricyc)
        Di        wheel diameter(s) (m): right, left (diff); traction wheel (tricyc)
        Thi       steering offset (rad; tricyc, may be empty)
        N         number of runs
        L         square side (m; square paths only)
    <id>_run-NN.csv     one sample per line at 20 Hz, no header:
        time (s), ground truth x (m), y (m), θ (rad), then per sample either the
        encoder increments of the right and left wheels (diff), or the traction
        wheel's increments and the steering angle in rad (tricyc)

Square datasets hold the clockwise runs first, then as many counter-clockwise.
A teacher can record their own robot into this layout and use every tool here.
Errors name the file and the line.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

REQUIRED = ("type", "ngear", "encRes", "Li", "Di", "N")
ROBOT_TYPES = ("diff", "tricyc")


@dataclass(frozen=True)
class LogMetadata:
    """A dataset's robot and protocol (SI units)."""

    robot: str
    gear: float
    encoder_resolution: float
    wheel_base: float
    wheel_diameters: tuple
    runs: int
    side: float | None = None
    steering_offset: float = 0.0

    @property
    def increments_per_rev(self):
        """Encoder increments per wheel revolution (gear × motor encoder)."""
        return self.gear * self.encoder_resolution


@dataclass(frozen=True)
class LogRun:
    """One recorded run: ``time`` (n,) s, ``pose`` (n, 3) ground truth, ``odometry_input`` (n, 2)."""

    file: str
    time: np.ndarray
    pose: np.ndarray
    odometry_input: np.ndarray


@dataclass(frozen=True)
class Dataset:
    """A folder of runs with their metadata."""

    name: str
    path: str
    metadata: LogMetadata
    runs: tuple

    def split(self):
        """(CW runs, CCW runs) of a square dataset: the first half, then the second."""
        n = len(self.runs)
        if n % 2:
            raise ValueError(f"{self.path}: a square dataset needs as many CW as CCW runs, got {n} runs")
        return self.runs[: n // 2], self.runs[n // 2:]


def _fail(path, line, message):
    raise ValueError(f"{path}, line {line}: {message}")


def _number(path, line, text, name):
    try:
        value = float(text)
    except ValueError:
        _fail(path, line, f"{name} must be a number, got {text!r}")
    if not np.isfinite(value):
        _fail(path, line, f"{name} must be a finite number, got {text!r}")
    return value


def read_metadata(path):
    """Read and check ``<id>_metadata.csv``; return a :class:`LogMetadata`."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: metadata file not found")
    fields, lines = {}, {}
    with path.open(newline="") as f:
        for i, row in enumerate(csv.reader(f), start=1):
            if row and row[0]:
                fields[row[0]] = [v for v in row[1:] if v.strip()]
                lines[row[0]] = i
    for name in REQUIRED:
        if name not in fields or not fields[name]:
            _fail(path, lines.get(name, len(lines) + 1), f"metadata field {name!r} is missing or empty")
    robot = fields["type"][0]
    if robot not in ROBOT_TYPES:
        _fail(path, lines["type"], f"type must be one of {ROBOT_TYPES}, got {robot!r}")
    num = {k: [_number(path, lines[k], v, k) for v in fields[k]] for k in ("ngear", "encRes", "Li", "Di", "N")}
    _check_numbers(path, lines, robot, num)
    diameters, runs = tuple(num["Di"]), num["N"][0]
    side = _number(path, lines["L"], fields["L"][0], "L") if fields.get("L") else None
    offset = _number(path, lines["Thi"], fields["Thi"][0], "Thi") if fields.get("Thi") else 0.0
    return LogMetadata(robot, num["ngear"][0], num["encRes"][0], num["Li"][0], diameters, int(runs),
                       side, offset)


def _check_numbers(path, lines, robot, num):
    """Fail on a metadata number out of its range (``num``: field → values; ``lines``: field → line)."""
    diameters = num["Di"]
    if len(diameters) != (2 if robot == "diff" else 1):
        _fail(path, lines["Di"], f"Di needs {2 if robot == 'diff' else 1} diameter(s) for type {robot}")
    for k in ("ngear", "encRes", "Li"):
        if num[k][0] <= 0:
            _fail(path, lines[k], f"{k} must be > 0, got {num[k][0]}")
    if min(diameters) <= 0:
        _fail(path, lines["Di"], f"Di must be > 0, got {tuple(diameters)}")
    runs = num["N"][0]
    if runs < 1 or runs != int(runs):
        _fail(path, lines["N"], f"N must be a whole number ≥ 1, got {runs}")


def read_run(path):
    """Read and check one ``<id>_run-NN.csv``; return a :class:`LogRun`."""
    path = Path(path)
    rows = []
    with path.open(newline="") as f:
        for i, row in enumerate(csv.reader(f), start=1):
            if len(row) < 6:
                _fail(path, i, f"expected 6 columns (time, x, y, θ and two odometry columns), got {len(row)}")
            rows.append([_number(path, i, v, name) for v, name in
                         zip(row[:6], ("time", "x", "y", "theta", "odometry 1", "odometry 2"), strict=True)])
    if len(rows) < 2:
        _fail(path, len(rows) + 1, "a run needs at least two samples (is the file truncated?)")
    data = np.array(rows)
    steps = np.diff(data[:, 0])
    if np.any(steps <= 0):
        _fail(path, int(np.argmax(steps <= 0)) + 2, "time must increase from line to line")
    return LogRun(str(path), data[:, 0], data[:, 1:4], data[:, 4:6])


def read_dataset(folder):
    """Read a dataset folder ``<…>/<id>/`` (metadata and every run) and check it."""
    folder = Path(folder)
    name = folder.name
    meta_path = folder / f"{name}_metadata.csv"
    metadata = read_metadata(meta_path)
    files = sorted(folder.glob(f"{name}_run-[0-9][0-9].csv"))
    if len(files) != metadata.runs:
        raise ValueError(f"{meta_path}: N says {metadata.runs} runs, the folder holds {len(files)}")
    return Dataset(name, str(folder), metadata, tuple(read_run(f) for f in files))


def write_dataset(folder, name, metadata, runs):
    """Write ``runs`` (LogRun) and ``metadata`` in the OptiOdom layout under ``folder/name/``."""
    out = Path(folder) / name
    out.mkdir(parents=True, exist_ok=True)
    m = metadata
    lines = [["type", m.robot], ["ngear", repr(m.gear)], ["encRes", repr(m.encoder_resolution)],
             ["Li", repr(m.wheel_base)], ["Di", *map(repr, m.wheel_diameters)],
             ["Thi", repr(m.steering_offset) if m.robot == "tricyc" else ""], ["N", str(len(runs))],
             ["L", repr(m.side) if m.side is not None else ""]]
    with (out / f"{name}_metadata.csv").open("w", newline="") as f:
        csv.writer(f).writerows(lines)
    for i, run in enumerate(runs, start=1):
        table = np.column_stack([run.time, run.pose, run.odometry_input])
        np.savetxt(out / f"{name}_run-{i:02d}.csv", table, delimiter=",", fmt="%.17g")
    return out


def from_drive_logs(logs, nominal, increments_per_rev, side=None, every=5):
    """Simulated :class:`~odolab.drive.DriveLog` runs as LogRuns + LogMetadata (20 Hz).

    ``nominal`` is the robot's :class:`~odolab.errors.DiffDriveGeometry`; ``every``
    keeps every k-th control cycle (5 × 10 ms = the OptiOdom 50 ms period).
    """
    runs = []
    for log in logs:
        counts = log.counts[::every]
        increments = np.vstack([[0, 0], np.diff(counts, axis=0)])
        pose = log.pose[::every] - [log.pose[0, 0], log.pose[0, 1], 0.0]
        runs.append(LogRun("simulation", log.time[::every], pose, increments.astype(float)))
    metadata = LogMetadata("diff", 1.0, float(increments_per_rev), nominal.wheel_base,
                           (nominal.right_wheel_diameter, nominal.left_wheel_diameter), len(runs), side)
    return metadata, tuple(runs)
