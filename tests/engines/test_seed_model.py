"""State equations of the seed engines: linearisations against finite differences."""

import numpy as np
from numpy.testing import assert_allclose

from gino.earth import llh_to_ecef
from gino.engines.seed_model import (attitude_predicted_error_into, attitude_step,
                                     attitude_transition, coriolis_coefficients, gravity_e,
                                     gravity_gradient, position_step, position_transition,
                                     quat_log_t, rotation_residual)
from gino.rotation import quat_mult_kernel, rotvec_to_quat_kernel


def test_rotation_residual_inverts_the_exponential():
    rng = np.random.default_rng(1)
    q = rotvec_to_quat_kernel(rng.normal(size=3))
    theta = rng.normal(size=3) * 0.3
    assert_allclose(rotation_residual(q, quat_mult_kernel(q, rotvec_to_quat_kernel(theta))),
                    theta, atol=1e-12)
    assert_allclose(quat_log_t(-rotvec_to_quat_kernel(theta)), theta, atol=1e-12)


def test_attitude_transition_is_the_jacobian_of_the_closed_form_step():
    rng = np.random.default_rng(2)
    q = rotvec_to_quat_kernel(rng.normal(size=3))
    w = rng.normal(size=3) * 0.5
    b = rng.normal(size=3) * 1e-4
    dt, phi = 0.01, 0.999
    F = attitude_transition(w, dt, phi)
    q1, w1, b1 = attitude_step(q, w, dt), w.copy(), phi * b
    eps = 1e-6
    for i in range(9):
        d = np.zeros(9)
        d[i] = eps
        qp = quat_mult_kernel(q, rotvec_to_quat_kernel(d[0:3]))
        # error of the propagated perturbed state w.r.t. the propagated nominal
        c = np.empty(9)
        attitude_predicted_error_into(c, qp, w + d[3:6], b + d[6:9], q1, w1, b1, dt, phi)
        assert_allclose(c, F[:, i] * eps, atol=2e-11)


def test_position_transition_is_the_jacobian_of_the_closed_form_step():
    rng = np.random.default_rng(3)
    x = llh_to_ecef(np.array([0.79, 0.16, 150.0]))
    s = np.concatenate([x, rng.normal(size=3) * 10, rng.normal(size=3), rng.normal(size=3)])
    dt, phi = 0.01, 0.9999
    A, B = coriolis_coefficients(dt)
    F = position_transition(A, B, gravity_gradient(x), phi)
    s1 = position_step(s, A, B, gravity_e(x), phi)
    for i in range(12):
        eps = 10.0 if i < 3 else 1e-3
        d = np.zeros(12)
        d[i] = eps
        sp = position_step(s + d, A, B, gravity_e(s[0:3] + d[0:3]), phi)
        assert_allclose(sp - s1, F[:, i] * eps, atol=1e-9 * max(eps, 1.0), rtol=2e-3)
