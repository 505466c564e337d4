"""config.physics_impl: MJX's JAX or Warp implementation under the same hebijax env.

The Warp tests run where `warp-lang` imports (CI installs it: its kernels also run on the CPU);
elsewhere they are skipped with the reason.
"""

import ctypes
import dataclasses
import pathlib
import re
import sys

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from mujoco import mjx

from hebijax import configs, creatures, experiment
from hebijax import env as henv
from hebijax.config import ConfigError

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "benchmarks"))
import warp_fast_key  # noqa: E402  (the benchmark's fixed-set-point rollout)

needs_warp = pytest.mark.skipif(not creatures.warp_installed(), reason="warp-lang not installed")


def test_physics_impl_is_validated_with_the_allowed_values():
    cfg = configs.base_config()
    cfg.physics_impl = "cuda"
    with pytest.raises(
        ConfigError, match=r"config\.physics_impl='cuda': allowed \('jax', 'warp', 'auto'\)"
    ):
        configs.validate(cfg)
    with pytest.raises(ValueError, match=r"physics impl 'cpp': allowed \('jax', 'warp', 'auto'\)"):
        creatures.with_physics_impl(creatures.load("daisy4"), "cpp")
    with pytest.raises(ValueError, match="worlds must be an int >= 1, got 0"):
        creatures.with_physics_impl(creatures.load("daisy4"), "jax", worlds=0)


def test_auto_picks_warp_only_on_a_cuda_gpu_with_warp_and_the_flat_terrain(monkeypatch):
    resolve = creatures.resolve_physics_impl
    assert resolve("jax") == "jax" and resolve("warp", "pedestals") == "warp"  # named: as named
    assert resolve("auto") == resolve("auto", "pedestals") == "jax"  # this CPU
    monkeypatch.setattr(creatures, "cuda_gpu", lambda: True)
    monkeypatch.setattr(creatures, "warp_installed", lambda: True)
    assert resolve("auto") == "warp"
    assert resolve("auto", "pedestals") == "jax"  # Warp does not see the pedestals
    monkeypatch.setattr(creatures, "warp_installed", lambda: False)
    assert resolve("auto") == "jax"  # a GPU without warp-lang
    with pytest.raises(ValueError, match=r"physics impl 'Auto': allowed \('jax', 'warp', 'auto'\)"):
        resolve("Auto")


def test_the_default_auto_builds_jax_here():
    from hebijax import train

    cfg = configs.base_config()
    assert cfg.physics_impl == "auto"
    exp = experiment.build(cfg, configs.validate(cfg))
    assert exp.creature.physics_impl == "jax" and train.physics_impl(cfg) == "jax"
    assert not creatures.cuda_gpu()  # CI's CPU; the GPU branch is the monkeypatched test above
    # (test_train.test_tiny_run_writes_every_artifact: results.json records the "jax" that ran)


def test_jax_impl_is_the_shipped_creature_itself():
    shipped = creatures.load("daisy4")
    assert shipped.physics_impl == "jax" and shipped.data_sizes == ()
    assert creatures.with_physics_impl(shipped, "jax", worlds=8) is shipped


def test_missing_warp_is_a_clear_config_error(monkeypatch):
    monkeypatch.setattr(creatures, "warp_installed", lambda: False)
    cfg = configs.base_config()
    cfg.physics_impl = "warp"
    with pytest.raises(ConfigError, match=r"physics_impl='warp' needs NVIDIA Warp: pip install"):
        configs.validate(cfg)
    with pytest.raises(RuntimeError, match="pip install warp-lang==1.18.0"):
        creatures.with_physics_impl(creatures.load("daisy4"), "warp")


def test_warp_refuses_the_pedestal_terrain_with_the_fields_named(monkeypatch):
    # refused before Warp is looked for: the message is the same with or without it installed
    monkeypatch.setattr(creatures, "warp_installed", lambda: False)
    cfg = configs.base_config()
    cfg.physics_impl, cfg.terrain = "warp", "pedestals"
    with pytest.raises(
        ConfigError,
        match=r"physics_impl='warp' with config\.terrain='pedestals': Warp runs the flat",
    ):
        configs.validate(cfg)
    with pytest.raises(ValueError, match="use 'jax' for terrain 'pedestals'"):
        creatures.with_physics_impl(creatures.load("daisy4", terrain="pedestals"), "warp")


@needs_warp
def test_warp_buffers_cover_every_candidate_contact_of_every_world():
    c = creatures.with_physics_impl(creatures.load("daisy4"), "warp", worlds=3)
    assert c.physics_impl == "warp"
    sizes = dict(c.data_sizes)
    # daisy4: 16 candidate contacts and 72 constraint rows in MJX-JAX, below MuJoCo Warp's
    # default guesses of 48 contacts and 64 rows per world, so those are taken.
    assert sizes == {"naconmax": 48 * 3, "njmax": 72}
    assert c.spec is creatures.load("daisy4").spec


@needs_warp
def test_warp_env_matches_jax_env_lane_by_lane():
    # Three lanes with their own randomised models (friction, masses) and random actions: after
    # 30 control steps (0.75 s, contacts made and broken) every lane's observation and torso
    # height agree between the implementations, so no lane lost contacts to a shared buffer.
    jax_c = creatures.load("daisy4")
    warp_c = creatures.with_physics_impl(jax_c, "warp", worlds=3)
    cfg = henv.EnvConfig()
    keys = jax.random.split(jax.random.key(3), 3)
    low, high = np.asarray(jax_c.spec.action_low), np.asarray(jax_c.spec.action_high)
    actions = jax.random.uniform(jax.random.key(4), (30, 3, jax_c.spec.act_dim))
    actions = jnp.asarray(low + (high - low) * actions)  # [T, B, A]

    def rollout(c):
        state, obs0, _ = jax.vmap(lambda k: henv.reset(c, cfg, k))(keys)

        def body(s, a):
            s, obs, _, info = jax.vmap(lambda s_, a_: henv.step(c, cfg, s_, a_))(s, a)
            return s, (obs, info["privileged"]["height"])

        _, (obs, height) = jax.lax.scan(body, state, actions)
        return obs0, obs, height  # [B, O], [T, B, O], [T, B]

    obs0_j, obs_j, z_j = jax.jit(lambda: rollout(jax_c))()
    obs0_w, obs_w, z_w = jax.jit(lambda: rollout(warp_c))()
    np.testing.assert_allclose(obs0_w, obs0_j, atol=1e-5)
    assert not np.isnan(obs_w).any()
    np.testing.assert_allclose(z_w, z_j, atol=2e-3)  # m
    assert (
        np.abs(obs_w - obs_j).max() < 0.05
    )  # scaled and raw readings, float32 chaos over 30 steps
    assert np.abs(obs_w - obs_j).mean() < 1e-3


def test_dof_ancestry_and_com_vel_by_hand():
    # A free body with a hinge child: the child moves with the root's 6 dofs and its own; the
    # root with its own 6 only. cvel sums cdof x qvel down the tree (mj_comVel).
    import mujoco

    mj = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body><freejoint/><geom size='.1'/>"
        "<body pos='0 0 .3'><joint type='hinge' axis='0 1 0'/><geom size='.1'/></body>"
        "</body></worldbody></mujoco>"
    )
    above = henv._dof_ancestry(mj)[..., 0]  # [nbody 3, nv 7]
    np.testing.assert_array_equal(above, [[0] * 7, [1] * 6 + [0], [1] * 7])
    cdof = jnp.arange(42.0).reshape(7, 6)
    qvel = jnp.array([1.0, 0, 0, 0, 0, 0, 2.0])
    d = mjx.make_data(mj).replace(cdof=cdof, qvel=qvel)
    cvel = henv._com_vel(mj, d)
    np.testing.assert_array_equal(cvel[0], np.zeros(6))
    np.testing.assert_array_equal(cvel[1], cdof[0])  # the root: dof 0 alone moves
    np.testing.assert_array_equal(cvel[2], cdof[0] + 2 * cdof[6])
    # and on a creature it is mjx.com_vel's (the JAX implementation) after some motion
    c = creatures.load("daisy4")
    rng = np.random.default_rng(0)
    data = c.make_data().replace(
        qpos=jnp.asarray(c.spec.init_qpos, jnp.float32),
        qvel=jnp.asarray(rng.normal(size=c.mj_model.nv), jnp.float32),
    )
    data = jax.jit(lambda d: mjx.com_pos(c.mjx_model, mjx.kinematics(c.mjx_model, d)))(data)
    want = jax.jit(lambda d: mjx.com_vel(c.mjx_model, d).cvel)(data)
    np.testing.assert_allclose(henv._com_vel(c.mj_model, data), want, atol=1e-5)


@needs_warp
def test_warp_refresh_is_a_forward_for_every_field_the_env_reads():
    # Under Warp the control step's refresh is kinematics + com_pos + _com_vel, not a whole
    # mjx.forward (collision and the solve again): the fields sensing, privileged metrics and
    # rendering read are the forward's, after a few steps of random motion.
    c = creatures.with_physics_impl(creatures.load("daisy4"), "warp", worlds=1)
    m = c.mjx_model
    rng = np.random.default_rng(0)
    data = c.make_data().replace(
        qpos=jnp.asarray(c.spec.init_qpos, jnp.float32),
        qvel=jnp.asarray(rng.normal(size=c.mj_model.nv), jnp.float32),
    )
    data = jax.jit(lambda d: jax.lax.fori_loop(0, 5, lambda _, x: mjx.step(m, x), d))(data)
    full = jax.jit(mjx.forward)(m, data)
    light = jax.jit(lambda d: henv._refresh(c, m, d))(data)
    for field in ("xpos", "xmat", "site_xpos", "site_xmat", "subtree_com", "cdof", "cvel"):
        want, got = np.asarray(getattr(full, field)), np.asarray(getattr(light, field))
        np.testing.assert_allclose(got, want, atol=1e-5, err_msg=field)
    assert np.abs(np.asarray(full.cvel)).max() > 0.1  # it moved: the check can see a zero cvel


@needs_warp
def test_warp_rollout_is_bitwise_the_one_with_a_whole_forward_refresh(monkeypatch):
    # The next mjx.step recomputes everything the old refresh's mjx.forward wrote (contacts,
    # forces, accelerations) and reads nothing else of it, so the physics and the observations
    # are the same to the bit (Warp's CPU kernels): Warp runs before session 39 stand as they are.
    c = creatures.with_physics_impl(creatures.load("daisy4"), "warp", worlds=2)
    cfg = henv.EnvConfig()

    def make_rollout():  # a new function per trace (jit caches by function): 10 fixed steps
        return warp_fast_key.rollout_fn(c, cfg, batch=2, steps=10)

    shipped = make_rollout()
    assert shipped.lower().as_text().count("stablehlo.custom_call") == 5  # 2 reset, 3 step
    new = shipped()
    monkeypatch.setattr(henv, "_refresh", lambda creature, model, data: mjx.forward(model, data))
    old_fn = make_rollout()
    assert old_fn.lower().as_text().count("stablehlo.custom_call") == 3  # a forward each
    for a, b in zip(new, old_fn(), strict=True):
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


@needs_warp
def test_warp_refresh_by_jax_kinematics_keeps_the_physics_bitwise(monkeypatch):
    # The variant (env.JAX_REFRESH_UNDER_WARP) computes the refresh's frames with MJX's JAX
    # kinematics: no Warp call for them; the next mjx.step recomputes all it reads, so qpos and
    # qvel stay the same to the bit, and the observations agree to float rounding.
    c = creatures.with_physics_impl(creatures.load("daisy4"), "warp", worlds=2)
    cfg = henv.EnvConfig()
    shipped_fn = warp_fast_key.rollout_fn(c, cfg, batch=2, steps=10)
    obs, qpos, qvel = shipped_fn()
    monkeypatch.setattr(henv, "JAX_REFRESH_UNDER_WARP", True)
    variant_fn = warp_fast_key.rollout_fn(c, cfg, batch=2, steps=10)
    assert variant_fn.lower().as_text().count("stablehlo.custom_call") == 1  # the substeps' step
    obs_v, qpos_v, qvel_v = variant_fn()
    np.testing.assert_array_equal(np.asarray(qpos_v), np.asarray(qpos))
    np.testing.assert_array_equal(np.asarray(qvel_v), np.asarray(qvel))
    np.testing.assert_allclose(np.asarray(obs_v), np.asarray(obs), atol=2e-5, rtol=1e-5)
    assert np.abs(np.diff(np.asarray(obs), axis=0)).max() > 0.01  # it moved: the check can see


def test_randomised_model_fields_are_the_ones_randomisation_writes():
    c = creatures.load("daisy4")
    fields = henv._randomise_model(c, henv.EnvConfig(), jax.random.key(0))
    assert tuple(fields) == henv.RANDOMISED_MODEL_FIELDS


def _broadcasts_per_control_step(hlo: str) -> int:
    """Broadcast and iota fusions a compiled vmap(env.step) runs per call: those of the body of
    the 10-trip substep loop, if any, count ten times."""
    pattern = r"calls=%?wrapped_(?:broadcast|iota)"
    total = len(re.findall(pattern, hlo))
    loop = re.search(r"body=%([\w.\-]+)[^\n]*\"known_trip_count\":\{\"n\":\"10\"\}", hlo)
    if loop is None:
        return total
    start = hlo.index(loop.group(1) + " (")
    in_body = len(re.findall(pattern, hlo[start : hlo.index("\n}\n", start)]))
    return total + 9 * in_body


@needs_warp
def test_warp_substeps_unrolled_make_the_calls_constants_once_per_step(monkeypatch):
    # In a loop, every substep re-makes the uniform constant arrays MJX's Warp call takes (one
    # broadcast kernel each); unrolled (the variant under test), once per control step. Same
    # physics to float rounding.
    c = creatures.with_physics_impl(creatures.load("daisy4"), "warp", worlds=2)
    assert henv._substep_unroll(c.mjx_model, 10) == 1  # off by default
    monkeypatch.setattr(henv, "UNROLL_WARP_SUBSTEPS", True)
    assert henv._substep_unroll(c.mjx_model, 10) == 10
    assert henv._substep_unroll(creatures.load("daisy4").mjx_model, 10) == 1  # JAX: a loop
    cfg = henv.EnvConfig()
    keys = jax.random.split(jax.random.key(3), 2)
    low, high = np.asarray(c.spec.action_low), np.asarray(c.spec.action_high)
    u = np.asarray(jax.random.uniform(jax.random.key(4), (20, 2, c.spec.act_dim)))
    actions = jnp.asarray(low + (high - low) * u)  # [T, B, A]
    states = jax.jit(jax.vmap(lambda k: henv.reset(c, cfg, k)[0]))(keys)

    def compiled_step_and_rollout():  # new functions per trace: jit caches by function
        step = jax.vmap(lambda s, a: henv.step(c, cfg, s, a)[0])
        hlo = jax.jit(step).lower(states, actions[0]).compile().as_text()

        def body(s, a):
            s, obs, _, _ = jax.vmap(lambda s_, a_: henv.step(c, cfg, s_, a_))(s, a)
            return s, (obs, s.data.qpos)

        return hlo, jax.jit(lambda s: jax.lax.scan(body, s, actions)[1])(states)

    hlo_unrolled, (obs_u, qpos_u) = compiled_step_and_rollout()
    monkeypatch.setattr(henv, "UNROLL_WARP_SUBSTEPS", False)
    hlo_loop, (obs_l, qpos_l) = compiled_step_and_rollout()
    made_unrolled = _broadcasts_per_control_step(hlo_unrolled)
    made_in_loop = _broadcasts_per_control_step(hlo_loop)
    assert '"known_trip_count":{"n":"10"}' not in hlo_unrolled
    assert 3 * made_unrolled < made_in_loop, (made_unrolled, made_in_loop)
    np.testing.assert_allclose(qpos_u, qpos_l, atol=1e-4)  # 20 control steps, float chaos
    assert np.abs(np.asarray(obs_u) - np.asarray(obs_l)).mean() < 1e-4


@needs_warp
def test_experiment_sizes_warp_for_all_its_lanes():
    cfg = configs.base_config()
    cfg.physics_impl, cfg.num_seeds = "warp", 3
    cfg.tasks, cfg.task_per_lane, cfg.agent.scheduler = "stand_upright,lift_foot_1", True, "fixed"
    exp = experiment.build(cfg, configs.validate(cfg))
    assert exp.num_lanes == 6
    assert dict(exp.creature.data_sizes)["naconmax"] == 48 * 6
    assert dataclasses.replace(exp.creature).physics_impl == "warp"


@needs_warp
@pytest.mark.slow
def test_warp_run_resumed_with_a_grown_budget_equals_a_straight_run(tmp_path):
    # Exact resume holds on Warp too: its state (the Warp Data's own fields included) survives
    # the checkpoint bitwise, and its CPU kernels are deterministic. ~3 min on 2 CPU cores.
    import test_train

    from hebijax import train

    args = [test_train.TINY, "--config.physics_impl=warp", "--config.log.tensorboard=False"]
    straight, grown = tmp_path / "straight", tmp_path / "grown"
    assert train.cli([*args, f"--workdir={straight}"]) == 0
    assert train.cli([*args, "--config.budget_episodes=2", f"--workdir={grown}"]) == 0
    assert train.cli([*args, f"--workdir={grown}"]) == 0
    a, host_a = test_train.final_state(straight, args[1:])
    b, host_b = test_train.final_state(grown, args[1:])
    assert host_a["chunk"] == host_b["chunk"] == 4
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b), strict=True):
        np.testing.assert_array_equal(test_train.raw(x), test_train.raw(y))
    assert (straight / "episodes.jsonl").read_text() == (grown / "episodes.jsonl").read_text()


def _printed_iteration_limits(creature, capfd) -> int:
    """How many "iterations limit reached" lines Warp prints in 20 random-action steps of 2
    lanes (Warp prints from C: flushed and read at the file descriptor)."""
    cfg = henv.EnvConfig()
    state, _, _ = jax.vmap(lambda k: henv.reset(creature, cfg, k))(
        jax.random.split(jax.random.key(3), 2)
    )
    actions = jax.random.uniform(jax.random.key(4), (20, 2, creature.spec.act_dim), minval=-1)

    def body(s, a):
        return jax.vmap(lambda s_, a_: henv.step(creature, cfg, s_, a_)[0])(s, a), None

    capfd.readouterr()
    jax.block_until_ready(jax.jit(lambda s: jax.lax.scan(body, s, actions)[0])(state))
    ctypes.CDLL(None).fflush(None)
    return capfd.readouterr().out.count("iterations limit reached")


@needs_warp
def test_warp_stops_printing_solver_iteration_limits_only(capfd):
    # The shipped caps (4 solver, 8 line-search iterations) are reached by design; Warp's print
    # per stop buried training logs. The same rollout with every warning on prints them, so the
    # count below can see them; buffer-overflow warnings stay on.
    from mujoco.mjx.third_party.mujoco_warp import OverflowType  # MuJoCo Warp as MJX ships it

    quiet = creatures.with_physics_impl(creatures.load("daisy4"), "warp", worlds=2)
    mask = quiet.mjx_model.opt._impl.warn_overflow
    assert mask & OverflowType.NEFC and mask & OverflowType.NARROWPHASE
    assert not mask & (OverflowType.ITERATIONS | OverflowType.LS_ITERATIONS)
    opt = quiet.mjx_model.opt
    loud_opt = opt.replace(_impl=opt._impl.replace(warn_overflow=int(OverflowType.ALL)))
    loud = dataclasses.replace(quiet, mjx_model=quiet.mjx_model.replace(opt=loud_opt))
    assert _printed_iteration_limits(loud, capfd) > 0
    assert _printed_iteration_limits(quiet, capfd) == 0


def test_physics_warp_opt_parses_and_needs_warp_physics():
    assert configs.parse_warp_opt("") == {}
    assert configs.parse_warp_opt("graph_conditional=0, ccd_iterations=12") == {
        "graph_conditional": 0,
        "ccd_iterations": 12,
    }
    with pytest.raises(ConfigError, match=r"'warn_overflow' is not a Warp option; allowed"):
        configs.parse_warp_opt("warn_overflow=0")
    with pytest.raises(ConfigError, match="expected FIELD=INT, got 'graph_conditional=off'"):
        configs.parse_warp_opt("graph_conditional=off")
    assert configs.parse_warp_opt("graph_mode=0") == {"graph_mode": 0}
    with pytest.raises(
        ConfigError, match=r"physics_warp_opt='graph_mode=1': graph_mode=1: allowed \(0, 2, 3, 4\)"
    ):
        configs.parse_warp_opt("graph_mode=1")
    with pytest.raises(ValueError, match=r"graph_mode=7: allowed \(0, 2, 3, 4\)$"):
        creatures.check_warp_opt_values({"graph_mode": 7, "ccd_iterations": 1})
    cfg = configs.base_config()
    cfg.physics_warp_opt = "graph_conditional=0"  # 'auto' runs JAX on this CPU
    with pytest.raises(ConfigError, match=r"physics_warp_opt='graph_conditional=0': needs Warp"):
        configs.validate(cfg)
    with pytest.raises(ValueError, match="the creature's physics is 'jax'"):
        creatures.with_warp_opt(creatures.load("daisy4"), {"graph_conditional": 0})
    assert creatures.with_warp_opt(creatures.load("daisy4"), {}) is creatures.load("daisy4")


@needs_warp
def test_physics_warp_opt_reaches_the_experiments_warp_model():
    cfg = configs.base_config()
    cfg.physics_impl, cfg.num_seeds = "warp", 2
    cfg.physics_warp_opt = "graph_conditional=0"
    exp = experiment.build(cfg, configs.validate(cfg))
    assert exp.creature.mjx_model.opt._impl.graph_conditional is False
    cfg.physics_warp_opt = ""
    shipped = experiment.build(cfg, configs.validate(cfg))
    assert shipped.creature.mjx_model.opt._impl.graph_conditional is True
