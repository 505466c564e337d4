"""Matmul precision per traced part (hebijax.precision): the env's and the agent's settings reach
every matmul they trace, "default" leaves the program as it was, and bad values name the field.

conftest sets the process-wide default to "highest" for exact CPU tests; the traces here run
under `jax.default_matmul_precision(None)`, the unset default of a training process."""

import dataclasses

import jax
import jax.numpy as jnp
import pytest

from hebijax import creatures, precision
from hebijax import env as henv
from hebijax.sacx import agent
from hebijax.sacx.types import EnvFns


def _dot_precisions(jaxpr) -> list:
    """The `precision` param of every dot_general in `jaxpr` and all its sub-jaxprs."""
    found = []
    for eqn in jaxpr.eqns:
        if eqn.primitive.name == "dot_general":
            found.append(eqn.params["precision"])
        for value in eqn.params.values():
            for sub in value if isinstance(value, tuple) else (value,):
                sub = getattr(sub, "jaxpr", sub)
                if hasattr(sub, "eqns"):
                    found += _dot_precisions(sub)
    return found


def _is_highest(p) -> bool:
    return p is not None and all(x == jax.lax.Precision.HIGHEST for x in p)


def test_bad_precision_names_the_field_and_the_allowed_values():
    with pytest.raises(ValueError, match=r"EnvConfig.matmul_precision = 'tf32'; allowed: default"):
        henv.EnvConfig(matmul_precision="tf32")
    with pytest.raises(ValueError, match=r"AgentConfig.matmul_precision='fp32': allowed"):
        agent.AgentConfig(matmul_precision="fp32").validate()


def test_default_scope_adds_nothing():
    f = lambda a: a @ a
    x = jnp.ones((2, 2))
    with jax.default_matmul_precision(None):
        with precision.scope("default"):
            inside = str(jax.make_jaxpr(f)(x))
        outside = str(jax.make_jaxpr(f)(x))
    assert inside == outside and "precision" not in inside  # printed only when set


@pytest.fixture(scope="module")
def daisy4():
    return creatures.load("daisy4")


def _env_step_precisions(cr, cfg):
    state = jax.eval_shape(lambda k: henv.reset(cr, cfg, k)[0], jax.random.key(0))
    action = jax.ShapeDtypeStruct((len(cr.spec.default_pose),), jnp.float32)
    with jax.default_matmul_precision(None):
        step = jax.make_jaxpr(lambda s, a: henv.step(cr, cfg, s, a))(state, action)
        reset = jax.make_jaxpr(lambda k: henv.reset(cr, cfg, k))(jax.random.key(0))
    return _dot_precisions(step.jaxpr), _dot_precisions(reset.jaxpr)


def test_env_precision_reaches_the_physics_matmuls(daisy4):
    """Under the default the env's products carry no precision of their own (JAX's default, TF32
    on a GPU); with "highest" every one that does not name its own carries HIGHEST."""
    default_step, default_reset = _env_step_precisions(daisy4, henv.EnvConfig())
    assert default_step and None in default_step and None in default_reset
    step, reset = _env_step_precisions(daisy4, henv.EnvConfig(matmul_precision="highest"))
    assert len(step) == len(default_step)
    assert None not in step and None not in reset
    assert sum(map(_is_highest, step)) == default_step.count(None)


def _synthetic_env():
    """A pure-jnp EnvFns with one matmul of its own, which the agent's setting must not touch."""

    def step(s, a):
        obs = jnp.tanh(jnp.stack([s, s]) @ jnp.ones(2) + a[0])
        return obs, obs, jnp.stack([obs[0], -obs[1]]), {}

    reset = lambda k: (jax.random.normal(k, (2,)),) * 2
    return EnvFns(reset, step, 2, 1, 2, 20, 10)


CFG = agent.AgentConfig(
    policy_torso=(8,),
    policy_head=(4,),
    critic_torso=(8,),
    critic_head=(4,),
    batch_size=2,
    num_value_samples=2,
    min_replay_steps=20,
    replay_capacity=200,
    scheduler="sac_u",
)


@pytest.mark.parametrize("setting", ["default", "highest"])
def test_agent_precision_reaches_the_learner_and_the_actor_policy(setting):
    cfg = dataclasses.replace(CFG, matmul_precision=setting)
    env = _synthetic_env()
    parts = agent.build(cfg, env)
    state = jax.tree.map(
        lambda x: x[0], agent.init(cfg, env, jax.random.split(jax.random.key(1), 1))
    )
    with jax.default_matmul_precision(None):
        update = jax.make_jaxpr(lambda s: agent.learner_update(parts, s))(state)
        act = jax.make_jaxpr(lambda s: agent.act_step(parts, s))(state)
    update, act = _dot_precisions(update.jaxpr), _dot_precisions(act.jaxpr)
    assert update and act
    if setting == "default":
        assert set(update) == {None} and set(act) == {None}
    else:
        assert all(map(_is_highest, update))
        # the actor's policy products carry HIGHEST; the env's own product keeps the default
        assert act.count(None) == 1 and sum(map(_is_highest, act)) == len(act) - 1
