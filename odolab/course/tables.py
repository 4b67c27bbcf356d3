"""Plain-text tables in the papers' layout, the kit's next to the paper's.

Monospaced text reads the same in a terminal, a notebook and a test log.
"""
from __future__ import annotations

import math
import statistics


def fixed(x, decimals=1, *, sign=False, width=0):
    """``x`` as text, rounded to ``decimals`` places, never a signed zero.

    A value that rounds to zero prints ``0.0`` (``+0.0`` with ``sign``), whatever
    the sign of the rounding noise beneath it: a residual of −3·10⁻¹⁴ on one CPU
    and +2·10⁻¹⁴ on another must read the same.  ``width`` pads on the left.

    >>> fixed(-0.04), fixed(-0.04, sign=True), fixed(-0.06, sign=True), fixed(-2.5e-13, 3)
    ('0.0', '+0.0', '-0.1', '0.000')
    >>> fixed(1089.2468, 1, width=8)
    '  1089.2'
    """
    value = round(float(x), decimals) + 0.0          # round first, then drop the sign of a zero
    return f"{value:{'+' if sign else ''}{width}.{decimals}f}"


_HEADER = f"{'':8} {'odometry':>12} {'measured':>12} {'error':>10} {'%error':>8}"


def _row(label, odo, meas, err, pct, unit):
    return (f"{label:8} {fixed(odo, 1, width=9)} {unit:>2} {fixed(meas, 1, width=9)} {unit:>2} "
            f"{fixed(err, 1, sign=True, width=7)} {unit:>2} {fixed(pct, 2, sign=True, width=7)}%")


def format_test(title, result):
    """A :class:`~odolab.experiments.TestResult` as the paper prints it (mm or degrees)."""
    lines = [title, "  " + _HEADER]
    lines += ["  " + _row(*row, result.unit) for row in result.rows()]
    return "\n".join(lines)


def format_side_by_side(title, kit, paper):
    """The kit's table (left) and the paper's (right), row by row, same units."""
    width = len(_HEADER)
    lines = [title, f"  {'simulation':<{width}}   | paper", f"  {_HEADER}   | {_HEADER}"]
    for k, p in zip(kit.rows(), paper.rows()):
        lines.append(f"  {_row(*k, kit.unit)}   | {_row(*p, paper.unit)}")
    return "\n".join(lines)


def format_track(result):
    """The track protocol as the paper's Tables 2–4: parameters, pose errors, t-tests."""
    lines = [f"Truth: E_b = {result.truth['E_b']:.4f}, E_d = {result.truth['E_d']:.4f}; "
             f"track {result.straight:g} m straights, ρ = {result.radius:g} m",
             f"  {'method':14} {'E_b':>8} {'E_d':>8} {'pos CW':>8} {'pos CCW':>8} {'θ CW':>8} "
             f"{'θ CCW':>8} {'RMSE m':>8} {'RMSE °':>8} {'paper-RMSE m':>13} {'°':>6}"]
    for name, c in result.calibrations.items():
        e = result.errors[name]
        lines.append(
            f"  {name:14} {c.E_b:8.4f} {c.E_d:8.4f} {fixed(e.mean_position_error('cw'), 3, width=8)} "
            f"{fixed(e.mean_position_error('ccw'), 3, width=8)} "
            f"{fixed(math.degrees(e.mean_orientation_error('cw')), 1, sign=True, width=8)} "
            f"{fixed(math.degrees(e.mean_orientation_error('ccw')), 1, sign=True, width=8)} "
            f"{fixed(e.position_rmse, 3, width=8)} {fixed(math.degrees(e.orientation_rmse), 2, width=8)} "
            f"{fixed(e.paper_position_rmse, 3, width=13)} "
            f"{fixed(math.degrees(e.paper_orientation_rmse), 1, width=6)}")
    lines.append("  (pose errors on fresh laps, not the ones fitted; RMSE: over all of them; "
                 "paper-RMSE: √(CW² + CCW²) of the mean errors, as Table 3)")
    for a, b in (("small_angle", "paper"), ("exact", "paper")):
        try:
            tests = result.t_tests(a, b)
        except ValueError as why:
            lines.append(f"(no paired t-tests: {why})")
            return "\n".join(lines)
        lines.append(f"Paired t-tests, {a} vs {b} (Table 4), on the fresh laps:")
        for (quantity, direction), (t, df, p) in tests.items():
            lines.append(f"  {quantity:11} {direction.upper():4} t = {fixed(t, 2, sign=True, width=9)}  "
                         f"df = {df:3d}  {p_value(p)}")
    return "\n".join(lines)


def p_value(p):
    """A p-value as the paper prints it, to the digits that matter: ``p < 0.001`` or ``p = 0.042``.

    >>> p_value(3e-12), p_value(0.04213)
    ('p < 0.001', 'p = 0.042')
    """
    return "p < 0.001" if p < 0.001 else f"p = {p:.3f}"


def format_track_table1(kit, paper):
    """Table 1 (mean final poses) of the simulation beside the paper's (x m, y m, θ °)."""
    lines = [f"  {'':22} {'simulation':^26} | {'paper':^26}",
             f"  {'':22} {'x (m)':>8} {'y (m)':>8} {'θ (°)':>8} | {'x (m)':>8} {'y (m)':>8} {'θ (°)':>8}"]
    for key, label in (("stargazer", "Stargazer pose"), ("before", "Before calibration")):
        for d in ("cw", "ccw"):
            k, p = kit[key][d], paper[key][d]
            cells = [f"{fixed(v[0], 2, width=8)} {fixed(v[1], 2, width=8)} {fixed(v[2], 1, sign=True, width=8)}"
                     for v in (k, p)]
            lines.append(f"  {label:18} {d.upper():3} {cells[0]} | {cells[1]}")
    return "\n".join(lines)


def _paper_triple(s):
    return f"({fixed(s[0], 0, width=6)},{fixed(s[1], 0, width=5)},{fixed(s[2], 1, width=6)})"


def format_quadruped(result):
    """The quadruped protocol as the paper's Tables 2 and 3 (mm, mm, °), plus mixed walks.

    Errors are against the true displacement; the combined error is
    ‖diag(1, 1, 10)·ΔS‖ (mm with 10 mm per degree) and the error rate divides it
    by ‖diag(1, 1, 10)·S‖, which reproduces the paper's columns.
    """
    from odolab.calibration.mbo import to_paper_units

    head = (f"  {'walk':22} {'measured (camera)':>22} {'true':>22} {'GT04 direct':>22} "
            f"{'MBO':>22} {'rate':>6} {'MBO/GT04':>8} {'MBO/engine':>10}")
    lines = []
    for title, table2 in (("Table 2: single instructions", True),
                          ("Table 3: sequences Ψ1–Ψ5, and mixed motions", False)):
        lines += [title, head]
        for c in result.cases:
            if c.name.startswith("{") != table2:      # Table 2's walks are named {C, T}
                continue
            cells = [_paper_triple(to_paper_units(getattr(c, m))) for m in ("measured", "true", "direct", "mbo")]
            lines.append(f"  {c.name:22} {cells[0]:>22} {cells[1]:>22} {cells[2]:>22} {cells[3]:>22} "
                         f"{c.error('mbo')['rate']:6.3f} {c.ratio():8.2f} {c.ratio('direct_engine'):10.2f}")
    lines.append(f"median MBO/GT04 over Ψ1–Ψ4 and mixed motions: {result.mbo_over_direct:.2f}; "
                 f"against the engine-speed map: {result.mbo_over_direct_engine:.2f}")
    lines.append(f"MBO fit: Eq. (4) {result.fit.nominal_fitness:.0f} → {result.fit.fitness:.0f} mm² "
                 f"over the 12 training walks, {result.fit.generations} generations")
    return "\n".join(lines)


def format_quadruped_errors(result):
    """Median position (mm), heading (°) and combined errors per group of test walks and method."""
    methods = (("direct", "GT04 direct"), ("direct_engine", "engine-speed map"), ("mbo", "MBO"),
               ("mbo_nominal", "MBO, nominal legs"))
    lines = [f"  {'walks':9} {'method':18} {'position mm':>12} {'heading °':>10} {'combined':>9}"]
    for group in ("steady", "sequence", "mixed"):
        cases = [c for c in result.cases if c.group == group]
        for key, label in methods:
            errors = [c.error(key) for c in cases]
            med = {k: statistics.median(e[k] for e in errors) for k in errors[0]}
            lines.append(f"  {group:9} {label:18} {med['position_mm']:12.0f} {med['heading_deg']:10.1f} "
                         f"{med['combined']:9.0f}")
    lines.append("  (medians over the walks of each group; combined = ‖(Δx, Δy, 10·Δθ)‖ in mm and °)")
    return "\n".join(lines)
