"""Readers of real Kinect recordings into :mod:`jsl.core` datasets (``jsl import``)."""
