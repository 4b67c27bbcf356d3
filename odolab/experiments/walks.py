r"""The quadruped paper's walks: its instructions, its tables of walks, and the robot walking them.

He & Chen (``004_6ac88a51e7ec65c6.txt``) write instructions as
{C(x, y, θ), T}: forward and sideways speed in mm/s, turn rate in °/s and a
duration in ms.  :func:`paper_instruction` turns them into SI
:class:`Instruction`\ s; the module's tables hold the paper's walks:

* :data:`TRAINING` — Table 1, twelve walks of 5 s;
* :data:`EXPERIMENT1` — the single instructions of Table 2;
* :data:`EXPERIMENT2` — the sequences Ψ1–Ψ5 of Table 3;
* :data:`MIXED` — walks that move forward, sideways and turn at once, which
  the paper names as its open question.

All walks of one protocol run side by side in one world, each robot far from
the others on its own patchy floor and with its own servo wear: run-to-run
variability that no command can predict.

:func:`walk` walks them in physics (a :class:`WalkLog` each); the protocol that calibrates
on them is :mod:`odolab.experiments.quadruped`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from odolab import tracks
from odolab._validate import Range, bounded, check_range
from odolab.drive import drive
from odolab.kinematics.geometry import NOMINAL_LEGS, LegGeometry
from odolab.kinematics.legs import PAIRS, forward_kinematics, support_pair
from odolab.kinematics.odometry import relative_poses
from odolab.physics.world import FloorPatch, World
from odolab.robots.ideal import IdealQuadruped, IdealWorld
from odolab.robots.quadruped import Quadruped
from odolab.sensors import JOINT_PERIOD, Camera, JointSensors

FLOORS = {"carpet": 0.8, "lino": 0.5, "slippery carpet": 0.25}
"""Named floors and their friction coefficient μ."""
TRUE_LEGS = NOMINAL_LEGS.perturbed(upper=-0.03, lower=0.08, zero=(0.05, 0.0, -0.06))
"""The default true legs: upper legs 3 % short, lower legs 8 % long, rotator and
knee zeros off by +0.05 and −0.06 rad: what the calibration has to find."""
SETTLE = 1.0
"""Time (s) the robot is given to stop after its last instruction before it is measured."""


@dataclass(frozen=True)
class Instruction:
    """One walk instruction: a command (vx m/s, vy m/s, ω rad/s) held for ``duration`` s."""

    command: tuple
    duration: float

    def __post_init__(self):
        """The command as three floats; the duration in (0, 120] s."""
        object.__setattr__(self, "command", tuple(float(c) for c in self.command))
        check_range("duration", self.duration, 0.0, 120.0, low_open=True, unit="s")


def paper_instruction(command, duration_ms):
    """{C(x mm/s, y mm/s, θ °/s), T ms} as an :class:`Instruction` in SI units."""
    x, y, th = command
    return Instruction((x / 1000.0, y / 1000.0, np.radians(th)), duration_ms / 1000.0)


def paper_sequence(*items):
    """Instructions from ((x mm/s, y mm/s, θ °/s), T ms) pairs, as the paper writes them."""
    return tuple(paper_instruction(c, t) for c, t in items)


TRAINING = tuple(
    (f"{kind} {c}", paper_sequence((c, 5000)))
    for kind, c, n in (("forward", (200, 0, 0), 2), ("forward", (300, 0, 0), 2),
                       ("backward", (-250, 0, 0), 2), ("sidewalk", (0, 200, 0), 2),
                       ("rotation", (0, 0, 130), 2), ("rotation", (0, 0, 180), 2))
    for _ in range(n)
)
"""Table 1: (name, sequence) of the twelve training walks, T = 5 s each."""
EXPERIMENT1 = tuple(
    (f"{{{c}, {t}}}", paper_sequence((c, t)))
    for c, t, n in (((300, 0, 0), 6000, 2), ((300, 0, 60), 6000, 2), ((-250, 0, 0), 6000, 2),
                    ((0, 200, 0), 4000, 2), ((0, 0, 130), 4000, 3))
    for _ in range(n)
)
"""Table 2's single instructions, each run two or three times."""
_EXPERIMENT2 = (
    ("Ψ1", paper_sequence(((150, 0, 0), 500), ((200, 0, 0), 500), ((250, 0, 0), 500), ((300, 0, 0), 500))),
    ("Ψ2", paper_sequence(((300, 0, 0), 1000), ((250, 0, 0), 500), ((200, 0, 0), 500), ((150, 0, 0), 500))),
    ("Ψ3", paper_sequence(((0, 0, 100), 500), ((0, 0, 130), 500), ((0, 0, 160), 500), ((0, 0, 190), 500))),
    ("Ψ4", paper_sequence(((0, 0, 200), 1000), ((0, 0, 170), 500), ((0, 0, 140), 500), ((0, 0, 110), 500))),
    ("Ψ5", paper_sequence(((200, 0, 0), 2000), ((200, 0, 60), 2000), ((200, 0, 0), 2000), ((200, 0, -60), 2000))),
)
EXPERIMENT2 = _EXPERIMENT2 + _EXPERIMENT2
"""Table 3's sequences, each walked twice.  Ψ2 is cut off in the text; the paper's own GT04 reading
(600 mm) is what {300, 1000}, {250, 500}, {200, 500}, {150, 500} integrate to,
so that is the reading used here (see the notebook)."""
_MIXED = (
    ("forward + sideways", paper_sequence(((200, 100, 0), 4000))),
    ("backward + turn", paper_sequence(((-150, 0, -40), 4000))),
    ("zig-zag", paper_sequence(((150, 100, 0), 1000), ((150, -100, 0), 1000), ((150, 100, 0), 1000),
                     ((150, -100, 0), 1000))),
)
MIXED = _MIXED + _MIXED
"""Mixed motions, walked twice each."""


FLOOR_MU = Range(0.0, 2.0, low_open=True)
"""The friction coefficients a floor may have."""


def floor_mu(floor):
    """μ of a named floor (see :data:`FLOORS`) or of a number in (0, 2]."""
    if isinstance(floor, str):
        if floor not in FLOORS:
            raise ValueError(f"floor must be one of {sorted(FLOORS)} or a friction coefficient, got {floor!r}")
        return FLOORS[floor]
    return FLOOR_MU.check("floor_mu", floor)


@dataclass(frozen=True)
@bounded(patch_size=Range(0.05, 5.0, "m"), roughness=Range(0.0, 0.5), joint_resolution=Range(0.0, 0.05, "rad"),
         joint_noise=Range(0.0, 0.05, "rad"), camera_xy=Range(0.0, 0.2, "m"), camera_theta=Range(0.0, 0.5, "rad"),
         dt=Range(0.0, JOINT_PERIOD, "s", low_open=True), backlash=Range(0.0, 0.1, "rad"),
         knee_twist=Range(-0.3, 0.3, "rad"))
class WalkSetup:
    """The simulated lab: floor, true legs, servo wear and sensors (SI units).

    ``floor`` is a name in :data:`FLOORS` or a μ; around each robot's start lie
    ``patches`` squares of ``patch_size`` m whose μ is the floor's times a
    factor drawn from ``patch_factor``.  Each walk's servo wear is drawn from
    ``wear``.  ``joint_resolution``/``joint_noise`` (rad) describe the joint
    sensors, ``camera_xy`` (m) and ``camera_theta`` (rad) the overhead camera.
    ``backlash`` (rad) is the play of each joint's gearbox: the joint sensor sits on the
    motor side, so it reads the leg's angle off by half the play, in the direction the
    joint is moving — something the leg model that MBO fits (a fixed zero offset per
    joint) cannot represent.  ``knee_twist`` (rad) turns every knee's axis about its
    upper leg (see :mod:`odolab.kinematics.legs`): a bent knee then also moves the paw
    sideways, a term the 15-parameter triangle model lacks too.
    """

    floor: object = "carpet"
    legs: LegGeometry = TRUE_LEGS
    wear: tuple = (0.7, 1.0)
    patches: int = 12
    patch_size: float = 0.5
    patch_factor: tuple = (0.4, 1.0)
    roughness: float = 0.1
    joint_resolution: float = 0.001
    joint_noise: float = 0.002
    camera_xy: float = 0.02
    camera_theta: float = float(np.radians(5.0))
    dt: float = 0.004
    backlash: float = 0.01
    knee_twist: float = 0.08

    def __post_init__(self):
        """Check what ``bounded`` cannot: the floor, the legs, the two intervals and the step."""
        floor_mu(self.floor)
        if not isinstance(self.legs, LegGeometry):
            raise ValueError(f"legs must be a LegGeometry, got {self.legs!r}")
        lo, hi = self.wear
        check_range("wear low", lo, 0.5, 1.0, low_open=True)
        check_range("wear high", hi, lo, 1.0)
        lo, hi = self.patch_factor
        check_range("patch_factor low", lo, 0.0, 1.0, low_open=True)
        check_range("patch_factor high", hi, lo, 2.0)
        periods = JOINT_PERIOD / self.dt
        if abs(periods - round(periods)) > 1e-9:
            raise ValueError(f"dt must divide the joint sensors' period {JOINT_PERIOD} s, got {self.dt!r}")

    @property
    def mu(self):
        """The floor's friction coefficient (a named floor's, or the number given)."""
        return floor_mu(self.floor)


@dataclass(frozen=True)
class WalkLog:
    """One recorded walk, sampled every :data:`~odolab.sensors.JOINT_PERIOD` s.

    ``angles`` (N, 4, 3) joint readings (rad); ``engine_speed`` and ``command``
    (N, 3) the engine's internal twist and the command (m/s, rad/s); ``pose``
    (N, 3) the true pose in the start frame (m, rad); ``measured`` the camera's
    reading of the final displacement (m, rad).
    """

    name: str
    instructions: tuple
    angles: np.ndarray = field(repr=False)
    engine_speed: np.ndarray = field(repr=False)
    command: np.ndarray = field(repr=False)
    pose: np.ndarray = field(repr=False)
    measured: np.ndarray
    wear: float

    @property
    def true(self):
        """True final displacement (x m, y m, θ rad) in the start frame."""
        return self.pose[-1]


def _patches(rng, centre, setup):
    mu = setup.mu
    out = []
    for _ in range(setup.patches):
        x, y = centre + rng.uniform(-1.5, 1.5, 2)
        half = setup.patch_size / 2
        out.append(FloorPatch(x - half, y - half, x + half, y + half, mu * rng.uniform(*setup.patch_factor)))
    return out


def _schedule(instructions):
    """Start times (s) of each instruction, and the end of the last."""
    return np.cumsum([0.0] + [i.duration for i in instructions])


def _samples(duration):
    """Joint-sensor samples of a walk of ``duration`` s and its :data:`SETTLE` time."""
    return int(round((duration + SETTLE) / JOINT_PERIOD)) + 1


def program(instructions):
    """The instructions as a drive program: each a timed ``"walk"`` segment, then standing still
    until the camera looks, :data:`SETTLE` s later (in whole joint-sensor periods).
    """
    duration = _schedule(instructions)[-1]
    stand = (_samples(duration) - 1) * JOINT_PERIOD - duration
    return (*(tracks.Segment("walk", i.duration, twist=i.command) for i in instructions), tracks.Segment("walk", stand))


def ideal_angles(instructions, setup=WalkSetup()):
    """The joint angles (N, 4, 3) in rad the walking engine commands for ``instructions``,
    sampled as :func:`walk` samples the joint sensors: what an ideal quadruped's joints read.

    The quadruped's ideal twin (:class:`~odolab.robots.ideal.IdealQuadruped`, the same computer)
    walks them, with servos that hold the engine's targets exactly and paws that never slip.
    The engine knows only the nominal legs, so these angles are the same for any true legs; the
    twin's path with legs L is ``mbo.path(L, angles)`` — the triangle model MBO fits (no knee
    twist, no gearbox play): a millisecond per new leg geometry, for a live preview.
    """
    world = IdealWorld(setup.dt)
    (log,) = drive([IdealQuadruped(world)], [program(instructions)], sensors=JointSensors(world.rng, 0.0, 0.0))
    return log.angles


def walk(sequences, setup=WalkSetup(), seed=0, progress=False):
    r"""Walk every (name, instructions) of ``sequences`` side by side; return :class:`WalkLog`\ s.

    Each robot starts at rest at its own spot, follows its instructions, is
    told to stop, and is measured by the camera :data:`SETTLE` s later.
    """
    rng = np.random.default_rng(seed)
    centres = [np.array([20.0 * i, 0.0]) for i in range(len(sequences))]
    patches = [p for c in centres for p in _patches(rng, c, setup)]
    world = World(dt=setup.dt, mu=setup.mu, patches=patches, roughness=setup.roughness,
                  seed=int(rng.integers(2**32)))
    wear = rng.uniform(*setup.wear, len(sequences))
    robots = [Quadruped(world, tuple(c), legs=setup.legs, wear=float(w), knee_twist=setup.knee_twist,
                        backlash=setup.backlash) for c, w in zip(centres, wear, strict=True)]
    sensors = JointSensors(world.rng, setup.joint_resolution, setup.joint_noise)
    records = drive(robots, [program(instr) for _, instr in sequences], sensors=sensors, progress=progress)
    camera = Camera(world.rng, setup.camera_xy, setup.camera_theta)
    logs = []
    for (name, instr), record, w in zip(sequences, records, wear, strict=True):
        end = _samples(_schedule(instr)[-1])
        pose = relative_poses(record.pose[:end])
        logs.append(WalkLog(name, instr, record.angles[:end], record.engine_speed[:end], record.command[:end],
                            pose, camera.read(pose[-1]), float(w)))
    return logs


def footprints(log, setup=WalkSetup()):
    """Where the support paws stood: one (x, y) per support paw and stance phase, in m in the
    walk's start frame (true legs, true trunk pose), and the pair (0: FL + HR, 1: FR + HL).

    Each stance phase is shown at its middle reading; standing still (all four paws down)
    has no support pair and is left out.
    """
    paws = forward_kinematics(setup.legs.to_vector(), log.angles, setup.knee_twist)      # body frame
    pair = support_pair(paws)
    walking = np.any(log.engine_speed != 0.0, axis=1)
    change = np.flatnonzero(np.diff(pair) != 0) + 1
    phases = np.split(np.arange(len(pair)), change)
    middles = np.array([p[len(p) // 2] for p in phases if walking[p].all() and len(p) > 2], dtype=int)
    legs = np.array(PAIRS)[pair[middles]]                                             # (M, 2)
    local = np.take_along_axis(paws[middles, :, :2], legs[..., None], axis=1)         # (M, 2, 2)
    pose = log.pose[middles]
    c, s = np.cos(pose[:, 2])[:, None], np.sin(pose[:, 2])[:, None]
    world = np.stack([pose[:, None, 0] + c * local[..., 0] - s * local[..., 1],
                      pose[:, None, 1] + s * local[..., 0] + c * local[..., 1]], axis=-1)
    return world.reshape(-1, 2), np.repeat(pair[middles], 2)


def walk_shift(logs, others):
    """How far the same walks ended apart in two runs (e.g. two solver settings): the RMS and the
    largest difference of their true final positions (mm) and the RMS of their headings (°), as
    {"rms_mm", "max_mm", "heading_rms_deg"}.
    """
    a, b = (np.array([log.true for log in runs]) for runs in (logs, others))
    if a.shape != b.shape or a.size == 0:
        raise ValueError(f"need the same walks twice, got {len(a)} and {len(b)}")
    d = (b - a) * [1000.0, 1000.0, 180.0 / np.pi]                     # mm, mm, °
    return {"rms_mm": float(np.sqrt((d[:, :2] ** 2).sum(axis=1).mean())), "max_mm": float(np.hypot(*d[:, :2].T).max()),
            "heading_rms_deg": float(np.sqrt((d[:, 2] ** 2).mean()))}
