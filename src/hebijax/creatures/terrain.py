"""Terrains: a flat arena floor and a field of box pedestals with per-episode random heights.

The pedestal heights change only `mjx.Model.geom_pos[:, 2]` of the pedestal boxes (their tops sit
at the sampled height h ∈ U(0, h_max), paper appendix "Uneven Terrain"); shapes, sizes and the
compiled program stay the same, so a jitted reset never recompiles.

The field is periodic: the 16 x 16 tiles (8 m) repeat every `PEDESTAL_PERIOD` in x and y, and
after every control step each tile is placed at the copy nearest the robot
(`wrap_pedestal_xy`, a change of `geom_pos[:, :2]` only). So a robot never leaves the pedestals,
however far it walks (a paper-speed WalkForward covers 12 m in 20 s), with no extra
pedestals; a tile jumps only when it is `PEDESTAL_PERIOD / 2` = 4 m from the torso, far out of
reach. The flat start pad recurs with the same period (a 1.5 m square every 8 m).

To see the same terrain in CPU MuJoCo (rendering, checks), copy `geom_pos` into an `MjModel`; the
pedestal terrain disables MuJoCo's midphase so that moved static geoms are collided correctly.

Collision bits: the floor has contype 1, the pedestals contype 2 (both conaffinity 0); robot
collision geoms (feet, marked limbs, torso box) have conaffinity 3, so they touch both and never
each other. MJX's broadphase keeps at most `MAX_GEOM_PAIRS` candidate pairs per geom-type group
and the `MAX_CONTACT_POINTS` deepest contacts (pedestal terrain only).

Shape letters: P pedestals.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

TERRAINS = ("flat", "pedestals")
# Arena half-size: the fastest paper gait (Flori 1.45 m/s, Table 2) covers 29 m in a 20 s episode,
# so a 50 m half-size floor cannot be left from the centre [D].
ARENA_HALF_SIZE = 50.0
PEDESTAL_PITCH = 0.5  # m, tile size of the grid [E]
PEDESTAL_GRID = 16  # tiles per side: the field covers ±4 m around the start [E]
PEDESTAL_CLEAR = 0.75  # m; tiles centred within ±0.75 m are left out: a flat ±1 m start pad [E]
PEDESTAL_HALF_HEIGHT = 0.25  # m; tops at h, bottoms at h − 0.5 (below the floor) [E]
PEDESTAL_PERIOD = PEDESTAL_GRID * PEDESTAL_PITCH  # m, the field repeats every 8 m [D]
# MJX broadphase: at most this many candidate pairs per geom-type group (6 feet × 4 tiles) [E].
MAX_GEOM_PAIRS = 24
# ... and at most this many contacts in all (the deepest are kept), so the solver stays small [E].
MAX_CONTACT_POINTS = 48

FLOOR_BITS = 1
PEDESTAL_BITS = 2


def pedestal_centers() -> list[tuple[float, float]]:
    """Grid centres, row-major from (−x, −y), without the start pad."""
    half = (PEDESTAL_GRID - 1) / 2
    out = []
    for iy in range(PEDESTAL_GRID):
        for ix in range(PEDESTAL_GRID):
            x, y = (ix - half) * PEDESTAL_PITCH, (iy - half) * PEDESTAL_PITCH
            if max(abs(x), abs(y)) < PEDESTAL_CLEAR + 1e-9:
                continue
            out.append((round(x, 6), round(y, 6)))
    return out


def add_terrain(spec: mujoco.MjSpec, terrain: str) -> None:
    """Adds the floor, a light and (for "pedestals") the pedestal boxes to the world body."""
    if terrain not in TERRAINS:
        raise ValueError(f"terrain {terrain!r} unknown; known terrains: {TERRAINS}")
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.55, 0.6, 0.65],
        rgb2=[0.45, 0.5, 0.55],
        width=256,
        height=256,
    )
    spec.add_material(name="grid", texrepeat=[1.0, 1.0], texuniform=True, reflectance=0.0).textures[
        mujoco.mjtTextureRole.mjTEXROLE_RGB
    ] = "grid"
    world = spec.worldbody
    world.add_light(
        name="sun",
        pos=[0.0, 0.0, 6.0],
        dir=[0.0, 0.0, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        castshadow=False,  # shadows come from the torso's tracking spotlight (builder.py)
    )
    world.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[ARENA_HALF_SIZE, ARENA_HALF_SIZE, 0.1],
        material="grid",
        contype=FLOOR_BITS,
        conaffinity=0,
    )
    if terrain == "pedestals":
        _add_pedestals(spec)


def _add_pedestals(spec: mujoco.MjSpec) -> None:
    half = PEDESTAL_PITCH / 2 - 0.005  # 1 cm gaps between tiles, for the eye [E]
    for i, (x, y) in enumerate(pedestal_centers()):
        spec.worldbody.add_geom(
            name=f"pedestal_{i:03d}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[half, half, PEDESTAL_HALF_HEIGHT],
            pos=[x, y, -PEDESTAL_HALF_HEIGHT],
            rgba=[0.55, 0.45, 0.35, 1.0],
            contype=PEDESTAL_BITS,
            conaffinity=0,
        )
    spec.add_numeric(name="max_geom_pairs", data=[float(MAX_GEOM_PAIRS)])
    spec.add_numeric(name="max_contact_points", data=[float(MAX_CONTACT_POINTS)])
    # MuJoCo C's midphase keeps the static world geoms' bounding volumes from compile time, so it
    # would miss moved pedestals; without it, CPU MuJoCo sees the moved boxes (MJX has no midphase).
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_MIDPHASE)


def pedestal_geom_ids(m: mujoco.MjModel) -> tuple[int, ...]:
    ids = [
        mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"pedestal_{i:03d}")
        for i in range(len(pedestal_centers()))
    ]
    if min(ids) < 0:
        raise ValueError("model has no pedestal geoms; load it with terrain='pedestals'")
    return tuple(int(i) for i in ids)


def sample_pedestal_heights(key: jax.Array, num: int, h_max: float) -> jax.Array:
    """Heights h ~ U(0, h_max) per pedestal (paper appendix): [P]."""
    return jax.random.uniform(key, (num,), minval=0.0, maxval=h_max)


def wrap_pedestal_xy(base_xy: jax.Array, robot_xy: jax.Array, period: float = PEDESTAL_PERIOD):
    """Centres [P, 2] of the periodic field's copies nearest the robot: base + period ·
    round((robot − base) / period), so every tile is within ±period/2 of robot_xy [2] per axis."""
    return base_xy + period * jnp.round((robot_xy - base_xy) / period)


def follow_robot(geom_pos: jax.Array, spec, robot_xy: jax.Array) -> jax.Array:
    """geom_pos [G, 3] with the pedestal tiles moved to their copies nearest robot_xy [2]
    (heights kept); the base centres are the compiled model's (`pedestal_centers`)."""
    ids = np.asarray(spec.pedestal_geom_ids, dtype=np.int32)
    base = jnp.asarray(pedestal_centers(), geom_pos.dtype)  # [P, 2]
    return geom_pos.at[ids, :2].set(wrap_pedestal_xy(base, robot_xy))


def apply_pedestal_heights(mjx_model: mjx.Model, spec, heights: jax.Array) -> mjx.Model:
    """Moves pedestal tops to `heights` [P]; only geom_pos changes (no recompilation)."""
    ids = np.asarray(spec.pedestal_geom_ids, dtype=np.int32)
    if ids.size == 0:
        raise ValueError(f"creature {spec.name!r} has terrain {spec.terrain!r}, not 'pedestals'")
    if heights.shape != (ids.size,):
        raise ValueError(f"heights has shape {heights.shape}; expected ({ids.size},)")
    z = jnp.asarray(heights, mjx_model.geom_pos.dtype) - PEDESTAL_HALF_HEIGHT  # [P]
    return mjx_model.replace(geom_pos=mjx_model.geom_pos.at[ids, 2].set(z))
