"""SAC-X intention schedulers (Riedmiller et al. 2018; SACX.md section 4) as pure-function bundles.

Shape letters: K intentions (tasks), H sequences per episode (switch points at t = h * xi),
Q = sum_{h<H} K^h histories (all choice prefixes of length 0..H-1).

All schedulers share one state type (`SchedulerState`), so a TrainState has the same structure
whichever is used:
- `fixed`: always intention `fixed_task` (single-task learning).
- `sac_u`: uniform over the K intentions, independently per sequence, with replacement.
- `sac_q`: tabular Monte-Carlo Q over choice histories, Boltzmann with temperature eta,
      P(T_h | T_{0:h-1}) = softmax_k(Q(T_{0:h-1}, k) / eta),
  updated after each episode for h = 0..H-1 with a constant step beta (EMA; the paper's 1/M is a
  running mean), Q(T_{0:h-1}, T_h) += beta (R_h / scale - Q). The objective is the return of the
  MAIN task, which by convention is the LAST task of the task list. R_h is its return from the
  switch point h*xi to the episode end, discounted relative to h*xi (default, [REC]),
      R_h = sum_{t >= h xi} gamma^(t - h xi) r_M(t),
  or with the paper's absolute gamma^t (discounting="absolute"). Returns are divided by
  `return_scale` (default 1 / (1 - gamma): rewards in [0, 1] give Q in [0, 1]) before use, so
  eta = 0.1 means a difference of 0.1 in normalised return is a factor e in probability.

The agent accumulates per-sequence partial returns seq_ret[h] = sum_{t in seq h} gamma^(t - h xi)
r_M(t) during the episode and passes them with the choice history to `update`.
"""

from collections.abc import Callable
from typing import NamedTuple

import jax
import jax.numpy as jnp
from flax import struct

SCHEDULERS = ("fixed", "sac_u", "sac_q")
DISCOUNTINGS = ("relative", "absolute")


@struct.dataclass
class SchedulerState:
    q_table: jax.Array  # [Q, K] float32, normalised main-task return estimates
    counts: jax.Array  # [Q, K] int32, how often each (history, choice) was updated


class Scheduler(NamedTuple):
    """init() -> state; sample(state, key, history [H], h) -> intention [];
    update(state, history [H], seq_returns [H]) -> state."""

    init: Callable[[], SchedulerState]
    sample: Callable[[SchedulerState, jax.Array, jax.Array, jax.Array], jax.Array]
    update: Callable[[SchedulerState, jax.Array, jax.Array], SchedulerState]


def num_histories(num_tasks: int, num_sequences: int) -> int:
    """Q = sum_{h<H} K^h, e.g. K = 4, H = 2: 1 + 4 = 5 rows (4 + 16 table entries)."""
    return sum(num_tasks**h for h in range(num_sequences))


def history_index(history: jax.Array, h: jax.Array, num_tasks: int) -> jax.Array:
    """Row of the prefix history[:h]: offset(h) + base-K code of the prefix.

    offset(h) = sum_{i<h} K^i; e.g. K = 3, prefix (2, 1): offset 1 + 3 = 4, code 2*3 + 1 = 7 -> 11.
    """
    offset, code = jnp.zeros((), jnp.int32), jnp.zeros((), jnp.int32)
    for i in range(history.shape[0]):
        inside = i < h
        offset = offset + jnp.where(inside, num_tasks**i, 0)
        code = jnp.where(inside, code * num_tasks + history[i], code)
    return offset + code


def returns_to_go(
    seq_returns: jax.Array, discount: float, sequence_steps: int, discounting: str
) -> jax.Array:
    """R_h from per-sequence partial returns [H] -> [H] (see module docstring).

    relative: R_h = sum_{h' >= h} gamma^((h' - h) xi) seq_ret[h'];
    absolute: R_h = sum_{h' >= h} gamma^(h' xi) seq_ret[h'].
    """
    n = seq_returns.shape[0]
    g = discount**sequence_steps
    hp = jnp.arange(n)[None, :]  # [1, H] h'
    hh = jnp.arange(n)[:, None]  # [H, 1] h
    power = hp - hh if discounting == "relative" else jnp.broadcast_to(hp, (n, n))
    weight = jnp.where(hp >= hh, jnp.power(g, power.astype(jnp.float32)), 0.0)  # [H, H]
    return weight @ seq_returns


def _check(name, num_tasks, fixed_task, eta, beta, discounting):
    if name not in SCHEDULERS:
        raise ValueError(f"scheduler={name!r}: allowed {SCHEDULERS}")
    if num_tasks < 1:
        raise ValueError(f"num_tasks={num_tasks}: need >= 1")
    if name == "fixed" and not 0 <= fixed_task < num_tasks:
        raise ValueError(f"fixed_task={fixed_task}: need 0 <= fixed_task < num_tasks={num_tasks}")
    if eta <= 0.0:
        raise ValueError(f"sacq_eta={eta}: need > 0")
    if not 0.0 < beta <= 1.0:
        raise ValueError(f"sacq_beta={beta}: need 0 < beta <= 1")
    if discounting not in DISCOUNTINGS:
        raise ValueError(f"sacq_discounting={discounting!r}: allowed {DISCOUNTINGS}")


def make_scheduler(
    name: str,
    num_tasks: int,
    num_sequences: int,
    sequence_steps: int,
    discount: float = 0.99,
    fixed_task: int = 0,
    eta: float = 0.1,
    beta: float = 0.1,
    discounting: str = "relative",
    return_scale: float | None = None,
) -> Scheduler:
    """Build a scheduler bundle; see the module docstring for the meaning of each argument."""
    _check(name, num_tasks, fixed_task, eta, beta, discounting)
    scale = 1.0 / (1.0 - discount) if return_scale is None else return_scale
    rows = num_histories(num_tasks, num_sequences)

    def init():
        return SchedulerState(
            q_table=jnp.zeros((rows, num_tasks), jnp.float32),
            counts=jnp.zeros((rows, num_tasks), jnp.int32),
        )

    def sample(state, key, history, h):
        if name == "fixed":
            return jnp.asarray(fixed_task, jnp.int32)
        if name == "sac_u":
            return jax.random.randint(key, (), 0, num_tasks, jnp.int32)
        logits = state.q_table[history_index(history, h, num_tasks)] / eta  # [K]
        return jax.random.categorical(key, logits).astype(jnp.int32)

    def update(state, history, seq_returns):
        rows_h = jax.vmap(lambda h: history_index(history, h, num_tasks))(jnp.arange(num_sequences))
        counts = state.counts.at[rows_h, history].add(1)
        if name != "sac_q":
            return state.replace(counts=counts)
        r = returns_to_go(seq_returns, discount, sequence_steps, discounting) / scale  # [H]
        q = state.q_table
        for h in range(num_sequences):  # sequential: rows differ, but keep the EMA explicit
            old = q[rows_h[h], history[h]]
            q = q.at[rows_h[h], history[h]].set(old + beta * (r[h] - old))
        return SchedulerState(q_table=q, counts=counts)

    return Scheduler(init=init, sample=sample, update=update)
