"""The course in a real browser: JupyterLab on localhost, driven by Debian's chromium.

Starts JupyterLab with private Jupyter folders on a copy of the notebooks,
opens ``03_car_on_the_track.ipynb`` in chromium through playwright, runs all
cells, then moves an error slider of the track app: the live figure must change
at once without Run (the ideal twin's preview), the physics must re-run by
itself once the slider rests, and Run must re-run it too; the times from the
key press to the new figure and to the new table are measured in the browser.
No cell may show an error.  Skipped where chromium or playwright is missing (``.ci/run`` installs
both, so CI never skips it).
"""
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """A JupyterLab server on a copy of the notebooks; yields its URL and token."""
    if shutil.which("chromium") is None:
        pytest.skip("Debian's chromium is not installed (apt-get install -y chromium)")
    pytest.importorskip("playwright")
    root = tmp_path_factory.mktemp("lab")
    work = root / "notebooks"
    shutil.copytree(NOTEBOOKS, work)
    import nbformat
    for path in work.glob("*.ipynb"):                 # no saved outputs: what the test sees, the browser ran
        nb = nbformat.read(path, as_version=4)
        for cell in nb.cells:
            if cell.cell_type == "code":
                cell.outputs, cell.execution_count = [], None
        nbformat.write(nb, path)
    env = dict(os.environ)
    for name in ("config", "data", "runtime", "workspaces"):
        (root / name).mkdir()
    env.update(JUPYTER_CONFIG_DIR=str(root / "config"), JUPYTER_DATA_DIR=str(root / "data"),
               JUPYTER_RUNTIME_DIR=str(root / "runtime"), JUPYTERLAB_WORKSPACES_DIR=str(root / "workspaces"),
               MPLCONFIGDIR=str(root / "matplotlib"))
    # matplotlib builds its font cache on first import and says so on stderr: do it before the notebook
    subprocess.run([sys.executable, "-c", "import matplotlib.pyplot"], env=env, check=True,
                   capture_output=True)
    port, token = _free_port(), "odolab-browser-test"
    server = subprocess.Popen(
        [sys.executable, "-m", "jupyterlab", "--no-browser", "--allow-root", f"--port={port}",
         "--ServerApp.ip=127.0.0.1", f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={work}",
         f"--LabApp.workspaces_dir={root / 'workspaces'}"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}"
    try:
        for _ in range(120):
            try:
                urllib.request.urlopen(f"{url}/api/status?token={token}", timeout=1)
                break
            except OSError:
                time.sleep(0.5)
        else:
            pytest.fail("JupyterLab did not start within 60 s")
        yield url, token
    finally:
        server.terminate()
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()


def _wait_until_run(page, timeout_s=300):
    """Wait until every code cell has run: none queued or running ([*]), none unrun ([ ])."""
    deadline = time.monotonic() + timeout_s
    state = None
    while time.monotonic() < deadline:
        state = page.evaluate("""() => {
            const p = [...document.querySelectorAll('.jp-CodeCell .jp-InputArea-prompt')]
                      .map(e => e.textContent.trim());
            return {cells: p.length, pending: p.filter(t => t.includes('*') || t === '[ ]:').length};
        }""")
        if state["cells"] and not state["pending"]:
            return
        time.sleep(0.5)
    pytest.fail(f"the notebook had not finished after {timeout_s} s: {state}")


_FIGURE_JS = """() => {
    const canvases = [...document.querySelectorAll('.jupyter-widgets canvas')];
    if (canvases.length) return canvases.map(c => c.toDataURL()).join('|');       // ipympl's canvas
    const images = document.querySelectorAll('img.widget-image');                 // the Image fallback
    return images.length ? images[images.length - 1].src : null; }"""


def _app_figure(page):
    """The pixels of the app's live figure (ipympl's canvas, or the Image widget's data)."""
    return page.evaluate(_FIGURE_JS)


def _settled_figure(page, quiet_s=1.0, timeout_s=60.0):
    """The app's figure once it has not changed for ``quiet_s`` (late frames of the last run arrived)."""
    end, last, since = time.monotonic() + timeout_s, _app_figure(page), time.monotonic()
    while time.monotonic() < end:
        page.wait_for_timeout(100)
        now = _app_figure(page)
        if now != last:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= quiet_s:
            return now
    pytest.fail(f"the app's figure kept changing for {timeout_s} s")


def _wait_for_new_figure(page, old, timeout_ms=60_000):
    """Seconds until the app's figure differs from ``old``."""
    start = time.perf_counter()
    page.wait_for_function(f"old => ({_FIGURE_JS})() !== old", arg=old, timeout=timeout_ms, polling=20)
    return time.perf_counter() - start


def _wait_for_new_table(page, old, timeout_ms=120_000):
    """Seconds until the app prints a table other than ``old`` (a physics run has finished)."""
    start = time.perf_counter()
    page.wait_for_function(
        """old => [...document.querySelectorAll('.widget-html-content pre')]
                 .some(o => o.textContent.includes('Truth: E_b') && o.textContent !== old)""",
        arg=old, timeout=timeout_ms, polling=20)
    return time.perf_counter() - start


def _app_table(page):
    """The table the track app printed for its last run (truth and each method's estimates)."""
    return page.locator(".widget-html-content pre", has_text="Truth: E_b").last.text_content()


def test_track_notebook_runs_and_its_slider_changes_the_result(lab, record_property):
    from playwright.sync_api import TimeoutError as PlaywrightTimeout
    from playwright.sync_api import sync_playwright

    url, token = lab
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=shutil.which("chromium"), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            page.goto(f"{url}/lab/tree/03_car_on_the_track.ipynb?token={token}")
            page.locator(".jp-Notebook").wait_for(timeout=60_000)
            select = page.locator(".jp-Dialog").get_by_role("button", name="Select", exact=True)
            try:                                      # JupyterLab may ask which kernel to start
                select.wait_for(timeout=15_000)
                select.click()
            except PlaywrightTimeout:
                pass
            page.get_by_text("Kernel status: Idle").first.wait_for(state="attached", timeout=120_000)
            page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click()
            page.locator(".lm-Menu-itemLabel").get_by_text("Run All Cells", exact=True).click()
            _wait_until_run(page)
            status = page.locator(".widget-html-content", has_text="position RMSE after exact calibration")
            status.wait_for(state="attached", timeout=120_000)
            before_table, before_figure = _app_table(page), _settled_figure(page)
            assert before_figure, "the app's figure is not on the page"

            tread = page.locator(".widget-slider", has_text="tread (%)")
            tread.scroll_into_view_if_needed()
            handle = tread.locator(".noUi-handle")
            handle.focus()
            handle.press("ArrowRight")                 # one step: the twin's preview, no Run pressed
            preview_s = _wait_for_new_figure(page, before_figure)
            assert _app_table(page) == before_table    # the physics has not run yet
            for _ in range(24):                       # 25 steps of 0.1 %: tread from −2.0 % to +0.5 %
                handle.press("ArrowRight")
            settled_s = _wait_for_new_table(page, before_table)     # the sliders rest: the physics re-runs
            after_table = _app_table(page)
            assert "E_b = 1.0050" in after_table      # the tread the slider now says (+0.5 %)

            handle.press("ArrowLeft")                  # +0.4 %, and Run at once
            page.locator(".jupyter-widgets button", has_text="Run").last.click()
            run_s = _wait_for_new_table(page, after_table)
            assert "E_b = 1.0040" in _app_table(page)
            record_property("browser_preview_s", round(preview_s, 3))
            record_property("browser_settled_run_s", round(settled_s, 3))
            record_property("browser_run_s", round(run_s, 3))
            print(f"browser: preview {preview_s:.3f} s, run after settling {settled_s:.2f} s, Run {run_s:.2f} s")

            errors = page.evaluate("""() => [...document.querySelectorAll('.jp-OutputArea-output')]
                .filter(o => o.dataset.mimeType === 'application/vnd.jupyter.stderr'
                             || /Traceback|Error:/.test(o.textContent))
                .map(o => o.textContent.slice(0, 300))""")
            assert errors == []
        finally:
            browser.close()
