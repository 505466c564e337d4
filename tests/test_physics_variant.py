"""Speed variants of the physics from the config: config.physics_opt and env.n_substeps."""

import json

import pytest

from hebijax import configs, creatures, env, train
from hebijax.config import ConfigError


def test_parse_physics_opt_values_and_errors():
    assert configs.parse_physics_opt("") == {}
    assert configs.parse_physics_opt("ls_iterations=4, iterations=20") == {
        "ls_iterations": 4.0,
        "iterations": 20.0,
    }
    with pytest.raises(
        ConfigError, match=r"'gravity' is not a scalar MjModel\.opt field.*'iterations'"
    ):
        configs.parse_physics_opt("gravity=1")
    with pytest.raises(ConfigError, match="timestep.*n_substeps"):
        configs.parse_physics_opt("timestep=0.005")
    with pytest.raises(ConfigError, match="expected FIELD=NUMBER, got 'iterations=many'"):
        configs.parse_physics_opt("iterations=many")


def test_with_physics_is_a_private_copy():
    shipped = creatures.load("daisy4")
    assert creatures.with_physics(shipped, timestep=0.0025) is shipped  # nothing changes
    fast = creatures.with_physics(shipped, timestep=0.005, opt={"ls_iterations": 4})
    assert fast.mj_model.opt.timestep == 0.005 and fast.mj_model.opt.ls_iterations == 4
    assert float(fast.mjx_model.opt.timestep) == pytest.approx(0.005)  # float32 on device
    # The cached, shared creature keeps the shipped physics.
    assert shipped.mj_model.opt.timestep == 0.0025
    assert shipped.mj_model.opt.ls_iterations != 4
    with pytest.raises(ValueError, match="no scalar field 'wind'"):
        creatures.with_physics(shipped, opt={"wind": 1.0})


def test_config_n_substeps_sets_the_physics_step():
    cfg = configs.base_config()
    cfg.env.n_substeps = 5
    cfg.physics_opt = "ls_iterations=4"
    built = configs.validate(cfg)
    m = built["creature"].mj_model
    assert m.opt.timestep == pytest.approx(0.005) and m.opt.ls_iterations == 4
    env._check_timing(built["creature"], built["env"])  # 5 x 5 ms = 25 ms: no error
    default = configs.validate(configs.base_config())["creature"]
    assert default is creatures.load("daisy4")  # the shipped, shared model itself


def test_with_defaults_fills_only_missing_keys():
    saved = {"a": 1, "agent": {"lr": 2}}
    defaults = {"a": 9, "b": 3, "agent": {"lr": 7, "new": 0}}
    assert configs.with_defaults(saved, defaults) == {"a": 1, "b": 3, "agent": {"lr": 2, "new": 0}}


def test_workdir_of_an_older_hebijax_resumes(tmp_path):
    # A run whose config.json predates a new field (here physics_opt) resumes when the field is
    # at its default, and is refused when it is not.
    cfg = configs.base_config()
    old = json.loads(cfg.to_json_best_effort())
    del old["physics_opt"], old["agent"]["policy_delay_steps"]
    (tmp_path / "config.json").write_text(json.dumps(old))
    train.prepare_workdir(tmp_path, cfg, write=False)
    cfg.physics_opt = "iterations=5"
    with pytest.raises(ConfigError, match=r"fields \['physics_opt'\]"):
        train.prepare_workdir(tmp_path, cfg, write=False)
