"""What every live app of the notebooks shares: the same controls for the same things.

Every lab uses the same three parts: an **error-injection panel** (sliders in
%), a **drive panel** (what to drive, how fast, on what floor) and a **run
button** that disables itself while the simulation runs.  The apps keep their
last result in ``app.result`` so a notebook can check it with an assertion.

The apps are live: each keeps one figure (:class:`~odolab.course.live.LiveFigure`)
and updates its artists in place.  Moving an error slider draws at once a
*preview*, the path of the ideal kinematic twin (the same drive computer, no
physics: :mod:`odolab.robots.ideal`) over the last physical run; when the slider
rests for :data:`SETTLE_S` (or Run is pressed) the physics runs and replaces the
preview.  ``app.preview()`` and ``app.run()`` are what the sliders and the button
call, so a notebook, a test and ``odolab bench`` drive the same code path.
"""
from __future__ import annotations

import asyncio
import html

import ipywidgets as w
import numpy as np

STYLE = {"description_width": "11em"}
LAYOUT = w.Layout(width="30em")
SETTLE_S = 0.4
"""Seconds a slider must rest before the physics re-runs on its own."""
PREVIEW_GAP_S = 0.05
"""While a slider is dragged, previews are drawn at most this often (the last value always is)."""
PREVIEW = {"color": "0.45", "ls": "--", "lw": 1.4, "label": "ideal twin (preview)", "animated": True}


def percent_slider(description, value=0.0, low=-3.0, high=3.0, step=0.05):
    """A slider for a relative error in %; it reports every move while dragged (``continuous_update``)."""
    return w.FloatSlider(value=value, min=low, max=high, step=step, description=description,
                         readout_format="+.2f", style=STYLE, layout=LAYOUT, continuous_update=True)


def error_panel_diffdrive():
    """Sliders for a differential drive's systematic errors (%): right, left wheel, wheel base."""
    return {
        "right_wheel_diameter": percent_slider("right wheel Ø (%)"),
        "left_wheel_diameter": percent_slider("left wheel Ø (%)"),
        "wheel_base": percent_slider("wheel base (%)"),
    }


def _running_loop():
    """The kernel's event loop while a widget message is handled, else None."""
    try:
        return asyncio.get_running_loop()
    except RuntimeError:
        return None


def _float_echo(change):
    """Whether a value change is only rounding: a slider's view snaps a float to its step in
    floating point (0.8 → 0.8000000000000002) and sends it back when it first shows.
    """
    old, new = change["old"], change["new"]
    return isinstance(old, float) and isinstance(new, float) and abs(new - old) <= 1e-9 * max(1.0, abs(old))


def run_button(description="Run"):
    """The run button of every app."""
    return w.Button(description=description, button_style="primary", icon="play")




def degree_slider(description, value, limit=6.0):
    """A slider for an angle error in degrees."""
    return w.FloatSlider(value=round(float(value), 1), min=-limit, max=limit, step=0.1, description=description,
                         readout_format="+.1f", style=STYLE, layout=LAYOUT, continuous_update=True)


class App:
    """What every app shares: a live figure, a preview on every slider move, a physics run on
    Run or when the sliders rest, a status line ("run n · what it found · how far the preview
    ends from it").  Subclasses give ``settings()``, ``simulate()``, ``draw_result()`` (which
    returns the status's summary) and ``preview_path()``; the figure's physical curve is the
    ``_true`` line, against which the preview's accuracy is told (:meth:`preview_miss`).

    Each app declares its ``NAME`` (the bench's key) and ``DEMO_SLIDER``, the label of the error
    slider its demonstration moves (the bench steps it, the browser test drags it).
    """

    NAME: str
    DEMO_SLIDER: str

    @classmethod
    def demo(cls):
        """A quick instance (the defaults), as the bench and the common tests build it."""
        return cls()

    def demo_slider(self):
        """The error slider that :attr:`DEMO_SLIDER` names."""
        return next(s for s in self.errors.values() if s.description == self.DEMO_SLIDER)

    def _start(self, figure, controls, errors=None):
        for name, value in (errors or {}).items():     # before any view exists: nothing to race with
            if name not in self.errors:
                raise ValueError(f"errors must name sliders of {sorted(self.errors)}, got {name!r}")
            self.errors[name].value = value
        self.figure = figure
        self.button = run_button()
        self.status = w.HTML()
        self.table = w.HTML()                     # an app's table, as preformatted text
        self.result, self._ran, self.run_count = None, None, 0
        self._timer = self._trailing = None
        self._last_preview = -np.inf
        self.button.on_click(lambda _: self._safely(self.run))
        for control in (*self.errors.values(), *controls):      # any change previews, then settles
            control.observe(self._moved, names="value")
        self.widget = w.VBox([w.HTML("<b>Errors</b>"), *self.errors.values(), w.HTML("<b>Drive</b>"),
                              *controls, self.button, self.status, figure.widget, self.table])

    def run(self):
        """Simulate and redraw; the button is disabled meanwhile.  Returns the result."""
        for pending in (self._timer, self._trailing):    # this run answers every pending move
            if pending is not None:
                pending.cancel()
        self._timer = self._trailing = None
        self.button.disabled = True
        self.status.value = "running the physics…"
        try:
            self._ran = self.settings()
            self.result = self.simulate()
            self.run_count += 1
            parts = (f"run {self.run_count}", self.draw_result(), self.preview_miss())   # the number: a new run
            self.status.value = " · ".join(part for part in parts if part)
            self._hide_preview()
            self.figure.update()
        finally:
            self.button.disabled = False
        return self.result

    def preview_miss(self):
        """How far the preview for the settings just run ends from the physics' run: what the
        preview is worth, told beside it (the twin has no slip, and previews model it in part).
        """
        x, y = self.preview_path()
        tx, ty = self._true.get_data()
        return f"the preview ends {np.hypot(x[-1] - tx[-1], y[-1] - ty[-1]) * 1000:.0f} mm from this run's path"

    def preview(self):
        """Draw the ideal twin's path for the sliders' current values over the last run."""
        x, y = self.preview_path()
        self._preview.set_data(x, y)
        self._preview.set_visible(True)
        self.figure.blit()
        return x, y

    def _hide_preview(self):
        """The physics has landed (or a setting was refused): the preview goes."""
        self._preview.set_visible(False)

    def _moved(self, change):
        if _float_echo(change):                   # a browser's slider snapping the value to its step
            return
        loop = _running_loop()
        if loop is None:                          # a script or a test: preview at once, run() is explicit
            self._safely(self.preview)
            return
        if loop.time() - self._last_preview >= PREVIEW_GAP_S:
            self._preview_now()
        elif self._trailing is None:              # throttled: the latest value is drawn a moment later
            self._trailing = loop.call_later(PREVIEW_GAP_S, self._preview_now)
        if self._timer is not None:
            self._timer.cancel()
        self._timer = loop.call_later(SETTLE_S, self._settled)   # the physics once the sliders rest

    def _preview_now(self):
        self._trailing = None
        self._safely(self.preview)
        self._last_preview = _running_loop().time()

    def _settled(self):
        self._timer = None
        if self.settings() != self._ran:          # a notebook's own run() may have done it already
            self._safely(self.run)

    def _safely(self, action):
        """``action()`` for a slider or the button: settings the robot cannot do are said in the
        status line (a call from a cell raises them as it should).
        """
        try:
            return action()
        except ValueError as error:
            self._hide_preview()
            self.status.value = f"⚠ {html.escape(str(error))}"
            return None

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)


