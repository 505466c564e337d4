"""Proprioceptive rewards of Hafner et al. (CoRL 2020), written for one control step.

Shape letters: n feet, j reference points per foot, K tasks. Vmap at the call site for batches.
"""

import jax
from flax import struct


@struct.dataclass
class Proprio:
    """Proprioceptive estimates at one control step (all vectors in the yaw-aligned frame F_H).

    roll, pitch: [] torso attitude (rad). gyro: [3] torso rate in the torso frame (rad/s).
    feet: [n, j, 3] foot reference points at t. feet_prev: [n, j, 3] the same points at t - dt.
    dt: [] control period (s). target: [2] ReachTarget target in F_H (zeros when unused).
    """

    roll: jax.Array  # []
    pitch: jax.Array  # []
    gyro: jax.Array  # [3]
    feet: jax.Array  # [n, j, 3]
    feet_prev: jax.Array  # [n, j, 3]
    dt: jax.Array  # []
    target: jax.Array  # [2]
