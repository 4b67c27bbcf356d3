"""The car's tyres share its loads as a rigid chassis on four compliant tyres must, and its laps turn 360°.

Four rigid sideways rows on one rigid chassis leave internal forces undetermined (the front
tyres squeezed each other at 0.81 μN at rest); with the tyres' cornering stiffness every row is
soft and the forces have one solution.  Each test here failed on the rigid rows.
"""
import numpy as np
import pytest

from odolab import tracks
from odolab.drive import drive
from odolab.experiments.laps import track_runs
from odolab.experiments.steering import DT, SWEEPS, fit_circle, steering_calibration
from odolab.kinematics.geometry import CarGeometry
from odolab.physics.contacts import GRAVITY
from odolab.physics.world import World
from odolab.robots.carlike import CarBuild, CarLikeRobot, Steering, ackermann
from odolab.sensors import INCREMENTS_PER_REV_CAR, Gyro

RADIUS = 0.75


class _Recorder:
    """Every step's contact impulses (N·s) and friction limits (N·s) of a world's wheel solver."""

    def __init__(self, world):
        self.forces, self.limits = [], []
        solver, apply = world.wheels, world.wheels.apply

        def recording_apply(dt):
            apply(dt)
            self.forces.append(solver._warm_contact / dt)
            self.limits.append(solver.last_limit / dt)
        solver.apply = recording_apply


def _circle(speed):
    world = World(dt=0.01)
    car = CarLikeRobot(world)
    record = _Recorder(world)
    log, = drive([car], [tracks.circle(RADIUS, speed, 1.0)], increments_per_rev=INCREMENTS_PER_REV_CAR,
                 steering_belief=Steering(), gyro=Gyro(world.rng, 0.0, 0.0))
    return car, np.array(record.forces), np.array(record.limits), log


def _axle_shares(build=CarBuild(), geometry=CarGeometry()):
    """Each axle's share of the centripetal force: moments about the centre of mass (front, rear)."""
    front_arm = geometry.wheelbase - build.cg_ahead
    return build.cg_ahead / geometry.wheelbase, front_arm / geometry.wheelbase


def test_at_rest_after_a_lap_no_tyre_pushes_sideways():
    world = World(dt=0.01)
    cars = [CarLikeRobot(world, position=(0.0, 6.0 * i), heading=h) for i, h in enumerate((np.pi, 0.0))]
    record = _Recorder(world)
    drive(cars, [tracks.stadium(1.5, RADIUS, d) for d in ("cw", "ccw")],
          increments_per_rev=INCREMENTS_PER_REV_CAR, steering_belief=Steering(),
          gyro=Gyro(world.rng, 0.0, 0.0))
    sideways = np.abs(record.forces[-1][:, 1]) / record.limits[-1]
    assert sideways.max() < 0.02, sideways


def test_in_a_steady_curve_each_axle_carries_its_share():
    """The sideways (chassis-frame) part of the centripetal force on a centre of mass on the chassis's
    axis is m·ω²·R, R the rear axle's radius, whatever the car's slip (ω²R = v²/R at the rear axle).
    """
    car, forces, _, log = _circle(1.0)
    mid = forces[len(forces) // 2 - 25: len(forces) // 2 + 25].mean(axis=0)   # (4 tyres, rolling/sideways)
    geometry = CarGeometry()
    angle = np.array([*ackermann(np.arctan(geometry.wheelbase / RADIUS), geometry.wheelbase, geometry.tread),
                      0.0, 0.0])                                         # the wheels' steering (right, left)
    lateral = mid[:, 1] * np.cos(angle) + mid[:, 0] * np.sin(angle)     # in the chassis's frame
    steady = slice(len(log.time) // 4, 3 * len(log.time) // 4)
    radius = fit_circle(log.pose[steady, :2])[1]
    rate = np.polyfit(log.time[steady], np.unwrap(log.pose[steady, 2]), 1)[0]
    need = car.build.mass * rate ** 2 * radius                           # m·ω²·R
    front, rear = _axle_shares()
    assert lateral[:2].sum() == pytest.approx(front * need, rel=0.1)
    assert lateral[2:].sum() == pytest.approx(rear * need, rel=0.1)


def test_no_tyre_reaches_its_grip_below_the_speed_its_share_predicts():
    """Axle loads and sideways shares both follow the moments about the centre of mass, so each
    axle reaches μN at √(μ g ρ); within an axle the inner tyre, at the larger slip angle, takes
    (ρ + b/2)/(ρ − b/2) of the outer's force on the same load, so it reaches μN first, at
    √(μ g ρ (1 + q)/(2q)), q that ratio.  Below that no tyre saturates.
    """
    b = CarGeometry().tread
    q = (RADIUS + b / 2) / (RADIUS - b / 2)
    v_inner = np.sqrt(0.8 * GRAVITY * RADIUS * (1 + q) / (2 * q))
    _, forces, limits, _ = _circle(0.9 * v_inner)
    settled = slice(len(forces) // 4, -150)                              # the circle, not the stop
    use = np.hypot(forces[settled, :, 0], forces[settled, :, 1]) / limits[settled]
    assert use.max() < 0.999
    assert use.max() > 0.6                                               # and it is near the limit


@pytest.fixture(scope="module")
def fitted_steering():
    """The map the preliminary calibration fits to the noiseless car (its slip at speed included)."""
    return steering_calibration(Steering(), noise="none").belief


@pytest.mark.parametrize("straight, radius, speed", [(1.5, 0.75, 1.0), (1.5, 0.75, 0.4), (1.5, 0.75, 1.5),
                                                     (1.5, 0.75, 2.0), (0.5, 1.2, 1.0), (3.0, 0.7, 0.8),
                                                     (2.0, 1.0, 1.5), (0.0, 0.8, 1.0)])
def test_noiseless_laps_turn_a_whole_turn(straight, radius, speed, fitted_steering):
    """With the fitted steering map the driver turns in before each bend by the servo's half travel
    and the car's response lag, so each curve gets its whole turn, also the last, braked to its stop
    on the line with the wheels still turned (up to 0.3 g sideways on any track; on the default
    track up to 2 m/s, 0.54 g).  A track of no straights is a circle: the driver steers through.
    """
    laps = track_runs(CarGeometry(), runs=1, noise="none", straight=straight, radius=radius, speed=speed,
                      belief=fitted_steering)
    for lap in laps:
        heading = np.unwrap(lap.log.pose[:, 2])
        turn = np.degrees(heading[-1] - heading[0])
        assert abs(abs(turn) - 360.0) < 2.0, (lap.direction, turn)


def _steady_radius(speed):
    """Radius (m) of the rear axle's circle at a constant command for a 0.75 m bend, at ``speed``."""
    world = World(dt=DT, sweeps=SWEEPS)
    logs = drive([CarLikeRobot(world)], [tracks.circle(RADIUS, speed, 2.0)], increments_per_rev=INCREMENTS_PER_REV_CAR,
                 steering_belief=Steering(), gyro=Gyro(world.rng, 0.0, 0.0))
    pose, time = logs[0].pose, logs[0].time
    speed = np.hypot(*np.diff(pose[:, :2], axis=0).T) / np.diff(time)
    steady = np.flatnonzero(speed > 0.98 * speed.max())
    return fit_circle(pose[steady[len(steady) // 3:], :2])[1]            # past the run-up


def test_faster_the_car_runs_wide_as_its_tyres_slip_angles_say():
    """At 2 m/s (0.54 g sideways) the open-loop car's circle is 1.5-2 % wider than at a crawl: each
    tyre runs at a slip angle α = a_y / (C/load · g), and at a bend this tight (δ = 22°) equal slip
    angles front and rear move the turning centre forward, the rear axle's radius growing to
    L·cos(δ − α)/sin δ; rolling resistance adds a little.  A steering map without the slip cannot
    hold the lap's curvature at speed, so such laps end 4 to 10° short at 2 m/s, as the paper's car's
    ended short (the fitted slip closes them: test_carlike).
    """
    wheelbase = CarGeometry().wheelbase
    delta = np.arctan(wheelbase / RADIUS)
    crawl, fast = _steady_radius(0.2), _steady_radius(2.0)
    assert crawl == pytest.approx(RADIUS, rel=3e-3)
    alpha = 2.0 ** 2 / fast / (CarBuild().cornering_stiffness * GRAVITY)
    assert fast == pytest.approx(wheelbase * np.cos(delta - alpha) / np.sin(delta), rel=6e-3)
    assert 1.01 < fast / crawl < 1.025
    laps = track_runs(CarGeometry(), runs=1, noise="none", speed=2.0)
    turns = [abs(np.degrees(np.unwrap(lap.log.pose[:, 2])[-1] - lap.log.pose[0, 2])) for lap in laps]
    assert all(350.0 < t < 356.0 for t in turns), turns
