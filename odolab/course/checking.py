r"""How a learner's function is checked: hidden cases, the verdict, and the kit's own solutions refused.

:func:`check_function` calls a learner's function on :class:`Case`\ s and compares it with the
kit's answers; it names the first case that failed and how (expected vs got), says "not answered
yet" while the body is still ``...``, and fails a function that calls one of the kit's own
solutions (:func:`kit_calls`).  The exercises' cases and checks are in
:mod:`~odolab.course.function_checks`.
"""
from __future__ import annotations

import builtins
import dis
import importlib
import types
from dataclasses import dataclass

import numpy as np

from odolab.course.exercises import UNANSWERED, Check


@dataclass(frozen=True)
class Case:
    """One hidden case: a name a learner can act on, the arguments, and the kit's answer."""

    name: str
    args: tuple
    expected: object



def _short(value, digits=6):
    return np.array2string(np.asarray(value, dtype=float), precision=digits, separator=", ", suppress_small=True)


_GAP = {"float_kind": lambda v: f"{v:.2g}"}


def _mismatch(case, expected, got):
    """Expected and got with enough digits to tell them apart, and their difference."""
    scale = max(float(np.max(np.abs(expected), initial=0.0)), 1e-300)
    gap = float(np.max(np.abs(got - expected)))
    digits = int(min(16, max(6, np.ceil(np.log10(scale / max(gap, 1e-300))) + 2)))
    return Check(False, f"case '{case.name}': expected {_short(expected, digits)}, got {_short(got, digits)} "
                        f"(difference {np.array2string(got - expected, separator=', ', formatter=_GAP)}).")


def _is_stub(fn):
    """Whether ``fn``'s body does nothing (a docstring and ``...``): not answered yet."""
    code = getattr(fn, "__code__", None)
    quiet = {"RESUME", "NOP", "LOAD_CONST", "RETURN_VALUE", "RETURN_CONST", "POP_TOP", "CACHE"}
    return code is not None and all(i.opname in quiet for i in dis.get_instructions(code))


def _code_objects(fn):
    """``fn``'s code and every code nested in it (inner functions, comprehensions)."""
    todo, found = [fn.__code__], []
    while todo:
        code = todo.pop()
        found.append(code)
        todo += [c for c in code.co_consts if isinstance(c, types.CodeType)]
    return found


def _reachable(fn):
    """Every object ``fn`` can reach by a name: its globals, closure and imports, and their
    attributes that its code names (``odolab.kinematics.odometry.step`` as well as ``step``).
    """
    codes = _code_objects(fn)
    names = {n for code in codes for n in code.co_names} | {n for code in codes for n in code.co_freevars}
    scope = {**vars(builtins), **getattr(fn, "__globals__", {})}
    found = [fn] + [scope[n] for n in names if n in scope]
    found += [cell.cell_contents for cell in (getattr(fn, "__closure__", None) or ()) if cell.cell_contents]
    for code in codes:
        for instruction in dis.get_instructions(code):
            if instruction.opname == "IMPORT_NAME":
                try:
                    found.append(importlib.import_module(instruction.argval))
                except ImportError:
                    pass
    seen, todo = [], list(found)
    while todo:
        obj = todo.pop()
        if any(obj is s for s in seen):
            continue
        seen.append(obj)
        if isinstance(obj, types.ModuleType):
            todo += [getattr(obj, n) for n in names if hasattr(obj, n)]
    return seen


def kit_calls(fn, solutions):
    """The kit's functions among ``solutions`` that ``fn`` reaches, as ``module.function`` names.

    >>> from odolab.calibration import twincat
    >>> kit_calls(lambda sf, e: twincat.corrected_scale_factor(sf, e), [twincat.corrected_scale_factor])
    ['twincat.corrected_scale_factor']
    >>> kit_calls(lambda sf, e: sf / (1 + e), [twincat.corrected_scale_factor])
    []
    """
    reached = _reachable(fn)
    return [f"{s.__module__.rsplit('.', 1)[-1]}.{s.__name__}" for s in solutions if any(r is s for r in reached)]


def check_function(fn, cases, *, atol, rtol=1e-9, solutions=()):
    """Call ``fn(*case.args)`` on every case and compare with ``case.expected`` (to ``atol``/``rtol``);
    a ``fn`` that calls one of the kit's ``solutions`` fails, saying so.
    """
    if not callable(fn):
        return Check(False, f"{UNANSWERED}: define a function, got {fn!r}.")
    name = getattr(fn, "__name__", "your function")
    if hasattr(fn, "__code__") and (called := kit_calls(fn, solutions)):
        return Check(False, f"{name}() calls the kit's own {', '.join(called)}: "
                            "the exercise is to write the method yourself.")
    for case in cases:
        try:
            got = fn(*case.args)
        except Exception as error:  # a learner's bug, reported as a verdict, not a traceback
            return Check(False, f"case '{case.name}' raised {type(error).__name__}: {error}")
        if got is Ellipsis or (got is None and _is_stub(fn)):
            return Check(False, f"{UNANSWERED}: write the body of {name}().")
        if got is None:
            return Check(False, f"case '{case.name}': {name}() returned None: end it with `return` and its result.")
        try:
            got = np.asarray(got, dtype=float)
        except (TypeError, ValueError):
            return Check(False, f"case '{case.name}': expected numbers {_short(case.expected)}, got {got!r}.")
        expected = np.asarray(case.expected, dtype=float)
        if got.shape != expected.shape:
            return Check(False, f"case '{case.name}': expected shape {expected.shape}, got {got.shape}.")
        if not np.allclose(got, expected, rtol=rtol, atol=atol):
            return _mismatch(case, expected, got)
    return Check(True, f"{name}() agrees with the kit on all {len(cases)} hidden cases "
                       f"({', '.join(c.name for c in cases[:3])}, …).")

