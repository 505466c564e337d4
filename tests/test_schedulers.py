"""Schedulers: history indexing, returns-to-go, SAC-U uniformity, SAC-Q learning, round trips."""

import jax
import jax.numpy as jnp
import numpy as np
import orbax.checkpoint as ocp
import pytest

from hebijax.sacx.schedulers import (
    history_index,
    make_scheduler,
    num_histories,
    returns_to_go,
)


def _draws(sched, state, history, h, n=10_000):
    keys = jax.random.split(jax.random.key(1), n)
    return np.asarray(jax.jit(jax.vmap(lambda k: sched.sample(state, k, history, h)))(keys))


def test_num_histories_and_index_hand():
    # K = 3, H = 3: 1 + 3 + 9 = 13 rows
    assert num_histories(3, 3) == 13
    hist = jnp.array([2, 1, 0])
    assert int(history_index(hist, 0, 3)) == 0  # empty prefix
    assert int(history_index(hist, 1, 3)) == 1 + 2  # offset 1, code 2
    assert int(history_index(hist, 2, 3)) == 4 + 7  # offset 1 + 3, code 2 * 3 + 1


def test_returns_to_go_hand():
    # gamma 0.5, xi 1 -> gamma^xi = 0.5, seq returns [1, 2]
    # relative: R0 = 1 + 0.5 * 2 = 2, R1 = 2;  absolute: R0 = 1 + 0.5 * 2 = 2, R1 = 0.5 * 2 = 1
    seq = jnp.array([1.0, 2.0])
    np.testing.assert_allclose(returns_to_go(seq, 0.5, 1, "relative"), [2.0, 2.0])
    np.testing.assert_allclose(returns_to_go(seq, 0.5, 1, "absolute"), [2.0, 1.0])


def test_fixed_always_returns_its_task():
    s = make_scheduler("fixed", 4, 2, 400, fixed_task=3)
    assert set(_draws(s, s.init(), jnp.zeros(2, jnp.int32), 0, n=100)) == {3}


def test_sac_u_uniform_over_10000_draws():
    s = make_scheduler("sac_u", 4, 2, 400)
    counts = np.bincount(_draws(s, s.init(), jnp.zeros(2, jnp.int32), 1), minlength=4)
    # binomial sd sqrt(10000 * 0.25 * 0.75) = 43.3; allow 4 sd
    assert np.all(np.abs(counts - 2500) < 4 * 43.3), counts


def test_sac_q_update_hand_and_probability_rises():
    s = make_scheduler("sac_q", 4, 2, 50, discount=0.99, eta=0.1, beta=0.1)
    st = s.init()
    hist, seq = jnp.array([2, 0]), jnp.array([10.0, 5.0])
    st1 = jax.jit(s.update)(st, hist, seq)
    # R0 = 10 + 0.99^50 * 5 = 10 + 0.605006 * 5 = 13.02503; normalised by 1/(1-0.99) = 100
    # Q[row 0, 2] = 0 + 0.1 * 0.1302503 = 0.01302503; Q[row 1 + 2 = 3, 0] = 0.1 * 0.05 = 0.005
    np.testing.assert_allclose(st1.q_table[0, 2], 0.01302503, rtol=1e-5)
    np.testing.assert_allclose(st1.q_table[3, 0], 0.005, rtol=1e-5)
    assert int(st1.counts.sum()) == 2
    for _ in range(9):
        st1 = s.update(st1, hist, seq)
    # after 10 EMA steps Q = (1 - 0.9^10) * 0.1302503 = 0.0848; p(2) = e^0.848 / (3 + e^0.848)
    q = (1 - 0.9**10) * 0.1302503
    p2 = np.exp(q / 0.1) / (3 + np.exp(q / 0.1))
    freq = np.mean(_draws(s, st1, hist, 0) == 2)
    assert p2 > 0.4 and abs(freq - p2) < 4 * np.sqrt(p2 * (1 - p2) / 10_000), (freq, p2)
    # the untouched prefix (history (1,)) stays uniform
    freq_other = np.bincount(_draws(s, st1, jnp.array([1, 0]), 1), minlength=4) / 10_000
    assert np.all(np.abs(freq_other - 0.25) < 0.02)


def test_sac_u_update_counts_only():
    s = make_scheduler("sac_u", 3, 2, 10)
    st = s.update(s.init(), jnp.array([1, 2]), jnp.array([5.0, 5.0]))
    np.testing.assert_array_equal(st.q_table, 0.0)
    assert int(st.counts[0, 1]) == 1 and int(st.counts[1 + 1, 2]) == 1


def test_state_round_trips_through_orbax(tmp_path):
    s = make_scheduler("sac_q", 3, 2, 10)
    st = s.update(s.init(), jnp.array([1, 2]), jnp.array([5.0, 1.0]))
    ckpt = ocp.StandardCheckpointer()
    ckpt.save(tmp_path / "sched", st)
    ckpt.wait_until_finished()
    back = ckpt.restore(tmp_path / "sched", st)
    for a, b in zip(jax.tree.leaves(st), jax.tree.leaves(back), strict=True):
        np.testing.assert_array_equal(a, b)
    assert type(back) is type(st)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"name": "sac_z"}, "scheduler='sac_z'"),
        ({"name": "fixed", "fixed_task": 5}, "fixed_task=5"),
        ({"name": "sac_q", "eta": 0.0}, "sacq_eta=0.0"),
        ({"name": "sac_q", "beta": 1.5}, "sacq_beta=1.5"),
        ({"name": "sac_q", "discounting": "none"}, "sacq_discounting='none'"),
    ],
)
def test_bad_arguments_name_the_field(kwargs, match):
    name = kwargs.pop("name")
    with pytest.raises(ValueError, match=match):
        make_scheduler(name, 4, 2, 400, **kwargs)
