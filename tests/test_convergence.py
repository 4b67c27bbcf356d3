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
from odolab.experiments.walks import walk_shift
from odolab.kinematics.geometry import DiffDriveGeometry
from odolab.physics.world import World, refined

BOUNDS = {"E": 1e-4, "wheel_base_mm": 0.05, "walks_rms_mm": 5.0, "walks_heading_rms_deg": 1.0}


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


def test_the_quadrupeds_walks_are_converged():
    """The walks' true ends move little when the step is halved and the sweeps multiplied by 8.

    Seed 0, RMS of the position change and of the heading change over the protocol's walks:
    7.4 mm and 1.23° when each half-cycle had 62 or 63 steps and the servos took Euler steps,
    3.8 mm and 0.49° now.  The floor's bumps last a bump period, not a step (drawn every step, a
    finer step met other bumps and MBO/direct moved by 0.29).

    MBO/direct itself is not bounded here (#20 item 2): on the same walks its search lands in
    one of many optima of near-equal fitness (0.29–0.41 over search seeds 0–5 at 60
    generations), and with MBO's legs held a few millimetres of walk move it by 0.03–0.08,
    because it is a median of ratios of errors of a few centimetres.  ``odolab bench`` reports
    its shift beside its bound.
    """
    def figures():
        return quad.protocol_walks()
    default = figures()
    with refined(step=0.5, sweeps=8):
        fine = figures()
    shift = walk_shift(default[0] + default[1], fine[0] + fine[1])
    assert shift["rms_mm"] <= BOUNDS["walks_rms_mm"] and shift["heading_rms_deg"] <= BOUNDS["walks_heading_rms_deg"]
