"""The course's two editions: the full one keeps its solutions hidden and silent; the student
edition has none and still runs top to bottom before anything is answered (the notebooks with an
app run in the browser test, in JupyterLab; the others here, under nbval).
"""
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import browser_runs, notebooks_with_apps

from odolab import cli
from odolab.course import editions

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_the_full_edition_hides_its_solutions_without_output(path):
    nb = editions.read(path)
    solutions = [c for c in nb["cells"] if editions.is_solution(c)]
    assert solutions or path.stem == "00_start_here", "every lab has at least one worked solution"
    for cell in solutions:
        if cell["cell_type"] == "code":
            assert cell["outputs"] == [] and cell["metadata"]["jupyter"]["source_hidden"]
            assert editions.IGNORE_OUTPUT in cell["metadata"]["tags"]
    assert editions.tidy(nb) == nb, "run `odolab course tidy` after executing a notebook"


LABS = [p for p in NOTEBOOKS if p.stem not in ("00_start_here", "06_mystery_robot")]
"""The labs (01–05); 00 is the map and 06 the capstone, where the whole calibration is the learner's."""


@pytest.mark.parametrize("path", LABS, ids=lambda p: p.stem)
def test_every_lab_has_a_function_exercise(path):
    """Each lab asks the learner to write a method once: a function whose body is `...`,
    checked by one of odolab.course.function_checks' checks.
    """
    cells = ["".join(c["source"]) for c in editions.read(path)["cells"]
             if c["cell_type"] == "code" and not editions.is_solution(c)]
    exercises = [s for s in cells if "\n    ...\n" in s and "check_" in s]
    assert exercises, f"{path.name} has no function exercise"


def test_the_student_edition_has_no_solution_and_no_output_and_runs(tmp_path):
    out = tmp_path / "class"
    assert cli.main(["course", "student-edition", str(out)]) == 0
    written = sorted(out.glob("*.ipynb"))
    assert [p.name for p in written] == [p.name for p in NOTEBOOKS]
    for path in written:
        nb = json.loads(path.read_text(encoding="utf-8"))
        assert not any(editions.is_solution(c) for c in nb["cells"])
        assert all(c.get("outputs", []) == [] for c in nb["cells"])
        assert "worked_estimates" not in path.read_text(encoding="utf-8")
    in_the_browser = set(notebooks_with_apps()) if browser_runs() else set()   # test_browser.py runs those
    rest = [str(path) for path in written if path.name not in in_the_browser]
    assert rest, "every notebook has an app: this test would run none"
    run = subprocess.run([sys.executable, "-m", "pytest", "--nbval-lax", *rest, "-q", "--no-header", "-n", "0"],
                         cwd=ROOT, capture_output=True, text=True, timeout=1800)
    assert run.returncode == 0, run.stdout[-6000:] + run.stderr[-2000:]
    with pytest.raises(SystemExit):
        cli.main(["course", "student-edition", str(out)])       # not empty: an argparse-style error


def test_tidy_is_what_the_cli_does(tmp_path):
    source = NOTEBOOKS[1]
    copy = tmp_path / source.name
    nb = editions.read(source)
    for cell in nb["cells"]:
        if editions.is_solution(cell):
            cell["outputs"] = [{"output_type": "stream", "name": "stdout", "text": "42"}]
    editions.write(nb, copy)
    assert cli.main(["course", "tidy", str(copy)]) == 0
    assert editions.read(copy) == editions.read(source)


DROP_IN_SOLUTIONS = {
    "01_odometry_basics.ipynb": ("step",),
    "02_line_and_spin.ipynb": ("corrected_scale_factor", "corrected_wheel_base", "rescaled", "umbmark"),
    "03_car_on_the_track.ipynb": ("solve_headings",),
    "04_quadruped_mbo.ipynb": ("support_pair", "support_pair_of", "stance_increments"),
}
"""Per notebook, the kit's functions that do what one of its exercises asks, with its signature."""


@pytest.mark.parametrize("name", sorted(DROP_IN_SOLUTIONS))
def test_no_notebook_names_the_kits_solution_of_its_own_exercise(name):
    """A learner reads the notebook: no cell outside the solutions imports or calls the kit's answer."""
    notebook = json.loads((ROOT / "notebooks" / name).read_text(encoding="utf-8"))
    for cell in notebook["cells"]:
        if cell["cell_type"] != "code" or "solution" in cell["metadata"].get("tags", []):
            continue
        text = "".join(cell["source"])
        for solution in DROP_IN_SOLUTIONS[name]:
            assert not re.search(rf"\.{solution}\(|import [^\n]*\b{solution}\b", text), (name, solution, text[:200])
