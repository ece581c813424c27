"""Symmetric matrices kept as their packed upper triangle (the eskf smoother's nodes)."""

import numpy as np
from numpy.testing import assert_array_equal

from gino.estimation.dense import packed_diagonal, packed_size, put_packed, unpacked


def test_a_packed_symmetric_matrix_unpacks_to_the_same_bits_and_keeps_its_diagonal():
    rng = np.random.default_rng(3)
    n = 24
    A = rng.normal(size=(n, n))
    P = A @ A.T                                   # exactly symmetric
    packed = np.empty((2, packed_size(n)))
    put_packed.py_func(packed[0], P)
    put_packed.py_func(packed[1], 2.0 * P)
    assert packed.shape[1] == 300
    assert_array_equal(unpacked(packed[0], n), P)
    assert_array_equal(packed[0], P[np.triu_indices(n)])
    assert_array_equal(packed_diagonal(packed, n), np.stack([np.diag(P), np.diag(2.0 * P)]))
