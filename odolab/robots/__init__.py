"""The robots, each with its own onboard computer, and their ideal kinematic twins.

A new robot is a module here: its bodies (in a :class:`~odolab.physics.world.World`),
its ``Computer`` (a :class:`~odolab.robots.computer.Computer`), and its geometry in
:mod:`odolab.kinematics.geometry`.
"""
