"""Calibration on recorded runs: every method fitted to a dataset, and judged on runs it did not see.

A dataset is a :class:`~odolab.recordings.optiodom.Dataset` (an OptiOdom recording, or
simulated runs exported in its layout); the methods are the ``RECORDED`` family of
:mod:`odolab.calibration.registry`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from odolab.calibration.recorded import dead_reckon, final_errors, nominal_geometry
from odolab.calibration.registry import RECORDED
from odolab.calibration.registry import method as registered
from odolab.kinematics.odometry import position_rms


def _fit(dataset, method_name, runs):
    entry = registered(RECORDED, method_name)
    if not runs:
        raise ValueError(f"runs must hold at least one run of {dataset.path}, got none")
    if entry.diff_only and dataset.metadata.robot != "diff":
        raise ValueError(f"{dataset.path}: {method_name} is for a differential drive; use least_squares")
    return entry.fit(dataset, tuple(runs))


def calibrate(dataset, method="least_squares", runs=None):
    """Calibrate ``dataset`` with ``method`` on ``runs`` (default: all of them).

    Returns
    -------
    Calibration
        The registered fit's own: the geometry found (a
        :class:`~odolab.calibration.recorded.LogGeometry`), E_b and E_d against the metadata's
        nominal geometry, and the final position RMS (m) over ``runs`` before and after.
    """
    return _fit(dataset, method, tuple(dataset.runs if runs is None else runs))


def odometry_paths(run, metadata, geometries):
    """{label: the run's odometric poses (n, 3) with that geometry}, for ``geometries`` {label: LogGeometry}."""
    return {label: dead_reckon(run, metadata, g) for label, g in geometries.items()}


def held_out_errors(dataset, method="least_squares"):
    """Final position errors (n, 2) (m) of every run, each predicted by a fit it was not part of.

    Square paths of a differential drive hold out one CW/CCW pair at a time (UMBmark
    needs both directions), any other path one run at a time.  Returns the errors
    with the nominal geometry and with the held-out fits, in the order of the folds.
    """
    runs = dataset.runs
    square = dataset.metadata.side is not None and dataset.metadata.robot == "diff"
    half = len(runs) // 2
    folds = [(i, i + half) for i in range(half)] if square else [(i,) for i in range(len(runs))]
    before, after = [], []
    m = dataset.metadata
    for fold in folds:
        train = tuple(r for j, r in enumerate(runs) if j not in fold)
        test = [runs[j] for j in fold]
        before.append(final_errors(test, m, nominal_geometry(m)))
        after.append(final_errors(test, m, _fit(dataset, method, train).geometry))
    return np.vstack(before), np.vstack(after)


def cross_validate(dataset, method="least_squares"):
    """Held-out final position RMS (m) before and after, over all held-out runs
    (:func:`held_out_errors`).
    """
    before, after = held_out_errors(dataset, method)
    return position_rms(before), position_rms(after)


@dataclass(frozen=True)
class HeldOutComparison:
    """Methods compared on held-out runs of several datasets.

    ``errors[method][dataset name]`` are the held-out final position errors (n, 2) (m).
    """

    errors: dict

    def rms(self, method, dataset=None):
        """Held-out final position RMS (m) of ``method``: on one dataset, or pooled over all runs."""
        per = self.errors[method]
        return position_rms(per[dataset] if dataset is not None else np.vstack(list(per.values())))

    def paired_test(self, a="least_squares", b="umbmark"):
        """Wilcoxon signed-rank test (scipy.stats.wilcoxon) of the per-run error magnitudes
        of ``a`` against ``b``, pooled over the datasets; returns (statistic, p).
        """
        from scipy import stats  # here, not at the top: scipy.stats is slow to import
        ea, eb = (np.hypot(*np.vstack(list(self.errors[m].values())).T) for m in (a, b))
        res = stats.wilcoxon(ea, eb)
        return float(res.statistic), float(res.pvalue)


def compare_held_out(datasets, methods=("umbmark", "least_squares")):
    """:func:`held_out_errors` of each method on each dataset, as a :class:`HeldOutComparison`."""
    return HeldOutComparison({m: {d.name: held_out_errors(d, m)[1] for d in datasets} for m in methods})
