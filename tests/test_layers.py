"""The package's layers: data flows down the list, imports only point up it.

A module of a layer may import its own layer and the layers above it, never one
below; so ``course`` (what the notebooks show) is imported by nothing but the CLI,
and the physics never reaches for a calibration method.
"""
import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "odolab"
LAYERS = ["_validate", "kinematics", "errors", "sensors", "tracks", "physics", "robots", "drive",
          "calibration", "experiments", "recordings", "course", "cli"]
"""The layers, top (imported by all) to bottom (imports all)."""
EXEMPT = {"__init__", "__main__"}
"""The package's front door (it re-exports the public API) and ``python -m odolab``."""


def _layer(module):
    """The layer of ``odolab.a.b`` or of the file path a/b.py: its first component."""
    return module.split(".")[0]


def _imports(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("odolab"):
            names = [node.module] if node.module != "odolab" else [f"odolab.{a.name}" for a in node.names]
            yield from ((node.lineno, n) for n in names)
        elif isinstance(node, ast.Import):
            yield from ((node.lineno, a.name) for a in node.names if a.name.startswith("odolab."))


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).with_suffix("")
        if rel.parts[-1] in EXEMPT and len(rel.parts) == 1:
            continue
        yield ".".join(rel.parts), path


def test_every_module_belongs_to_a_layer():
    unknown = {m for m, _ in _modules() if _layer(m) not in LAYERS}
    assert not unknown, f"modules outside the layers: {sorted(unknown)} (add them to LAYERS or move them)"


@pytest.mark.parametrize("module,path", list(_modules()), ids=lambda v: v if isinstance(v, str) else "")
def test_imports_point_up_the_layers(module, path):
    own = LAYERS.index(_layer(module))
    bad = [f"line {line}: {name}" for line, name in _imports(path)
           if _layer(name.removeprefix("odolab.")) in LAYERS
           and LAYERS.index(_layer(name.removeprefix("odolab."))) > own]
    assert not bad, f"{module} ({LAYERS[own]}) imports a lower layer: {bad}"


def test_the_layer_check_catches_a_wrong_import(tmp_path):
    wrong = tmp_path / "bad.py"
    wrong.write_text("from odolab.course import plots\nimport odolab.physics.world\n")
    assert [n for _, n in _imports(wrong)] == ["odolab.course", "odolab.physics.world"]
