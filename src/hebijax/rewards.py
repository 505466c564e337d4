"""Proprioceptive rewards of Hafner et al. (CoRL 2020), appendix "Reward Details", for one step.

Shape letters: n feet, j reference points per foot, K tasks. Everything here is written for ONE
control step (no batch axis); vmap at the call site. Task names are static Python strings.

Frames: F_H has the torso origin, an x-y plane parallel to the world's and no yaw w.r.t. the torso.
Definitions (paper, with these interpretations fixed):
- foot point f_i(t) = f_ij(t) with j = argmin_j f_ij(t)·z; the same j is used at t - dt, so
  δf_i = (f_i(t) - f_i(t - dt)) / dt.
- stand foot a = argmin_i f_i(t)·z; torso velocity δT = -δf_a; v_xy = (δT)_xy.
- `Proprio.stand_foot` picks the foot whose motion is read as the torso's (δT and r_feet):
  "lowest_at_t" is the paper's a. "lowest_over_step" is a' = argmin_i max(f_i(t)·z,
  f_i(t - dt)·z), the foot lowest throughout the control step. a' = a on every step where the
  lowest foot does not change; on a switch step it does not read a landing foot, still moving
  in the world, as the stand foot (benchmarks/stance_probe.py, docs/results Finding 10).
  r_lift's reference height is always the paper's a.
All rewards use only proprioceptive estimates, except `reach_target`, which reads the virtual
target's position relative to the torso (`Proprio.target`), a simulator-given quantity.
Task names are checked against the number of feet only; check a task set against a creature
(e.g. Daisy3 has no lift_foot_1) once with `hebijax.tasks.validate_tasks`.
"""

import math
from collections.abc import Sequence

import jax
import jax.numpy as jnp
from flax import struct

from hebijax import tasks as tasks_lib

H_LIFT = 0.05  # m, the paper's "threshold of 5 cm"; h_lift = 1 gives its literal min(1, h)
REACH_RADIUS = 0.5  # m, "zero when the target is more than 50 cm away" (Sec. 4.3)
UPRIGHT_MARGIN = 0.4  # rad, r_up margin
GYRO_MARGIN = 0.5  # rad/s, r_rot margin
_ATANH_SQRT_095 = math.atanh(math.sqrt(0.95))  # ≈ 2.178
STAND_FOOT_READINGS = ("lowest_at_t", "lowest_over_step")  # see the module docstring


@struct.dataclass
class Proprio:
    """Proprioceptive estimates at one control step (all vectors in the yaw-aligned frame F_H).

    roll, pitch: [] torso attitude (rad). gyro: [3] torso rate in the torso frame (rad/s).
    feet: [n, j, 3] foot reference points at t. feet_prev: [n, j, 3] the same points at t - dt.
    dt: [] control period (s). target: [2] ReachTarget target in F_H (zeros when unused).
    stand_foot: static, one of STAND_FOOT_READINGS (the foot read as the torso's motion).
    """

    roll: jax.Array  # []
    pitch: jax.Array  # []
    gyro: jax.Array  # [3]
    feet: jax.Array  # [n, j, 3]
    feet_prev: jax.Array  # [n, j, 3]
    dt: jax.Array  # []
    target: jax.Array  # [2]
    stand_foot: str = struct.field(pytree_node=False, default="lowest_at_t")


def precision_cost(v: jax.Array, target: jax.Array, margin: float) -> jax.Array:
    """c_prec(v, t, m) = tanh(|(v - t)·w|)², w = atanh(√0.95) / m; so c_prec(t ± m) = 0.95."""
    w = _ATANH_SQRT_095 / margin
    return jnp.tanh(jnp.abs((v - target) * w)) ** 2


def foot_points(p: Proprio) -> tuple[jax.Array, jax.Array]:
    """(f(t) [n, 3], f(t - dt) [n, 3]): each foot's lowest point at t, and that point at t - dt."""
    j = jnp.argmin(p.feet[..., 2], axis=-1)  # [n]
    f_t = jnp.take_along_axis(p.feet, j[:, None, None], axis=1)[:, 0]  # [n, 3]
    f_tm1 = jnp.take_along_axis(p.feet_prev, j[:, None, None], axis=1)[:, 0]  # [n, 3]
    return f_t, f_tm1


def foot_kinematics(p: Proprio) -> tuple[jax.Array, jax.Array, jax.Array]:
    """(f [n, 3], δf [n, 3], a []): lowest point per foot, its velocity, the stand foot index."""
    f_t, f_tm1 = foot_points(p)
    a = jnp.argmin(f_t[:, 2])  # []
    return f_t, (f_t - f_tm1) / p.dt, a


def velocity_foot(p: Proprio) -> tuple[jax.Array, jax.Array]:
    """(δf [n, 3], b []): foot velocities and the foot b read as the torso's motion (δT = -δf_b).

    b is the paper's stand foot a ("lowest_at_t") or the foot lowest throughout the step,
    argmin_i max(f_i(t)·z, f_i(t - dt)·z) ("lowest_over_step"), per `p.stand_foot`."""
    f_t, f_tm1 = foot_points(p)
    df = (f_t - f_tm1) / p.dt  # [n, 3]
    if p.stand_foot == "lowest_at_t":
        return df, jnp.argmin(f_t[:, 2])
    return df, jnp.argmin(jnp.maximum(f_t[:, 2], f_tm1[:, 2]))


def torso_velocity_xy(p: Proprio) -> jax.Array:
    """v_xy = (δT)_xy with δT = -δf_b, b the foot of `velocity_foot`. [2]"""
    df, b = velocity_foot(p)
    return -df[b, :2]


def upright(p: Proprio) -> jax.Array:
    """r_up = 1 - c_prec(√(φ² + θ²), 0, 0.4), φ roll, θ pitch."""
    tilt = jnp.sqrt(p.roll**2 + p.pitch**2)
    return 1.0 - precision_cost(tilt, 0.0, UPRIGHT_MARGIN)


def still(p: Proprio) -> jax.Array:
    """r_still = -|v_xy|."""
    return -jnp.linalg.norm(torso_velocity_xy(p))


def rotation_gate(p: Proprio, r: jax.Array) -> jax.Array:
    """r_rot(r) = min(k·r, r), k = 1 - c_prec(g_z, 0, 0.5); rotation_gate(p, 1) = k."""
    k = 1.0 - precision_cost(p.gyro[2], 0.0, GYRO_MARGIN)
    return jnp.minimum(k * r, r)


def lift(p: Proprio, foot: int, h_lift: float = H_LIFT) -> jax.Array:
    """r_lift(i) = min(1, h / h_lift), h = f_i·z - f_a·z (foot 1-based; paper: h_lift = 1)."""
    f_t, _, a = foot_kinematics(p)
    h = f_t[foot - 1, 2] - f_t[a, 2]
    return jnp.minimum(1.0, h / h_lift)


def torso_velocity(p: Proprio, direction: tuple[float, float]) -> jax.Array:
    """r_torso(v̂) = r_rot(v̂ · v_xy)."""
    v_hat = jnp.asarray(direction, jnp.float32)
    return rotation_gate(p, jnp.dot(v_hat, torso_velocity_xy(p)))


def feet_swing(p: Proprio, direction: tuple[float, float]) -> jax.Array:
    """r_feet(v̂) = r_rot((1/n) Σ_i v̂ · v_swing_i), v_swing_i = (δf_i + δT)_xy."""
    df, b = velocity_foot(p)
    v_swing = df[:, :2] - df[b, :2]  # [n, 2]  δT = -δf_b
    v_hat = jnp.asarray(direction, jnp.float32)
    return rotation_gate(p, jnp.mean(v_swing @ v_hat))


def reach(p: Proprio) -> jax.Array:
    """r_reach = max(0, 1 - d / 0.5), d = |target_xy| (torso at the F_H origin; simulator-given)."""
    return jnp.maximum(0.0, 1.0 - jnp.linalg.norm(p.target) / REACH_RADIUS)


def stand_upright_reward(p: Proprio) -> jax.Array:
    """r_StandUpright = r_rot(r_still + r_up)."""
    return rotation_gate(p, still(p) + upright(p))


def turn_reward(p: Proprio, direction: float) -> jax.Array:
    """r_Turn(dir) = dir · g_z + 0.1 · r_up (left dir = +1, right dir = -1)."""
    return direction * p.gyro[2] + 0.1 * upright(p)


def lift_foot_reward(p: Proprio, foot: int, h_lift: float = H_LIFT) -> jax.Array:
    """r_LiftFoot(i) = r_rot(r_lift(i) + 0.1 · r_still + 0.1 · r_up)."""
    return rotation_gate(p, lift(p, foot, h_lift) + 0.1 * still(p) + 0.1 * upright(p))


def walk_reward(p: Proprio, direction: tuple[float, float]) -> jax.Array:
    """r_Walk(v̂) = r_torso(v̂) + 0.5 · r_feet(v̂) + 0.1 · r_up."""
    return torso_velocity(p, direction) + 0.5 * feet_swing(p, direction) + 0.1 * upright(p)


def _check(p: Proprio, h_lift: float) -> int:
    """Validate static shapes and h_lift; return n (number of feet)."""
    if p.feet.ndim != 3 or p.feet.shape[-1] != 3 or p.feet.shape != p.feet_prev.shape:
        raise ValueError(
            f"Proprio.feet and feet_prev must be [n, j, 3], got {p.feet.shape}, "
            f"{p.feet_prev.shape} (vmap the batch axis away)"
        )
    if not h_lift > 0:
        raise ValueError(f"h_lift must be > 0 (m), got {h_lift!r}")
    if p.stand_foot not in STAND_FOOT_READINGS:
        raise ValueError(
            f"Proprio.stand_foot = {p.stand_foot!r}; allowed: {', '.join(STAND_FOOT_READINGS)}"
        )
    return p.feet.shape[0]


def task_reward(task: str, proprio: Proprio, *, h_lift: float = H_LIFT) -> jax.Array:
    """The reward [] of one task (names in `hebijax.tasks`); ValueError listing the valid names."""
    spec = tasks_lib.task_spec(task, _check(proprio, h_lift))
    if spec.kind == "stand":
        return stand_upright_reward(proprio)
    if spec.kind == "turn":
        return turn_reward(proprio, spec.turn)
    if spec.kind == "walk":
        return walk_reward(proprio, spec.direction)
    if spec.kind == "lift":
        return lift_foot_reward(proprio, spec.foot, h_lift)
    return reach(proprio)


def task_rewards(
    task_names: Sequence[str], proprio: Proprio, *, h_lift: float = H_LIFT
) -> jax.Array:
    """Rewards [K] of a static task set, in the order of `task_names`."""
    if isinstance(task_names, str) or not task_names:
        raise ValueError(f"task_names must be a non-empty sequence of names, got {task_names!r}")
    return jnp.stack([task_reward(t, proprio, h_lift=h_lift) for t in task_names])


_DIRECTIONS = {
    k[len("walk_") :]: v.direction for k, v in tasks_lib.TASKS.items() if v.kind == "walk"
}


def reward_terms(proprio: Proprio, *, h_lift: float = H_LIFT) -> dict[str, jax.Array]:
    """Every reward term [] for logging: `reward/<term>` (per direction / foot where it has one).

    Keys: upright, still, rotation_gate (k), reach, torso_velocity_<dir>, feet_swing_<dir> for
    dir in forward/backward/left/right, lift_<i> for i = 1..n. `reward/reach` is 1 when the
    target is unused (zeros).
    """
    n = _check(proprio, h_lift)
    terms = {
        "reward/upright": upright(proprio),
        "reward/still": still(proprio),
        "reward/rotation_gate": rotation_gate(proprio, jnp.float32(1.0)),
        "reward/reach": reach(proprio),
    }
    for name, v_hat in _DIRECTIONS.items():
        terms[f"reward/torso_velocity_{name}"] = torso_velocity(proprio, v_hat)
        terms[f"reward/feet_swing_{name}"] = feet_swing(proprio, v_hat)
    for i in range(1, n + 1):
        terms[f"reward/lift_{i}"] = lift(proprio, i, h_lift)
    return terms
