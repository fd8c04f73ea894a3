"""Shared fixtures and the Hypothesis profile.

Under CI (``CI`` set in the environment) Hypothesis runs derandomized, so a run is repeatable;
elsewhere it explores new examples. No per-example deadline: the machine is shared and slow
examples are not failures.
"""

import os

import pytest
from hypothesis import settings

from pncag_fdm.scenarios.loader import load_scenario

settings.register_profile("ci", deadline=None, derandomize=True, database=None)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


@pytest.fixture(scope="session")
def paper_2d():
    return {c: load_scenario(f"paper-2d-case{c}") for c in (1, 2, 3)}
