"""Task registry, task sets and success criteria of Hafner et al. (CoRL 2020).

Shape letters: T time (control steps of one sequence), n feet, K tasks.

Task names are static Python strings. The fixed tasks are in `TASKS`; `lift_foot_<i>` (i = 1..n) is
generated per creature from its number of feet. `EXCLUDED` removes tasks the paper does not run on a
creature (Daisy3 has no LiftFoot_1: "N/A" in the paper's Table 1).

Success criteria (paper, appendix "Evaluation"): "average speed of 0.1 m/s for the walk tasks,
0.05 rad/s for the turn task, average height of 1 cm for the feet ... without exceeding a roll or
pitch angle of ±0.4 radians", measured on the first 400-step sequence of an episode. They are
computed from privileged simulator state (evaluation only; rewards never read it):
`info["privileged"]` of `hebijax.env.step` with float scalars per step `vx`, `vy` (true torso
velocity in F_H, m/s), `yaw_rate` (rad/s), `roll`, `pitch` (rad), `height` (m) and
`foot_height_<i>` (m, foot i's lowest point above the stand foot's lowest point).
"""

import dataclasses
import numbers
import re

import jax
import jax.numpy as jnp
from flax import struct

KINDS = ("stand", "turn", "walk", "lift", "reach")


@dataclasses.dataclass(frozen=True)
class TaskSpec:
    """Static description of one task.

    kind: one of `KINDS`. direction: walk direction v̂ in F_H (walk only). turn: +1 left, -1
    right (turn only). foot: 1-based foot index i (lift only).
    """

    name: str
    kind: str
    direction: tuple[float, float] = (0.0, 0.0)
    turn: float = 0.0
    foot: int = 0


TASKS: dict[str, TaskSpec] = {
    "stand_upright": TaskSpec("stand_upright", "stand"),
    "turn_left": TaskSpec("turn_left", "turn", turn=1.0),
    "turn_right": TaskSpec("turn_right", "turn", turn=-1.0),
    "walk_forward": TaskSpec("walk_forward", "walk", direction=(1.0, 0.0)),
    "walk_backward": TaskSpec("walk_backward", "walk", direction=(-1.0, 0.0)),
    "walk_left": TaskSpec("walk_left", "walk", direction=(0.0, 1.0)),
    "walk_right": TaskSpec("walk_right", "walk", direction=(0.0, -1.0)),
    "reach_target": TaskSpec("reach_target", "reach"),
}
LIFT_FOOT_PREFIX = "lift_foot_"
_LIFT_RE = re.compile(r"lift_foot_([1-9][0-9]*)")

# Tasks the paper does not run on a creature (Table 1: Daisy3 LiftFoot_1 is "N/A").
EXCLUDED: dict[str, tuple[str, ...]] = {"daisy3": ("lift_foot_1",)}

# Task sets of the experiments: multi-task (Sec. 4.2), the real-robot run (Sec. 4.5: four
# LiftFoot plus WalkForward/Backward) and ReachTarget with its auxiliaries (Sec. 4.3).
TASK_SETS: dict[str, tuple[str, ...]] = {
    "multi": ("walk_forward", "walk_backward", "stand_upright"),
    "real_robot": (
        "lift_foot_1",
        "lift_foot_2",
        "lift_foot_3",
        "lift_foot_4",
        "walk_forward",
        "walk_backward",
    ),
    # The main task comes LAST: SAC-Q (hebijax.sacx.agent) maximises the last task's return.
    "reach": ("walk_forward", "walk_backward", "stand_upright", "reach_target"),
}

# Success thresholds. From the paper's appendix: the walk speed, the turn rate, the foot height and
# the attitude bound. `reach_min_mean_reward` is NOT from the paper (it gives no ReachTarget
# threshold): our assumption, mean reward 0.5 = on average within 25 cm of the target. Both stand
# bounds, `stand_max_speed` and `stand_min_mean_reward`, are NOT from the paper either (it names no
# StandUpright threshold beyond the attitude bound): our assumptions, the reward bound added after
# the first GPU runs (docs/results/README.md, Finding 4; how each bound moves the stored stand
# cells: benchmarks/stand_threshold_probe.py).
# Level and truly still alone passed a collapsed Daisy whose legs kept moving (first-sequence
# returns 20-90 of 400 scored as successes); the paper's measure is the intention reward, so a
# stand must also earn a mean StandUpright reward of 0.5 per step (r_up + r_still under r_rot).
THRESHOLDS: dict[str, float] = {
    "walk_min_speed": 0.1,  # m/s mean torso speed along v̂
    "turn_min_yaw_rate": 0.05,  # rad/s mean yaw rate in dir
    "lift_min_height": 0.01,  # m mean height of foot i above the stand foot
    "stand_max_speed": 0.05,  # m/s mean |v_xy|; assumption (see above)
    "max_abs_roll_pitch": 0.4,  # rad, |roll| and |pitch| throughout, every task
    "reach_min_mean_reward": 0.5,  # assumption (see above)
    "stand_min_mean_reward": 0.5,  # assumption (see above)
}


def valid_tasks(n_feet: int, creature_name: str | None = None) -> tuple[str, ...]:
    """All task names valid for a creature with `n_feet` feet (minus `EXCLUDED[creature_name]`)."""
    if not isinstance(n_feet, numbers.Integral) or n_feet < 1:
        raise ValueError(f"n_feet must be a positive int, got {n_feet!r}")
    lifts = tuple(f"{LIFT_FOOT_PREFIX}{i}" for i in range(1, int(n_feet) + 1))
    excluded = EXCLUDED.get(creature_name.lower(), ()) if creature_name else ()
    return tuple(t for t in (*TASKS, *lifts) if t not in excluded)


def task_spec(task: str, n_feet: int, creature_name: str | None = None) -> TaskSpec:
    """The `TaskSpec` of `task`; ValueError naming it and the valid tasks if it does not apply."""
    valid = valid_tasks(n_feet, creature_name)
    if task not in valid:
        who = f"creature {creature_name!r} with " if creature_name else ""
        raise ValueError(f"unknown task {task!r} for {who}n_feet={n_feet}; valid tasks: {valid}")
    return parse_task(task)


def parse_task(task: str) -> TaskSpec:
    """The `TaskSpec` a task name denotes, on any creature (`task_spec` also checks that the
    creature has it): a name of `TASKS` or `lift_foot_<i>`; ValueError otherwise."""
    if task in TASKS:
        return TASKS[task]
    lift = _LIFT_RE.fullmatch(task) if isinstance(task, str) else None
    if lift is None:
        raise ValueError(f"unknown task {task!r}; valid tasks: {(*TASKS, 'lift_foot_<i>')}")
    return TaskSpec(task, "lift", foot=int(lift.group(1)))


def validate_tasks(
    task_names: tuple[str, ...], n_feet: int, creature_name: str | None = None
) -> tuple[TaskSpec, ...]:
    """Check a task set (non-empty, no duplicates, every task applies); returns the specs."""
    task_names = tuple(task_names)
    if not task_names:
        raise ValueError("task_names must not be empty")
    duplicates = sorted({t for t in task_names if task_names.count(t) > 1})
    if duplicates:
        raise ValueError(f"duplicate tasks {duplicates} in task_names {task_names}")
    return tuple(task_spec(t, n_feet, creature_name) for t in task_names)


def task_set(name: str) -> tuple[str, ...]:
    """A named task set of `TASK_SETS`; ValueError listing the known names."""
    if name not in TASK_SETS:
        raise ValueError(f"unknown task set {name!r}; known: {tuple(TASK_SETS)}")
    return TASK_SETS[name]


@struct.dataclass
class SequenceStats:
    """Per-sequence aggregates of privileged state (evaluation only), for T control steps.

    Means over the T steps of vx, vy, yaw_rate, |v_xy| = sqrt(vx² + vy²) and of each foot's
    height above the stand foot; max |roll|, max |pitch|; the accumulated intention reward.
    """

    mean_vx: jax.Array  # []
    mean_vy: jax.Array  # []
    mean_yaw_rate: jax.Array  # []
    mean_speed: jax.Array  # []
    mean_foot_height: jax.Array  # [n]
    max_abs_roll: jax.Array  # []
    max_abs_pitch: jax.Array  # []
    reward_sum: jax.Array  # []
    num_steps: int = struct.field(pytree_node=False, default=0)


_REQUIRED = ("vx", "vy", "yaw_rate", "roll", "pitch")


def _foot_keys(privileged: dict) -> tuple[str, ...]:
    """`foot_height_1..n` in foot order; ValueError if the numbering has gaps."""
    feet = sorted(int(k[len("foot_height_") :]) for k in privileged if k.startswith("foot_height_"))
    if feet != list(range(1, len(feet) + 1)):
        raise ValueError(f"foot_height_<i> keys must be numbered 1..n, got {feet}")
    return tuple(f"foot_height_{i}" for i in feet)


def sequence_stats(privileged_per_step: dict, rewards_t: jax.Array) -> SequenceStats:
    """Aggregate one sequence: `privileged_per_step[key]` is [T], `rewards_t` is [T].

    Pass the first `sequence_steps` (400) steps of an episode for the paper's protocol.
    """
    missing = [k for k in _REQUIRED if k not in privileged_per_step]
    if missing:
        raise ValueError(f"privileged_per_step lacks {missing}; required: {_REQUIRED}")
    p = {k: jnp.asarray(v, jnp.float32) for k, v in privileged_per_step.items()}
    rewards_t = jnp.asarray(rewards_t, jnp.float32)  # [T]
    if rewards_t.ndim != 1 or any(p[k].shape != rewards_t.shape for k in _REQUIRED):
        shapes = {k: p[k].shape for k in _REQUIRED}
        raise ValueError(f"need [T] arrays of one length: rewards_t {rewards_t.shape}, {shapes}")
    feet = _foot_keys(p)
    heights = jnp.stack([p[k] for k in feet], axis=-1) if feet else jnp.zeros((len(rewards_t), 0))
    return SequenceStats(
        mean_vx=jnp.mean(p["vx"]),
        mean_vy=jnp.mean(p["vy"]),
        mean_yaw_rate=jnp.mean(p["yaw_rate"]),
        mean_speed=jnp.mean(jnp.hypot(p["vx"], p["vy"])),
        mean_foot_height=jnp.mean(heights, axis=0),  # [n]
        max_abs_roll=jnp.max(jnp.abs(p["roll"])),
        max_abs_pitch=jnp.max(jnp.abs(p["pitch"])),
        reward_sum=jnp.sum(rewards_t),
        num_steps=int(rewards_t.shape[0]),
    )


def task_metric(spec: TaskSpec, stats: SequenceStats) -> jax.Array:
    """The task's physical measure on one sequence: mean speed along v̂ (walk, m/s), mean yaw
    rate in the turn's direction (turn, rad/s), foot i's mean height (lift, m), mean |v_xy|
    (stand, m/s) or the mean reward per step (reach)."""
    if spec.kind == "walk":
        return spec.direction[0] * stats.mean_vx + spec.direction[1] * stats.mean_vy
    if spec.kind == "turn":
        return spec.turn * stats.mean_yaw_rate
    if spec.kind == "lift":
        return stats.mean_foot_height[spec.foot - 1]
    if spec.kind == "stand":
        return stats.mean_speed
    return stats.reward_sum / max(stats.num_steps, 1)


def criterion_met(spec: TaskSpec, metric, mean_reward):
    """The task-specific part of the success test (before the attitude bound), from the
    sequence's `task_metric` and its mean intention reward per step. Traceable; on the host it
    gives the same answer from a stored record's metric and return, up to float32 rounding
    exactly at a threshold (`hebijax.evaluate.failure_mode`)."""
    th = THRESHOLDS
    if spec.kind == "walk":
        return metric >= th["walk_min_speed"]
    if spec.kind == "turn":
        return metric >= th["turn_min_yaw_rate"]
    if spec.kind == "lift":
        return metric >= th["lift_min_height"]
    if spec.kind == "stand":
        return (metric <= th["stand_max_speed"]) & (mean_reward >= th["stand_min_mean_reward"])
    return mean_reward >= th["reach_min_mean_reward"]


def _criterion(spec: TaskSpec, stats: SequenceStats) -> jax.Array:
    mean_reward = stats.reward_sum / max(stats.num_steps, 1)
    return criterion_met(spec, task_metric(spec, stats), mean_reward)


def success(task: str, stats: SequenceStats, creature_name: str | None = None) -> jax.Array:
    """Whether `task` passes on one sequence: its criterion and |roll|, |pitch| <= 0.4 throughout.

    Returns a bool scalar array (use `bool(...)` on the host); traceable under jit/vmap.
    """
    n_feet = stats.mean_foot_height.shape[-1]
    spec = task_spec(task, max(n_feet, 1), creature_name)
    if spec.kind == "lift" and spec.foot > n_feet:
        raise ValueError(f"task {task!r} needs foot_height_{spec.foot}; stats have {n_feet} feet")
    bound = THRESHOLDS["max_abs_roll_pitch"]
    level = (stats.max_abs_roll <= bound) & (stats.max_abs_pitch <= bound)
    return _criterion(spec, stats) & level


def evaluate(
    task: str, privileged_per_step: dict, rewards_t: jax.Array, creature_name: str | None = None
) -> tuple[jax.Array, jax.Array]:
    """(passed, accumulated intention reward) of `task` on one sequence of [T] records."""
    stats = sequence_stats(privileged_per_step, rewards_t)
    return success(task, stats, creature_name), stats.reward_sum
