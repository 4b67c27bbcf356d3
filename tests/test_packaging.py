"""What installing odolab pulls in, and what Binder will build: checked before a user finds out."""
import json
import os
import re
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
SERVER = {"jupyterlab", "jupyter-server", "notebook", "tornado", "pyzmq", "jupyter-client", "ipykernel"}
"""Jupyter's server side: what a browser's Pyodide kernel cannot install."""


def _name(requirement):
    return re.match(r"[A-Za-z0-9_.-]+", requirement).group(0).lower().replace("_", "-")


def _closure(requirements):
    """Every distribution the requirements pull in (their extras not taken), from installed metadata."""
    seen, todo = set(), [_name(r) for r in requirements]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        for text in metadata.requires(name) or []:
            req = Requirement(text)
            if req.marker is None or req.marker.evaluate({"extra": ""}):   # this platform, no extras
                todo.append(_name(text))
    return seen


def test_the_package_itself_needs_no_jupyter_server():
    pulled = _closure(PROJECT["dependencies"])
    assert {"numpy", "scipy", "matplotlib", "pymunk", "ipywidgets"} <= pulled
    assert not pulled & SERVER, f"`pip install .` would pull in {sorted(pulled & SERVER)}"
    assert "jupyterlab" in _closure(PROJECT["optional-dependencies"]["lab"])


def test_nbgrader_comes_with_the_teacher_extra_only():
    extras = PROJECT["optional-dependencies"]
    assert "nbgrader" in _closure(extras["teacher"])
    assert "nbgrader" not in _closure(PROJECT["dependencies"]) | _closure(extras["lab"])


def test_the_licence_is_an_spdx_expression_with_its_files_and_the_build_backend_is_bounded():
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert PROJECT["license"] == "MIT" and all((ROOT / f).is_file() for f in PROJECT["license-files"])
    assert "MIT License" in (ROOT / "LICENSE").read_text(encoding="utf-8")
    (backend,) = pyproject["build-system"]["requires"]
    assert re.fullmatch(r"setuptools>=\d+,<\d+", backend.split("#")[0].strip()), backend
    assert PROJECT["authors"] and PROJECT["classifiers"] and PROJECT["urls"]["Source"]


def test_the_python_floor_is_the_one_ci_tests():
    floor = re.match(r">=\s*3\.(\d+)", PROJECT["requires-python"]).group(1)
    assert sys.version_info[:2] >= (3, int(floor))
    assert tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["ruff"]["target-version"] == f"py3{floor}"


def test_binder_builds_with_the_python_ci_tests():
    runtime = (ROOT / "binder" / "runtime.txt").read_text(encoding="utf-8").strip()
    assert runtime == f"python-{sys.version_info.major}.{sys.version_info.minor}"


def _pip(*args, timeout=900):
    env = {k: v for k, v in os.environ.items() if k != "PIP_CONSTRAINT"}       # the pins are the subject here
    return subprocess.run([sys.executable, "-m", "pip", *args], capture_output=True, text=True, timeout=timeout,
                          env=env)


def _index_reachable(tmp_path):
    return _pip("download", "--no-deps", "--dest", str(tmp_path), "--only-binary=:all:", "six==1.16.0", "-q",
                timeout=120).returncode == 0


def test_binder_pins_resolve_for_binders_python(tmp_path):
    """Pip resolves every pin of binder/constraints.txt as wheels for runtime.txt's Python (needs the index).

    runtime.txt names a minor version (repo2docker takes its newest patch release); pins may need a
    patch release (soupsieve 4.1.4 needs 3.11.5), so this resolves for CI's own patch release of it.
    """
    if not _index_reachable(tmp_path / "probe"):
        pytest.skip("the package index is not reachable (offline): Binder's resolution is checked in CI")
    minor = (ROOT / "binder" / "runtime.txt").read_text(encoding="utf-8").strip().removeprefix("python-")
    assert minor == f"{sys.version_info.major}.{sys.version_info.minor}"
    version = f"{minor}.{sys.version_info.micro}"
    pins = [pin for line in (ROOT / "binder" / "constraints.txt").read_text().splitlines()
            if (pin := line.split("#", 1)[0].strip())]              # pip-compile's "# via" notes dropped
    (tmp_path / "pins.txt").write_text("\n".join(pins))
    run = _pip("install", "--dry-run", "--ignore-installed", "--quiet", "--report", str(tmp_path / "report.json"),
               "--python-version", version, "--only-binary=:all:", "--no-deps", "--target", str(tmp_path / "target"),
               "-r", str(tmp_path / "pins.txt"))
    assert run.returncode == 0, run.stderr[-3000:]
    resolved = {item["metadata"]["name"].lower().replace("_", "-")
                for item in json.loads((tmp_path / "report.json").read_text())["install"]}
    assert len(resolved) == len(pins)


def test_importing_the_kit_leaves_scipy_stats_for_later():
    """``scipy.stats`` alone took half of ``import odolab``: it is imported where a test statistic is computed."""
    run = subprocess.run([sys.executable, "-c", "import sys, odolab; print('scipy.stats' in sys.modules)"],
                         capture_output=True, text=True, check=True)
    assert run.stdout.strip() == "False"


def test_the_wheel_alone_gives_the_command_line_and_the_course(tmp_path):
    """A fresh virtual environment with the wheel and no extra: the commands a teacher starts with
    exit 0 with no traceback, the student edition included (the notebooks ship inside the package),
    and notebook 04's stored seed studies are there.
    """
    if not _index_reachable(tmp_path / "probe"):
        pytest.skip("the package index is not reachable (offline): the wheel's install is checked in CI")
    wheel = tmp_path / "wheel"
    run = _pip("wheel", "--no-deps", "--quiet", "--wheel-dir", str(wheel), str(ROOT))
    assert run.returncode == 0, run.stderr[-2000:]
    env = tmp_path / "env"
    subprocess.run([sys.executable, "-m", "venv", str(env)], check=True)
    python = str(env / "bin" / "python")
    # --no-compile: Python compiles what it imports anyway; byte-compiling every installed module
    # first took half of this install (41 s against 19.5 s here)
    install = subprocess.run([python, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-compile",
                              *(str(p) for p in wheel.glob("*.whl")), "-c", str(ROOT / "binder" / "constraints.txt")],
                             capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert install.returncode == 0, install.stderr[-3000:]
    commands = ["odolab --version", "odolab data list", "odolab log diff/square/230620202042 --json",
                f"odolab course student-edition {tmp_path / 'class'}", "odolab paper car --json | head -c 20",
                "python -c 'from odolab.experiments import seeds; assert len(seeds.stored()[\"ablation\"]) == 3'"]
    for command in commands:
        done = subprocess.run(f"{env / 'bin'}/{command}", shell=True, capture_output=True, text=True, cwd=tmp_path,
                              timeout=300)
        assert done.returncode == 0 and "Traceback" not in done.stderr, (command, done.stderr[-2000:])
    assert sorted(p.name for p in (tmp_path / "class").iterdir()) == sorted(
        p.name for p in (ROOT / "notebooks").glob("*.ipynb"))                   # every notebook, and no guide


def test_the_citation_file_cites_this_version_and_the_papers_the_readme_names():
    import tomllib

    import yaml
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert citation["cff-version"] == "1.2.0" and citation["type"] == "software"
    assert (citation["version"], citation["license"]) == (project["version"], project["license"])
    assert citation["repository-code"] == project["urls"]["Source"]
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    references = " ".join(readme[readme.index("## References"):].split())     # lines joined
    for reference in citation["references"]:              # every cited work is in the README's references
        assert reference["title"] in references and reference.get("authors")
