"""SAC-X learner losses: Retrace critic regression and SVG(0) policy improvement (SACX.md 2-3, 7.1).

Shape letters: B batch of segments, L segment length, N samples for V', K intentions, A actions,
O observation size.

Critic (SAC-X): for every replayed transition and EVERY intention k,
    L_Q = mean_{b,t,k} (Q_k(s_bt, clip(a_bt); phi) - sg(Q_ret_{k,bt}))^2,
with Q_ret from `retrace.retrace` using the target networks (theta', phi'):
    V'_k(s) = 1/N sum_n Q'_k(s, clip(a^(n))),  a^(n) ~ pi_theta'(.|s, k),
    log_rho_k = log pi_theta'(a_raw | s, k) - log b(a_raw | s)   (a_raw unclipped, SACX.md 10).
Episode ends are truncations (time limit): discount is gamma everywhere and segments never cross
episodes, so the last state is bootstrapped, never treated as terminal.

Policy (seed, eq. "policy_improve"; SVG(0), Heess et al. 2015): every intention on the states
visited by all intentions, one reparameterised sample a_k = mu_k(s) + sigma_k(s) eps per state,
    L_pi = -mean_{b,t,k} [Q_k(s_bt, clip(a_k); sg(phi)) - alpha log pi_theta(a_k | s_bt, k)],
with the online critic, frozen (the seed prints -alpha log pi: maximise Q + alpha H).

Saturation guard (not in the seed; Finding 9 of docs/results/README.md): the heads end in tanh,
and Adam's per-parameter steps can drive a pre-tanh output z past |z| ~ 8, where XLA's float32
tanh is exactly +-1 (from 7.999 on the CPU, `tests/test_losses.py`) and its gradient exactly 0:
that output is then frozen for good. With a weight w > 0 the policy loss adds
w * mean(relu(|z| - z_max)^2) over every head output (means and spreads), which leaves tanh(z)
free inside [-tanh(z_max), tanh(z_max)] and keeps its gradient alive.
"""

import functools

import jax
import jax.numpy as jnp

from hebijax.replay import Segment
from hebijax.sacx.networks import Networks, Params, gaussian_log_prob
from hebijax.sacx.retrace import retrace, trace_coefficients


def _sample_actions(key: jax.Array, mean: jax.Array, std: jax.Array, n: int) -> jax.Array:
    """n reparameterised Gaussian samples: mean, std [..., A] -> [n, ..., A]."""
    eps = jax.random.normal(key, (n, *mean.shape))
    return mean + std * eps


def critic_targets(
    nets: Networks,
    target_policy: Params,
    target_critic: Params,
    seg: Segment,
    key: jax.Array,
    num_samples: int,
    discount: float,
    lambda_: float,
) -> tuple[jax.Array, dict[str, jax.Array]]:
    """Retrace targets for all intentions: Segment of B segments -> G [B, L, K] (no gradient).

    aux: `mean_trace`, the mean truncated trace coefficient c = lambda min(1, pi'/b) over
    [B, L, K] (1: n-step returns; ~0: the targets are one-step TD, the critic bootstraps slowly).
    """
    mean, std = nets.policy_apply(target_policy, seg.obs)  # [B, L+1, K, A]
    length = seg.action.shape[1]
    log_pi = gaussian_log_prob(mean[:, :length], std[:, :length], seg.action[:, :, None, :])
    log_rho = log_pi - seg.log_b[..., None]  # [B, L, K]
    a_n = _sample_actions(key, mean[:, 1:], std[:, 1:], num_samples)  # [N, B, L, K, A]
    obs_n = seg.obs[None, :, 1:]  # [1, B, L, O]: broadcast against the N samples, not copied
    v_tp1 = jnp.mean(nets.critic_apply_per_head(target_critic, obs_n, a_n), axis=0)  # [B, L, K]
    q_t = nets.critic_apply(target_critic, seg.obs[:, :length], seg.action)  # [B, L, K]
    disc = jnp.full(q_t.shape, discount, q_t.dtype)  # [B, L, K]
    one = functools.partial(retrace, lambda_=lambda_)  # [L] per (segment, intention)
    per_seq = jax.vmap(jax.vmap(one, in_axes=1, out_axes=1))  # over B, then K
    g = per_seq(q_t, v_tp1, seg.rewards, disc, log_rho)  # [B, L, K]
    mean_trace = jnp.mean(trace_coefficients(log_rho, lambda_))
    return jax.lax.stop_gradient(g), {"mean_trace": jax.lax.stop_gradient(mean_trace)}


def critic_loss(
    critic: Params, nets: Networks, seg: Segment, targets: jax.Array
) -> tuple[jax.Array, dict[str, jax.Array]]:
    """Mean squared Retrace error over batch, time and intentions; aux: mean online Q."""
    length = seg.action.shape[1]
    q = nets.critic_apply(critic, seg.obs[:, :length], seg.action)  # [B, L, K]
    loss = jnp.mean(jnp.square(q - jax.lax.stop_gradient(targets)))
    return loss, {"mean_q": jnp.mean(q)}


# |mu| above this (mu = tanh(.) in [-1, 1]) counts as a saturated policy mean (Finding 2: the means
# of a collapsed policy sat at +-1 on every joint).
SATURATED_MEAN = 0.95
# Pre-tanh limit of the saturation guard: tanh(3) = 0.995 of the range, tanh'(3) = 0.0099.
PREACT_LIMIT = 3.0


def preact_penalty(z: jax.Array, limit: float = PREACT_LIMIT) -> jax.Array:
    """mean(relu(|z| - limit)^2) over all entries of z: 0 inside [-limit, limit]."""
    return jnp.mean(jnp.square(jax.nn.relu(jnp.abs(z) - limit)))


def temporal_smoothness(mean: jax.Array) -> jax.Array:
    """mean((mu_{t+1} - mu_t)^2) over consecutive states: mean [..., L, K, A] (L >= 2, time on
    axis -3) -> []. A mean action that flips from -1 to +1 between two control steps adds 4 for
    that entry; a policy that holds its action adds 0 (Finding 11's chatter)."""
    return jnp.mean(jnp.square(jnp.diff(mean, axis=-3)))


def frac_tanh_dead(z: jax.Array) -> jax.Array:
    """Share of entries whose float32 tanh is exactly +-1 (tanh's gradient exactly 0 there)."""
    return jnp.mean((jnp.abs(jnp.tanh(z)) >= 1.0).astype(jnp.float32))


def decoupled_gaussian_kl(mean_p, std_p, mean_q, std_q) -> tuple[jax.Array, jax.Array]:
    """MPO's decoupled KL(p || q) of diagonal Gaussians (Abdolmaleki 2018): [..., A] -> [...].

    mean part KL(N(mean_p, std_p) || N(mean_q, std_p)) = sum (mean_q - mean_p)^2 / (2 std_p^2);
    std part  KL(N(mean_p, std_p) || N(mean_p, std_q)) = sum log(std_q/std_p) + std_p^2/(2 std_q^2)
    - 1/2. Their sum is the full KL when std_q = std_p or mean_q = mean_p."""
    kl_mean = jnp.sum(jnp.square(mean_q - mean_p) / (2.0 * jnp.square(std_p)), axis=-1)
    per_dim = jnp.log(std_q / std_p) + jnp.square(std_p) / (2.0 * jnp.square(std_q)) - 0.5
    return kl_mean, jnp.sum(per_dim, axis=-1)


def policy_loss(
    policy: Params,
    critic: Params,
    nets: Networks,
    obs: jax.Array,
    key: jax.Array,
    alpha: float,
    target_policy: Params | None = None,
    kl_mean_weight: float = 0.0,
    kl_std_weight: float = 0.0,
    preact_weight: float = 0.0,
    preact_limit: float = PREACT_LIMIT,
    smooth_weight: float = 0.0,
    consecutive: bool = False,
) -> tuple[jax.Array, dict[str, jax.Array]]:
    """SVG(0) loss -(Q - alpha log pi) for every intention on obs [..., O]; critic frozen.

    consecutive=True says obs is [..., L, O] with L >= 2 consecutive states of one episode (a
    replay segment): then aux also reports the mean |mu_{t+1} - mu_t| (`mean_action_change`,
    the policy's chatter) and smooth_weight > 0 adds smooth_weight * temporal_smoothness(mu).

    With a target policy pi' and weights > 0, adds the trust region
    kl_mean_weight * KL_mean(pi' || pi) + kl_std_weight * KL_std(pi' || pi) (MPO's decoupled
    parts, `decoupled_gaussian_kl`), means over states and intentions; and with
    preact_weight > 0 the saturation guard preact_weight * preact_penalty(z, preact_limit)
    (module docstring).
    aux reports both KLs (0 without a target policy), the fraction of saturated means and the
    fraction of dead tanh outputs (0 for nets without `policy_apply_preact`)."""
    if nets.policy_apply_preact is None:
        mean, std = nets.policy_apply(policy, obs)  # [..., K, A]
        z = jnp.zeros(mean.shape[:-1] + (0,), mean.dtype)
    else:
        mean, std, z = nets.policy_apply_preact(policy, obs)  # [..., K, A] x 2, [..., K, 2A]
    action = mean + std * jax.random.normal(key, mean.shape)  # [..., K, A]
    log_pi = gaussian_log_prob(mean, std, action)  # [..., K]
    q = nets.critic_apply_per_head(jax.lax.stop_gradient(critic), obs, action)  # [..., K]
    loss = -jnp.mean(q - alpha * log_pi)
    kl_mean = kl_std = jnp.zeros(())
    if target_policy is not None:
        mean_t, std_t = jax.lax.stop_gradient(nets.policy_apply(target_policy, obs))
        kl_m, kl_s = decoupled_gaussian_kl(mean_t, std_t, mean, std)  # [..., K] each
        kl_mean, kl_std = jnp.mean(kl_m), jnp.mean(kl_s)
        loss = loss + kl_mean_weight * kl_mean + kl_std_weight * kl_std
    if z.size:
        loss = loss + preact_weight * preact_penalty(z, preact_limit)
    change = jnp.zeros(())
    if consecutive:
        loss = loss + smooth_weight * temporal_smoothness(mean)
        change = jnp.mean(jnp.abs(jnp.diff(jax.lax.stop_gradient(mean), axis=-3)))
    saturated = jnp.mean((jnp.abs(mean) > SATURATED_MEAN).astype(mean.dtype))
    return loss, {
        "frac_tanh_dead": frac_tanh_dead(z) if z.size else jnp.zeros(()),
        "mean_std": jnp.mean(std),
        "mean_log_pi": jnp.mean(log_pi),
        "frac_mean_saturated": saturated,
        "kl_mean_to_target": kl_mean,
        "kl_std_to_target": kl_std,
        "mean_action_change": change,
    }


# Bounds of an adapted trust-region weight (keeps exp updates finite; far outside any use).
KL_WEIGHT_RANGE = (1e-4, 1e4)


def adapt_kl_weight(
    weight: jax.Array, kl: jax.Array, epsilon: float | jax.Array | None, rate: float
) -> jax.Array:
    """One dual step: weight * exp(rate * clip(kl / epsilon - 1, -1, 1)) within KL_WEIGHT_RANGE.

    The weight grows while the KL exceeds epsilon and shrinks below it (at most by e^rate per
    step); epsilon None or 0 keeps the weight fixed (a traced per-lane epsilon uses 0)."""
    if epsilon is None:
        return weight
    active = jnp.asarray(epsilon) > 0
    safe_eps = jnp.where(active, epsilon, 1.0)
    step = rate * jnp.clip(jax.lax.stop_gradient(kl) / safe_eps - 1.0, -1.0, 1.0)
    return jnp.where(active, jnp.clip(weight * jnp.exp(step), *KL_WEIGHT_RANGE), weight)


def clip_global_norm(grads: Params, norm: jax.Array, limit: jax.Array | float) -> Params:
    """grads * min(1, limit / norm) (optax.clip_by_global_norm's rule with a traced, per-lane
    limit; `norm` is the grads' global norm, computed once by the caller); limit 0: unchanged."""
    scale = jnp.where(
        (limit > 0) & (norm > limit), limit / jnp.maximum(norm, jnp.finfo(jnp.float32).tiny), 1.0
    )
    return jax.tree.map(lambda g: g * scale.astype(g.dtype), grads)


def hard_target_update(online: Params, target: Params, step: jax.Array, period: int) -> Params:
    """theta' <- theta when step % period == 0 (step counts learner updates done, from 1)."""
    copy = jnp.equal(jnp.mod(step, period), 0)
    return jax.tree.map(lambda o, t: jnp.where(copy, o, t), online, target)


def polyak_target_update(online: Params, target: Params, tau: float) -> Params:
    """theta' <- (1 - tau) theta' + tau theta."""
    return jax.tree.map(lambda o, t: (1.0 - tau) * t + tau * o, online, target)
