"""The TwinCAT paper's corrections: its own numbers, and recovery in simulation."""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from odolab.calibration import twincat
from odolab.errors import DiffDriveErrors
from odolab.experiments import line_spin_protocol
from odolab.kinematics.geometry import DiffDriveGeometry


def test_paper_corrections_from_its_tables():
    p = twincat.paper_corrections()
    assert p.scale_factor_mm_per_inc_before == pytest.approx(0.015340, abs=5e-7)
    assert p.scale_factor_mm_per_inc_after == pytest.approx(0.015498, abs=5e-7)
    assert p.wheel_diameter_mm_after == pytest.approx(101.0, abs=0.05)
    # the paper applied its rounded average −0.84 %: 545.38 mm; the rows give −0.845 %
    assert twincat.corrected_wheel_base(0.55, -0.0084) * 1000 == pytest.approx(545.38, abs=0.005)
    assert p.wheel_base_mm_after == pytest.approx(545.35, abs=0.01)
    published = twincat.PAPER_PUBLISHED
    for key, table in (("table1_mean_pct", "table1_line"), ("table3_mean_pct", "table3_spin360"),
                       ("table4_mean_pct", "table4_spin1080"), ("table5_mean_pct", "table5_spin1080_after")):
        assert p.mean_pct[table] == pytest.approx(published[key], abs=0.005)
    assert any("0.3°" in n for n in p.notes)


def test_percent_error_is_relative_to_the_measured_value():
    assert twincat.percent_error(1000.0, 1009.5) * 100 == pytest.approx(-0.941, abs=1e-3)
    with pytest.raises(ValueError, match="measured"):
        twincat.percent_error(1.0, 0.0)


def test_eq15_and_eq16_are_exact_inversions():
    sf, odo, meas = 1.534e-5, 1.0, 1.0103
    err = twincat.percent_error(odo, meas)
    assert twincat.corrected_scale_factor(sf, err) == pytest.approx(sf * meas / odo, rel=1e-12)
    assert twincat.corrected_wheel_base(0.55, err) == pytest.approx(0.55 * odo / meas, rel=1e-12)
    with pytest.raises(ValueError, match="error_fraction"):
        twincat.corrected_scale_factor(sf, float("nan"))
    with pytest.raises(ValueError, match="wheel_base"):
        twincat.corrected_wheel_base(-0.55, 0.01)


def test_protocol_reproduces_the_paper_case():
    """Wheels 1 % large, wheel base 0.84 % short: the paper's errors, then below 0.05 %."""
    nominal = DiffDriveGeometry()
    true = DiffDriveErrors(0.01, 0.01, -0.0084).apply(nominal)
    r = line_spin_protocol(true, seed=1)
    assert -1.15 < r.table1.mean_percent_error < -0.85
    assert -0.95 < r.table4.mean_percent_error < -0.75
    assert -0.95 < r.table3.mean_percent_error < -0.6
    assert abs(r.table2.mean_percent_error) < 0.05
    assert abs(r.table5.mean_percent_error) < 0.05
    assert abs(r.calibrated.mean_wheel_diameter - true.mean_wheel_diameter) < 1e-4
    assert abs(r.calibrated.wheel_base - true.wheel_base) < 5e-4
    for _, table in r.tables():
        odo = [row[1] for row in table.rows()]
        assert np.allclose(odo, odo[0], atol=0.05)     # every run stopped on its odometric target


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.floats(-0.03, 0.03), st.floats(-0.05, 0.05), st.integers(0, 2**16))
def test_correction_recovers_injected_diameter_and_wheel_base(d_err, b_err, seed):
    nominal = DiffDriveGeometry()
    true = DiffDriveErrors(d_err, d_err, b_err).apply(nominal)
    r = line_spin_protocol(true, seed=seed, line_speed=0.1, spin_rate=0.5)
    assert abs(r.calibrated.mean_wheel_diameter - true.mean_wheel_diameter) < 0.1e-3
    assert abs(r.calibrated.wheel_base - true.wheel_base) < 0.5e-3
