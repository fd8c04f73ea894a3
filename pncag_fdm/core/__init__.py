"""The package's foundations: units, frames, states, errors, limits, keys, seeded streams, geodesy, progress, the
version and atomic files. Imports nothing else of the package.
"""
