r"""Figures that stay: one matplotlib figure per app, its artists updated in place.

A :class:`LiveFigure` is drawn once and then only changed: an app moves its lines
(``set_data``), points (``set_offsets``) and texts, and calls :meth:`LiveFigure.draw`.
Artists that move on every slider step (``set_animated(True)``) are *blitted*: the
rest of the figure is rendered once per :meth:`~LiveFigure.draw` and kept, and
:meth:`~LiveFigure.blit` only paints the moving artists over that background.
Where ``ipympl`` is installed the figure is an ipympl canvas widget, the JupyterLab
way of interactive matplotlib, and a draw sends only the changed pixels; elsewhere
(a plain ``nbconvert``, nbval, a kernel without ipympl) the figure is rendered by
Agg into an ``ipywidgets.Image`` that is replaced in place.  Either way the
notebook's own backend is left alone, so the notebooks' static figures and their
stored outputs do not depend on which of the two is active.

>>> live = LiveFigure(backend="image")
>>> (line,) = live.axes[0].plot([0, 1], [0, 1])
>>> line.set_data([0, 1], [1, 0]); live.draw(); bytes(live.widget.value[:4])
b'\x89PNG'
"""
from __future__ import annotations

import importlib.util
import io
import os

import ipywidgets as w
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

BACKENDS = ("ipympl", "image")
"""``ipympl``: an interactive canvas widget; ``image``: an Agg-rendered PNG in an Image widget."""


def default_backend():
    """``ipympl`` where it is installed, else ``image``; ``ODOLAB_APP_BACKEND`` overrides."""
    chosen = os.environ.get("ODOLAB_APP_BACKEND")
    if chosen:
        if chosen not in BACKENDS:
            raise ValueError(f"ODOLAB_APP_BACKEND must be one of {BACKENDS}, got {chosen!r}")
        return chosen
    return "ipympl" if importlib.util.find_spec("ipympl") else "image"


class LiveFigure:
    """One figure of ``nrows`` × ``ncols`` axes (``axes``, flat) shown by ``widget``.

    ``figsize`` in inches; ``backend`` one of :data:`BACKENDS` (default :func:`default_backend`).
    """

    def __init__(self, nrows=1, ncols=1, figsize=(6.0, 4.5), backend=None, dpi=80):
        self.backend = backend or default_backend()
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {self.backend!r}")
        self.figure = Figure(figsize=figsize, dpi=dpi, layout="constrained")
        self.axes = list(self.figure.subplots(nrows, ncols, squeeze=False).ravel())
        if self.backend == "ipympl":
            Canvas, FigureManager = _ipympl()
            canvas = Canvas(self.figure)
            FigureManager(canvas, 0)
            canvas.header_visible = False
            canvas.toolbar_visible = False
            self.widget = canvas
            self._first_frame = False
        else:
            FigureCanvasAgg(self.figure)
            self.widget = w.Image(format="png")
        self.figure.canvas.mpl_connect("draw_event", self._on_full_render)
        self._hand = None

    def draw(self):
        """Render everything: the still artists into a kept background, then the moving ones."""
        self.figure.canvas.draw()                 # Agg render; its draw_event runs _on_full_render
        self._show()

    def _on_full_render(self, event):
        """After every full render, ours or one a browser's view asks ipympl for (its first frame,
        a refresh, a resize): keep the still artists as the background and paint the moving ones,
        which a full render leaves out, before the frame is sent.  Every full render lays the figure
        out anew (titles and labels set after the first one get their room); a blit never moves it.
        A saving render (``savefig``, or ipympl's first frame) draws the moving artists itself and
        sends nothing: kept as the background, it would show the data twice, and a moved artist
        also where it was, in every later blit.
        """
        if event.canvas.is_saving():
            return
        self._background = event.canvas.copy_from_bbox(self.figure.bbox)
        self._paint_animated(event.renderer)
        self._whole_frame()

    def _paint_animated(self, renderer):
        for artist in self.figure.findobj(lambda a: a.get_animated() and a.get_visible()):
            artist.draw(renderer)

    def update(self):
        """Show the data artists' new values: a :meth:`blit` while every axis still frames its
        data, else new limits for the axes that do not and a full :meth:`draw`.  A direction whose
        limits were set by hand (its autoscale off: a categorical axis, say) keeps them as the
        least it shows, widened only as far as the data need.
        """
        if self._hand is None:                    # the hand-set limits, as the app first drew them
            self._hand = [(None if ax.get_autoscalex_on() else ax.get_xlim(),
                           None if ax.get_autoscaley_on() else ax.get_ylim()) for ax in self.axes]
        reframe = [(ax, hand) for ax, hand in zip(self.axes, self._hand, strict=True) if not _frames(ax)]
        for ax, (hand_x, hand_y) in reframe:
            ax.relim(visible_only=True)
            for points in _collection_points(ax):
                ax.update_datalim(points)
            ax.autoscale_view(scalex=hand_x is None, scaley=hand_y is None)
            for axis, (lo, hi), least in (("x", ax.dataLim.intervalx, hand_x), ("y", ax.dataLim.intervaly, hand_y)):
                if least is not None:
                    pad = 0.05 * (hi - lo) if np.isfinite([lo, hi]).all() else 0.0
                    lo, hi = (lo - pad, hi + pad) if pad else least
                    getattr(ax, f"set_{axis}lim")(min(least[0], lo), max(least[1], hi))
        self.draw() if reframe else self.blit()

    def blit(self):
        """Paint the animated artists over the kept background and show the result (fast)."""
        canvas = self.figure.canvas
        canvas.restore_region(self._background)
        self._paint_animated(canvas.get_renderer())
        if self.backend == "ipympl":
            self._whole_frame()
            canvas.blit(self.figure.bbox)         # the canvas widget sends the frame
        self._show()

    def _whole_frame(self):
        """Have ipympl send the next frame whole, not as a diff over the last one: the browser
        drops a frame that a newer one replaces before it has loaded, and a dropped diff would
        leave stale pixels (seen: a bench's markers a third drawn after Run All on a busy machine).
        """
        if self.backend == "ipympl":
            self.figure.canvas._force_full = True     # matplotlib's WebAgg flag for a full frame

    def _show(self):
        """Give the widget the frame just rendered (ipympl's canvas has sent it already)."""
        if self.backend == "image":
            buffer = io.BytesIO()
            Image.fromarray(np.asarray(self.figure.canvas.buffer_rgba())).save(buffer, format="png", compress_level=1)
            self.widget.value = buffer.getvalue()
        elif not self._first_frame:               # before any browser view: its first frame and size,
            self.figure.canvas._repr_mimebundle_()   # as ipympl sets them when a canvas is displayed alone
            self._first_frame = True              # (a view, once up, asks for a full render itself)


def _ipympl():
    """The canvas and figure manager of ipympl, imported without switching the notebook's backend
    (importing ``ipympl`` makes itself matplotlib's backend; the notebook's figures must stay as they are).
    """
    import matplotlib
    before = dict.__getitem__(matplotlib.rcParams, "backend")     # unresolved: pyplot may not have chosen yet
    from ipympl.backend_nbagg import Canvas, FigureManager
    if dict.__getitem__(matplotlib.rcParams, "backend") != before:
        matplotlib.use(before)
    return Canvas, FigureManager


def _collection_points(ax):
    """The points (n, 2) of each visible collection of ``ax`` (``relim`` does not see collections)."""
    return [c.get_offsets() for c in ax.collections if c.get_visible() and len(c.get_offsets())]


def _frames(ax, fill=0.4):
    """Whether the view of ``ax`` still holds all its visible data, and fills at least ``fill``
    of it in one direction or the other (so a result that shrank gets a closer view).
    """
    artists = [line.get_xydata() for line in ax.lines if line.get_visible() and line.get_label()[0] != "_"]
    points = [p for p in artists + _collection_points(ax) if len(p)]
    if not points:
        return True
    lo, hi = (f(np.concatenate([np.asarray(p, dtype=float) for p in points]), axis=0) for f in (np.min, np.max))
    (x0, y0), (x1, y1) = ax.viewLim.get_points()
    inside = x0 <= lo[0] and hi[0] <= x1 and y0 <= lo[1] and hi[1] <= y1
    return inside and max((hi[0] - lo[0]) / (x1 - x0), (hi[1] - lo[1]) / (y1 - y0)) >= fill
