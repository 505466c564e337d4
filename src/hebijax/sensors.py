"""On-board sensing of a HEBI creature: module IMUs and encoders, torso and feet estimates.

Shape letters: A actuated joints (= modules, each with an IMU), k modules mounted on the torso,
n feet, j reference points per foot, h history length (h = 2 in the paper), U passive wheels.

Paper, appendix "Action and Observation Details": every module has a filtered orientation
estimate, an accelerometer and a gyroscope. The torso roll/pitch/gyro come from "a simple
kinematics equation ... based on the estimates of all modules directly attached to it": a module
housing mounted on the torso has a fixed rotation R_ti (torso ← IMU), so each such module gives
the world-up direction in the torso frame u_i = R_ti·R_iᵀ·e_z and the torso rate R_ti·ω_i. The
estimate averages the k modules (normalised mean of u_i; mean rate) and reads, for the yaw-pitch-
roll convention R = Rz(ψ)·Ry(θ)·Rx(φ) with u = (−sin θ, cos θ·sin φ, cos θ·cos φ):
φ = atan2(u_y, u_z), θ = atan2(−u_x, √(u_y² + u_z²)). Yaw is ignored.

Feet points f^H_ij (the yaw-free frame F_H at the torso origin, z up): forward kinematics from the
joint encoders (and the measured wheel angles for skates) with the torso at the origin in the
identity orientation gives p^T_ij in the torso frame; f^H = Ry(θ̂)·Rx(φ̂)·p^T with the estimated
attitude. Without noise this equals Rz(ψ)ᵀ·(p_ij − p_torso) of the simulator's sites.

Module IMUs: the filtered orientation is the IMU site's orientation; the gyro is the site body's
angular velocity in the IMU frame; the accelerometer is the mean specific force over the last
control step, ((v_t − v_{t−Δ})/Δ + g·e_z) in the IMU frame, from the site velocities.

Noise (`SensorNoise`, all zero by default) is Gaussian, drawn from the key the env passes.
"""

import dataclasses
import functools

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from flax import struct
from mujoco import mjx

GRAVITY = 9.81  # m/s², MuJoCo's default |opt.gravity|


@dataclasses.dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of additive Gaussian sensor noise (all off by default)."""

    joint_pos: float = 0.0  # rad, output encoder
    joint_vel: float = 0.0  # rad/s
    deflection: float = 0.0  # rad
    deflection_vel: float = 0.0  # rad/s
    temperature: float = 0.0  # °C, winding and housing estimates
    gyro: float = 0.0  # rad/s
    accel: float = 0.0  # m/s²
    orientation: float = 0.0  # rad, per-module tilt of the filtered orientation
    wheel_pos: float = 0.0  # rad, skate wheel encoders

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, int | float) and value >= 0.0):
                raise ValueError(f"SensorNoise.{f.name} = {value!r}; must be a float >= 0")

    @property
    def enabled(self) -> bool:
        return any(getattr(self, f.name) > 0.0 for f in dataclasses.fields(self))


@dataclasses.dataclass(frozen=True)
class SensorLayout:
    """Static indices resolved once per creature (numpy; closed over by jitted code)."""

    imu_site_ids: np.ndarray  # [A]
    imu_body_ids: np.ndarray  # [A]
    torso_imus: np.ndarray  # [k] indices into A of modules mounted on the torso
    r_torso_imu: np.ndarray  # [k, 3, 3] R_ti, torso ← IMU
    foot_site_ids: np.ndarray  # [n, j]
    torso_site_id: int
    joint_qpos_adr: np.ndarray  # [A]
    joint_dof_adr: np.ndarray  # [A]
    wheel_qpos_adr: np.ndarray  # [U]
    root_qpos_adr: int


@struct.dataclass
class Imu:
    """Per-module IMU readings in each module's IMU frame."""

    orientation: jax.Array  # [A, 3, 3] filtered orientation, world ← IMU
    gyro: jax.Array  # [A, 3] rad/s
    accel: jax.Array  # [A, 3] m/s², specific force (reads +g·up at rest)
    velocity: jax.Array  # [A, 3] world-frame IMU velocity (kept to difference the next step)


@struct.dataclass
class Estimate:
    """Torso and feet estimates at one control step."""

    roll: jax.Array  # []
    pitch: jax.Array  # []
    gyro: jax.Array  # [3] torso frame
    feet: jax.Array  # [n, j, 3] in F_H


@struct.dataclass
class History:
    """The last h estimates, index 0 newest."""

    roll: jax.Array  # [h]
    pitch: jax.Array  # [h]
    gyro: jax.Array  # [h, 3]
    feet: jax.Array  # [h, n, j, 3]


def _layout(mj_model: mujoco.MjModel, spec) -> SensorLayout:
    d = mujoco.MjData(mj_model)
    d.qpos[:] = np.asarray(spec.init_qpos)
    mujoco.mj_kinematics(mj_model, d)
    imu_ids = np.asarray(spec.imu_site_ids, np.int32)
    bodies = mj_model.site_bodyid[imu_ids]
    on_torso = np.flatnonzero(np.isin(bodies, np.asarray(spec.torso_module_body_ids)))
    if on_torso.size == 0:
        raise ValueError(f"creature {spec.name!r}: no module IMU is mounted on the torso")
    r_torso = d.site_xmat[spec.torso_site_id].reshape(3, 3)
    r_imu = d.site_xmat[imu_ids[on_torso]].reshape(-1, 3, 3)
    return SensorLayout(
        imu_site_ids=imu_ids,
        imu_body_ids=bodies.astype(np.int32),
        torso_imus=on_torso.astype(np.int32),
        r_torso_imu=np.einsum("ba,kbc->kac", r_torso, r_imu),  # R_tᵀ·R_i
        foot_site_ids=np.asarray(spec.foot_site_ids, np.int32),
        torso_site_id=int(spec.torso_site_id),
        joint_qpos_adr=np.asarray(spec.joint_qpos_adr, np.int32),
        joint_dof_adr=np.asarray(spec.joint_dof_adr, np.int32),
        wheel_qpos_adr=np.asarray(spec.wheel_qpos_adr, np.int32),
        root_qpos_adr=int(spec.root_qpos_adr),
    )


_LAYOUTS: dict[int, tuple[object, SensorLayout]] = {}


def layout(creature) -> SensorLayout:
    """The creature's `SensorLayout` (cached per creature object)."""
    hit = _LAYOUTS.get(id(creature))
    if hit is None or hit[0] is not creature:
        hit = (creature, _layout(creature.mj_model, creature.spec))
        _LAYOUTS[id(creature)] = hit
    return hit[1]


def site_velocity(data: mjx.Data, model: mjx.Model, site_ids, body_ids) -> jax.Array:
    """World-frame linear velocity of sites [S, 3] from MuJoCo's com-based `cvel`."""
    cvel = data.cvel[body_ids]  # [S, 6] (ω, v at the subtree com of the body's root)
    com = data.subtree_com[model.body_rootid[body_ids]]  # [S, 3]
    offset = data.site_xpos[site_ids] - com
    return cvel[:, 3:] + jnp.cross(cvel[:, :3], offset)


def read_imu(lay: SensorLayout, model: mjx.Model, data: mjx.Data, prev_velocity, dt) -> Imu:
    """Noise-free module IMUs. `data` must have current kinematics and `cvel` (see env)."""
    rot = data.site_xmat[lay.imu_site_ids]  # [A, 3, 3]
    omega = data.cvel[lay.imu_body_ids, :3]  # [A, 3] world frame
    vel = site_velocity(data, model, lay.imu_site_ids, lay.imu_body_ids)  # [A, 3]
    acc_world = (vel - prev_velocity) / dt + jnp.array([0.0, 0.0, GRAVITY])
    return Imu(
        orientation=rot,
        gyro=jnp.einsum("aji,aj->ai", rot, omega),
        accel=jnp.einsum("aji,aj->ai", rot, acc_world),
        velocity=vel,
    )


def add_imu_noise(imu: Imu, noise: SensorNoise, key: jax.Array) -> Imu:
    """Gyro/accel noise and a small random tilt of each module's orientation estimate."""
    if not (noise.gyro or noise.accel or noise.orientation):
        return imu
    k_g, k_a, k_o = jax.random.split(key, 3)
    tilt = noise.orientation * jax.random.normal(k_o, imu.gyro.shape)  # [A, 3] rotation vector
    return imu.replace(
        orientation=jnp.einsum("aij,ajk->aik", imu.orientation, _rotvec_matrix(tilt)),
        gyro=imu.gyro + noise.gyro * jax.random.normal(k_g, imu.gyro.shape),
        accel=imu.accel + noise.accel * jax.random.normal(k_a, imu.accel.shape),
    )


def _rotvec_matrix(v: jax.Array) -> jax.Array:
    """First-order rotation matrices I + [v]× for small rotation vectors [A, 3] → [A, 3, 3]."""
    x, y, z = v[:, 0], v[:, 1], v[:, 2]
    one = jnp.ones_like(x)
    rows = [[one, -z, y], [z, one, -x], [-y, x, one]]
    return jnp.stack([jnp.stack(r, -1) for r in rows], -2)


def roll_pitch_from_up(up: jax.Array) -> tuple[jax.Array, jax.Array]:
    """Roll, pitch of the torso from the world-up direction in the torso frame [3]."""
    roll = jnp.arctan2(up[1], up[2])
    pitch = jnp.arctan2(-up[0], jnp.sqrt(up[1] ** 2 + up[2] ** 2))
    return roll, pitch


def torso_attitude(lay: SensorLayout, imu: Imu) -> tuple[jax.Array, jax.Array, jax.Array]:
    """Roll, pitch and torso gyro [3] from the k torso-mounted modules (module docstring)."""
    r_ti = jnp.asarray(lay.r_torso_imu, imu.orientation.dtype)  # [k, 3, 3]
    r_i = imu.orientation[lay.torso_imus]  # [k, 3, 3] world ← IMU
    up_imu = r_i[:, 2, :]  # [k, 3] = R_iᵀ·e_z
    up = jnp.einsum("kab,kb->ka", r_ti, up_imu).mean(0)  # [3]
    up = up / jnp.linalg.norm(up)
    gyro = jnp.einsum("kab,kb->ka", r_ti, imu.gyro[lay.torso_imus]).mean(0)  # [3]
    roll, pitch = roll_pitch_from_up(up)
    return roll, pitch, gyro


def yaw_free_rotation(roll: jax.Array, pitch: jax.Array) -> jax.Array:
    """Ry(pitch)·Rx(roll) [3, 3]: torso frame → F_H."""
    cr, sr, cp, sp = jnp.cos(roll), jnp.sin(roll), jnp.cos(pitch), jnp.sin(pitch)
    rx = jnp.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = jnp.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    return ry @ rx


def feet_in_torso(
    lay: SensorLayout, model: mjx.Model, data: mjx.Data, joint_pos: jax.Array, wheel_pos
) -> jax.Array:
    """Feet points [n, j, 3] in the torso frame by forward kinematics from encoder angles."""
    root = lay.root_qpos_adr
    qpos = data.qpos.at[root : root + 7].set(jnp.array([0, 0, 0, 1, 0, 0, 0], data.qpos.dtype))
    qpos = qpos.at[lay.joint_qpos_adr].set(joint_pos)
    if lay.wheel_qpos_adr.size:
        qpos = qpos.at[lay.wheel_qpos_adr].set(wheel_pos)
    return feet_in_torso_of(lay, mjx.kinematics(model, data.replace(qpos=qpos)))


def feet_in_torso_of(lay: SensorLayout, data: mjx.Data) -> jax.Array:
    """Feet points [n, j, 3] in the torso frame from `data`'s current kinematics.

    With noise-free encoders this equals `feet_in_torso` (the torso-relative geometry does not
    depend on the root pose), without a second forward-kinematics pass."""
    origin = data.site_xpos[lay.torso_site_id]  # [3]
    r_torso = data.site_xmat[lay.torso_site_id]  # [3, 3] world ← torso
    pts = data.site_xpos[lay.foot_site_ids] - origin  # [n, j, 3]
    return jnp.einsum("ba,njb->nja", r_torso, pts)


def true_feet_in_yaw_frame(lay: SensorLayout, data: mjx.Data) -> jax.Array:
    """Simulator feet sites in F_H [n, j, 3] (privileged reference for tests and evaluation)."""
    r = data.site_xmat[lay.torso_site_id]  # [3, 3] world ← torso
    yaw = jnp.arctan2(r[1, 0], r[0, 0])
    c, s = jnp.cos(yaw), jnp.sin(yaw)
    rz_t = jnp.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])  # Rz(yaw)ᵀ
    pts = data.site_xpos[lay.foot_site_ids] - data.site_xpos[lay.torso_site_id]
    return jnp.einsum("ab,njb->nja", rz_t, pts)


def true_roll_pitch(lay: SensorLayout, data: mjx.Data) -> tuple[jax.Array, jax.Array]:
    """True torso roll and pitch (privileged), from the torso site's world-up direction."""
    r = data.site_xmat[lay.torso_site_id]  # [3, 3]
    return roll_pitch_from_up(r[2, :])


def estimate(
    lay: SensorLayout,
    model: mjx.Model,
    data: mjx.Data,
    imu: Imu,
    joint_pos,
    wheel_pos,
    exact_encoders: bool = False,
) -> Estimate:
    """Torso attitude, gyro and feet points in F_H from module readings.

    `exact_encoders` (static): the readings are `data`'s own joint angles (no encoder noise), so
    the feet come from `data`'s kinematics instead of a forward-kinematics pass of their own."""
    roll, pitch, gyro = torso_attitude(lay, imu)
    if exact_encoders:
        feet_t = feet_in_torso_of(lay, data)  # [n, j, 3]
    else:
        feet_t = feet_in_torso(lay, model, data, joint_pos, wheel_pos)  # [n, j, 3]
    feet = jnp.einsum("ab,njb->nja", yaw_free_rotation(roll, pitch), feet_t)
    return Estimate(roll=roll, pitch=pitch, gyro=gyro, feet=feet)


def init_history(est: Estimate, h: int) -> History:
    """History of length h filled with one estimate."""
    rep = functools.partial(jnp.repeat, repeats=h, axis=0)
    return History(
        roll=rep(est.roll[None]),
        pitch=rep(est.pitch[None]),
        gyro=rep(est.gyro[None]),
        feet=rep(est.feet[None]),
    )


def push_history(hist: History, est: Estimate) -> History:
    """Shift by one control step; index 0 becomes `est`."""

    def push(old, new):
        return jnp.concatenate([new[None], old[:-1]], axis=0)

    return History(
        roll=push(hist.roll, est.roll),
        pitch=push(hist.pitch, est.pitch),
        gyro=push(hist.gyro, est.gyro),
        feet=push(hist.feet, est.feet),
    )
