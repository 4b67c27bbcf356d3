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
    for k, p in zip(kit.rows(), paper.rows(), strict=True):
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
        lines.append(f"Paired comparisons, {a} vs {b} (Table 4: t-tests), on the fresh laps:")
        for (quantity, direction), test in tests.items():
            lines.append(f"  {quantity:11} {direction.upper():4} {_difference(quantity, test)}  " + (
                f"t = {fixed(test.t, 2, sign=True, width=8)}  df = {test.df:3d}  {p_value(test.p)}"
                if test.t is not None else "no t-test: the differences scatter less than the Stargazer resolves"))
    return "\n".join(lines)


def _difference(quantity, test):
    """A paired test's mean difference and its 95 % interval, in mm or degrees."""
    scale, unit, digits = (1000.0, "mm", 1) if quantity == "position" else (180 / math.pi, "°", 2)
    return (f"difference {fixed(test.mean * scale, digits, sign=True, width=7)} {unit} "
            f"[{fixed(test.low * scale, digits, sign=True)}, {fixed(test.high * scale, digits, sign=True)}]")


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


def format_seed_study(study):
    """The quadruped protocol over several seeds, from :meth:`~odolab.experiments.seeds.SeedStudy.to_dict`:
    each seed's median-of-ratios figures, their median and range, and the Wilcoxon test per group.
    """
    groups = ("steady", "sequence", "mixed")
    keys = ["mbo_over_direct", "mbo_over_direct_engine"] + [
        f"median_ratio/{g}/{b}" for g in groups for b in ("direct", "direct_engine")]
    widths = [9, 10] + [15] * 6
    head = f"  {'seed':>6} {'MBO/GT04':>9} {'MBO/engine':>10}" + "".join(
        f" {group + '/' + short:>15}" for group in groups for short in ("GT04", "engine"))
    lines = [f"MBO's combined error over each baseline's, {study['generations']} generations: "
             "the median over the walks of the per-walk ratios", head]
    for seed, row in zip(study["seeds"], study["per_seed"], strict=True):
        lines.append(f"  {seed:6d}" + "".join(f" {row[k]:{w}.2f}" for k, w in zip(keys, widths, strict=True)))
    for stat in ("median", "min", "max"):
        lines.append(f"  {stat:>6}" + "".join(f" {study['summary'][k][stat]:{w}.2f}"
                                                for k, w in zip(keys, widths, strict=True)))
    lines += ["Wilcoxon signed-rank, MBO against each baseline, the walks of every seed pooled",
              f"  {'walks':9} {'baseline':16} {'n':>4} {'MBO wins':>9} {'median MBO − baseline':>22} {'p':>9}"]
    names = {"direct": "GT04 direct", "direct_engine": "engine-speed map"}
    for t in study["paired_tests"]:
        lines.append(f"  {t['group']:9} {names[t['baseline']]:16} {t['n']:4d} {t['wins']:9d} "
                     f"{t['median_difference']:19.1f} mm {t['p']:9.2g}")
    return "\n".join(lines)


def format_ablation(studies):
    """Seed studies of one robot with and without terms (``{variant: SeedStudy.to_dict()}``): each
    variant's acceptance figures over the seeds, median [min, max], and per group MBO's wins
    against each baseline with the pooled Wilcoxon test's p.
    """
    groups = ("steady", "sequence", "mixed")
    lines = [f"  {'variant':8} {'MBO/GT04':>18} {'MBO/engine map':>18}   MBO's wins of n walks (p): "
             + ", ".join(groups)]
    for name, study in studies.items():
        spread = [study["summary"][k] for k in ("mbo_over_direct", "mbo_over_direct_engine")]
        figures = [f"{s['median']:.2f} [{s['min']:.2f}, {s['max']:.2f}]" for s in spread]
        tests = {(t["group"], t["baseline"]): t for t in study["paired_tests"]}
        for baseline, label in (("direct", "GT04"), ("direct_engine", "engine")):
            wins = ", ".join(f"{tests[g, baseline]['wins']}/{tests[g, baseline]['n']} ({tests[g, baseline]['p']:.1g})"
                             for g in groups)
            lines.append(f"  {name:8} {figures[0]:>18} {figures[1]:>18}   vs {label:6} {wins}")
            name, figures = "", ["", ""]                # the engine line under the GT04 line
    lines.append("  (acceptance figures: median over seeds [range]; wins and p pooled over the seeds' walks)")
    return "\n".join(lines)


_SCATTER_LABELS = {"line": ("1 m line", "mm"), "spin360": ("360° spin", "°"), "spin1080": ("1080° spin", "°")}
_TABLE_NAMES = {"table1_line": "Table 1", "table2_line_after": "Table 2", "table3_spin360": "Table 3",
                "table4_spin1080": "Table 4", "table5_spin1080_after": "Table 5"}


def format_scatter(kit, paper, tests):
    """One run's scatter, the kit's beside each of the paper's tables that repeats the same test.

    ``kit`` maps a test (``"line"``, ``"spin360"``, ``"spin1080"``) to its standard deviation
    (mm or °), as :func:`odolab.experiments.scatter` returns; ``paper`` maps a table's name to the
    s.d. of its three runs (:func:`odolab.calibration.twincat.paper_scatter`), ``tests`` a table's
    name to its test (:data:`odolab.calibration.twincat.PAPER_SCATTER_TESTS`).
    """
    lines = ["One run's scatter: the standard deviation of the measured length or turn",
             f"  {'test':11} {'kit':>8}   {'paper':8} {'s.d. of 3 runs':>14} {'kit / paper':>12}"]
    for test, sd in kit.items():
        label, unit = _SCATTER_LABELS[test]
        kit_text = f"{sd:5.2f} {unit:2}"
        for name in (n for n, t in tests.items() if t == test):
            lines.append(f"  {label:11} {kit_text:>8}   {_TABLE_NAMES[name]:8} {paper[name]:11.2f} {unit:2} "
                         f"{sd / paper[name]:12.2f}")
            label, kit_text = "", ""                   # the kit's figure once per test
    return "\n".join(lines)


def format_lap_scatter(kits, paper):
    """How much two methods' errors differ from lap to lap: the kit's paired differences' s.d.
    (``kits``: {label: :meth:`~odolab.experiments.track.TrackResult.t_tests`}) beside the range that
    the paper's Table 4 implies (:func:`odolab.calibration.carlike.paper_lap_scatter`), in mm and °.
    """
    head = "".join(f" {label:>18}" for label in kits)
    lines = ["Lap-to-lap s.d. of the difference between the two methods' errors (kit: small_angle − paper; "
             "paper: Lee − proposed)",
             f"  {'quantity':12} {'dir':4}{head} {'paper (Table 4)':>18}"]
    for quantity, direction in paper:
        kit_scale, paper_scale, unit, digits = ((1000.0, 1000.0, "mm", 0) if quantity == "position"
                                                else (180 / math.pi, 1.0, "°", 2))     # the paper's: m and °
        kit = "".join(f" {fixed(tests[quantity, direction].sd * kit_scale, digits, width=15)} {unit:2}"
                      for tests in kits.values())
        _, low, high = paper[quantity, direction]
        span = f"{fixed(low * paper_scale, digits)}–{fixed(high * paper_scale, digits)} {unit}"
        lines.append(f"  {quantity:12} {direction.upper():4}{kit} {span:>18}")
    return "\n".join(lines)
