"""The published figures do not move when the contact solvers sweep 8× and the step is halved.

The bounds are ``odolab bench``'s (``CONVERGENCE_BOUNDS``); the bench reports the same shifts
for the notebooks' full protocols.  On the rigid tyre rows of 94a31f2 the exact method's E_b moved
by 8e-4 (one sweep against eight, the floor's bumps on); with soft rows and one sweep, 1.5e-4.
"""
import pytest

from odolab.errors import DiffDriveErrors
from odolab.experiments import quadruped as quad
from odolab.experiments.diffdrive import line_spin_protocol
from odolab.experiments.track import track_protocol
from odolab.kinematics.geometry import DiffDriveGeometry
from odolab.physics.world import World, refined

BOUNDS = {"E": 1e-4, "wheel_base_mm": 0.05, "mbo_over_direct": 0.05}


def _shift(figures):
    default = figures()
    with refined(step=0.5, sweeps=8):
        fine = figures()
    return {name: abs(fine[name] - default[name]) for name in default}


def test_refined_worlds_step_finer_and_sweep_more():
    with refined(step=0.5, sweeps=8):
        world = World(dt=0.01)
    assert (world.dt, world.sweeps) == (0.005, 8)
    assert (World(dt=0.01).dt, World(dt=0.01).sweeps) == (0.01, 1)
    with pytest.raises(ValueError, match="sweeps"):
        with refined(sweeps=0):
            pass


@pytest.mark.parametrize("E_b, E_d, straight, bound", [(1.0351, 1.0426, 1.5, BOUNDS["E"]), (0.98, 1.01, 2.0, 2e-4),
                                                       (1.02, 1.03, 3.0, 2e-4)])
def test_the_track_calibrations_are_converged(E_b, E_d, straight, bound):
    """Noiseless laps (with noise a finer solver redraws when a lap ends each segment: another seed);
    the bench's figures (the paper's errors and track) within its bound, other tracks within 2e-4
    (the paper's E_b moves 1.1e-4 on S = 4ρ).
    """
    def figures():
        r = track_protocol(E_b, E_d, straight=straight, runs=1, noise="none")
        return {"exact_E_b": r.calibrations["exact"].E_b, "paper_E_b": r.calibrations["paper"].E_b,
                "paper_E_d": r.calibrations["paper"].E_d}
    shifts = _shift(figures)
    assert max(shifts.values()) <= bound, shifts


def test_the_spins_wheel_base_is_converged():
    def figures():
        geometry = line_spin_protocol(DiffDriveErrors(0.01, 0.01, -0.0084).apply(DiffDriveGeometry())).calibrated
        return {"wheel_base_mm": geometry.wheel_base * 1000}
    assert _shift(figures)["wheel_base_mm"] <= BOUNDS["wheel_base_mm"]


def test_the_quadrupeds_headline_is_converged():
    """The floor's bumps last a bump period, not a step: drawn every step, a finer step met other
    bumps and MBO/direct moved by 0.29 (0.287 -> 0.580).

    Not yet converged at other settings (#20 item 2): this search (15 generations, popsize 6)
    moves 0.041; popsize 8 moves 0.20, 60 generations 0.095, 200 generations 0.11. Two causes,
    measured on seed 0: the walks move 5.2 mm RMS (27 mm at most, 1.2° RMS) when the step is
    halved, the sweeps hardly matter, and with MBO's legs held that alone moves the ratio 0.046;
    and the search lands in one of many optima of near-equal fitness, whose ratios span
    0.29-0.41 over search seeds 0-5 on the same walks.
    """
    def figures():
        return {"mbo_over_direct": quad.quadruped_protocol(maxiter=15, popsize=6).mbo_over_direct}
    assert _shift(figures)["mbo_over_direct"] <= BOUNDS["mbo_over_direct"]
