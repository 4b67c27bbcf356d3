"""``odolab bench``: how fast the simulation is, as ratios measured in one run.

Wall-clock seconds depend on the machine and on what else it does; the ratios
measured in the same run are what to compare between runs: the physics
protocols against the same protocols on the ideal kinematic twins of
:mod:`odolab.robots.ideal`, driven by the same computers (``over_kinematic``: the
cost of the physics alone), and the simulation's step rate against bare pymunk
stepping of the same bodies.

It measures the source checkout it lies in (its notebooks too), so it lives
beside the package, not in it; ``odolab bench`` runs it from there.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from odolab import tracks
from odolab.drive import drive
from odolab.errors import DiffDriveErrors
from odolab.experiments import quadruped as quad
from odolab.experiments import walks as wk
from odolab.experiments.diffdrive import line_spin_protocol
from odolab.experiments.laps import track_runs
from odolab.experiments.steering import DT
from odolab.experiments.track import estimate_spread, track_protocol
from odolab.kinematics.geometry import CarGeometry, DiffDriveGeometry
from odolab.physics.world import World, refined
from odolab.robots.carlike import CarLikeRobot
from odolab.robots.computer import CONTROL_PERIOD
from odolab.robots.diffdrive import DiffDriveRobot
from odolab.robots.quadruped import Quadruped

REPEAT = 3
"""The fast figures are the best of this many runs (timeit's convention: the least disturbed
run of a shared machine); the slow ones are timed once."""


APP_REPEAT = 5
"""The apps' physics runs are the best of this many (each a fraction of a second)."""


def _timed(fn, *args, **kwargs):
    start = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - start


def _best(fn, *args, **kwargs):
    """Seconds of the fastest of :data:`REPEAT` calls."""
    return min(_timed(fn, *args, **kwargs)[1] for _ in range(REPEAT))

def _bare_pymunk(world, steps):
    """Seconds for ``steps`` calls of ``space.step`` alone: no contacts, no computer."""
    start = time.perf_counter()
    for _ in range(steps):
        world.space.step(world.dt)
    return time.perf_counter() - start

def _car_steps(runs):
    """Robot-steps per second of the car's 30 + 30 laps, and the same bodies in bare pymunk."""
    laps, seconds = _timed(track_runs, CarGeometry().with_errors(1.0351, 1.0426), runs=runs)
    steps = len(laps[0].log.time) * int(round(CONTROL_PERIOD / DT))
    world = World(dt=DT)
    for i in range(2 * runs):
        CarLikeRobot(world, position=(0.0, 6.0 * i))
    bare = _bare_pymunk(world, steps)
    return 2 * runs * steps / seconds, 2 * runs * steps / bare, seconds

def _diffdrive_steps(robots=9, seconds_simulated=20.0):
    world = World(dt=0.01)
    fleet = [DiffDriveRobot(world, position=(0.0, 3.0 * i)) for i in range(robots)]
    programs = [tracks.line(seconds_simulated * 0.05, 0.05)] * robots
    logs, seconds = _timed(drive, fleet, programs, increments_per_rev=20480)
    steps = len(logs[0].time)
    bare_world = World(dt=0.01)
    for i in range(robots):
        DiffDriveRobot(bare_world, position=(0.0, 3.0 * i))
    bare = _bare_pymunk(bare_world, steps)
    return robots * steps / seconds, robots * steps / bare

def _quadruped_steps():
    """Robot-steps per second of the twelve training walks, and the same trunks in bare pymunk."""
    setup = wk.WalkSetup()
    logs, seconds = _timed(wk.walk, wk.TRAINING, setup)
    steps = (len(logs[0].angles) - 1) * int(round(0.008 / setup.dt))
    world = World(dt=setup.dt)
    for i in range(len(logs)):
        Quadruped(world, position=(20.0 * i, 0.0))
    bare = _bare_pymunk(world, steps)
    return len(logs) * steps / seconds, len(logs) * steps / bare


CONVERGENCE_BOUNDS = {"track_exact_E_b": 1e-4, "track_paper_E_b": 1e-4, "track_paper_E_d": 1e-4,
                      "spin_wheel_base_mm": 0.05, "quadruped_mbo_over_direct": 0.05}
"""How far each published figure may move when the solver sweeps 8× and the step is halved."""


def convergence_figures(runs=30, generations=15):
    """The published figures the convergence check follows, with the worlds made now.

    The track's are noiseless laps at the paper's errors: with noise, a lap ends a segment on a
    control cycle and an encoder count, so a finer solver redraws those discrete events and the
    30 + 30 laps' estimates move as much as another seed would (see ``noisy`` in :func:`convergence`).
    """
    track = track_protocol(runs=1, noise="none")
    spin = line_spin_protocol(DiffDriveErrors(0.01, 0.01, -0.0084).apply(DiffDriveGeometry()))
    walks = quad.protocol_walks()
    quadruped = quad.quadruped_protocol(maxiter=generations, popsize=6, walks=walks)
    return {"track_exact_E_b": track.calibrations["exact"].E_b, "track_paper_E_b": track.calibrations["paper"].E_b,
            "track_paper_E_d": track.calibrations["paper"].E_d,
            "spin_wheel_base_mm": spin.calibrated.wheel_base * 1000,
            "quadruped_mbo_over_direct": quadruped.mbo_over_direct}, walks[0] + walks[1]


def convergence(runs=30, generations=15):
    """Each figure's absolute shift between the default numerics and 8× sweeps with half the step
    (:func:`odolab.physics.world.refined`), and the seconds each setting took.
    """
    (default, walks), default_s = _timed(convergence_figures, runs, generations)
    noisy = track_protocol(runs=runs)
    with refined(step=0.5, sweeps=8):
        (fine, fine_walks), fine_s = _timed(convergence_figures, runs, generations)
        noisy_fine = track_protocol(runs=runs)
    single = estimate_spread(noisy.runs, CarGeometry(), noisy.straight, noisy.radius, laps=(1,))[1][0]
    noisy_shift = abs(noisy_fine.calibrations["exact"].E_b - noisy.calibrations["exact"].E_b)
    return {"shift": {name: abs(fine[name] - default[name]) for name in default},
            "bound": CONVERGENCE_BOUNDS, "default": default, "refined": fine,
            "default_s": default_s, "refined_s": fine_s,
            "quadruped_walks": wk.walk_shift(walks, fine_walks),
            "noisy": {"track_exact_E_b_shift": noisy_shift,
                      "track_exact_E_b_standard_error": float(single.std(ddof=1) / np.sqrt(len(single)))}}


def _widget_interaction():
    """Seconds for one whole interaction with the track app, as the old press-Run apps measured it: a
    slider moved (now with its preview) and one lap each way re-run and redrawn in the same figure.
    """
    from odolab.course import TrackApp
    app = TrackApp(runs=1)
    app.run()                                          # the first run fits the steering servo once
    seconds = []
    for i in range(REPEAT):                             # a different tread error each time
        def interact(value=1.0 + 0.5 * i):
            app.errors["tread"].value = value
            app.run()
        seconds.append(_timed(interact)[1])
    return min(seconds)


def _live_apps():
    """Per app, seconds of one slider step's preview (the ideal twin's path blitted into the live
    figure) and of the physics run that follows when the slider is released, redrawn in place:
    the code path the sliders and Run take.
    """
    from odolab import course
    preview, run = {}, {}
    for cls in course.apps():                               # each app's demo moves the slider it declares
        name, app = cls.NAME, cls.demo()
        slider = app.demo_slider()
        if hasattr(app.figure.widget, "syncing_data_url"):  # ipympl, as once a browser view is up: it then
            app.figure.widget.syncing_data_url = False      # stops re-encoding a snapshot of every frame
        app.run()
        app.preview()                                       # the first preview of a path runs its twin once
        steps = iter(range(1, 100))

        def move(slider=slider, steps=steps):
            slider.value = 0.1 * next(steps)                     # the observer previews, as a drag does
        preview[name] = _best(move)
        seconds = []
        for _ in range(APP_REPEAT):                         # a step, then the run its release starts
            move()
            seconds.append(_timed(app.run)[1])
        run[name] = min(seconds)
    return preview, run


def _notebook(path):
    """Seconds to execute one notebook of the course on a fresh kernel."""
    import nbformat
    from nbclient import NotebookClient
    nb = nbformat.read(path, as_version=4)
    return _timed(NotebookClient(nb, timeout=600, resources={"metadata": {"path": str(path.parent)}}).execute)[1]


def _one_line(error):
    """An exception as one line: its type and the first line of its message."""
    text = str(error).strip().splitlines()
    return f"{type(error).__name__}: {text[0] if text else ''}".rstrip(": ")


class _Parts:
    """Each part of the bench measured on its own: a part that fails is reported, the rest still runs."""

    def __init__(self):
        self.errors = {}

    def __call__(self, name, fn, *args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except Exception as error:  # one part's failure must not lose the other parts' figures
            self.errors[name] = _one_line(error)
            return None


def _ratio(a, b):
    return None if a is None or b is None else a / b


def run(runs=30, generations=60, notebooks=True):
    """Measure everything; return a dict of figures (seconds, steps per second, ratios).

    ``runs`` track laps per direction; ``generations`` of the quadruped's evolutionary search;
    ``notebooks`` also times every notebook (a few minutes).  A part that raises is left out
    (``None``) and named in ``figures["errors"]`` with its error in one line.
    """
    part = _Parts()
    paper_case = DiffDriveErrors(0.01, 0.01, -0.0084).apply(DiffDriveGeometry())
    line_spin_s = part("line_spin", _best, line_spin_protocol, paper_case)
    line_spin_kinematic_s = part("line_spin_kinematic", _best, line_spin_protocol, paper_case, model="kinematic")
    track_s = part("track_protocol", _best, track_protocol, runs=runs)
    track_kinematic_s = part("track_kinematic", _best, track_protocol, runs=runs, model="kinematic")
    car_rate, car_bare, laps_s = part("car_steps", _car_steps, runs) or (None, None, None)
    dd_rate, dd_bare = part("diffdrive_steps", _diffdrive_steps) or (None, None)
    q_rate, q_bare = part("quadruped_steps", _quadruped_steps) or (None, None)
    quadruped = part("quadruped_protocol", _timed, quad.quadruped_protocol, maxiter=generations)
    preview, widget_run = part("live_apps", _live_apps) or ({}, {})
    converged = part("convergence", convergence, runs, generations)
    rates = {"diffdrive": dd_rate, "carlike": car_rate, "quadruped": q_rate}
    bares = {"diffdrive": dd_bare, "carlike": car_bare, "quadruped": q_bare}
    figures = {
        "line_spin_s": line_spin_s,
        "track_protocol_s": track_s,
        "over_kinematic": {"diffdrive": _ratio(line_spin_s, line_spin_kinematic_s),
                           "carlike": _ratio(track_s, track_kinematic_s)},
        "kinematic_s": {"line_spin": line_spin_kinematic_s, "track_protocol": track_kinematic_s},
        "widget_interaction_s": part("widget_interaction", _widget_interaction),
        "widget_preview_s": preview,
        "widget_run_s": widget_run,
        "track_laps_s": laps_s,
        "quadruped_s": None if quadruped is None else quadruped[1],
        "robot_steps_per_s": rates,
        "bare_pymunk_steps_per_s": bares,
        "over_bare_pymunk": {name: _ratio(bares[name], rates[name]) for name in rates},
        "convergence": converged,
    }
    if notebooks:
        folder = Path(__file__).resolve().parents[1] / "notebooks"
        figures["notebook_s"] = {path.name: part(f"notebook:{path.stem}", _notebook, path)
                                 for path in sorted(folder.glob("*.ipynb"))}
    figures["errors"] = part.errors
    return figures


def _f(value, spec, unit=""):
    """``value`` formatted by ``spec``, or "failed" for a part that did not run."""
    return "failed" if value is None else f"{value:{spec}}{unit}"


def format_report(figures):
    """The figures as lines of text; a failed part reads "failed", and its error is listed last."""
    rs, bare, over = (figures[k] for k in ("robot_steps_per_s", "bare_pymunk_steps_per_s", "over_bare_pymunk"))
    kin = figures["over_kinematic"]
    return "\n".join([
        f"line-spin protocol (15 runs):         {_f(figures['line_spin_s'], '6.2f', ' s')}",
        f"track protocol (steering + 30 + 30):  {_f(figures['track_protocol_s'], '6.2f', ' s')} "
        f"(laps alone {_f(figures['track_laps_s'], '.2f', ' s')})",
        f"quadruped protocol (walks + both fits): {_f(figures['quadruped_s'], '6.2f', ' s')}",
        f"physics over the kinematic model: line-spin {_f(kin['diffdrive'], '.1f', '×')}, "
        f"track {_f(kin['carlike'], '.1f', '×')}",
        f"one widget interaction (track app, one lap each way): {_f(figures['widget_interaction_s'], '.2f', ' s')}",
        *(f"{name} app: a slider step's preview {figures['widget_preview_s'][name] * 1000:.0f} ms, "
          f"a physics run {figures['widget_run_s'][name]:.2f} s" for name in figures["widget_preview_s"]),
        *(f"{name:9} {_f(rs[name], '10.0f')} robot-steps/s; bare pymunk {_f(bare[name], '10.0f')}/s "
          f"(simulation is {_f(over[name], '.1f', '×')} slower than stepping the same bodies)" for name in rs),
        *_convergence_lines(figures.get("convergence")),
        *(f"notebook {name}: {_f(seconds, '.1f', ' s')}" for name, seconds in figures.get("notebook_s", {}).items()),
        *(f"FAILED {name}: {error}" for name, error in figures["errors"].items()),
    ])


def _convergence_lines(converged):
    """The convergence check as lines: each figure's shift under 8× sweeps and half the step, and its bound."""
    if converged is None:
        return ["convergence: failed"]
    lines = [f"convergence (8x sweeps, half the step; {converged['refined_s'] / converged['default_s']:.1f}x "
             f"the time):"]
    for name, shift in converged["shift"].items():
        bound = converged["bound"][name]
        lines.append(f"  {name:26} moves {shift:.2g} (bound {bound:g}){'' if shift <= bound else '  OVER'}")
    walks = converged["quadruped_walks"]
    lines.append(f"  quadruped walks' true ends move {walks['rms_mm']:.2g} mm RMS ({walks['max_mm']:.2g} mm at most), "
                 f"their headings {walks['heading_rms_deg']:.2g}° RMS")
    noisy = converged["noisy"]
    lines.append(f"  with noise, 30 + 30 laps: exact E_b moves {noisy['track_exact_E_b_shift']:.2g}, "
                 f"its standard error {noisy['track_exact_E_b_standard_error']:.2g}")
    return lines
