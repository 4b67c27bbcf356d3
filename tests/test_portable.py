"""The notebooks print the same on another CPU.

nbval compares outputs digit for digit, and the last digit of a float can depend on the CPU's
floating-point path: numpy picks SIMD kernels at run time (AVX-512, AVX2, or the baseline), and
OpenBLAS picks kernels for the core it finds.  A learner's laptop, Binder and the next CI machine
all take other paths.  This test runs the whole notebook suite once more with numpy's dispatch cut
down to its baseline and OpenBLAS forced onto an older core's kernels, so an output that holds only
on this machine's path fails here.  The same run draws the live apps with the other backend (an
Agg-rendered image instead of ipympl's canvas): nbval and the notebooks' assertions must not depend
on which one is active.
"""
import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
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


def _probe(env=None):
    import json
    out = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout)


def other_cpu_environment():
    """The environment variables that make this machine compute like an older one."""
    core = OLDER_BLAS_CORE.get(platform.machine().lower())
    if core is None:
        pytest.skip(f"no older OpenBLAS core type known for {platform.machine()}")
    here = _probe()
    env = dict(os.environ, OPENBLAS_CORETYPE=core)
    if here["simd"]:
        env["NPY_DISABLE_CPU_FEATURES"] = " ".join(here["simd"])
    return env, here


def test_the_other_cpu_environment_really_changes_the_kernels():
    env, here = other_cpu_environment()
    there = _probe(env)
    assert there["simd"] == [], f"numpy still dispatches {there['simd']}"
    assert there["blas"] == [env["OPENBLAS_CORETYPE"]], f"OpenBLAS runs {there['blas']}"
    assert here["simd"] or here["blas"] != there["blas"], "nothing differs from this machine"


def test_notebooks_print_the_same_with_other_simd_and_blas_kernels_and_the_other_app_backend():
    env, _ = other_cpu_environment()
    env["ODOLAB_APP_BACKEND"] = "image"               # the suite's own run uses ipympl's canvas
    run = subprocess.run([sys.executable, "-m", "pytest", "--nbval", "notebooks", "-q", "--no-header", "-n", "0"],
                         cwd=ROOT, env=env, capture_output=True, text=True, timeout=3000)
    assert run.returncode == 0, run.stdout[-6000:] + run.stderr[-2000:]
