"""GINO - GPS/IMU Navigation and Orientation: INS/GNSS post-processing for mobile mapping.

Conventions used everywhere in the package
------------------------------------------
Frames: ``i`` inertial (coincides with ECEF at the start epoch), ``e`` ECEF/WGS84, ``n``
local north-east-down, ``b`` IMU body (forward-right-down), ``v`` vehicle (three-antenna
frame).  Vectors are named ``name_frame`` (``vel_n``, ``f_b``, ``lever_b``); a DCM ``C_ab``
maps frame ``b`` to ``a`` (``v_a = C_ab @ v_b``); quaternions are scalar-last and compose
like DCMs.

Units: SI and radians inside the package; degrees, deg/h, mGal and ppm only in run files,
file formats and the GUI, converted once through :mod:`gino.units`.

Time: float64 seconds on one clock per run (GPS seconds of week by default).

Euler angles: roll, pitch, heading of ``C_nb`` (ZYX), heading from north, clockwise, in
[0, 360) degrees at the boundaries.

The core never imports Qt; long routines take ``progress(fraction, message)`` and
``should_stop()`` callbacks; errors are :mod:`gino.errors` exceptions.  The compiled
kernels are compiled for a portable CPU target (:mod:`gino.cpu_target`), kept where
:mod:`gino.kernel_cache` finds a writable folder, and come precompiled with the platform
wheel (:mod:`gino.kernel_pack`).
"""

from . import cpu_target

cpu_target.select()         # before numba is imported

from . import kernel_cache, kernel_pack  # noqa: E402

kernel_cache.install()      # before any kernel is defined
kernel_pack.unpack()        # the platform wheel's compiled kernels, at the first start

from .errors import GinoError  # noqa: E402
from .types import (GnssData, ImuData, ImuErrorModel, InitialState,  # noqa: E402
                    StaticWindow, Trajectory)

__version__ = "0.1.0"

__all__ = ["GinoError", "GnssData", "ImuData", "ImuErrorModel", "InitialState",
           "StaticWindow", "Trajectory", "__version__"]
