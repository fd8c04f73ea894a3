"""SI conversion constants: multiply to enter SI, divide to leave.

Everything inside the package is SI (metres, seconds, kilograms) and radians.
Imperial units and degrees appear only at the seams: JSBSim properties and
scenario or CLI keys whose names carry a unit suffix (``_ft``, ``_kt``, ``_deg``).
"""

import math

FT = 0.3048  #: metres per international foot
KT = 1852.0 / 3600.0  #: metres per second per knot
NMI = 1852.0  #: metres per nautical mile
DEG = math.pi / 180.0  #: radians per degree
LBF = 4.4482216152605  #: newtons per pound-force
SLUG = 14.59390293720636  #: kilograms per slug
G0 = 9.80665  #: standard gravity, m/s^2
