import numpy as np

from gino.memory import empty, huge_page_switch, use_small_pages


def test_empty_gives_a_writable_float64_c_array_of_the_shape():
    a = empty((4, 3, 2))
    assert a.shape == (4, 3, 2) and a.dtype == np.float64 and a.flags.c_contiguous
    a[...] = 1.5
    assert a.sum() == 4 * 3 * 2 * 1.5
    assert empty(5).shape == (5,)
    assert empty(np.int64(3)).shape == (3,)
    assert empty((np.int64(2), 3)).shape == (2, 3)


def test_use_small_pages_turns_numpy_huge_page_requests_off():
    switch = huge_page_switch()
    assert switch is not None  # numpy >= 1.20 has it
    before = switch(True)
    try:
        use_small_pages()
        assert switch(False) is False
    finally:
        switch(before)
