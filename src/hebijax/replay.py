"""A device ring buffer of fixed-length replay segments for ONE lane (vmap it for many).

Shape letters: S segments held, L segment length (transitions), O observation size, A actions,
K tasks, B batch.

A segment holds L transitions (s_0, a_0, ..., s_{L-1}, a_{L-1}, s_L): observations [L+1, O], raw
(unclipped) actions [L, A], behaviour log-probs log b(a_j|s_j) of the intention acting at the time
[L], intention ids [L], the rewards of all K tasks [L, K] and truncation flags [L] (the step
ended an episode). Segments never cross episode ends: a segment is committed when its L-th
transition is written, and an episode end before that discards the partial segment (with
episode_steps % L == 0, as the agent requires, nothing is ever discarded).

Layout: S + 1 slots; slot `pos` is the one being filled, so the S committed slots before it are
never overwritten by a partial segment. Capacity in transitions is min(capacity, total_env_steps)
(`num_segments`), so the seed's 4e6 does not allocate what a short run can never fill.
Observations may be stored as float16 (about 3 significant digits: 0.05 degC at 100 degC) and are
returned as float32.
"""

import jax
import jax.numpy as jnp
from flax import struct

_OBS_DTYPES = {"float32": jnp.float32, "float16": jnp.float16}


@struct.dataclass
class Segment:
    """Replay segments; leading axes `...` are slots or batch."""

    obs: jax.Array  # [..., L+1, O]
    action: jax.Array  # [..., L, A] raw sample, unclipped
    log_b: jax.Array  # [..., L]
    intention: jax.Array  # [..., L] int32
    rewards: jax.Array  # [..., L, K]
    truncated: jax.Array  # [..., L] bool


@struct.dataclass
class ReplayState:
    data: Segment  # [S+1, ...]
    pos: jax.Array  # [] int32, slot being filled
    t: jax.Array  # [] int32, next transition index within slot `pos`
    committed: jax.Array  # [] int32, segments committed so far (`grow` caps it at those held)


def num_segments(capacity: int, total_env_steps: int | None, segment_length: int) -> int:
    """S = min(capacity, total_env_steps) // L, at least 1."""
    if segment_length < 1:
        raise ValueError(f"segment_length={segment_length}: need >= 1")
    steps = capacity if total_env_steps is None else min(capacity, total_env_steps)
    if steps < segment_length:
        raise ValueError(
            f"replay capacity min(capacity={capacity}, total_env_steps={total_env_steps}) = "
            f"{steps} < segment_length={segment_length}: need room for one segment"
        )
    return steps // segment_length


def init(
    segments: int,
    segment_length: int,
    obs_dim: int,
    act_dim: int,
    num_tasks: int,
    obs_dtype: str = "float32",
) -> ReplayState:
    """An empty buffer of `segments` committed slots (plus the slot being filled)."""
    if obs_dtype not in _OBS_DTYPES:
        raise ValueError(f"obs_dtype={obs_dtype!r}: allowed {sorted(_OBS_DTYPES)}")
    n, length = segments + 1, segment_length
    data = Segment(
        obs=jnp.zeros((n, length + 1, obs_dim), _OBS_DTYPES[obs_dtype]),
        action=jnp.zeros((n, length, act_dim), jnp.float32),
        log_b=jnp.zeros((n, length), jnp.float32),
        intention=jnp.zeros((n, length), jnp.int32),
        rewards=jnp.zeros((n, length, num_tasks), jnp.float32),
        truncated=jnp.zeros((n, length), bool),
    )
    zero = jnp.zeros((), jnp.int32)
    return ReplayState(data=data, pos=zero, t=zero, committed=zero)


def capacity_segments(state: ReplayState) -> int:
    """S, the number of committed slots (static)."""
    return state.data.log_b.shape[-2] - 1


def size(state: ReplayState) -> jax.Array:
    """Committed segments available for sampling: min(committed, S)."""
    return jnp.minimum(state.committed, capacity_segments(state))


def add(
    state: ReplayState,
    obs_t: jax.Array,
    action_t: jax.Array,
    log_b_t: jax.Array,
    intention_t: jax.Array,
    rewards_t: jax.Array,
    obs_tp1: jax.Array,
    truncated_t: jax.Array,
) -> ReplayState:
    """Write one transition into the slot being filled; commit it after L transitions."""
    d, p, t = state.data, state.pos, state.t
    length = d.log_b.shape[-1]
    obs = d.obs.at[p, t].set(obs_t.astype(d.obs.dtype))
    data = Segment(
        obs=obs.at[p, t + 1].set(obs_tp1.astype(d.obs.dtype)),
        action=d.action.at[p, t].set(action_t),
        log_b=d.log_b.at[p, t].set(log_b_t),
        intention=d.intention.at[p, t].set(intention_t.astype(jnp.int32)),
        rewards=d.rewards.at[p, t].set(rewards_t),
        truncated=d.truncated.at[p, t].set(truncated_t),
    )
    commit = t == length - 1
    n_slots = capacity_segments(state) + 1
    return ReplayState(
        data=data,
        pos=jnp.where(commit, (p + 1) % n_slots, p),
        t=jnp.where(commit | truncated_t, 0, t + 1),
        committed=state.committed + commit.astype(jnp.int32),
    )


def grow(state: ReplayState, segments: int) -> ReplayState:
    """The same buffer with room for `segments` >= S committed slots (a run's budget extended).

    Slots are unrolled so that the slot being filled lands at index S and the S slots before it
    hold the committed segments, newest last; the new slots follow, empty. So the j-th newest
    segment sits at (pos - 1 - j) mod (S + 1) before and at (S - 1 - j) after, and `sample`
    draws the same segments from the same key. `committed` becomes the number held, min(committed,
    S): the overwritten segments of a wrapped buffer are gone."""
    old = capacity_segments(state)
    if segments < old:
        raise ValueError(f"grow to segments={segments}: the buffer holds {old} already")
    n_old, extra = old + 1, segments - old

    def unroll(x):  # [S+1, ...] -> [segments+1, ...]
        x = jnp.roll(x, n_old - 1 - state.pos, axis=0)  # old slot pos -> index S
        return jnp.concatenate([x, jnp.zeros((extra, *x.shape[1:]), x.dtype)], axis=0)

    return state.replace(
        data=jax.tree.map(unroll, state.data),
        pos=jnp.full_like(state.pos, old),
        committed=jnp.minimum(state.committed, old),
    )


def sample(state: ReplayState, key: jax.Array, batch_size: int) -> Segment:
    """B committed segments, uniformly with replacement: Segment [B, ...], obs as float32.

    Only valid when size(state) >= 1 (the agent gates learning on a minimum amount of data).
    """
    j = jax.random.randint(key, (batch_size,), 0, jnp.maximum(size(state), 1))  # [B]
    slots = (state.pos - 1 - j) % (capacity_segments(state) + 1)  # [B]
    seg = jax.tree.map(lambda x: x[slots], state.data)
    return seg.replace(obs=seg.obs.astype(jnp.float32))
