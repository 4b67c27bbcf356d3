"""Sensors: encoders count whole increments of rotation; the ruler and protractor read."""
import numpy as np
import pytest

from odolab.errors import EXACT_MEASUREMENT, MeasurementNoise
from odolab.kinematics.geometry import scale_factor
from odolab.physics.world import World
from odolab.robots.diffdrive import DiffDriveRobot
from odolab.sensors import INCREMENTS_PER_REV_TWINCAT, Encoders, Gyro, Protractor, Ruler, Stargazer


def test_twincat_scale_factor_is_consistent_with_20480_increments():
    assert scale_factor(100.0, INCREMENTS_PER_REV_TWINCAT) == pytest.approx(0.015340, abs=5e-7)
    assert INCREMENTS_PER_REV_TWINCAT == 1024 * 4 * 5


def test_encoders_count_quantised_rotation():
    world = World()
    robot = DiffDriveRobot(world)
    enc = Encoders(world.wheels, robot.wheels, 200, world.rng)
    assert enc.counts().tolist() == [0, 0]
    world.wheels.phi[list(robot.wheels)] = [2 * np.pi, -np.pi]
    counts = enc.counts()
    assert counts.dtype == np.int64
    assert counts[0] in (199, 200, 201) and counts[1] in (-101, -100, -99)
    world.wheels.phi[list(robot.wheels)] += 2 * np.pi / 200 * 0.2      # less than one increment
    assert np.abs(enc.counts() - counts).max() <= 1


def test_encoder_rejects_bad_resolution():
    world = World()
    robot = DiffDriveRobot(world)
    with pytest.raises(ValueError, match="increments_per_rev"):
        Encoders(world.wheels, robot.wheels, 0, world.rng)


def test_ruler_reads_to_its_graduation():
    rng = np.random.default_rng(0)
    ruler = Ruler(rng, MeasurementNoise(ruler_sigma=0.0002, ruler_resolution=0.0005))
    reads = np.array([ruler.measure([0, 0], [1.0101, 0]) for _ in range(200)])
    assert np.allclose(reads / 0.0005, np.round(reads / 0.0005))
    assert abs(reads.mean() - 1.0101) < 1e-4
    assert Ruler(rng, EXACT_MEASUREMENT).measure([0, 0], [3.0, 4.0]) == pytest.approx(5.0)


def test_protractor_adds_the_watched_turns():
    rng = np.random.default_rng(0)
    p = Protractor(rng, EXACT_MEASUREMENT)
    assert p.measure(np.radians(1089.2), np.radians(1080)) == pytest.approx(np.radians(1089.2))
    assert p.measure(np.radians(1070.0), np.radians(1080)) == pytest.approx(np.radians(1070.0))


def test_gyro_has_bias_and_noise():
    g = Gyro(np.random.default_rng(0), bias=0.01, noise=0.0)
    assert g.read(0.5) == pytest.approx(0.51)
    noisy = Gyro(np.random.default_rng(0), noise=0.02).read(np.zeros(4000))
    assert noisy.std() == pytest.approx(0.02, rel=0.1) and abs(noisy.mean()) < 0.002
    with pytest.raises(ValueError, match="noise"):
        Gyro(np.random.default_rng(0), noise=-1)


def test_stargazer_reads_with_its_repeatability():
    sg = Stargazer(np.random.default_rng(1))
    reads = sg.read(np.zeros((5000, 3)))
    assert reads[:, 0].std() == pytest.approx(0.001, rel=0.1)
    assert reads[:, 2].std() == pytest.approx(np.radians(0.5), rel=0.1)
