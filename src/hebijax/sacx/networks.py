"""Policy and critic networks of SAC-X with one head per intention (seed paper, appendix).

Shape letters: O observation size, A actions, K intentions (tasks), H hidden units, `...` any
leading batch axes.

Policy (seed): shared torso Linear(256) -> ELU -> LayerNorm -> Linear(256) -> ELU; per intention a
head Linear(100) -> ELU -> Linear(2A) -> tanh. The first A outputs are the Gaussian mean (in
normalised action units [-1, 1]); the last A are mapped affinely from [-1, 1] to a standard
deviation in [std_min, std_max] = [0.3, 1] (SACX.md section 9.5: the seed's "variance" read as std).
The output layer starts near zero (scale 1e-4, as acme's heads) so the first policy has mean ~ 0
and std ~ 0.65.

Critic (seed): the same torso with 400 units on concat(scaled obs, clip(a, -1, 1)) and one head
300 -> ELU -> Linear(1) per intention.

Observations are scaled by fixed per-feature constants, x = (obs - offset) * scale, before the
first layer (SACX.md section 9.8: temperatures of 30-150 degC would otherwise dominate it).

Networks are `(init, apply)` pairs over plain dict pytrees; heads are stored as stacked
`[K, in, out]` kernels and evaluated with one einsum.
"""

from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp

Params = dict[str, Any]
_LN_EPS = 1e-6


class Networks(NamedTuple):
    """A bundle of pure network functions (all params are arguments).

    policy_init(key) -> params
    policy_apply(params, obs [..., O]) -> (mean [..., K, A], std [..., K, A])
    critic_init(key) -> params
    critic_apply(params, obs [..., O], action [..., A]) -> q [..., K]   (one action, all heads)
    critic_apply_per_head(params, obs [..., O], actions [..., K, A]) -> q [..., K]
        (head k evaluated at its own action actions[..., k, :]; obs's leading axes need only
        broadcast against the actions', so one observation can meet many sampled actions)
    policy_apply_preact(params, obs [..., O]) -> (mean, std, z [..., K, 2A]) with z the
        head's pre-tanh outputs (for the loss's saturation guard); None in hand-made test nets
    """

    policy_init: Callable[[jax.Array], Params]
    policy_apply: Callable[[Params, jax.Array], tuple[jax.Array, jax.Array]]
    critic_init: Callable[[jax.Array], Params]
    critic_apply: Callable[[Params, jax.Array, jax.Array], jax.Array]
    critic_apply_per_head: Callable[[Params, jax.Array, jax.Array], jax.Array]
    policy_apply_preact: Callable[[Params, jax.Array], tuple[jax.Array, ...]] | None = None


def dense_init(key: jax.Array, n_in: int, n_out: int, scale: float = 1.0) -> Params:
    """LeCun-normal kernel with variance scale / n_in, zero bias."""
    w = jax.random.normal(key, (n_in, n_out)) * jnp.sqrt(scale / n_in)
    return {"w": w, "b": jnp.zeros((n_out,))}


def heads_init(key: jax.Array, k: int, n_in: int, n_out: int, scale: float = 1.0) -> Params:
    """K independent dense layers stacked: w [K, in, out], b [K, out]."""
    w = jax.random.normal(key, (k, n_in, n_out)) * jnp.sqrt(scale / n_in)
    return {"w": w, "b": jnp.zeros((k, n_out))}


def dense(p: Params, x: jax.Array) -> jax.Array:
    return x @ p["w"] + p["b"]


def heads(p: Params, x: jax.Array, per_head: bool) -> jax.Array:
    """Apply K stacked layers: x [..., in] (shared) or [..., K, in] (per head) -> [..., K, out]."""
    if per_head:
        return jnp.einsum("...ki,kio->...ko", x, p["w"]) + p["b"]
    return jnp.einsum("...i,kio->...ko", x, p["w"]) + p["b"]


def layer_norm(p: Params, x: jax.Array) -> jax.Array:
    """LayerNorm over the last axis with learnt scale and bias."""
    mean = jnp.mean(x, axis=-1, keepdims=True)
    var = jnp.mean(jnp.square(x - mean), axis=-1, keepdims=True)
    return (x - mean) * jax.lax.rsqrt(var + _LN_EPS) * p["scale"] + p["bias"]


def std_from_tanh(o: jax.Array, std_min: float, std_max: float) -> jax.Array:
    """Map o in [-1, 1] affinely: std = std_min + (std_max - std_min) (o + 1) / 2."""
    return std_min + (std_max - std_min) * 0.5 * (o + 1.0)


def gaussian_log_prob(mean: jax.Array, std: jax.Array, x: jax.Array) -> jax.Array:
    """Diagonal Gaussian log density summed over the last axis: [..., A] -> [...].

    log N(x; mu, s) = sum_i [-(x_i - mu_i)^2 / (2 s_i^2) - log s_i - log(2 pi) / 2].
    """
    z = (x - mean) / std
    return jnp.sum(-0.5 * jnp.square(z) - jnp.log(std) - 0.5 * jnp.log(2.0 * jnp.pi), axis=-1)


def _torso_init(key: jax.Array, n_in: int, sizes: Sequence[int]) -> Params:
    keys = jax.random.split(key, len(sizes))
    layers, prev = [], n_in
    for k, size in zip(keys, sizes, strict=True):
        layers.append(dense_init(k, prev, size))
        prev = size
    ln = {"scale": jnp.ones((sizes[0],)), "bias": jnp.zeros((sizes[0],))}
    return {"layers": layers, "ln": ln}


def _torso_apply(p: Params, x: jax.Array) -> jax.Array:
    """Linear -> ELU -> LayerNorm -> (Linear -> ELU)*: [..., in] -> [..., H]."""
    return _torso_rest(p, dense(p["layers"][0], x))


def _torso_rest(p: Params, first: jax.Array) -> jax.Array:
    """After the first Linear: ELU -> LayerNorm -> (Linear -> ELU)*, [..., H0] -> [..., H]."""
    h = layer_norm(p["ln"], jax.nn.elu(first))
    for layer in p["layers"][1:]:
        h = jax.nn.elu(dense(layer, h))
    return h


def _critic_first_layer(p: Params, obs: jax.Array, action: jax.Array) -> jax.Array:
    """The critic torso's first Linear on concat(obs, action), as obs @ W[:O] + action @ W[O:] + b
    (the same function and parameters): obs [..., O] and action [..., A] broadcast against each
    other, so an observation met with many actions (N samples x K intentions in V') is
    multiplied once. -> [..., H0]."""
    w, b = p["layers"][0]["w"], p["layers"][0]["b"]
    obs_dim = obs.shape[-1]
    return obs @ w[:obs_dim] + action @ w[obs_dim:] + b


def _heads_init(key, k: int, n_in: int, sizes: Sequence[int], n_out: int, out_scale: float):
    keys = jax.random.split(key, len(sizes) + 1)
    layers, prev = [], n_in
    for kk, size in zip(keys[:-1], sizes, strict=True):
        layers.append(heads_init(kk, k, prev, size))
        prev = size
    return {"hidden": layers, "out": heads_init(keys[-1], k, prev, n_out, out_scale)}


def _heads_apply(p: Params, h: jax.Array, per_head: bool) -> jax.Array:
    """Hidden ELU head layers then a linear output: [..., H] or [..., K, H] -> [..., K, out]."""
    for i, layer in enumerate(p["hidden"]):
        h = jax.nn.elu(heads(layer, h, per_head=per_head or i > 0))
    return heads(p["out"], h, per_head=per_head or len(p["hidden"]) > 0)


def _check_sizes(name: str, sizes: Sequence[int]) -> None:
    if len(sizes) < 1 or any(int(s) < 1 for s in sizes):
        raise ValueError(f"{name}={tuple(sizes)!r}: need at least one layer, all sizes >= 1")


def make_networks(
    obs_dim: int,
    act_dim: int,
    num_tasks: int,
    policy_torso: Sequence[int] = (256, 256),
    policy_head: Sequence[int] = (100,),
    critic_torso: Sequence[int] = (400, 400),
    critic_head: Sequence[int] = (300,),
    std_min: float = 0.3,
    std_max: float = 1.0,
    obs_offset: Sequence[float] | None = None,
    obs_scale: Sequence[float] | None = None,
) -> Networks:
    """Build the SAC-X policy and critic for the given sizes (see the module docstring)."""
    for name, sizes in [("policy_torso", policy_torso), ("critic_torso", critic_torso)]:
        _check_sizes(name, sizes)
    if not 0.0 < std_min < std_max:
        raise ValueError(f"std_min={std_min}, std_max={std_max}: need 0 < std_min < std_max")
    offset = jnp.zeros((obs_dim,)) if obs_offset is None else jnp.asarray(obs_offset, jnp.float32)
    scale = jnp.ones((obs_dim,)) if obs_scale is None else jnp.asarray(obs_scale, jnp.float32)
    if offset.shape != (obs_dim,) or scale.shape != (obs_dim,):
        raise ValueError(
            f"obs_offset/obs_scale shapes {offset.shape}/{scale.shape}: need ({obs_dim},)"
        )

    def policy_init(key):
        k1, k2 = jax.random.split(key)
        torso = _torso_init(k1, obs_dim, policy_torso)
        hd = _heads_init(k2, num_tasks, policy_torso[-1], policy_head, 2 * act_dim, 1e-4)
        return {"torso": torso, "heads": hd}

    def policy_apply_preact(params, obs):
        h = _torso_apply(params["torso"], (obs - offset) * scale)  # [..., H]
        z = _heads_apply(params["heads"], h, per_head=False)  # [..., K, 2A]
        o = jnp.tanh(z)
        return o[..., :act_dim], std_from_tanh(o[..., act_dim:], std_min, std_max), z

    def policy_apply(params, obs):
        return policy_apply_preact(params, obs)[:2]

    def critic_init(key):
        k1, k2 = jax.random.split(key)
        torso = _torso_init(k1, obs_dim + act_dim, critic_torso)
        return {
            "torso": torso,
            "heads": _heads_init(k2, num_tasks, critic_torso[-1], critic_head, 1, 1.0),
        }

    def critic_apply(params, obs, action):
        a = jnp.clip(action, -1.0, 1.0)
        first = _critic_first_layer(params["torso"], (obs - offset) * scale, a)  # [..., H0]
        h = _torso_rest(params["torso"], first)  # [..., H]
        return _heads_apply(params["heads"], h, per_head=False)[..., 0]  # [..., K]

    def critic_apply_per_head(params, obs, actions):
        a = jnp.clip(actions, -1.0, 1.0)  # [..., K, A]
        obs_k = ((obs - offset) * scale)[..., None, :]  # [..., 1, O]
        first = _critic_first_layer(params["torso"], obs_k, a)  # [..., K, H0]
        h = _torso_rest(params["torso"], first)  # [..., K, H]
        return _heads_apply(params["heads"], h, per_head=True)[..., 0]  # [..., K]

    return Networks(
        policy_init,
        policy_apply,
        critic_init,
        critic_apply,
        critic_apply_per_head,
        policy_apply_preact,
    )
