"""Rendering: world building, camera model, ISP/exposure and ground truth.

The only subpackage that imports pybullet. ``camera``, ``exposure``, ``flicker`` and ``isp`` are pure
numpy/OpenCV so that the HD-map selector and tests can use them without a renderer.
"""
