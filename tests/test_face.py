"""The notebooks' one face: they import from ``odolab`` and ``odolab.course`` only, and every name
of those two faces is the object of the module it comes from.
"""
import ast
import importlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

import odolab
import odolab.course

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))
FACES = {"odolab": odolab, "odolab.course": odolab.course}


def _imports(path):
    """(module, names) of every import of a notebook's code cells."""
    for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
        if cell["cell_type"] == "code":
            for node in ast.walk(ast.parse("".join(cell["source"]))):
                if isinstance(node, ast.ImportFrom):
                    yield node.module, [a.name for a in node.names]
                elif isinstance(node, ast.Import):
                    yield from ((a.name, []) for a in node.names)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_a_notebook_imports_the_kit_from_its_two_faces_only(path):
    kit = [(module, names) for module, names in _imports(path) if module.split(".")[0] == "odolab"]
    assert kit, f"{path.name} imports nothing of the kit"
    for module, names in kit:
        assert module in FACES, f"{path.name} imports {names} from {module}: import them from odolab or odolab.course"
        for name in names:
            assert hasattr(FACES[module], name), f"{path.name}: {module} has no {name}"


def test_every_name_of_the_faces_is_its_modules_own():
    for face, tables in ((odolab, odolab.NAMES), (odolab.course, odolab.course.NAMES)):
        for module, names in tables.items():
            source = importlib.import_module(f"{face.__name__}.{module}")
            for name in names:
                assert getattr(face, name) is getattr(source, name), (face.__name__, name)
                assert name in face.__all__ and name in dir(face)
    for name, module in odolab.NAMESPACES.items():
        assert getattr(odolab, name) is importlib.import_module(f"odolab.{module}")
    assert not set(odolab.NAMESPACES) & {n for names in odolab.NAMES.values() for n in names}
    assert len(odolab.__all__) == len(set(odolab.__all__))


def test_an_unknown_name_is_an_attribute_error_that_names_it():
    for face in FACES.values():
        with pytest.raises(AttributeError, match="no_such_name"):
            face.no_such_name  # noqa: B018


def test_importing_the_face_imports_no_experiment():
    """The face imports on first use: ``import odolab`` loads neither an experiment nor scipy."""
    run = subprocess.run([sys.executable, "-c", "import sys, odolab, odolab.course; "
                          "print(sorted(m for m in sys.modules if m.startswith(('odolab.', 'scipy'))))"],
                         capture_output=True, text=True, check=True)
    assert json.loads(run.stdout.replace("'", '"')) == ["odolab.course"]
