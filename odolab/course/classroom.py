r"""The course as an nbgrader course: the same notebooks, with nbgrader's cell metadata.

The full edition marks each exercise by a pair of cells: the learner's cell (an answer
``= None`` or a function whose body is ``...``, and its check call) and, after it, a cell
tagged ``solution`` that answers it.  :func:`graded` turns each pair into nbgrader's three
parts: the learner's cell with the answer in a solution region (``### BEGIN SOLUTION`` …
``### END SOLUTION``, which ``nbgrader generate_assignment`` replaces by a stub), and a
locked, autograded test cell that runs the same check: one point for a value or a short
answer, two for a function, whose test cell also runs the check on hidden cases drawn
from the course's secret (``### BEGIN HIDDEN TESTS``, never released).  Every prediction
(``my_prediction = None``) becomes a manually graded answer; the capstone's worked solutions
(markdown) are left out.  So both editions come from one source.

:func:`write_course` lays out a complete nbgrader course folder: ``nbgrader_config.py``,
``source/<assignment>/<assignment>.ipynb`` for each lab and the capstone, and the secret
beside them (``odolab_secret.txt``, outside ``source/``: a release never holds it).

>>> nb = {"cells": [
...     {"cell_type": "code", "metadata": {}, "source": "x = None   # your answer\ncheck_x(x)"},
...     {"cell_type": "code", "metadata": {"tags": ["solution"]}, "source": "x = 2\nassert check_x(x)\ncheck_x(x)"}],
...     "metadata": {}, "nbformat": 4, "nbformat_minor": 5}
>>> learner, test = graded(nb, "demo", secret=b"k")["cells"]
>>> print(learner["source"])
x = None   # your answer
### BEGIN SOLUTION
x = 2
### END SOLUTION
check_x(x)
>>> test["metadata"]["nbgrader"]["points"], test["metadata"]["nbgrader"]["locked"]
(1, True)
"""
from __future__ import annotations

import copy
import hashlib
import hmac
import re
import secrets
from pathlib import Path

from odolab.course import editions

ASSIGNMENTS = ("01_odometry_basics", "02_line_and_spin", "03_car_on_the_track", "04_quadruped_mbo",
               "05_real_robot_data", "06_mystery_robot")
"""The graded assignments: every lab and the capstone (00 has no exercise)."""

POINTS = {"value": 1, "function": 2, "prediction": 1}
"""Points of an answer (a number or a word), a function exercise, and a prediction (graded by hand)."""

SECRET_FILE = "odolab_secret.txt"
CONFIG = '''\
# nbgrader's configuration for the odolab course (written by `odolab course nbgrader`).
c = get_config()  # noqa: F821 (nbgrader defines it)
c.CourseDirectory.course_id = "odolab"
c.CourseDirectory.assignment_id = ""
# What a learner finds where an answer was: the cell still runs, so Run All goes on
# (the later cells say "answer Exercise n first" instead of failing).
c.ClearSolutions.code_stub = {"python": "# YOUR CODE HERE"}
c.ClearSolutions.text_stub = "YOUR ANSWER HERE"
c.ExecutePreprocessor.timeout = 600
c.Execute.timeout = 600
'''


def salt(secret, assignment, grade_id):
    """The hidden cases' salt of one exercise: an HMAC-SHA256 of its name under the course secret (an int)."""
    digest = hmac.new(secret, f"{assignment}/{grade_id}".encode(), hashlib.sha256).digest()
    return int.from_bytes(digest[:8], "big")


def _meta(grade_id, *, solution=False, grade=False, locked=False, points=None):
    meta = {"grade": grade, "grade_id": grade_id, "locked": locked, "schema_version": 3,
            "solution": solution, "task": False}
    if points is not None:
        meta["points"] = points
    return meta


def _lines(cell):
    source = cell["source"]
    return ("".join(source) if isinstance(source, list) else source).splitlines()


def _code(lines, nbgrader, tags=()):
    return {"cell_type": "code", "execution_count": None, "id": nbgrader["grade_id"].replace("_", "-"),
            "outputs": [], "source": "\n".join(lines),
            "metadata": {"nbgrader": nbgrader, **({"tags": list(tags)} if tags else {})}}


def _is_check(line):
    return re.match(r"check_\w+\(", line) is not None


def _with_region(solution_lines):
    """A function's solution with its body (after the docstring) in a solution region."""
    lines = [line for line in solution_lines if not line.startswith("# Solution") and not _is_check(line)]
    start = next(i for i, line in enumerate(lines) if line.startswith("def "))
    quote = next(i for i in range(start + 1, len(lines)) if '"""' in lines[i])
    end = quote if lines[quote].count('"""') == 2 else next(i for i in range(quote + 1, len(lines))
                                                            if '"""' in lines[i])
    body = lines[end + 1:]
    while body and not body[-1].strip():
        body.pop()
    indent = re.match(r"\s*", body[0]).group(0)
    return lines[:end + 1] + [f"{indent}### BEGIN SOLUTION", *body, f"{indent}### END SOLUTION"]


def _test(check, grade_id, points, hidden_salt=None):
    lines = [f"verdict = {check}", "print(verdict)", "assert verdict, verdict.message"]
    if hidden_salt is not None:                        # the same check on cases drawn from the course secret
        lines += ["### BEGIN HIDDEN TESTS", f"verdict = {check[:-1]}, salt={hidden_salt})",
                  "assert verdict, 'hidden cases: ' + verdict.message", "### END HIDDEN TESTS"]
    return _code(lines, _meta(f"test_{grade_id}", grade=True, locked=True, points=points))


def _exercise(exercise, solution, assignment, grade_id, secret):
    """The learner's cell (answer in a solution region) and its autograded test cell."""
    mine, answer = _lines(exercise), _lines(solution)
    checks = [line for line in mine if _is_check(line)]
    if len(checks) != 1:
        raise ValueError(f"an exercise cell must end in one check call, got {checks!r} in {assignment}")
    if any(line.startswith("def ") for line in mine):
        learner = _with_region(answer) + ["", ""] + checks
        test = _test(checks[0], grade_id, POINTS["function"], salt(secret, assignment, grade_id))
    else:
        given = [line for line in answer
                 if not line.startswith(("assert ", "# Solution")) and not _is_check(line)]
        learner = [line for line in mine if not _is_check(line)] + \
            ["### BEGIN SOLUTION", *given, "### END SOLUTION"] + checks
        test = _test(checks[0], grade_id, POINTS["value"])
    return [_code(learner, _meta(grade_id, solution=True)), test]


def _prediction(cell, grade_id):
    """A prediction, graded by a person: the learner's reasoning, not a value."""
    lines = _lines(cell) + ["### BEGIN SOLUTION", "### END SOLUTION"]
    return _code(lines, _meta(grade_id, solution=True, grade=True, points=POINTS["prediction"]))


def capstone_key(secret):
    """The key of the capstone's robots (derived from the course secret, which no notebook holds)."""
    return hmac.new(secret, b"capstone robots", hashlib.sha256).digest()


def _seed_cell(cell, key):
    """The capstone's seed: in a graded course, the student's own (from the student id), given by the teacher."""
    lines = _lines(cell)
    at = next(i for i, line in enumerate(lines) if line.startswith("SEED ="))
    region = ["### BEGIN SOLUTION", "from odolab.course import assessment",
              f"SEED = assessment.student_seed(bytes.fromhex({key.hex()!r}), assessment.student_id())",
              "### END SOLUTION"]
    lines = lines[:at] + ["SEED = None          # ← the number your teacher gave you"] + region + lines[at + 1:]
    return _code(lines, _meta("capstone_seed", solution=True))


def _worked(cell, grade_id):
    """A worked solution (markdown, never run in the full edition) as the graded course's solution region."""
    code = re.search(r"```python\n(.*?)```", "".join(_lines_text(cell)), re.S).group(1).rstrip().splitlines()
    names = [m.group(1) for line in code if (m := re.match(r"worked_(\w+) = ", line))]
    return _code(["### BEGIN SOLUTION", *code, *(f"{n} = worked_{n}" for n in names), "### END SOLUTION"],
                 _meta(grade_id, solution=True))


def _lines_text(cell):
    return "\n".join(_lines(cell))


def _capstone_tests(robot, estimates, key, kind):
    """The capstone's autograded cells: its log, plan and estimates, graded from the robot's log (partial credit)."""
    from odolab.course import assessment
    grade = f"{kind}_assessment"
    first = ["import importlib", "", "from odolab.course import assessment, mystery", "",
             "importlib.reload(mystery)", "importlib.reload(assessment)   # the grader's own code, whatever ran before",
             f"{grade} = assessment.assess({robot}, {estimates})",
             "### BEGIN HIDDEN TESTS",
             f"{grade} = assessment.assess({robot}, {estimates}, seed=assessment.student_seed("
             f"bytes.fromhex({key.hex()!r}), assessment.student_id()))",
             "### END HIDDEN TESTS", f"print({grade})", f'{grade}.points["log"]']
    cells = [first] + [[f'{grade}.points["{part}"]'] for part in ("plan", "estimates")]
    return [_code(lines, _meta(f"test_{kind}_{part}", grade=True, locked=True,
                               points=assessment.POINTS[kind][part]))
            for lines, part in zip(cells, ("log", "plan", "estimates"), strict=True)]


def graded(notebook, assignment, secret):
    """``notebook`` (the full edition, as a dict) with nbgrader's metadata (a copy); ``secret`` bytes."""
    nb = copy.deepcopy(notebook)
    cells, out, k, p, w = nb["cells"], [], 0, 0, 0
    key = capstone_key(secret)
    for i, cell in enumerate(cells):
        following = cells[i + 1] if i + 1 < len(cells) else None
        text = _lines(cell)
        if editions.is_solution(cell):
            if cell["cell_type"] == "markdown" and "```python" in _lines_text(cell):
                w += 1
                out.append(_worked(cell, f"worked_{w}"))
            continue                                   # else answered in the learner's cell before it
        if cell["cell_type"] == "code" and any(line.startswith("SEED =") for line in text):
            out.append(_seed_cell(cell, key))
            continue
        if cell["cell_type"] == "code" and text and text[0].startswith(("grade(robot,", "grade(car,")):
            out.append(editions.student_edition({"cells": [cell]})["cells"][0])
            robot = "robot" if text[0].startswith("grade(robot,") else "car"
            kind = "diffdrive" if robot == "robot" else "carlike"
            out += _capstone_tests(robot, "estimates" if robot == "robot" else "car_estimates", key, kind)
            continue
        if cell["cell_type"] == "code" and following and editions.is_solution(following) \
                and following["cell_type"] == "code":
            k += 1
            out += _exercise(cell, following, assignment, f"exercise_{k}", secret)
        elif cell["cell_type"] == "code" and _lines(cell) and _lines(cell)[0].startswith("my_prediction = None"):
            p += 1
            out.append(_prediction(cell, f"prediction_{p}"))
        else:
            out.append(editions.student_edition({"cells": [cell]})["cells"][0])
    nb["cells"] = out
    return nb


def write_course(course_dir, source=None, secret=None):
    """Write an nbgrader course to ``course_dir`` (new or empty) from the full edition in ``source``
    (default the course's notebooks); ``secret`` (bytes) defaults to a fresh random one.
    Returns the notebooks written.
    """
    source = Path(source) if source is not None else editions.course_folder()
    course = Path(course_dir)
    if course.exists() and any(course.iterdir()):
        raise ValueError(f"course_dir must be a new or empty folder, got {str(course)!r} (not empty)")
    secret = secret if secret is not None else secrets.token_bytes(32)
    course.mkdir(parents=True, exist_ok=True)
    (course / SECRET_FILE).write_text(secret.hex() + "\n", encoding="utf-8")
    (course / "nbgrader_config.py").write_text(CONFIG, encoding="utf-8")
    written = []
    for name in ASSIGNMENTS:
        folder = course / "source" / name
        folder.mkdir(parents=True)
        editions.write(graded(editions.read(source / f"{name}.ipynb"), name, secret), folder / f"{name}.ipynb")
        written.append(folder / f"{name}.ipynb")
    return written
