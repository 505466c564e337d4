"""Critic targets and losses with hand-built networks whose outputs are known in closed form."""

import jax
import jax.numpy as jnp
import numpy as np

from hebijax.replay import Segment
from hebijax.sacx import losses
from hebijax.sacx.networks import Networks, gaussian_log_prob

K = 2


def _linear_nets():
    """Policy N(0, 1) for both heads; critic Q_k(s, a) = (k + 1) * s[0], independent of a."""
    w = jnp.array([1.0, 2.0])  # [K]

    def policy_apply(p, obs):
        shape = (*obs.shape[:-1], K, 1)
        return jnp.zeros(shape), jnp.ones(shape)

    critic = lambda p, obs, a: obs[..., :1] * w  # [..., K]
    return Networks(lambda k: {}, policy_apply, lambda k: {}, critic, critic)


def _segment(log_b_shift):
    obs = jnp.array([[[1.0], [2.0], [3.0]]])  # [B=1, L+1=3, O=1]
    action = jnp.array([[[0.5], [-0.5]]])  # [1, L=2, A=1]
    log_b = gaussian_log_prob(jnp.zeros(1), jnp.ones(1), action) + log_b_shift  # [1, 2]
    rewards = jnp.array([[[1.0, 0.0], [0.0, 1.0]]])  # [1, 2, K]
    return Segment(
        obs=obs,
        action=action,
        log_b=log_b,
        intention=jnp.zeros((1, 2), jnp.int32),
        rewards=rewards,
        truncated=jnp.zeros((1, 2), bool),
    )


def test_critic_targets_on_policy_hand():
    # gamma 0.5, b = pi' so c = 1; head 0: q = [1, 2], V' = [2, 3], r = [1, 0]
    #   G1 = 0 + 0.5 * 3 = 1.5;  G0 = 1 + 0.5 * (2 + 1 * (1.5 - 2)) = 1.75
    # head 1: q = [2, 4], V' = [4, 6], r = [0, 1]
    #   G1 = 1 + 0.5 * 6 = 4;    G0 = 0 + 0.5 * (4 + 1 * (4 - 4)) = 2
    g, aux = losses.critic_targets(
        _linear_nets(), {}, {}, _segment(0.0), jax.random.key(0), 4, 0.5, 1.0
    )
    np.testing.assert_allclose(g, [[[1.75, 2.0], [1.5, 4.0]]], rtol=1e-6)
    # pi'/b = e^100 is truncated at 1: the same targets
    g_hi, aux_hi = losses.critic_targets(
        _linear_nets(), {}, {}, _segment(-100.0), jax.random.key(0), 4, 0.5, 1.0
    )
    np.testing.assert_allclose(g_hi, g, rtol=1e-6)
    # b = pi' everywhere: every c = lambda = 1; pi'/b = e^100 is truncated to c = 1 too
    np.testing.assert_allclose(aux["mean_trace"], 1.0, rtol=1e-6)
    np.testing.assert_allclose(aux_hi["mean_trace"], 1.0, rtol=1e-6)


def test_critic_targets_off_policy_hand():
    # b = e^100 pi': c ~ 0, one-step targets G_j = r_j + gamma V'(s_{j+1})
    # head 0: [1 + 0.5 * 2, 0 + 0.5 * 3] = [2, 1.5]; head 1: [0 + 0.5 * 4, 1 + 0.5 * 6] = [2, 4]
    g, aux = losses.critic_targets(
        _linear_nets(), {}, {}, _segment(100.0), jax.random.key(0), 4, 0.5, 1.0
    )
    np.testing.assert_allclose(g, [[[2.0, 2.0], [1.5, 4.0]]], rtol=1e-6)
    # c = min(1, e^-100) ~ 0 for every step and intention
    np.testing.assert_allclose(aux["mean_trace"], 0.0, atol=1e-30)


def test_mean_trace_hand():
    # log b = log pi' + log 2: pi'/b = 1/2, so c = lambda * 1/2 = 0.8 * 0.5 = 0.4 at every step
    _, aux = losses.critic_targets(
        _linear_nets(), {}, {}, _segment(float(np.log(2.0))), jax.random.key(0), 4, 0.5, 0.8
    )
    np.testing.assert_allclose(aux["mean_trace"], 0.4, rtol=1e-5)


def test_critic_loss_hand():
    # Q on s = [1, 2]: head 0 [1, 2], head 1 [2, 4]; targets [[1.75, 2], [1.5, 4]]
    # errors (t, k): (0,0) -0.75, (0,1) 0, (1,0) 0.5, (1,1) 0 -> (0.5625 + 0.25) / 4 = 0.203125
    targets = jnp.array([[[1.75, 2.0], [1.5, 4.0]]])
    loss, aux = losses.critic_loss({}, _linear_nets(), _segment(0.0), targets)
    np.testing.assert_allclose(loss, 0.203125, rtol=1e-6)
    np.testing.assert_allclose(aux["mean_q"], (1 + 2 + 2 + 4) / 4, rtol=1e-6)


def _quadratic_nets(centres):
    """Policy: mean = p['m'] [K, A], std = exp(p['s']) [K, A]; Q_k(s, a) = -(a - c_k)^2 * p['w']."""

    def policy_apply(p, obs):
        shape = (*obs.shape[:-1], *p["m"].shape)
        return jnp.broadcast_to(p["m"], shape), jnp.broadcast_to(jnp.exp(p["s"]), shape)

    def per_head(q, obs, actions):  # actions [..., K, A]
        return -jnp.sum(jnp.square(actions - centres), axis=-1) * q["w"]

    shared = lambda q, obs, a: per_head(
        q, obs, jnp.broadcast_to(a[..., None, :], (*a.shape[:-1], K, a.shape[-1]))
    )
    return Networks(lambda k: {}, policy_apply, lambda k: {}, shared, per_head)


def test_policy_gradient_moves_each_head_to_its_own_optimum():
    centres = jnp.array([[-0.5], [0.5]])  # [K, A]
    nets = _quadratic_nets(centres)
    p = {"m": jnp.zeros((K, 1)), "s": jnp.log(jnp.full((K, 1), 0.3))}
    q = {"w": jnp.ones(())}
    obs = jnp.zeros((16, 3, 1))
    grad = jax.jit(jax.grad(lambda p, k: losses.policy_loss(p, q, nets, obs, k, 0.0)[0]))
    for i in range(200):
        g = grad(p, jax.random.key(i))
        p = {"m": p["m"] - 0.5 * g["m"], "s": p["s"]}
    np.testing.assert_allclose(p["m"], centres, atol=0.05)


def test_policy_loss_entropy_sign_and_frozen_critic():
    # Q = 0 (w = 0): loss = alpha * mean_k log pi(a_k); log pi = -eps^2/2 - s - log(2 pi)/2 with the
    # reparameterised a, so d loss / d s_k = alpha * (1/K) * (-1) = -0.1 / 2 = -0.05: descending
    # the loss raises the std (maximises entropy).
    nets = _quadratic_nets(jnp.zeros((K, 1)))
    p = {"m": jnp.zeros((K, 1)), "s": jnp.zeros((K, 1))}
    q = {"w": jnp.zeros(())}
    obs = jnp.zeros((1, 1))
    g_pi, g_q = jax.grad(
        lambda p, q: losses.policy_loss(p, q, nets, obs, jax.random.key(0), 0.1)[0], argnums=(0, 1)
    )(p, q)
    np.testing.assert_allclose(g_pi["s"], jnp.full((K, 1), -0.05), rtol=1e-6)
    np.testing.assert_array_equal(g_q["w"], 0.0)


def test_policy_loss_value_hand():
    # One state, K = 2, A = 1, std = 1, mean = 0, w = 1, centres 0: a_k = eps_k,
    # loss = -mean_k(-eps_k^2 - alpha * (-eps_k^2 / 2 - 0.918939))
    nets = _quadratic_nets(jnp.zeros((K, 1)))
    p = {"m": jnp.zeros((K, 1)), "s": jnp.zeros((K, 1))}
    key = jax.random.key(5)
    loss, _ = losses.policy_loss(p, {"w": jnp.ones(())}, nets, jnp.zeros((1,)), key, 0.2)
    eps = np.asarray(jax.random.normal(key, (K, 1)))[:, 0]
    expected = -np.mean(-(eps**2) - 0.2 * (-(eps**2) / 2 - 0.5 * np.log(2 * np.pi)))
    np.testing.assert_allclose(loss, expected, rtol=1e-5)


def test_policy_loss_saturation_fraction_hand():
    # means of 2 heads x 2 joints: |0.96|, |-0.99| > 0.95; |0.5|, |0.95| are not -> 2 / 4
    nets = _quadratic_nets(jnp.zeros((K, 2)))
    p = {"m": jnp.array([[0.96, 0.5], [-0.99, 0.95]]), "s": jnp.zeros((K, 2))}
    _, aux = losses.policy_loss(
        p, {"w": jnp.ones(())}, nets, jnp.zeros((3, 1)), jax.random.key(0), 0.0
    )
    np.testing.assert_allclose(aux["frac_mean_saturated"], 0.5, rtol=1e-6)


def test_decoupled_gaussian_kl_hand():
    # p = N(0, 1), q = N(0.5, 1): mean part 0.5^2 / 2 = 0.125 per dim, std part 0
    m, v = losses.decoupled_gaussian_kl(jnp.zeros(2), jnp.ones(2), jnp.full(2, 0.5), jnp.ones(2))
    np.testing.assert_allclose([m, v], [0.25, 0.0], atol=1e-7)
    # p = N(1, 1), q = N(1, 2): std part log 2 + 1/8 - 1/2 = 0.318147, mean part 0
    m, v = losses.decoupled_gaussian_kl(jnp.ones(1), jnp.ones(1), jnp.ones(1), jnp.full(1, 2.0))
    np.testing.assert_allclose([m, v], [0.0, np.log(2.0) - 0.375], rtol=1e-6, atol=1e-7)


def test_policy_loss_kl_trust_region_hand():
    # Q = 0, alpha = 0; pi = N(0.5, e^0.5), pi_target = N(0, 1) for both heads, A = 1:
    #   KL_mean = 0.5^2 / (2 * 1) = 0.125;  KL_std = 0.5 + 1 / (2 e) - 0.5 = 0.18394
    #   loss = 2 * 0.125 + 3 * 0.18394 = 0.80182;  d loss / d m_k = 2 * 0.5 / 1 / K = 0.5
    #   d loss / d s_k = 3 * (1 - e^-1) / K = 0.94818 (s = log std)
    nets = _quadratic_nets(jnp.zeros((K, 1)))
    p = {"m": jnp.full((K, 1), 0.5), "s": jnp.full((K, 1), 0.5)}
    t = {"m": jnp.zeros((K, 1)), "s": jnp.zeros((K, 1))}
    q = {"w": jnp.zeros(())}

    def loss(p, wm, ws):
        obs = jnp.zeros((4, 1))
        return losses.policy_loss(p, q, nets, obs, jax.random.key(0), 0.0, t, wm, ws)

    (value, aux), g = jax.value_and_grad(loss, has_aux=True)(p, 2.0, 3.0)
    kl_std = 0.5 + 1 / (2 * np.e) - 0.5
    np.testing.assert_allclose(value, 2 * 0.125 + 3 * kl_std, rtol=1e-6)
    np.testing.assert_allclose(aux["kl_mean_to_target"], 0.125, rtol=1e-6)
    np.testing.assert_allclose(aux["kl_std_to_target"], kl_std, rtol=1e-6)
    np.testing.assert_allclose(g["m"], jnp.full((K, 1), 0.5), rtol=1e-6)
    np.testing.assert_allclose(g["s"], jnp.full((K, 1), 3 * (1 - np.exp(-1.0)) / K), rtol=1e-6)
    # zero weights report the KLs but leave the seed's loss (Q = 0, alpha = 0: 0)
    value0, aux0 = loss(p, 0.0, 0.0)
    np.testing.assert_allclose(value0, 0.0, atol=1e-7)
    np.testing.assert_allclose(aux0["kl_mean_to_target"], 0.125, rtol=1e-6)


def test_adapt_kl_weight_hand():
    # KL 3x epsilon: clip(3 - 1) = 1 -> 2 * e^0.01; KL half epsilon: -0.5 -> 2 * e^-0.005
    np.testing.assert_allclose(losses.adapt_kl_weight(2.0, 0.3, 0.1, 0.01), 2 * np.exp(0.01))
    np.testing.assert_allclose(losses.adapt_kl_weight(2.0, 0.05, 0.1, 0.01), 2 * np.exp(-0.005))
    # at epsilon it stays; no epsilon: fixed; the range bounds it
    np.testing.assert_allclose(losses.adapt_kl_weight(2.0, 0.1, 0.1, 0.01), 2.0, rtol=1e-6)
    assert losses.adapt_kl_weight(2.0, 50.0, None, 0.01) == 2.0
    np.testing.assert_allclose(losses.adapt_kl_weight(1e4, 9.0, 0.1, 0.5), 1e4)


def test_target_updates():
    online, target = {"a": jnp.ones(3)}, {"a": jnp.zeros(3)}
    kept = losses.hard_target_update(online, target, jnp.array(999), 1000)
    copied = losses.hard_target_update(online, target, jnp.array(2000), 1000)
    np.testing.assert_array_equal(kept["a"], 0.0)
    np.testing.assert_array_equal(copied["a"], 1.0)
    # Polyak tau 0.1: 0.9 * 0 + 0.1 * 1 = 0.1
    np.testing.assert_allclose(losses.polyak_target_update(online, target, 0.1)["a"], 0.1)


def test_adapt_kl_weight_per_lane_epsilon_zero_keeps_weight():
    # traced per-lane epsilons: 0 keeps the weight (even 0, which the clip would raise to
    # KL_WEIGHT_RANGE's floor); > 0 is the same dual step as a float epsilon
    eps = jnp.array([0.0, 0.1])
    out = losses.adapt_kl_weight(jnp.array([0.0, 2.0]), jnp.array([5.0, 0.3]), eps, 0.01)
    np.testing.assert_allclose(out, [0.0, 2 * np.exp(0.01)], rtol=1e-6)


def test_preact_penalty_hand():
    # relu(|z| - 3) = [0, 0, 0.5, 2] -> squares [0, 0, 0.25, 4] -> mean 4.25 / 4
    z = jnp.array([0.0, 2.5, -3.5, 5.0])
    np.testing.assert_allclose(losses.preact_penalty(z), 1.0625, rtol=1e-6)
    np.testing.assert_allclose(losses.preact_penalty(z, limit=4.0), 1.0 / 4, rtol=1e-6)


def test_frac_tanh_dead_hand_and_gradient_is_exactly_zero_there():
    # float32 tanh rounds to exactly +-1 from |z| ~ 8 on: tanh(5) = 0.99991 is alive
    z = jnp.array([0.0, 5.0, 8.5, -20.0])
    np.testing.assert_allclose(losses.frac_tanh_dead(z), 0.5)
    g = jax.vmap(jax.grad(jnp.tanh))(z)
    assert g[1] > 0 and g[2] == 0.0 and g[3] == 0.0


def _preact_nets(z_mean, z_std):
    """A policy whose head outputs are its parameters: z = p["z"] [K, 2A] (A = 1), mean
    tanh(z[:, 0]), std in [0.3, 1] from tanh(z[:, 1]); critic Q_k = a (pushes every mean up)."""
    from hebijax.sacx.networks import std_from_tanh

    def apply_preact(p, obs):
        z = jnp.broadcast_to(p["z"], (*obs.shape[:-1], K, 2))
        o = jnp.tanh(z)
        return o[..., :1], std_from_tanh(o[..., 1:], 0.3, 1.0), z

    critic = lambda q, obs, a: a[..., 0]  # [..., K] per head
    nets = Networks(
        lambda k: {},
        lambda p, obs: apply_preact(p, obs)[:2],
        lambda k: {},
        critic,
        critic,
        apply_preact,
    )
    return nets, {"z": jnp.array([[z_mean, z_std]] * K)}


def test_policy_loss_preact_guard_hand():
    # z = (4, -3.5) per head: penalty = mean([1, 0.25] x K) = 0.625; the loss rises by w * 0.625
    nets, p = _preact_nets(4.0, -3.5)
    obs, key = jnp.zeros((3, 1)), jax.random.key(0)
    base, aux = losses.policy_loss(p, {}, nets, obs, key, 0.0)
    guarded, _ = losses.policy_loss(p, {}, nets, obs, key, 0.0, preact_weight=2.0)
    np.testing.assert_allclose(guarded - base, 2.0 * 0.625, rtol=1e-5)
    np.testing.assert_allclose(aux["frac_tanh_dead"], 0.0)
    # limit 3.5: penalty = mean([0.25, 0] x K) = 0.125; limit 5: nothing to penalise
    for limit, penalty in ((3.5, 0.125), (5.0, 0.0)):
        kw = dict(preact_weight=2.0, preact_limit=limit)
        moved, _ = losses.policy_loss(p, {}, nets, obs, key, 0.0, **kw)
        np.testing.assert_allclose(moved - base, 2.0 * penalty, rtol=1e-5, atol=1e-6)


def test_preact_guard_revives_a_dead_head():
    # z_mean = 20: tanh is exactly 1, so Q's push gives exactly no gradient; the guard pulls z
    # back with d/dz [w * mean(relu(|z| - 3)^2)] = w * 2 * 17 / (K * 2) per head output
    nets, p = _preact_nets(20.0, 0.0)
    obs, key = jnp.zeros((4, 1)), jax.random.key(1)
    grad = lambda w: jax.grad(
        lambda p: losses.policy_loss(p, {}, nets, obs, key, 0.0, None, 0.0, 0.0, w)[0]
    )(p)
    np.testing.assert_array_equal(grad(0.0)["z"][:, 0], 0.0)
    np.testing.assert_allclose(grad(0.5)["z"][:, 0], 0.5 * 2 * 17 / (K * 2), rtol=1e-5)
    _, aux = losses.policy_loss(p, {}, nets, obs, key, 0.0)
    np.testing.assert_allclose(aux["frac_tanh_dead"], 0.5)  # one of each head's two outputs


def test_temporal_smoothness_hand():
    # mean [L=3, K=1, A=2]: steps (-1, 0) -> (1, 0.5) -> (1, 0.5); squared changes 4, 0.25, 0, 0
    mean = jnp.array([[[-1.0, 0.0]], [[1.0, 0.5]], [[1.0, 0.5]]])
    np.testing.assert_allclose(losses.temporal_smoothness(mean), 4.25 / 4)
    # a held action costs nothing; time is axis -3, so a leading batch axis averages over it
    np.testing.assert_allclose(losses.temporal_smoothness(jnp.ones((2, 5, K, 3))), 0.0)


def _gain_nets(std=0.5):
    """mean_k = tanh(p["w"][k] * obs[..., 0]) (A = 1), fixed std; critic Q = 0."""

    def apply(p, obs):
        mean = jnp.tanh(p["w"][:, None] * obs[..., None, :1])  # [..., K, 1]
        return mean, jnp.full_like(mean, std)

    zero_q = lambda q, obs, a: jnp.zeros(a.shape[:-1])  # [..., K]
    return Networks(lambda k: {}, apply, lambda k: {}, zero_q, zero_q, None)


def test_policy_loss_smoothness_hand_and_chatter_report():
    # obs [B=1, L=3, 1] = (0, 1, -1) and gain w = 10 on every head: the means are
    # (0, t, -t) with t = tanh(10) ~ 1, changes t and 2t: smoothness (t^2 + 4 t^2) / 2, mean
    # |change| 1.5 t; the entropy term is the same with or without the weight
    nets, p = _gain_nets(), {"w": jnp.full((K,), 10.0)}
    obs, key, t = jnp.array([[[0.0], [1.0], [-1.0]]]), jax.random.key(0), np.tanh(10.0)
    base, aux = losses.policy_loss(p, {}, nets, obs, key, 0.0, consecutive=True)
    smooth, _ = losses.policy_loss(p, {}, nets, obs, key, 0.0, smooth_weight=0.2, consecutive=True)
    np.testing.assert_allclose(smooth - base, 0.2 * 5 * t**2 / 2, rtol=1e-5)
    np.testing.assert_allclose(aux["mean_action_change"], 1.5 * t, rtol=1e-5)
    # without a time axis nothing is added or reported, whatever the weight
    flat, aux_flat = losses.policy_loss(p, {}, nets, obs[0], key, 0.0, smooth_weight=0.2)
    np.testing.assert_allclose(aux_flat["mean_action_change"], 0.0)
    np.testing.assert_allclose(flat, losses.policy_loss(p, {}, nets, obs[0], key, 0.0)[0])


def test_smoothness_gradient_lowers_the_gain():
    # d/dw of 0.2 * mean((tanh(w x_{t+1}) - tanh(w x_t))^2) at w = 0.5, x = (0, 1, -1): by hand
    # 0.2 * [2 s (1 - s^2) + 2 (2 s) (2 (1 - s^2))] / 2 per head (s = tanh 0.5), over K heads
    nets, w = _gain_nets(), 0.5
    obs, key, s = jnp.array([[[0.0], [1.0], [-1.0]]]), jax.random.key(0), np.tanh(0.5)
    loss = lambda p, sw: losses.policy_loss(
        p, {}, nets, obs, key, 0.0, smooth_weight=sw, consecutive=True
    )[0]
    g = lambda sw: jax.grad(loss)({"w": jnp.full((K,), w)}, sw)["w"]
    expected = 0.2 * (2 * s * (1 - s**2) + 8 * s * (1 - s**2)) / 2 / K
    np.testing.assert_allclose(g(0.2) - g(0.0), expected, rtol=1e-4)
    assert np.all(g(0.2) - g(0.0) > 0)  # gradient descent lowers the gain


def test_clip_global_norm_hand():
    # norm of (3, 4) is 5: limit 2.5 halves it; a limit above the norm, or 0 (off), keeps it
    grads = {"a": jnp.array([3.0, 4.0]), "b": {"c": jnp.array([0.0])}}
    half = losses.clip_global_norm(grads, jnp.float32(5.0), 2.5)
    np.testing.assert_allclose(half["a"], [1.5, 2.0], rtol=1e-6)
    for limit in (10.0, 0.0, 5.0):
        same = losses.clip_global_norm(grads, jnp.float32(5.0), limit)
        np.testing.assert_array_equal(same["a"], grads["a"])
    # per lane under vmap: lane 0 off, lane 1 clipped to 1 -> (0.6, 0.8)
    lanes = {"a": jnp.array([[3.0, 4.0], [3.0, 4.0]])}
    out = jax.vmap(losses.clip_global_norm)(lanes, jnp.array([5.0, 5.0]), jnp.array([0.0, 1.0]))
    np.testing.assert_allclose(out["a"], [[3.0, 4.0], [0.6, 0.8]], rtol=1e-6)


def test_adapt_kl_weight_per_lane_rate():
    # KL 3x epsilon in both lanes: rates 0.01 and 0.001 -> e^0.01 and e^0.001
    rate = jnp.array([0.01, 0.001])
    out = losses.adapt_kl_weight(jnp.array([1.0, 1.0]), jnp.array([3.0, 3.0]), 1.0, rate)
    np.testing.assert_allclose(out, np.exp([0.01, 0.001]), rtol=1e-6)
