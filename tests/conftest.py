"""Shared fixtures."""

import pytest

from pncag_fdm.scenarios.loader import load_scenario


@pytest.fixture(scope="session")
def paper_2d():
    return {c: load_scenario(f"paper-2d-case{c}") for c in (1, 2, 3)}
