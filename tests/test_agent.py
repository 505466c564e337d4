"""The SAC-X agent on the toy MJX pendulum: lanes, tracing, counters, SAC-Q, checkpoints, learning.

MJX lives only here (and in the toy env itself). Each chunk function compiles once per session
(module-scoped fixtures): one for 4 lanes, one for 1 lane.
"""

import dataclasses
import time

import chex
import jax
import jax.numpy as jnp
import numpy as np
import optax
import orbax.checkpoint as ocp
import pytest

from hebijax.sacx import agent
from hebijax.sacx.schedulers import history_index
from hebijax.sacx.toy_env import TASKS, _rewards, make_pendulum
from hebijax.sacx.types import EnvFns

CHUNK = 50
CFG = agent.AgentConfig(
    policy_torso=(16, 16),
    policy_head=(8,),
    critic_torso=(16, 16),
    critic_head=(8,),
    batch_size=4,
    num_value_samples=2,
    learner_steps_per_env_step=0.5,
    min_replay_steps=20,
    target_update_period=10,
    replay_capacity=1000,
    scheduler="sac_q",
)


@pytest.fixture(scope="module")
def env():
    return make_pendulum()


@pytest.fixture(scope="module")
def runs(env):
    """Two chunks of 50 steps: 4 lanes (vmap and lax.map) and lane 2 alone, from the same keys."""
    keys = jax.random.split(jax.random.key(0), 4)
    out = {}
    for name, batching, lane_keys in [
        ("e4", "vmap", keys),
        ("e4map", "map", keys),
        ("e1map", "map", keys[2:3]),
    ]:
        cfg = dataclasses.replace(CFG, lane_batching=batching)
        chunk = agent.make_train_chunk(cfg, env, CHUNK, name=f"test_agent_{name}")
        state = agent.init(cfg, env, lane_keys)
        metrics = []
        for i in range(2):
            state, m = chunk(state, jax.random.key(100 + i))
            metrics.append(jax.device_get(m))
        out[name] = (jax.device_get(state), metrics)
    return out


def test_toy_rewards_hand():
    # q = 0, qdot = 0: hang (1 + 1)/2 * e^0 = 1, up ((1 - 1)/2)^2 = 0
    np.testing.assert_allclose(_rewards(jnp.zeros(1), jnp.zeros(1)), [1.0, 0.0], atol=1e-7)
    # q = pi/2, qdot = 1: hang 0.5 * e^-1 = 0.183940, up (0.5)^2 = 0.25
    np.testing.assert_allclose(
        _rewards(jnp.array([np.pi / 2]), jnp.ones(1)), [0.183940, 0.25], rtol=1e-5
    )
    # q = pi: hang 0, up 1
    np.testing.assert_allclose(_rewards(jnp.array([np.pi]), jnp.zeros(1)), [0.0, 1.0], atol=1e-7)


def test_toy_env_implements_env_fns(env):
    state, obs = env.reset(jax.random.key(1))
    assert obs.shape == (env.obs_dim,) and env.act_dim == 1 and env.num_tasks == len(TASKS)
    state, obs, rewards, info = jax.jit(env.step)(state, jnp.array([0.7]))
    assert obs.shape == (3,) and rewards.shape == (2,)
    assert set(info) == {"angle", "angvel", "reward/hang_still", "reward/swing_up"}
    assert all(jnp.shape(v) == () for v in info.values())


def test_train_chunk_traced_once(runs):
    for name in ["e4", "e4map", "e1map"]:
        assert agent.TRACE_COUNTS[f"test_agent_{name}"] == 1, name


def test_metric_shapes(runs):
    _, metrics = runs["e4"]
    m = metrics[0]
    assert m["rewards"].shape == (4, CHUNK, 2)
    for k in ["intention", "step_in_episode", "episode"]:
        assert m[k].shape == (4, CHUNK), k
    assert all(v.shape == (4, CHUNK) for v in m["info"].values())
    assert all(v.shape == (4,) for v in m["learner"].values())
    assert np.all(np.isfinite(m["learner"]["critic_loss"]))


def test_lane_alone_equals_lane_in_batch_bitwise(runs):
    """lax.map lanes: lane 2 of 4 and lane 2 alone agree in every bit of the whole TrainState."""
    s4, m4 = runs["e4map"]
    s1, m1 = runs["e1map"]
    lane2 = jax.tree.map(lambda x: x[2], s4)
    alone = jax.tree.map(lambda x: x[0], s1)
    for a, b in zip(jax.tree.leaves(lane2), jax.tree.leaves(alone), strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(m4[1]["rewards"][2], m1[1]["rewards"][0])
    # and lanes with different keys really differ
    w = s4.policy["torso"]["layers"][0]["w"]
    assert not np.array_equal(w[0], w[1])


def test_vmap_lanes_match_map_lanes_to_float_rounding(runs):
    """vmap lanes compute the same thing; XLA's vectorised CPU code may differ in the last bits."""
    sv, mv = runs["e4"]
    sm, mm = runs["e4map"]
    for a, b in zip(jax.tree.leaves(sv.policy), jax.tree.leaves(sm.policy), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-4, atol=1e-6)
    np.testing.assert_array_equal(sv.learner_step, sm.learner_step)
    np.testing.assert_array_equal(mv[1]["intention"], mm[1]["intention"])
    np.testing.assert_allclose(mv[1]["rewards"], mm[1]["rewards"], rtol=1e-4, atol=1e-6)


def test_fractional_updates_per_env_step(runs):
    state, metrics = runs["e4"]
    # learning starts at env step 20; U = 0.5: chunk 1 has steps 20..50 -> floor(31 * 0.5) = 15,
    # chunk 2 has 50 more -> floor(0.5 + 25) = 25; 40 = floor(0.5 * 81) in total
    np.testing.assert_array_equal(metrics[0]["learner"]["updates"], 15)
    np.testing.assert_array_equal(metrics[1]["learner"]["updates"], 25)
    np.testing.assert_array_equal(state.learner_step, 40)
    np.testing.assert_array_equal(state.env_steps, 100)
    np.testing.assert_allclose(state.update_budget, 0.5)


def test_episode_records_and_reset(runs, env):
    state, metrics = runs["e4"]
    steps = np.concatenate([m["step_in_episode"] for m in metrics], axis=1)  # [E, 100]
    np.testing.assert_array_equal(steps, np.tile(np.arange(100), (4, 1)))
    np.testing.assert_array_equal(np.concatenate([m["episode"] for m in metrics], axis=1), 0)
    np.testing.assert_array_equal(state.actor.episode, 1)
    np.testing.assert_array_equal(state.actor.step_in_episode, 0)
    intention = np.concatenate([m["intention"] for m in metrics], axis=1)  # [E, 100]
    for seq in (intention[:, :50], intention[:, 50:]):
        assert np.all(seq == seq[:, :1])  # one intention per sequence of 50 steps
    np.testing.assert_array_equal(state.replay.committed, 10)  # 100 steps / L = 10


def test_sac_q_table_updated_at_episode_end(runs):
    state, metrics = runs["e4"]
    r_main = np.concatenate([m["rewards"][..., -1] for m in metrics], axis=1)  # [E, 100]
    intention = np.concatenate([m["intention"] for m in metrics], axis=1)
    g = 0.99 ** np.arange(50)
    for lane in range(4):
        seq = [np.sum(g * r_main[lane, :50]), np.sum(g * r_main[lane, 50:])]
        r0, r1 = seq[0] + 0.99**50 * seq[1], seq[1]  # relative discounting
        hist = jnp.array([intention[lane, 0], intention[lane, 50]])
        row1 = int(history_index(hist, 1, 2))
        # one EMA step from 0 with beta 0.1 on returns normalised by 1 / (1 - 0.99) = 100
        np.testing.assert_allclose(
            state.scheduler.q_table[lane, 0, hist[0]], 0.1 * r0 / 100, rtol=1e-4
        )
        np.testing.assert_allclose(
            state.scheduler.q_table[lane, row1, hist[1]], 0.1 * r1 / 100, rtol=1e-4
        )
        assert int(state.scheduler.counts[lane].sum()) == 2


def test_train_state_round_trips_through_orbax(runs, tmp_path):
    state, _ = runs["e4"]
    ckpt = ocp.StandardCheckpointer()
    ckpt.save(tmp_path / "state", state)
    ckpt.wait_until_finished()
    back = ckpt.restore(tmp_path / "state", state)
    for a, b in zip(jax.tree.leaves(state), jax.tree.leaves(back), strict=True):
        np.testing.assert_array_equal(a, b)


def _synthetic_env():
    """A pure-jnp EnvFns (no MJX) for learner-only tests: O = 2, A = 1, K = 2."""

    def step(s, a):
        obs = jnp.tanh(s + a[0])
        return obs, obs, jnp.stack([obs[0], -obs[1]]), {}

    reset = lambda k: (jax.random.normal(k, (2,)),) * 2
    return EnvFns(reset, step, 2, 1, 2, 20, 10)


def _filled_lane(cfg, env):
    """(parts, one lane's state after 20 act steps: 2 stored segments, so sampling is valid)."""
    parts = agent.build(cfg, env)
    state = jax.tree.map(
        lambda x: x[0], agent.init(cfg, env, jax.random.split(jax.random.key(3), 1))
    )
    act = jax.jit(lambda s: agent.act_step(parts, s)[0])
    for _ in range(20):
        state = act(state)
    return parts, state


def _first_weight(params):
    return params["torso"]["layers"][0]["w"]


def _three_updates(cfg):
    """A filled lane of the synthetic env and the states after 1, 2 and 3 learner updates."""
    parts, state = _filled_lane(cfg, _synthetic_env())
    update = jax.jit(lambda s: agent.learner_update(parts, s)[0])
    s1 = update(state)
    s2 = update(s1)
    return state, s1, s2, update(s2)


@pytest.mark.parametrize("target_update", ["hard", "polyak"])
def test_learner_target_updates(target_update):
    cfg = dataclasses.replace(
        CFG, target_update=target_update, target_update_period=3, polyak_tau=0.5, scheduler="sac_u"
    )
    state, s1, s2, s3 = _three_updates(cfg)
    w = _first_weight
    if target_update == "hard":
        # copies only after the 3rd update: targets stay at the initial weights until then
        np.testing.assert_array_equal(w(s2.target_critic), w(state.critic))
        np.testing.assert_array_equal(w(s3.target_critic), w(s3.critic))
        np.testing.assert_array_equal(w(s3.target_policy), w(s3.policy))
    else:
        # tau 0.5: target_1 = (target_0 + online_1) / 2
        np.testing.assert_allclose(
            w(s1.target_critic), 0.5 * (w(state.critic) + w(s1.critic)), rtol=1e-6
        )
    assert not np.array_equal(w(s1.critic), w(state.critic))
    np.testing.assert_array_equal(s3.learner_step, 3)


def test_lanes_at_their_own_update_ratio_equal_programs_at_that_ratio():
    """Per-lane U (arms that set learner_steps_per_env_step): lanes at U = 0.5 and 2 in one
    program (`per_lane_updates=True`, lax.map) equal, in every bit of the state, each lane run
    alone by the ordinary chunk at its own U (the chunk's diagnostics to rounding). Learning
    starts at env step 20: chunk 1 (steps 1-30) spends floor(11 U) updates, chunk 2 (31-60)
    floor(frac + 30 U): 5 then 15 at U = 0.5, 22 then 60 at U = 2."""
    env = _synthetic_env()
    cfg = dataclasses.replace(CFG, scheduler="sac_u", lane_batching="map")
    keys = jax.random.split(jax.random.key(7), 2)
    rows = np.stack(
        [
            agent.kl_init_row(dataclasses.replace(cfg, learner_steps_per_env_step=u))
            for u in (0.5, 2.0)
        ]
    )
    np.testing.assert_array_equal(rows[:, -1], [0.5, 2.0])

    def run(lane_keys, lane_rows, per_lane):
        chunk = agent.make_train_chunk(cfg, env, 30, f"test_per_lane_u_{per_lane}", per_lane)
        state, out = agent.init(cfg, env, lane_keys, kl_init=lane_rows), []
        for i in range(2):
            state, m = chunk(state, jax.random.key(50 + i))
            out.append(jax.device_get(m["learner"]))
        return jax.device_get(state), out

    both, m_both = run(keys, rows, True)
    for lane, (u, first, second) in enumerate([(0.5, 5, 15), (2.0, 22, 60)]):
        alone, m_alone = run(keys[lane : lane + 1], rows[lane : lane + 1], False)
        mine = jax.tree.map(lambda x, lane=lane: x[lane], both)
        for a, b in zip(jax.tree.leaves(mine), jax.tree.leaves(alone), strict=True):
            np.testing.assert_array_equal(a, b[0])
        assert [int(m["updates"][lane]) for m in m_both] == [first, second]
        assert [int(m["updates"][0]) for m in m_alone] == [first, second]
        # the diagnostics are reductions that XLA may fuse and order differently in the two
        # programs (measured: 1 ulp of mean_std); the state above is bitwise the same
        for key in ("critic_loss", "mean_q", "mean_std"):
            np.testing.assert_allclose(m_both[1][key][lane], m_alone[1][key][0], rtol=1e-6)
        assert float(m_both[1]["learner_steps_per_env_step"][lane]) == u
    np.testing.assert_array_equal(both.learner_step, [20, 82])


def test_with_lane_settings_replaces_settings_and_keeps_adapted_weights():
    """A branch's per-lane settings: epsilons, guard, smoothness and U are the new rows; a
    trust-region weight stays as adapted only where both the old and the new epsilon are > 0."""
    env = _synthetic_env()
    state = agent.init(CFG, env, jax.random.split(jax.random.key(1), 3))
    state = state.replace(
        kl_weight=jnp.asarray([[3.0, 7.0], [3.0, 7.0], [3.0, 7.0]]),  # as if adapted
        kl_epsilon=jnp.asarray([[1.0, 0.5], [1.0, 0.0], [0.0, 0.0]]),
    )
    # columns: weight mean, std, epsilon mean, std, guard weight, limit, smooth weight,
    # policy gradient clip, dual rate, normalisation, U
    rows = np.asarray(
        [
            [1, 1, 2.0, 0.5, 0, 3, 0.1, 0, 0.01, 0, 4],
            [1, 1, 0, 0.5, 2, 5, 0, 10, 0.001, 1, 1],
            [1, 1, 1, 0, 0, 3, 0, 0, 0.01, 0, 0.25],
        ],
        np.float32,
    )
    out = agent.with_lane_settings(state, rows)
    np.testing.assert_array_equal(out.kl_weight, [[3, 7], [1, 1], [1, 1]])
    np.testing.assert_array_equal(out.kl_epsilon, rows[:, 2:4])
    np.testing.assert_array_equal(out.preact_weight, [0, 2, 0])
    np.testing.assert_array_equal(out.preact_limit, [3, 5, 3])
    np.testing.assert_allclose(out.smooth_weight, [0.1, 0, 0])
    np.testing.assert_array_equal(out.updates_per_step, [4, 1, 0.25])
    np.testing.assert_array_equal(out.policy_grad_clip, [0, 10, 0])
    np.testing.assert_array_equal(out.kl_dual_rate, rows[:, 8])
    np.testing.assert_array_equal(out.kl_normalize, [0, 1, 0])
    chex.assert_trees_all_equal(out.policy, state.policy)
    with pytest.raises(ValueError, match="learner_steps_per_env_step"):
        no_u = np.ones(agent.LANE_ROW, np.float32)
        no_u[-1] = 0
        agent.with_lane_settings(state, rows * no_u)


def test_policy_grad_clip_bounds_adams_first_moment_and_reports_the_unclipped_norm():
    """policy_grad_clip c: Adam's first moment after one update is (1 - b1) g min(1, c/|g|),
    so its norm is 0.1 min(|g|, c); the logged policy_grad_norm is |g| before the clip; the
    critic's Adam state does not change with c."""

    def one_update(clip):
        cfg = dataclasses.replace(CFG, scheduler="sac_u", policy_grad_clip=clip)
        parts, state = _filled_lane(cfg, _synthetic_env())
        return jax.jit(lambda s: agent.learner_update(parts, s))(state)

    (free, m_free), (tight, m_tight) = one_update(0.0), one_update(1e-3)
    first_moment = lambda s: optax.tree.norm(s.policy_opt[0].mu)
    norm = float(m_free["policy_grad_norm"])
    assert norm > 1e-2  # the clip below binds
    np.testing.assert_allclose(float(m_tight["policy_grad_norm"]), norm, rtol=1e-6)
    np.testing.assert_allclose(float(first_moment(free)), 0.1 * norm, rtol=1e-5)
    np.testing.assert_allclose(float(first_moment(tight)), 0.1 * 1e-3, rtol=1e-5)
    chex.assert_trees_all_equal(tight.critic_opt, free.critic_opt)


def test_policy_delay_keeps_policy_and_adam_state_until_its_step():
    """policy_delay_steps=2: updates 1-2 train the critic only; update 3 moves the policy, and
    its Adam state is then exactly that of a first Adam step (count 1)."""
    cfg = dataclasses.replace(CFG, scheduler="sac_u", policy_delay_steps=2)
    state, s1, s2, s3 = _three_updates(cfg)
    w = _first_weight
    for s in (s1, s2):
        np.testing.assert_array_equal(w(s.policy), w(state.policy))
        chex.assert_trees_all_equal(s.policy_opt, state.policy_opt)
    assert not np.array_equal(w(s1.critic), w(state.critic))  # the critic learns from update 1
    assert not np.array_equal(w(s3.policy), w(state.policy))
    counts = [x for x in jax.tree.leaves(s3.policy_opt) if x.dtype == jnp.int32]
    assert counts and all(int(x) == 1 for x in counts)  # Adam's count: one policy step so far


def test_trust_region_weights_fixed_or_adapted():
    """Fixed weights stay; with epsilons each weight moves by exactly one dual step per update."""
    env = _synthetic_env()
    base = dataclasses.replace(
        CFG, scheduler="sac_u", policy_kl_mean_weight=0.5, policy_kl_std_weight=2.0
    )
    adapted = dataclasses.replace(
        base, policy_kl_mean_epsilon=1e-9, policy_kl_std_epsilon=1e9, policy_kl_dual_rate=0.1
    )
    for cfg in (base, adapted):
        parts, state = _filled_lane(cfg, env)
        update = jax.jit(lambda s, parts=parts: agent.learner_update(parts, s))
        s1, m1 = update(state)
        s2, _ = update(s1)
        np.testing.assert_allclose(m1["kl_mean_weight"], 0.5)  # the weight the update used
        if cfg is base:
            np.testing.assert_allclose(s2.kl_weight, [0.5, 2.0])
        else:
            # update 1: the policy equals its target copy, KL = 0: both clip(0 / eps - 1) = -1;
            # update 2: the policy has moved, KL_mean >> 1e-9 (+1), KL_std << 1e9 (-1)
            np.testing.assert_allclose(
                s1.kl_weight, [0.5 * np.exp(-0.1), 2.0 * np.exp(-0.1)], rtol=1e-6
            )
            np.testing.assert_allclose(s2.kl_weight, [0.5, 2.0 * np.exp(-0.2)], rtol=1e-6)


def test_preact_guard_revives_dead_means_in_the_update():
    """Output biases of the means at 30 (tanh exactly 1): without the guard the update leaves
    them bitwise in place (zero gradient, zero Adam step); with it they move down."""
    env = _synthetic_env()
    moved = {}
    for weight in (0.0, 1.0):
        cfg = dataclasses.replace(CFG, scheduler="sac_u", policy_preact_weight=weight)
        parts, state = _filled_lane(cfg, env)
        assert float(state.preact_weight) == weight and float(state.preact_limit) == 3.0
        b = state.policy["heads"]["out"]["b"]  # [K, 2A]
        dead = b.at[:, : env.act_dim].set(30.0)
        out = {**state.policy["heads"]["out"], "b": dead}
        policy = {**state.policy, "heads": {**state.policy["heads"], "out": out}}
        s1, m1 = jax.jit(lambda s, parts=parts: agent.learner_update(parts, s))(
            state.replace(policy=policy)
        )
        assert float(m1["frac_tanh_dead"]) >= 0.5  # all means of every head, half the outputs
        moved[weight] = np.asarray(s1.policy["heads"]["out"]["b"][:, : env.act_dim]) - 30.0
    np.testing.assert_array_equal(moved[0.0], 0.0)
    assert np.all(moved[1.0] < 0)


def test_smoothness_weight_reaches_the_update_and_chatter_is_reported():
    """The per-lane smoothness weight sits in the state and > 0 changes the policy's update; the
    chatter diagnostic (mean |mu_{t+1} - mu_t| over the replayed segments, measured before the
    step) is the same for both weights."""
    env = _synthetic_env()
    out = {}
    for weight in (0.0, 10.0):
        cfg = dataclasses.replace(CFG, scheduler="sac_u", policy_smooth_weight=weight)
        parts, state = _filled_lane(cfg, env)
        assert float(state.smooth_weight) == weight
        s1, m1 = jax.jit(lambda s, parts=parts: agent.learner_update(parts, s))(state)
        out[weight] = (np.asarray(s1.policy["heads"]["out"]["w"]), float(m1["mean_action_change"]))
    assert out[0.0][1] == out[10.0][1] and 0.0 < out[0.0][1] < 2.0
    assert not np.array_equal(out[0.0][0], out[10.0][0])


@pytest.mark.parametrize(
    "field, value",
    [
        ("batch_size", 0),
        ("policy_kl_mean_weight", -1.0),
        ("policy_kl_std_epsilon", 0.0),
        ("scheduler", "sac_x"),
        ("discount", 1.0),
        ("target_update", "soft"),
        ("learner_steps_per_env_step", 0.0),
        ("retrace_lambda", 1.5),
        ("grad_clip_norm", -1.0),
        ("critic_torso", ()),
        ("policy_delay_steps", -1),
        ("policy_preact_limit", 0.0),
        ("policy_smooth_weight", -0.5),
    ],
)
def test_config_errors_name_field_and_value(field, value):
    with pytest.raises(ValueError, match=f"AgentConfig.{field}="):
        agent.AgentConfig(**{field: value}).validate()


def test_an_adapted_trust_region_needs_an_initial_weight():
    with pytest.raises(ValueError, match="AgentConfig.policy_kl_mean_weight=0.0.*epsilon is set"):
        agent.AgentConfig(policy_kl_mean_epsilon=0.1).validate()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"segment_length": 7}, "segment_length=7"),
        ({"min_replay_steps": 5}, "min_replay_steps=5"),
        ({"obs_scale": (1.0, 2.0)}, "obs_scale has length 2"),
        ({"scheduler": "fixed", "fixed_task": 2}, "fixed_task=2"),
    ],
)
def test_config_errors_that_need_the_env(env, kwargs, match):
    with pytest.raises(ValueError, match=match):
        agent.AgentConfig(**kwargs).validate_for_env(env)


def test_lanes_learn_from_their_own_reward_channel(env):
    """Task per lane: K = 1 intention, R = 2 env channels; lane e's rewards are channel
    reward_index[e] of the env (the other channel never reaches its replay)."""
    one = env._replace(num_tasks=1, num_rewards=len(TASKS))
    cfg = dataclasses.replace(CFG, scheduler="fixed", fixed_task=0)
    index = np.array([[1], [0]], np.int32)  # lane 0 learns swing_up, lane 1 hang_still
    state = agent.init(cfg, one, jax.random.split(jax.random.key(3), 2), index)
    chunk = agent.make_train_chunk(cfg, one, 30, name="test_agent_channels")
    state, m = jax.device_get(chunk(state, jax.random.key(4)))
    assert m["rewards"].shape == (2, 30, 1)
    for lane, channel in enumerate([1, 0]):
        expected = m["info"][f"reward/{TASKS[channel]}"][lane]  # [N]
        np.testing.assert_array_equal(m["rewards"][lane, :, 0], expected)
        assert not np.allclose(expected, m["info"][f"reward/{TASKS[1 - channel]}"][lane])
    np.testing.assert_array_equal(state.reward_index, index)
    stored = state.replay.data.rewards[0, 0, :, 0]  # lane 0, slot 0: steps 0..L-1
    np.testing.assert_array_equal(stored, m["rewards"][0, : stored.shape[0], 0])


@pytest.mark.parametrize(
    "index,match",
    [
        (np.array([[2], [0]]), r"values in \[0, 2\]: need \[0, 2\)"),
        (np.array([[0, 1], [0, 1]]), r"shape \(2, 2\): need \[E, K\] = \(2, 1\)"),
    ],
)
def test_reward_index_errors(env, index, match):
    one = env._replace(num_tasks=1, num_rewards=len(TASKS))
    cfg = dataclasses.replace(CFG, scheduler="fixed", fixed_task=0)
    with pytest.raises(ValueError, match=match):
        agent.init(cfg, one, jax.random.split(jax.random.key(3), 2), index)


def test_wall_clock_pacer():
    assert agent.WallClockPacer(0.02).wait(5) == 0.0  # off by default
    pacer = agent.WallClockPacer(0.02, enabled=True)
    t0 = time.monotonic()
    slept = pacer.wait(5)
    assert 0.05 < slept <= 0.1 and time.monotonic() - t0 >= 0.095


LEARN_EPISODES = 50
LEARN_CFG = agent.AgentConfig(
    policy_torso=(64, 64),
    policy_head=(32,),
    critic_torso=(64, 64),
    critic_head=(32,),
    learning_rate=1e-3,
    target_update_period=100,
    scheduler="fixed",
    fixed_task=1,
    replay_capacity=100_000,
    total_env_steps=LEARN_EPISODES * 100,
)


def _learning_curve(env, episodes, seed=0):
    state = agent.init(LEARN_CFG, env, jax.random.split(jax.random.key(seed), 1))
    chunk = agent.make_train_chunk(LEARN_CFG, env, 100, name="test_agent_learn")
    curve = []
    for i in range(episodes):
        state, m = chunk(state, jax.random.key(i + 1000 * seed))
        curve.append(float(np.mean(m["rewards"][0, :, 1])))
        assert np.all(np.asarray(m["intention"]) == 1)
    return np.array(curve)


LEARN_SEEDS = (0, 1, 2, 3, 4)


@pytest.mark.slow
def test_learns_swing_up_on_most_seeds_and_reproduces_bitwise(env):
    """Single task "swing_up", one lane, U = 1, 50 episodes of 100 steps, seeds 0-4 (~40 s each
    on CPU).

    Stated return: on at least 3 of the 5 seeds, the mean per-step swing-up reward over the last
    5 episodes is >= 0.75 (holding the pole upright is 1; the initial policy reaches < 0.2,
    spinning the pole about 0.4), and every seed starts below 0.3. The same seed reproduces the
    first 10 episodes of the curve bit for bit. Toy-size settings: 64-unit nets, Adam 1e-3 and
    target copies every 100 updates (the seed's 2e-4 / 1000 are meant for millions of steps).
    One seed is not a claim here: the critic's first layer split into obs and action parts
    (c75f7f8, the same function, float32 rounding apart) moved seed 0 from balancing (0.859 over
    the last 5) to the spinning plateau (0.449) for good, while seeds 1-4 stayed within 0.06 of
    their earlier values (session 36, CPU, seeds 1-4: parent 0.878, 0.739, 0.810, 0.859; after
    0.826, 0.759, 0.851, 0.870).
    """
    last5 = {}
    for seed in LEARN_SEEDS:
        curve = _learning_curve(env, LEARN_EPISODES, seed)
        assert curve[:3].mean() < 0.3, (seed, curve[:3])
        last5[seed] = float(curve[-5:].mean())
        if seed == 0:
            np.testing.assert_array_equal(_learning_curve(env, 10, seed), curve[:10])
    assert sum(v >= 0.75 for v in last5.values()) >= 3, last5


def test_fixed_update_loop_equals_the_dynamic_loop_bitwise():
    """U = 2 for every lane: the loop of static length behind one conditional (`_learn_fixed`,
    update_loop="fixed") gives every bit of the state and the same update counts as the
    floor(budget) loop. Learning starts at env step 20: chunk 1 (steps 1-30) runs 2 x 11
    updates, chunk 2 (31-60) 2 x 30."""
    env = _synthetic_env()
    cfg = dataclasses.replace(CFG, scheduler="sac_u", learner_steps_per_env_step=2.0)
    keys = jax.random.split(jax.random.key(3), 2)
    assert agent.fixed_update_count(cfg, [2.0, 2.0]) == 2
    out = {}
    for fixed in (None, 2):
        chunk = agent.make_train_chunk(cfg, env, 30, f"test_fixed_loop_{fixed}", False, fixed)
        state, counts = agent.init(cfg, env, keys), []
        for i in range(2):
            state, m = chunk(state, jax.random.key(60 + i))
            counts.append(int(m["learner"]["updates"][0]))
        out[fixed] = (jax.device_get(state), counts)
    assert out[None][1] == out[2][1] == [22, 60]
    for a, b in zip(jax.tree.leaves(out[None][0]), jax.tree.leaves(out[2][0]), strict=True):
        np.testing.assert_array_equal(a, b)


def test_fixed_update_count_only_for_one_integer_u():
    fixed = dataclasses.replace(CFG, update_loop="fixed")
    assert agent.fixed_update_count(fixed, [4.0, 4.0, 4.0]) == 4
    assert agent.fixed_update_count(fixed, [1.0]) == 1
    assert agent.fixed_update_count(fixed, [0.5, 0.5]) is None  # fractional: the budget loop
    assert agent.fixed_update_count(fixed, [2.5]) is None
    assert agent.fixed_update_count(fixed, [1.0, 2.0]) is None  # lanes differ: per-lane loop
    dynamic = dataclasses.replace(CFG, update_loop="dynamic")
    assert agent.fixed_update_count(dynamic, [4.0]) is None
    with pytest.raises(ValueError, match="update_loop.*allowed"):
        dataclasses.replace(CFG, update_loop="static").validate()
    with pytest.raises(ValueError, match="fixed_updates"):
        agent.make_train_chunk(CFG, _synthetic_env(), 10, "bad", True, 2)


@pytest.mark.parametrize("field, value", [("policy_grad_clip", 5.0), ("policy_kl_normalize", 1.0)])
def test_compiled_in_rows_need_their_code_compiled_in(field, value):
    """A lane row with policy_grad_clip (or policy_kl_normalize) > 0 under a config without it
    is refused (its code is compiled in only when the config's value is > 0), naming the field."""
    env = _synthetic_env()
    rows = np.stack(
        [agent.kl_init_row(dataclasses.replace(CFG, **{field: v})) for v in (0.0, value)]
    )
    with pytest.raises(ValueError, match=f"config.{field} is 0"):
        agent.init(CFG, env, jax.random.split(jax.random.key(0), 2), kl_init=rows)
    state = agent.init(
        dataclasses.replace(CFG, **{field: value}),
        env,
        jax.random.split(jax.random.key(0), 2),
        kl_init=rows,
    )
    lane_field = {"policy_grad_clip": "policy_grad_clip", "policy_kl_normalize": "kl_normalize"}
    np.testing.assert_array_equal(getattr(state, lane_field[field]), [0, value])


def test_policy_kl_normalize_divides_the_policy_gradient_by_one_plus_the_weights():
    """policy_kl_normalize 1 with fixed trust-region weights (2, 3): Adam's first moment after
    one update is (1 - b1) g / (1 + 2 + 3), the logged policy_grad_norm is |g| before the
    division; a lane at 0 in a program that compiles it in is bitwise the program without it."""
    weights = dict(policy_kl_mean_weight=2.0, policy_kl_std_weight=3.0)

    def one_update(normalize, compiled):
        cfg = dataclasses.replace(CFG, scheduler="sac_u", **weights)
        cfg_built = dataclasses.replace(cfg, policy_kl_normalize=compiled)
        parts, state = _filled_lane(cfg_built, _synthetic_env())
        state = state.replace(kl_normalize=jnp.float32(normalize))
        return jax.jit(lambda s: agent.learner_update(parts, s))(state)

    (plain, m_plain), (norm, m_norm) = one_update(0.0, 0.0), one_update(1.0, 1.0)
    first_moment = lambda s: optax.tree.norm(s.policy_opt[0].mu)
    g = float(m_plain["policy_grad_norm"])
    np.testing.assert_allclose(float(m_norm["policy_grad_norm"]), g, rtol=1e-6)
    np.testing.assert_allclose(float(first_moment(plain)), 0.1 * g, rtol=1e-5)
    np.testing.assert_allclose(float(first_moment(norm)), 0.1 * g / 6.0, rtol=1e-5)
    chex.assert_trees_all_equal(norm.critic_opt, plain.critic_opt)
    off, _ = one_update(0.0, 1.0)  # compiled in, this lane at 0: scale exactly 1
    chex.assert_trees_all_equal(off.policy_opt, plain.policy_opt)
    chex.assert_trees_all_equal(off.policy, plain.policy)


def test_policy_kl_normalize_must_be_0_or_1():
    with pytest.raises(ValueError, match="policy_kl_normalize=0.5.*0 or 1"):
        dataclasses.replace(CFG, policy_kl_normalize=0.5).validate()
