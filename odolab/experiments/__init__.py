"""The papers' protocols, run on simulated robots or on recorded data, returning plain results.

* :mod:`~odolab.experiments.diffdrive` — the TwinCAT paper's line and spin tests, UMBmark;
* :mod:`~odolab.experiments.scatter` — how much those tests scatter, beside the paper's tables;
* :mod:`~odolab.experiments.steering` — the car paper's preliminary steering calibration;
* :mod:`~odolab.experiments.laps` — the car-like robot's laps of the stadium track, and its twin's;
* :mod:`~odolab.experiments.track` — the calibration methods judged on those laps (Tables 1–4);
* :mod:`~odolab.experiments.quadruped` — the quadruped's training walks and Tables 2–3;
* :mod:`~odolab.experiments.recorded` — calibration of recorded runs, on held-out runs too.
"""
from odolab.experiments.diffdrive import (
                                          LineSpinResult,
                                          Setup,
                                          TestResult,
                                          Trial,
                                          UMBmarkRun,
                                          drive_once,
                                          line_spin_protocol,
                                          paper_table,
                                          run_tests,
                                          umbmark_experiment,
)

__all__ = ["LineSpinResult", "Setup", "TestResult", "Trial", "UMBmarkRun", "drive_once",
           "line_spin_protocol", "paper_table", "run_tests", "umbmark_experiment"]
