import numpy as np
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from gino import rotation as rot


def test_heading_90_maps_body_forward_to_east():
    C_nb = rot.rpy_to_dcm(np.radians([0.0, 0.0, 90.0]))
    assert_allclose(C_nb @ [1, 0, 0], [0, 1, 0], atol=1e-15)


def test_positive_pitch_raises_the_nose():
    C_nb = rot.rpy_to_dcm(np.radians([0.0, 10.0, 0.0]))
    fwd_n = C_nb @ [1, 0, 0]
    assert fwd_n[2] < 0 and fwd_n[0] > 0   # nose up = negative down component


def test_positive_roll_lowers_the_right_wing():
    C_nb = rot.rpy_to_dcm(np.radians([10.0, 0.0, 0.0]))
    right_n = C_nb @ [0, 1, 0]
    assert right_n[2] > 0


def test_hand_checked_combined_dcm():
    r, p, y = np.radians([30.0, 20.0, 10.0])
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    expected = np.array([
        [cp * cy, -cr * sy + sr * sp * cy, sr * sy + cr * sp * cy],
        [cp * sy, cr * cy + sr * sp * sy, -sr * cy + cr * sp * sy],
        [-sp, sr * cp, cr * cp]])
    assert_allclose(rot.rpy_to_dcm([r, p, y]), expected, atol=1e-15)


def test_euler_round_trip_and_heading_range():
    rng = np.random.default_rng(1)
    rpy = np.column_stack([rng.uniform(-np.pi, np.pi, 200), rng.uniform(-1.5, 1.5, 200),
                           rng.uniform(0, 2 * np.pi, 200)])
    back = rot.quat_to_rpy(rot.rpy_to_quat(rpy))
    assert_allclose(back, rpy, atol=1e-10)
    assert rot.quat_to_rpy(rot.rpy_to_quat([0, 0, -0.1]))[2] > 6.0


def test_exact_quaternion_propagation_for_constant_rate():
    q0 = rot.rpy_to_quat(np.radians([5.0, -3.0, 120.0]))
    w = np.array([0.3, -0.2, 0.5])
    q = q0
    for _ in range(100):
        q = rot.propagate_quat(q, w, 0.01)
    expected = (Rotation.from_quat(q0) * Rotation.from_rotvec(w * 1.0)).as_quat()
    assert_allclose(np.abs(np.dot(q, expected)), 1.0, atol=1e-13)


def test_earth_rotation_dcm_turns_ecef_axes_east():
    t = 3600.0
    c = rot.C_ie(t)
    ang = rot.OMEGA_E * t
    assert_allclose(c @ [1, 0, 0], [np.cos(ang), np.sin(ang), 0], atol=1e-15)
    assert_allclose(rot.C_ei(t) @ c, np.eye(3), atol=1e-15)


def test_numba_kernels_agree_with_scipy():
    rng = np.random.default_rng(7)
    for _ in range(50):
        p, q = Rotation.random(2, random_state=rng.integers(1 << 30)).as_quat()
        assert_allclose(rot.quat_mult_kernel(p, q),
                        (Rotation.from_quat(p) * Rotation.from_quat(q)).as_quat() *
                        np.sign(rot.quat_mult_kernel(p, q)[3] *
                                (Rotation.from_quat(p) * Rotation.from_quat(q)).as_quat()[3]),
                        atol=1e-14)
        c = rot.quat_to_dcm_kernel(p)
        assert_allclose(c, Rotation.from_quat(p).as_matrix(), atol=1e-14)
        back = np.array(rot.dcm_quat(c))
        assert_allclose(abs(np.dot(back, p)), 1.0, atol=1e-14)
        phi = rng.normal(size=3) * 10 ** rng.uniform(-12, 0)
        assert_allclose(rot.rotvec_to_quat_kernel(phi), Rotation.from_rotvec(phi).as_quat(),
                        atol=1e-15)


def test_skew_is_the_cross_product():
    a, b = np.array([1.0, 2.0, 3.0]), np.array([-0.5, 0.1, 4.0])
    assert_allclose(rot.skew(a) @ b, np.cross(a, b))
