"""From a validated config to the learner's pieces: the hebijax env as `EnvFns`, lanes, records.

Shape letters: E lanes, N control steps per chunk, K tasks, A actions, O observation size.

`make_env_fns` adapts `hebijax.env` (physical actions d in [δmin, δmax], proprioceptive estimates)
to the learner's interface (actions in [-1, 1], rewards [K] of every task, a flat float `info`).
Rewards are computed from the `Proprio` estimates only; the privileged simulator quantities are
passed through `info` under `privileged/<name>` for the evaluation protocol and never reach the
learner's inputs. `sequence_records` turns a chunk's per-step records into the protocol's
per-sequence records on the host.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from hebijax import creatures, rewards, sharding, tasks
from hebijax import env as henv
from hebijax import replay as rb
from hebijax.config import ConfigError
from hebijax.evaluate import SequenceRecord
from hebijax.sacx import agent
from hebijax.sacx.types import EnvFns

# Fixed observation scaling (obs - offset) * scale per named slice of `env.obs_layout`: the
# temperatures (°C, ~30-155) are centred on the 32 °C ambient and scaled by 1/50; every other
# observation is already O(1) in rad, rad/s or m.
TEMPERATURE_OFFSET_C = 32.0
TEMPERATURE_SCALE = 1.0 / 50.0


def _flatten_info(info: dict[str, Any]) -> dict[str, jax.Array]:
    flat = {}
    for key, value in info.items():
        if isinstance(value, dict):
            flat |= {f"{key}/{k}": jnp.asarray(v, jnp.float32) for k, v in value.items()}
        else:
            flat[key] = jnp.asarray(value, jnp.float32)
    return flat


def action_to_offset(action, low, high):
    """The policy's action in [-1, 1] -> the set-point offset in [δmin, δmax] (affine, per joint;
    numpy or jax arrays)."""
    return low + 0.5 * (action + 1.0) * (high - low)


def make_env_fns(
    creature, env_config, task_names: tuple[str, ...], h_lift: float, num_intentions: int = 0
) -> EnvFns:
    """The hebijax robot env behind the learner's `EnvFns` interface (docs/CONTRACTS.md).

    The env's reward channels are the rewards of `task_names` [R]; the learner has
    `num_intentions` intentions (0: one per task). A task-per-lane run has 1 intention per lane
    and R = len(task_names) channels, each lane picking its own (`Experiment.reward_index`)."""
    spec = creature.spec
    low = jnp.asarray(spec.action_low, jnp.float32)  # [A]
    high = jnp.asarray(spec.action_high, jnp.float32)  # [A]

    def reset(key):
        state, obs, _ = henv.reset(creature, env_config, key)
        return state, obs

    def step(state, action):
        d = action_to_offset(action, low, high)
        state, obs, proprio, info = henv.step(creature, env_config, state, d)
        r = rewards.task_rewards(task_names, proprio, h_lift=h_lift)  # [R]
        terms = rewards.reward_terms(proprio, h_lift=h_lift)
        return state, obs, r, _flatten_info(info) | terms

    return EnvFns(
        reset=reset,
        step=step,
        obs_dim=henv.obs_dim(creature, env_config),
        act_dim=spec.act_dim,
        num_tasks=num_intentions or len(task_names),
        episode_steps=env_config.episode_steps,
        sequence_steps=env_config.sequence_steps,
        num_rewards=len(task_names),
    )


def observation_scaling(creature, env_config) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Per-feature (offset, scale) from the named observation layout."""
    layout = henv.obs_layout(creature, env_config)
    dim = henv.obs_dim(creature, env_config)
    offset, scale = np.zeros(dim), np.ones(dim)
    for name, sl in layout.items():
        if "temp" in name:
            offset[sl], scale[sl] = TEMPERATURE_OFFSET_C, TEMPERATURE_SCALE
    return tuple(map(float, offset)), tuple(map(float, scale))


def lane_layout(
    task_names: tuple[str, ...], num_seeds: int, task_per_lane: bool, num_arms: int = 1
) -> list[tuple[str, ...]]:
    """The tasks of every lane, in its intention order: all tasks in each of `num_seeds` lanes,
    or with `task_per_lane` one task per cell, lane = cell * num_seeds + seed; with arms
    (config.arms) that layout once per arm, lane = arm * lanes_per_arm + the above."""
    if task_per_lane:
        one_arm = [(t,) for t in task_names for _ in range(num_seeds)]
    else:
        one_arm = [tuple(task_names)] * num_seeds
    return one_arm * num_arms


def lane_count(num_seeds: int, num_tasks: int, task_per_lane: bool, num_arms: int = 1) -> int:
    """How many lanes `lane_layout` lays out (num_arms 0 counts as one arm)."""
    return num_seeds * (num_tasks if task_per_lane else 1) * max(1, num_arms)


def arm_names(arms_text: str) -> list[str]:
    """The arm names of a config.arms string (config.json's), [""] when it has none."""
    from hebijax.configs import split_arms

    return [name for name, _ in split_arms(arms_text)] or [""]


@dataclasses.dataclass(frozen=True)
class Experiment:
    """Everything a run needs, built once from a validated config.

    Lanes: `num_seeds` independent seeds of one SAC-X learner over all `task_names`; or, with
    `task_per_lane`, one single-task cell per task with `num_seeds` lanes each, side by side in
    one program (lane = cell * num_seeds + seed; no data or parameters are shared).
    """

    creature: Any
    task_names: tuple[str, ...]
    env_config: Any
    agent_config: agent.AgentConfig
    env_fns: EnvFns
    num_seeds: int
    seed: int
    chunk_steps: int
    task_per_lane: bool = False
    # config.arms: (name, kl_init row) per arm; () is one arm with the agent config's row
    arms: tuple[tuple[str, tuple[float, ...]], ...] = ()

    @property
    def num_arms(self) -> int:
        return max(1, len(self.arms))

    @property
    def lanes_per_arm(self) -> int:
        return lane_count(self.num_seeds, len(self.task_names), self.task_per_lane)

    @property
    def num_lanes(self) -> int:
        return self.num_arms * self.lanes_per_arm

    def _check_lane(self, lane: int) -> None:
        if not 0 <= lane < self.num_lanes:
            raise ValueError(f"lane={lane}: the run has lanes 0..{self.num_lanes - 1}")

    def lane_tasks(self, lane: int) -> tuple[str, ...]:
        """The tasks lane `lane` learns, in its intention order."""
        self._check_lane(lane)
        return lane_layout(self.task_names, self.num_seeds, self.task_per_lane)[
            lane % self.lanes_per_arm
        ]

    def lane_arm(self, lane: int) -> str:
        """The config.arms name of lane `lane` ("" without arms)."""
        self._check_lane(lane)
        return self.arms[lane // self.lanes_per_arm][0] if self.arms else ""

    def kl_init(self) -> np.ndarray:
        """[E, LANE_ROW] float32: each lane's per-lane settings (agent.kl_init_row of its arm)."""
        if not self.arms:
            return agent.default_kl_init(self.agent_config, self.num_lanes)
        rows = [row for _, row in self.arms for _ in range(self.lanes_per_arm)]
        return np.asarray(rows, np.float32)

    def reward_index(self) -> np.ndarray:
        """[E, K] int32: the env reward channel (index into task_names) of each lane's intention."""
        rows = [
            [self.task_names.index(t) for t in self.lane_tasks(e)] for e in range(self.num_lanes)
        ]
        return np.asarray(rows, np.int32)

    @functools.cached_property
    def mesh(self):
        """Lanes over several local devices (hebijax.sharding); None on one device."""
        return sharding.default_mesh(self.num_lanes)

    def init_state(self) -> agent.TrainState:
        # one key per lane of an arm, the same keys in every arm: arm lanes are paired seeds
        keys = jax.random.split(jax.random.key(self.seed), self.lanes_per_arm)
        keys = keys[np.arange(self.num_lanes) % self.lanes_per_arm]  # [E]
        if self.mesh is not None:
            return sharding.init_sharded(
                self.agent_config,
                self.env_fns,
                keys,
                self.mesh,
                self.reward_index(),
                self.kl_init(),
            )
        return agent.init(
            self.agent_config, self.env_fns, keys, self.reward_index(), self.kl_init()
        )

    def with_budget(self, budget_episodes: int) -> Experiment:
        """This experiment as planned for another budget: only the replay's size differs."""
        steps = budget_episodes * self.env_fns.episode_steps
        return dataclasses.replace(
            self, agent_config=dataclasses.replace(self.agent_config, total_env_steps=steps)
        )

    def replay_segments(self) -> int:
        """S, the replay slots each lane holds (`replay.num_segments` of the budget)."""
        c = self.agent_config
        return rb.num_segments(c.replay_capacity, c.total_env_steps, c.segment_length)

    def grow_replay(self, state: agent.TrainState) -> agent.TrainState:
        """A state restored from a smaller budget, with every lane's replay grown to this one's
        size (`replay.grow`: the same segments are sampled from the same keys)."""
        segments = self.replay_segments()
        grow = jax.jit(jax.vmap(lambda r: rb.grow(r, segments)))  # new shapes: nothing to donate
        return state.replace(replay=grow(state.replay))

    def place(self, state: agent.TrainState) -> agent.TrainState:
        """Put a restored state where the chunk expects it (its lane shards, if any)."""
        return state if self.mesh is None else sharding.shard_state(state, self.mesh)

    @property
    def per_lane_updates(self) -> bool:
        """Whether the lanes differ in U (arms that set learner_steps_per_env_step)."""
        return len({float(u) for u in self.kl_init()[:, agent.LANE_ROW - 1]}) > 1

    @property
    def fixed_updates(self) -> int | None:
        """Every lane's U when it is one integer and agent.update_loop is "fixed" (the updates'
        loop then has a static length), else None."""
        lane_u = self.kl_init()[:, agent.LANE_ROW - 1]
        return agent.fixed_update_count(self.agent_config, lane_u)

    @functools.cached_property
    def train_chunk(self):
        args = (self.agent_config, self.env_fns, self.chunk_steps)
        loop = dict(per_lane_updates=self.per_lane_updates, fixed_updates=self.fixed_updates)
        if self.mesh is not None:
            return sharding.make_sharded_chunk(*args, self.mesh, **loop)
        return agent.make_train_chunk(*args, **loop)

    def chunk_key(self, chunk_index: int) -> jax.Array:
        """The key of chunk i: a pure function of (seed, i), so a resumed run replays exactly."""
        return jax.random.fold_in(jax.random.key(self.seed + 1_000_003), chunk_index)


def build(cfg, built: dict) -> Experiment:
    """`built` is `configs.validate(cfg)`: creature, tasks, env and agent configs."""
    creature, names, env_cfg = built["creature"], built["tasks"], built["env"]
    env_cfg = dataclasses.replace(env_cfg, use_target="reach_target" in names)
    per_lane = bool(cfg.task_per_lane)
    lanes = lane_count(cfg.num_seeds, len(names), per_lane, len(built.get("arms", ())))
    creature = creatures.with_physics_impl(creature, cfg.get("physics_impl", "jax"), lanes)
    creature = creatures.with_warp_opt(creature, built.get("warp_opt", {}))
    env_fns = make_env_fns(creature, env_cfg, names, cfg.h_lift, 1 if per_lane else 0)
    offset, scale = observation_scaling(creature, env_cfg)
    agent_cfg = dataclasses.replace(built["agent"], obs_offset=offset, obs_scale=scale)
    for name in agent.COMPILED_IN_FIELDS:  # compile each in where an arm sets it
        most = max((getattr(a, name) for _, a in built.get("arms", ())), default=0.0)
        if most > getattr(agent_cfg, name):
            agent_cfg = dataclasses.replace(agent_cfg, **{name: most})
    try:
        agent_cfg.validate_for_env(env_fns)
    except ValueError as err:
        message = str(err).replace("AgentConfig.", "")
        raise ConfigError(f"config.agent.{message}") from None
    return Experiment(
        creature=creature,
        task_names=names,
        env_config=env_cfg,
        agent_config=agent_cfg,
        env_fns=env_fns,
        num_seeds=cfg.num_seeds,
        seed=cfg.seed,
        chunk_steps=cfg.chunk_episodes * env_cfg.episode_steps,
        task_per_lane=per_lane,
        arms=tuple((n, tuple(agent.kl_init_row(a).tolist())) for n, a in built.get("arms", ())),
    )


def task_metric(task: str, stats: tasks.SequenceStats, n_feet: int) -> float:
    """The task's physical measure on one sequence (reported as e.g. the final walk velocity)."""
    return float(tasks.task_metric(tasks.task_spec(task, n_feet), stats))


def sequence_records(
    records: dict, lane: int, task_names: tuple[str, ...], sequence_steps: int, creature_name: str
) -> list[SequenceRecord]:
    """Per-sequence protocol records of one lane from a chunk's per-step records (host numpy).

    Only complete sequences are returned (chunks are aligned to episodes). Episodes are 1-based.
    """
    step = np.asarray(records["step_in_episode"][lane])  # [N]
    episode = np.asarray(records["episode"][lane])  # [N]
    intention = np.asarray(records["intention"][lane])  # [N]
    r = np.asarray(records["rewards"][lane])  # [N, K]
    info = {k: np.asarray(v[lane]) for k, v in records["info"].items()}
    privileged = {k.split("/", 1)[1]: v for k, v in info.items() if k.startswith("privileged/")}
    n_feet = sum(k.startswith("foot_height_") for k in privileged)
    out = []
    starts = np.flatnonzero(step % sequence_steps == 0)
    for s in starts:
        e = s + sequence_steps
        if e > len(step) or episode[e - 1] != episode[s]:
            continue
        k = int(intention[s])
        task = task_names[k]
        stats = tasks.sequence_stats({n: v[s:e] for n, v in privileged.items()}, r[s:e, k])
        out.append(
            SequenceRecord(
                episode=int(episode[s]) + 1,
                sequence=int(step[s]) // sequence_steps,
                task=task,
                reward=float(stats.reward_sum),
                success=bool(tasks.success(task, stats, creature_name)),
                metric=task_metric(task, stats, n_feet),
                max_abs_roll_pitch=max(float(stats.max_abs_roll), float(stats.max_abs_pitch)),
            )
        )
    return out
