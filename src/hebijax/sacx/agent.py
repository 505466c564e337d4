"""The SAC-X agent: config, per-lane train state, and one jitted `train_chunk` over vmapped lanes.

Shape letters: E lanes, N control steps per chunk, K intentions (tasks), A actions, O observation
size, H sequences per episode, B batch of segments, L segment length.

One lane is one single-robot SAC-X run (seed paper: one actor, data "at a data rate comparable to
experiments on a single real robot"). Actor and learner run in lock-step (SACX.md 7.2 [REC]): per
control step the lane
  1. picks an intention at every sequence start t = h * xi with its scheduler,
  2. samples a_raw ~ N(mu_k(s), sigma_k(s)) from the ONLINE policy and stores a_raw and log b,
  3. steps the env with clip(a_raw, -1, 1) and stores the rewards of all K tasks (the env's
     reward channels picked by the lane's `reward_index`),
  4. at an episode end updates the scheduler (SAC-Q) and resets the env,
  5. runs floor(accumulated U) learner updates, where U = `learner_steps_per_env_step`
     (fractional allowed: 0.25 is one update every 4 env steps, so updates per env step average
     exactly U), once `min_replay_steps` env steps of data exist. U is a per-lane setting: lanes
     of one program may differ in it (config.arms) when the chunk is built with
     `per_lane_updates=True` (`make_train_chunk`).
The learner's work per robot second is therefore a fixed, logged setting, not the speed of the
hardware. Lanes (seeds, task sets, variants) are a leading axis E under `jax.vmap`; all lanes share
the step counters (they start together and advance together), so episode resets and the number of
updates are decided once per step for all lanes with real (unbatched) control flow. Lanes share no
data or randomness: each has its own PRNG key, and lane i alone gives the same result as lane i in a
batch: bitwise with `lane_batching="map"`, to the last few bits with "vmap" (see `over_lanes`).

SAC-Q (`scheduler="sac_q"`): the LAST task of the env's task list is the main task whose return
the scheduler maximises.
"""

import dataclasses
import math
import time
from collections import Counter
from collections.abc import Callable, Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import optax
from flax import struct

from hebijax import precision
from hebijax import replay as rb
from hebijax.sacx import losses
from hebijax.sacx.networks import Networks, Params, gaussian_log_prob, make_networks
from hebijax.sacx.schedulers import (
    DISCOUNTINGS,
    SCHEDULERS,
    Scheduler,
    SchedulerState,
    make_scheduler,
)
from hebijax.sacx.types import EnvFns

TARGET_UPDATES = ("hard", "polyak")
# AgentConfig fields held per lane in the TrainState (`kl_init` rows), so lanes of one program
# may differ in them (config.arms); every other field is static, one value per program.
PER_LANE_FIELDS = (
    "policy_kl_mean_weight",
    "policy_kl_std_weight",
    "policy_kl_mean_epsilon",
    "policy_kl_std_epsilon",
    "policy_preact_weight",
    "policy_preact_limit",
    "policy_smooth_weight",
    "policy_grad_clip",
    "policy_kl_dual_rate",
    "policy_kl_normalize",
    "learner_steps_per_env_step",
)
# Per-lane fields whose code is compiled in only where the program's config sets them > 0
# (experiment.build takes the largest over config.arms), so that a program without them is
# bitwise the one before they existed; lanes at 0 in such a program are unchanged.
COMPILED_IN_FIELDS = ("policy_grad_clip", "policy_kl_normalize")
# Width of a lane's row of per-lane settings (`kl_init_row`): one entry per PER_LANE_FIELDS.
LANE_ROW = len(PER_LANE_FIELDS)
LANE_BATCHING = ("vmap", "map")
UPDATE_LOOPS = ("fixed", "dynamic")
# Number of times each chunk function was traced, keyed by `make_train_chunk(..., name=)`.
TRACE_COUNTS: Counter = Counter()


@dataclasses.dataclass(frozen=True)
class AgentConfig:
    """SAC-X hyper-parameters (SACX.md section 8; defaults are its recommended values)."""

    segment_length: int = 10  # L, Retrace segment length [REC = acme SVG0]
    num_value_samples: int = 10  # N, target-policy samples for V' [REC]
    batch_size: int = 32  # B segments per update [REC]
    learner_steps_per_env_step: float = 1.0  # U [REC]; fractional allowed
    entropy_alpha: float = 1e-3  # alpha [REC = acme SVG0]
    # Weights of a trust region KL(pi_target || pi) in the policy loss, MPO's decoupled mean and
    # std parts (losses.decoupled_gaussian_kl); 0, 0 is the seed's plain SVG(0) (Finding 5).
    policy_kl_mean_weight: float = 0.0
    policy_kl_std_weight: float = 0.0
    # With an epsilon, that part's weight is a per-lane multiplier that starts at the weight above
    # and adapts so the KL to the last target copy stays near epsilon (nats, summed over actions):
    # w <- w * exp(rate * clip(KL / epsilon - 1, -1, 1)) every update (losses.adapt_kl_weight);
    # the rate is per lane (an arm may set it; Finding 12: at 0.01 the weight can run away).
    policy_kl_mean_epsilon: float | None = None
    policy_kl_std_epsilon: float | None = None
    policy_kl_dual_rate: float = 0.01
    # Global-norm clip of the policy's gradient before Adam (0: off, the seed and the shipped
    # learner). Finding 12: when the adapted KL weight overshoots (to ~1e3), the gradient's norm
    # reaches ~1e5 and Adam's second moment then mutes the policy for ~4 episodes; a clip
    # bounds that moment. Per lane; the critic is never clipped by it (grad_clip_norm clips both).
    # The clip is compiled in only where the program's config has it > 0 (experiment.build sets
    # it from config.arms), so a program without it is bitwise the one before the field existed.
    policy_grad_clip: float = 0.0
    # 1: divide the policy's gradient by (1 + the two trust-region weights), so the loss Adam
    # sees is (L_pi + w_mean KL_mean + w_std KL_std) / (1 + w_mean + w_std): the same balance of
    # its terms, but a scale that no longer grows with the adapted weights (Finding 12: Adam's
    # second moment lags a weight that grows e^rate per update, its steps overshoot the KL's
    # minimum, the KL stays above epsilon and the weight climbs on). Replayed (session 42) it
    # bounds that moment but the weight still climbs and the policy still stalls; the clip does
    # more. 0: off, the shipped learner. Per lane; compiled in only where the program's config
    # has it (COMPILED_IN_FIELDS).
    policy_kl_normalize: float = 0.0
    # Saturation guard (Finding 9; losses.preact_penalty): weight of mean(relu(|z| - limit)^2)
    # over the policy heads' pre-tanh outputs z. 0 is the seed; > 0 keeps tanh's gradient alive.
    # The limit: 3 (tanh 0.995, tanh' 0.0099) by default; float32 tanh' is exactly 0 from ~8.
    policy_preact_weight: float = 0.0
    policy_preact_limit: float = losses.PREACT_LIMIT
    # Temporal smoothness (Finding 11; losses.temporal_smoothness, the temporal term of CAPS,
    # Mysore et al. 2021, squared): weight of mean((mu_{t+1} - mu_t)^2) over each replayed
    # segment's consecutive states, every intention and action. 0 is the seed.
    policy_smooth_weight: float = 0.0
    # Critic warm-up: the first `policy_delay_steps` learner steps update the critic only (the
    # policy and its Adam state stay as initialised, so Adam's bias correction starts afresh at
    # the first policy step). 0 is the seed's joint start (Finding 6 probes a delay).
    policy_delay_steps: int = 0
    target_update: str = "hard"  # "hard" copy every period, or "polyak"
    target_update_period: int = 1000  # learner steps [SACX-T]
    polyak_tau: float = 0.005
    learning_rate: float = 2e-4  # Adam, policy and critic [SEED]
    discount: float = 0.99  # gamma [SEED]
    retrace_lambda: float = 1.0  # [SACX-T]
    replay_capacity: int = 4_000_000  # transitions [SEED]
    total_env_steps: int | None = None  # caps the replay allocation when known
    min_replay_steps: int | None = None  # env steps before learning; None: one episode [REC]
    grad_clip_norm: float | None = None  # global-norm clip, off in the seed
    scheduler: str = "sac_u"  # "fixed" | "sac_u" | "sac_q"
    fixed_task: int = 0  # intention used by scheduler="fixed"
    sacq_eta: float = 0.1  # Boltzmann temperature on normalised returns [REC]
    sacq_beta: float = 0.1  # EMA step [REC]
    sacq_discounting: str = "relative"  # [REC]; "absolute" is the paper's gamma^t
    sacq_return_scale: float | None = None  # None: 1 / (1 - gamma)
    obs_16bit: bool = False  # store replay observations as float16
    policy_torso: tuple[int, ...] = (256, 256)  # [SEED]
    policy_head: tuple[int, ...] = (100,)  # [SEED/REC]
    critic_torso: tuple[int, ...] = (400, 400)  # [SEED]
    critic_head: tuple[int, ...] = (300,)  # [SEED]
    std_min: float = 0.3  # [SEED]
    std_max: float = 1.0  # [SEED]
    obs_offset: tuple[float, ...] | None = None  # fixed observation scaling (obs - offset) * scale
    obs_scale: tuple[float, ...] | None = None
    lane_batching: str = "vmap"  # "vmap" (parallel) or "map" (lax.map: bitwise lane-exact on CPU)
    # The learner's loop per control step. "fixed": where every lane's U is the same integer (the
    # shipped U = 4 and U = 1), exactly U updates behind one test of "learning has started"; a
    # GPU reads one predicate back to the host per control step. "dynamic": a loop of
    # floor(budget) updates, whose trip count the GPU reads back on every update (U + 1 reads).
    # Both give the same results; fractional or per-lane U always runs the dynamic loop.
    update_loop: str = "fixed"
    # Matmul precision of the networks (learner update and actor policy; hebijax.precision):
    # "default" lets a GPU use TF32, "highest" keeps full float32.
    matmul_precision: str = "default"

    def validate(self) -> "AgentConfig":
        """Raise ValueError naming the field, its value and what is allowed; return self."""
        positive_ints = ["segment_length", "num_value_samples", "batch_size"]
        positive_ints += ["target_update_period", "replay_capacity"]
        for name in positive_ints:
            _require(
                self,
                name,
                isinstance(getattr(self, name), int) and getattr(self, name) >= 1,
                "an int >= 1",
            )
        for name in ["learner_steps_per_env_step", "learning_rate"]:
            _require(self, name, getattr(self, name) > 0, "> 0")
        _require(self, "entropy_alpha", self.entropy_alpha >= 0, ">= 0")
        weights = ["policy_kl_mean_weight", "policy_kl_std_weight", "policy_preact_weight"]
        for name in weights + ["policy_smooth_weight", "policy_grad_clip"]:
            _require(self, name, getattr(self, name) >= 0, ">= 0")
        _require(self, "policy_preact_limit", self.policy_preact_limit > 0, "> 0")
        for part in ["mean", "std"]:
            eps = getattr(self, f"policy_kl_{part}_epsilon")
            _require(self, f"policy_kl_{part}_epsilon", eps is None or eps > 0, "None or > 0")
            if eps is not None:
                weight = getattr(self, f"policy_kl_{part}_weight")
                _require(
                    self,
                    f"policy_kl_{part}_weight",
                    weight > 0,
                    f"> 0 (the initial multiplier) when policy_kl_{part}_epsilon is set",
                )
        _require(self, "policy_kl_dual_rate", self.policy_kl_dual_rate > 0, "> 0")
        _require(self, "policy_kl_normalize", self.policy_kl_normalize in (0, 1), "0 or 1")
        _require(
            self,
            "policy_delay_steps",
            isinstance(self.policy_delay_steps, int) and self.policy_delay_steps >= 0,
            "an int >= 0",
        )
        _require(self, "discount", 0 <= self.discount < 1, "in [0, 1)")
        _require(self, "retrace_lambda", 0 <= self.retrace_lambda <= 1, "in [0, 1]")
        _require(self, "polyak_tau", 0 < self.polyak_tau <= 1, "in (0, 1]")
        _require(self, "target_update", self.target_update in TARGET_UPDATES, TARGET_UPDATES)
        _require(self, "scheduler", self.scheduler in SCHEDULERS, SCHEDULERS)
        _require(self, "lane_batching", self.lane_batching in LANE_BATCHING, LANE_BATCHING)
        _require(self, "update_loop", self.update_loop in UPDATE_LOOPS, UPDATE_LOOPS)
        _require(
            self,
            "matmul_precision",
            self.matmul_precision in precision.PRECISIONS,
            precision.PRECISIONS,
        )
        _require(self, "sacq_discounting", self.sacq_discounting in DISCOUNTINGS, DISCOUNTINGS)
        _require(self, "sacq_eta", self.sacq_eta > 0, "> 0")
        _require(self, "sacq_beta", 0 < self.sacq_beta <= 1, "in (0, 1]")
        _require(self, "std_min", 0 < self.std_min < self.std_max, "0 < std_min < std_max")
        _require(
            self,
            "grad_clip_norm",
            self.grad_clip_norm is None or self.grad_clip_norm > 0,
            "None or > 0",
        )
        for name in ["total_env_steps", "min_replay_steps"]:
            v = getattr(self, name)
            _require(self, name, v is None or (isinstance(v, int) and v >= 1), "None or int >= 1")
        for name in ["policy_torso", "policy_head", "critic_torso", "critic_head"]:
            v = getattr(self, name)
            _require(
                self,
                name,
                isinstance(v, tuple) and all(int(s) >= 1 for s in v),
                "a tuple of ints >= 1",
            )
        _require(self, "policy_torso", len(self.policy_torso) >= 1, "at least one layer")
        _require(self, "critic_torso", len(self.critic_torso) >= 1, "at least one layer")
        return self

    def validate_for_env(self, env: EnvFns) -> "AgentConfig":
        """Checks that need the env's sizes (segment/sequence/episode lengths, task ids)."""
        self.validate()
        ep, seq, length = env.episode_steps, env.sequence_steps, self.segment_length
        if ep % length:
            raise ValueError(f"segment_length={length}: must divide episode_steps={ep}")
        if seq < 1 or ep % seq:
            raise ValueError(
                f"env sequence_steps={seq}: must be >= 1 and divide episode_steps={ep}"
            )
        if self.min_replay_steps is not None and self.min_replay_steps < length:
            raise ValueError(
                f"min_replay_steps={self.min_replay_steps}: need >= segment_length={length}"
            )
        if self.scheduler == "fixed" and not 0 <= self.fixed_task < env.num_tasks:
            raise ValueError(f"fixed_task={self.fixed_task}: need in [0, {env.num_tasks})")
        for name in ["obs_offset", "obs_scale"]:
            v = getattr(self, name)
            if v is not None and len(v) != env.obs_dim:
                raise ValueError(f"{name} has length {len(v)}: need obs_dim={env.obs_dim}")
        return self

    @property
    def max_updates_per_step(self) -> int:
        return math.ceil(self.learner_steps_per_env_step)


def _require(cfg: AgentConfig, name: str, ok: bool, allowed: Any) -> None:
    if not ok:
        raise ValueError(f"AgentConfig.{name}={getattr(cfg, name)!r}: allowed {allowed}")


@struct.dataclass
class ActorCarry:
    obs: jax.Array  # [O] current observation
    intention: jax.Array  # [] int32, intention acting now
    step_in_episode: jax.Array  # [] int32
    episode: jax.Array  # [] int32, episodes started so far - 1
    history: jax.Array  # [H] int32, scheduler choices this episode
    seq_returns: jax.Array  # [H] main-task return of each sequence, discounted from its start


@struct.dataclass
class TrainState:
    """Everything one lane needs; lanes stack on a leading axis E. Arrays only (orbax-friendly)."""

    policy: Params
    critic: Params
    target_policy: Params
    target_critic: Params
    policy_opt: Any
    critic_opt: Any
    replay: rb.ReplayState
    scheduler: SchedulerState
    env_state: Any
    actor: ActorCarry
    reward_index: jax.Array  # [K] int32, the env reward channel each intention learns from
    kl_weight: jax.Array  # [2] float32, trust-region weights (mean, std), adapted when epsilons set
    kl_epsilon: jax.Array  # [2] float32, KL targets (mean, std) in nats; 0 keeps that weight fixed
    preact_weight: jax.Array  # [] float32, weight of the saturation guard (0: off)
    learner_step: jax.Array  # [] int32, learner updates done
    update_budget: jax.Array  # [] float32, accumulated U not yet spent (< 1)
    env_steps: jax.Array  # [] int32
    key: jax.Array  # [2] uint32, raw key data (jax.random.key_data)
    # New fields go here, at the end. Checkpoints name items by leaf path, so a field added
    # anywhere restores from `Checkpointer.restore(fill=...)`; but checkpoints written before
    # session 23 name them by flat index, and only fields appended here keep those readable.
    preact_limit: jax.Array  # [] float32, |z| past which the guard's penalty starts
    smooth_weight: jax.Array  # [] float32, weight of the temporal smoothness term (0: off)
    updates_per_step: jax.Array  # [] float32, this lane's U (learner_steps_per_env_step)
    policy_grad_clip: jax.Array  # [] float32, global-norm clip of the policy gradient (0: off)
    kl_dual_rate: jax.Array  # [] float32, the trust-region weights' dual step (adapt_kl_weight)
    kl_normalize: jax.Array  # [] float32, 1: policy gradient / (1 + kl weights); 0: off


@dataclasses.dataclass(frozen=True)
class Parts:
    """The static pieces built from a config and an env (closed over by jitted code)."""

    config: AgentConfig
    env: EnvFns
    nets: Networks
    scheduler: Scheduler
    optimizer: optax.GradientTransformation
    num_sequences: int
    replay_segments: int


def build(config: AgentConfig, env: EnvFns) -> Parts:
    """Validate and build networks, scheduler and optimiser."""
    c = config.validate_for_env(env)
    nets = make_networks(
        env.obs_dim,
        env.act_dim,
        env.num_tasks,
        c.policy_torso,
        c.policy_head,
        c.critic_torso,
        c.critic_head,
        c.std_min,
        c.std_max,
        c.obs_offset,
        c.obs_scale,
    )
    h = env.episode_steps // env.sequence_steps
    sched = make_scheduler(
        c.scheduler,
        env.num_tasks,
        h,
        env.sequence_steps,
        c.discount,
        c.fixed_task,
        c.sacq_eta,
        c.sacq_beta,
        c.sacq_discounting,
        c.sacq_return_scale,
    )
    opt = optax.adam(c.learning_rate)
    if c.grad_clip_norm is not None:
        opt = optax.chain(optax.clip_by_global_norm(c.grad_clip_norm), opt)
    segments = rb.num_segments(c.replay_capacity, c.total_env_steps, c.segment_length)
    return Parts(c, env, nets, sched, opt, h, segments)


def over_lanes(config: AgentConfig, fn: Callable) -> Callable:
    """fn over the leading lane axis E: jax.vmap, or lax.map (one lane at a time).

    With vmap, XLA on CPU may pick different vectorised code for different E, so lane i alone and
    lane i in a batch can differ in the last bit (measured: ~1 ulp in a few values after 100
    steps); lax.map runs the same per-lane program whatever E is, so results are bitwise equal.
    """
    if config.lane_batching == "map":
        return lambda x: jax.lax.map(fn, x)
    return jax.vmap(fn)


def _key(data: jax.Array) -> jax.Array:
    return jax.random.wrap_key_data(data)


def kl_init_row(config: AgentConfig) -> np.ndarray:
    """[LANE_ROW] float32 per-lane settings: the trust region's (mean, std) start weights, its
    (mean, std) epsilons with 0 for None (weight fixed), then the saturation guard's weight and
    limit, then the smoothness weight, the policy's gradient clip (0: off), the trust region's
    dual rate and normalisation (0 or 1), then U; the `kl_init` row of a lane that uses `config`
    (PER_LANE_FIELDS order)."""
    c = config
    eps = [0.0 if e is None else e for e in (c.policy_kl_mean_epsilon, c.policy_kl_std_epsilon)]
    guard = [c.policy_preact_weight, c.policy_preact_limit]
    row = [c.policy_kl_mean_weight, c.policy_kl_std_weight, *eps, *guard, c.policy_smooth_weight]
    row += [c.policy_grad_clip, c.policy_kl_dual_rate, c.policy_kl_normalize]
    return np.asarray([*row, c.learner_steps_per_env_step], np.float32)


def _lane_settings(kl_init: jax.Array) -> dict[str, jax.Array]:
    """The TrainState fields of kl_init rows [..., LANE_ROW] (PER_LANE_FIELDS order), float32."""
    row = jnp.asarray(kl_init, jnp.float32)
    return {
        "kl_weight": row[..., :2],
        "kl_epsilon": row[..., 2:4],
        "preact_weight": row[..., 4],
        "preact_limit": row[..., 5],
        "smooth_weight": row[..., 6],
        "policy_grad_clip": row[..., 7],
        "kl_dual_rate": row[..., 8],
        "kl_normalize": row[..., 9],
        "updates_per_step": row[..., 10],
    }


def _init_lane(
    parts: Parts, key: jax.Array, reward_index: jax.Array, kl_init: jax.Array
) -> TrainState:
    c, env = parts.config, parts.env
    k_pi, k_q, k_env, k_run = jax.random.split(key, 4)
    policy, critic = parts.nets.policy_init(k_pi), parts.nets.critic_init(k_q)
    env_state, obs = env.reset(k_env)
    h = parts.num_sequences
    actor = ActorCarry(
        obs=obs,
        intention=jnp.zeros((), jnp.int32),
        step_in_episode=jnp.zeros((), jnp.int32),
        episode=jnp.zeros((), jnp.int32),
        history=jnp.zeros((h,), jnp.int32),
        seq_returns=jnp.zeros((h,), jnp.float32),
    )
    replay = rb.init(
        parts.replay_segments,
        c.segment_length,
        env.obs_dim,
        env.act_dim,
        env.num_tasks,
        "float16" if c.obs_16bit else "float32",
    )
    zero = jnp.zeros((), jnp.int32)
    return TrainState(
        policy=policy,
        critic=critic,
        target_policy=policy,
        target_critic=critic,
        policy_opt=parts.optimizer.init(policy),
        critic_opt=parts.optimizer.init(critic),
        replay=replay,
        scheduler=parts.scheduler.init(),
        env_state=env_state,
        actor=actor,
        reward_index=reward_index.astype(jnp.int32),
        learner_step=zero,
        update_budget=jnp.zeros((), jnp.float32),
        env_steps=zero,
        key=jax.random.key_data(k_run),
        **_lane_settings(kl_init),
    )


def default_reward_index(env: EnvFns, num_lanes: int) -> jax.Array:
    """[E, K]: intention k of every lane learns from env channel k (R must be >= K)."""
    if env.reward_dim < env.num_tasks:
        raise ValueError(f"env has {env.reward_dim} reward channels for {env.num_tasks} tasks")
    return jnp.tile(jnp.arange(env.num_tasks, dtype=jnp.int32), (num_lanes, 1))


def check_reward_index(env: EnvFns, reward_index, num_lanes: int) -> None:
    """Host check of a concrete [E, K] reward_index against the env's R channels."""
    shape = tuple(reward_index.shape)
    if shape != (num_lanes, env.num_tasks):
        raise ValueError(
            f"reward_index has shape {shape}: need [E, K] = {(num_lanes, env.num_tasks)}"
        )
    if isinstance(reward_index, jax.core.Tracer):
        return
    index = np.asarray(reward_index)
    lo, hi = int(index.min()), int(index.max())
    if lo < 0 or hi >= env.reward_dim:
        raise ValueError(f"reward_index values in [{lo}, {hi}]: need [0, {env.reward_dim})")


def default_kl_init(config: AgentConfig, num_lanes: int) -> np.ndarray:
    """[E, LANE_ROW]: every lane starts with the per-lane settings of `config` (`kl_init_row`)."""
    return np.tile(kl_init_row(config), (num_lanes, 1))


def check_kl_init(kl_init, num_lanes: int) -> None:
    """Host check of a concrete [E, LANE_ROW] kl_init: weights >= 0, epsilons >= 0, U > 0."""
    shape = tuple(kl_init.shape)
    if shape != (num_lanes, LANE_ROW):
        raise ValueError(
            f"kl_init has shape {shape}: need [E, {LANE_ROW}] = {(num_lanes, LANE_ROW)} "
            f"(one column per {list(PER_LANE_FIELDS)})"
        )
    if isinstance(kl_init, jax.core.Tracer):
        return
    if np.any(np.asarray(kl_init) < 0):
        raise ValueError(f"kl_init has negative entries: {np.asarray(kl_init).tolist()}")
    if np.any(np.asarray(kl_init)[:, LANE_ROW - 1] <= 0):
        raise ValueError(
            f"kl_init's last column (learner_steps_per_env_step) must be > 0: "
            f"{np.asarray(kl_init)[:, LANE_ROW - 1].tolist()}"
        )


def check_compiled_in(config: AgentConfig, kl_init) -> None:
    """Host check: lanes of a concrete kl_init that set a COMPILED_IN_FIELDS field > 0 need its
    code compiled in, i.e. that field > 0 in config (experiment.build sets it from the arms)."""
    if isinstance(kl_init, jax.core.Tracer):
        return
    for name in COMPILED_IN_FIELDS:
        values = np.asarray(kl_init)[:, PER_LANE_FIELDS.index(name)]
        if getattr(config, name) <= 0 and np.any(values > 0):
            raise ValueError(
                f"kl_init sets {name} {values.tolist()} but config.{name} is 0: its code is "
                f"compiled in only when the config's {name} is > 0"
            )


def with_lane_settings(state: TrainState, kl_init) -> TrainState:
    """`state` with the per-lane settings of kl_init [E, LANE_ROW] (a branch's config): the
    epsilons, the guard, the smoothness weight, the policy gradient clip, the dual rate, the
    normalisation and U are replaced; a trust-region weight is
    replaced where its new epsilon is 0 (a fixed weight, a setting) and kept where it adapts
    (it is learner state then) unless the old epsilon was 0. Host-side, one process."""
    check_kl_init(kl_init, state.env_steps.shape[0])
    new = _lane_settings(kl_init)
    setting = (new["kl_epsilon"] == 0) | (state.kl_epsilon == 0)
    new["kl_weight"] = jnp.where(setting, new["kl_weight"], state.kl_weight)
    return state.replace(**new)


def init(
    config: AgentConfig,
    env: EnvFns,
    keys: jax.Array,
    reward_index: jax.Array | None = None,
    kl_init: jax.Array | None = None,
) -> TrainState:
    """One TrainState per key, stacked: keys [E] (typed PRNG keys) -> TrainState with leading E.

    reward_index [E, K] int: lane e's intention k learns from env reward channel
    reward_index[e, k]; default `default_reward_index` (channel k). kl_init [E, LANE_ROW]: lane
    e's per-lane settings (`kl_init_row`); default the config's for every lane."""
    parts = build(config, env)
    if keys.ndim != 1:
        raise ValueError(f"keys has shape {keys.shape}: need [E] typed keys (jax.random.split)")
    num_lanes = keys.shape[0]
    if reward_index is None:
        reward_index = default_reward_index(env, num_lanes)
    check_reward_index(env, reward_index, num_lanes)
    if kl_init is None:
        kl_init = default_kl_init(config, num_lanes)
    check_kl_init(kl_init, num_lanes)
    check_compiled_in(config, kl_init)
    lane = lambda xs: _init_lane(parts, *xs)
    args = (keys, jnp.asarray(reward_index), jnp.asarray(kl_init, jnp.float32))
    return jax.jit(over_lanes(config, lane))(args)


def act_step(parts: Parts, st: TrainState) -> tuple[TrainState, dict[str, Any]]:
    """One control step of one lane: schedule, act, env step, store (steps 1-3 of the docstring)."""
    env, a = parts.env, st.actor
    key, k_sched, k_act = jax.random.split(_key(st.key), 3)
    h = a.step_in_episode // env.sequence_steps
    switch = a.step_in_episode % env.sequence_steps == 0
    chosen = parts.scheduler.sample(st.scheduler, k_sched, a.history, h)
    intention = jnp.where(switch, chosen, a.intention)
    history = jnp.where(switch, a.history.at[h].set(intention), a.history)  # [H]
    with precision.scope(parts.config.matmul_precision):
        mean, std = parts.nets.policy_apply(st.policy, a.obs)  # [K, A]
    mu, sigma = mean[intention], std[intention]  # [A]
    a_raw = mu + sigma * jax.random.normal(k_act, mu.shape)  # [A]
    log_b = gaussian_log_prob(mu, sigma, a_raw)  # []
    env_state, obs, channels, info = env.step(st.env_state, jnp.clip(a_raw, -1.0, 1.0))
    rewards = channels[st.reward_index]  # [R] -> [K]
    truncated = a.step_in_episode + 1 == env.episode_steps
    replay = rb.add(st.replay, a.obs, a_raw, log_b, intention, rewards, obs, truncated)
    t_rel = a.step_in_episode - h * env.sequence_steps
    seq_returns = a.seq_returns.at[h].add(parts.config.discount**t_rel * rewards[-1])  # [H]
    record = {
        "rewards": rewards,
        "intention": intention,
        "step_in_episode": a.step_in_episode,
        "episode": a.episode,
        "info": info,
    }
    actor = ActorCarry(
        obs=obs,
        intention=intention,
        step_in_episode=a.step_in_episode + 1,
        episode=a.episode,
        history=history,
        seq_returns=seq_returns,
    )
    st = st.replace(
        env_state=env_state,
        actor=actor,
        replay=replay,
        env_steps=st.env_steps + 1,
        key=jax.random.key_data(key),
    )
    return st, record


def end_episode(parts: Parts, st: TrainState) -> TrainState:
    """Scheduler update (SAC-Q Monte-Carlo step) and env reset for one lane."""
    a = st.actor
    sched = parts.scheduler.update(st.scheduler, a.history, a.seq_returns)
    key, k_reset = jax.random.split(_key(st.key))
    env_state, obs = parts.env.reset(k_reset)
    actor = ActorCarry(
        obs=obs,
        intention=a.intention,
        step_in_episode=jnp.zeros_like(a.step_in_episode),
        episode=a.episode + 1,
        history=jnp.zeros_like(a.history),
        seq_returns=jnp.zeros_like(a.seq_returns),
    )
    return st.replace(
        scheduler=sched, env_state=env_state, actor=actor, key=jax.random.key_data(key)
    )


def update_gradients(parts: Parts, st: TrainState, seg: rb.Segment, k_v, k_pi):
    """One lane's critic and policy gradients on the batch `seg` [B, ...] (the learner step's
    first half): Retrace targets from the target nets with value-sample key `k_v`, then the
    critic loss and the policy loss (its action samples from `k_pi`).
    Returns ((grad_q, grad_pi), (loss_q, loss_pi), (aux of the targets, critic, policy))."""
    c, nets = parts.config, parts.nets
    g, aux_g = losses.critic_targets(
        nets,
        st.target_policy,
        st.target_critic,
        seg,
        k_v,
        c.num_value_samples,
        c.discount,
        c.retrace_lambda,
    )  # [B, L, K]
    (loss_q, aux_q), grad_q = jax.value_and_grad(losses.critic_loss, has_aux=True)(
        st.critic, nets, seg, g
    )
    obs = seg.obs[:, : c.segment_length]  # [B, L, O]
    (loss_pi, aux_pi), grad_pi = jax.value_and_grad(losses.policy_loss, has_aux=True)(
        st.policy,
        st.critic,
        nets,
        obs,
        k_pi,
        c.entropy_alpha,
        target_policy=st.target_policy,
        kl_mean_weight=st.kl_weight[0],
        kl_std_weight=st.kl_weight[1],
        preact_weight=st.preact_weight,
        preact_limit=st.preact_limit,
        smooth_weight=st.smooth_weight,
        consecutive=True,
    )
    return (grad_q, grad_pi), (loss_q, loss_pi), (aux_g, aux_q, aux_pi)


def learner_update(parts: Parts, st: TrainState) -> tuple[TrainState, dict[str, jax.Array]]:
    """One SAC-X learner step for one lane (SACX.md 7.1): Retrace critic + SVG(0) policy, traced
    under `config.matmul_precision`."""
    with precision.scope(parts.config.matmul_precision):
        return _learner_update(parts, st)


def _learner_update(parts: Parts, st: TrainState) -> tuple[TrainState, dict[str, jax.Array]]:
    c, opt = parts.config, parts.optimizer
    key, k_sample, k_v, k_pi = jax.random.split(_key(st.key), 4)
    seg = rb.sample(st.replay, k_sample, c.batch_size)  # [B, ...]
    (grad_q, grad_pi), (loss_q, loss_pi), (aux_g, aux_q, aux_pi) = update_gradients(
        parts, st, seg, k_v, k_pi
    )
    used_kl_weight = st.kl_weight
    kl_weight = jnp.stack(
        [
            losses.adapt_kl_weight(w, aux_pi[f"kl_{p}_to_target"], eps, st.kl_dual_rate)
            for w, p, eps in zip(st.kl_weight, ("mean", "std"), st.kl_epsilon, strict=True)
        ]
    )
    policy_grad_norm = optax.tree.norm(grad_pi)  # before normalisation and clip: the diagnostic
    norm = policy_grad_norm
    if c.policy_kl_normalize > 0:  # static: each lane then at its own setting (0: unchanged)
        scale = 1.0 / (1.0 + st.kl_normalize * jnp.sum(used_kl_weight))
        grad_pi, norm = jax.tree.map(lambda g: g * scale, grad_pi), norm * scale
    if c.policy_grad_clip > 0:  # static: each lane then clips at its own value (0: unchanged)
        grad_pi = losses.clip_global_norm(grad_pi, norm, st.policy_grad_clip)
    upd_q, critic_opt = opt.update(grad_q, st.critic_opt, st.critic)
    upd_pi, policy_opt = opt.update(grad_pi, st.policy_opt, st.policy)
    critic, policy = optax.apply_updates(st.critic, upd_q), optax.apply_updates(st.policy, upd_pi)
    if c.policy_delay_steps > 0:  # critic warm-up: keep the policy and its optimiser state
        active = st.learner_step >= c.policy_delay_steps
        keep = lambda new, old: jax.tree.map(lambda n, o: jnp.where(active, n, o), new, old)
        policy, policy_opt = keep(policy, st.policy), keep(policy_opt, st.policy_opt)
    step = st.learner_step + 1
    if c.target_update == "hard":
        t_pi = losses.hard_target_update(policy, st.target_policy, step, c.target_update_period)
        t_q = losses.hard_target_update(critic, st.target_critic, step, c.target_update_period)
    else:
        t_pi = losses.polyak_target_update(policy, st.target_policy, c.polyak_tau)
        t_q = losses.polyak_target_update(critic, st.target_critic, c.polyak_tau)
    st = st.replace(
        policy=policy,
        critic=critic,
        target_policy=t_pi,
        target_critic=t_q,
        policy_opt=policy_opt,
        critic_opt=critic_opt,
        kl_weight=kl_weight,
        learner_step=step,
        key=jax.random.key_data(key),
    )
    metrics = {
        "critic_loss": loss_q,
        "policy_loss": loss_pi,
        "mean_q": aux_q["mean_q"],
        "mean_std": aux_pi["mean_std"],
        "mean_trace": aux_g["mean_trace"],
        "frac_mean_saturated": aux_pi["frac_mean_saturated"],
        "frac_tanh_dead": aux_pi["frac_tanh_dead"],
        "kl_mean_to_target": aux_pi["kl_mean_to_target"],
        "kl_std_to_target": aux_pi["kl_std_to_target"],
        "mean_action_change": aux_pi["mean_action_change"],
        "kl_mean_weight": used_kl_weight[0],  # the weights this update's loss used
        "kl_std_weight": used_kl_weight[1],
        "policy_grad_norm": policy_grad_norm,
        "critic_grad_norm": optax.tree.norm(grad_q),
    }
    return st, metrics


# Learner diagnostics averaged over a chunk's updates (never fed back into the state).
LEARNER_DIAGNOSTICS = (
    "critic_loss",
    "policy_loss",
    "mean_q",
    "mean_std",
    "mean_trace",
    "frac_mean_saturated",
    "frac_tanh_dead",
    "kl_mean_to_target",
    "kl_std_to_target",
    "mean_action_change",
    "kl_mean_weight",
    "kl_std_weight",
    "policy_grad_norm",
    "critic_grad_norm",
)


# The TrainState fields a learner update writes (`_learner_update`); a lane past its own update
# count keeps these (`_learn_per_lane`).
LEARNER_FIELDS = (
    "policy",
    "critic",
    "target_policy",
    "target_critic",
    "policy_opt",
    "critic_opt",
    "kl_weight",
    "learner_step",
    "key",
)


def _budget(parts: Parts, st: TrainState) -> tuple[TrainState, jax.Array]:
    """Add every lane's U to its budget once learning has started; spend floor(budget).
    Returns the state with the remainder and the updates due per lane [E] int32."""
    c = parts.config
    min_steps = parts.env.episode_steps if c.min_replay_steps is None else c.min_replay_steps
    ready = st.env_steps[0] >= min_steps  # lanes advance in lock-step
    budget = jnp.where(ready, st.update_budget + st.updates_per_step, st.update_budget)  # [E]
    n = jnp.floor(budget).astype(jnp.int32)  # [E]
    return st.replace(update_budget=budget - n.astype(budget.dtype)), n


def _learn(parts: Parts, st: TrainState, acc: dict) -> tuple[TrainState, dict]:
    """Spend the accumulated U budget: floor(budget) vmapped updates, the same count for all
    lanes (every lane has the same U; `_learn_per_lane` when they differ)."""
    st, n_lanes = _budget(parts, st)
    return jax.lax.fori_loop(0, n_lanes[0], _update_all(parts), (st, acc))


def _update_all(parts: Parts) -> Callable:
    """The loop body of `_learn` and `_learn_fixed`: one vmapped update of every lane, its
    diagnostics added to the chunk's sums."""

    def body(_, carry):
        s, a = carry
        s, m = over_lanes(parts.config, lambda x: learner_update(parts, x))(s)
        a = {k: a[k] + m[k] for k in LEARNER_DIAGNOSTICS} | {"count": a["count"] + 1}
        return s, a

    return body


def _learn_fixed(parts: Parts, updates: int, st: TrainState, acc: dict):
    """`_learn` for lanes that all have the same integer U = `updates`: floor(budget) is then 0
    (learning not started) or U, so the U updates run in a loop of static length behind one
    conditional. Same results as `_learn`; on a GPU one host read of a predicate per control step
    instead of U + 1 (XLA reads a while loop's predicate back every trip when the trip count is
    not static)."""
    st, n_lanes = _budget(parts, st)
    run = lambda carry: jax.lax.fori_loop(0, updates, _update_all(parts), carry)  # noqa: E731
    return jax.lax.cond(n_lanes[0] > 0, run, lambda carry: carry, (st, acc))


def _learn_per_lane(parts: Parts, st: TrainState, acc: dict) -> tuple[TrainState, dict]:
    """`_learn` for lanes that differ in U: the loop runs the largest count of the step, and a
    lane past its own count keeps its learner state and adds nothing to its diagnostics, so each
    lane is the lane of a program at its own U (its key splits only on its own updates). The
    lanes at lower U pay for the masked updates in time, not in results."""
    st, n_lanes = _budget(parts, st)

    def lane_update(x):
        s, n, i = x
        new, m = learner_update(parts, s)
        take = i < n
        kept = {
            f: jax.tree.map(lambda a, b: jnp.where(take, a, b), getattr(new, f), getattr(s, f))
            for f in LEARNER_FIELDS
        }
        return s.replace(**kept), {k: jnp.where(take, v, 0.0) for k, v in m.items()}, take

    def body(i, carry):
        s, a = carry
        i_lanes = jnp.full_like(n_lanes, i)
        s, m, took = over_lanes(parts.config, lane_update)((s, n_lanes, i_lanes))
        a = {k: a[k] + m[k] for k in LEARNER_DIAGNOSTICS} | {"count": a["count"] + took}
        return s, a

    return jax.lax.fori_loop(0, jnp.max(n_lanes), body, (st, acc))


def _chunk_step(parts: Parts, per_lane_updates: bool, fixed_updates: int | None, carry, _):
    st, acc = carry
    st, record = over_lanes(parts.config, lambda s: act_step(parts, s))(st)
    done = st.actor.step_in_episode[0] == parts.env.episode_steps  # lock-step lanes
    reset = over_lanes(parts.config, lambda s: end_episode(parts, s))
    st = jax.lax.cond(done, reset, lambda s: s, st)
    if per_lane_updates:
        st, acc = _learn_per_lane(parts, st, acc)
    elif fixed_updates is not None:
        st, acc = _learn_fixed(parts, fixed_updates, st, acc)
    else:
        st, acc = _learn(parts, st, acc)
    return (st, acc), record


def fixed_update_count(config: AgentConfig, lane_u: Sequence[float]) -> int | None:
    """The static update count for `_learn_fixed`: every lane's U (`lane_u`, the kl_init rows'
    last column) when they are one integer and `config.update_loop == "fixed"`, else None."""
    values = {float(u) for u in lane_u}
    if config.update_loop != "fixed" or len(values) != 1:
        return None
    (u,) = values
    return int(u) if u.is_integer() and u >= 1 else None


def make_train_chunk(
    config: AgentConfig,
    env: EnvFns,
    num_steps: int,
    name: str = "train_chunk",
    per_lane_updates: bool = False,
    fixed_updates: int | None = None,
) -> Callable[[TrainState, jax.Array], tuple[TrainState, dict[str, Any]]]:
    """Jitted `train_chunk(state, key) -> (state, metrics)` advancing every lane by N steps.

    Each lane spends its own U (`TrainState.updates_per_step`, from its `kl_init` row). With
    `per_lane_updates=False` (every lane has the same U, as without arms) the update count is
    decided once for all lanes; a program whose lanes differ in U needs `per_lane_updates=True`
    (`_learn_per_lane`: masked updates, so each lane equals a program at its own U).
    `fixed_updates`: every lane's U, when it is one integer (`fixed_update_count`; the state's
    `updates_per_step` must then hold it): the updates run as a loop of that static length
    (`_learn_fixed`), with the same results.

    `key` is folded into every lane's own key (so lane i alone equals lane i in a batch). The
    state is donated. metrics: per-step records `rewards [E, N, K]`, `intention [E, N]`,
    `step_in_episode [E, N]`, `episode [E, N]`, `info` (dict of [E, N]); and `learner`, a dict of
    [E] scalars: the `LEARNER_DIAGNOSTICS` diagnostics (critic_loss, policy_loss, mean_q, mean_std,
    mean_trace, frac_mean_saturated, frac_tanh_dead, kl_mean/std_to_target, mean_action_change,
    policy/critic_grad_norm; means over this chunk's updates, 0 if none), updates (this chunk),
    learner_steps, env_steps, learner_steps_per_env_step (setting).
    """
    if num_steps < 1:
        raise ValueError(f"num_steps={num_steps}: need >= 1")
    if fixed_updates is not None and (per_lane_updates or fixed_updates < 1):
        raise ValueError(
            f"fixed_updates={fixed_updates!r}: an int >= 1 (every lane's U), and only with "
            "per_lane_updates=False"
        )
    parts = build(config, env)

    def chunk(state: TrainState, key: jax.Array):
        TRACE_COUNTS[name] += 1
        salt = jax.random.bits(key, (), jnp.uint32)
        fold = jax.vmap(lambda k: jax.random.key_data(jax.random.fold_in(_key(k), salt)))
        state = state.replace(key=fold(state.key))
        e = state.env_steps.shape[0]
        count = jnp.zeros((e,) if per_lane_updates else (), jnp.int32)
        acc = {k: jnp.zeros((e,)) for k in LEARNER_DIAGNOSTICS} | {"count": count}
        step = lambda carry, x: _chunk_step(parts, per_lane_updates, fixed_updates, carry, x)
        (state, acc), records = jax.lax.scan(step, (state, acc), None, length=num_steps)
        records = jax.tree.map(lambda x: jnp.swapaxes(x, 0, 1), records)  # [E, N, ...]
        count = acc["count"]
        learner = {k: acc[k] / jnp.maximum(count, 1) for k in LEARNER_DIAGNOSTICS}
        learner |= {
            "updates": jnp.full((e,), count),
            "learner_steps": state.learner_step,
            "env_steps": state.env_steps,
            "learner_steps_per_env_step": state.updates_per_step,
        }
        return state, records | {"learner": learner}

    return jax.jit(chunk, donate_argnums=0)


class WallClockPacer:
    """Host-side pacer: sleep so that each control step takes at least `control_dt` seconds.

    Off by default (`enabled=False`): simulation runs as fast as it can and the learner's work per
    robot second is fixed by U anyway. `wait(num_steps)` blocks until num_steps * control_dt have
    passed since the previous call (or construction) and returns the seconds slept.
    """

    def __init__(self, control_dt: float = 0.025, enabled: bool = False):
        if control_dt <= 0:
            raise ValueError(f"control_dt={control_dt}: need > 0")
        self.control_dt, self.enabled = control_dt, enabled
        self._last = time.monotonic()

    def wait(self, num_steps: int) -> float:
        slept = 0.0
        if self.enabled:
            slept = max(0.0, self._last + num_steps * self.control_dt - time.monotonic())
            time.sleep(slept)
        self._last = time.monotonic()
        return slept
