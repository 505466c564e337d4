"""`CreatureSpec` (index maps resolved once from MJCF names) and `Creature` (docs/CONTRACTS.md).

Shape letters: A actuated joints, n feet, j reference points per foot.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
from mujoco import mjx

from hebijax.creatures import design as dz
from hebijax.creatures import parts
from hebijax.creatures import terrain as tr


@dataclasses.dataclass(frozen=True)
class CreatureSpec:
    """Frozen, hashable description of a compiled creature (tuples, ints, floats, strs only)."""

    name: str
    n_feet: int
    points_per_foot: int
    act_dim: int
    joint_names: tuple[str, ...]  # [A]
    hebi_models: tuple[str, ...]  # [A] "X5-4" | "X5-9" | "X8-9" | "X8-16"
    joint_qpos_adr: tuple[int, ...]  # [A]
    joint_dof_adr: tuple[int, ...]  # [A]
    actuator_ids: tuple[int, ...]  # [A] motor actuators, gear 1, ctrl = joint torque (N·m)
    default_pose: tuple[float, ...]  # [A] α (rad)
    action_low: tuple[float, ...]  # [A] δmin (rad, relative to α)
    action_high: tuple[float, ...]  # [A] δmax
    joint_range_low: tuple[float, ...]  # [A] absolute (rad)
    joint_range_high: tuple[float, ...]  # [A]
    foot_site_ids: tuple[tuple[int, ...], ...]  # [n][j]
    torso_body_id: int
    torso_site_id: int
    torso_module_body_ids: tuple[int, ...]  # housings mounted on the torso (with an IMU)
    imu_site_ids: tuple[int, ...]  # [A] one per actuator module, in action order
    wheel_qpos_adr: tuple[int, ...]  # passive skate wheels (empty otherwise)
    wheel_dof_adr: tuple[int, ...]
    root_qpos_adr: int  # free joint: pos (3) then quat (4)
    init_qpos: tuple[float, ...]  # [nq] default pose, feet on the ground
    mass_kg: float
    terrain: str
    pedestal_geom_ids: tuple[int, ...]  # empty unless terrain == "pedestals"


@dataclasses.dataclass(frozen=True, eq=False)
class Creature:
    """A compiled creature. Not a pytree: jitted code closes over it.

    Hashed and compared by identity (`eq=False`), so it can also be a static jit argument.
    `data_sizes` are `mjx.make_data`'s buffer sizes for MJX's Warp implementation (naconmax:
    contacts of all worlds together, njmax: constraint rows per world); empty for JAX
    (`creatures.with_physics_impl`).
    """

    mj_model: mujoco.MjModel
    mjx_model: mjx.Model
    spec: CreatureSpec
    data_sizes: tuple[tuple[str, int], ...] = ()

    @property
    def physics_impl(self) -> str:
        """The MJX implementation of `mjx_model`: "jax" or "warp"."""
        return str(self.mjx_model.impl.name).lower()

    def make_data(self) -> mjx.Data:
        """`mjx.make_data` of this creature's implementation (one world, default state)."""
        impl = self.physics_impl
        if impl == "jax":
            return mjx.make_data(self.mj_model)
        return mjx.make_data(self.mj_model, impl=impl, **dict(self.data_sizes))


def _id(m: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    i = mujoco.mj_name2id(m, kind, name)
    if i < 0:
        raise ValueError(f"MJCF has no {kind.name} named {name!r}")
    return int(i)


def _foot_sites(m: mujoco.MjModel, d: dz.Design) -> tuple[tuple[int, ...], ...]:
    feet = []
    for leg in d.legs:
        j = parts.FEET[leg.foot.kind].points
        feet.append(
            tuple(_id(m, mujoco.mjtObj.mjOBJ_SITE, f"{leg.name}_foot_p{k}") for k in range(j))
        )
    if len({len(f) for f in feet}) != 1:
        raise ValueError(f"{d.name}: feet have different numbers of reference points")
    return tuple(feet)


def _wheels(m: mujoco.MjModel) -> tuple[tuple[int, ...], tuple[int, ...]]:
    ids = [
        i
        for i in range(m.njnt)
        if "_wheel_" in (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i) or "")
    ]
    return tuple(int(m.jnt_qposadr[i]) for i in ids), tuple(int(m.jnt_dofadr[i]) for i in ids)


def resolve_spec(m: mujoco.MjModel, d: dz.Design, terrain: str) -> CreatureSpec:
    """Resolves every index the other modules need from MJCF names, once."""
    joints = d.joints
    obj = mujoco.mjtObj
    jids = [_id(m, obj.mjOBJ_JOINT, j.name) for j in joints]
    torso = _id(m, obj.mjOBJ_BODY, "torso")
    modules = tuple(
        i
        for i in range(m.nbody)
        if m.body_parentid[i] == torso and m.body(i).name.endswith("_housing")
    )
    key = _id(m, obj.mjOBJ_KEY, "home")
    wheel_q, wheel_v = _wheels(m)
    feet = _foot_sites(m, d)
    return CreatureSpec(
        name=d.name,
        n_feet=len(feet),
        points_per_foot=len(feet[0]),
        act_dim=len(joints),
        joint_names=tuple(j.name for j in joints),
        hebi_models=tuple(j.model for j in joints),
        joint_qpos_adr=tuple(int(m.jnt_qposadr[i]) for i in jids),
        joint_dof_adr=tuple(int(m.jnt_dofadr[i]) for i in jids),
        actuator_ids=tuple(_id(m, obj.mjOBJ_ACTUATOR, j.name) for j in joints),
        default_pose=tuple(float(j.default) for j in joints),
        action_low=tuple(float(j.d_low) for j in joints),
        action_high=tuple(float(j.d_high) for j in joints),
        joint_range_low=tuple(float(m.jnt_range[i, 0]) for i in jids),
        joint_range_high=tuple(float(m.jnt_range[i, 1]) for i in jids),
        foot_site_ids=feet,
        torso_body_id=torso,
        torso_site_id=_id(m, obj.mjOBJ_SITE, "torso"),
        torso_module_body_ids=modules,
        imu_site_ids=tuple(_id(m, obj.mjOBJ_SITE, f"{j.name}_imu") for j in joints),
        wheel_qpos_adr=wheel_q,
        wheel_dof_adr=wheel_v,
        root_qpos_adr=int(m.jnt_qposadr[_id(m, obj.mjOBJ_JOINT, "root")]),
        init_qpos=tuple(float(x) for x in np.asarray(m.key_qpos[key])),
        mass_kg=float(np.sum(m.body_mass)),
        terrain=terrain,
        pedestal_geom_ids=tr.pedestal_geom_ids(m) if terrain == "pedestals" else (),
    )
