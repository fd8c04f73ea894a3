"""The key mechanism's kinds and checks: one-line errors naming the file, the key and what was expected."""

import pytest

from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.core.keys import REQUIRED, Key, markdown_table, parse_table, value_of

LAWS = Key("campaign", "avoidance", "choices", REQUIRED, "laws", choices=("pncag", "mvp", "none"))
NAME = Key("campaign", "name", "str", REQUIRED, "a name", "nonempty")


def test_a_list_of_distinct_choices_is_a_tuple_in_its_order():
    assert value_of("f.toml", "campaign.avoidance", LAWS, ["none", "mvp"]) == ("none", "mvp")


@pytest.mark.parametrize("raw", [[], ["none", "none"], ["none", "tcas"], "none", [1]])
def test_a_bad_list_of_choices_is_one_line_naming_the_key(raw):
    with pytest.raises(ScenarioError) as err:
        value_of("f.toml", "campaign.avoidance", LAWS, raw)
    assert str(err.value) == (
        f"f.toml: key 'campaign.avoidance': expected a list of distinct ones of pncag, mvp, none, got {raw!r}"
    )


def test_a_nonempty_string_refuses_the_empty_one_and_parse_table_fills_defaults():
    with pytest.raises(ScenarioError, match="campaign.name': expected a non-empty string, got ''"):
        value_of("f.toml", "campaign.name", NAME, "")
    model = Key("campaign", "model", "choice", "point-mass", "model", choices=("point-mass", "jsbsim"))
    out = parse_table("f.toml", "campaign", {"name": "x", "avoidance": ["none"]}, (NAME, LAWS, model))
    assert out == {"name": "x", "avoidance": ("none",), "model": "point-mass"}
    with pytest.raises(ScenarioError, match="missing key 'campaign.name'"):
        parse_table("f.toml", "campaign", {"avoidance": ["none"]}, (NAME, LAWS, model))


def test_the_markdown_table_shows_kind_choices_range_and_default():
    n = Key("campaign", "max_draws", "int", 10, "draws", choices=(1, 1000))
    table = markdown_table((LAWS, n)).splitlines()
    assert table[2] == "| `campaign.avoidance` | choices: `pncag`, `mvp`, `none` | required | laws |"
    assert table[3] == "| `campaign.max_draws` | int 1 to 1,000 | 10 | draws |"


def test_a_range_is_a_number_or_an_ordered_pair_each_end_checked():
    speed = Key("encounters", "intruder_speed_mps", "range", REQUIRED, "speed", "nonnegative")
    assert value_of("f.toml", "encounters.intruder_speed_mps", speed, 40) == (40.0, 40.0)
    assert value_of("f.toml", "encounters.intruder_speed_mps", speed, [40.0, 160]) == (40.0, 160.0)
    for raw, what in (
        ([160.0, 40.0], "a number or a pair \\[low, high\\] with low <= high"),
        ([1.0, 2.0, 3.0], "a number or a pair \\[low, high\\]"),
        ([-1.0, 5.0], "a number >= 0"),
        ("fast", "a number or a pair \\[low, high\\]"),
    ):
        with pytest.raises(ScenarioError, match=f"key 'encounters.intruder_speed_mps': expected {what}, got"):
            value_of("f.toml", "encounters.intruder_speed_mps", speed, raw)
