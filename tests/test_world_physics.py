"""The world and the robot are physical: kinematic when they can be, slipping when they must."""
import numpy as np
import pytest

from odolab import tracks
from odolab.drive import drive
from odolab.errors import DiffDriveErrors
from odolab.kinematics.geometry import DiffDriveGeometry
from odolab.physics.contacts import static_loads
from odolab.physics.world import FloorPatch, World
from odolab.robots.carlike import CarLikeRobot
from odolab.robots.diffdrive import DiffDriveRobot
from odolab.sensors import INCREMENTS_PER_REV_TWINCAT


def _drive(world, program, true=None):
    robot = DiffDriveRobot(world, true=true)
    (log,) = drive([robot], [program], increments_per_rev=INCREMENTS_PER_REV_TWINCAT)
    return robot, log


def test_low_speed_on_grippy_floor_matches_the_kinematic_model():
    """At 0.05 m/s on μ = 0.8 the pen line agrees with ideal kinematics to microns."""
    true = DiffDriveErrors(right_wheel_diameter=0.004).apply(DiffDriveGeometry())
    world = World(dt=0.01, mu=0.8)
    robot, log = _drive(world, tracks.square(1.0, "ccw", 0.05, 0.2), true)
    # ideal kinematics: integrate the true wheel rotations with the true geometry
    phi = robot.wheel_angles()
    assert phi.shape == (2,)
    wheel_travel = np.array([true.right_wheel_diameter, true.left_wheel_diameter]) / 2
    # compare the whole path with the kinematic model fed by the log's encoder counts
    counts = np.diff(log.counts, axis=0)
    from odolab.kinematics.odometry import integrate
    ideal = integrate(counts[:, 0] * np.pi * 2 * wheel_travel[0] / INCREMENTS_PER_REV_TWINCAT,
                      counts[:, 1] * np.pi * 2 * wheel_travel[1] / INCREMENTS_PER_REV_TWINCAT,
                      true.wheel_base, method="arc")
    truth = log.pose[1:] - log.pose[0]
    gap = np.hypot(*(ideal[1:, :2] - truth[:, :2]).T)
    assert gap.max() < 0.5e-3          # under half a millimetre over a 4 m path
    assert abs(ideal[-1, 2] - truth[-1, 2]) < 1e-3


def test_fast_on_slippery_patch_wheels_slip():
    """The same line command, fast over μ = 0.05, makes encoders and truth part."""
    program_slow, program_fast = tracks.line(2.0, 0.05), tracks.line(2.0, 1.5)
    grippy = World(dt=0.01, mu=0.8)
    _, slow = _drive(grippy, program_slow)
    icy = World(dt=0.01, mu=0.8, patches=[FloorPatch(-1.0, -1.0, 5.0, 1.0, mu=0.05)])
    _, fast = _drive(icy, program_fast)

    def parted(log):
        true = np.hypot(*(log.pose[-1, :2] - log.pose[0, :2]))
        return np.hypot(*log.odometry[-1, :2]) - true

    assert abs(parted(slow)) < 1e-4                 # 0.1 mm over 2 m: no slip
    assert parted(fast) > 0.1                       # wheels spun: > 10 cm of phantom travel


def test_slip_needs_both_speed_and_a_slippery_floor():
    """Fast on a grippy floor does not slip: slip comes from μ·N, not from speed alone."""
    _, log = _drive(World(dt=0.01, mu=0.8), tracks.line(2.0, 1.5))
    true = np.hypot(*(log.pose[-1, :2] - log.pose[0, :2]))
    assert abs(np.hypot(*log.odometry[-1, :2]) - true) < 1e-4


@pytest.mark.parametrize("mu", [0.3, 0.8])
def test_a_sideways_slide_is_braked_by_coulomb_friction(mu):
    """A car thrown sideways slides to rest at the deceleration μ·g: every wheel saturates
    at μ·N (mass splitting sums the four shares), no faster, and the slide ends; the light
    front wheels ride on their kingpins (the loads carry the chassis).
    """
    world = World(dt=0.01, mu=mu)
    car = CarLikeRobot(world)
    for body in (car.chassis, *car.front):
        body.velocity = (0.0, 2.0)
    speeds = []
    for _ in range(150):
        world.step()
        speeds.append(car.chassis.velocity.y)
    coulomb = 2.0 - mu * 9.81 * world.dt * np.arange(1, 21)      # the first 0.2 s, before it yaws
    assert np.allclose(speeds[:20], coulomb, atol=0.005)
    assert abs(car.chassis.velocity.rotated(-car.chassis.angle).y) < 1e-3   # no sideways slide left


def test_same_seed_same_numbers_bit_for_bit():
    def run(seed):
        world = World(dt=0.01, roughness=0.2, seed=seed)
        _, log = _drive(world, tracks.line(0.3, 0.2))
        return log.pose, log.counts
    a, b, c = run(3), run(3), run(4)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert not np.array_equal(a[1], c[1]) or not np.array_equal(a[0], c[0])


def test_static_loads_balance_the_weight():
    loads = static_loads(30.0, [(0.1, -0.275), (0.1, 0.275), (-0.36, 0.0)])
    assert loads.sum() == pytest.approx(30 * 9.81)
    assert loads[0] == pytest.approx(loads[1])
    with pytest.raises(ValueError, match="centre of mass"):
        static_loads(30.0, [(0.1, -0.275), (0.1, 0.275), (0.3, 0.0)])


def test_friction_at_uses_patches_last_wins():
    world = World(mu=0.8, patches=[FloorPatch(0, 0, 2, 2, 0.3), FloorPatch(1, 1, 3, 3, 0.1)])
    mu = world.friction_at([[-1, -1], [0.5, 0.5], [1.5, 1.5], [2.5, 2.5]])
    assert mu.tolist() == [0.8, 0.3, 0.1, 0.1]


@pytest.mark.parametrize("kwargs, name", [
    ({"dt": 0.0}, "dt"), ({"dt": float("nan")}, "dt"), ({"mu": -0.1}, "mu"), ({"mu": 5.0}, "mu"),
    ({"roughness": 0.9}, "roughness"), ({"seed": -1}, "seed"), ({"seed": 1.5}, "seed"),
])
def test_world_rejects_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        World(**kwargs)


@pytest.mark.parametrize("args, name", [
    ((0, 0, 1, 1, 0.0), "mu"), ((0, 0, 1, 1, 3.0), "mu"), ((1, 0, 0, 1, 0.5), "x_min"),
    ((0, 0, float("nan"), 1, 0.5), "x_max"),
])
def test_floor_patch_rejects_bad_input(args, name):
    with pytest.raises(ValueError, match=name):
        FloorPatch(*args)


@pytest.mark.parametrize("kwargs, name", [
    ({"right_wheel_diameter": 0.0}, "right_wheel_diameter"),
    ({"left_wheel_diameter": -0.1}, "left_wheel_diameter"),
    ({"wheel_base": float("nan")}, "wheel_base"),
])
def test_geometry_rejects_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        DiffDriveGeometry(**kwargs)


def test_errors_reject_out_of_range():
    with pytest.raises(ValueError, match="wheel_base"):
        DiffDriveErrors(wheel_base=0.5)


def test_non_systematic_errors_differ_from_run_to_run_with_the_seed():
    """The floor's texture is fixed per seed and met differently by every run: repeated runs scatter."""
    from odolab.experiments import drive_once, run_tests
    icy = [FloorPatch(-1.0, -1.0, 3.0, 1.0, mu=0.05)]
    pens = [np.hypot(*np.ptp(drive_once(tracks.line(1.0, 1.5), patches=icy, seed=s).pose[[0, -1], :2], axis=0))
            for s in range(3)]
    assert np.ptp(pens) > 1e-3
    (line,) = run_tests([("line", 1.0, 0.05)], DiffDriveGeometry(), DiffDriveGeometry(), runs=3, seed=1)
    true = [np.hypot(*(log.pose[-1, :2] - log.pose[0, :2])) for log in line.logs]
    assert np.ptp(true) > 1e-4                               # a tenth of a millimetre between repeats


def test_the_floor_texture_moves_a_car_lap_by_millimetres():
    from dataclasses import replace

    from odolab.experiments.laps import track_runs
    from odolab.experiments.steering import NOISE
    from odolab.kinematics.geometry import CarGeometry
    ends = {}
    for texture in (0.0, 0.005):
        (lap, _) = track_runs(CarGeometry(), runs=1, noise=replace(NOISE["none"], texture=texture), seed=3)
        ends[texture] = lap.log.pose[-1, :2]
    assert np.hypot(*(ends[0.0] - ends[0.005])) > 1e-3


def test_a_texture_free_floor_changes_nothing():
    a, b = World(seed=4), World(seed=4, texture=0.0)
    assert a.texture is None and b.texture is None
    with pytest.raises(ValueError, match="texture must be in"):
        World(texture=0.5)
