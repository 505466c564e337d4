"""The creature zoo: HEBI modular robots built from parts, compiled for MuJoCo and MJX.

`load(name, terrain)` builds the MJCF with the one builder (`builder.py`), places the default pose
with the lowest foot point on the floor (forward kinematics), compiles it and resolves the
`CreatureSpec` from MJCF names. The generated MJCF of each creature is checked in under
`xml/creatures/<name>.xml` (`python -m hebijax.creatures --write-xml` regenerates it).
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import io
from collections.abc import Callable

import mujoco
import numpy as np

with contextlib.redirect_stdout(io.StringIO()):  # mjx prints a "Failed to import warp" notice
    from mujoco import mjx

from hebijax.creatures import builder, terrain, zoo
from hebijax.creatures.design import Design
from hebijax.creatures.spec import Creature, CreatureSpec, resolve_spec

__all__ = [
    "Creature",
    "CreatureSpec",
    "build_xml",
    "creature_design",
    "load",
    "names",
    "joint_kind",
    "parse_action_ranges",
    "parse_kind_value",
    "with_action_range",
    "with_physics",
    "with_physics_impl",
    "with_warp_opt",
    "resolve_physics_impl",
]

PHYSICS_IMPLS = ("jax", "warp")
# What config.physics_impl may name: an implementation, or "auto" (`resolve_physics_impl`).
PHYSICS_IMPL_CHOICES = (*PHYSICS_IMPLS, "auto")

_DESIGNS: dict[str, Callable[[], Design]] = {
    "daisy6": lambda: zoo.daisy("daisy6", ("lf", "rf", "lm", "rm", "lb", "rb")),
    "daisy4": lambda: zoo.daisy("daisy4", ("lf", "rf", "lb", "rb")),
    "daisy3": lambda: zoo.daisy("daisy3", ("lf", "rf", "lb")),
    "dog": zoo.dog,
    "florence": lambda: zoo.biped("florence", zoo.FLORENCE_LEFT, zoo.FLORENCE_LENGTHS, "plate"),
    "flori": lambda: zoo.biped("flori", zoo.FLORI_LEFT, zoo.FLORI_LENGTHS, "plate"),
    "flori_arms": lambda: zoo.biped(
        "flori_arms", zoo.FLORI_LEFT, zoo.FLORI_LENGTHS, "plate", arms=True
    ),
    "florence_skates": lambda: zoo.biped(
        "florence_skates", zoo.FLORENCE_LEFT, zoo.FLORENCE_LENGTHS, "skate"
    ),
    "flori_skates": lambda: zoo.biped("flori_skates", zoo.FLORI_LEFT, zoo.FLORI_LENGTHS, "skate"),
}


def names() -> tuple[str, ...]:
    return tuple(_DESIGNS)


def creature_design(name: str) -> Design:
    if name not in _DESIGNS:
        raise ValueError(f"unknown creature {name!r}; known creatures: {names()}")
    return _DESIGNS[name]()


def _lowest_point(m: mujoco.MjModel, d: mujoco.MjData) -> float:
    """Lowest z over the robot's collision geoms (spheres, capsules, boxes)."""
    low = np.inf
    for g in range(m.ngeom):
        if m.geom_bodyid[g] == 0 or m.geom_conaffinity[g] == 0:
            continue
        pos, rot, size = d.geom_xpos[g], d.geom_xmat[g].reshape(3, 3), m.geom_size[g]
        kind = m.geom_type[g]
        if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            z = pos[2] - size[0]
        elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
            z = pos[2] - abs(rot[2, 2]) * size[1] - size[0]
        else:
            z = pos[2] - np.abs(rot[2]) @ size
        low = min(low, z)
    return float(low)


def _standing_height(spec: mujoco.MjSpec, des: Design) -> tuple[float, np.ndarray]:
    """Torso height that puts the lowest robot point at z = 0 in the default pose, and that qpos."""
    m = spec.compile()
    d = mujoco.MjData(m)
    for j in des.joints:
        d.qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j.name)]] = j.default
    mujoco.mj_kinematics(m, d)
    z0 = round(-_lowest_point(m, d), 6)
    qpos = d.qpos.copy()
    qpos[2] = z0
    return z0, qpos


def build_mjspec(name: str, terrain_name: str = "flat") -> mujoco.MjSpec:
    des = creature_design(name)
    spec = builder.build_robot(des)
    z0, qpos = _standing_height(spec, des)
    spec.worldbody.first_body().pos = [0.0, 0.0, z0]
    spec.add_key(name="home", qpos=[round(float(q), 9) + 0.0 for q in qpos])
    terrain.add_terrain(spec, terrain_name)
    return spec


@functools.cache
def build_xml(name: str, terrain_name: str = "flat") -> str:
    """The creature's MJCF text (deterministic: the checked-in xml/creatures files equal it)."""
    spec = build_mjspec(name, terrain_name)
    spec.compile()
    return spec.to_xml()


def load(name: str, terrain: str = "flat") -> Creature:
    """Compiled creature by name; `ValueError` lists the known names / terrains.

    Cached: callers share one `Creature` (`load("dog")` and `load("dog", terrain="flat")` alike),
    so never mutate its `mj_model`; for a private copy use `with_physics` or
    `mujoco.MjModel.from_xml_string(build_xml(name, terrain))`.
    """
    return _load(name, terrain)


@functools.cache
def _load(name: str, terrain: str) -> Creature:
    des = creature_design(name)
    m = mujoco.MjModel.from_xml_string(build_xml(name, terrain))
    spec = resolve_spec(m, des, terrain)
    return Creature(mj_model=m, mjx_model=mjx.put_model(m), spec=spec)


def with_physics(
    creature: Creature, *, timestep: float | None = None, opt: dict[str, float] | None = None
) -> Creature:
    """A private copy of `creature` with MjModel.opt changed: `timestep` (s) and `opt` fields.

    For speed variants of the physics (e.g. 5 ms steps, fewer solver iterations); the shipped
    model is unchanged. Returns `creature` itself when nothing changes. Unknown `opt` fields raise
    ValueError naming the field.
    """
    opt = dict(opt or {})
    if timestep is not None and not timestep > 0:
        raise ValueError(f"timestep must be > 0 s, got {timestep!r}")
    same_step = timestep is None or abs(timestep - float(creature.mj_model.opt.timestep)) < 1e-12
    if same_step and not opt:
        return creature
    m = mujoco.MjModel.from_xml_string(build_xml(creature.spec.name, creature.spec.terrain))
    for field, value in opt.items():
        current = getattr(m.opt, field, None)
        if field == "timestep" or not isinstance(current, int | float):
            raise ValueError(f"MjModel.opt has no scalar field {field!r} other than timestep")
        setattr(m.opt, field, type(current)(value))
    if timestep is not None:
        m.opt.timestep = timestep
    return Creature(mj_model=m, mjx_model=mjx.put_model(m), spec=creature.spec)


# What to do when Warp is asked for and missing: 1.18.0 is the version mujoco-mjx 3.17 asks for.
WARP_INSTALL_HINT = "pip install warp-lang==1.18.0, or use 'jax'"
# Measured (session 35, Warp's CPU back end; benchmarks/NOTES.md): through MJX, MuJoCo Warp
# ignores per-lane changes of the static pedestal geoms' geom_pos (Daisy4 dropped onto pedestals
# raised by U(0, 0.15 m) sank to the floor in every lane, where JAX's lanes stood on their own
# heights), and it refuses the pedestal model's mjDSBL_MIDPHASE flag.
WARP_TERRAIN_LIMIT = (
    "runs the flat terrain only: MuJoCo Warp through MJX does not see the per-episode pedestal "
    "positions; use 'jax' for terrain 'pedestals'"
)


def warp_installed() -> bool:
    """Whether MJX can use its Warp implementation here (the `warp-lang` package imports)."""
    from mujoco.mjx import warp as mjx_warp

    return bool(mjx_warp.WARP_INSTALLED)


def cuda_gpu() -> bool:
    """Whether JAX's default device here is an NVIDIA (CUDA) GPU, the platform of Warp's kernels."""
    import jax

    device = jax.devices()[0]
    return device.platform == "gpu" and "cuda" in device.client.platform_version.lower()


def resolve_physics_impl(impl: str, terrain: str = "flat") -> str:
    """The MJX implementation that `impl` names on this machine. "jax" and "warp" name
    themselves; "auto" is "warp" where it runs and was measured faster (an NVIDIA GPU with
    warp-lang installed, one process, the flat terrain: 2.4-2.7x MJX's JAX implementation in
    env steps/s for Daisy4 at 12-512 lanes on an H200, lane means equal to 1e-5 on an H100;
    about 1.7x per training episode; benchmarks/RESULTS.md), else "jax" (every CPU, and the
    pedestal terrain, which Warp does not see: `WARP_TERRAIN_LIMIT`). ValueError names an
    unknown impl."""
    if impl not in PHYSICS_IMPL_CHOICES:
        raise ValueError(f"physics impl {impl!r}: allowed {PHYSICS_IMPL_CHOICES}")
    if impl != "auto":
        return impl
    import jax

    runs = terrain == "flat" and jax.process_count() == 1 and cuda_gpu() and warp_installed()
    return "warp" if runs else "jax"


def with_physics_impl(creature: Creature, impl: str, worlds: int = 1) -> Creature:
    """The creature on MJX implementation `impl` ("jax", "warp", or "auto":
    `resolve_physics_impl`), for up to `worlds` robots stepped side by side in one program
    (vmapped lanes).

    Warp needs its buffers sized up front: per world the larger of the JAX implementation's
    contact and constraint-row counts (every candidate contact of the model, so no overflow) and
    MuJoCo Warp's default guesses; contacts are pooled over all worlds (`naconmax`). Returns
    `creature` itself for "jax" on a JAX model. ValueError names an unknown impl; RuntimeError
    says how to install Warp when it is missing.
    """
    impl = resolve_physics_impl(impl, creature.spec.terrain)
    if not isinstance(worlds, int) or worlds < 1:
        raise ValueError(f"worlds must be an int >= 1, got {worlds!r}")
    if impl == "warp" and creature.spec.terrain != "flat":
        raise ValueError(f"physics impl 'warp': {WARP_TERRAIN_LIMIT}")
    if impl == creature.physics_impl == "jax":
        return creature
    m = creature.mj_model
    if impl == "jax":
        return dataclasses.replace(creature, mjx_model=mjx.put_model(m), data_sizes=())
    if not warp_installed():
        raise RuntimeError(f"physics impl 'warp' needs NVIDIA Warp: {WARP_INSTALL_HINT}")
    from hebijax import warp_ffi

    warp_ffi.install_from_env()  # before MJX makes its Warp callables (at the first trace)
    jax_data = mjx.make_data(m)._impl  # [C] candidate contacts, [R, nv] constraint rows
    contacts = max(int(jax_data.contact.dist.shape[0]), 48)  # 48: MuJoCo Warp's default here
    rows = max(int(jax_data.efc_J.shape[0]), 64)
    sizes = (("naconmax", contacts * worlds), ("njmax", rows))
    model = quiet_iteration_limits(mjx.put_model(m, impl="warp"))
    return dataclasses.replace(creature, mjx_model=model, data_sizes=sizes)


# MJX's Warp options (`model.opt._impl`) that `with_warp_opt` may set: integer or on/off settings
# of MuJoCo Warp's solver, collision and graph capture, none of which changes the model.
WARP_OPT_FIELDS = (
    "graph_conditional",
    # Warp's JaxCallableGraphMode: 2 Warp captures (default); 0 none (27x slower env step) and 1
    # (JAX captures) fails with a CUDA error (H200, session 39, benchmarks/NOTES.md): for A/B only
    "graph_mode",
    "ccd_iterations",
    "broadphase",
    "broadphase_filter",
    "noslip_iterations",
    "sdf_initpoints",
    "sdf_iterations",
    "contact_sensor_maxmatch",
)
# Values a Warp option may take where only some run: graph_mode 1 (XLA captures Warp's kernels
# into its command buffer) fails with CUDA_ERROR_NOT_SUPPORTED ("Failed to create a child graph
# node"), with the graph conditional on or off (jax 0.11.2, warp-lang 1.18.0, H200, session 39);
# 3 and 4 (Warp's staged captures) are Warp's documented modes, not measured here.
WARP_OPT_VALUES = {"graph_mode": (0, 2, 3, 4)}


def check_warp_opt_values(opt: dict[str, int]) -> None:
    """ValueError naming the first option whose value is outside WARP_OPT_VALUES."""
    for field, value in opt.items():
        allowed = WARP_OPT_VALUES.get(field)
        if allowed is not None and value not in allowed:
            raise ValueError(
                f"{field}={value}: allowed {allowed}"
                + (" (1 fails on the GPU: benchmarks/NOTES.md, session 39)" if value == 1 else "")
            )


def with_warp_opt(creature: Creature, opt: dict[str, int]) -> Creature:
    """The Warp creature (`with_physics_impl(..., "warp")`) with MJX Warp options replaced,
    e.g. {"graph_conditional": 0}: MuJoCo Warp then runs the solver's fixed iteration count
    without a CUDA graph conditional (converged worlds skip their work). ValueError names a field
    outside WARP_OPT_FIELDS, or a creature that is not on Warp."""
    if not opt:
        return creature
    if creature.physics_impl != "warp":
        raise ValueError(f"Warp options {opt}: the creature's physics is {creature.physics_impl!r}")
    bad = sorted(set(opt) - set(WARP_OPT_FIELDS))
    if bad:
        raise ValueError(f"Warp options {bad}: allowed {list(WARP_OPT_FIELDS)}")
    check_warp_opt_values(opt)
    model = creature.mjx_model
    impl = model.opt._impl
    new = impl.replace(**{k: type(getattr(impl, k))(v) for k, v in opt.items()})
    return dataclasses.replace(creature, mjx_model=model.replace(opt=model.opt.replace(_impl=new)))


def quiet_iteration_limits(model: mjx.Model) -> mjx.Model:
    """A Warp model that no longer prints when a physics step's constraint solver or line search
    stops at its iteration limit; every other overflow warning (contact and constraint buffers,
    collision) stays on.

    The shipped models cap the solver at `iterations="4"`, `ls_iterations="8"` (xml/README.md),
    by design: MJX's JAX solver stops there silently. Warp printed a line for each such stop,
    ~2,000 per training episode of 3 Daisy6 lanes (41,806 lines, 7 MB of a 21-episode log on an
    H200, session 37), which buried the training log. A buffer overflow drops contacts, so
    those still print."""
    from mujoco.mjx.third_party.mujoco_warp import OverflowType  # MuJoCo Warp as MJX ships it

    warp_opt = model.opt._impl
    limits = int(OverflowType.ITERATIONS | OverflowType.LS_ITERATIONS)
    quiet = warp_opt.replace(warn_overflow=int(warp_opt.warn_overflow) & ~limits)
    return model.replace(opt=model.opt.replace(_impl=quiet))


def joint_kind(name: str) -> str:
    """The joint kind of a joint name: its last '_' part ('lf_knee' -> 'knee')."""
    return name.rsplit("_", 1)[-1]


def parse_kind_value(item: str) -> tuple[str, tuple[float, ...]] | None:
    """ "KIND=V[:V...]" -> (KIND, (V, ...)) with KIND stripped; None if it is not of that form
    (callers word their own errors)."""
    kind, sep, value = item.partition("=")
    try:
        parts = tuple(float(v) for v in value.split(":"))
    except ValueError:
        return None
    return (kind.strip(), parts) if sep and kind.strip() else None


def parse_action_ranges(text: str, field: str = "action_ranges") -> dict:
    """ "base=0.6, knee=0.2:0.5" -> {"base": 0.6, "knee": (0.2, 0.5)}: each joint kind's range
    about the default, ±RAD or STRAIGHTEN:FOLD rad (`with_action_range`); "" -> {}. A bad item
    raises ValueError naming it and `field`."""
    out = {}
    for item in (i.strip() for i in text.split(",")):
        if not item:
            continue
        parsed = parse_kind_value(item)
        if parsed is None or len(parsed[1]) not in (1, 2):
            raise ValueError(
                f"{field}={text!r}: item {item!r}; expected KIND=RAD or KIND=STRAIGHTEN:FOLD, "
                "e.g. base=0.6,knee=0.2:0.5"
            )
        kind, parts = parsed
        out[kind] = parts if len(parts) == 2 else parts[0]
    return out


def with_action_range(
    creature: Creature, ranges: dict[str, float | tuple[float, float]]
) -> Creature:
    """A copy of `creature` whose joints of each kind (last '_' part of the joint name) get a new
    action range about the default: `{"knee": 0.6}` is [-0.6, 0.6] rad; `{"knee": (0.2, 0.5)}`
    allows 0.2 rad toward straight (|angle| smaller) and 0.5 rad toward folded (|angle| larger),
    so mirrored joints (negated angles) get the mirrored interval. For probes of a design's
    what-ifs (`benchmarks/fall_probe.py --range`); the shipped creature is unchanged. Unknown
    kinds and ranges <= 0 raise ValueError naming them."""
    s = creature.spec
    kinds = [joint_kind(n) for n in s.joint_names]
    unknown = sorted(set(ranges) - set(kinds))
    if unknown:
        raise ValueError(f"ranges {unknown}: not joint kinds of {s.name} {sorted(set(kinds))}")
    pairs = {k: r if isinstance(r, tuple) else (r, r) for k, r in ranges.items()}
    bad = {k: ranges[k] for k, (a, b) in pairs.items() if not (a > 0 and b > 0)}
    if bad:
        raise ValueError(f"ranges {bad}: each range must be > 0 rad")
    low, high = list(s.action_low), list(s.action_high)
    for i, (kind, default) in enumerate(zip(kinds, s.default_pose, strict=True)):
        if kind in pairs:
            straighten, fold = pairs[kind]
            low[i], high[i] = (-straighten, fold) if default >= 0 else (-fold, straighten)
    spec = dataclasses.replace(s, action_low=tuple(low), action_high=tuple(high))
    return dataclasses.replace(creature, spec=spec)
