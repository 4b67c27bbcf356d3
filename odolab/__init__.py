"""odolab: a teaching kit on odometry calibration of mobile robots.

Physics robots in a top-down pymunk world, their sensors and odometry, the
papers' experiments and calibration methods.  SI units throughout (m, rad, s);
tables and the command line print mm and degrees where the papers do.

The package is layered; each layer imports only the ones above it in this list
(a test checks it): ``kinematics`` (geometry, odometry, legs), ``errors``,
``sensors``, ``tracks``, ``physics``, ``robots``, ``drive``, ``calibration``,
``experiments``, ``recordings``, ``course``, ``cli``.

This module is the library's one face, what the notebooks import (``from odolab import ...``):
the names every lab shares (:data:`NAMES`), and each paper's own material as one namespace
(:data:`NAMESPACES`: ``twincat.paper_corrections()``, ``carlike.PAPER_TABLE2``, ``mbo.WEIGHTS``, ...),
where one name can mean different things in two papers.  Both are imported on first use
(PEP 562), so ``import odolab`` stays light.

>>> import odolab
>>> odolab.DiffDriveGeometry is odolab.kinematics.geometry.DiffDriveGeometry
True
>>> odolab.twincat.__name__
'odolab.calibration.twincat'
"""
import importlib

__version__ = "0.1.0"

NAMES = {
    "kinematics.geometry": ("DiffDriveGeometry", "CarGeometry", "LegGeometry", "NOMINAL_LEGS", "scale_factor"),
    "kinematics.legs": ("paw_positions",),
    "kinematics.odometry": ("integrate_body", "position_rms"),
    "errors": ("DiffDriveErrors", "CarErrors", "FloorNoise", "MeasurementNoise"),
    "sensors": ("INCREMENTS_PER_REV_TWINCAT", "INCREMENTS_PER_REV_CAR"),
    "physics.world": ("World", "FloorPatch"),
    "robots.diffdrive": ("DiffDriveRobot",),
    "robots.carlike": ("CarBuild", "CarLikeRobot", "Steering"),
    "robots.quadruped": ("Quadruped",),
    "drive": ("DriveLog",),
    "experiments.diffdrive": ("Setup", "drive_once", "run_tests", "line_spin_protocol", "umbmark_experiment",
                              "paper_table"),
    "experiments.steering": ("TrackNoise", "steering_calibration"),
    "experiments.laps": ("track_runs",),
    "experiments.track": ("track_protocol", "laps_summary", "estimate_spread", "error_sweep"),
    "calibration.recorded": ("LogGeometry", "nominal_geometry", "final_errors"),
}
"""{module under odolab: the names it gives the face}: what every lab shares."""

NAMESPACES = {
    "tracks": "tracks", "odometry": "kinematics.odometry",
    "twincat": "calibration.twincat", "scatter": "experiments.scatter",
    "carlike": "calibration.carlike",
    "mbo": "calibration.mbo", "walks": "experiments.walks", "quadruped": "experiments.quadruped",
    "seeds": "experiments.seeds",
    "recorded": "experiments.recorded", "datasets": "recordings.datasets", "optiodom": "recordings.optiodom",
}
"""{namespace: module under odolab}: each paper's own constants and functions, under one name."""

_WHERE = {name: module for module, names in NAMES.items() for name in names}

__all__ = [*_WHERE, *NAMESPACES]


def __getattr__(name):
    """A name of the face, imported on first use (PEP 562)."""
    if name in _WHERE:
        value = getattr(importlib.import_module(f"odolab.{_WHERE[name]}"), name)
    elif name in NAMESPACES:
        value = importlib.import_module(f"odolab.{NAMESPACES[name]}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    """The face's names beside the module's own (what a notebook's tab completion offers)."""
    return sorted({*globals(), *__all__})
