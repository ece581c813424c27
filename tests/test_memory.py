import platform
import subprocess
import sys

import numpy as np
import pytest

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


_REALLOCATE = """
import resource, sys
import numpy as np
from gino.memory import keep_freed_memory, use_small_pages
use_small_pages()
if sys.argv[1] == "keep":
    assert keep_freed_memory()
a = np.ones(2 ** 24)
del a
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
b = np.ones(2 ** 24)
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="mallopt is glibc's")
def test_keep_freed_memory_serves_a_new_array_from_freed_pages_without_faulting_them_again():
    def faults(mode):
        out = subprocess.run([sys.executable, "-c", _REALLOCATE, mode], capture_output=True,
                             text=True, check=True)
        return int(out.stdout)

    pages = 2 ** 24 * 8 // 4096  # the 128 MB array
    assert faults("default") > 0.9 * pages
    assert faults("keep") < 0.01 * pages
