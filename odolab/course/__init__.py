"""What the notebooks show: figures, tables, widgets, exercises and the capstone. Nothing below imports it.

The course's face, what the notebooks import beside :mod:`odolab` (``from odolab.course import ...``):
the modules :mod:`~odolab.course.plots` and :mod:`~odolab.course.tables`, the exercises' checks
(:data:`NAMES`) and the live apps, each imported (with ipywidgets) only when a notebook asks for
it: ``from odolab.course import DriveApp``.  :func:`apps` gives every app, for the bench, the
browser test and the common widget tests.
"""
import importlib

_APPS = {"DriveApp": "drive_app", "LineSpinApp": "line_spin_app", "TrackApp": "track_app", "WalkApp": "walk_app",
         "ExperimentRunner": "runner", "LapRunner": "runner"}
"""Each live app and the module it lives in (one module per app; the capstone's two benches share one)."""

NAMES = {
    "exercises": ("your_prediction", "check_increments_per_metre", "check_curving_wheel",
                  "check_corrected_scale_factor", "check_corrected_wheel_base", "check_alpha_from_table1",
                  "check_straight_for_eq2", "check_method_for_large_errors", "check_what_agrees",
                  "check_support_pair", "check_table2_error_rate", "check_leg_error_direction"),
    "function_checks": ("answered", "check_pose_update", "check_corrections", "check_rescale", "check_umbmark",
                        "check_exact_inversion", "check_support_pair_rule", "check_stance_step",
                        "check_residuals"),
    "tables": ("fixed",),
    "mystery": ("MysteryRobot", "TOLERANCES", "grade"),
}
"""{module of odolab.course: the names it gives the face}: the exercises' checks and the capstone's."""

_WHERE = {**{name: module for module, names in NAMES.items() for name in names}, **_APPS}

__all__ = [*_WHERE, "apps", "plots", "tables"]


def apps():
    """Every live app's class, in the course's order."""
    return [__getattr__(name) for name in _APPS]


def __getattr__(name):
    """A name of the face, imported on first use (PEP 562): the command line needs no ipywidgets."""
    if name in ("plots", "tables"):
        return importlib.import_module(f"odolab.course.{name}")
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"odolab.course.{_WHERE[name]}"), name)


def __dir__():
    """The face's names beside the module's own."""
    return sorted({*globals(), *__all__})
