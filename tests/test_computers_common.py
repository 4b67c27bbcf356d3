"""Common checks of every robot's computer: it drives a line and a turn to within a stated tolerance.

Each robot class (the physical one and its ideal twin) is driven through the one
drive loop by its own computer; both must end a segment where their odometry says
the segment is done, and the truth must follow within the tolerance stated here.
The quadruped's segments are timed walks: it and its twin walk them by one computer too.
"""
import numpy as np
import pytest

from odolab import tracks
from odolab.drive import drive
from odolab.kinematics.geometry import NOMINAL_LEGS
from odolab.physics.world import World
from odolab.robots.carlike import CarLikeRobot, Steering
from odolab.robots.diffdrive import DiffDriveRobot
from odolab.robots.ideal import IdealCar, IdealDiffDrive, IdealQuadruped, IdealWorld
from odolab.robots.quadruped import Quadruped
from odolab.sensors import JOINT_PERIOD, Gyro

LINE = (tracks.Segment("straight", 1.0, 0.3), tracks.SETTLE)
SPIN = (tracks.Segment("turn", np.pi / 2, 0.5), tracks.SETTLE)
ARC = (tracks.Segment("straight", np.pi / 2, 0.3, 1.0), tracks.SETTLE)      # a quarter circle, ρ = 1 m

ROBOTS = {
    # class, world, options, the turn it can make, tolerance on the line (m) and on the turn (rad)
    "diffdrive": (DiffDriveRobot, lambda: World(dt=0.005), {"increments_per_rev": 20480}, SPIN, 0.002, 0.003),
    "ideal diffdrive": (IdealDiffDrive, IdealWorld, {"increments_per_rev": 20480}, SPIN, 0.001, 0.001),
    # The car brakes on its approach to the end, through a DC motor: it stops within a few cm past
    # it; its steering is open loop, so the turn is as good as the servo map (exact in the twin),
    # less what the car covers while the servo slews to the arc's angle as it pulls away (0.5°).
    "car": (CarLikeRobot, lambda: World(dt=0.01), {"increments_per_rev": 1200}, ARC, 0.03, 0.02),
    "ideal car": (IdealCar, IdealWorld, {"increments_per_rev": 1200}, ARC, 0.03, 0.012),
}


def _drive(kind):
    robot, make_world, options, turn, *_ = ROBOTS[kind]
    world = make_world()
    robots = [robot(world, position=(0.0, 5.0 * i)) for i in range(2)]
    if robot in (CarLikeRobot, IdealCar):
        options = dict(options, steering_belief=Steering(), gyro=Gyro(world.rng))
    return drive(robots, [LINE, turn], **options)


@pytest.mark.parametrize("kind", list(ROBOTS))
def test_each_computer_drives_a_line_and_a_turn_within_its_tolerance(kind):
    line, turn = _drive(kind)
    *_, line_tol, turn_tol = ROBOTS[kind]
    odometric, true = np.hypot(*line.odometry[-1, :2]), np.hypot(*(line.pose[-1, :2] - line.pose[0, :2]))
    assert 1.0 <= odometric < 1.0 + line_tol                   # it stops once its odometry says 1 m
    assert abs(true - odometric) < 0.002                        # nominal = true geometry: no drift
    assert abs(turn.pose[-1, 2] - turn.pose[0, 2] - np.pi / 2) < turn_tol


@pytest.mark.parametrize("kind", list(ROBOTS))
def test_each_computer_logs_counts_odometry_and_truth_every_cycle(kind):
    line, _ = _drive(kind)
    n = len(line.time)
    assert line.counts.shape == (n, 2) and line.odometry.shape == (n, 3) and line.pose.shape == (n, 3)
    assert np.all(np.diff(line.time) > 0)
    assert (line.gyro is not None) == kind.endswith("car")


def test_physics_and_ideal_twin_share_the_computer():
    assert DiffDriveRobot.Computer is IdealDiffDrive.Computer
    assert CarLikeRobot.Computer is IdealCar.Computer


# -- the quadruped: a timed walk through the same loop, by the same computer as its twin -----------

WALK_AHEAD = (tracks.Segment("walk", 2.0, twist=(0.2, 0.0, 0.0)), tracks.Segment("walk", 1.0))
"""Two seconds of a 0.2 m/s trot forward, then a second standing still."""
QUADRUPEDS = {"quadruped": (Quadruped, lambda: World(dt=0.004)), "ideal quadruped": (IdealQuadruped,
                                                                                      lambda: IdealWorld(0.004))}


def _walk(kind):
    robot, make_world = QUADRUPEDS[kind]
    world = make_world()
    robots = [robot(world, position=(20.0 * i, 0.0)) for i in range(2)]
    return drive(robots, [WALK_AHEAD, (tracks.Segment("walk", 0.5, twist=(0.0, 0.0, 0.5)),)])


@pytest.mark.parametrize("kind", list(QUADRUPEDS))
def test_each_quadruped_walks_its_timed_program_and_logs_every_sensor_period(kind):
    ahead, turn = _walk(kind)
    n = len(ahead.time)
    assert n == round(3.0 / JOINT_PERIOD) + 1 and np.allclose(np.diff(ahead.time), JOINT_PERIOD)
    assert ahead.angles.shape == (n, 4, 3) and ahead.pose.shape == ahead.command.shape == (n, 3)
    switch = np.flatnonzero(ahead.command[:, 0] == 0.0)[0]          # the walk's end: its first cycle at 2 s
    assert ahead.time[switch] == pytest.approx(2.0) and np.all(ahead.command[:switch] == (0.2, 0.0, 0.0))
    assert np.all(turn.command[int(np.ceil(0.5 / JOINT_PERIOD)):] == 0.0)   # a program that ends stands still
    moved = ahead.pose[-1] - ahead.pose[0]
    assert 0.25 < moved[0] < 0.45 and abs(moved[1]) < 0.03          # 2 s at 0.2 m/s, less the ramps
    assert turn.pose[-1, 2] - turn.pose[0, 2] > 0.05                # the turn turned left


def test_the_quadruped_and_its_twin_share_the_computer_and_the_engines_angles():
    assert Quadruped.Computer is IdealQuadruped.Computer
    twin, physics = _walk("ideal quadruped")[0], _walk("quadruped")[0]
    # the twin's joints are the engine's set points; the robot's lag behind them, read with noise
    # (0.105 rad at most here: the servo lag is solved exactly; the Euler step it replaced moved 10 % further)
    assert np.abs(physics.angles - twin.angles).max() < 0.15
    assert np.abs(physics.angles - twin.angles).mean() > 1e-4


def test_the_twins_trunk_moves_as_its_support_paws_say():
    """The twin's own path, stepped every 4 ms, is MBO's triangle model (§4's rules) on its joints,
    which MBO evaluates every 8 ms sample (and so loses a little more where the support pair
    changes): the two agree within 2 % of the way walked.
    """
    from odolab.calibration import mbo
    legs = NOMINAL_LEGS.perturbed(lower=0.08)
    world = IdealWorld(0.004)
    (log,) = drive([IdealQuadruped(world, legs=legs)], [WALK_AHEAD])
    path = mbo.path(legs, log.angles)
    walked = np.hypot(*log.pose[-1, :2])
    assert walked > 0.25 and np.hypot(*(log.pose[-1, :2] - path[-1, :2])) < 0.02 * walked
    longer = drive([IdealQuadruped(IdealWorld(0.004), legs=NOMINAL_LEGS.perturbed(lower=0.16))], [WALK_AHEAD])[0]
    assert longer.pose[-1, 0] > 1.01 * log.pose[-1, 0]             # the same angles, longer strides


def test_a_new_twin_needs_no_edit_of_the_ideal_world():
    """The ideal world steps every kind of twin added to it, by the twin's own ``step_all``."""
    class Mover:
        def __init__(self, world):
            self.world, self.moves = world, 0
            world.add(self)

        @staticmethod
        def constants(robots):
            return {"robots": robots}

        @staticmethod
        def step_all(world, constants, dt):
            for robot in constants["robots"]:
                robot.moves += 1

    world = IdealWorld(0.01)
    movers = [Mover(world), Mover(world)]
    IdealDiffDrive(world)
    world.step(3)
    assert [m.moves for m in movers] == [3, 3]


def test_a_walk_segment_and_a_quadrupeds_computer_refuse_what_they_cannot_do():
    with pytest.raises(ValueError, match="twist must be"):
        tracks.Segment("walk", 1.0, twist=(0.1, 0.0))
    with pytest.raises(ValueError, match="amount must be in"):
        tracks.Segment("walk", -1.0)
    world = World(dt=0.004)
    robots = [Quadruped(world), Quadruped(world, position=(20.0, 0.0))]
    with pytest.raises(ValueError, match="every quadruped of its world"):
        drive(robots[1:], [WALK_AHEAD])
    with pytest.raises(ValueError, match="command vx must be in"):
        drive(robots, [(tracks.Segment("walk", 1.0, twist=(2.0, 0.0, 0.0)),), WALK_AHEAD])


def test_the_progress_bar_counts_to_the_programs_duration_and_a_stuck_run_raises(capsys):
    """The bar counted to half the time limit (it vanished at 40 %); a robot that cannot finish its
    program (motors too weak to turn the wheels) is stopped at the limit, with the reason.
    """
    world = IdealWorld()
    drive([IdealDiffDrive(world)], [LINE], increments_per_rev=20480, progress=True)   # 1 m at 0.3 m/s, 1 s still
    assert "0/5 [" in capsys.readouterr().err
    from odolab.robots.diffdrive import DiffDriveBuild
    world = World(dt=0.01)
    stuck = DiffDriveRobot(world, build=DiffDriveBuild(motor_torque=1e-4))
    with pytest.raises(RuntimeError, match="did not finish within 39 s"):
        drive([stuck], [LINE], increments_per_rev=20480)
