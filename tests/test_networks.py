"""Policy and critic networks: head layout, std bounds, log-probs, per-head critic, scaling."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from hebijax.sacx.networks import gaussian_log_prob, make_networks, std_from_tanh

O, A, K = 5, 3, 4  # noqa: E741 (shape letters of the module docstrings)


@pytest.fixture(scope="module")
def nets():
    return make_networks(O, A, K, (16, 16), (8,), (12, 12), (10,))


def test_std_from_tanh_hand():
    # 0.3 + 0.7 * (o + 1) / 2: o = -1 -> 0.3, o = 0 -> 0.65, o = 1 -> 1.0
    np.testing.assert_allclose(
        std_from_tanh(jnp.array([-1.0, 0.0, 1.0]), 0.3, 1.0), [0.3, 0.65, 1.0], rtol=1e-6
    )


def test_seed_sizes_param_shapes():
    n = make_networks(O, A, K)
    p, q = n.policy_init(jax.random.key(0)), n.critic_init(jax.random.key(1))
    assert p["torso"]["layers"][0]["w"].shape == (O, 256)
    assert p["torso"]["layers"][1]["w"].shape == (256, 256)
    assert p["heads"]["hidden"][0]["w"].shape == (K, 256, 100)
    assert p["heads"]["out"]["w"].shape == (K, 100, 2 * A)
    assert q["torso"]["layers"][0]["w"].shape == (O + A, 400)
    assert q["heads"]["hidden"][0]["w"].shape == (K, 400, 300)
    assert q["heads"]["out"]["w"].shape == (K, 300, 1)


def test_output_shapes_and_initial_policy(nets):
    p = nets.policy_init(jax.random.key(0))
    obs = jax.random.normal(jax.random.key(1), (7, 2, O))
    mean, std = nets.policy_apply(p, obs)
    assert mean.shape == std.shape == (7, 2, K, A)
    # output layer scale 1e-4: tanh(~0) -> mean ~ 0, std ~ 0.65
    assert float(jnp.max(jnp.abs(mean))) < 0.05
    np.testing.assert_allclose(std, 0.65, atol=0.02)
    q = nets.critic_apply(nets.critic_init(jax.random.key(2)), obs, jnp.zeros((7, 2, A)))
    assert q.shape == (7, 2, K)


def test_std_always_within_bounds(nets):
    # Blow up the weights and the inputs so every tanh saturates at +-1.
    p = jax.tree.map(lambda x: 300.0 * x, nets.policy_init(jax.random.key(3)))
    p["heads"]["out"]["b"] = jax.random.normal(jax.random.key(4), (K, 2 * A)) * 1e3
    obs = jax.random.normal(jax.random.key(5), (4096, O)) * 1e4
    _, std = nets.policy_apply(p, obs)
    assert float(jnp.min(std)) >= 0.3
    assert float(jnp.max(std)) <= 1.0
    assert float(jnp.min(std)) < 0.31 and float(jnp.max(std)) > 0.99  # both ends are reached


def test_gaussian_log_prob_hand():
    # 1-D: mu 0, sigma 0.5, x 1: -0.5 * (1/0.5)^2 - log 0.5 - 0.5 log(2 pi)
    #      = -2 + 0.693147 - 0.918939 = -2.225791
    lp = gaussian_log_prob(jnp.array([0.0]), jnp.array([0.5]), jnp.array([1.0]))
    np.testing.assert_allclose(lp, -2.225791, rtol=1e-6)


def test_log_prob_of_stored_raw_action_matches_float64(nets):
    p = nets.policy_init(jax.random.key(6))
    p["heads"]["out"]["w"] = p["heads"]["out"]["w"] * 1e3  # a non-trivial mean and std
    obs = jax.random.normal(jax.random.key(7), (O,))
    mean, std = nets.policy_apply(p, obs)  # [K, A]
    a_raw = jnp.array([1.7, -2.2, 0.4])  # unclipped sample, outside [-1, 1]
    lp = gaussian_log_prob(mean[2], std[2], a_raw)
    m, s, x = (np.asarray(v, np.float64) for v in (mean[2], std[2], a_raw))
    ref = sum(
        -((xi - mi) ** 2) / (2 * si**2) - math.log(si) - 0.5 * math.log(2 * math.pi)
        for xi, mi, si in zip(x, m, s, strict=True)
    )
    np.testing.assert_allclose(lp, ref, rtol=1e-6)


def test_critic_per_head_equals_shared_action(nets):
    q_params = nets.critic_init(jax.random.key(8))
    obs = jax.random.normal(jax.random.key(9), (6, O))
    acts = jax.random.uniform(jax.random.key(10), (6, K, A), minval=-1, maxval=1)
    per_head = nets.critic_apply_per_head(q_params, obs, acts)  # [6, K]
    for k in range(K):
        shared = nets.critic_apply(q_params, obs, acts[:, k])  # [6, K]
        np.testing.assert_allclose(per_head[:, k], shared[:, k], rtol=1e-5, atol=1e-6)


def test_critic_first_layer_is_the_concatenated_dense_layer(nets):
    """The critic's first Linear runs as obs @ W[:O] + a @ W[O:] + b: by hand on concat(obs, a),
    Q must be the same function of the same parameters (up to float rounding)."""
    from hebijax.sacx import networks as nw

    q_params = nets.critic_init(jax.random.key(12))
    obs = jax.random.normal(jax.random.key(13), (6, O))
    a = jax.random.uniform(jax.random.key(14), (6, A), minval=-1, maxval=1)
    torso = q_params["torso"]
    h = nw._torso_apply(torso, jnp.concatenate([obs, a], axis=-1))  # the concatenated form
    by_hand = nw._heads_apply(q_params["heads"], h, per_head=False)[..., 0]  # [6, K]
    np.testing.assert_allclose(nets.critic_apply(q_params, obs, a), by_hand, rtol=1e-5, atol=1e-6)


def test_critic_per_head_broadcasts_one_observation_over_many_actions(nets):
    """V' passes obs [1, B, O] against actions [N, B, K, A]: the same Q as the explicit copy."""
    q_params = nets.critic_init(jax.random.key(15))
    obs = jax.random.normal(jax.random.key(16), (1, 6, O))
    acts = jax.random.uniform(jax.random.key(17), (3, 6, K, A), minval=-1, maxval=1)
    broadcast = nets.critic_apply_per_head(q_params, obs, acts)  # [3, 6, K]
    copied = nets.critic_apply_per_head(q_params, jnp.broadcast_to(obs, (3, 6, O)), acts)
    assert broadcast.shape == (3, 6, K)
    np.testing.assert_allclose(broadcast, copied, rtol=1e-6, atol=1e-7)


def test_critic_clips_actions(nets):
    q_params = nets.critic_init(jax.random.key(11))
    obs = jnp.ones((O,))
    a = jnp.array([5.0, -3.0, 0.2])
    np.testing.assert_array_equal(
        nets.critic_apply(q_params, obs, a), nets.critic_apply(q_params, obs, jnp.clip(a, -1, 1))
    )


def test_observation_scaling():
    offset, scale = (50.0, 0.0, 1.0, -2.0, 3.0), (0.01, 1.0, 2.0, 0.5, 10.0)
    scaled = make_networks(O, A, K, (8, 8), (4,), (8, 8), (4,), obs_offset=offset, obs_scale=scale)
    plain = make_networks(O, A, K, (8, 8), (4,), (8, 8), (4,))
    p = plain.policy_init(jax.random.key(12))
    obs = jnp.array([80.0, 1.0, 2.0, 3.0, 4.0])
    pre = (obs - jnp.array(offset)) * jnp.array(scale)
    for x, y in zip(scaled.policy_apply(p, obs), plain.policy_apply(p, pre), strict=True):
        np.testing.assert_allclose(x, y, rtol=1e-6)


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="std_min"):
        make_networks(O, A, K, std_min=1.0, std_max=0.3)
    with pytest.raises(ValueError, match="obs_offset/obs_scale"):
        make_networks(O, A, K, obs_scale=(1.0, 2.0))
    with pytest.raises(ValueError, match="policy_torso"):
        make_networks(O, A, K, policy_torso=())
