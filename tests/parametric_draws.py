"""Random parametric encounters for the tests: the draws of ``pncag_fdm.encounters.parametric`` as scenarios."""

import numpy as np

from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.encounters.parametric import check_parametric, parametric_encounter
from pncag_fdm.scenarios.loader import from_mapping


def parametric_scenarios(count: int, seed: int, ranges: dict, template: dict) -> list:
    """The first ``count`` encounters of ``seed`` (draw ``i`` from the spawn key ``(i,)``) that start outside the
    ownship's safety region (a draw inside it is not an encounter of the law, and is skipped)."""
    checked = check_parametric(ranges, where="test")
    out, i = [], 0
    while len(out) < count:
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,)))
        i += 1
        try:
            out.append(from_mapping(parametric_encounter(rng, checked, template, name=f"e{i}")[0], where="test"))
        except ScenarioError as exc:
            if "outside the ownship" not in str(exc):
                raise
    return out
