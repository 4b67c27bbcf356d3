"""The quadruped paper's protocol: calibrate on 12 training walks, then Tables 2 and 3 on new walks.

The direct speed maps (:mod:`odolab.calibration.direct`) and model-based odometry
(:mod:`odolab.calibration.mbo`) are fitted to the training walks of
:mod:`odolab.experiments.walks` and judged on the test walks: each method's displacement
against the camera's.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from odolab.calibration import direct, mbo, registry
from odolab.experiments.walks import EXPERIMENT1, EXPERIMENT2, MIXED, TRAINING, WalkSetup, walk
from odolab.kinematics.geometry import NOMINAL_LEGS
from odolab.sensors import JOINT_PERIOD


@dataclass(frozen=True)
class Case:
    """One test walk: the displacements (x m, y m, θ rad) each method reports."""

    name: str
    group: str
    """"steady" (one forward, backward, sideways or turning command), "sequence"
    (Ψ1–Ψ4: speeding up and slowing down) or "mixed" (several axes at once)."""
    measured: np.ndarray
    true: np.ndarray
    direct: np.ndarray
    direct_engine: np.ndarray
    mbo: np.ndarray
    mbo_nominal: np.ndarray

    def error(self, method):
        """Errors of ``method`` against the true displacement: position (mm), heading (°),
        combined ‖diag(1, 1, 10)·ΔS‖ (mm, Eq. 4's weights) and the error rate (combined / ‖W·S‖).
        """
        d = mbo.to_paper_units(getattr(self, method)) - mbo.to_paper_units(self.true)
        combined = float(np.linalg.norm(d * mbo.WEIGHTS))
        scale = float(np.linalg.norm(mbo.to_paper_units(self.true) * mbo.WEIGHTS))
        return {"position_mm": float(np.hypot(d[0], d[1])), "heading_deg": float(abs(d[2])),
                "combined": combined, "rate": combined / scale}

    def ratio(self, baseline="direct"):
        """The paper's "rate proportion": MBO's combined error over the baseline's."""
        return self.error("mbo")["combined"] / self.error(baseline)["combined"]

    def to_dict(self):
        """The walk's displacements in the paper's units (mm, mm, °), each method's errors and ratios."""
        out = {"name": self.name, "group": self.group}
        for m in ("measured", "true", *METHODS):
            out[m] = [float(v) for v in mbo.to_paper_units(getattr(self, m))]
        out["errors"] = {m: self.error(m) for m in METHODS}
        out["mbo_over_direct"] = self.ratio()
        out["mbo_over_direct_engine"] = self.ratio("direct_engine")
        return out


METHODS = ("direct", "direct_engine", "mbo", "mbo_nominal")
"""What a :class:`Case` holds a displacement of, beside the measured and the true one."""


def _group(name, instructions):
    if name in ("Ψ1", "Ψ2", "Ψ3", "Ψ4"):
        return "sequence"
    axes = {i for ins in instructions for i, c in enumerate(ins.command) if c != 0.0}
    return "mixed" if len(axes) > 1 else "steady"


@dataclass(frozen=True)
class QuadrupedResult:
    """Everything :func:`quadruped_protocol` measured."""

    setup: WalkSetup
    training: tuple
    tests: tuple
    cases: tuple
    direct_maps: tuple
    """The command map and the engine-speed map (:class:`~odolab.calibration.direct.DirectMap`)."""
    fit: mbo.MBOFit
    elapsed_s: float

    def median_ratio(self, baseline="direct", groups=("sequence", "mixed")):
        """Median over the cases of ``groups`` of MBO's error over ``baseline``'s."""
        return float(np.median([c.ratio(baseline) for c in self.cases if c.group in groups]))

    @property
    def mbo_over_direct(self):
        """Median MBO/GT04-direct error ratio over the sequences Ψ1–Ψ4 and the mixed motions."""
        return self.median_ratio("direct")

    @property
    def mbo_over_direct_engine(self):
        """The same against the stronger direct variant (the engine's ramped speed mapped)."""
        return self.median_ratio("direct_engine")

    def to_dict(self):
        """The protocol's figures as JSON (``odolab quadruped --json``): Tables 2 and 3 walk by walk."""
        setup = self.setup
        return {
            "units": "displacements (x mm, y mm, θ degrees) in the start frame; errors against the truth",
            "floor_mu": setup.mu, "backlash_rad": setup.backlash, "knee_twist_rad": setup.knee_twist,
            "training_samples": [{"name": log.name, "measured": [float(v) for v in mbo.to_paper_units(log.measured)]}
                                 for log in self.training],
            "experiment1": [c.to_dict() for c in self.cases if c.name.startswith("{")],
            "experiment2": [c.to_dict() for c in self.cases if not c.name.startswith("{")],
            "mbo_over_direct": self.mbo_over_direct,
            "mbo_over_direct_engine": self.mbo_over_direct_engine,
            "fitted_legs_minus_nominal": self.fit.moved(),
            "fitness_mm2": {"nominal": self.fit.nominal_fitness, "fitted": self.fit.fitness},
            "elapsed_s": self.elapsed_s,
        }


def evaluate(log, direct_maps, legs, nominal=NOMINAL_LEGS):
    """Displacements of one test walk by every method, as a :class:`Case`.

    ``direct_maps`` holds the command map and the engine-speed map.
    """
    command_map, engine_map = direct_maps
    return Case(log.name, _group(log.name, log.instructions), log.measured, log.true,
                direct.path(command_map, log.command, JOINT_PERIOD)[-1],
                direct.path(engine_map, log.engine_speed, JOINT_PERIOD)[-1],
                mbo.displacement(legs, log.angles), mbo.displacement(nominal, log.angles))


def odometry_paths(log, direct_maps, legs):
    """{method: the walk's odometric poses (n, 3)}: the command map (GT04), the engine-speed
    map and MBO with ``legs``, for drawing (m, rad).
    """
    command_map, engine_map = direct_maps
    return {"direct": direct.path(command_map, log.command, JOINT_PERIOD),
            "direct_engine": direct.path(engine_map, log.engine_speed, JOINT_PERIOD),
            "mbo": mbo.path(legs, log.angles)}


DIRECT = {"command": "direct", "engine_speed": "direct_engine"}
"""The registered direct map (:data:`~odolab.calibration.registry.WALKS`) of each signal it maps."""


def calibrate_direct(training, signal="command"):
    """The direct map fitted to the training walks' camera readings (the registry's fit's geometry).

    ``signal`` is ``"command"`` (the paper's baseline) or ``"engine_speed"``
    (the stronger variant).
    """
    if signal not in DIRECT:
        raise ValueError(f"signal must be 'command' or 'engine_speed', got {signal!r}")
    return registry.WALKS[DIRECT[signal]].fit(training).geometry


def protocol_walks(setup=WalkSetup(), seed=0, progress=False):
    """The protocol's walks, side by side in one world: Table 1's training walks and the
    test walks (Tables 2–3 and the mixed motions), as (training, tests).
    """
    logs = walk(TRAINING + EXPERIMENT1 + EXPERIMENT2 + MIXED, setup, seed=seed, progress=progress)
    return tuple(logs[:len(TRAINING)]), tuple(logs[len(TRAINING):])


def quadruped_protocol(setup=WalkSetup(), seed=0, maxiter=60, popsize=8, progress=False, walks=None):
    """The quadruped paper's protocol: Table 1's training walks, both calibrations, Tables 2–3.

    Parameters
    ----------
    setup : WalkSetup
        Floor, legs, servo wear, sensors and the physics step.
    seed : int
        Seeds every random draw (floors, wear, sensors, camera, the evolutionary search).
    maxiter, popsize : int
        Generations and population factor of MBO's differential evolution.
    progress : bool
        Show progress bars.
    walks : tuple, optional
        The (training, tests) of an earlier :func:`protocol_walks` of the same ``setup`` and
        ``seed``; ``elapsed_s`` then counts the calibrations and the evaluation only.

    Returns
    -------
    QuadrupedResult
        The direct maps, the MBO fit, and every test walk's displacements by every method
        (Tables 2–3 plus the mixed walks), with ``mbo_over_direct`` and its engine-map variant.
    """
    t0 = time.perf_counter()
    if walks is not None and (len(walks) != 2 or not all(walks)):
        raise ValueError(f"walks must be (training, tests) as protocol_walks returns, got {len(walks)} parts")
    training, test_logs = protocol_walks(setup, seed, progress) if walks is None else walks
    search = {"seed": seed, "maxiter": maxiter, "popsize": popsize, "progress": progress}
    fits = {name: m.fit(training, **search) if m.search else m.fit(training) for name, m in registry.WALKS.items()}
    direct_maps = (fits["direct"].geometry, fits["direct_engine"].geometry)
    fit = fits["mbo"].details["fit"]
    cases = tuple(evaluate(log, direct_maps, fit.legs) for log in test_logs)
    return QuadrupedResult(setup, training, test_logs, cases, direct_maps, fit, time.perf_counter() - t0)


def fit_mbo(training, seed=0, maxiter=60, popsize=8, progress=False):
    """MBO's leg model fitted to training walks (their joint readings and camera readings): the
    registry's fit's search (an :class:`~odolab.calibration.mbo.MBOFit`).
    """
    return registry.WALKS["mbo"].fit(training, seed=seed, maxiter=maxiter, popsize=popsize,
                                     progress=progress).details["fit"]


def stride_scale(legs, logs, reference=NOMINAL_LEGS):
    """How much farther ``legs`` make MBO walk than ``reference`` legs, over walks that translate.

    Σ |MBO(legs) position change| / Σ |MBO(reference) position change| over
    ``logs`` (the final displacements); > 1 means the model's legs act longer.
    Parameters of the leg model compensate each other, so this one number says
    more about "longer or shorter legs" than any single length does.
    """
    moved = [log for log in logs if np.hypot(*log.true[:2]) > 0.2]
    if not moved:
        raise ValueError("stride_scale needs walks that move at least 0.2 m")
    num = sum(np.hypot(*mbo.displacement(legs, log.angles)[:2]) for log in moved)
    den = sum(np.hypot(*mbo.displacement(reference, log.angles)[:2]) for log in moved)
    return float(num / den)
