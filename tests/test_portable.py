"""The notebooks print the same on another CPU (``conftest.py`` says how and why).

These tests check that the environment the notebooks run in really is another CPU's path and
the other app backend; nbval's run of the notebooks in it is the check itself.
"""
import json
import os

import pytest
from conftest import _PROBE, cpu_path, other_cpu_settings


def test_the_other_cpu_environment_really_changes_the_kernels(request):
    here = request.config.own_cpu_path
    settings = other_cpu_settings(here)
    if not settings:
        pytest.skip("no older OpenBLAS core type known for this machine")
    there = cpu_path(dict(os.environ, **settings))
    assert there["simd"] == [], f"numpy still dispatches {there['simd']}"
    assert there["blas"] == [settings["OPENBLAS_CORETYPE"]], f"OpenBLAS runs {there['blas']}"
    assert here["simd"] or here["blas"] != there["blas"], "nothing differs from this machine"


def test_a_kernel_started_as_nbval_starts_it_computes_on_the_other_path_with_the_image_backend(request, monkeypatch):
    """The kernel start of nbval (``--nbval-current-env``) in the session's environment, which the
    autouse fixture has restored to this machine's for the tests: set back to the notebooks'.
    """
    from nbval.kernel import CURRENT_ENV_KERNEL_NAME, start_new_kernel
    for name, value in request.config.notebook_environment.items():
        monkeypatch.setenv(name, value)
    manager, client = start_new_kernel(kernel_name=CURRENT_ENV_KERNEL_NAME)
    printed = []
    try:
        code = _PROBE + "\nimport os; print(json.dumps(os.environ.get('ODOLAB_APP_BACKEND')))"
        reply = client.execute_interactive(code, timeout=60, output_hook=lambda msg: printed.append(
            msg["content"].get("text", "")) if msg["msg_type"] == "stream" else None)
        assert reply["content"]["status"] == "ok", reply["content"]
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)
    path, backend = (json.loads(line) for line in "".join(printed).split("\n")[:2])
    assert backend == "image"
    if "NPY_DISABLE_CPU_FEATURES" in request.config.notebook_environment:
        assert path["simd"] == [] != request.config.own_cpu_path["simd"]
    if "OPENBLAS_CORETYPE" in request.config.notebook_environment:
        assert path["blas"] == [request.config.notebook_environment["OPENBLAS_CORETYPE"]]
