"""The package's foundations: units, frames, states, errors, limits, keys, seeded streams, geodesy, progress, the
version, atomic files and numba's cache guard. Imports nothing else of the package.

Every import of the package passes here first, so numba's cache of the compiled functions is checked against
their sources (:func:`.jitcache.purge_stale`) before any of them is loaded.
"""

from .jitcache import purge_stale as _purge_stale

_purge_stale()
