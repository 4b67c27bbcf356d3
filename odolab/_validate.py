"""Input checks that raise a ValueError naming the parameter, its value and the range."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def check_finite(name, value):
    """Return ``value`` as a float, or raise if it is not a finite number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return x


def check_range(name, value, low, high, *, low_open=False, high_open=False, unit=""):
    """Return ``value`` as a float if it lies in the range, else raise ValueError.

    ``low_open``/``high_open`` exclude the bound itself.  ``unit`` is printed
    after the numbers in the message.
    """
    x = check_finite(name, value)
    too_low = x <= low if low_open else x < low
    too_high = x >= high if high_open else x > high
    if too_low or too_high:
        lb = "(" if low_open else "["
        hb = ")" if high_open else "]"
        u = f" {unit}" if unit else ""
        raise ValueError(f"{name} must be in {lb}{low:g}, {high:g}{hb}{u}, got {value!r}")
    return x


def check_positive_int(name, value, high=None):
    """Return ``value`` if it is an integer ≥ 1 (and ≤ ``high``), else raise."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1 or (
        high is not None and value > high
    ):
        upper = f", at most {high}" if high is not None else ""
        raise ValueError(f"{name} must be an integer ≥ 1{upper}, got {value!r}")
    return value


def check_seed(value, name="seed"):
    """Return ``value`` if it is a non-negative integer (a random generator's seed), else raise."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"{name} must be a non-negative integer, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class Range:
    """The allowed values of one parameter: [low, high], open at an end if asked, in ``unit``."""

    low: float
    high: float
    unit: str = ""
    low_open: bool = False
    high_open: bool = False

    def check(self, name, value):
        """Return ``value`` as a float if it lies in the range, else raise a ValueError naming it."""
        return check_range(name, value, self.low, self.high, low_open=self.low_open,
                           high_open=self.high_open, unit=self.unit)


def bounded(**ranges):
    """Class decorator: check a dataclass's fields against ``ranges`` ({field: Range}) on creation.

    The bounds are declared once, as data, and kept on the class as ``BOUNDS``; a
    ``__post_init__`` of the class's own runs after them.  Put it *under*
    ``@dataclass`` so that the dataclass's ``__init__`` calls the check:

    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True)
    ... @bounded(mu=Range(0.0, 2.0, low_open=True))
    ... class Floor:
    ...     mu: float = 0.8
    >>> Floor(3.0)
    Traceback (most recent call last):
    ...
    ValueError: mu must be in (0, 2], got 3.0
    """
    def decorate(cls):
        own = cls.__dict__.get("__post_init__")

        def __post_init__(self):
            for name, allowed in ranges.items():
                allowed.check(name, getattr(self, name))
            if own is not None:
                own(self)

        cls.__post_init__ = __post_init__
        cls.BOUNDS = dict(ranges)
        return cls
    return decorate
