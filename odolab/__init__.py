"""odolab: a teaching kit on odometry calibration of mobile robots.

Physics robots in a top-down pymunk world, their sensors and odometry, the
papers' experiments and calibration methods.  SI units throughout (m, rad, s);
tables and the command line print mm and degrees where the papers do.

The package is layered; each layer imports only the ones above it in this list
(a test checks it): ``kinematics`` (geometry, odometry, legs), ``errors``,
``sensors``, ``tracks``, ``physics``, ``robots``, ``drive``, ``calibration``,
``experiments``, ``recordings``, ``course``, ``cli``.
"""
from odolab.drive import DriveLog
from odolab.errors import CarErrors, DiffDriveErrors, FloorNoise, MeasurementNoise
from odolab.experiments import Setup, line_spin_protocol, run_tests, umbmark_experiment
from odolab.experiments.track import track_protocol
from odolab.kinematics.geometry import CarGeometry, DiffDriveGeometry, LegGeometry
from odolab.physics.world import FloorPatch, World
from odolab.robots.carlike import CarLikeRobot, Steering
from odolab.robots.diffdrive import DiffDriveRobot
from odolab.robots.quadruped import Quadruped

__version__ = "0.1.0"

__all__ = [
    "World", "FloorPatch", "DiffDriveRobot", "CarLikeRobot", "Quadruped", "DiffDriveGeometry",
    "CarGeometry", "LegGeometry", "Steering", "DiffDriveErrors", "CarErrors", "FloorNoise", "MeasurementNoise",
    "DriveLog", "Setup", "run_tests", "line_spin_protocol", "umbmark_experiment", "track_protocol",
]
