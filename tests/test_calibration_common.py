"""Common checks run on every registered calibration method (scikit-learn's habit).

For each entry of :mod:`odolab.calibration.registry`: it recovers an injected truth
on ideal data (the kinematic twins: no slip, no noise), it rejects bad input with a
ValueError that names what is wrong, and it is deterministic.  A new method gets
all three by its one registry line.  Every family is here: the car's laps, recorded runs,
the TwinCAT tests, UMBmark's squares and the quadruped's walks.
"""
import functools

import numpy as np
import pytest

from odolab import tracks
from odolab.calibration import mbo, registry
from odolab.calibration.result import Calibration
from odolab.calibration.twincat import LineSpinTests
from odolab.calibration.umbmark import Squares
from odolab.drive import drive
from odolab.errors import MeasurementNoise
from odolab.experiments import recorded
from odolab.experiments import walks as wk
from odolab.experiments.diffdrive import Setup, line_spin_protocol, square_errors
from odolab.experiments.laps import track_runs
from odolab.experiments.track import calibrate_all, laps_summary
from odolab.kinematics.geometry import NOMINAL_LEGS, CarGeometry, DiffDriveGeometry
from odolab.recordings.optiodom import Dataset, from_drive_logs
from odolab.robots.ideal import IdealDiffDrive, IdealWorld

TRUTH = {"E_b": 1.006, "E_d": 1.004}
"""The car's injected errors: small, so a first-order method's own error is small too."""
TRACK_TOLERANCE = {"exact": 2e-4, "gyro_exact": 2e-4, "least_squares": 2e-4, "paper": 1.5e-3, "small_angle": 1.5e-3}
"""How close each method comes on ideal laps (|estimate − truth| in E_b and E_d)."""
TRUE_ROBOT = DiffDriveGeometry(0.1003, 0.0998, 0.553)
"""The recorded robot's truth: wheels +0.3 % and −0.2 %, wheel base +0.55 %."""


@functools.lru_cache(maxsize=None)
def _ideal_runs():
    nominal = CarGeometry()
    return track_runs(nominal.with_errors(**TRUTH), nominal, runs=1, noise="none", model="kinematic")


def _ideal_laps(name="exact"):
    """The ideal laps as method ``name`` fits them: with its own heading source."""
    return laps_summary(_ideal_runs(), CarGeometry(), 1.5, 0.75, registry.TRACK[name].headings)


@functools.lru_cache(maxsize=None)
def _ideal_dataset(path):
    """Ideal-twin runs exported as a recording: UMBmark's squares, or Ivanjko's lines and spins."""
    if path == "square":
        programs = [tracks.square(1.0, "cw")] * 2 + [tracks.square(1.0, "ccw")] * 2
    else:
        programs = [tracks.line(1.0, 0.2)] * 2 + [tracks.spin(2 * np.pi, 0.5), tracks.spin(-2 * np.pi, 0.5)]
    world = IdealWorld(seed=3)
    robots = [IdealDiffDrive(world, DiffDriveGeometry(), TRUE_ROBOT, position=(0.0, 3.0 * i))
              for i in range(len(programs))]
    logs = drive(robots, programs, increments_per_rev=20480)
    metadata, runs = from_drive_logs(logs, DiffDriveGeometry(), 20480, side=1.0 if path == "square" else None)
    return Dataset(path, "ideal twin", metadata, runs)


RECORDED_PATH = {"umbmark": "square", "heading_inversion": "square", "least_squares": "square",
                 "line_spin": "line_spin"}


@pytest.mark.parametrize("name", [n for n in registry.TRACK if n != "uncalibrated"])
def test_track_methods_recover_the_injected_truth_on_ideal_laps(name):
    c = registry.TRACK[name].fit(_ideal_laps(name))
    assert abs(c.E_b - TRUTH["E_b"]) < TRACK_TOLERANCE[name]
    assert abs(c.E_d - TRUTH["E_d"]) < TRACK_TOLERANCE[name]


def test_uncalibrated_is_the_nominal_geometry():
    c = registry.TRACK["uncalibrated"].fit(_ideal_laps("uncalibrated"))
    assert (c.E_b, c.E_d, c.geometry) == (1.0, 1.0, CarGeometry())


@pytest.mark.parametrize("name", list(registry.RECORDED))
def test_recorded_methods_recover_the_injected_truth_on_ideal_runs(name):
    c = recorded.calibrate(_ideal_dataset(RECORDED_PATH[name]), name)
    b_over_d = c.geometry.wheel_base / np.mean(c.geometry.wheel_diameters)
    assert b_over_d == pytest.approx(TRUE_ROBOT.wheel_base / TRUE_ROBOT.mean_wheel_diameter, rel=2e-3)
    if name == "line_spin":       # Eq. (15) scales both wheels alike: the mean diameter, no E_d
        assert np.mean(c.geometry.wheel_diameters) == pytest.approx(TRUE_ROBOT.mean_wheel_diameter, rel=2e-4)
    else:
        assert c.E_d == pytest.approx(TRUE_ROBOT.right_wheel_diameter / TRUE_ROBOT.left_wheel_diameter, abs=5e-4)
        assert c.final_pos_rms_after < c.final_pos_rms_before / 3


@pytest.mark.parametrize("name", list(registry.TRACK))
def test_track_methods_reject_bad_input_by_name(name):
    with pytest.raises(ValueError, match="laps"):
        registry.TRACK[name].fit(None)


@pytest.mark.parametrize("name", list(registry.RECORDED))
def test_recorded_methods_reject_bad_input_by_name(name):
    dataset = _ideal_dataset(RECORDED_PATH[name])
    with pytest.raises(ValueError, match="runs"):
        recorded.calibrate(dataset, name, runs=())


def test_an_unknown_method_is_named_with_the_choices():
    with pytest.raises(ValueError, match="method must be one of .*umbmark"):
        recorded.calibrate(_ideal_dataset("square"), "magic")


@pytest.mark.parametrize("name", list(registry.TRACK))
def test_track_methods_are_deterministic(name):
    a, b = (registry.TRACK[name].fit(_ideal_laps(name)) for _ in range(2))
    assert (a.E_b, a.E_d) == (b.E_b, b.E_d)


@pytest.mark.parametrize("name", list(registry.RECORDED))
def test_recorded_methods_are_deterministic(name):
    a, b = (recorded.calibrate(_ideal_dataset(RECORDED_PATH[name]), name) for _ in range(2))
    assert a.geometry == b.geometry


def test_each_track_method_fits_the_laps_with_its_own_headings_unless_told():
    """``gyro_exact`` is the exact inversion on the gyro's headings (it was added beside the
    registry by hand, so the figures' colours had no entry for it); an ``orientation`` given
    to ``calibrate_all`` is every method's.
    """
    own, gyro = calibrate_all(_ideal_runs(), CarGeometry(), 1.5, 0.75), _ideal_laps("gyro_exact")
    assert registry.TRACK["gyro_exact"].headings == "gyro" and gyro.turn != _ideal_laps("exact").turn
    assert (own["gyro_exact"].E_b, own["gyro_exact"].E_d) == (registry.TRACK["exact"].fit(gyro).E_b,
                                                              registry.TRACK["exact"].fit(gyro).E_d)
    assert all(c.method == name for name, c in own.items())
    told = calibrate_all(_ideal_runs(), CarGeometry(), 1.5, 0.75, orientation="stargazer")
    assert told["gyro_exact"].E_b == own["exact"].E_b
    with pytest.raises(ValueError, match="orientation must be"):
        calibrate_all(_ideal_runs(), CarGeometry(), 1.5, 0.75, orientation="compass")


def test_laps_know_their_track_and_a_fit_told_another_refuses():
    """A TrackRun carries its stadium, so straight and radius no longer travel beside the laps
    (a fit given the wrong track was silently wrong); one told the laps' own is the same fit.
    """
    runs = _ideal_runs()
    assert runs[0].program == tracks.stadium(1.5, 0.75, runs[0].direction, runs[0].speed)
    own, told = laps_summary(runs, CarGeometry()), laps_summary(runs, CarGeometry(), 1.5, 0.75)
    assert (own.straight, own.radius) == (told.straight, told.radius) == (1.5, 0.75) and own.theta == told.theta
    with pytest.raises(ValueError, match="radius must be the runs' own 0.75 m, got 0.8"):
        calibrate_all(runs, CarGeometry(), 1.5, 0.8)
    other = track_runs(CarGeometry(), runs=1, radius=0.8, noise="none", model="kinematic")
    with pytest.raises(ValueError, match="different tracks"):
        laps_summary([*runs, *other], CarGeometry())


# -- the TwinCAT tests, UMBmark's squares and the quadruped's walks ----------------------------

SQUARE_ROBOT = DiffDriveGeometry(0.1002, 0.0998, 0.552)
"""The simulated squares' robot: right wheel +0.2 %, left −0.2 %, wheel base +0.36 %."""
LEGS = NOMINAL_LEGS.perturbed(lower=0.06, zero=(0.03, 0.0, -0.04))
"""The walking twin's true legs."""


@functools.lru_cache(maxsize=None)
def _ideal_line_spin():
    """The protocol on the ideal twin, read by a ruler and a protractor without noise."""
    exact = Setup(measurement=MeasurementNoise(0.0, 0.0, 0.0, 0.0))
    return line_spin_protocol(TRUE_ROBOT, runs=1, model="kinematic", setup=exact)


@functools.lru_cache(maxsize=None)
def _ideal_squares():
    cw, ccw, _ = square_errors(DiffDriveGeometry(), SQUARE_ROBOT, 2.0, 1, model="kinematic")
    return Squares(cw, ccw, 2.0, DiffDriveGeometry())


class _Walk:
    """A twin's walk as the walk fits read it: joint angles, command, engine speed, camera."""

    def __init__(self, instructions, legs):
        self.angles = wk.ideal_angles(instructions)
        n = len(self.angles)
        self.command = np.zeros((n, 3))
        duration = sum(i.duration for i in instructions)
        self.command[: round(duration / 0.008)] = instructions[0].command
        self.engine_speed = self.command
        self.measured = mbo.displacement(legs, self.angles)      # the twin: the triangle model's own path


@functools.lru_cache(maxsize=None)
def _ideal_walks():
    return tuple(_Walk(instructions, LEGS) for _, instructions in wk.TRAINING[::2])


def _data(family):
    """Each family's ideal data, as its fits take it."""
    return {"TRACK": lambda name: (_ideal_laps(name),), "RECORDED": lambda name: (
        _ideal_dataset(RECORDED_PATH[name]), _ideal_dataset(RECORDED_PATH[name]).runs),
            "LINE_SPIN": lambda name: (LineSpinTests(DiffDriveGeometry(), _ideal_line_spin().table1.mean_percent_error
                                                     / 100, _ideal_line_spin().table4.mean_percent_error / 100),),
            "SQUARES": lambda name: (_ideal_squares(),), "WALKS": lambda name: (_ideal_walks(),)}[family]


def _fit(family, name):
    entry = registry.FAMILIES[family][name]
    options = {"maxiter": 8, "popsize": 5} if entry.search else {}
    return entry.fit(*_data(family)(name), **options)


EVERY_METHOD = [(family, name) for family, table in registry.FAMILIES.items() for name in table]


def test_the_line_and_spin_corrections_recover_the_robot_of_ideal_tests():
    c = _fit("LINE_SPIN", "line_spin")
    assert c.geometry.mean_wheel_diameter == pytest.approx(TRUE_ROBOT.mean_wheel_diameter, rel=2e-4)
    assert c.geometry.wheel_base / c.geometry.mean_wheel_diameter == pytest.approx(
        TRUE_ROBOT.wheel_base / TRUE_ROBOT.mean_wheel_diameter, rel=2e-4)
    assert c.E_b == c.geometry.wheel_base / DiffDriveGeometry().wheel_base and c.E_d == 1.0   # one SF for both
    assert _ideal_line_spin().calibration == c                    # the protocol's is the registry's


def test_umbmark_recovers_the_robot_of_ideal_squares_to_first_order():
    c = _fit("SQUARES", "umbmark")
    true_e_d = SQUARE_ROBOT.right_wheel_diameter / SQUARE_ROBOT.left_wheel_diameter
    assert c.E_d == pytest.approx(true_e_d, abs=0.1 * (true_e_d - 1))
    b_over_d = c.geometry.wheel_base / c.geometry.mean_wheel_diameter
    assert b_over_d == pytest.approx(SQUARE_ROBOT.wheel_base / SQUARE_ROBOT.mean_wheel_diameter, rel=1e-3)


def test_the_direct_maps_recover_a_known_speed_map():
    """Walks whose camera reads exactly 0.8 × the commanded forward speed, 0.9 × the sideways and
    1.1 × the turn: each map fitted to them predicts that for every training command.
    """
    gain = np.array([0.8, 0.9, 1.1])
    walks = []
    for walk in _ideal_walks():                                 # one axis commanded in each
        fake = _Walk.__new__(_Walk)
        fake.command = fake.engine_speed = walk.command
        fake.measured = gain * walk.command.sum(axis=0) * 0.008  # S = gain · ∫ command dt
        walks.append(fake)
    for name in ("direct", "direct_engine"):
        c = registry.WALKS[name].fit(walks)
        for walk in walks:
            cmd = walk.command[0]
            assert np.allclose(c.geometry.speed(cmd), gain * cmd, atol=1e-9), (name, cmd)


def test_mbo_finds_legs_that_walk_the_twins_training_walks():
    c, nominal = _fit("WALKS", "mbo"), _fit("WALKS", "mbo_nominal")
    assert nominal.geometry == NOMINAL_LEGS
    fit = c.details["fit"]
    assert fit.fitness < 0.3 * fit.nominal_fitness and c.geometry == fit.legs


@pytest.mark.parametrize(("family", "name"), EVERY_METHOD)
def test_every_registered_fit_returns_the_one_calibration_under_its_name(family, name):
    """The recorded-run fits returned a bare LogGeometry, wrapped by the experiment layer; the
    line-spin, UMBmark, direct-map and MBO methods were not in the registry.
    """
    c = _fit(family, name)
    assert isinstance(c, Calibration) and c.method == name and c.geometry is not None
    assert np.isfinite(c.E_b) == (family != "WALKS")              # a walking robot has no wheel base


DATA_NAME = {"LINE_SPIN": "tests", "SQUARES": "squares", "WALKS": "training"}
"""What each of the newer families' fits calls its data (the error must name it)."""


@pytest.mark.parametrize(("family", "name"), [(f, n) for f, n in EVERY_METHOD if f in DATA_NAME])
def test_the_newer_families_reject_bad_input_by_name_and_are_deterministic(family, name):
    entry = registry.FAMILIES[family][name]
    with pytest.raises(ValueError, match=DATA_NAME[family]):
        entry.fit(None)
    a, b = _fit(family, name), _fit(family, name)
    assert a.geometry == b.geometry and (a.E_b == b.E_b or family == "WALKS")


@pytest.mark.parametrize("family", list(registry.FAMILIES.values()), ids=list(registry.FAMILIES))
def test_every_method_has_a_label_and_a_colour(family):
    for entry in family.values():
        assert entry.label and entry.color.startswith("#") and len(entry.color) == 7


@pytest.mark.parametrize("family", list(registry.FAMILIES.values()), ids=list(registry.FAMILIES))
def test_every_method_says_what_it_fits(family):
    """Each registered fit has a docstring (the four recorded-log fits had none)."""
    for name, entry in family.items():
        assert (entry.fit.__doc__ or "").strip(), f"{name}: {entry.fit.__qualname__} has no docstring"
