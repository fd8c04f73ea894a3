"""Limits on input values shared by every key table (scenario, sensors, tracker)."""

#: largest magnitude of any number in a scenario, its sensor and tracker tables included (SI): far
#: beyond any encounter, small enough that no product of two values overflows
MAX_MAGNITUDE = 1e9
