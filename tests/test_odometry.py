"""Odometry: the paper's update rules, their equivalence and their errors."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from odolab.kinematics import odometry


def test_paper_figure_midpoint_error_at_10ms():
    """The paper: 10 ms, 0.3 m/s, 0.7 rad/s gives d ≈ 2.999994 mm, about 0.0002 %."""
    d = odometry.chord(0.003, 0.007)
    assert d * 1000 == pytest.approx(2.999994, abs=1e-6)
    err = odometry.constant_motion_error(0.3, 0.7, 0.01, "midpoint")
    assert err == pytest.approx(2.04e-6, rel=0.01)
    assert odometry.constant_motion_error(0.3, 0.7, 0.01, "arc") < 1e-12
    assert odometry.constant_motion_error(0.3, 0.7, 0.01, "euler") > 100 * err


def test_chord_limit_is_the_arc_length_without_division():
    assert odometry.chord(0.5, 0.0) == 0.5
    assert np.isfinite(odometry.chord(0.5, 1e-300))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-0.01, 0.01), st.floats(-0.01, 0.01)), min_size=1, max_size=30),
       st.sampled_from(odometry.METHODS))
def test_integrate_equals_repeated_steps(deltas, method):
    d = np.array(deltas)
    poses = odometry.integrate(d[:, 0], d[:, 1], 0.55, method)
    pose = np.zeros(3)
    for (right, left), expected in zip(d, poses[1:], strict=True):
        pose = odometry.step(pose, right, left, 0.55, method)
        np.testing.assert_allclose(pose, expected, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(odometry.METHODS))
def test_final_pose_of_many_padded_runs_is_each_runs_last_integrated_pose(seed, method):
    rng = np.random.default_rng(seed)
    lengths = rng.integers(1, 40, size=4)
    runs = [rng.uniform(-0.01, 0.01, (n, 2)) for n in lengths]
    starts = rng.uniform(-1.0, 1.0, (4, 3))
    padded = np.zeros((4, lengths.max(), 2))
    for i, r in enumerate(runs):
        padded[i, :len(r)] = r
    final = odometry.final_pose(padded[..., 0], padded[..., 1], 0.3, method, starts)
    for r, s, f in zip(runs, starts, final, strict=True):
        assert np.allclose(f, odometry.integrate(r[:, 0], r[:, 1], 0.3, method, start=tuple(s))[-1], atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.05, 2.0), st.floats(-3.0, 3.0), st.integers(5, 200))
def test_arc_rule_is_exact_on_a_circle_for_any_step_count(speed, yaw_rate, n):
    """Constant wheel speeds trace a circle; the arc rule lands on it exactly."""
    T, B = 2.0, 0.55
    dr = (speed + yaw_rate * B / 2) * T / n
    dl = (speed - yaw_rate * B / 2) * T / n
    end = odometry.integrate(np.full(n, dr), np.full(n, dl), B, "arc")[-1]
    th = yaw_rate * T
    exact = np.array([speed * T * np.sinc(th / (2 * np.pi)) * np.cos(th / 2),
                      speed * T * np.sinc(th / (2 * np.pi)) * np.sin(th / 2), th])
    np.testing.assert_allclose(end, exact, atol=1e-9)


def test_unknown_method_is_rejected():
    with pytest.raises(ValueError, match="method"):
        odometry.integrate([0.1], [0.1], 0.5, method="rk4")
    with pytest.raises(ValueError, match="speed"):
        odometry.constant_motion_error(-1.0, 0.7, 0.01)
    with pytest.raises(ValueError, match="cycle_time"):
        odometry.constant_motion_error(0.3, 0.7, float("nan"))


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_body_displacement_is_the_last_pose_of_integrate_body(seed):
    dx, dy, dth = np.random.default_rng(seed).uniform(-0.02, 0.02, (3, 2, 50))
    np.testing.assert_allclose(odometry.body_displacement(dx, dy, dth),
                               odometry.integrate_body(dx, dy, dth)[..., -1, :], atol=1e-12)
