"""Common checks of every robot's computer: it drives a line and a turn to within a stated tolerance.

Each robot class (the physical one and its ideal twin) is driven through the one
drive loop by its own computer; both must end a segment where their odometry says
the segment is done, and the truth must follow within the tolerance stated here.
"""
import numpy as np
import pytest

from odolab import tracks
from odolab.drive import drive
from odolab.physics.world import World
from odolab.robots.carlike import CarLikeRobot, Steering
from odolab.robots.diffdrive import DiffDriveRobot
from odolab.robots.ideal import IdealCar, IdealDiffDrive, IdealWorld
from odolab.sensors import Gyro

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
