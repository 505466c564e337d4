"""hebijax.env on every creature: sizes, one jitted vmapped rollout each, parity with CPU MuJoCo.

Compile budget: per creature one program for `reset` (vmapped) and one for a chunk of control steps
(vmapped, scanned); both are module-cached and reused by several assertions. The MJX-vs-MuJoCo
parity runs in float64 (one more program per creature).
"""

import copy
import functools

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from mujoco import mjx

from hebijax import creatures, env, rewards, sensors

# Paper appendix, Table "Basic creatures" (h = 2); skaters: same observations as their biped.
PAPER = {
    "daisy6": (18, 244),
    "daisy4": (12, 166),
    "dog": (12, 166),
    "daisy3": (9, 127),
    "florence": (12, 238),
    "flori": (12, 238),
    "flori_arms": (16, 282),
    "florence_skates": (12, 238),
    "flori_skates": (12, 238),
}
NAMES = [n for n in PAPER if n in creatures.names()]
# Always-on rollouts cover every code path (1-point feet, 8-point plates, skate wheels) at one MJX
# compile each (~20-120 s on the shared 2-core CPU); the other creatures are `slow`.
FAST = ("daisy4", "florence", "florence_skates")
SOME = [n if n in FAST else pytest.param(n, marks=pytest.mark.slow) for n in NAMES]


def same_worker(name):
    """The tests that read `rollout(name)` share one xdist worker (`--dist loadgroup`), so each
    creature's rollout is compiled and run once per session, not once per worker."""
    return pytest.param(name, marks=pytest.mark.xdist_group(f"rollout_{name}"))


CFG = env.EnvConfig(episode_steps=200, sequence_steps=100)
B, T = 4, 250  # lanes, control steps per chunk
NAN_AT = ((0, 10, 0), (1, 20, 0), (1, 20, 1))  # (lane, step, joint) of NaN action entries


@functools.cache
def creature(name):
    return creatures.load(name)


@functools.cache
def programs(name):
    """(reset [B], chunk [B] × T steps), jitted once per creature."""
    cr = creature(name)
    spec = cr.spec
    low, high = np.asarray(spec.action_low), np.asarray(spec.action_high)
    lay = sensors.layout(cr)

    def body(state, x):
        key, nan = x
        action = jax.random.uniform(key, (spec.act_dim,), minval=low, maxval=high)
        action = jnp.where(nan, jnp.nan, action)
        state, obs, proprio, info = env.step(cr, CFG, state, action)
        extra = {
            "true_feet": sensors.true_feet_in_yaw_frame(lay, state.data),
            "newest_setpoint": state.actuator.setpoints[:, -1],
        }
        return state, (obs, proprio, info, extra)

    def chunk(state, key, nan):  # nan [T, A]
        return jax.lax.scan(body, state, (jax.random.split(key, T), nan))

    reset = jax.jit(jax.vmap(functools.partial(env.reset, cr, CFG)))
    return reset, jax.jit(jax.vmap(chunk))


def nan_mask(act_dim):
    mask = np.zeros((B, T, act_dim), bool)
    for lane, t, j in NAN_AT:
        mask[lane, t, j] = True
    return jnp.asarray(mask)


# name -> env.TRACE_COUNT[name] before and after rollout(name) first ran (other test files may
# have traced the same creature's step earlier in the process)
ROLLOUT_TRACES: dict[str, tuple[int, int]] = {}


@functools.cache
def rollout(name):
    before = env.TRACE_COUNT.get(name, 0)
    reset, chunk = programs(name)
    state, obs0, proprio0 = reset(jax.random.split(jax.random.key(0), B))
    mask = nan_mask(creature(name).spec.act_dim)
    state, (obs, proprio, info, extra) = chunk(state, jax.random.split(jax.random.key(1), B), mask)
    ROLLOUT_TRACES[name] = (before, env.TRACE_COUNT[name])
    return state, obs0, obs, proprio, info, extra


@pytest.mark.parametrize("name", list(PAPER))
def test_obs_and_act_dim_match_paper(name):
    if name not in creatures.names():
        pytest.skip(f"{name} not in the creature zoo yet")
    act_dim, obs = PAPER[name]
    cr = creature(name)
    assert cr.spec.act_dim == act_dim
    assert env.obs_dim(cr, CFG) == obs
    assert env.obs_dim(cr, env.EnvConfig(use_target=True)) == obs + 2


def test_obs_layout_is_contiguous_and_complete():
    cr = creature("daisy4")
    lay = env.obs_layout(cr, env.EnvConfig(use_target=True))
    names = [*env.PER_ACTUATOR, "filter", "roll", "pitch", "feet", "gyro", "target"]
    assert list(lay) == names
    stops = 0
    for s in lay.values():
        assert s.start == stops
        stops = s.stop
    # 6·12 + 60 + 2 + 2 + 2·4·1·3 + 6 + 2 = 168
    assert stops == 168 and lay["filter"] == slice(72, 132) and lay["target"] == slice(166, 168)


@pytest.mark.parametrize("name", [same_worker(n) if n in FAST else n for n in SOME])
def test_rollout_finite_traced_once_and_estimates_exact(name):
    """4 lanes × 250 random-action steps; reused below. Estimates vs simulator truth.

    Roll and the yaw-free frame F_H are undefined at pitch ±π/2 (a biped fallen on its face): the
    comparison uses the steps with |pitch| < 1.2 rad (there: measured errors ≤ 6e-7).
    """
    state, obs0, obs, proprio, info, extra = rollout(name)
    cr = creature(name)
    assert obs.shape == (B, T, env.obs_dim(cr, CFG)) and obs0.shape == (B, obs.shape[-1])
    assert np.all(np.isfinite(obs)) and np.all(np.isfinite(obs0))
    for leaf in jax.tree.leaves((proprio, info)):
        assert np.all(np.isfinite(leaf))
    # `step` was traced once for this rollout; a second chunk from the final state reuses the
    # compiled program (no retrace)
    before, after = ROLLOUT_TRACES[name]
    assert after == before + 1
    _, chunk = programs(name)
    chunk(state, jax.random.split(jax.random.key(2), B), nan_mask(cr.spec.act_dim))
    assert env.TRACE_COUNT[name] == after
    priv = info["privileged"]
    ok = np.abs(np.asarray(priv["pitch"])) < 1.2  # [B, T]
    assert ok.mean() > 0.1
    assert np.abs(proprio.pitch - priv["pitch"]).max() < 1e-3
    assert np.abs(proprio.roll - priv["roll"])[ok].max() < 1e-3
    assert np.abs(proprio.feet - extra["true_feet"])[ok].max() < 1e-4
    assert np.abs(priv["height"]).max() < 1.5  # nothing flew off


@pytest.mark.parametrize("name", [same_worker(n) for n in FAST])
def test_rollout_info_nan_truncation_and_layout(name):
    _, _, obs, proprio, info, extra = rollout(name)
    cr = creature(name)
    counts = np.asarray(info["nan_actions"])  # [B, T]
    assert counts[0, 10] == 1 and counts[1, 20] == 2 and counts.sum() == len(NAN_AT)
    held = np.asarray(extra["newest_setpoint"])
    assert held[0, 10, 0] == held[0, 9, 0] and held[0, 11, 0] != held[0, 10, 0]
    trunc = np.asarray(info["truncated"])
    assert np.all(trunc[:, :199] == 0) and np.all(trunc[:, 199:] == 1)
    n = cr.spec.n_feet
    keys = {"vx", "vy", "yaw_rate", "roll", "pitch", "height"}
    assert set(info["privileged"]) == keys | {f"foot_height_{i}" for i in range(1, n + 1)}
    assert np.all((info["saturation"] >= 0) & (info["saturation"] <= 1))
    assert np.all(info["max_winding_temp"] > 33.0)
    lay = env.obs_layout(cr, CFG)
    np.testing.assert_array_equal(obs[..., lay["roll"]][..., 0], proprio.roll)
    np.testing.assert_array_equal(obs[..., 1:, lay["roll"]][..., 1], proprio.roll[:, :-1])
    np.testing.assert_array_equal(obs[..., lay["gyro"]][..., :3], proprio.gyro)
    feet = obs[..., lay["feet"]].reshape(B, T, 2, n, -1, 3)
    np.testing.assert_array_equal(feet[:, :, 0], proprio.feet)
    np.testing.assert_array_equal(feet[:, 1:, 1], proprio.feet_prev[:, 1:])
    filt = obs[..., lay["filter"]].reshape(B, T, cr.spec.act_dim, 5)
    np.testing.assert_array_equal(filt[..., -1], extra["newest_setpoint"])


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_ten_thousand_random_steps_finite(name):
    """10 000 env steps per creature: 10 episodes of 250 steps × 4 lanes, same programs."""
    reset, chunk = programs(name)
    mask = jnp.zeros((B, T, creature(name).spec.act_dim), bool)
    for i in range(10):
        state, obs0, _ = reset(jax.random.split(jax.random.key(100 + i), B))
        state, (obs, proprio, info, _) = chunk(state, jax.random.split(jax.random.key(i), B), mask)
        for leaf in jax.tree.leaves((obs0, obs, proprio, info, state.data.qpos)):
            assert np.all(np.isfinite(leaf)), f"episode {i}"
    assert env.TRACE_COUNT[name] == 1


def test_bad_action_fails_at_trace_time():
    cr = creature("daisy4")
    reset, _ = programs("daisy4")
    state = jax.tree.map(lambda x: x[0], reset(jax.random.split(jax.random.key(0), B))[0])
    step = functools.partial(env.step, cr, CFG)
    with pytest.raises(ValueError, match=r"shape \(13,\).*\(12,\)"):
        jax.eval_shape(step, state, jnp.zeros(13))
    with pytest.raises(ValueError, match="dtype int32"):
        jax.eval_shape(step, state, jnp.zeros(12, jnp.int32))


def test_config_validation():
    with pytest.raises(ValueError, match="n_substeps"):
        env.EnvConfig(n_substeps=0)
    with pytest.raises(ValueError, match="multiple of"):
        env.EnvConfig(episode_steps=800, sequence_steps=300)
    with pytest.raises(ValueError, match="Randomisation.friction"):
        env.Randomisation(friction=(1.5, 0.5))
    cr = creature("daisy4")
    with pytest.raises(ValueError, match="control_dt"):
        env.reset(cr, env.EnvConfig(n_substeps=5), jax.random.key(0))
    with pytest.raises(ValueError, match="pedestals"):
        env.reset(cr, env.EnvConfig(h_max=0.04), jax.random.key(0))


def test_stand_foot_reading_reaches_proprio_and_differs_only_on_switch_steps():
    cr = creature("daisy4")
    cfg = env.EnvConfig(stand_foot="lowest_over_step")
    _, _, proprio = jax.eval_shape(functools.partial(env.reset, cr, cfg), jax.random.key(0))
    assert proprio.stand_foot == "lowest_over_step"
    with pytest.raises(ValueError, match=r"stand_foot = 'x'; allowed: lowest_at_t, lowest_over"):
        env.EnvConfig(stand_foot="x")
    # the random-action rollout's Proprio [B, T] read both ways
    p = rollout("daisy4")[3]
    assert p.stand_foot == "lowest_at_t"
    v = jax.vmap(jax.vmap(rewards.torso_velocity_xy))
    paper, over_step = np.asarray(v(p)), np.asarray(v(p.replace(stand_foot="lowest_over_step")))
    f_t, f_tm1 = jax.vmap(jax.vmap(rewards.foot_points))(p)  # [B, T, n, 3] each
    switch = np.asarray(f_t[..., 2].argmin(-1) != f_tm1[..., 2].argmin(-1))  # [B, T]
    assert 0 < switch.mean() < 0.5
    np.testing.assert_array_equal(paper[~switch], over_step[~switch])
    assert np.abs(paper - over_step)[switch].max() > 1e-3


@pytest.mark.parametrize(
    ("option", "scale", "field", "by_hand"),
    [
        # HEBI's published max speeds (rad/s) times 1.5: X8-16 2.3565, X8-9 4.713
        ("max_speed_scale", 1.5, "max_speed", {"X8-16": 1.571 * 1.5, "X8-9": 3.142 * 1.5}),
        # the kit's clamps (N·m) times 1.9: X8-16 38 (its peak), X8-9 19
        ("pos_clamp_scale", 1.9, "pos_clamp", {"X8-16": 38.0, "X8-9": 19.0}),
    ],
)
def test_actuator_scale_options_multiply_only_their_field(option, scale, field, by_hand):
    cr = creature("daisy4")
    key = jax.random.key(0)
    base = env._actuator_params(cr, env.EnvConfig(), key)
    scaled = env._actuator_params(cr, env.EnvConfig(**{option: scale}), key)
    want = [by_hand[m] for m in cr.spec.hebi_models]
    np.testing.assert_allclose(np.asarray(getattr(scaled, field)), want, rtol=1e-6)
    for name, b, f in zip(
        type(base).__dataclass_fields__, jax.tree.leaves(base), jax.tree.leaves(scaled), strict=True
    ):
        if name != field:
            np.testing.assert_array_equal(np.asarray(b), np.asarray(f), err_msg=name)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match=rf"EnvConfig.{option} = .*; must be > 0"):
            env.EnvConfig(**{option: bad})


def test_reset_resamples_pedestals_target_and_randomisation():
    from hebijax.creatures import terrain

    cr = creatures.load("daisy4", "pedestals")
    rand = env.Randomisation(friction=(0.5, 1.5), mass=(0.8, 1.2), actuator=(0.9, 1.1))
    noise = sensors.SensorNoise(joint_pos=0.01)
    cfg = env.EnvConfig(h_max=0.04, use_target=True, randomisation=rand, noise=noise)
    reset = jax.jit(jax.vmap(functools.partial(env.reset, cr, cfg)))
    keys = jax.random.split(jax.random.key(3), 3)
    state, obs, proprio = reset(keys)
    # encoder noise: seeded (same keys, same readings), std 0.01 rad about the true angles
    np.testing.assert_array_equal(reset(keys)[1], obs)
    joints = env.obs_layout(cr, cfg)["joint_pos"]
    err = obs[:, joints] - state.data.qpos[:, np.asarray(cr.spec.joint_qpos_adr)]
    assert 0.005 < float(jnp.std(err)) < 0.02
    ids = np.asarray(cr.spec.pedestal_geom_ids)
    tops = np.asarray(state.model_fields["geom_pos"])[:, ids, 2] + terrain.PEDESTAL_HALF_HEIGHT
    assert tops.min() >= 0.0 and tops.max() <= 0.04 and tops.std() > 0.005
    assert not np.allclose(tops[0], tops[1])
    dist = np.linalg.norm(np.asarray(proprio.target), axis=-1)  # torso at the start: F_H offset
    assert np.all((dist >= 1.0) & (dist <= 3.0)) and np.ptp(dist) > 1e-3
    np.testing.assert_allclose(obs[:, -2:], proprio.target)
    friction = np.asarray(state.model_fields["geom_friction"])[:, 0, 0]
    base = float(cr.mj_model.geom_friction[0, 0])
    assert np.all((friction >= 0.5 * base) & (friction <= 1.5 * base)) and np.ptp(friction) > 0
    k = np.asarray(state.actuator_params.spring_k)
    assert np.ptp(k[:, 0]) > 0 and np.all(k[:, 1] <= 1.1 * 170.0 + 1e-3)
    # defaults: nothing randomised
    plain = jax.jit(functools.partial(env.reset, creature("daisy4"), CFG))(jax.random.key(0))[0]
    np.testing.assert_array_equal(plain.model_fields["body_mass"], cr.mjx_model.body_mass)


def test_periodic_pedestal_field_follows_the_robot():
    """A torso carried 12.3 m forward (a paper-speed WalkForward covers 12 m) still stands on
    pedestals after one step: every tile within ±4 m of it, heights kept, xy moved by whole
    8 m periods only."""
    from hebijax.creatures import terrain

    cr = creatures.load("daisy4", "pedestals")
    cfg = env.EnvConfig(h_max=0.04)
    state, _, _ = jax.jit(functools.partial(env.reset, cr, cfg))(jax.random.key(5))
    qpos = state.data.qpos.at[cr.spec.root_qpos_adr].add(12.3)
    state = state.replace(data=state.data.replace(qpos=qpos))
    new, _, _, _ = jax.jit(functools.partial(env.step, cr, cfg))(state, jnp.zeros(cr.spec.act_dim))
    ids = np.asarray(cr.spec.pedestal_geom_ids)
    before = np.asarray(state.model_fields["geom_pos"])[ids]  # [P, 3]
    after = np.asarray(new.model_fields["geom_pos"])[ids]
    torso = np.asarray(new.data.xpos[cr.spec.torso_body_id, :2])
    assert torso[0] > 12.0
    assert np.all(np.abs(after[:, :2] - torso) <= terrain.PEDESTAL_PERIOD / 2 + 1e-4)
    np.testing.assert_array_equal(after[:, 2], before[:, 2])
    periods = (after[:, :2] - before[:, :2]) / terrain.PEDESTAL_PERIOD
    np.testing.assert_allclose(periods, np.round(periods), atol=1e-5)
    assert set(np.round(periods[:, 0]).astype(int)) == {1, 2}  # x moved by 8 or 16 m
    np.testing.assert_array_equal(periods[:, 1], 0.0)  # no sideways motion


def _parity_inputs(cr, seconds=1.0):
    """Two starts (airborne 6 m up; standing) and a smooth torque schedule [S, A]."""
    m, spec = cr.mj_model, cr.spec
    n = int(round(seconds / m.opt.timestep))
    t = np.arange(n)[:, None] * m.opt.timestep
    phase = np.arange(spec.act_dim)[None, :]
    peak = np.array([{"X8-16": 6.0, "X8-9": 3.0}.get(x, 1.0) for x in spec.hebi_models])
    torque = peak * np.sin(2 * np.pi * 1.5 * t + phase)  # [S, A]
    q0 = np.array(spec.init_qpos)
    air = q0.copy()
    air[spec.root_qpos_adr + 2] += 6.0
    return np.stack([air, q0]), torque


def _cpu_rollout(m, spec, qpos0, torque):
    d = mujoco.MjData(m)
    d.qpos[:] = qpos0
    out = []
    for u in torque:
        d.ctrl[np.asarray(spec.actuator_ids)] = u
        mujoco.mj_step(m, d)
        out.append(d.qpos.copy())
    return np.asarray(out)


def _mjx_rollout(m, spec, starts, torque):
    """float64 MJX rollout [2, S, nq] of both starts (one jitted, vmapped program)."""
    with jax.enable_x64(True):
        model = mjx.put_model(m)
        ids = np.asarray(spec.actuator_ids)

        def run(qpos0):
            data = mjx.make_data(model).replace(qpos=qpos0)

            def body(d, u):
                d = mjx.step(model, d.replace(ctrl=d.ctrl.at[ids].set(u)))
                return d, d.qpos

            return jax.lax.scan(body, data, jnp.asarray(torque))[1]

        return np.asarray(jax.jit(jax.vmap(run))(jnp.asarray(starts)))


def _converged(m):
    """The same model with its constraint solver run to convergence (dynamics unchanged)."""
    m = copy.copy(m)
    m.opt.iterations, m.opt.ls_iterations, m.opt.tolerance = 100, 50, 1e-12
    return m


def _errors(cr, mj, cpu):
    """Max |MJX − CPU| of torso position, torso quaternion and joint angles [3]."""
    root, adr = cr.spec.root_qpos_adr, np.asarray(cr.spec.joint_qpos_adr)
    return np.array(
        [
            np.abs(mj[:, root : root + 3] - cpu[:, root : root + 3]).max(),
            np.abs(mj[:, root + 3 : root + 7] - cpu[:, root + 3 : root + 7]).max(),
            np.abs(mj[:, adr] - cpu[:, adr]).max(),
        ]
    )


# Standing with contacts (measured on daisy4, 1 s of ±6 N·m shoulder torques, torso moving
# 5 cm): 1.2 cm, 0.010, 0.070 rad. Bounds: 2 cm, 0.03, 0.15 rad. The plate-footed bipeds topple
# under these torques, which amplifies the small contact differences (measured: florence 1.3 cm,
# 0.046, 0.071 rad; flori 2.6 cm, 0.098, 0.117 rad; flori_arms 1.1 cm, 0.037, 0.125 rad):
# bounds 5 cm, 0.2, 0.25 rad. The skaters stay within the Daisy bounds.
STAND_BOUNDS = np.array([0.02, 0.03, 0.15])
BIPED_BOUNDS = np.array([0.05, 0.2, 0.25])


def _check_standing(cr, mj, cpu):
    assert np.all(np.isfinite(mj))
    plates = cr.spec.n_feet == 2 and not cr.spec.wheel_qpos_adr
    bounds = BIPED_BOUNDS if plates else STAND_BOUNDS
    assert np.all(_errors(cr, mj[1], cpu[1]) < bounds)
    adr = np.asarray(cr.spec.joint_qpos_adr)
    # the standing robot really moved (the test is not comparing two resting states)
    assert np.abs(cpu[1, -1, adr] - cpu[1, 0, adr]).max() > 0.05


@pytest.mark.parametrize(
    "name", [n if n == "daisy4" else pytest.param(n, marks=pytest.mark.slow) for n in NAMES]
)
def test_mjx_matches_cpu_mujoco_over_one_second(name):
    """float64 MJX vs `mujoco.mj_step` on the same model and torques, over 1 s (400 substeps).

    With the solver run to convergence (100 iterations, tolerance 1e-12), airborne (no contacts)
    qpos agree within 1e-9 (measured 4e-15 on daisy4). Standing (contacts), trajectories diverge
    slightly (MEASURED.md): physical bounds `STAND_BOUNDS` (`BIPED_BOUNDS` for the bipeds).
    """
    cr = creature(name)
    m = _converged(cr.mj_model)
    starts, torque = _parity_inputs(cr)
    cpu = np.stack([_cpu_rollout(m, cr.spec, q, torque) for q in starts])  # [2, S, nq]
    mj = _mjx_rollout(m, cr.spec, starts, torque)
    assert np.abs(mj[0] - cpu[0]).max() < 1e-9
    _check_standing(cr, mj, cpu)


def test_mjx_matches_cpu_mujoco_with_the_creature_solver():
    """The creature's own solver settings (4 iterations) solve the joint frictionloss
    constraints inexactly, differently on the two engines: airborne measured on daisy4 after 1 s
    6e-4 m, 2.4e-4 (quaternion), 4.4e-3 rad; bounds 2e-3 m, 1e-3, 0.01 rad."""
    cr = creature("daisy4")
    starts, torque = _parity_inputs(cr)
    cpu = np.stack([_cpu_rollout(cr.mj_model, cr.spec, q, torque) for q in starts])
    mj = _mjx_rollout(cr.mj_model, cr.spec, starts, torque)
    assert np.all(_errors(cr, mj[0], cpu[0]) < [2e-3, 1e-3, 0.01])
    _check_standing(cr, mj, cpu)
