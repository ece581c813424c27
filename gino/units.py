"""Named unit conversions, used only at the boundaries (run files, file formats, GUI).

Inside ``gino`` everything is SI and radians.  Multiply a value in the named unit by the
constant to get SI; divide an SI value by it to get the named unit.
"""

from __future__ import annotations

import math

DEG = math.pi / 180.0                       #: degree -> rad
DEG_H = DEG / 3600.0                        #: deg/h -> rad/s
DEG_S = DEG                                 #: deg/s -> rad/s
DEG_SQRTH = DEG / 60.0                      #: deg/sqrt(h) -> rad/sqrt(s)
DEG_H_SQRTHZ = DEG_H                        #: deg/h/sqrt(Hz) -> rad/s/sqrt(Hz)
MPS_SQRTH = 1.0 / 60.0                      #: m/s/sqrt(h) -> m/s/sqrt(s) = m/s^2/sqrt(Hz)
G0 = 9.80665                                #: standard gravity, m/s^2 (unit "g")
MGAL = 1.0e-5                               #: mGal -> m/s^2
UG = 1.0e-6 * G0                            #: micro-g -> m/s^2
MG = 1.0e-3 * G0                            #: milli-g -> m/s^2
PPM = 1.0e-6                                #: ppm -> dimensionless
ARCSEC = DEG / 3600.0                       #: arc second -> rad
KMH = 1000.0 / 3600.0                       #: km/h -> m/s
