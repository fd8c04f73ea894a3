"""pncag_fdm: PN-based collision avoidance guidance (PNCAG) on a point-mass model and on JSBSim.

Importing the package loads neither jsbsim nor matplotlib.
"""

__version__ = "0.1.0"
