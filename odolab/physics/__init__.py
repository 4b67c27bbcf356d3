"""The physics: a top-down pymunk world, its bodies read and written in batches, and the
friction-limited contact solvers of wheels and paws.
"""
