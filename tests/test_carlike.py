"""The car-like lab: physics, steering calibration, and the four calibration methods."""
import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy import stats

from odolab import tracks
from odolab.calibration import carlike as cal
from odolab.calibration.carlike import PAPER_TABLE4, paper_lap_scatter
from odolab.course import tables
from odolab.drive import drive
from odolab.experiments.laps import no_slip_lap, segment_overruns, track_runs, true_turn
from odolab.experiments.steering import fit_circle
from odolab.experiments.track import PairedTest, calibrate_all, pose_errors, steering_calibration, track_protocol
from odolab.kinematics.geometry import CarGeometry
from odolab.physics.contacts import GRAVITY
from odolab.physics.world import World
from odolab.robots.carlike import CarBuild, CarLikeRobot, Steering
from odolab.robots.computer import CONTROL_PERIOD
from odolab.sensors import Gyro


def _calibrate(E_b, E_d, straight, radius, noise="none", runs=1, seed=0, speed=1.0):
    nominal = CarGeometry()
    laps = track_runs(nominal.with_errors(E_b, E_d), nominal, straight=straight, radius=radius,
                      runs=runs, noise=noise, seed=seed, speed=speed)
    return laps, calibrate_all(laps, nominal, straight, radius)


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.floats(0.95, 1.05), st.floats(0.95, 1.05), st.floats(0.0, 3.0), st.floats(0.65, 1.5))   # ρ the car reaches
def test_exact_recovers_any_error_on_any_track(E_b, E_d, straight, radius):
    _, methods = _calibrate(E_b, E_d, straight, radius)
    assert methods["exact"].E_b == pytest.approx(E_b, abs=1e-3)
    assert methods["exact"].E_d == pytest.approx(E_d, abs=1e-3)


def test_paper_equations_are_exact_only_where_their_assumptions_hold():
    """S = 2ρ and D_n the harmonic mean: Eqs. (8)–(9) invert the exact model; else a bias."""
    nominal = CarGeometry()
    E_b, E_d = 1.03, 1.04
    d_r, d_l = 2 * nominal.mean_wheel_diameter * E_d / (1 + E_d), 2 * nominal.mean_wheel_diameter / (1 + E_d)
    harmonic = 2 / (1 / d_r + 1 / d_l)
    # the true diameters whose harmonic mean is the nominal diameter
    mean_for_harmonic = nominal.mean_wheel_diameter ** 2 / harmonic
    th_cw, th_ccw = cal.orientation_errors(E_b, E_d, 1.5, 0.75, nominal, true_mean_diameter=mean_for_harmonic)
    p = cal.paper(th_cw, th_ccw, 0.75, nominal)
    assert p.E_b == pytest.approx(E_b, abs=1e-9)           # Eq. (9) for E_b is then exact
    assert p.E_d == pytest.approx(E_d, abs=2e-3)            # the chord-for-arc step stays
    # with S = 4ρ, γ = (π/2)β no longer holds and E_d comes out biased
    th_cw, th_ccw = cal.orientation_errors(E_b, E_d, 3.0, 0.75, nominal, true_mean_diameter=mean_for_harmonic)
    assert abs(cal.paper(th_cw, th_ccw, 0.75, nominal).E_d - E_d) > 0.01


def test_simulated_biases_match_the_model_prediction():
    """No noise: what `paper` gets from the simulation is what the exact model predicts."""
    E_b, E_d, S, rho = 1.02, 0.97, 2.5, 0.8
    _, methods = _calibrate(E_b, E_d, S, rho)
    th_cw, th_ccw = cal.orientation_errors(E_b, E_d, S, rho)
    predicted = cal.paper(th_cw, th_ccw, rho)
    assert methods["paper"].E_d == pytest.approx(predicted.E_d, abs=3e-3)
    assert abs(methods["paper"].E_d - E_d) > 0.005          # the bias is real: 5x exact's tolerance


def test_paper_errors_default_noise_rank_like_table3():
    r = track_protocol(seed=3)
    rmse = {name: e.position_rmse for name, e in r.errors.items()}
    assert rmse["uncalibrated"] > rmse["small_angle"] > rmse["exact"]
    assert rmse["least_squares"] <= rmse["exact"] * 1.5
    ci = r.calibrations["least_squares"].details["ci95"]
    assert ci["E_b"][0] < r.calibrations["least_squares"].E_b < ci["E_b"][1]
    tests = r.t_tests("small_angle", "paper")
    assert all(test.df == 29 and test.low <= test.mean <= test.high for test in tests.values())
    for test in tests.values():                    # the laps' s.d. is the one behind the interval and t
        assert (test.high - test.low) / 2 == pytest.approx(stats.t.ppf(0.975, 29) * test.sd / np.sqrt(30))
        if test.t is not None:
            assert test.t == pytest.approx(test.mean / (test.sd / np.sqrt(30)))
    cw = tests[("orientation", "cw")]
    assert cw.high < 0 or cw.low > 0                                   # the methods differ, CW
    if cw.t is None:                       # no t-test on a scatter the Stargazer misses: a narrow interval
        assert np.degrees(cw.high - cw.low) < 0.5
    assert len(r.fresh) == len(r.runs) and r.fresh[0].log.pose[0, 0] != r.runs[0].log.pose[0, 0]


def test_gyro_alone_gives_the_orientation_errors_with_its_drift():
    laps, _ = _calibrate(1.03, 1.03, 1.5, 0.75, noise="default", runs=3, seed=4)
    nominal = CarGeometry()
    by_gyro = calibrate_all(laps, nominal, 1.5, 0.75, orientation="gyro")["exact"]
    by_stargazer = calibrate_all(laps, nominal, 1.5, 0.75)["exact"]
    assert by_gyro.E_b == pytest.approx(1.03, abs=5e-3) and by_stargazer.E_b == pytest.approx(1.03, abs=5e-3)
    assert by_gyro.E_b != by_stargazer.E_b


def test_paper_beta_zero_is_the_limit_not_a_division_by_zero():
    p = cal.paper(-0.3, 0.3, 0.75)
    assert p.E_d == 1.0 and np.isinf(p.details["R_m"]) and np.isfinite(p.E_b)


def test_paper_car_from_table1():
    p = cal.paper_car()
    assert p.E_b_range[0] <= p.calibration.E_b <= p.E_b_range[1]
    assert abs(p.calibration.E_b - 1.0351) < 1e-3
    assert p.calibration.E_d == pytest.approx(1.0426, abs=1e-3)
    assert p.rmse_rows["before"]["sqrt_sum_of_squares"] == pytest.approx(1.69, abs=0.005)
    assert p.rmse_rows["before"]["sqrt_sum_of_squares_deg"] == pytest.approx(91.9, abs=0.05)
    assert p.rmse_rows["proposed"]["sqrt_sum_of_squares_deg"] == pytest.approx(4.3, abs=0.05)


def test_steering_calibration_finds_the_offset_and_the_tyres_slip():
    """The circles at two speeds give the servo's map and the slip angle per sideways acceleration
    that the tyres' cornering stiffness predicts, 1/(C·g) rad per m/s², within 25 % (a second-order
    term, the least well determined of the three).
    """
    fit = steering_calibration(Steering(offset=0.03), noise="none")
    assert fit.belief.offset == pytest.approx(0.03, abs=3e-4)
    assert fit.belief.gain == pytest.approx(Steering().gain, rel=2e-3)
    assert fit.belief.slip == pytest.approx(1 / (CarBuild().cornering_stiffness * GRAVITY), rel=0.25)
    assert fit.speeds == pytest.approx(np.repeat([1.0, 2.0], 4), rel=0.04)   # the encoders' speeds, near the asked


def test_steering_fitted_at_two_speeds_closes_laps_at_others():
    """A map fitted at one speed leaves laps at other speeds degrees short or long; the slip term
    holds them within 2° (0.5 to 2 m/s on the default track).
    """
    belief = steering_calibration(Steering(), noise="none").belief
    for speed in (0.5, 2.0):
        for lap in track_runs(CarGeometry(), runs=1, noise="none", speed=speed, belief=belief):
            assert abs(abs(np.degrees(true_turn(lap))) - 360.0) < 2.0, (speed, lap.direction)


def test_a_lap_stops_on_its_line():
    """The braking approach commands a·T less than the speed it wants, T the throttle loop's lag,
    so the car stops within 5 mm past where its odometry says the lap ends, its twin (no rolling
    resistance) within 1 cm (both ran 3 cm past).
    """
    for model, within in (("physics", 0.005), ("kinematic", 0.01)):
        for speed in (0.5, 2.0):
            for lap in track_runs(CarGeometry(), runs=1, noise="none", speed=speed, model=model):
                travel = np.hypot(*np.diff(lap.log.odometry[:, :2], axis=0).T).sum()
                past = travel - sum(seg.amount for seg in lap.program[:-1])
                assert 0.0 <= past < within, (model, speed, lap.direction, past)


def test_constant_command_circles_stay_put():
    """The steered wheels' bodies follow their kingpins: the circles' centres stay within 0.1 mm per
    turn (the pivot joints pushed them 3.7 mm a turn at 1 m/s when the bodies only had the kingpins'
    velocity), and the radius holds from turn to turn.
    """
    world = World(dt=0.005)
    car = CarLikeRobot(world)
    (log,) = drive([car], [tracks.circle(0.75, 1.0, 5.0)], increments_per_rev=1200, steering_belief=Steering(),
                   gyro=Gyro(world.rng))
    turns = np.unwrap(log.pose[:, 2]) / (2 * np.pi)
    centres, radii = [], []
    for k in (1, 3):                                          # the second and the fourth of five (not the stop)
        part = (turns >= k) & (turns < k + 1)
        centre, radius = fit_circle(log.pose[part, :2])
        centres.append(centre)
        radii.append(radius)
    assert np.hypot(*np.subtract(*centres)) / 2 < 1e-4
    assert radii[0] == pytest.approx(radii[1], rel=1e-4)


def test_fast_car_slides_off_the_curve():
    rho, mu = 0.75, 0.8
    deviation, top = {}, {}
    for v in (1.0, 3.5):
        world = World(dt=0.005, mu=mu)
        car = CarLikeRobot(world)
        (log,) = drive([car], [tracks.stadium(1.5, rho, "ccw", v)], increments_per_rev=1200,
                       steering_belief=Steering(), gyro=Gyro(world.rng))
        deviation[v] = tracks.distance_to_stadium(log.pose[:, :2], 1.5, rho).max()
        top[v] = (np.hypot(*np.diff(log.pose[:, :2], axis=0).T) / CONTROL_PERIOD).max()
    assert top[3.5] > np.sqrt(mu * 9.81 * rho)              # faster than the curve allows
    assert deviation[3.5] > 0.5 and deviation[1.0] < 0.2


@pytest.mark.parametrize("kwargs, name", [
    ({"radius": -1.0}, "radius"), ({"E_b": 0.0}, "E_b"), ({"E_b": -1.0}, "E_b"), ({"runs": 0}, "runs"),
    ({"noise": "loud"}, "noise"), ({"speed": 0.0}, "speed"),
])
def test_track_protocol_rejects_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        track_protocol(**kwargs)


def test_exact_rejects_laps_that_turn_the_same_way():
    with pytest.raises(ValueError, match="opposite"):
        cal.exact((1000, 900), (2000, 1800), 2 * np.pi, 2 * np.pi, 1200)


def test_pose_errors_vanish_with_the_true_geometry():
    laps, _ = _calibrate(1.02, 1.01, 1.5, 0.75)
    errors = pose_errors(laps, CarGeometry().with_errors(1.02, 1.01))
    assert errors.position_rmse < 0.01 and np.degrees(errors.orientation_rmse) < 0.2


def test_static_axle_loads_balance_the_weight_and_its_moment():
    world = World(dt=0.01)
    car = CarLikeRobot(world)
    b, t = car.build, car.true
    loads = world.wheels._fields["load"]                     # front right, front left, rear right, rear left
    front, rear = loads[0] + loads[1], loads[2] + loads[3]
    assert front + rear == pytest.approx(b.mass * 9.81)
    assert front * (t.wheelbase - b.cg_ahead) == pytest.approx(rear * b.cg_ahead)   # no pitch moment
    assert rear > front                                      # the centre of mass lies nearer the rear axle


@pytest.mark.parametrize("speed", [2.6, 3.2])
def test_at_the_grip_limit_the_car_runs_wide_rather_than_spins(speed):
    """Above √(μ g ρ) = 2.4 m/s on ρ = 0.75 m the tyres saturate: the rear stays planted (small
    slip angle) and the car turns no faster than the circle asks, as an understeering car does.
    """
    world = World(dt=0.005, mu=0.8)
    car = CarLikeRobot(world)
    (log,) = drive([car], [(tracks.Segment("straight", 2 * np.pi * 0.75, speed, 1 / 0.75),)],
                   increments_per_rev=1200, steering_belief=Steering(), gyro=Gyro(world.rng))
    p = log.pose
    velocity = np.diff(p[:, :2], axis=0) / np.diff(log.time)[:, None]
    slip = np.angle(np.exp(1j * (np.arctan2(velocity[:, 1], velocity[:, 0]) - p[1:, 2])))
    yaw_rate = np.diff(np.unwrap(p[:, 2])) / np.diff(log.time)
    moving = np.hypot(*velocity.T) > 1.0
    assert np.degrees(np.abs(slip[moving]).max()) < 5.0
    assert np.all(np.abs(yaw_rate[moving]) <= np.hypot(*velocity[moving].T) / 0.75 * 1.02)


@pytest.mark.parametrize("direction", ["cw", "ccw"])
def test_fig10_draws_truth_and_odometry_in_the_same_frame(direction):
    result = track_protocol(runs=2, noise="none", model="kinematic")
    true_path, paths = result.paths(direction)
    for path in paths.values():
        assert np.hypot(*(true_path[0, :2] - path[0, :2])) < 0.01
    assert np.abs(true_path[:, 1]).max() < 2.0             # on its own 1.5 m × 3.5 m track, not at its world slot


def test_laps_end_at_the_line_and_the_papers_equations_hold_on_its_track():
    """Noise off, S = 2ρ: the car stops within 6 cm of the start line (it brakes on its odometry;
    the segments' last control cycles and the braking after the lap drive it a little long),
    Eqs. (8)–(9) recover E_b and E_d to 3e-4, the exact inversion to 1e-4, and a noiseless gyro
    calibrates E_b to 1e-3.
    """
    r = track_protocol(noise="none", runs=1)
    assert all(abs(r.lap_end_offset(d)) < 0.06 for d in ("cw", "ccw"))
    for quantity in ("E_b", "E_d"):
        assert abs(getattr(r.calibrations["paper"], quantity) - r.truth[quantity]) < 3e-4
        assert abs(getattr(r.calibrations["exact"], quantity) - r.truth[quantity]) < 1e-4
    assert abs(r.calibrations["gyro_exact"].E_b - r.truth["E_b"]) < 1e-3


def test_a_noiseless_gyro_integrates_the_true_heading():
    laps, _ = _calibrate(1.03, 1.03, 1.5, 0.75, noise="none", runs=1, seed=4)
    for lap in laps:
        heading = np.unwrap(lap.log.pose[:, 2])
        assert true_turn(lap, "gyro") == pytest.approx(heading[-1] - heading[0], abs=1e-9)


def _preview_misses(tread, right, left, offset_deg, speed):
    """Per direction, how far the segment-by-segment lap is from the ideal twin's: the largest
    distance of the twin's path from it, the distance of the two ends (m), and of the end headings (rad).
    """
    n = CarGeometry()
    true = CarGeometry(n.wheelbase, n.tread * (1 + tread / 100), n.right_wheel_diameter * (1 + right / 100),
                       n.left_wheel_diameter * (1 + left / 100))
    steering = Steering(offset=np.radians(offset_deg))
    nominal_laps = track_runs(n, runs=1, speed=speed, noise="none", model="kinematic")
    misses = []
    for nominal_lap, twin in zip(nominal_laps, track_runs(true, steering=steering, belief=Steering(), runs=1,
                                                          speed=speed, noise="none", model="kinematic"), strict=True):
        overruns = segment_overruns(nominal_lap)          # each way's own: its encoders' phases differ
        assert np.all(np.abs(overruns) < 0.05 * max(1.0, speed))   # a cycle's travel (carried on), the braking
        path = no_slip_lap(true, steering=steering, belief=Steering(), direction=twin.direction, overruns=overruns,
                           step=0.002, speed=speed)
        truth = twin.log.pose - twin.origin
        nearest = np.min(np.hypot(*(truth[:, None, :2] - path[None, :, :2]).transpose(2, 0, 1)), axis=1)
        misses.append((nearest.max(), np.hypot(*(truth[-1, :2] - path[-1, :2])), abs(truth[-1, 2] - path[-1, 2])))
    return misses


@pytest.mark.parametrize(("tread", "right", "left", "offset_deg", "speed"),
                         [(0.0, 0.0, 0.0, 0.0, 1.0), (3.5, 2.1, -2.1, 0.0, 1.0), (-2.0, 1.0, -1.0, 1.5, 2.0),
                          (6.0, -4.0, 4.0, -3.0, 0.3)])
def test_the_segment_by_segment_lap_follows_the_ideal_twin(tread, right, left, offset_deg, speed):
    # what no_slip_lap's docstring states: path and end within 21 and 33 mm up to 1 m/s, 55 and 77 mm
    # beyond; the end's heading within 2.3° and 4°
    path, end_bound, heading_bound = (0.021, 0.033, 0.04) if speed <= 1.0 else (0.055, 0.077, 0.07)
    for largest, end, heading in _preview_misses(tread, right, left, offset_deg, speed):
        assert largest < path and end < end_bound and heading < heading_bound
    if tread == 0.0:                                   # without overruns: the commanded lap, corners rounded
        assert np.allclose(no_slip_lap(CarGeometry())[-1], [0.0, 0.0, 2 * np.pi], atol=0.03)


@pytest.mark.parametrize("corner", list(itertools.product((-6, 6), (-4, 4), (-4, 4), (-3, 3))), ids=str)
def test_the_preview_meets_its_stated_accuracy_at_the_sliders_corners_and_top_speed(corner):
    """What no_slip_lap's docstring states at 3.5 m/s, its worst speed: its path within 55 mm of the
    twin's, its end within 77 mm (it said 0.17 m and 0.19 m when the lap ran 3 cm past its line, the
    braking straightened the wheels and the turn-in waited for a control cycle).
    """
    for largest, end, _ in _preview_misses(*corner, 3.5):
        assert largest < 0.055 and end < 0.077


def test_laps_and_fresh_laps_can_share_one_world():
    result = track_protocol(runs=2, one_world=True)
    laps, fresh = result.runs, result.fresh
    assert [r.direction for r in laps] == [r.direction for r in fresh] == ["cw", "cw", "ccw", "ccw"]
    assert len({r.origin[1] for r in laps + fresh}) == 8                # eight cars, eight slots
    assert abs(result.calibrations["exact"].E_b - result.truth["E_b"]) < 3e-3
    with pytest.raises(ValueError, match="runs"):
        track_protocol(runs=251, one_world=True)


def test_table4_and_table3_give_the_laps_scatter_the_paired_t_implies():
    implied = paper_lap_scatter()
    for (quantity, direction), t in PAPER_TABLE4.items():
        mean, low, high = implied[quantity, direction]
        assert np.sign(mean) in (0, np.sign(t)) and 0 <= low < high
        if mean != 0:                              # t = d̄ / (s_d / √30) at either end of Table 3's rounding
            step = 0.01 if quantity == "position" else 0.1
            assert abs(mean) - step == pytest.approx(abs(t) * low / np.sqrt(30))
            assert abs(mean) + step == pytest.approx(abs(t) * high / np.sqrt(30))
    assert implied["orientation", "cw"][1] / implied["orientation", "ccw"][2] > 20      # the paper's asymmetry


def test_the_papers_lap_differences_scatter_with_their_mean_and_the_kits_with_the_servos_jitter():
    """Table 4's s_d / |d̄| = √n / |t| is alike both ways round, though s_d is 20–40× larger CW; the
    kit's s_d is the servo's jitter (each lap turns a little more or less), the same both ways.
    """
    from dataclasses import replace

    from odolab.experiments.steering import TrackNoise
    relative = {key: np.sqrt(30) / abs(t) for key, t in PAPER_TABLE4.items()}
    assert 1 < relative["orientation", "ccw"] / relative["orientation", "cw"] < 2
    sd = {}
    for label, noise in (("jitter", TrackNoise()), ("none", replace(TrackNoise(), steer_jitter=0.0))):
        tests = track_protocol(runs=6, seed=5, noise=noise).t_tests("small_angle", "paper")
        sd[label] = {d: tests["orientation", d].sd for d in ("cw", "ccw")}
    for d in ("cw", "ccw"):
        assert sd["none"][d] < sd["jitter"][d] / 4
    assert 0.5 < sd["jitter"]["cw"] / sd["jitter"]["ccw"] < 2


def test_the_lap_scatter_table_gives_the_kits_figures_beside_the_papers():
    tests = {key: PairedTest(None, 29, None, 0.0, -0.1, 0.1, sd) for key, sd in
             ((("position", "cw"), 0.019), (("position", "ccw"), 0.003),
              (("orientation", "cw"), np.radians(0.2)), (("orientation", "ccw"), np.radians(0.18)))}
    text = tables.format_lap_scatter({"kit": tests}, paper_lap_scatter())
    rows = {tuple(line.split()[:2]): line for line in text.splitlines()[2:]}
    assert "19 mm" in rows["position", "CW"] and "99–106 mm" in rows["position", "CW"]
    assert "0.20 °" in rows["orientation", "CW"] and "2.39–2.41 °" in rows["orientation", "CW"]


@pytest.mark.parametrize("field, value", [("placement_xy", -0.001), ("texture", 0.05), ("gyro_noise", float("nan")),
                                          ("roughness", 0.6)])
def test_a_track_noise_out_of_range_is_refused_by_name(field, value):
    from dataclasses import replace

    from odolab.experiments.steering import TrackNoise
    with pytest.raises(ValueError, match=f"{field} must be"):
        replace(TrackNoise(), **{field: value})
