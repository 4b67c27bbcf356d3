"""Docs that cannot go stale: every ``odolab.…`` name that a docstring, a notebook or a README
mentions is one the package has (a module, or an attribute or dataclass field of one).
"""
import dataclasses
import importlib
import importlib.util
import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = re.compile(r"odolab(?:\.[A-Za-z_]\w*)+")
SOURCES = [*sorted((ROOT / "odolab").rglob("*.py")), *sorted((ROOT / "notebooks").glob("*.ipynb")),
           ROOT / "notebooks" / "README.md", ROOT / "README.md"]


SHIPPED = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-dir"]
"""Packages an install has that a checkout keeps elsewhere (``odolab.course.notebooks`` is notebooks/)."""


def _resolves(reference):
    """Whether ``reference`` names a module, a shipped folder, or an attribute or dataclass field."""
    if reference in SHIPPED:
        return (ROOT / SHIPPED[reference]).is_dir()
    parts = reference.split(".")
    for n in range(len(parts), 0, -1):
        name = ".".join(parts[:n])
        try:
            if importlib.util.find_spec(name) is None:
                continue
        except ModuleNotFoundError:
            continue
        obj = importlib.import_module(name)
        for attribute in parts[n:]:
            fields = {f.name for f in dataclasses.fields(obj)} if dataclasses.is_dataclass(obj) else set()
            if attribute in fields:
                return attribute == parts[-1]
            if not hasattr(obj, attribute):
                return False
            obj = getattr(obj, attribute)
        return True
    return False


def _references():
    found = {}
    for path in SOURCES:
        for ref in REFERENCE.findall(path.read_text(encoding="utf-8")):
            found.setdefault(ref.rstrip("."), path.relative_to(ROOT))
    return found


def test_the_search_finds_the_references():
    refs = _references()
    assert len(refs) > 80 and "odolab.course.notebooks" in refs and "odolab.physics.world.World" in refs


@pytest.mark.parametrize("reference, where", sorted(_references().items()))
def test_every_reference_resolves(reference, where):
    assert _resolves(reference), f"{where} names {reference}, which odolab does not have"


def test_a_stale_reference_is_caught():
    assert not _resolves("odolab.world.World") and not _resolves("odolab.legs.support_pair")
    assert _resolves("odolab.physics.world.World") and _resolves("odolab.experiments.quadruped.Case.group")
