"""The course's two editions: the full one (teachers, CI) and the one a class receives.

A *solution cell* is a cell tagged ``solution``: a code cell (hidden in the
full edition: ``jupyter.source_hidden``, no stored output, tagged
``nbval-ignore-output``, see :func:`tidy`) or a markdown cell holding a worked
solution that must not run on Run-All (the capstone's, collapsed in ``<details>``).
The student edition drops every solution cell and clears every output
(:func:`student_edition`); it must still run top to bottom, so no later cell may
need a name that only a solution cell defines.

Notebooks are read and written as plain JSON (nbformat 4, indent 1), so this
module needs no Jupyter package.

>>> nb = {"cells": [{"cell_type": "code", "metadata": {"tags": ["solution"]}, "source": "x = 1",
...                  "outputs": [{"output_type": "stream", "name": "stdout", "text": "1"}],
...                  "execution_count": 3}], "metadata": {}, "nbformat": 4, "nbformat_minor": 5}
>>> tidy(nb)["cells"][0]["outputs"], tidy(nb)["cells"][0]["metadata"]["jupyter"]
([], {'source_hidden': True})
>>> student_edition(nb)["cells"]
[]
"""
from __future__ import annotations

import copy
import importlib.util
import json
from pathlib import Path

SOLUTION = "solution"
IGNORE_OUTPUT = "nbval-ignore-output"


def is_solution(cell):
    """Whether ``cell`` (a notebook cell as a dict) is a solution cell."""
    return SOLUTION in cell.get("metadata", {}).get("tags", [])


def _cleared(cell):
    if cell["cell_type"] == "code":
        cell["outputs"], cell["execution_count"] = [], None
        cell["metadata"].pop("execution", None)
    return cell


def tidy(notebook):
    """The full edition: solution cells hidden, without output, not compared by nbval (a copy)."""
    nb = copy.deepcopy(notebook)
    for cell in nb["cells"]:
        if is_solution(cell) and cell["cell_type"] == "code":
            _cleared(cell)
            cell["metadata"].setdefault("jupyter", {})["source_hidden"] = True
            tags = cell["metadata"]["tags"]
            if IGNORE_OUTPUT not in tags:
                tags.append(IGNORE_OUTPUT)
    return nb


def student_edition(notebook):
    """The notebook as a class receives it: no solution cell, no output (a copy)."""
    nb = copy.deepcopy(notebook)
    nb["cells"] = [_cleared(cell) for cell in nb["cells"] if not is_solution(cell)]
    return nb


def read(path):
    """The notebook at ``path`` as a JSON dict."""
    return json.loads(Path(path).read_text(encoding="utf-8"))


def write(notebook, path):
    """Write ``notebook`` (a JSON dict) to ``path`` as Jupyter writes it (indent 1, UTF-8)."""
    Path(path).write_text(json.dumps(notebook, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")


def course_folder():
    """The course's notebooks: ``notebooks/`` of the source checkout this package runs from, else
    the copy installed with the package (``odolab.course.notebooks``: the notebooks, not the guide).
    """
    checkout = Path(__file__).resolve().parents[2] / "notebooks"
    if checkout.is_dir():
        return checkout
    spec = importlib.util.find_spec("odolab.course.notebooks")
    folder = Path(next(iter(spec.submodule_search_locations))) if spec else None
    if folder is None or not any(folder.glob("*.ipynb")):
        raise ValueError("the course's notebooks are neither in a source checkout nor installed with the package")
    return folder


def write_student_edition(out_dir, source=None):
    """Write every notebook of ``source`` (default :func:`course_folder`) to ``out_dir`` as
    :func:`student_edition`; return the paths written.  The teacher's guide is not copied.
    """
    source = Path(source) if source is not None else course_folder()
    out = Path(out_dir)
    if out.exists() and any(out.iterdir()):
        raise ValueError(f"out_dir must be a new or empty folder, got {str(out)!r} (not empty)")
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for path in sorted(source.glob("*.ipynb")):
        write(student_edition(read(path)), out / path.name)
        written.append(out / path.name)
    return written
