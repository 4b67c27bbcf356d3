"""Test settings, and what two test files share.

- Property tests draw the same examples on every run (determinism).
- The student edition runs once: the browser test runs it in JupyterLab for every notebook with an
  app (:func:`notebooks_with_apps`), and ``test_editions.py`` runs the rest under nbval, or all
  of it where the browser test cannot run (:func:`browser_runs`).
- The notebooks run on another CPU's floating-point path, with the other app backend.  nbval
  compares outputs digit for digit, and the last digit of a float can depend on the CPU: numpy
  picks SIMD kernels at run time (AVX-512, AVX2, or the baseline), and OpenBLAS picks kernels for
  the core it finds; a learner's laptop, Binder and the next CI machine all take other paths.  So
  the kernels nbval starts compute with numpy's dispatch cut down to its baseline and OpenBLAS
  forced onto an older core's kernels, and draw the live apps as Agg-rendered images instead of
  ipympl's canvas: the stored outputs, made on a full machine with ipympl, must come out of that
  run unchanged.  One execution of each notebook serves both checks.  The tests under ``tests/``
  keep this machine's own environment (an autouse fixture restores it), and the browser test
  drives ipympl's canvas in a real JupyterLab.
"""
import importlib.util
import json
import os
import platform
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import settings

settings.register_profile("odolab", derandomize=True, deadline=None)
settings.load_profile("odolab")

OLDER_BLAS_CORE = {"x86_64": "Nehalem", "amd64": "Nehalem", "aarch64": "ARMV8", "arm64": "ARMV8"}
"""An OpenBLAS core type every machine of that architecture can run (SSE4.2 on x86-64)."""

_PROBE = """
import json
try:
    import numpy._core._multiarray_umath as umath
except ImportError:  # numpy 1.x
    import numpy.core._multiarray_umath as umath
import scipy.linalg  # noqa: F401  (loads scipy's OpenBLAS too)
from threadpoolctl import threadpool_info
print(json.dumps({"simd": [f for f in umath.__cpu_dispatch__ if umath.__cpu_features__.get(f)],
                  "blas": sorted({i.get("architecture") for i in threadpool_info()
                                  if i.get("internal_api") == "openblas"})}))
"""


def cpu_path(env=None):
    """The SIMD features numpy dispatches to and the OpenBLAS core types, in a fresh interpreter."""
    out = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def other_cpu_settings(here):
    """The environment variables that make this machine compute like an older one (``{}`` where no
    older OpenBLAS core is known for this architecture); ``here`` is this machine's `cpu_path`.
    """
    core = OLDER_BLAS_CORE.get(platform.machine().lower())
    if core is None:
        return {}
    settings = {"OPENBLAS_CORETYPE": core}
    if here["simd"]:
        settings["NPY_DISABLE_CPU_FEATURES"] = " ".join(here["simd"])
    return settings


NOTEBOOK_SETTINGS = ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES", "ODOLAB_APP_BACKEND")
"""What the notebooks' kernels get on top of this machine's environment."""


_OWN = "ODOLAB_TESTS_OWN_ENVIRONMENT"
"""Where the first pytest process leaves this machine's own settings for its xdist workers, whose
environment is already the notebooks'."""


def pytest_configure(config):
    """Give the kernels nbval starts the other CPU's path and the other app backend."""
    if _OWN not in os.environ:
        own = {"environment": {name: os.environ.get(name) for name in NOTEBOOK_SETTINGS}, "cpu_path": cpu_path()}
        os.environ[_OWN] = json.dumps(own)
    own = json.loads(os.environ[_OWN])
    config.own_environment, config.own_cpu_path = own["environment"], own["cpu_path"]
    config.notebook_environment = dict(other_cpu_settings(config.own_cpu_path), ODOLAB_APP_BACKEND="image")
    os.environ.update(config.notebook_environment)


@pytest.fixture(autouse=True)
def own_environment(request, monkeypatch):
    """Each test under ``tests/`` (and what it starts) runs in this machine's own environment."""
    for name, value in request.config.own_environment.items():
        if value is None:
            monkeypatch.delenv(name, raising=False)
        else:
            monkeypatch.setenv(name, value)


NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def notebooks_with_apps():
    """``{notebook name: [app class, …]}`` for every notebook whose code builds a live app."""
    from odolab import course
    found = {}
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
        code = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
        apps = [cls for cls in course.apps() if re.search(rf"\b{cls.__name__}\(", code)]
        if apps:
            found[path.name] = apps
    return found


def browser_runs():
    """Whether the browser test can run here: Debian's chromium and the playwright package."""
    return shutil.which("chromium") is not None and importlib.util.find_spec("playwright") is not None
