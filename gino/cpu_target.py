"""The CPU the numerical kernels are compiled for: one fixed, portable target.

numba compiles for the CPU it runs on (``znver4``, ``skylake-avx512``, ...) with all of
its features, so a kernel cache built on one machine is refused on any other (numba keys
every cache entry on the target triple, CPU name and feature string), and the machine code
-- hence the last bits of a result -- depends on the CPU model.  On an x86-64 CPU that has
the x86-64-v3 features (AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE: Intel Haswell of 2013 and
later, every AMD Zen), :func:`select` makes numba compile for ``x86-64-v3`` with no extra
features instead.  Then every such machine runs the same machine code and gets the same
bits, and compiled kernels built elsewhere (the kernel pack of the platform wheel,
:mod:`gino.kernel_pack`) load here.  On the GINO sample eskf, seed-kalman and free-inertial
give results byte-identical to those of the host target (znver4), seed-batch differs in the
last printed digit (bench/RESULTS.md), and the warm run is as fast.

Other CPUs (older x86-64, ARM) keep numba's default, the host CPU: they compile on the
first run as before.  A ``NUMBA_CPU_NAME`` or ``NUMBA_CPU_FEATURES`` set by the user always
wins.  The target is set in the process environment, so it holds for every numba user of
the process and is inherited by its child processes (``gino batch`` workers); a Dask worker
that imported numba before GINO keeps its host target (and may differ in the last bits).

numba reads ``NUMBA_CPU_NAME`` and ``NUMBA_CPU_FEATURES`` from the environment (again at
every compile, so setting its ``config`` attributes would not stick); :func:`select` must
therefore run before numba is imported, and does nothing when numba already is (numba may
have compiled for the host already, and a target switched midway would file host machine
code under the portable target's key).
"""

from __future__ import annotations

import os
import platform
import sys

#: The portable target and the LLVM features it requires of the host (x86-64-v3 and the
#: v2 and baseline levels below it).
PORTABLE_CPU = "x86-64-v3"
REQUIRED_FEATURES = frozenset({
    "cmov", "cx8", "fxsr", "mmx", "sse", "sse2",                             # x86-64
    "cx16", "sahf", "popcnt", "sse3", "sse4.1", "sse4.2", "ssse3",           # v2
    "avx", "avx2", "bmi", "bmi2", "f16c", "fma", "lzcnt", "movbe", "xsave",  # v3
})
_X86_64 = ("x86_64", "amd64")


def host_supports_portable_target() -> bool:
    """True on an x86-64 CPU with every feature of :data:`PORTABLE_CPU` (llvmlite's view
    of the host, the one numba compiles with)."""
    if platform.machine().lower() not in _X86_64:
        return False
    try:
        from llvmlite import binding
        features = binding.get_host_cpu_features()
    except Exception:  # noqa: BLE001 - an unknown host keeps numba's default
        return False
    return all(features.get(name, False) for name in REQUIRED_FEATURES)


def numba_imported() -> bool:
    return "numba" in sys.modules


def select(environ=os.environ) -> str | None:
    """Set the portable target in ``environ`` when it applies (module docstring); the CPU
    name in force for numba afterwards, None for numba's default (the host CPU)."""
    if "NUMBA_CPU_NAME" in environ or "NUMBA_CPU_FEATURES" in environ:
        return environ.get("NUMBA_CPU_NAME")
    if numba_imported():
        return None
    if not host_supports_portable_target():
        return None
    environ["NUMBA_CPU_NAME"] = PORTABLE_CPU
    environ["NUMBA_CPU_FEATURES"] = ""
    return PORTABLE_CPU
