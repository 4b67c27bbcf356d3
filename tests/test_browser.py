"""The course in a real browser: JupyterLab on localhost, driven by Debian's chromium.

Starts JupyterLab with private Jupyter folders on the student edition (what a class receives:
no solutions, no outputs) and opens, in chromium through playwright, every notebook that has a
live app (00–04 and the capstone's runner): it runs all cells (this is the student edition's
run: ``test_editions.py`` runs only the notebooks without an app) and, with no click, compares each app's figure on
screen with the frame its kernel last drew: the pixels where the data artists differ from
the still background must show the data (a view that came up after the run and asked for
a full render once showed axes and legends only).  Then it moves an error slider of the
app.  The live figure must change at once without Run (the ideal twin's preview, before any
physics), the physics must re-run by itself once the slider rests (the runner's
experiments never do), and Run must re-run it too; the times from the key press to
the new figure and from Run to the new result are measured in the browser.  No cell
may show an error.  Skipped where chromium or playwright is missing (``.ci/run`` installs
both, so CI never skips it).
"""
import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from conftest import browser_runs, notebooks_with_apps

from odolab.course import editions

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab(tmp_path_factory, pytestconfig):
    """A JupyterLab server on the student edition, in this machine's own environment (not the
    notebooks' other CPU and image backend of ``conftest.py``); yields its URL and token.
    """
    if not browser_runs():
        pytest.skip("Debian's chromium (apt-get install -y chromium) or playwright is missing")
    root = tmp_path_factory.mktemp("lab")
    work = root / "notebooks"
    editions.write_student_edition(work)              # no saved outputs: what the test sees, the browser ran
    env = {**os.environ, **pytestconfig.own_environment}
    env = {name: value for name, value in env.items() if value is not None}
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
        yield url, token, root / "runtime"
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


_FIGURE_JS = """el => {
    const canvases = [...el.querySelectorAll('canvas')];
    if (canvases.length) return canvases.map(c => c.toDataURL()).join('|');       // ipympl's canvas
    const images = el.querySelectorAll('img.widget-image');                       // the Image fallback
    return images.length ? images[images.length - 1].src : null; }"""
_STATUS_JS = """el => {
    const s = [...el.querySelectorAll('.widget-html-content')].map(e => e.textContent)
              .filter(t => /^run \\d+ ·|^choose an experiment/.test(t));
    return s.length ? s[0] : null; }"""


class App:
    """One live app on the page: the output area that holds its error slider ``slider``."""

    def __init__(self, page, slider):
        self.page = page
        self.area = page.locator(".jp-OutputArea-output", has=page.locator(".widget-slider", has_text=slider)).first
        self.area.wait_for(state="attached", timeout=120_000)
        self.area.scroll_into_view_if_needed()
        self.handle = self.area.locator(".widget-slider", has_text=slider).locator(".noUi-handle")
        self.element = self.area.element_handle()

    def figure(self):
        """The pixels of the app's live figure (ipympl's canvas, or the Image widget's data)."""
        return self.element.evaluate(_FIGURE_JS)

    def status(self):
        """The status line: "run n · …" (n counts the physics runs)."""
        return self.element.evaluate(_STATUS_JS)

    def settled_figure(self, quiet_s=1.0, timeout_s=60.0):
        """The figure once it has not changed for ``quiet_s`` (late frames of the last run arrived)."""
        end, last, since = time.monotonic() + timeout_s, self.figure(), time.monotonic()
        while time.monotonic() < end:
            self.page.wait_for_timeout(100)
            now = self.figure()
            if now != last:
                last, since = now, time.monotonic()
            elif time.monotonic() - since >= quiet_s:
                return now
        pytest.fail(f"the app's figure kept changing for {timeout_s} s")

    def wait_for_new_figure(self, old, timeout_ms=60_000):
        """Seconds until the figure differs from ``old``."""
        start = time.perf_counter()
        self.page.wait_for_function(f"([el, old]) => ({_FIGURE_JS})(el) !== old", arg=[self.element, old],
                                    timeout=timeout_ms, polling=20)
        return time.perf_counter() - start

    def wait_for_run(self, after, timeout_ms=120_000):
        """Seconds until the status line names a run later than ``after`` (its physics has landed)."""
        start = time.perf_counter()
        self.page.wait_for_function(
            f"""([el, n]) => {{ const s = ({_STATUS_JS})(el); const m = s && s.match(/^run (\\d+) ·/);
                               return m && Number(m[1]) > n; }}""",
            arg=[self.element, after], timeout=timeout_ms, polling=20)
        return time.perf_counter() - start

    def run_number(self):
        """The number of the last physics run the status line names (0 before the first)."""
        status = self.status() or ""
        return int(status.split()[1]) if status.startswith("run ") else 0

    def drag(self, pixels=12):
        """Drag the slider's handle ``pixels`` to the right with the mouse, as a learner does."""
        box = self.handle.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        self.page.mouse.move(x, y)
        self.page.mouse.down()
        self.page.mouse.move(x + pixels, y, steps=4)
        self.page.mouse.up()

    def click_run(self):
        """Press the app's Run button."""
        self.area.locator("button", has_text="Run").last.click()


def _open_and_run_all(page, url, token, notebook):
    """Open ``notebook`` in JupyterLab, start its kernel and run every cell."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout
    page.goto(f"{url}/lab/tree/{notebook}?reset&token={token}")      # reset: only this notebook is open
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


_KERNEL_FRAMES = """
import gc as _gc, numpy as _np
from odolab.course.live import LiveFigure as _LiveFigure
for _i, _live in enumerate(o for o in _gc.get_objects() if type(o) is _LiveFigure):  # isinstance: dead proxies
    _canvas = _live.figure.canvas
    _now = _canvas.copy_from_bbox(_live.figure.bbox)
    _canvas.restore_region(_live._background)           # the still artists alone, as a full render draws them
    _np.save(f"{folder}/{_i}_still.npy", _np.asarray(_canvas.buffer_rgba())[..., :3])
    for _artist in _live.figure.findobj(lambda a: a.get_animated() and a.get_visible()):
        _artist.draw(_canvas.get_renderer())            # and the data artists over them
    _np.save(f"{folder}/{_i}_full.npy", _np.asarray(_canvas.buffer_rgba())[..., :3])
    _canvas.restore_region(_now)                        # as it was; nothing is sent to the browser
"""


class Kernel:
    """The notebook's kernel, asked through its connection file; it sends nothing to the browser."""

    def __init__(self, url, token, runtime):
        from jupyter_client import BlockingKernelClient
        (session,) = json.load(urllib.request.urlopen(f"{url}/api/sessions?token={token}"))
        self.client = BlockingKernelClient(connection_file=str(runtime / f"kernel-{session['kernel']['id']}.json"))
        self.client.load_connection_file()
        self.client.start_channels()

    def frames(self):
        """``[(full, still), …]`` for every live figure: its figure with the data artists' present
        values, and its still background without them (RGB arrays).
        """
        import tempfile

        import numpy as np
        folder = tempfile.mkdtemp()
        reply = self.client.execute_interactive(_KERNEL_FRAMES.replace("{folder}", folder), timeout=60,
                                                output_hook=lambda msg: None)
        assert reply["content"]["status"] == "ok", reply["content"]
        count = len(list(Path(folder).glob("*_full.npy")))
        frames = [tuple(np.load(Path(folder) / f"{i}_{kind}.npy") for kind in ("full", "still")) for i in range(count)]
        shutil.rmtree(folder)
        return frames

    def close(self):
        """Stop the kernel client's channels (the kernel itself runs on)."""
        self.client.stop_channels()


_CANVAS_JS = "el => { const c = el.querySelector('canvas'); return c ? c.toDataURL('image/png') : null; }"


def _assert_shows_its_data(app, kernel, name, timeout_s=10.0):
    """Within ``timeout_s`` of Run All and with no click, the app's canvas shows its kernel's figure:
    where the data artists change the still background, the screen has the data's pixels.  The
    kernel is asked again on every look (a frame it renders late, for a view that came up after
    the run, is what the screen must then show).
    """
    import base64
    import io

    import numpy as np
    from PIL import Image
    deadline, best = time.monotonic() + timeout_s, None
    while time.monotonic() < deadline:
        frames = kernel.frames()
        url = app.element.evaluate(_CANVAS_JS)
        assert url, f"{name}: the app's figure is not an ipympl canvas on the page"
        screen = np.asarray(Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).convert("RGB"), int)
        scores = []
        for full, still in frames:
            if full.shape != screen.shape:
                continue
            data = np.abs(full.astype(int) - still).max(axis=-1) > 40           # the data artists' pixels
            like_data = np.abs(screen - full).max(axis=-1) <= 40
            like_still = np.abs(screen - still).max(axis=-1) <= 40        # a failure's clue: no data drawn?
            scores.append((like_data[data].mean() if data.any() else 1.0, int(data.sum()), like_data.mean(),
                           like_still[data].mean() if data.any() else 0.0))
        best = max(scores, default=None)
        if os.environ.get("ODOLAB_SCREENSHOTS"):                                # a folder: look at them
            folder = Path(os.environ["ODOLAB_SCREENSHOTS"])
            Image.fromarray(screen.astype(np.uint8)).save(folder / f"{name}.png")
            for i, (full, _) in enumerate(frames):                              # and what the kernel drew
                Image.fromarray(full.astype(np.uint8)).save(folder / f"{name}_kernel_{i}.png")
        if best and best[0] >= 0.9 and best[2] >= 0.98:
            return
        app.page.wait_for_timeout(250)
    pytest.fail(f"{name}: {timeout_s} s after Run All the app's figure does not show its data "
                f"(of the data's pixels, fraction on screen, count; fraction of all pixels alike; of the data's "
                f"pixels, fraction showing the still background instead): {best}")


def _no_errors(page):
    """Outputs on the page that show an error."""
    return page.evaluate("""() => [...document.querySelectorAll('.jp-OutputArea-output')]
        .filter(o => o.dataset.mimeType === 'application/vnd.jupyter.stderr'
                     || /Traceback|Error:/.test(o.textContent))
        .map(o => o.textContent.slice(0, 300))""")


@pytest.fixture(scope="module")
def browser(lab):
    if shutil.which("chromium") is None:
        pytest.skip("Debian's chromium is not installed (apt-get install -y chromium)")
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=shutil.which("chromium"), args=CHROMIUM_ARGS)
        try:
            yield chromium
        finally:
            chromium.close()


@pytest.fixture
def page(browser, lab):
    """A fresh page; afterwards every kernel is shut down, so the next notebook has the machine."""
    url, token, _ = lab
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    try:
        yield page
    finally:
        page.close()
        for kernel in json.load(urllib.request.urlopen(f"{url}/api/kernels?token={token}")):
            request = urllib.request.Request(f"{url}/api/kernels/{kernel['id']}?token={token}", method="DELETE")
            urllib.request.urlopen(request)


def _apps_in_notebooks():
    """(notebook, slider) for every app a notebook builds, but the track's (its own test below): the
    slider each app declares for its demonstration (``DEMO_SLIDER``).
    """
    return [(name, cls.DEMO_SLIDER) for name, apps in notebooks_with_apps().items() for cls in apps
            if cls.NAME != "track"]


APPS = _apps_in_notebooks()
"""Every lab's app but the track's, and the error slider the test moves."""


@pytest.mark.parametrize(("notebook", "slider"), APPS)
def test_every_labs_app_previews_a_slider_move_without_run(lab, page, notebook, slider, record_property):
    url, token, runtime = lab
    _open_and_run_all(page, url, token, notebook)
    app = App(page, slider)
    kernel = Kernel(url, token, runtime)
    try:
        _assert_shows_its_data(app, kernel, notebook)
    finally:
        kernel.close()
    if notebook.startswith("06"):                  # the runner shows nothing to fit before an experiment
        app.click_run()
        app.wait_for_run(0)
    before_figure = app.settled_figure()
    before_run = app.run_number()
    assert before_figure, "the app's figure is not on the page"
    start = time.perf_counter()
    app.drag()                                     # the twin's preview, no Run pressed
    drag_s = time.perf_counter() - start           # playwright's mouse moves themselves take this long
    app.wait_for_new_figure(before_figure)
    preview_s = time.perf_counter() - start        # from the mouse press to the new figure on screen
    assert app.run_number() == before_run          # the figure changed before any physics ran
    if notebook.startswith("06"):                  # the runner never runs an experiment by itself
        page.wait_for_timeout(1500)
        assert app.run_number() == before_run
    else:                                          # the others re-run once the slider rests
        app.wait_for_run(before_run)
    last = app.run_number()
    app.click_run()
    run_s = app.wait_for_run(last)
    record_property("browser_preview_s", round(preview_s, 3))
    record_property("browser_drag_s", round(drag_s, 3))
    record_property("browser_run_s", round(run_s, 3))
    print(f"browser, {notebook}: preview {preview_s:.3f} s after the press (the drag itself {drag_s:.3f} s), "
          f"Run {run_s:.2f} s")
    assert _no_errors(page) == []


def _app_table(page):
    """The table the track app printed for its last run (truth and each method's estimates)."""
    return page.locator(".widget-html-content pre", has_text="Truth: E_b").last.text_content()


def test_track_notebook_runs_and_its_slider_changes_the_result(lab, page, record_property):
    url, token, runtime = lab
    _open_and_run_all(page, url, token, "03_car_on_the_track.ipynb")
    app = App(page, "tread (%)")
    app.wait_for_run(0)
    kernel = Kernel(url, token, runtime)
    try:
        _assert_shows_its_data(app, kernel, "03")
    finally:
        kernel.close()
    before_table, before_run, before_figure = _app_table(page), app.run_number(), app.settled_figure()
    assert before_figure, "the app's figure is not on the page"
    app.handle.focus()
    app.handle.press("ArrowRight")                 # one step: the twin's preview, no Run pressed
    preview_s = app.wait_for_new_figure(before_figure)
    assert _app_table(page) == before_table and app.run_number() == before_run   # no physics yet
    for _ in range(24):                            # 25 steps of 0.1 %: tread from −2.0 % to +0.5 %
        app.handle.press("ArrowRight")
    settled_s = app.wait_for_run(before_run)       # the sliders rest: the physics re-runs
    assert "E_b = 1.0050" in _app_table(page)      # the tread the slider now says (+0.5 %)

    app.handle.press("ArrowLeft")                  # +0.4 %, and Run at once
    last = app.run_number()
    app.click_run()
    run_s = app.wait_for_run(last)
    assert "E_b = 1.0040" in _app_table(page)
    record_property("browser_preview_s", round(preview_s, 3))
    record_property("browser_settled_run_s", round(settled_s, 3))
    record_property("browser_run_s", round(run_s, 3))
    print(f"browser, 03: preview {preview_s:.3f} s, run after settling {settled_s:.2f} s, Run {run_s:.2f} s")
    assert _no_errors(page) == []
