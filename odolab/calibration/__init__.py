"""Calibration methods, one module per family of the papers, all returning one
:class:`~odolab.calibration.result.Calibration`.

A new method is a function in its family's module plus one line in
:mod:`odolab.calibration.registry`; the common tests then check it.
"""
