"""Physical ranges shared by many declarations (keyword arguments of ``setting``).

Wide enough for any real survey, narrow enough that a typing slip (``1e308``, a time in
milliseconds, a latitude in radians read as degrees) is stopped with the key named.
"""

#: A time on the run clock (s): GPS seconds of week continue past a week boundary, and
#: Unix-like clocks are converted to it, so allow many weeks either way.
TIME_S = dict(lo=-1.0e10, hi=1.0e10)
#: A time offset between two clocks of one run (s): at most a GPS week.
OFFSET_S = dict(lo=-604800.0, hi=604800.0)
LAT_DEG = dict(lo=-90.0, hi=90.0)
LON_DEG = dict(lo=-360.0, hi=360.0)
#: Ellipsoidal height (m): the Dead Sea shore to high-altitude flight.
HEIGHT_M = dict(lo=-1000.0, hi=50000.0)
#: An angle in degrees (roll, heading, a mounting angle: wrapped by the user's convention).
ANGLE_DEG = dict(lo=-360.0, hi=360.0)
PITCH_DEG = dict(lo=-90.0, hi=90.0)
#: A lever arm or antenna coordinate (m).
LEVER_M = dict(lo=-100.0, hi=100.0)
#: A velocity (m/s).
VELOCITY_MPS = dict(lo=-1000.0, hi=1000.0)
#: Sigmas of a position (m), a velocity (m/s) and an angle (deg).
SD_M = dict(lo=0.0, hi=1.0e5, lo_open=True)
SD_MPS = dict(lo=0.0, hi=1000.0, lo_open=True)
SD_DEG = dict(lo=0.0, hi=180.0, lo_open=True)
#: A sample or output rate (Hz).
RATE_HZ = dict(lo=0.0, hi=10000.0)
