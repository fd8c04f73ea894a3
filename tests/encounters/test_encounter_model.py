"""The encounter-model sampler against the model itself (shared/data/encounter-models/README.md, sections 4-8)."""

import math

import numpy as np
import pytest
from scipy.stats import chisquare

from pncag_fdm.encounters import FPM, KT, EncounterModel
from pncag_fdm.encounters.model import VARIABLES, ModelFileError, reference_controls


@pytest.fixture(scope="module")
def model():
    return EncounterModel.shipped()


def test_the_counts_are_read_in_the_files_layout(model):
    """Summing a block of the (complete, label-ordered) initial graph over its child gives the previous
    variable's joint counts exactly: the child-fastest, lowest-parent-fastest layout (README section 8)."""
    r = model.r
    for i in range(1, len(VARIABLES)):
        joint_i = model.initial[i].counts.sum(axis=0).reshape(r[:i], order="F")  # over x_0 .. x_{i-1}
        prev = model.initial[i - 1].counts.reshape((r[i - 1], *r[: i - 1]), order="F")
        prev = np.moveaxis(prev, 0, -1)  # x_0 .. x_{i-2}, x_{i-1}
        assert np.array_equal(joint_i, prev)
    assert model.initial[0].counts.sum() == 486_848_502  # every initial block (README section 4)


def test_exact_marginals_are_those_of_the_readme(model):
    """README section 8's exact marginals of L and v (percent, one decimal)."""
    assert np.round(100 * model.marginal("L"), 1).tolist() == [22.6, 48.4, 18.0, 10.9]
    assert np.round(100 * model.marginal("v"), 1).tolist() == [0.4, 2.4, 20.1, 41.0, 16.8, 11.7, 7.1, 0.6]


@pytest.mark.parametrize("variable", ["L", "v", "h_dot", "psi_dot"])
def test_sampled_initial_marginals_match_the_counts(model, variable):
    """20,000 initial states (seed 0): chi-square against the exact marginal, p > 0.001."""
    rng = np.random.default_rng(0)
    i = VARIABLES.index(variable)
    bins = np.array([model.sample_initial(rng)[i] for _ in range(20_000)])
    observed = np.bincount(bins, minlength=model.r[i])
    expected = model.marginal(variable) * len(bins)
    keep = expected > 5.0  # the chi-square approximation's rule; the rest pooled into one cell
    obs = np.append(observed[keep], observed[~keep].sum())
    exp = np.append(expected[keep], expected[~keep].sum())
    if exp[-1] == 0.0:
        obs, exp = obs[:-1], exp[:-1]
    assert chisquare(obs, exp).pvalue > 1e-3


def _segments(track_hdot: np.ndarray) -> list[int]:
    """Lengths of the constant-h_dot segments that start and end inside the track."""
    change = np.flatnonzero(np.diff(track_hdot) != 0.0) + 1
    return list(np.diff(change))


def test_manoeuvres_last_as_the_network_says(model):
    """Re-conditioned every second, mid-track h_dot segments last a median of about 25 s (README section 5.2:
    25 s, 6 % of them <= 2 s; the upstream fast path frozen at t = 0 gives 1 s and 66 %)."""
    rng = np.random.default_rng(1)
    lengths = []
    for _ in range(600):
        tr = model.sample_track(rng, 180, {"G": 1, "A": 4})
        # in-bin resampling also changes the value; segments of a bin are what the README measures
        edges = np.asarray(model.boundaries[5])
        lengths += _segments(np.digitize(tr.h_dot_fpm, edges[1:-1]).astype(float))
    lengths = np.array(lengths)
    assert len(lengths) > 100
    assert 15.0 <= np.median(lengths) <= 40.0
    assert np.mean(lengths <= 2) < 0.2


def test_values_are_uniform_in_their_bin_and_zero_in_the_zero_bin(model):
    rng = np.random.default_rng(2)
    for _ in range(200):
        tr = model.sample_track(rng, 60, {"G": 1, "A": 4})
        for name, values in (("v_dot", tr.v_dot_kt_s), ("h_dot", tr.h_dot_fpm), ("psi_dot", tr.psi_dot_deg_s)):
            edges = model.boundaries[VARIABLES.index(name)]
            assert np.all((values >= edges[0]) & (values <= edges[-1]))
            k = np.searchsorted(edges, values, side="right") - 1
            zero = np.array([edges[j] < 0.0 < edges[j + 1] for j in np.clip(k, 0, len(edges) - 2)])
            assert np.all(values[zero] == 0.0)
        lo, hi = model.boundaries[2][tr.bins[2]], model.boundaries[2][tr.bins[2] + 1]
        assert lo <= tr.altitude_ft <= hi
        assert abs(tr.h_dot_fpm[0]) / 60.0 < 1.68781 * tr.speed_kt  # upstream's rejection


def test_a_track_in_si_units_and_the_package_convention(model):
    tr = model.sample_track(np.random.default_rng(3), 30)
    si = tr.to_si()
    assert si["speed_mps"] == pytest.approx(tr.speed_kt * 0.514444, rel=1e-5)
    assert np.allclose(si["vertical_rate_mps"], tr.h_dot_fpm * 0.00508)
    assert np.allclose(si["turn_rate_rad_s"], -np.radians(tr.psi_dot_deg_s))  # right turn -> psi decreases
    assert KT == pytest.approx(0.514444, rel=1e-6) and FPM == pytest.approx(0.00508, rel=1e-9)
    assert math.isclose(si["altitude_m"], tr.altitude_ft * 0.3048)


def test_fixing_a_variable_needs_its_parents_and_a_valid_code(model):
    rng = np.random.default_rng(4)
    assert model.sample_initial(rng, {"G": 1, "A": 4})[:2] == (0, 3)
    with pytest.raises(ValueError, match="without its parents"):
        model.sample_initial(rng, {"A": 4})
    with pytest.raises(ValueError, match="code from 1 to 4"):
        model.sample_initial(rng, {"G": 9})


def test_a_bad_model_file_is_a_one_line_error(tmp_path):
    bad = tmp_path / "m.txt"
    bad.write_text('# labels_initial\n"G"\n')
    with pytest.raises(ModelFileError, match=r"m.txt: missing section\(s\) G_initial") as err:
        EncounterModel.from_file(bad)
    assert "\n" not in str(err.value)
    with pytest.raises(ModelFileError, match="cannot read"):
        EncounterModel.from_file(tmp_path / "none.txt")


def test_the_compiled_dynamic_network_draws_what_the_python_loop_draws():
    """200 tracks of 180 s from random initial states: the compiled loop (pncag_fdm.encounters.sampling) gives
    the Python loop's controls to the bit and leaves the generator where the loop leaves it."""
    model = EncounterModel.shipped()
    seeds = np.random.default_rng(7)
    for _ in range(200):
        seed = int(seeds.integers(2**32))
        setup = np.random.default_rng(seed)
        state = list(model.sample_initial(setup))
        values = [model._value(i, state[i], setup) for i in model._dynamic]
        a, b = np.random.default_rng(seed + 1), np.random.default_rng(seed + 1)
        compiled = model._tables.controls(a, state, values, 180)
        reference = reference_controls(model, b, state, values, 180)
        assert np.array_equal(compiled, reference)
        assert a.random() == b.random()
    # and a whole draw through the model's switch
    slow = EncounterModel.shipped()
    slow.compiled = False
    for seed in range(20):
        x = model.sample_track(np.random.default_rng(seed), 120)
        y = slow.sample_track(np.random.default_rng(seed), 120)
        assert x.bins == y.bins and np.array_equal(x.h_dot_fpm, y.h_dot_fpm)
        assert np.array_equal(x.v_dot_kt_s, y.v_dot_kt_s) and np.array_equal(x.psi_dot_deg_s, y.psi_dot_deg_s)
