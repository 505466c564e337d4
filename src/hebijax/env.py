"""The simulated HEBI robot as the learner sees it: pure `reset` and `step` (docs/CONTRACTS.md).

Shape letters: A actuated joints, n feet, j reference points per foot, h history (2), O observation
size, W = 5 set-point filter window, G geoms, N bodies.

One control step (25 ms) = `n_substeps` (10) MJX physics steps of the MJCF timestep (2.5 ms). At
every substep the actuator model (`hebijax.actuators`) turns the filtered set point and the joint
feedback into the spring effort that drives the MuJoCo hinge (`motor` actuator, ctrl = torque).
Episodes last 800 control steps (two sequences of 400); `step` only raises the `truncated` flag,
it never terminates early and never resets by itself.

Observation (paper appendix, Tables "Observations for each actuator module" and "Additional robot
observations"), quantity-major so that every named slice of `obs_layout` is contiguous:
joint_pos [A], joint_vel [A], deflection [A], deflection_vel [A], t_winding [A], t_housing [A],
filter [A·W] (row-major by joint), roll [h], pitch [h], feet [h·n·j·3], gyro [h·3], and
target [2] (ReachTarget only, `EnvConfig.use_target`). History index 0 is the current step.
Sizes with h = 2: 11·A + 2h + 3h·n·j + 3h (+ 2), e.g. Daisy6 198 + 4 + 36 + 6 = 244.

The ReachTarget input is the target's position in F_H, computed from the true torso pose (the
paper's target needs an external position reference; no on-board sensor provides it). Privileged
evaluation quantities are returned only in `info["privileged"]`; observations and `Proprio` are
computed from module readings alone.
"""

import dataclasses
import functools

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct
from mujoco import mjx

from hebijax import actuators as act
from hebijax import precision, rewards, sensors
from hebijax.creatures import terrain
from hebijax.rewards import Proprio

PER_ACTUATOR = ("joint_pos", "joint_vel", "deflection", "deflection_vel", "t_winding", "t_housing")
TRACE_COUNT: dict[str, int] = {}  # creature name -> number of times `step` was traced


def _check_range(name: str, rng: tuple[float, float]) -> None:
    if not (len(rng) == 2 and 0.0 < rng[0] <= rng[1]):
        raise ValueError(f"Randomisation.{name} = {rng!r}; expected (low, high), 0 < low <= high")


@dataclasses.dataclass(frozen=True)
class Randomisation:
    """Per-reset multiplicative scales ~ U(low, high); (1, 1) (the default) switches one off.

    friction: all geoms' sliding friction (one scale). mass: each body's mass and inertia.
    actuator: each joint's spring stiffness, rotor inertia, winding resistance and torque constant.
    thermal: each joint's thermal resistances and capacities.
    """

    friction: tuple[float, float] = (1.0, 1.0)
    mass: tuple[float, float] = (1.0, 1.0)
    actuator: tuple[float, float] = (1.0, 1.0)
    thermal: tuple[float, float] = (1.0, 1.0)

    def __post_init__(self):
        for f in dataclasses.fields(self):
            _check_range(f.name, getattr(self, f.name))


@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """Static environment configuration (hashable; all options off by default)."""

    control_dt: float = 0.025  # s
    n_substeps: int = 10  # physics steps per control step
    episode_steps: int = 800
    sequence_steps: int = 400
    history: int = 2  # h
    h_max: float = 0.0  # m, pedestal heights ~ U(0, h_max) (terrain "pedestals" only)
    use_target: bool = False  # ReachTarget input (2 dims at the end of the observation)
    target_distance: tuple[float, float] = (1.0, 3.0)  # m, ReachTarget target distance range
    noise: sensors.SensorNoise = sensors.SensorNoise()
    randomisation: Randomisation = Randomisation()
    actuator_internal_steps: int = 5  # gear-side sub-steps per physics substep (actuators.py)
    # the foot read as the torso's motion in the velocity estimate (rewards.STAND_FOOT_READINGS):
    # "lowest_at_t" is the paper's; "lowest_over_step" ignores a landing foot on switch steps
    stand_foot: str = "lowest_at_t"
    # Every module's velocity limit (actuators.motor's torque fade) times this; 1 keeps HEBI's
    # published (URDF) max speeds, which are 24 V ratings [S]. The motor model runs at the 36 V
    # firmware cap, whose no-load speeds are 36/24 = 1.5x the 24 V ones [D] (HEBI.md §1.3), so
    # 1.5 is the same reading of "max speed" at 36 V: a what-if, not a sourced number.
    max_speed_scale: float = 1.0
    # Every module's position-loop torque clamp (actuators.position_loop) times this; 1 keeps the
    # kit's clamps (X8-16 20 N·m, X8-9 10 N·m: half their peak torque [S: gains18]). 1.9 puts
    # the X8 clamps at their peak torque (38 and 19 N·m): a what-if of the firmware's gains.
    pos_clamp_scale: float = 1.0
    # Matmul precision of everything the env traces (hebijax.precision): "default" lets a GPU run
    # MJX's float32 products in TF32; "highest" keeps full float32, as on a CPU.
    matmul_precision: str = "default"

    def __post_init__(self):
        ints = ("n_substeps", "episode_steps", "sequence_steps", "history")
        for name in (*ints, "actuator_internal_steps"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"EnvConfig.{name} = {value!r}; must be an int >= 1")
        if self.episode_steps % self.sequence_steps:
            raise ValueError(
                f"EnvConfig.episode_steps = {self.episode_steps} must be a multiple of "
                f"sequence_steps = {self.sequence_steps}"
            )
        if not self.control_dt > 0.0:
            raise ValueError(f"EnvConfig.control_dt = {self.control_dt!r}; must be > 0")
        if self.h_max < 0.0:
            raise ValueError(f"EnvConfig.h_max = {self.h_max!r}; must be >= 0")
        for name in ("max_speed_scale", "pos_clamp_scale"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"EnvConfig.{name} = {getattr(self, name)!r}; must be > 0")
        lo, hi = self.target_distance
        if not 0.0 < lo <= hi:
            raise ValueError(f"EnvConfig.target_distance = {self.target_distance!r}")
        precision.check("EnvConfig.matmul_precision", self.matmul_precision)
        if self.stand_foot not in rewards.STAND_FOOT_READINGS:
            allowed = ", ".join(rewards.STAND_FOOT_READINGS)
            raise ValueError(f"EnvConfig.stand_foot = {self.stand_foot!r}; allowed: {allowed}")


@struct.dataclass
class EnvState:
    """Everything that changes within an episode or between resets."""

    data: mjx.Data
    actuator: act.ActuatorState
    actuator_params: act.ActuatorParams  # [A] fields (randomised per reset)
    model_fields: dict  # mjx.Model fields set per reset: geom_pos/geom_friction [G, 3], body_*
    imu_velocity: jax.Array  # [A, 3] module IMU velocities at the last step (accelerometers)
    history: sensors.History
    feet_prev: jax.Array  # [n, j, 3] feet estimate of the previous control step
    target: jax.Array  # [2] world-frame ReachTarget target (zeros if unused)
    t: jax.Array  # [] int32 control steps since reset
    key: jax.Array  # sensor-noise key


def _check_timing(creature, config: EnvConfig) -> None:
    physics = float(creature.mj_model.opt.timestep) * config.n_substeps
    if abs(physics - config.control_dt) > 1e-9:
        raise ValueError(
            f"EnvConfig: n_substeps {config.n_substeps} × MJCF timestep "
            f"{creature.mj_model.opt.timestep} = {physics} s != control_dt {config.control_dt} s"
        )
    if config.h_max > 0.0 and creature.spec.terrain != "pedestals":
        raise ValueError(
            f"EnvConfig.h_max = {config.h_max} needs terrain 'pedestals'; "
            f"creature {creature.spec.name!r} has terrain {creature.spec.terrain!r}"
        )


def obs_layout(creature, config: EnvConfig) -> dict[str, slice]:
    """Named contiguous slices of the observation vector (see the module docstring)."""
    spec, h = creature.spec, config.history
    sizes = [(name, spec.act_dim) for name in PER_ACTUATOR]
    sizes += [("filter", spec.act_dim * act.FILTER_WINDOW), ("roll", h), ("pitch", h)]
    sizes += [("feet", h * spec.n_feet * spec.points_per_foot * 3), ("gyro", h * 3)]
    if config.use_target:
        sizes.append(("target", 2))
    out, start = {}, 0
    for name, size in sizes:
        out[name] = slice(start, start + size)
        start += size
    return out


def obs_dim(creature, config: EnvConfig) -> int:
    """Observation size O."""
    return max(s.stop for s in obs_layout(creature, config).values())


def _uniform(key, rng, shape):
    return jax.random.uniform(key, shape, minval=rng[0], maxval=rng[1])


def _randomise_model(creature, config: EnvConfig, key) -> dict:
    m, r = creature.mjx_model, config.randomisation
    k_f, k_m, k_p = jax.random.split(key, 3)
    mass = _uniform(k_m, r.mass, m.body_mass.shape)  # [N]
    geom_pos = m.geom_pos
    if config.h_max > 0.0:
        ids = creature.spec.pedestal_geom_ids
        heights = terrain.sample_pedestal_heights(k_p, len(ids), config.h_max)
        geom_pos = terrain.apply_pedestal_heights(m, creature.spec, heights).geom_pos
    return {
        "geom_pos": geom_pos,
        "geom_friction": m.geom_friction.at[:, 0].multiply(_uniform(k_f, r.friction, ())),
        "body_mass": m.body_mass * mass,
        "body_inertia": m.body_inertia * mass[:, None],
    }


RANDOMISED_MODEL_FIELDS = ("geom_pos", "geom_friction", "body_mass", "body_inertia")


def _actuator_params(creature, config: EnvConfig, key) -> act.ActuatorParams:
    spec, r = creature.spec, config.randomisation
    p = act.make_params(spec.hebi_models, spec.joint_range_low, spec.joint_range_high)
    k_a, k_t = jax.random.split(key)
    s_a = _uniform(k_a, r.actuator, (spec.act_dim,))
    s_t = _uniform(k_t, r.thermal, (spec.act_dim,))
    if config.max_speed_scale != 1.0:  # the defaults trace the same program as before
        p = p.replace(max_speed=p.max_speed * config.max_speed_scale)
    if config.pos_clamp_scale != 1.0:
        p = p.replace(pos_clamp=p.pos_clamp * config.pos_clamp_scale)
    return p.replace(
        spring_k=p.spring_k * s_a,
        rotor_inertia=p.rotor_inertia * s_a,
        r_20c=p.r_20c * s_a,
        kt=p.kt * s_a,
        r_wh=p.r_wh * s_t,
        r_hb=p.r_hb * s_t,
        r_be=p.r_be * s_t,
        c_w=p.c_w * s_t,
        c_h=p.c_h * s_t,
        c_b=p.c_b * s_t,
    )


def _model(creature, state: EnvState) -> mjx.Model:
    return creature.mjx_model.replace(**state.model_fields)


def _refresh(creature, model: mjx.Model, data: mjx.Data) -> mjx.Data:
    """Kinematics, com frames and com velocities of the current qpos/qvel (mjx.step leaves them
    one physics step stale).

    MJX's Warp implementation has kinematics and com_pos but no com_vel; there `cvel` comes from
    `_com_vel`, not a whole mjx.forward (collision and the constraint solve again, for nothing
    read here, and one more 552-array Warp call: 1.6 of 6.6 ms of a 15-lane env step on an H200,
    benchmarks/NOTES.md session 39). `cdof_dot` stays stale: nothing reads it and the next
    mjx.step recomputes it. The rollout is bitwise the old one (tests/test_physics_impl.py)."""
    if model.impl == mjx.Impl.WARP and JAX_REFRESH_UNDER_WARP:
        data = _jax_kinematics(creature, model, data)
        return data.replace(cvel=_com_vel(creature.mj_model, data))
    data = mjx.kinematics(model, data)
    data = mjx.com_pos(model, data)
    if model.impl == mjx.Impl.WARP:
        return data.replace(cvel=_com_vel(creature.mj_model, data))
    return mjx.com_vel(model, data)


# A speed variant under test (session 40), off: under Warp, the refresh's kinematics and com_pos
# by MJX's JAX implementation (XLA kernels) instead of two more Warp calls per control step,
# each with its host entry (benchmarks/NOTES.md, session 40). The physics is the same to the bit
# (the next mjx.step recomputes all it reads); the observations differ at float level.
JAX_REFRESH_UNDER_WARP = False
# The frames the refresh's kinematics and com_pos write that the env reads or may read
_KINEMATICS_FIELDS = ("xpos", "xquat", "xmat", "xipos", "ximat", "xanchor", "xaxis", "geom_xpos",
                      "geom_xmat", "site_xpos", "site_xmat", "subtree_com", "cdof")  # fmt: skip


def _jax_kinematics(creature, model: mjx.Model, data: mjx.Data) -> mjx.Data:
    """`data` (any impl) with the frames of its qpos from MJX's JAX kinematics and com_pos, on
    the JAX model of the creature with the episode's randomised fields of `model`."""
    jax_model = mjx.put_model(creature.mj_model)  # at trace time: constants of the program
    jax_model = jax_model.replace(**{k: getattr(model, k) for k in RANDOMISED_MODEL_FIELDS})
    jax_data = mjx.make_data(jax_model).replace(
        qpos=data.qpos, qvel=data.qvel, mocap_pos=data.mocap_pos, mocap_quat=data.mocap_quat
    )
    jax_data = mjx.com_pos(jax_model, mjx.kinematics(jax_model, jax_data))
    return data.replace(**{f: getattr(jax_data, f) for f in _KINEMATICS_FIELDS})


def _com_vel(mj_model, data: mjx.Data) -> jax.Array:
    """Body velocities `cvel` [nbody, 6] (ω, v at the subtree com of the body's root), as
    MuJoCo's mj_comVel sums them down the tree: every dof's motion axis `cdof` [nv, 6] (all in
    the same com-based world frame) times its qvel, over the dofs of the body and its ancestors.
    Elementwise, not a matmul, so no matmul precision (TF32 on a GPU) rounds it."""
    above = _dof_ancestry(mj_model)  # [nbody, nv, 1]: 1 where dof j moves body b
    return (above * (data.cdof * data.qvel[:, None])[None]).sum(axis=1)


def _dof_ancestry(mj_model) -> np.ndarray:
    """[nbody, nv, 1] float32: 1 where dof j belongs to body b or to one of its ancestors."""
    out = np.zeros((mj_model.nbody, mj_model.nv, 1), np.float32)
    for body in range(1, mj_model.nbody):
        b = body
        while b > 0:  # the world body (0) has no dofs
            out[body, mj_model.dof_bodyid == b, 0] = 1.0
            b = mj_model.body_parentid[b]
    return out


def _sample_target(key, config: EnvConfig, origin_xy) -> jax.Array:
    k_r, k_a = jax.random.split(key)
    radius = _uniform(k_r, config.target_distance, ())
    angle = jax.random.uniform(k_a, (), minval=-jnp.pi, maxval=jnp.pi)
    return origin_xy + radius * jnp.stack([jnp.cos(angle), jnp.sin(angle)])


def reset(creature, config: EnvConfig, key: jax.Array):
    """New episode: default pose, feet on the ground. Returns (EnvState, obs [O], Proprio).
    Traced under `config.matmul_precision`.

    Every module starts cool (winding and housing 34 °C, body 32 °C; `actuators.init_state`):
    no heat carries over from the last episode, as it would on a robot that runs on. Within a
    20 s episode the learned Daisy4 walks heat their shoulder windings to 64-98 °C
    (`docs/results/cpu_walk/README.md`), far below the 155 °C derating limit."""
    with precision.scope(config.matmul_precision):
        return _reset(creature, config, key)


def _reset(creature, config: EnvConfig, key: jax.Array):
    _check_timing(creature, config)
    spec = creature.spec
    k_model, k_act, k_target, k_noise, k_state = jax.random.split(key, 5)
    fields = _randomise_model(creature, config, k_model)
    model = creature.mjx_model.replace(**fields)
    qpos = jnp.asarray(spec.init_qpos, jnp.float32)
    data = creature.make_data().replace(qpos=qpos)
    data = _refresh(creature, model, data)
    params = _actuator_params(creature, config, k_act)
    alpha = jnp.asarray(spec.default_pose, jnp.float32)
    lay = sensors.layout(creature)
    actuator = act.init_state(params, alpha, qpos[lay.joint_qpos_adr])
    imu_vel = sensors.site_velocity(data, model, lay.imu_site_ids, lay.imu_body_ids)
    torso_xy = data.site_xpos[lay.torso_site_id, :2]
    target = _sample_target(k_target, config, torso_xy) if config.use_target else jnp.zeros(2)
    state = EnvState(
        data=data,
        actuator=actuator,
        actuator_params=params,
        model_fields=fields,
        imu_velocity=imu_vel,
        history=None,
        feet_prev=None,
        target=target,
        t=jnp.zeros((), jnp.int32),
        key=k_state,
    )
    est, readings, _ = _sense(creature, config, model, state, k_noise)
    state = state.replace(
        history=sensors.init_history(est, config.history),
        feet_prev=est.feet,
        imu_velocity=readings["imu_velocity"],
    )
    target = _target_in_yaw_frame(creature, state) if config.use_target else None
    obs = _observation(creature, config, state, readings)
    return state, obs, _proprio(config, state, est, target)


def _sense(creature, config: EnvConfig, model, state: EnvState, key):
    """Module readings (encoders, actuator states, IMUs) with optional noise, and the estimate."""
    lay, noise, data = sensors.layout(creature), config.noise, state.data
    k_imu, k_enc = jax.random.split(key)
    imu = sensors.read_imu(lay, model, data, state.imu_velocity, config.control_dt)
    imu = sensors.add_imu_noise(imu, noise, k_imu)
    q = data.qpos[lay.joint_qpos_adr]  # [A]
    qd = data.qvel[lay.joint_dof_adr]  # [A]
    a = state.actuator
    readings = {
        "joint_pos": q,
        "joint_vel": qd,
        "deflection": act.deflection(a, q),
        "deflection_vel": act.deflection_velocity(a, qd),
        "t_winding": a.t_winding,
        "t_housing": a.t_housing,
        "wheel_pos": data.qpos[lay.wheel_qpos_adr],
    }
    stds = {
        "joint_pos": noise.joint_pos,
        "joint_vel": noise.joint_vel,
        "deflection": noise.deflection,
        "deflection_vel": noise.deflection_vel,
        "t_winding": noise.temperature,
        "t_housing": noise.temperature,
        "wheel_pos": noise.wheel_pos,
    }
    keys = dict(zip(stds, jax.random.split(k_enc, len(stds)), strict=True))
    for name, std in stds.items():
        if std > 0.0:
            x = readings[name]
            readings[name] = x + std * jax.random.normal(keys[name], x.shape)
    exact = noise.joint_pos == 0.0 and noise.wheel_pos == 0.0  # static: one FK pass fewer
    est = sensors.estimate(
        lay, model, data, imu, readings["joint_pos"], readings["wheel_pos"], exact
    )
    readings["filter"] = a.setpoints
    readings["imu_velocity"] = imu.velocity
    return est, readings, imu


def _observation(creature, config: EnvConfig, state: EnvState, readings) -> jax.Array:
    hist = state.history
    parts = [readings[name] for name in PER_ACTUATOR]
    parts += [readings["filter"].reshape(-1), hist.roll, hist.pitch]
    parts += [hist.feet.reshape(-1), hist.gyro.reshape(-1)]
    if config.use_target:
        parts.append(_target_in_yaw_frame(creature, state))
    return jnp.concatenate(parts).astype(jnp.float32)  # [O]


def _target_in_yaw_frame(creature, state: EnvState) -> jax.Array:
    lay, data = sensors.layout(creature), state.data
    r = data.site_xmat[lay.torso_site_id]
    yaw = jnp.arctan2(r[1, 0], r[0, 0])
    rel = state.target - data.site_xpos[lay.torso_site_id, :2]
    c, s = jnp.cos(yaw), jnp.sin(yaw)
    return jnp.stack([c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]])  # Rz(yaw)ᵀ·rel


def _proprio(config: EnvConfig, state: EnvState, est: sensors.Estimate, target=None) -> Proprio:
    return Proprio(
        roll=est.roll,
        pitch=est.pitch,
        gyro=est.gyro,
        feet=est.feet,
        feet_prev=state.feet_prev,
        dt=jnp.asarray(config.control_dt, jnp.float32),
        target=jnp.zeros(2) if target is None else target,
        stand_foot=config.stand_foot,
    )


def _check_action(creature, action) -> jax.Array:
    spec = creature.spec
    shape, dtype = jnp.shape(action), jnp.result_type(action)
    if shape != (spec.act_dim,):
        raise ValueError(
            f"action has shape {shape}; creature {spec.name!r} expects ({spec.act_dim},)"
        )
    if not jnp.issubdtype(dtype, jnp.floating):
        raise ValueError(f"action has dtype {dtype}; expected a floating dtype (float32)")
    return jnp.asarray(action, jnp.float32)


def _physics_substep(creature, config: EnvConfig, model, carry, _):
    """One MJX step with the actuator model evaluated at the substep's joint feedback."""
    data, a_state, params = carry
    spec = creature.spec
    adr, dof = np.asarray(spec.joint_qpos_adr), np.asarray(spec.joint_dof_adr)
    a_state, out = act.substep(
        params,
        a_state,
        data.qpos[adr],
        data.qvel[dof],
        float(creature.mj_model.opt.timestep),
        config.actuator_internal_steps,
    )
    data = data.replace(ctrl=data.ctrl.at[np.asarray(spec.actuator_ids)].set(out.effort))
    data = mjx.step(model, data)
    return (data, a_state, params), out.saturated.mean()


# Whether the substep scan is unrolled under Warp (a variant under test, off by default). In the
# loop, each substep re-materialises the uniform constant arrays that MJX's Warp call takes (XLA
# writes an all-zeros array as a broadcast of a scalar, and a Warp call needs its operands in
# memory): ~36 one-kernel broadcasts per substep, ~330 of a control step's ~450 XLA kernels (CPU
# HLO of Daisy4, 15 lanes). Unrolled, each is made once per control step, but XLA's CPU layouts
# then add ~200 transposing copies, and on Warp's CPU back end the env step is 1.06x and a tiny
# training chunk 1.46x slower (benchmarks/NOTES.md, session 39). On an H200 (session 40,
# benchmarks/gpu_unroll_check.sh) XLA's kernels fell 456 -> 105 per control step but the env
# step was 1.58x slower and the walk's chunk unchanged: it stays off. Same operations;
# float-level differences only.
UNROLL_WARP_SUBSTEPS = False


def _substep_unroll(model: mjx.Model, n_substeps: int) -> int:
    """The substep scan's unroll: all of it under Warp with UNROLL_WARP_SUBSTEPS, else 1 (MJX's
    JAX step is a large program; ten copies of it would multiply the compile time)."""
    return n_substeps if model.impl == mjx.Impl.WARP and UNROLL_WARP_SUBSTEPS else 1


def step(creature, config: EnvConfig, state: EnvState, action):
    """One 25 ms control step with action d [A] (rad, in [δmin, δmax] about α).

    Returns (EnvState, obs [O], Proprio, info). A NaN entry holds that joint's previous set point
    and is counted in `info["nan_actions"]`. Wrong shape or dtype raises at trace time. Traced
    under `config.matmul_precision`.
    """
    with precision.scope(config.matmul_precision):
        return _step(creature, config, state, action)


def _step(creature, config: EnvConfig, state: EnvState, action):
    action = _check_action(creature, action)
    TRACE_COUNT[creature.spec.name] = TRACE_COUNT.get(creature.spec.name, 0) + 1
    spec = creature.spec
    low, high = jnp.asarray(spec.action_low), jnp.asarray(spec.action_high)
    setpoint = jnp.asarray(spec.default_pose, jnp.float32) + jnp.clip(action, low, high)
    params = state.actuator_params
    a_state, bad = act.push_setpoint(params, state.actuator, setpoint)
    model = _model(creature, state)
    body = functools.partial(_physics_substep, creature, config, model)
    (data, a_state, _), saturation = jax.lax.scan(
        body,
        (state.data, a_state, params),
        None,
        length=config.n_substeps,
        unroll=_substep_unroll(model, config.n_substeps),
    )
    a_state = act.thermal_slow_step(params, a_state, config.control_dt)
    data = _refresh(creature, model, data)
    key, k_noise = jax.random.split(state.key)
    fields = state.model_fields
    if spec.terrain == "pedestals":  # the periodic field follows the robot (creatures.terrain)
        robot_xy = data.xpos[spec.torso_body_id, :2]
        fields = fields | {"geom_pos": terrain.follow_robot(fields["geom_pos"], spec, robot_xy)}
    state = state.replace(data=data, actuator=a_state, key=key, t=state.t + 1, model_fields=fields)
    est, readings, _ = _sense(creature, config, model, state, k_noise)
    state = state.replace(
        history=sensors.push_history(state.history, est),
        imu_velocity=readings["imu_velocity"],
    )
    obs = _observation(creature, config, state, readings)
    target = _target_in_yaw_frame(creature, state) if config.use_target else None
    proprio = _proprio(config, state, est, target)
    info = {
        "privileged": privileged(creature, state.data),
        "nan_actions": bad.sum().astype(jnp.float32),
        "truncated": (state.t >= config.episode_steps).astype(jnp.float32),
        "max_winding_temp": a_state.t_winding.max(),
        "saturation": saturation.mean(),
    }
    return state.replace(feet_prev=est.feet), obs, proprio, info


def privileged(creature, data: mjx.Data) -> dict[str, jax.Array]:
    """True evaluation quantities (never for observations or rewards): float scalars."""
    lay = sensors.layout(creature)
    site, body = lay.torso_site_id, creature.spec.torso_body_id
    r = data.site_xmat[site]
    yaw = jnp.arctan2(r[1, 0], r[0, 0])
    model = creature.mjx_model
    vel = sensors.site_velocity(data, model, np.array([site]), np.array([body]))[0]
    c, s = jnp.cos(yaw), jnp.sin(yaw)
    roll, pitch = sensors.true_roll_pitch(lay, data)
    out = {
        "vx": c * vel[0] + s * vel[1],
        "vy": -s * vel[0] + c * vel[1],
        "yaw_rate": data.cvel[body, 2],
        "roll": roll,
        "pitch": pitch,
        "height": data.site_xpos[site, 2],
    }
    low = data.site_xpos[lay.foot_site_ids][..., 2].min(axis=1)  # [n] lowest point per foot
    for i in range(creature.spec.n_feet):
        out[f"foot_height_{i + 1}"] = low[i] - low.min()
    return {k: v.astype(jnp.float32) for k, v in out.items()}
