"""The hand-written quaternion hot path agrees with scipy's Rotation, and Euler angles never fail."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from bench.physics import attitude as att

angles = st.floats(-math.pi, math.pi, allow_nan=False)
vectors = st.tuples(*[st.floats(-3.0, 3.0, allow_nan=False)] * 3)


def to_scipy(q: att.Quaternion) -> Rotation:
    w, x, y, z = q
    return Rotation.from_quat([x, y, z, w])


@given(vectors, vectors)
def test_product_and_exponential_match_scipy(a, b):
    qa, qb = att.from_rotation_vector(*a), att.from_rotation_vector(*b)
    expected = Rotation.from_rotvec(a) * Rotation.from_rotvec(b)
    got = to_scipy(att.multiply(qa, qb))
    assert (got.inv() * expected).magnitude() < 1e-12


@given(vectors, vectors)
def test_rotate_matches_scipy(r, v):
    q = att.from_rotation_vector(*r)
    np.testing.assert_allclose(att.rotate(q, v), Rotation.from_rotvec(r).apply(v), atol=1e-12)


@given(angles, st.floats(-1.5, 1.5), angles)
def test_euler_round_trip_in_project_convention(heading, pitch, roll):
    q = att.from_euler(heading, pitch, roll)
    assert (to_scipy(q).inv() * Rotation.from_euler("ZYX", [heading, pitch, roll])).magnitude() < 1e-12
    e = att.to_euler(q)
    assert abs(att.wrap_pi(e.heading - heading)) < 1e-9
    assert abs(e.pitch - pitch) < 1e-9
    assert abs(att.wrap_pi(e.roll - roll)) < 1e-9
    assert 0.0 <= e.heading < 2 * math.pi


@given(angles, st.sampled_from([-1.0, 1.0]), angles, st.floats(-1e-5, 1e-5))
def test_gimbal_lock_is_flagged_and_finite(heading, sign, roll, offset):
    e = att.to_euler(att.from_euler(heading, sign * math.pi / 2 + offset, roll))
    assert e.gimbal_lock
    assert all(math.isfinite(v) for v in (e.heading, e.pitch, e.roll))
    # the attitude is still right: rebuilding it from the reported angles gives the same rotation
    rebuilt = att.from_euler(e.heading, e.pitch, e.roll)
    original = att.from_euler(heading, sign * math.pi / 2 + offset, roll)
    assert (to_scipy(rebuilt).inv() * to_scipy(original)).magnitude() < 1e-4


def test_small_angle_exponential_keeps_unit_norm():
    q = att.from_rotation_vector(1e-7, -2e-7, 3e-7)
    assert abs(att.norm(q) - 1.0) < 1e-15
