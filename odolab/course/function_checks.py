"""Check a learner's own implementation of a method on cases the learner cannot see.

Each ``check_*`` function calls the learner's function on hidden cases — drawn
from a generator the learner does not seed, plus named edge cases (a straight
line, a zero error, a negative error) — and compares it with the kit's own
implementation.  The verdict is a :class:`~odolab.course.exercises.Check`: it
names the first case that failed and how (expected vs got), or says "not
answered yet" while the body is still ``...``.  A function that calls the kit's
own solution of the exercise fails, saying so: the exercise is to write it.
``salt`` draws other hidden cases (the graded course draws them from its secret).  How a function
is called, compared and refused is :mod:`~odolab.course.checking`'s; the cases are here.

>>> from odolab.kinematics import odometry
>>> def shortcut(pose, counts_right, counts_left, metres_per_increment, wheel_base):
...     return odometry.step(pose, counts_right * metres_per_increment,
...                          counts_left * metres_per_increment, wheel_base, "arc")
>>> check_pose_update(shortcut)
❌ Not yet: shortcut() calls the kit's own odometry.step: the exercise is to write the method yourself.
>>> def unanswered(pose, counts_right, counts_left, metres_per_increment, wheel_base):
...     ...
>>> check_pose_update(unanswered)
❌ Not yet: not answered yet: write the body of unanswered().
"""
from __future__ import annotations

import dataclasses

import numpy as np

from odolab.calibration import carlike, mbo, recorded, twincat, umbmark
from odolab.course.checking import Case, check_function
from odolab.kinematics import legs, odometry
from odolab.kinematics.geometry import DiffDriveGeometry

_SALT = 0x0D0_1AB_5EC
"""Seeds the hidden cases (with each exercise's number); a learner's seed plays no part."""


def _rng(exercise, salt=None):
    return np.random.default_rng([_SALT if salt is None else salt, exercise])


def answered(fn, check):
    """Whether ``fn`` passes ``check`` (a ``check_*`` function of this module), quietly."""
    return bool(check(fn))


# -- 01: the pose update from encoder counts -------------------------------------------

def pose_update_cases(salt=None):
    """The arc rule (exact for a constant-curvature cycle) on hidden cases."""
    rng = _rng(1, salt)
    sf, b = 1.534e-5, 0.55
    named = [("a straight line (equal counts)", (0.0, 0.0, 0.3), 650, 650),
             ("a spin on the spot", (1.0, -2.0, 0.0), 400, -400),
             ("standing still", (0.5, 0.5, 2.0), 0, 0),
             ("backwards and turning", (0.0, 0.0, -3.0), -300, -520)]
    cases = [(n, p, r, left) for n, p, r, left in named]
    for k in range(8):
        pose = (*rng.uniform(-5, 5, 2), rng.uniform(-np.pi, np.pi))
        cases.append((f"random {k + 1}", pose, int(rng.integers(-2000, 2000)), int(rng.integers(-2000, 2000))))
    return [Case(n, (p, r, left, sf, b), odometry.step(p, r * sf, left * sf, b, "arc"))
            for n, p, r, left in cases]


def check_pose_update(fn, *, salt=None):
    """``fn(pose, counts_right, counts_left, metres_per_increment, wheel_base)`` → new (x, y, θ)."""
    return check_function(fn, pose_update_cases(salt), atol=1e-12,
                          solutions=(odometry.step, odometry.advance, odometry.integrate, odometry.final_pose,
                                     odometry.from_counts))


# -- 02: the TwinCAT corrections (Eqs. 15–16) and UMBmark ------------------------------

def corrections_cases(salt=None):
    """The cases :func:`check_corrections` tries: named ones, then random ones (``salt``: other draws)."""
    rng = _rng(2, salt)
    named = [("zero errors", 0.0, 0.0), ("the paper's line and spin", -0.00081, 0.00302),
             ("a negative spin error", 0.002, -0.004)]
    named += [(f"random {k + 1}", *rng.uniform(-0.03, 0.03, 2)) for k in range(6)]
    sf, b = 1.534e-5, 0.55
    return [Case(n, (sf, b, line, spin),
                 (twincat.corrected_scale_factor(sf, line), twincat.corrected_wheel_base(b, spin)))
            for n, line, spin in named]


def check_corrections(fn, *, salt=None):
    """``fn(sf, wheel_base, line_error, spin_error)`` → (SF', b') by Eqs. (15)–(16); errors as fractions."""
    return check_function(fn, corrections_cases(salt), atol=1e-15,
                          solutions=(twincat.corrected_scale_factor, twincat.corrected_wheel_base,
                                     twincat.corrected_geometry))


def rescale_cases(salt=None):
    """The cases :func:`check_rescale` tries: named ones, then random ones (``salt``: other draws)."""
    rng = _rng(8, salt)
    named = [("a line with no error", (0.1, 0.1, 0.55), 0.0), ("a line 1 % long", (0.1002, 0.0998, 0.548), 0.01),
             ("a negative error (the line 2 % short)", (0.101, 0.1, 0.56), -0.02)]
    named += [(f"random {k + 1}", tuple(np.array([0.1, 0.1, 0.55]) * (1 + rng.uniform(-0.03, 0.03, 3))),
               rng.uniform(-0.03, 0.03)) for k in range(5)]
    out = []
    for n, g, e in named:
        r = twincat.rescaled(DiffDriveGeometry(*g), e)
        out.append(Case(n, (*g, e), (r.right_wheel_diameter, r.left_wheel_diameter, r.wheel_base)))
    return out


def check_rescale(fn, *, salt=None):
    """``fn(d_right, d_left, wheel_base, line_error)`` → the three lengths after the line (m; error a fraction)."""
    return check_function(fn, rescale_cases(salt), atol=1e-15,
                          solutions=(twincat.rescaled, twincat.corrected_scale_factor, twincat.corrected_geometry))


def umbmark_cases(salt=None):
    """The cases :func:`check_umbmark` tries: named ones, then random ones (``salt``: other draws)."""
    rng = _rng(3, salt)
    named = [("no error at all", 0.0, 0.0), ("only the wheel base wrong (x_cw = x_ccw)", 0.05, 0.05),
             ("only the wheels unequal (x_cw = −x_ccw)", 0.04, -0.04), ("a negative error", -0.07, -0.01)]
    named += [(f"random {k + 1}", *rng.uniform(-0.2, 0.2, 2)) for k in range(6)]
    side, b = 4.0, 0.55
    out = []
    for n, x_cw, x_ccw in named:
        r = umbmark.umbmark([(x_cw, 0.0)], [(x_ccw, 0.0)], side, DiffDriveGeometry(wheel_base=b))
        out.append(Case(n, (x_cw, x_ccw, side, b), (r.E_b, r.E_d)))
    return out


def check_umbmark(fn, *, salt=None):
    """``fn(x_cw, x_ccw, side, wheel_base)`` → (E_b, E_d) from the mean x errors of the squares (m)."""
    return check_function(fn, umbmark_cases(salt), atol=1e-12, solutions=(umbmark.umbmark,))


# -- 03: the exact inversion from two laps ---------------------------------------------

def _lap_counts(d_r, d_l, tread, path, turn, n):
    """Increments (right, left) of an ideal lap of ``path`` m that turns ``turn`` rad."""
    s_r, s_l = path + turn * tread / 2, path - turn * tread / 2      # θ = (s_R − s_L)/b
    return (s_r * n / (np.pi * d_r), s_l * n / (np.pi * d_l))


def exact_inversion_cases(salt=None):
    """The cases :func:`check_exact_inversion` tries: named ones, then random ones (``salt``: other draws)."""
    rng = _rng(4, salt)
    n, path = 1024, 7.712
    named = [("no error at all", 0.1005, 0.1005, 0.30), ("the paper's car", 0.1026, 0.0984, 0.3105),
             ("a negative error (right wheel small)", 0.099, 0.102, 0.29)]
    for k in range(6):
        d = 0.1005 * (1 + rng.uniform(-0.04, 0.04, 2))
        named.append((f"random {k + 1}", d[0], d[1], 0.30 * (1 + rng.uniform(-0.05, 0.05))))
    out = []
    for name, d_r, d_l, tread in named:
        cw = _lap_counts(d_r, d_l, tread, path, -2 * np.pi, n)
        ccw = _lap_counts(d_r, d_l, tread, path, 2 * np.pi, n)
        mean = (d_r + d_l) / 2
        out.append(Case(name, (cw, ccw, -2 * np.pi, 2 * np.pi, n, mean),
                        carlike.solve_headings(cw, ccw, -2 * np.pi, 2 * np.pi, n, mean)))
    return out


def check_exact_inversion(fn, *, salt=None):
    """``fn(counts_cw, counts_ccw, turn_cw, turn_ccw, increments_per_rev, mean_diameter)`` → (D_R, D_L, b)."""
    return check_function(fn, exact_inversion_cases(salt), atol=1e-10,
                          solutions=(carlike.solve_headings, carlike.exact))


# -- 04: the support pair and a stance's displacement ----------------------------------

def _stance():
    """Paws (4, 3) of a robot standing on its diagonal pair, in the body frame (m)."""
    return np.array([[0.07, 0.07, -0.13], [0.07, -0.07, -0.13], [-0.07, 0.07, -0.13], [-0.07, -0.07, -0.13]])


def _awkward_stances():
    """Stances that tell §4's plane rule from its look-alikes: a lifted paw lowest of all (the body
    rolled along the other diagonal), a stride whose footprint is no parallelogram (the diagonal
    sums disagree with the plane), hind paws crossed under the body (the plane's normal, taken
    from the paws in order, points down).
    """
    rolled = _stance()
    rolled[:, 2] += 0.5 * (rolled[:, 0] - rolled[:, 1]) + np.array([0.0, 0.015, 0.015, 0.0])
    stride = np.array([[0.13, 0.07, -0.13], [0.07, -0.07, -0.13], [-0.07, 0.07, -0.13], [-0.07, -0.07, -0.11]])
    plane = stride[1:].copy()                     # the plane through FR, HL, HR, evaluated under FL
    normal = np.cross(plane[1] - plane[0], plane[2] - plane[0])
    stride[0, 2] = plane[0, 2] - normal[:2] @ (stride[0, :2] - plane[0, :2]) / normal[2] + 0.004   # 4 mm above it
    crossed = _stance()
    crossed[2, 1], crossed[3, 1] = -0.02, 0.02
    crossed[:, 2] += np.array([0.0, 0.012, 0.012, 0.0])
    return (("the body rolled along the FR–HL diagonal: a lifted paw is the lowest", rolled),
            ("a long stride, FL 6 cm ahead and 4 mm above the plane: no parallelogram", stride),
            ("the hind paws crossed under the body", crossed))


def support_pair_cases(salt=None):
    """The cases :func:`check_support_pair_rule` tries: named stances, awkward ones, random ones."""
    rng = _rng(5, salt)
    out = []
    for name, lift in (("FL and HR down, the others lifted 15 mm", (0, 0.015, 0.015, 0)),
                       ("FR and HL down, the others lifted 15 mm", (0.015, 0, 0, 0.015)),
                       ("FL only 1 mm below the plane", (0, 0.001, 0.001, 0.0))):
        paws = _stance()
        paws[:, 2] += lift
        out.append(Case(name, (paws,), legs.support_pair(paws)))
    out += [Case(name, (paws,), legs.support_pair(paws)) for name, paws in _awkward_stances()]
    for k in range(8):
        paws = _stance() + rng.normal(0, [0.01, 0.005, 0.008], (4, 3))
        out.append(Case(f"random {k + 1}", (paws,), legs.support_pair(paws)))
    return out


def check_support_pair_rule(fn, *, salt=None):
    """``fn(paws)`` with paws (4, 3) of FL, FR, HL, HR (m) → 0 for (FL, HR), 1 for (FR, HL) (§4's rule)."""
    return check_function(fn, support_pair_cases(salt), atol=0,
                          solutions=(legs.support_pair, legs.support_pair_of, mbo.support_pairs))


def stance_step_cases(salt=None):
    """The cases :func:`check_stance_step` tries: named steps, then random ones (``salt``: other draws)."""
    rng = _rng(6, salt)
    named = [("standing still", (0.07, 0.06), (-0.07, -0.06), (0.07, 0.06), (-0.07, -0.06)),
             ("a straight step (paws move back 2 cm)", (0.07, 0.06), (-0.07, -0.06), (0.05, 0.06), (-0.09, -0.06)),
             ("a turn on the spot to the left", (0.07, 0.06), (-0.07, -0.06), (0.0726, 0.0568), (-0.0726, -0.0568))]
    for k in range(6):
        f0, h0 = rng.uniform(0.03, 0.09, 2) * (1, rng.choice([-1, 1])), -rng.uniform(0.03, 0.09, 2)
        a, shift = rng.uniform(-0.1, 0.1), rng.uniform(-0.02, 0.02, 2)
        rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]).T        # paws turn by −a
        named.append((f"random {k + 1}", tuple(f0), tuple(h0), tuple(rot @ f0 - shift), tuple(rot @ h0 - shift)))
    out = []
    for name, f0, h0, f1, h1 in named:
        fx, fy = np.array([f0[0], f1[0]]), np.array([f0[1], f1[1]])
        hx, hy = np.array([h0[0], h1[0]]), np.array([h0[1], h1[1]])
        dx, dy, rot, _ = legs.stance_increments((fx, fy), (hx, hy))
        out.append(Case(name, (f0, h0, f1, h1), (dx[0], dy[0], rot[0])))
    return out


def check_stance_step(fn, *, salt=None):
    """``fn(fore_before, hind_before, fore_after, hind_after)`` (x, y in m, body frame) → (dx, dy, dθ)."""
    return check_function(fn, stance_step_cases(salt), atol=1e-12,
                          solutions=(legs.stance_increments, mbo.increments, mbo.displacement))


# -- 05: a least-squares residual on a real log ----------------------------------------

def _turned(run, angle):
    """The same run recorded in a world frame turned by ``angle`` rad: its errors in its own start
    frame do not change, its errors in the world frame turn with it.
    """
    c, s = np.cos(angle), np.sin(angle)
    xy = run.pose[:, :2] @ np.array([[c, s], [-s, c]])
    return dataclasses.replace(run, pose=np.column_stack([xy, run.pose[:, 2] + angle]))


def residual_runs(dataset, salt=None):
    """The check's own runs of ``dataset``: two drawn from the salt (the learner's choice plays no part)."""
    rng = _rng(9, salt)
    return [dataset.runs[i] for i in rng.choice(len(dataset.runs), size=min(2, len(dataset.runs)), replace=False)]


def residual_cases(dataset, salt=None):
    """Hidden corrections p = (right scale, left scale, wheel-base scale) on the check's own runs."""
    rng = _rng(7, salt)
    named = [("no correction (p = 1, 1, 1)", (1.0, 1.0, 1.0)), ("a larger wheel base", (1.0, 1.0, 1.02)),
             ("a negative correction of the right wheel", (0.99, 1.0, 1.0))]
    named += [(f"random {k + 1}", tuple(1 + rng.uniform(-0.02, 0.02, 3))) for k in range(4)]
    m = dataset.metadata
    nominal = recorded.nominal_geometry(m)
    runs = residual_runs(dataset, salt)

    def kit(p):
        g = recorded.LogGeometry((nominal.wheel_diameters[0] * p[0], nominal.wheel_diameters[1] * p[1]),
                                 nominal.wheel_base * p[2])
        return recorded.final_errors(runs, m, g).ravel()

    cases = [Case(n, (np.array(p), runs, m), kit(p)) for n, p in named]
    turned = [_turned(runs[0], np.pi / 2)]           # world-frame errors turn with it, start-frame ones do not
    cases.append(Case("the first run again, in a world frame turned by 90°", (np.ones(3), turned, m),
                      kit(np.ones(3))[:2]))
    return cases


def check_residuals(fn, dataset, *, salt=None):
    """``fn(p, runs, metadata)`` → the runs' final position errors (true − odometry, each in its run's
    start frame), flattened (m); the check picks the dataset's runs it tries, and one turned by 90°.
    """
    if dataset.metadata.robot != "diff":
        raise ValueError(f"dataset must be of a differential drive, got robot {dataset.metadata.robot!r}")
    return check_function(fn, residual_cases(dataset, salt), atol=1e-9)
