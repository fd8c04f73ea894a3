"""JSBSim flight-dynamics half: airframe profiles, the adapter and its inner-loop autopilot.

The only package that imports jsbsim, and only when a :class:`~pncag_fdm.fdm.aircraft.JSBSimAircraft`
is built: importing this package (or :mod:`pncag_fdm.fdm.profile`) does not load jsbsim.

* :mod:`pncag_fdm.fdm.profile`: ``AirframeProfile``, ``load_profile`` (``aircraft/<name>.toml``)
* :mod:`pncag_fdm.fdm.aircraft`: ``JSBSimAircraft``, ``MissingPropertyError``
* :mod:`pncag_fdm.fdm.envelope`: the trim-envelope measurement behind the profiles
"""
