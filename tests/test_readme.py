"""README.md's two commands are what CI runs and what a newcomer types."""
import os
import re
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _commands():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```bash\n(.*?)```", text, flags=re.S)
    return [blocks[0].strip(), blocks[1].strip()]


def test_readme_starts_with_install_and_test_commands():
    install, test = _commands()
    assert "jupyter lab" in install and "notebooks/" in install
    assert '".[test]"' in test and "pytest --nbval" in test
    assert test.endswith("&& python -m pytest -m classroom -n 0 -rP")     # the grading test, on its own


def test_ci_runs_exactly_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert _commands()[1] in ci


def test_the_tests_never_touch_the_courses_environment():
    install, test = _commands()
    assert install.startswith("python3 -m venv .venv ") and test.startswith("python3 -m venv .venv-test ")
    assert "rm -rf" not in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert all("-c binder/constraints.txt" in command for command in (install, test))    # the versions CI tests


def test_readme_notebook_exists():
    install, _ = _commands()
    notebook = re.search(r"notebooks/\S+\.ipynb", install).group(0)
    assert (ROOT / notebook).exists()


def test_binder_installs_the_course_with_the_pins_ci_uses():
    import tomllib
    requirements = (ROOT / "binder" / "requirements.txt").read_text(encoding="utf-8").split()
    assert ".[lab]" in requirements and "constraints.txt" in requirements
    pins = {}
    for line in (ROOT / "binder" / "constraints.txt").read_text(encoding="utf-8").splitlines():
        if pin := line.split("#", 1)[0].strip():                      # pip-compile's "# via" notes dropped
            name, version = pin.split("==")
            pins[name.lower().replace("_", "-")] = version
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    extras = project["optional-dependencies"]
    wanted = project["dependencies"] + extras["lab"] + extras["test"]
    for requirement in wanted:
        name = re.match(r"[A-Za-z0-9_.-]+", requirement).group(0).lower().replace("_", "-")
        if name == "odolab":                      # the test extra includes the lab extra
            continue
        assert name in pins, f"{name} is not pinned in binder/constraints.txt"
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert 'PIP_CONSTRAINT="$PWD/binder/constraints.txt"' in ci


def test_binder_badge_opens_the_start_notebook():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    link = re.search(r"mybinder\.org/v2/gh/[^)\s]+", text).group(0)
    notebook = re.search(r"urlpath=lab/tree/(\S+\.ipynb)", link).group(1)
    assert (ROOT / notebook).exists()


def test_binder_keeps_the_teachers_guide_out_of_the_learners_files(tmp_path):
    """Binder runs binder/postBuild in its copy of the repository: the guide, with the answers, goes;
    the notebooks stay.
    """
    copy = tmp_path / "repo"
    shutil.copytree(ROOT / "notebooks", copy / "notebooks")
    post_build = ROOT / "binder" / "postBuild"
    assert os.access(post_build, os.X_OK)
    subprocess.run([str(post_build)], cwd=copy, check=True)
    assert not (copy / "notebooks" / "README.md").exists()
    assert sorted(p.name for p in (copy / "notebooks").glob("*.ipynb")) == sorted(
        p.name for p in (ROOT / "notebooks").glob("*.ipynb"))


def test_the_readme_gives_the_command_that_wrote_the_pins():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    header = (ROOT / "binder" / "constraints.txt").read_text(encoding="utf-8").splitlines()[:6]
    (command,) = [line.strip("# ").strip() for line in header if line.lstrip("# ").startswith("pip-compile ")]
    assert f"pip install pip-tools && {command}`" in readme


def test_the_readmes_package_map_names_every_module():
    """Each module of the package is named (``name.py`` or ``name``) in README.md's map of it."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start = text.index("\nodolab/\n")
    block = text[start:text.index("```", start)]
    missing = [str(p.relative_to(ROOT)) for p in sorted((ROOT / "odolab").rglob("*.py"))
               if p.name not in ("__init__.py", "__main__.py")
               and not re.search(rf"(?<![\w.]){re.escape(p.stem)}(\.py)?\b", block)]
    assert not missing, f"README.md's package map does not name {missing}"
