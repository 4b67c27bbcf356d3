"""What the notebooks show: figures, tables, widgets, exercises and the capstone. Nothing below imports it.

The live apps are named here, and imported (with ipywidgets) only when a notebook asks for one:
``from odolab.course import DriveApp``.  :func:`apps` gives every one of them, for the bench, the
browser test and the common widget tests.
"""
import importlib

_APPS = {"DriveApp": "drive_app", "LineSpinApp": "line_spin_app", "TrackApp": "track_app", "WalkApp": "walk_app",
         "ExperimentRunner": "runner", "LapRunner": "runner"}
"""Each live app and the module it lives in (one module per app; the capstone's two benches share one)."""

__all__ = [*_APPS, "apps"]


def apps():
    """Every live app's class, in the course's order."""
    return [__getattr__(name) for name in _APPS]


def __getattr__(name):
    """The live app ``name``, imported on first use (PEP 562): the command line needs no ipywidgets."""
    if name not in _APPS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"odolab.course.{_APPS[name]}"), name)
