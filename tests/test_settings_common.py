"""Common checks run on every bounded settings type (scikit-learn's habit, as for the methods).

Each frozen dataclass that declares its ranges once with ``odolab._validate.bounded`` is
found by walking the package: its defaults construct, each field refuses a value just
outside its range (and NaN) with a ValueError that names the field and the range, and a
value at an inclusive bound is taken.  A new settings type gets all of it by its decorator.
"""
import dataclasses
import importlib
import pkgutil

import pytest

import odolab


def _bounded_types():
    found = {}
    for module in pkgutil.walk_packages(odolab.__path__, "odolab."):
        if module.name.startswith(("odolab.course", "odolab.cli")) or module.name == "odolab.__main__":
            continue                              # the apps need ipywidgets; __main__ runs the command
        for value in vars(importlib.import_module(module.name)).values():
            if isinstance(value, type) and "BOUNDS" in vars(value) and dataclasses.is_dataclass(value):
                found[f"{value.__module__}.{value.__qualname__}"] = value
    return found


BOUNDED = _bounded_types()


def test_the_walk_finds_the_settings_of_every_robot():
    names = {cls.__name__ for cls in BOUNDED.values()}
    assert {"DiffDriveErrors", "CarErrors", "FloorNoise", "MeasurementNoise", "TrackNoise", "WalkSetup"} <= names


@pytest.mark.parametrize("name", sorted(BOUNDED))
def test_each_field_refuses_a_value_outside_its_range_by_name(name):
    cls = BOUNDED[name]
    default = cls()                                              # the defaults are in range

    def value(field, x):                                         # a tuple field (a leg's fore, hind): x first
        own = getattr(default, field)
        return (x, *own[1:]) if isinstance(own, tuple) else x

    for field, allowed in cls.BOUNDS.items():
        span = allowed.high - allowed.low
        for bad in (allowed.low - 0.01 * span, allowed.high + 0.01 * span, float("nan")):
            with pytest.raises(ValueError, match=rf"^{field} must be"):
                cls(**{field: value(field, bad)})
        for edge, open_ in ((allowed.low, allowed.low_open), (allowed.high, allowed.high_open)):
            if not open_:
                assert getattr(cls(**{field: value(field, edge)}), field) == value(field, edge)


def test_the_cars_errors_apply_as_the_paper_defines_them():
    """E_b = b_true / b_nominal and each wheel × (1 + its error); the track app's sliders use it."""
    from odolab.errors import CarErrors
    from odolab.kinematics.geometry import CarGeometry
    nominal = CarGeometry()
    true = CarErrors(tread=0.035, right_wheel_diameter=0.021, left_wheel_diameter=-0.021).apply(nominal)
    assert true.tread / nominal.tread == pytest.approx(1.035, abs=1e-15)
    assert true.right_wheel_diameter / true.left_wheel_diameter == pytest.approx(1.021 / 0.979, abs=1e-15)
    assert true.wheelbase == nominal.wheelbase
