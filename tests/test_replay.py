"""Replay ring buffer: segment layout, wrap-around, episode boundaries, lanes, 16-bit storage."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from hebijax import replay as rb

L, O, A, K = 2, 2, 1, 3  # noqa: E741 (shape letters)


def _fill(state, steps, episode_steps, lane=0):
    """Add `steps` transitions; obs encodes (lane, episode, t) as 1000 lane + 100 episode + t."""
    add = jax.jit(rb.add)
    for n in range(steps):
        ep, t = divmod(n, episode_steps)
        code = 1000.0 * lane + 100.0 * ep + t
        obs, nxt = jnp.array([code, -code]), jnp.array([code + 1, -code - 1])
        state = add(
            state,
            obs,
            jnp.array([code / 10]),
            jnp.array(-code),
            jnp.array(t % K),
            jnp.full((K,), code),
            nxt,
            jnp.array(t == episode_steps - 1),
        )
    return state


def test_num_segments():
    assert rb.num_segments(4_000_000, 1000, 10) == 100  # min(4e6, 1000) // 10
    assert rb.num_segments(4_000_000, None, 10) == 400_000
    assert rb.num_segments(35, 1000, 10) == 3
    with pytest.raises(ValueError, match="segment_length=10"):
        rb.num_segments(5, None, 10)


def test_segment_layout_and_continuity():
    st = _fill(rb.init(4, L, O, A, K), 4, 4)
    assert int(st.committed) == 2 and int(rb.size(st)) == 2 and int(st.t) == 0
    # slot 0 holds steps 0, 1 and the observation after step 1
    np.testing.assert_array_equal(st.data.obs[0, :, 0], [0.0, 1.0, 2.0])
    np.testing.assert_array_equal(st.data.obs[1, :, 0], [2.0, 3.0, 4.0])
    np.testing.assert_allclose(st.data.action[1, :, 0], [0.2, 0.3])
    np.testing.assert_array_equal(st.data.log_b[1], [-2.0, -3.0])
    np.testing.assert_array_equal(st.data.rewards[1, 1], [3.0] * K)
    np.testing.assert_array_equal(st.data.truncated[1], [False, True])


def test_wrap_around_keeps_the_newest_segments():
    st = _fill(rb.init(3, L, O, A, K), 10, 100)  # 5 segments into 3 slots (+1 being filled)
    assert int(st.committed) == 5 and int(rb.size(st)) == 3
    seg = rb.sample(st, jax.random.key(0), 500)
    starts = set(np.asarray(seg.obs[:, 0, 0]).tolist())
    assert starts == {4.0, 6.0, 8.0}  # segments starting at t = 0 and 2 were overwritten


def test_sample_only_committed_segments():
    st = _fill(rb.init(5, L, O, A, K), 3, 100)  # one committed, one half-written
    seg = rb.sample(st, jax.random.key(1), 64)
    np.testing.assert_array_equal(seg.obs[:, :, 0], np.tile([0.0, 1.0, 2.0], (64, 1)))
    assert seg.obs.dtype == jnp.float32


def test_segments_never_cross_episode_ends():
    # episodes of 5 steps with L = 2: steps (0,1), (2,3) commit, step 4 (end) is dropped
    st = _fill(rb.init(10, L, O, A, K), 15, 5)
    assert int(st.committed) == 6
    codes = np.asarray(st.data.obs[:6, :, 0])
    episodes = codes // 100
    assert np.all(episodes[:, :L] == episodes[:, :1])  # all steps of a segment in one episode
    np.testing.assert_array_equal(codes[:, 0] % 100, [0, 2, 0, 2, 0, 2])
    np.testing.assert_array_equal(codes[2], [100.0, 101.0, 102.0])


def test_lanes_are_isolated_under_vmap():
    steps = 7
    lanes = jax.vmap(lambda _: rb.init(3, L, O, A, K))(jnp.arange(2))
    add = jax.jit(jax.vmap(rb.add))
    for n in range(steps):
        code = jnp.array([n, 1000.0 + 10 * n])  # lane 1 sees different data
        obs = jnp.stack([code, -code], axis=-1)
        lanes = add(
            lanes,
            obs,
            code[:, None] / 10,
            -code,
            jnp.zeros(2, jnp.int32),
            jnp.tile(code[:, None], (1, K)),
            obs + 1,
            jnp.zeros(2, bool),
        )
    single = rb.init(3, L, O, A, K)
    for n in range(steps):
        code = jnp.array(float(n))
        obs = jnp.stack([code, -code])
        single = rb.add(
            single,
            obs,
            code[None] / 10,
            -code,
            jnp.array(0),
            jnp.full((K,), code),
            obs + 1,
            jnp.array(False),
        )
    lane0 = jax.tree.map(lambda x: x[0], lanes)
    for a, b in zip(jax.tree.leaves(lane0), jax.tree.leaves(single), strict=True):
        np.testing.assert_array_equal(a, b)
    assert float(lanes.data.obs[1, 0, 0, 0]) == 1000.0


def test_float16_observations():
    st = rb.init(3, L, O, A, K, obs_dtype="float16")
    assert st.data.obs.dtype == jnp.float16
    add = jax.jit(rb.add)
    for t in range(2):
        temp = jnp.array([87.3 + t, 0.0123])  # a winding temperature (degC) and an angle
        st = add(
            st,
            temp,
            jnp.zeros(A),
            jnp.array(0.0),
            jnp.array(0),
            jnp.zeros(K),
            temp + 1,
            jnp.array(False),
        )
    seg = rb.sample(st, jax.random.key(0), 1)
    assert seg.obs.dtype == jnp.float32
    np.testing.assert_allclose(seg.obs[0, 0], [87.3, 0.0123], rtol=1e-3)


def test_bad_obs_dtype():
    with pytest.raises(ValueError, match="obs_dtype='int8'"):
        rb.init(3, L, O, A, K, obs_dtype="int8")


@pytest.mark.parametrize("steps", [4, 11])  # not wrapped (2 segments of 3); wrapped (5 into 3)
def test_grow_keeps_the_newest_segments_where_sample_finds_them(steps):
    # 3 committed slots + 1 being filled; 11 steps leave step 10 half-written in slot pos = 1
    st = _fill(rb.init(3, L, O, A, K), steps, 100)
    big = rb.grow(st, 6)
    assert rb.capacity_segments(big) == 6 and int(big.pos) == 3 and int(big.t) == int(st.t)
    assert int(big.committed) == min(int(st.committed), 3)  # the segments it holds
    key = jax.random.key(4)
    for a, b in zip(
        jax.tree.leaves(rb.sample(st, key, 64)),
        jax.tree.leaves(rb.sample(big, key, 64)),
        strict=True,
    ):
        np.testing.assert_array_equal(a, b)  # the same segments from the same key
    if steps == 11:
        # newest three segments start at steps 8, 6, 4, now slots 2, 1, 0; slot 3 holds the
        # half-written step 10; slots 4-6 are empty
        np.testing.assert_array_equal(big.data.obs[:4, 0, 0], [4.0, 6.0, 8.0, 10.0])
        np.testing.assert_array_equal(big.data.obs[4:], 0.0)
    # writing on continues in slot 3 (steps 10, 11) and then into the new slots 4, 5, ...
    more = _fill(big, 4, 100)
    assert int(more.committed) == int(big.committed) + 2
    assert int(rb.size(more)) == int(big.committed) + 2  # the new slots count from now on
    with pytest.raises(ValueError, match="holds 3 already"):
        rb.grow(st, 2)
