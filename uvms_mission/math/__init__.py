"""The math of the controller.

Rotations, roll-pitch-yaw, versor lemmas and frame errors (``geometry``); the bells, the
regularized pseudo-inverse, one iCAT level and the chain (``icat``); their Python entry points
for tests, benchmarks and exploring (``reference``). Kernels only, no I/O; it imports ``base``.
"""
