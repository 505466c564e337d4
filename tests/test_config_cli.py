"""Command-line parsing and overrides of ml-collections configs give one-line, named errors."""

import shlex

import ml_collections
import pytest

from hebijax.config import ConfigError, apply_overrides, override_flag, parse_value, split_cli


def _cfg():
    c = ml_collections.ConfigDict()
    c.seed = 0
    c.creature = "daisy4"
    c.agent = ml_collections.ConfigDict({"lr": 2e-4, "batch_size": 32, "polyak": False})
    c.lock()
    return c


def test_split_cli_keeps_order_and_flags():
    spec, overrides, flags = split_cli(
        ["--config=experiments/tiny.py:daisy4", "--config.seed=3", "--workdir", "/tmp/x"]
    )
    assert spec == "experiments/tiny.py:daisy4"
    assert overrides == [("seed", "3")]
    assert flags == {"workdir": "/tmp/x"}


def test_override_before_config_is_rejected():
    with pytest.raises(ConfigError, match="before --config"):
        split_cli(["--config.seed=3", "--config=experiments/tiny.py"])


@pytest.mark.parametrize(
    "raw,expected", [("3", 3), ("0.5", 0.5), ("True", True), ("false", False), ("abc", "abc")]
)
def test_parse_value(raw, expected):
    assert parse_value(raw) == expected


@pytest.mark.parametrize(
    "value,flag",
    [
        (0.99, "--config.x=0.99"),
        (None, "--config.x=None"),
        (True, "--config.x=True"),
        ("base;g:w=1", "'--config.x=base;g:w=1'"),  # ';' would end a shell command
        ((400, 400), "'--config.x=(400, 400)'"),  # a space would split the word
        ([400, 400], "'--config.x=[400, 400]'"),  # as config.json stores a tuple
    ],
)
def test_override_flag_is_shell_quoted_and_parses_back(value, flag):
    assert override_flag("x", value) == flag
    (word,) = shlex.split(flag)  # one shell word, as pasted
    _, overrides, _ = split_cli(["--config=e.py", word])
    assert overrides[0][0] == "x"
    assert parse_value(overrides[0][1]) == value


def test_overrides_apply_with_type_promotion():
    c = _cfg()
    apply_overrides(c, [("seed", "7"), ("agent.lr", "1"), ("agent.polyak", "true")])
    assert c.seed == 7 and c.agent.lr == 1.0 and isinstance(c.agent.lr, float)
    assert c.agent.polyak is True
    # A numeric-looking value for a string field stays a string.
    apply_overrides(c, [("creature", "123")])
    assert c.creature == "123"


@pytest.mark.parametrize(
    "field,raw,match",
    [
        ("sede", "1", r"config\.sede: unknown field 'sede' in config; known: \['agent'"),
        ("agent.lrr", "1", r"config\.agent\.lrr: unknown field 'lrr' in config\.agent"),
        ("agent.batch_size", "many", r"config\.agent\.batch_size='many': expected int"),
        ("agent", "1", r"config\.agent: is a section"),
        ("seed.x", "1", r"config\.seed\.x: config\.seed is a value"),
    ],
)
def test_bad_overrides_name_the_field(field, raw, match):
    with pytest.raises(ConfigError, match=match) as info:
        apply_overrides(_cfg(), [(field, raw)])
    assert "\n" not in str(info.value)
