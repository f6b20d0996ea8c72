"""Fidelity of the simulator: statistics of simulated and real Kinect v1 recordings, side by side.

:mod:`jsl.fidelity.skeleton` measures skeletons (joint placement, tracking jitter and
jumps, tracking states); :mod:`jsl.fidelity.depth` measures depth images.
"""
