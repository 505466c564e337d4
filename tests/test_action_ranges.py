"""config.action_ranges: what-if action ranges from the config (creatures.parse_action_ranges)."""

import pytest

from hebijax import configs, creatures
from hebijax.config import ConfigError


def test_parse_action_ranges_values():
    assert creatures.parse_action_ranges("") == {}
    assert creatures.parse_action_ranges(" , ") == {}
    got = creatures.parse_action_ranges("base=0.6, knee=0.2:0.5")
    assert got == {"base": 0.6, "knee": (0.2, 0.5)}


@pytest.mark.parametrize("bad", ["base", "base=", "=0.6", "base=a", "base=0.1:0.2:0.3"])
def test_parse_action_ranges_names_the_field_and_item(bad):
    with pytest.raises(ValueError, match=rf"^my.field='{bad}': item '{bad}'; expected KIND=RAD"):
        creatures.parse_action_ranges(bad, "my.field")


def _validated(text: str):
    cfg = configs.base_config()
    cfg.creature, cfg.action_ranges = "daisy4", text
    return configs.validate(cfg)["creature"]


def test_config_action_ranges_sets_each_kind_and_keeps_the_others():
    shipped = creatures.load("daisy4").spec
    assert _validated("").spec.action_low == shipped.action_low  # "" is the shipped creature
    spec = _validated("base=0.6,elbow=0.3:0.9").spec
    for name, default, lo, hi, lo0, hi0 in zip(
        spec.joint_names,
        spec.default_pose,
        spec.action_low,
        spec.action_high,
        shipped.action_low,
        shipped.action_high,
        strict=True,
    ):
        kind = creatures.joint_kind(name)
        # Daisy elbows sit at -1.9 rad (negative): folding is toward more negative angles
        want = {"base": (-0.6, 0.6), "elbow": (-0.9, 0.3) if default < 0 else (-0.3, 0.9)}
        assert (lo, hi) == pytest.approx(want.get(kind, (lo0, hi0))), name
    assert shipped.action_low[0] == -0.4  # the shipped base range (zoo.py) is unchanged


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("base", r"config.action_ranges='base': item 'base'; expected KIND=RAD"),
        ("knee=0.6", r"config.action_ranges='knee=0.6': .*\['knee'\].* \['base', 'elbow', "),
        ("base=0", r"config.action_ranges='base=0': .*must be > 0 rad"),
    ],
)
def test_config_action_ranges_errors_name_the_field(text, message):
    with pytest.raises(ConfigError, match=message):
        _validated(text)
