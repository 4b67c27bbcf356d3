"""How much the TwinCAT protocol's tests scatter from run to run, beside the paper's Tables 1–5.

The paper repeats each test three times, and its tables' three measured values scatter: one
run's standard deviation is 0.76 mm and 0.29 mm in its two line tables, 0.70° in its 360°
table, 0.75° and 0.46° in its 1080° tables (:func:`odolab.calibration.twincat.paper_scatter`).
The kit's floor texture, ruler and protractor (:class:`~odolab.errors.FloorNoise`,
:class:`~odolab.errors.MeasurementNoise`) are chosen so that its runs scatter like those,
within a factor of 2.

Three runs make a poor standard deviation (its 95 % interval runs from 0.16 to 1.92 times the
true one: :func:`interval`), so the kit's own figure is pooled over many runs and seeds: a
:class:`ScatterStudy` takes about a minute, longer than a notebook may, so the one notebook 02
shows is stored with the package (:data:`STORED`, read by :func:`stored`).
``tests/test_scatter.py`` recomputes its first seeds; after a change that moves them,
:func:`write_stored` writes it anew.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources

import numpy as np
from scipy import stats

from odolab._validate import check_positive_int, check_seed
from odolab.errors import DiffDriveErrors
from odolab.experiments.diffdrive import Setup, run_tests
from odolab.kinematics.geometry import DiffDriveGeometry

TESTS = {"line": ("line", 1.0, 0.025), "spin360": ("spin", 2 * np.pi, 0.182),
         "spin1080": ("spin", 6 * np.pi, 0.182)}
"""The protocol's three tests, as :func:`~odolab.experiments.run_tests` takes them (the paper's
lengths and speeds)."""
UNITS = {"line": 1000.0, "spin360": np.degrees(1.0), "spin1080": np.degrees(1.0)}
"""From SI to the tables' units: mm for the line, degrees for the spins."""
NOMINAL = DiffDriveGeometry(0.101, 0.101, 0.550)
"""The stored study's computer, as after the paper's line correction (Table 2 on)."""
ROBOT = DiffDriveErrors(0.010, 0.010, -0.0084).apply(DiffDriveGeometry())
"""The stored study's robot: the paper's case (wheels 1 % large, wheel base 0.84 % short)."""
STORED_SEEDS, STORED_RUNS = 20, 10
"""The stored study: seeds 0–19, ten runs of each test per seed."""
STORED = resources.files("odolab.experiments") / "line_spin_scatter.json"
"""The stored study, :meth:`ScatterStudy.to_dict`."""


@dataclass(frozen=True)
class ScatterStudy:
    """Each test's sample standard deviation (mm or °) and mean offset at each seed, over ``runs`` runs.

    ``per_seed`` and ``offsets`` are arrays (seeds, tests) in the order of :data:`TESTS`: each
    seed's s.d. of the measured value, and its mean measured value minus the test's commanded
    length or turn.  Each seed is another lab session: another floor, other caster angles and
    readings.  A floor moves every run on it a little alike (its texture is a fixed field of a
    few waves), so sessions differ by more than their runs' scatter explains: :meth:`between`.
    """

    seeds: tuple
    runs: int
    per_seed: np.ndarray
    offsets: np.ndarray

    @property
    def dof(self):
        """Degrees of freedom of the pooled deviation: (runs − 1) per seed."""
        return len(self.seeds) * (self.runs - 1)

    def pooled(self):
        """One run's standard deviation per test within a session: s = √(mean of the seeds' s²)."""
        return dict(zip(TESTS, map(float, np.sqrt(np.mean(self.per_seed ** 2, axis=0))), strict=True))

    def between(self):
        """The sessions' own standard deviation per test (one-way random effects, by moments):
        s_b² = var(the seeds' means) − s²/runs, zero where that is negative.
        """
        within = np.array(list(self.pooled().values()))
        excess = np.var(self.offsets, axis=0, ddof=1) - within ** 2 / self.runs
        return dict(zip(TESTS, map(float, np.sqrt(np.maximum(excess, 0.0))), strict=True))

    def of_mean(self, runs=3):
        """The standard deviation of one session's mean of ``runs`` runs: √(s²/runs + s_b²)."""
        pooled, between = self.pooled(), self.between()
        return {name: float(np.hypot(pooled[name] / np.sqrt(runs), between[name])) for name in TESTS}

    def to_dict(self):
        """Plain JSON: seeds, runs, per_seed and offsets ({test: value} per seed), pooled and between."""
        return {"seeds": list(self.seeds), "runs": self.runs,
                "per_seed": [dict(zip(TESTS, map(float, row), strict=True)) for row in self.per_seed],
                "offsets": [dict(zip(TESTS, map(float, row), strict=True)) for row in self.offsets],
                "pooled": self.pooled(), "between": self.between()}

    @classmethod
    def from_dict(cls, data):
        """The inverse of :meth:`to_dict`."""
        def table(rows):
            return np.array([[row[name] for name in TESTS] for row in rows])
        return cls(tuple(data["seeds"]), data["runs"], table(data["per_seed"]), table(data["offsets"]))


def scatter_study(true=ROBOT, nominal=NOMINAL, *, seed=0, seeds=2, runs=10, setup=Setup(), model="physics"):
    """Run each of the protocol's tests ``runs`` times at each of ``seeds`` consecutive seeds from ``seed``.

    ``true``, ``nominal``, ``setup`` and ``model`` as for :func:`~odolab.experiments.run_tests`;
    ``seeds`` from 1 to 100, ``runs`` from 2 to 100.  Returns a :class:`ScatterStudy`.
    """
    if check_positive_int("runs", runs, 100) < 2:
        raise ValueError(f"runs must be an integer in [2, 100] (a scatter needs two runs), got {runs!r}")
    chosen = tuple(range(check_seed(seed), seed + check_positive_int("seeds", seeds, 100)))
    sds, offsets = [], []
    for s in chosen:
        results = run_tests(list(TESTS.values()), nominal, true, runs=runs, seed=s, setup=setup, model=model)
        measured = [np.array([t.measured for t in test.trials]) * UNITS[name]
                    for name, test in zip(TESTS, results, strict=True)]
        sds.append([np.std(m, ddof=1) for m in measured])
        offsets.append([m.mean() - TESTS[name][1] * UNITS[name] for name, m in zip(TESTS, measured, strict=True)])
    return ScatterStudy(chosen, runs, np.array(sds), np.array(offsets))


def interval(sd, dof, level=0.95):
    """The ``level`` confidence interval of a true standard deviation, from a sample one ``sd`` with
    ``dof`` degrees of freedom (Gaussian runs): s·√(dof / χ²) at χ²'s upper and lower quantiles.

    >>> [round(x, 2) for x in interval(1.0, 2)]          # three runs: 0.52 to 6.28 times s
    [0.52, 6.28]
    """
    tail = (1 - level) / 2
    low, high = (float(sd * np.sqrt(dof / stats.chi2.ppf(q, dof))) for q in (1 - tail, tail))
    return low, high


def stored():
    """The study stored with the package (:data:`STORED`), as a :class:`ScatterStudy`."""
    return ScatterStudy.from_dict(json.loads(STORED.read_text(encoding="utf-8")))


def write_stored(path=None):
    """Compute the stored study (about a minute) and write it to ``path`` (default :data:`STORED`)."""
    study = scatter_study(seeds=STORED_SEEDS, runs=STORED_RUNS)
    with open(path or STORED, "w", encoding="utf-8") as f:
        json.dump(study.to_dict(), f, indent=1)
        f.write("\n")
