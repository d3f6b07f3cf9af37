"""Coning and sculling: block increments against a brute-force integration of the same motion."""

import numpy as np
from scipy.spatial.transform import Rotation

from bench.gyrocompass.increments import block_increments


def coning_motion(n: int, dt: float):
    """Sample increments and the exact block result of a coning motion (the classic worst case)."""
    t = np.arange(n + 1) * dt
    cone = 0.02
    freq = 2 * np.pi * 2.0
    attitude = Rotation.from_rotvec(np.column_stack([cone * np.cos(freq * t), cone * np.sin(freq * t), 0 * t]))
    dtheta = (attitude[:-1].inv() * attitude[1:]).as_rotvec()
    force_ref = np.array([0.3, -0.2, -9.8])  # specific force fixed in the reference frame
    f_body = attitude.inv().apply(force_ref)
    dv = 0.5 * (f_body[:-1] + f_body[1:]) * dt
    return attitude, dtheta, dv, force_ref


def test_block_rotation_matches_the_true_rotation():
    attitude, dtheta, dv, _ = coning_motion(10, 0.01)
    rotation, _ = block_increments(dtheta, dv, 10)
    exact = (attitude[0].inv() * attitude[-1]).as_rotvec()
    naive_error = np.linalg.norm(dtheta.sum(axis=0) - exact)
    error = np.linalg.norm(rotation[0] - exact)
    assert error < 0.05 * naive_error


def test_block_velocity_matches_the_integral_in_the_start_frame():
    attitude, dtheta, dv, force_ref = coning_motion(10, 0.01)
    _, velocity = block_increments(dtheta, dv, 10)
    exact = attitude[0].inv().apply(force_ref) * 0.1   # the force is constant in the reference frame
    naive_error = np.linalg.norm(dv.sum(axis=0) - exact)
    assert np.linalg.norm(velocity[0] - exact) < 0.05 * naive_error


def test_constant_axis_rotation_is_exact():
    dtheta = np.tile([0.0, 0.0, 0.01], (20, 1))
    rotation, _ = block_increments(dtheta, np.zeros((20, 3)), 10)
    np.testing.assert_allclose(rotation, [[0, 0, 0.1], [0, 0, 0.1]], atol=1e-15)
