"""A tiny MJX pendulum with two tasks implementing `EnvFns`, for learner tests and sanity runs.

Shape letters: O = 3 observations, A = 1 action, K = 2 tasks.

Model: one rigid pole (capsule, 1 kg, 0.5 m, hanging down at q = 0) on a hinge with damping
0.5 N m s, driven by a motor with gear `max_torque` (default 4 N m, above the 2.45 N m = m g l/2
gravity torque at horizontal, so the pole can be lifted without pumping). Physics dt 0.01 s,
5 substeps per control step (0.05 s), episodes of 100 control steps (5 s), two scheduler
sequences of 50 steps.

Observation [cos q, sin q, qdot / 5]; action in [-1, 1] scaled by the gear. Tasks (rewards in
[0, 1]):
- "hang_still": r = (1 + cos q)/2 * exp(-qdot^2)  (1 hanging at rest),
- "swing_up":   r = ((1 - cos q)/2)^2              (1 upright).
The last task, "swing_up", is the main task for SAC-Q. Known answer: a policy that lifts the pole
straight up and balances it there reaches the top in under 1 s, so its mean swing-up reward per
step can exceed 0.8; spinning the pole at full torque gives about 3/8 (the mean of
((1 - cos q)/2)^2 over a uniform angle), the initial random policy (sigma ~ 0.65) stays near the
bottom with a mean below 0.2. The square makes balancing clearly better than spinning (with the
unsquared reward, 0.5 vs 1, learning stalled on spinning for ~80 episodes).
The initial angle and velocity are uniform in [-0.2, 0.2] (rad, rad/s).
"""

import jax
import jax.numpy as jnp
import mujoco
from flax import struct
from mujoco import mjx

from hebijax.sacx.types import EnvFns

TASKS = ("hang_still", "swing_up")

_XML = """
<mujoco model="toy_pendulum">
  <option timestep="0.01" gravity="0 0 -9.81"/>
  <worldbody>
    <body name="pole">
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.5"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.04" mass="1"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="hinge" gear="{gear}"/>
  </actuator>
</mujoco>
"""


@struct.dataclass
class ToyState:
    qpos: jax.Array  # [1]
    qvel: jax.Array  # [1]


def _obs(qpos: jax.Array, qvel: jax.Array) -> jax.Array:
    return jnp.stack([jnp.cos(qpos[0]), jnp.sin(qpos[0]), qvel[0] / 5.0])  # [O]


def _rewards(qpos: jax.Array, qvel: jax.Array) -> jax.Array:
    c = jnp.cos(qpos[0])
    hang = 0.5 * (1.0 + c) * jnp.exp(-jnp.square(qvel[0]))
    up = jnp.square(0.5 * (1.0 - c))
    return jnp.stack([hang, up])  # [K], order of TASKS


def make_pendulum(
    max_torque: float = 4.0,
    n_substeps: int = 5,
    episode_steps: int = 100,
    sequence_steps: int = 50,
) -> EnvFns:
    """Build the toy pendulum's `EnvFns` (see the module docstring)."""
    if max_torque <= 0.0:
        raise ValueError(f"max_torque={max_torque}: need > 0")
    if episode_steps % sequence_steps:
        raise ValueError(
            f"episode_steps={episode_steps} must be a multiple of sequence_steps={sequence_steps}"
        )
    mj_model = mujoco.MjModel.from_xml_string(_XML.format(gear=max_torque))
    model = mjx.put_model(mj_model)
    data0 = mjx.make_data(model)

    def reset(key):
        k1, k2 = jax.random.split(key)
        qpos = jax.random.uniform(k1, (1,), minval=-0.2, maxval=0.2)
        qvel = jax.random.uniform(k2, (1,), minval=-0.2, maxval=0.2)
        return ToyState(qpos=qpos, qvel=qvel), _obs(qpos, qvel)

    def step(state, action):
        ctrl = jnp.clip(action, -1.0, 1.0).astype(data0.ctrl.dtype)
        data = data0.replace(qpos=state.qpos, qvel=state.qvel, ctrl=ctrl)
        data = jax.lax.fori_loop(0, n_substeps, lambda _, d: mjx.step(model, d), data)
        new = ToyState(qpos=data.qpos, qvel=data.qvel)
        rewards = _rewards(new.qpos, new.qvel)
        angle = jnp.mod(new.qpos[0] + jnp.pi, 2.0 * jnp.pi) - jnp.pi
        info = {"angle": angle, "angvel": new.qvel[0]}
        info.update({f"reward/{n}": rewards[i] for i, n in enumerate(TASKS)})
        return new, _obs(new.qpos, new.qvel), rewards, info

    return EnvFns(
        reset=reset,
        step=step,
        obs_dim=3,
        act_dim=1,
        num_tasks=len(TASKS),
        episode_steps=episode_steps,
        sequence_steps=sequence_steps,
    )
