"""The car's laps of the stadium track (paper ``001``): driven in physics, or the twin's slip-free lap.

:func:`track_runs` drives N laps CW and N laps CCW, all cars in one world, open loop, with
non-systematic noise (placement, floor bumps, servo jitter, Stargazer, gyro); the Stargazer
reads each car standing at the start and at the end (a :class:`TrackRun` each).
:func:`no_slip_lap` is the same lap driven by the ideal twin, segment by segment.
What the runs give the calibration methods is in :mod:`odolab.experiments.track`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from odolab import tracks
from odolab._validate import check_positive_int, check_range
from odolab.drive import DriveLog, drive
from odolab.experiments.steering import DT, SPACING, SWEEPS, noise_setting
from odolab.kinematics import odometry
from odolab.kinematics.geometry import CarGeometry
from odolab.kinematics.odometry import in_start_frame, wrap_angle
from odolab.physics.world import World
from odolab.robots.carlike import SERVO_SETTLE, CarLikeRobot, Steering, response, steering_angle
from odolab.robots.ideal import IdealCar, IdealWorld
from odolab.sensors import INCREMENTS_PER_REV_CAR, Gyro, Stargazer


@dataclass(frozen=True)
class TrackRun:
    """One lap: its direction, log, the Stargazer's start and end readings (m, rad), and its track.

    The readings are relative to ``origin``, the car's own slot in the shared world (the
    log's poses are in the world frame: subtract ``origin`` to compare them).  ``straight``,
    ``radius`` (m) and ``speed`` (m/s) are the stadium it drove: :attr:`program`.
    """

    direction: str
    log: DriveLog
    start: np.ndarray
    end: np.ndarray
    origin: np.ndarray
    straight: float
    radius: float
    speed: float

    @property
    def program(self):
        """The lap's program, :func:`~odolab.tracks.stadium` (segments)."""
        return tracks.stadium(self.straight, self.radius, self.direction, self.speed)


def track_of(runs, straight=None, radius=None):
    """The stadium's straight and radius (m) that ``runs`` (TrackRuns) were driven on; a value
    given must be theirs (a fit told another track than its laps' would be silently wrong).
    """
    runs = list(runs)
    if not runs:
        raise ValueError("need at least one run")
    own = {(r.straight, r.radius) for r in runs}
    if len(own) > 1:
        raise ValueError(f"the runs were driven on different tracks (straight, radius): {sorted(own)}")
    (track,) = own
    for name, given, value in (("straight", straight, track[0]), ("radius", radius, track[1])):
        if given is not None and given != value:
            raise ValueError(f"{name} must be the runs' own {value} m, got {given}")
    return track

def check_reach(radius, geometry, steering):
    """Return ``radius`` (m) if the car can drive a bend that tight, else raise: the servo's largest
    angle both ways is its gain less its offset (rad), so the tightest bend is wheelbase / tan(that)
    (0.64 m for the paper's car).  A tighter track would leave the car on a wider circle than its
    computer drives, and each lap would turn far short of 360°.
    """
    reach = steering.gain - abs(steering.offset)
    if reach <= 0:
        raise ValueError(f"steering offset must be smaller than its gain {steering.gain} rad, got {steering.offset}")
    return check_range("radius", radius, geometry.wheelbase / np.tan(reach), tracks.STADIUM["radius"].high, unit="m")


def track_runs(true, nominal=CarGeometry(), *, steering=Steering(), belief=None, straight=1.5,
               radius=0.75, runs=30, speed=1.0, noise="default", seed=0, progress=False, model="physics"):
    """Drive ``runs`` laps each way (all cars in one world); return CW runs then CCW runs.

    ``model="kinematic"`` drives the ideal twins of :mod:`odolab.robots.ideal` (the same
    computer; steering reached at once, no slip) instead.
    """
    if model not in ("physics", "kinematic"):
        raise ValueError(f"model must be 'physics' or 'kinematic', got {model!r}")
    check_positive_int("runs", runs, 500)
    tracks.STADIUM["speed"].check("speed", speed)
    check_reach(radius, true, steering)
    noise = noise_setting(noise)
    belief = steering if belief is None else belief
    world = (World(dt=DT, roughness=noise.roughness, seed=seed, texture=noise.texture, sweeps=SWEEPS)
             if model == "physics"
             else IdealWorld(DT, seed))
    rng = world.rng
    robot = CarLikeRobot if model == "physics" else IdealCar
    directions = ["cw"] * runs + ["ccw"] * runs
    cars, starts = [], []
    for i, d in enumerate(directions):
        jitter = rng.normal(0.0, 1.0, 3) * [noise.placement_xy, noise.placement_xy, noise.placement_theta]
        heading = (np.pi if d == "cw" else 0.0) + jitter[2]
        true_steer = Steering(steering.gain, steering.offset + rng.normal(0.0, 1.0) * noise.steer_jitter,
                              steering.rate, steering.torque)
        starts.append((jitter[0], SPACING * i + jitter[1], heading))
        cars.append(robot(world, nominal, true, true_steer, position=starts[-1][:2], heading=heading))
    programs = [tracks.stadium(straight, radius, d, speed) for d in directions]
    logs = drive(cars, programs, increments_per_rev=INCREMENTS_PER_REV_CAR, steering_belief=belief,
                 gyro=Gyro(rng, noise.gyro_bias, noise.gyro_noise), progress=progress)
    sg = Stargazer(rng, noise.stargazer_xy, noise.stargazer_theta)
    origin = np.array([[0.0, SPACING * i, 0.0] for i in range(len(directions))])
    starts = sg.read(np.array([log.pose[0] for log in logs])) - origin
    ends = sg.read(np.array([log.pose[-1] for log in logs])) - origin
    return [TrackRun(d, log, s, e, o, straight, radius, speed)
            for d, log, s, e, o in zip(directions, logs, starts, ends, origin, strict=True)]


def segment_overruns(run):
    """How far (m, by its odometry) a lap went past the end of each segment of its program.

    The computer ends a segment on the first 10 ms cycle its odometry has gone the segment's
    length and counts what that cycle went past it toward the next segment, and after the
    last one the car brakes to a stop (the program's settling pause): each segment is driven
    a little long or short, by less than a cycle's travel, the last long by the braking.
    From one lap's log (a :class:`TrackRun`), for :func:`no_slip_lap`.
    """
    od = run.log.odometry
    travelled = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(od[:, :2], axis=0).T))])
    program = run.program[:-1]
    overruns, start = [], 0
    for seg in program[:-1]:
        end = int(np.argmax(travelled - travelled[start] >= seg.amount))
        overruns.append(travelled[end] - travelled[start] - seg.amount)
        start = end
    overruns.append(travelled[-1] - travelled[start] - program[-1].amount)
    return np.array(overruns)


def no_slip_lap(true, nominal=CarGeometry(), *, steering=Steering(), belief=None, straight=1.5, radius=0.75,
                direction="ccw", overruns=None, step=0.02, believed=False, speed=1.0):
    """The ideal twin's lap segment by segment: its true path (n, 3) from the start, in m and rad
    — or, with ``believed=True``, the path its odometry (the nominal geometry) computes.

    On the no-slip twin (:class:`~odolab.robots.ideal.IdealCar`) the steering is open loop, so
    each segment of :func:`~odolab.tracks.stadium` is an arc of the true curvature the servo
    gives, κ = tan δ_true(u) / L, u the command the computer derives from ``belief``; only the
    arc's length depends on the wheels: the computer ends it when its odometry has gone the
    segment's length (plus its ``overruns``, from :func:`segment_overruns`; the last one is
    the braking, on the last bend: the settling pause holds the steering).  Between arcs the computer turns in
    early (:meth:`~odolab.robots.carlike.CarComputer.command`), the servo slews at its rate and
    the path's curvature lags it by the servo's settling (:data:`~odolab.robots.carlike.SERVO_SETTLE`):
    the steering angle is a ramp along the path, its curvature a first-order lag of the ramp's
    (at ``speed`` m/s).
    Per true metre of curvature κ the rear wheels roll 1 ± κT/2 (T the true tread) and the
    encoders, read with the nominal diameters, say r_R(1 + κT/2) and r_L(1 − κT/2), r = D_n/D:
    the odometry goes f = [r_R(1 + κT/2) + r_L(1 − κT/2)] / 2 and turns
    [r_R(1 + κT/2) − r_L(1 − κT/2)] / T_n.  With the overruns of one twin lap of the same speed
    it follows the twin's lap, in a millisecond instead of a lap of control cycles: a live preview.
    At the corners of the track app's sliders (tread ±6 %, wheels ±4 %, servo offset ±3°) its path
    stays within 10 mm of the twin's at 0.3 m/s, 21 mm at 1 m/s and 55 mm at 2 to 3.5 m/s (its
    end within 10 mm, 33 mm and 77 mm), where the servo's slew and the lag take a larger share of
    each bend; the apps tell, beside each run, how far the preview ends from the physics.
    The twin's tyres do not slip: give it a ``belief`` without the slip term
    (``dataclasses.replace(belief, slip=0.0)``) to preview a car that steers for its slip.
    ``step`` (m) spaces the points.
    """
    from scipy.signal import lfilter  # here, not at import: scipy.signal costs 0.7 s to import

    belief = steering if belief is None else belief
    program = tracks.stadium(straight, radius, direction)
    overruns = np.zeros(len(program) - 1) if overruns is None else np.asarray(overruns, dtype=float)
    amounts = np.array([seg.amount for seg in program[:-1]] + [0.0])
    amounts[:-2] += overruns[:-1]                                       # each segment's last cycle
    amounts[-1] = overruns[-1]                                          # the braking after the lap
    r_right = nominal.right_wheel_diameter / true.right_wheel_diameter
    r_left = nominal.left_wheel_diameter / true.left_wheel_diameter

    def odometry_per_metre(kappa):
        right, left = r_right * (1 + kappa * true.tread / 2), r_left * (1 - kappa * true.tread / 2)
        return (right + left) / 2, (right - left) / nominal.tread

    curvatures = np.array([seg.curvature for seg in program[:-1]] + [program[-2].curvature])   # braking: the last bend
    believed_angle = steering_angle(curvatures, speed, nominal.wheelbase, belief.slip)
    angle = steering.angle(belief.command(believed_angle))                     # the true servo's δ
    kappa_arc = np.tan(angle) / true.wheelbase                                  # bicycle model: κ = tan δ / L
    lengths = amounts / odometry_per_metre(kappa_arc)[0]                         # true metres: odometry's f
    junction = np.cumsum(lengths)[:-2]                                          # where the arcs meet (true m)
    # the turn-in: the computer's, timed within its control cycle (CarComputer._anticipated)
    travel = np.abs(np.diff(np.arctan(nominal.wheelbase * curvatures[:-1])))
    lead = speed * (travel / belief.rate / 2 + response(speed, belief.slip))
    width = speed * np.maximum(np.abs(np.diff(angle[:-1])) / steering.rate, 1e-9)        # the servo's slew
    moving = lengths[:-1].sum()
    n = max(2, int(np.ceil(moving / step)))
    s = (np.arange(n) + 0.5) * moving / n
    ramps = np.clip((s[:, None] - (junction - lead)) / width, 0.0, 1.0)        # (n, junctions)
    servo = np.tan(angle[0] + ramps @ np.diff(angle[:-1])) / true.wheelbase     # the servo's curvature
    a = np.exp(-moving / n / (speed * SERVO_SETTLE))
    kappa, _ = lfilter([1 - a], [1, -a], servo, zi=[a * servo[0]])              # κ' = (κ_servo − κ) / (v τ)
    kappa = np.append(kappa, kappa_arc[-1])
    ds = np.append(np.full(n, moving / n), lengths[-1])                         # and the braking
    if believed:
        forward, turn = odometry_per_metre(kappa)
        dx, dth = forward * ds, turn * ds
    else:
        dx, dth = ds, kappa * ds
    heading0 = np.pi if direction == "cw" else 0.0
    return odometry.integrate(dx + dth / 2, dx - dth / 2, 1.0, "arc", start=(0.0, 0.0, heading0))


def lap_turn(direction):
    """A whole lap's heading change (rad): −2π CW, +2π CCW."""
    return -2 * np.pi if direction == "cw" else 2 * np.pi


def to_track_frame(run, xy):
    """Points (…, 2) in the track frame: origin at the run's start, CCW laps along +x, CW along −x."""
    heading0 = np.pi if run.direction == "cw" else 0.0
    return in_start_frame(xy, (*run.start[:2], run.start[2] - heading0))


def true_turn(run, source="stargazer"):
    """The lap's true heading change (rad): from the Stargazer's two readings, or the gyro."""
    if source == "gyro":
        return float(np.sum(run.log.gyro[1:] * np.diff(run.log.time)))      # sample k: rate over (t_k-1, t_k]
    if source != "stargazer":
        raise ValueError(f"source must be 'stargazer' or 'gyro', got {source!r}")
    return float(lap_turn(run.direction) + wrap_angle(run.end[2] - run.start[2] - lap_turn(run.direction)))
