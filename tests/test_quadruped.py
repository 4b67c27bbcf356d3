"""The quadruped lab: leg kinematics, support legs, MBO, direct calibration, physics."""
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import least_squares

from odolab import cli
from odolab.calibration import direct, mbo
from odolab.experiments import quadruped as qx
from odolab.experiments import walks as wk
from odolab.kinematics.geometry import NOMINAL_LEGS, LegGeometry
from odolab.kinematics.legs import PAIRS, forward_kinematics, joint_angles, leg_frame_paw, paw_positions, support_pair
from odolab.physics.world import World
from odolab.robots.gait import Engine, Gait, check_command
from odolab.robots.quadruped import Quadruped
from odolab.tracks import PAUSE, WALK

L1, L3 = NOMINAL_LEGS.upper[0], NOMINAL_LEGS.width[0]
L2F = NOMINAL_LEGS.lower[0]


# -- forward kinematics against hand-worked cases -------------------------------------

def test_straight_leg_hangs_below_its_rotator():
    paws = paw_positions(NOMINAL_LEGS, np.zeros((4, 3)))
    hip = np.array(NOMINAL_LEGS.hip_fore)
    assert np.allclose(paws[0], hip + [L3, 0, -(L1 + L2F)])
    assert np.allclose(paws[1], hip * [1, -1, 1] + [L3, 0, -(L1 + L2F)])   # right leg mirrored


@pytest.mark.parametrize("q, expected", [
    ((np.pi / 2, 0, 0), (L1 + L2F, 0, L3)),             # rotator: leg swung forward, horizontal
    ((0, np.pi / 2, 0), (L3, L1 + L2F, 0)),             # abductor: leg swung outward
    ((0, 0, np.pi / 2), (L3 + L2F, 0, -L1)),            # knee: lower leg forward
    ((-np.pi / 2, 0, np.pi / 2), (-L1, 0, -(L3 + L2F))),  # thigh back, shank hangs down
])
def test_single_joint_rotations(q, expected):
    assert np.allclose(leg_frame_paw(*q, L1, L3, L2F), expected, atol=1e-12)


def test_zero_corrections_add_to_the_readings():
    rng = np.random.default_rng(1)
    q = rng.uniform(-0.5, 0.5, (7, 4, 3))
    zero = (0.05, -0.02, 0.08)
    shifted = LegGeometry(zero=zero)
    assert np.allclose(paw_positions(shifted, q), paw_positions(NOMINAL_LEGS, q + zero))


@settings(max_examples=30, deadline=None)
@given(st.floats(-0.04, 0.04), st.floats(-0.02, 0.02), st.floats(-0.125, -0.09))
def test_inverse_kinematics_inverts_forward(dx, dy, z):
    target = np.array([[0.07 + dx, 0.075 + dy, z], [0.07 - dx, -0.075 + dy, z],
                       [-0.06 + dx, 0.075 - dy, z], [-0.06 - dx, -0.075 - dy, z]])
    q = joint_angles(NOMINAL_LEGS, target)
    assert np.allclose(paw_positions(NOMINAL_LEGS, q), target, atol=1e-12)


def test_population_of_models_equals_one_by_one():
    rng = np.random.default_rng(2)
    rows = NOMINAL_LEGS.to_vector() + rng.normal(0, 0.003, (5, 15))
    q = rng.uniform(-0.4, 0.4, (9, 4, 3))
    together = paw_positions(rows, q)
    for r, row in enumerate(rows):
        assert np.allclose(together[r], paw_positions(LegGeometry.from_vector(row), q))


# -- support legs --------------------------------------------------------------------------

def _stance(lower_pair, drop=0.01):
    paws = np.array([[0.07, 0.075, -0.115], [0.07, -0.075, -0.115],
                     [-0.06, 0.075, -0.115], [-0.06, -0.075, -0.115]])
    paws[list(PAIRS[lower_pair]), 2] -= drop
    return paws


def test_support_pair_is_the_lower_diagonal():
    assert support_pair(_stance(0)) == 0
    assert support_pair(_stance(1)) == 1
    # FL alone reaching lowest does not make (FL, HR) the support while HR is still up
    paws = _stance(1)
    paws[0, 2] -= 0.012
    assert support_pair(paws) == 1
    paws[3, 2] -= 0.009                                # HR comes down too: FL is below the plane
    assert support_pair(paws) == 0


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-0.13, -0.09), min_size=4, max_size=4))
def test_plane_rule_is_the_pair_sum_rule_on_a_parallelogram(z):
    paws = _stance(0, drop=0.0)
    paws[:, 2] = z
    expected = 0 if z[0] + z[3] < z[1] + z[2] else 1
    if abs((z[0] + z[3]) - (z[1] + z[2])) > 1e-9:
        assert support_pair(paws) == expected


# -- MBO odometry on synthetic planted paws ---------------------------------------------

def _planted_walk(motion, samples=30):
    """Joint angles of a body moving by ``motion`` (dx, dy, dθ per sample) over planted paws.

    The (FL, HR) pair is planted, the other pair held 2 cm up.
    """
    world_paws = _stance(0)
    angles = []
    x = y = th = 0.0
    for _ in range(samples + 1):
        c, s = np.cos(th), np.sin(th)
        rel = world_paws[:, :2] - [x, y]
        body = np.column_stack([c * rel[:, 0] + s * rel[:, 1], -s * rel[:, 0] + c * rel[:, 1], world_paws[:, 2]])
        angles.append(joint_angles(NOMINAL_LEGS, body))
        x += c * motion[0] - s * motion[1]
        y += s * motion[0] + c * motion[1]
        th += motion[2]
    return np.array(angles)


def test_mbo_recovers_a_straight_move_over_planted_paws():
    s = mbo.displacement(NOMINAL_LEGS, _planted_walk((0.001, 0.0005, 0.0)))
    assert np.allclose(s, [0.030, 0.015, 0.0], atol=1e-9)


def test_mbo_recovers_a_turn_over_planted_paws():
    s = mbo.displacement(NOMINAL_LEGS, _planted_walk((0.0, 0.0, 0.003)))
    assert s[2] == pytest.approx(0.09, abs=1e-9)
    # the paper's translation is the support paws' midpoint's, 5 mm off the centre here
    assert np.hypot(s[0], s[1]) < 0.005 * 0.09 * 1.01


def test_no_increment_when_the_support_pair_changes():
    angles = _planted_walk((0.001, 0.0, 0.0), samples=2)
    swapped = joint_angles(NOMINAL_LEGS, _stance(1))
    dx, dy, dth, _, same = mbo.increments(NOMINAL_LEGS, np.concatenate([angles, swapped[None]]))
    assert list(same) == [True, True, False]
    assert dx[-1] == dy[-1] == dth[-1] == 0.0


def test_rigidity_is_zero_for_the_right_model_and_grows_for_a_wrong_one():
    angles = _planted_walk((0.002, 0.0, 0.002))
    _, _, _, stretch, same = mbo.increments(NOMINAL_LEGS, angles)
    assert mbo.rigidity(stretch, same) < 1e-12
    wrong = NOMINAL_LEGS.perturbed(lower=0.1)
    _, _, _, stretch, same = mbo.increments(wrong, angles)
    assert mbo.rigidity(stretch, same) > 1e-4


def test_paper_metric_reproduces_table2_columns():
    ratios_ok = 0
    for _, measured, gt04, found, rate, proportion in mbo.PAPER_TABLE2:
        err = mbo.combined_error(measured, found)
        scale = np.linalg.norm(np.multiply(measured, mbo.WEIGHTS))
        digits = 3 if rate < 0.01 else 2
        assert round(err / scale, digits) == pytest.approx(rate, abs=0.0011)
        ratios_ok += abs(err / mbo.combined_error(measured, gt04) - proportion) <= 0.015
    assert ratios_ok == len(mbo.PAPER_TABLE2) - 1      # row 10 prints 0.76 for 0.70


# -- direct calibration ---------------------------------------------------------------------

@settings(max_examples=20, deadline=None)
@given(st.floats(0.8, 1.2), st.floats(-0.3, 0.3), st.floats(0.8, 1.2))
def test_direct_map_recovers_a_known_speed_map(gain_x, curve_x, gain_w):
    true = direct.DirectMap((np.polynomial.Polynomial([0.0, gain_x, curve_x]),
                             np.polynomial.Polynomial([0.0, 1.05]),
                             np.polynomial.Polynomial([0.0, gain_w, 0.1])))
    commands = [(0.2, 0, 0), (0.3, 0, 0), (-0.25, 0, 0), (0, 0.2, 0), (0, 0, 2.3), (0, 0, 3.1)]
    ramp = np.linspace(0, 1, 100)[:, None]
    speeds = [np.vstack([ramp * c, np.tile(c, (400, 1))]) for c in commands]   # ramped, then steady
    measured = [direct.path(true, s, 0.008)[-1] for s in speeds]
    # straight walks only move along their axis; the heading stays 0 except in turns
    measured = [np.where(np.asarray(c) != 0, m, 0.0) if c[2] == 0 else [0, 0, m[2]]
                for c, m in zip(commands, measured, strict=True)]
    fitted = direct.fit(speeds, 0.008, measured)
    probe = np.array([[0.25, 0.1, 1.0], [-0.1, -0.2, 2.0]])
    assert np.allclose(fitted.speed(probe), true.speed(probe), atol=1e-9)


def test_direct_map_reports_no_motion_on_an_axis_not_commanded():
    """The paper's GT04 outputs exactly zero on an uncommanded axis: the maps pass through the origin,
    even when the training walks drift (here 4 mm/s sideways and 0.6 °/s of turn on every walk).
    """
    commands = [(0.2, 0, 0), (0.3, 0, 0), (-0.25, 0, 0), (0, 0.2, 0), (0, 0, 2.3), (0, 0, 3.1)]
    speeds = [np.tile(c, (500, 1)) for c in commands]
    drift = np.array([0.0, 0.004, np.radians(0.6)]) * 4.0
    measured = [np.asarray(c) * 4.0 * 1.05 + drift for c in commands]
    fitted = direct.fit(speeds, 0.008, measured)
    assert np.all(fitted.speed(np.array([0.3, 0.0, 0.0]))[1:] == 0.0)
    assert np.all(fitted.speed(np.zeros(3)) == 0.0)


def test_direct_map_needs_distinct_speeds():
    with pytest.raises(ValueError, match="distinct"):
        direct.fit([np.tile([0.2, 0, 0], (10, 1))] * 3, 0.008, np.zeros((3, 3)))


# -- the walking engine --------------------------------------------------------------------

def test_engine_takes_a_new_command_at_the_next_half_cycle_and_ramps():
    gait = Gait()
    engine = Engine(1, gait)
    engine.set_command(0, (0.3, 0.0, 0.0))
    engine.step(0.004)
    first = engine.speed[0, 0]
    assert first == pytest.approx(gait.acceleration[0] * gait.half_period)
    for _ in range(10):                                  # 40 ms: still inside the half-cycle
        engine.step(0.004)
    assert engine.speed[0, 0] == first
    for _ in range(3 * round(gait.half_period / 0.004) - 10):   # to 0.772 s: three more half-cycles
        engine.step(0.004)
    assert engine.speed[0, 0] == pytest.approx(min(0.3, 4 * first))


def test_every_half_cycle_has_the_same_number_of_steps():
    """A half-cycle is a whole number of the computer's frames; at 0.25 s (62.5 steps of 4 ms) the
    half-cycles alternated 62 and 63 steps, and a straight trot yawed.
    """
    with pytest.raises(ValueError, match="half_period must be a whole number of 0.008 s frames, got 0.25"):
        Gait(half_period=0.25)
    for dt in (0.004, 0.002, 0.008 / 3):
        engine = Engine(1)
        engine.set_command(0, (0.2, 0.0, 0.0))
        pairs = [int(engine.stance_pair[0]) for _ in range(int(round(8 * engine.gait.half_period / dt)))
                 if engine.step(dt) is not None]
        swaps = np.flatnonzero(np.diff(pairs)) + 1
        assert len(swaps) >= 6 and set(np.diff(swaps)) == {round(engine.gait.half_period / dt)}


def test_a_servo_moves_a_joint_as_far_in_one_step_as_in_four():
    """The servo's lag is solved exactly over a step (it was a forward-Euler step)."""
    from scipy.integrate import solve_ivp

    from odolab.physics.paws import servo_rate
    gain, rate = 50.0, 7.0
    errors = np.array([-1.0, -0.2, -0.01, 0.0, 0.005, 0.14, 0.5, 2.0])      # rad: below and above rate/gain
    one = errors - servo_rate(errors, gain, rate, 0.004) * 0.004
    four = errors.copy()
    for _ in range(4):
        four = four - servo_rate(four, gain, rate, 0.001) * 0.001
    assert np.abs(one - four).max() < 1e-12
    ode = solve_ivp(lambda t, e: -np.clip(gain * e, -rate, rate), (0.0, 0.004), errors, rtol=1e-11, atol=1e-13)
    assert np.abs(one - ode.y[:, -1]).max() < 1e-9


def test_a_joint_at_rest_keeps_its_gearbox_play_where_it_last_pushed_it():
    """A settling servo crawls at rates whose sign its last bits decide (exp differs in the last bit
    from one CPU to the next); the play's side must not flicker with it.
    """
    from odolab.sensors import JointSensors
    world = World(dt=0.004)
    robot = Quadruped(world, backlash=0.01)
    computer = Quadruped.Computer([robot], sensors=JointSensors(world.rng, 0.0, 0.0))
    computer.command(np.array([PAUSE]), *[None] * 5, np.zeros((1, 3)))   # standing: the engine's frame
    joints = robot.joints
    joints.q_dot[:] = 1.0
    pushed = computer.sample()["angles"]
    joints.q_dot[:] = -1e-15                                         # at rest, by the last bits
    assert np.array_equal(computer.sample()["angles"], pushed)
    joints.q_dot[:] = -1.0
    assert np.allclose(pushed - computer.sample()["angles"], 0.01)   # pushed back: the whole play


def test_a_straight_trot_does_not_yaw_with_the_step():
    """With the data sheet's legs on a grippy, even floor, a 6 s forward trot ends with the same
    heading at a 4 ms and a 2 ms step (0.42° apart when the half-cycles alternated 62 and 63 steps).
    """
    from odolab.physics.world import refined
    setup = wk.WalkSetup(floor=2.0, patch_factor=(1.0, 1.0), roughness=0.0, knee_twist=0.0, wear=(1.0, 1.0),
                         legs=NOMINAL_LEGS)
    heading = [wk.walk([wk.EXPERIMENT1[0]], setup)[0].true[2]]
    with refined(step=0.5, sweeps=1):
        heading.append(wk.walk([wk.EXPERIMENT1[0]], setup)[0].true[2])
    assert abs(np.degrees(heading[0] - heading[1])) < 0.1


@pytest.mark.parametrize("command, match", [
    ((0.5, 0, 0), "command vx"), ((0, 0.3, 0), "command vy"), ((0, 0, 4.0), "command omega"),
    ((0.35, 0.25, 0), "stroke"), ((0.1, 0.0), r"\(vx, vy, omega\)"), ((np.nan, 0, 0), "finite"),
])
def test_bad_walk_commands(command, match):
    with pytest.raises(ValueError, match=match):
        check_command(command)


@pytest.mark.parametrize("kwargs, match", [
    (dict(upper=(-0.01, 0.07)), "upper"), (dict(lower=(0.07,)), "lower"), (dict(zero=(0, 0, 2.0)), "zero"),
])
def test_bad_leg_geometry(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LegGeometry(**kwargs)


def test_bad_floor_and_setup():
    with pytest.raises(ValueError, match="floor must be one of"):
        wk.WalkSetup(floor="ice rink")
    with pytest.raises(ValueError, match="floor_mu"):
        wk.WalkSetup(floor=-0.2)
    with pytest.raises(ValueError, match="wear"):
        Quadruped(World(), wear=0.2)
    with pytest.raises(ValueError, match="dt must divide"):
        wk.WalkSetup(dt=0.003)


def test_cli_rejects_bad_quadruped_input(capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["quadruped", "--floor-mu", "-1"])
    assert exit_.value.code == 2
    assert "--floor-mu: -1: the value must be in (0, 2]" in capsys.readouterr().err   # the library's μ
    with pytest.raises(SystemExit):
        cli.main(["quadruped", "--floor", "ice"])
    assert "invalid choice" in capsys.readouterr().err


# -- physics: the contact model, not a script ------------------------------------------

def _walk_one(mu, command, seconds, legs=NOMINAL_LEGS, servo_force=None):
    """Walk ``command`` for ``seconds`` − 1 s and stand for 1 s, cycle by cycle through the robot's
    own computer, adding up the paws' slip (m) step by step.
    """
    from odolab.robots.quadruped import QuadrupedBuild
    world = World(dt=0.004, mu=mu)
    build = QuadrupedBuild() if servo_force is None else QuadrupedBuild(servo_force=servo_force)
    robot = Quadruped(world, legs=legs, build=build)
    computer = Quadruped.Computer([robot])
    twist = np.array([command], dtype=float)
    angles, slip = [], 0.0
    for k in range(int(seconds / 0.008)):
        kind = np.array([WALK if k < int((seconds - 1.0) / 0.008) else PAUSE])
        computer.command(kind, None, None, None, None, None, twist)
        angles.append(robot.joint_angles)
        world.step(2)
        slip += world.solvers[-1].slip.sum() * 0.008
    angles.append(robot.joint_angles)
    return robot.pose(), np.array(angles), slip


def test_paws_slip_more_on_a_slippery_floor():
    _, _, grip = _walk_one(0.8, (0.2, 0.0, 0.0), 3.0, servo_force=50.0)
    _, _, slippery = _walk_one(0.1, (0.2, 0.0, 0.0), 3.0, servo_force=50.0)
    assert slippery > 2 * grip


def test_mbo_with_the_true_legs_follows_the_robot_on_a_grippy_floor():
    legs = NOMINAL_LEGS.perturbed(lower=0.08)
    pose, angles, _ = _walk_one(0.8, (0.15, 0.0, 0.0), 4.0, legs=legs)
    true_legs = mbo.displacement(legs, angles)
    nominal = mbo.displacement(NOMINAL_LEGS, angles)
    assert abs(true_legs[0] - pose[0]) < 0.03 * pose[0]
    assert abs(true_legs[0] - pose[0]) < 0.5 * abs(nominal[0] - pose[0])


def test_walks_are_deterministic():
    seq = (("short", wk.paper_sequence(((200, 0, 30), 500))),)
    a, b = wk.walk(seq, seed=4), wk.walk(seq, seed=4)
    assert np.array_equal(a[0].angles, b[0].angles) and np.array_equal(a[0].measured, b[0].measured)
    c = wk.walk(seq, seed=5)
    assert not np.array_equal(a[0].angles, c[0].angles)


# -- MBO calibration recovers an injected leg error's effect --------------------------------

CLEAN_LEGS = NOMINAL_LEGS.perturbed(lower=0.1, zero=(0.04, 0.0, -0.05))
"""The clean lab's true legs: long lower legs, two zeros off."""


@pytest.fixture(scope="module")
def clean_lab():
    """Training and test walks with long lower legs, exact camera, uniform floor, no wear."""
    setup = wk.WalkSetup(legs=CLEAN_LEGS, wear=(1.0, 1.0),
                         patches=0, roughness=0.0, camera_xy=0.0, camera_theta=0.0)
    logs = wk.walk(wk.TRAINING + wk.EXPERIMENT2[:3], setup, seed=3)
    return logs[:12], logs[12:]


def test_mbo_calibration_recovers_an_injected_leg_error(clean_lab):
    training, tests = clean_lab
    fit = mbo.calibrate([t.angles for t in training], [t.measured for t in training], seed=1,
                        maxiter=25, popsize=5)
    assert fit.fitness < 0.2 * fit.nominal_fitness
    recoverable = 0
    for log in tests:
        ref = mbo.to_paper_units(log.true)
        before, after, true = (mbo.combined_error(ref, mbo.to_paper_units(mbo.displacement(legs, log.angles)))
                               for legs in (NOMINAL_LEGS, fit.legs, CLEAN_LEGS))
        if true < 0.5 * before:               # the legs' error is what the nominal model misses here
            recoverable += 1
            assert after < 0.5 * before
    assert recoverable >= 2   # Ψ1, Ψ2; in Ψ3's turns the paws scrub: the true legs miss 85–95, the nominal 55–59


def test_cli_quadruped_json_has_the_documented_keys(capsys):
    assert cli.main(["quadruped", "--generations", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["training_samples"]) == 12
    assert len(out["experiment1"]) == 11
    assert [c["name"] for c in out["experiment2"]][:5] == ["Ψ1", "Ψ2", "Ψ3", "Ψ4", "Ψ5"]
    for key in ("mbo_over_direct", "mbo_over_direct_engine", "elapsed_s"):
        assert np.isfinite(out[key]) and out[key] > 0
    case = out["experiment1"][0]
    assert set(case["errors"]["mbo"]) == {"position_mm", "heading_deg", "combined", "rate"}


def test_protocol_on_walks_walked_before_gives_the_same_result():
    walks = qx.protocol_walks(seed=3)
    reused = qx.quadruped_protocol(seed=3, walks=walks, maxiter=2, popsize=2)
    fresh = qx.quadruped_protocol(seed=3, maxiter=2, popsize=2)
    assert reused.training is walks[0] and reused.tests is walks[1]
    assert reused.mbo_over_direct == fresh.mbo_over_direct
    with pytest.raises(ValueError, match="walks"):
        qx.quadruped_protocol(walks=(walks[0],))


def test_joint_sensors_read_the_gearboxs_play_which_the_leg_model_lacks():
    """The simulated robot is richer than MBO's model: each joint sensor reads the motor side of
    a gearbox with play, off by half of it in the direction the joint moves.
    """
    walk = [("forward", (wk.paper_instruction((200, 0, 0), 2000),))]
    exact = wk.WalkSetup(backlash=0.0, joint_noise=0.0, joint_resolution=0.0)
    played = wk.WalkSetup(backlash=0.02, joint_noise=0.0, joint_resolution=0.0)
    (a,), (b,) = wk.walk(walk, exact, seed=1), wk.walk(walk, played, seed=1)
    gap = np.abs(b.angles - a.angles)
    moving = gap > 1e-9
    assert moving.mean() > 0.5 and np.allclose(gap[moving], 0.01)
    with pytest.raises(ValueError, match="backlash must be in"):
        wk.WalkSetup(backlash=0.5)


def test_a_knee_twist_is_a_term_the_triangle_model_cannot_fit():
    """The simulated legs are richer than MBO's 15 parameters: the best triangle model fitted to
    twisted legs' paws (least squares over all 15) is still off; with no twist it fits exactly.
    """
    rng = np.random.default_rng(4)
    q = rng.uniform([-0.4, -0.1, 0.3], [0.4, 0.2, 1.4], (200, 4, 3))
    truth = wk.TRUE_LEGS.to_vector()

    def misfit(twist):
        target = forward_kinematics(truth, q, twist)
        fit = least_squares(lambda p: (forward_kinematics(p, q) - target).ravel(), NOMINAL_LEGS.to_vector(),
                            xtol=1e-12, ftol=1e-12)
        return np.sqrt(np.mean(fit.fun ** 2))

    assert misfit(0.0) < 1e-7
    assert misfit(wk.WalkSetup().knee_twist) > 5e-4              # m: more than half a millimetre per paw
    with pytest.raises(ValueError, match="knee_twist must be in"):
        wk.WalkSetup(knee_twist=1.0)


# -- the ideal twin and the footprints -------------------------------------------------------

def test_the_ideal_twin_walks_the_engines_targets_with_any_legs():
    instructions = wk.paper_sequence(((200, 0, 30), 1500))
    angles = wk.ideal_angles(instructions)
    legs = NOMINAL_LEGS.perturbed(lower=0.08)
    setup = wk.WalkSetup(legs=legs, wear=(1.0, 1.0), patches=0, roughness=0.0, backlash=0.0, knee_twist=0.0,
                         joint_noise=0.0, joint_resolution=1e-9)
    (log,) = wk.walk([("twin", instructions)], setup)
    assert angles.shape == log.angles.shape                          # sampled as the joint sensors are
    twin, physics = mbo.displacement(legs, angles), log.true
    assert np.hypot(*(twin[:2] - physics[:2])) < 0.08 * np.hypot(*physics[:2])   # servo lag and slip only
    assert abs(twin[2] - physics[2]) < 0.1 * abs(physics[2])
    longer = mbo.displacement(NOMINAL_LEGS.perturbed(lower=0.16), angles)
    assert np.hypot(*longer[:2]) > np.hypot(*twin[:2]) * 1.02            # the same angles, longer strides


def test_footprints_alternate_between_the_diagonal_pairs_beside_the_path():
    (log,) = wk.walk([("forward", wk.paper_sequence(((200, 0, 0), 2000)))])
    points, pair = wk.footprints(log)
    assert len(points) >= 8 and set(pair) == {0, 1}
    assert np.all(pair[0::2] == pair[1::2]) and np.all(pair[2::2] != pair[:-2:2])   # two paws, then the others
    assert np.all(np.abs(np.abs(points[:, 1]) - 0.08) < 0.02)         # beside the trunk, not under it
    assert np.all(np.diff(points[0::2, 0][pair[0::2] == 0]) > 0)      # moving forward
