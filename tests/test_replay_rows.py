"""Checkpoints keep a run's replay slots as entries beside them (`checkpoint.ReplayRows`): a
save writes the slots written since the last one, and a restore rebuilds the buffer exactly."""

import json
import re
import shutil

import jax
import numpy as np
import pytest

from hebijax.checkpoint import Checkpointer

LANES, SLOTS = 2, 5  # a ring of 5 slots per lane (S = 4 committed + the one being filled)


def fresh_state():
    """A run-shaped state: replay leaves [E, S+1, ...] beside positions [E], and a parameter."""
    return {
        "policy": {"w": np.zeros(3, np.float32)},
        "replay": {
            "committed": np.zeros(LANES, np.int32),
            "data": {
                "obs": np.zeros((LANES, SLOTS, 3, 2), np.float32),
                "truncated": np.zeros((LANES, SLOTS, 2), bool),
            },
            "pos": np.zeros(LANES, np.int32),
            "t": np.zeros(LANES, np.int32),
        },
    }


def advance(state, segments: int, rng):
    """`segments` new committed segments (random values) in every lane, as a chunk adds them."""
    r = jax.tree.map(np.copy, state["replay"])
    for _ in range(segments):
        p = int(r["pos"][0])
        r["data"]["obs"][:, p] = rng.standard_normal((LANES, 3, 2))
        r["data"]["truncated"][:, p] = rng.random((LANES, 2)) < 0.5
        r["pos"] = (r["pos"] + 1) % SLOTS
        r["committed"] = r["committed"] + 1
    policy = {"w": state["policy"]["w"] + 1}
    return {"policy": policy, "replay": r}


def save_chunks(ckpt, state, steps, rng, segments: int = 1):
    """Save `state` advanced by `segments` per step at each of `steps`; the last state."""
    for step in steps:
        state = advance(state, segments, rng)
        ckpt.save(step, state, {"chunk": step})
    return state


def assert_same(a, b):
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b), strict=True):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))


def entry(tmp_path, step):
    return json.loads((tmp_path / "ckpt" / "replay" / str(step) / "meta.json").read_text())


def test_every_kept_step_restores_exactly_through_a_wrapped_ring(tmp_path):
    rng, state, saved = np.random.default_rng(0), fresh_state(), {}
    ckpt = Checkpointer(tmp_path / "ckpt", keep=10)
    for step, segments in enumerate([3, 3, 1, 2, 2, 1], start=1):  # 12 segments > 5 slots
        state = advance(state, segments, rng)
        ckpt.save(step, state, {"chunk": step})
        saved[step] = state
    ckpt.close()
    # a base first, then deltas of the new slots plus `pos`'s, until the chain has written
    # as many slots as the ring holds (committed 9 - 3 >= 5 at step 4): a base again
    kinds = [entry(tmp_path, s)["kind"] for s in range(1, 7)]
    assert kinds == ["base", "delta", "delta", "base", "delta", "delta"]
    rows = np.load(tmp_path / "ckpt" / "replay" / "2" / "slots.npy")
    np.testing.assert_array_equal(rows, [3, 4, 0, 1])  # 3 new after pos 3, across the wrap
    rows = np.load(tmp_path / "ckpt" / "replay" / "5" / "slots.npy")
    np.testing.assert_array_equal(rows, [4, 0, 1])
    abstract = jax.eval_shape(fresh_state)
    reader = Checkpointer(tmp_path / "ckpt", keep=10, read_only=True)
    for step, want in saved.items():
        got, host = reader.restore(abstract, step)
        assert_same(got, want)
        assert host == {"chunk": step}
    reader.close()


def test_the_replay_leaves_the_orbax_item_and_a_delta_holds_only_new_slots(tmp_path):
    rng, state = np.random.default_rng(1), fresh_state()
    ckpt = Checkpointer(tmp_path / "ckpt", keep=3)
    state = save_chunks(ckpt, state, (1, 2), rng)
    assert not any(k.startswith("replay.data.") for k in ckpt.saved_items(2))
    assert {"replay.pos", "replay.committed", "replay.t", "policy.w"} <= ckpt.saved_items(2)
    obs = np.load(tmp_path / "ckpt" / "replay" / "2" / "replay.data.obs.npy")
    assert obs.shape == (LANES, 2, 3, 2)  # the new slot and the one being filled, both lanes
    ckpt.close()


def test_resume_after_a_crash_between_an_entry_and_its_checkpoint(tmp_path):
    """Entries after the last checkpoint (written, then the process died before orbax saved)
    are not read, and the resumed run's next save replaces them."""
    rng, state = np.random.default_rng(2), fresh_state()
    ckpt = Checkpointer(tmp_path / "ckpt", keep=3)
    state = save_chunks(ckpt, state, (1, 2), rng, segments=2)
    at_2 = state
    lost = advance(state, 1, rng)  # chunk 3's entry is written, its checkpoint is not
    ckpt._rows.write(3, _replay_items(lost), *_positions(lost), 2)
    ckpt._rows.write(4, _replay_items(lost), *_positions(lost), 3)
    ckpt.close()
    resumed = Checkpointer(tmp_path / "ckpt", keep=3)
    state, host = resumed.restore(jax.eval_shape(fresh_state))
    assert host == {"chunk": 2}
    assert_same(state, at_2)
    state = advance(state, 2, rng)  # another chunk than the lost one
    resumed.save(3, state, {"chunk": 3})
    assert entry(tmp_path, 3)["kind"] == "delta" and entry(tmp_path, 3)["committed"] == [6, 6]
    assert not (tmp_path / "ckpt" / "replay" / "4").exists()  # the stale entry is gone
    resumed.close()
    got, _ = Checkpointer(tmp_path / "ckpt", keep=3, read_only=True).restore(
        jax.eval_shape(fresh_state)
    )
    assert_same(got, state)


def _replay_items(state):
    return {f"replay.data.{k}": v for k, v in state["replay"]["data"].items()}


def _positions(state):
    return state["replay"]["pos"], state["replay"]["committed"]


def test_a_grown_replay_and_unequal_lanes_write_a_base(tmp_path):
    rng, state = np.random.default_rng(3), fresh_state()
    ckpt = Checkpointer(tmp_path / "ckpt", keep=5)
    state = advance(state, 2, rng)
    ckpt.save(1, state, {"chunk": 1})
    grown = _grown(state)
    ckpt.save(2, grown, {"chunk": 2})
    assert entry(tmp_path, 2)["kind"] == "base" and entry(tmp_path, 2)["slots"] == SLOTS + 1
    skewed = advance(state, 1, rng)
    skewed["replay"]["pos"] = np.array([3, 2], np.int32)
    ckpt.save(3, skewed, {"chunk": 3})
    assert entry(tmp_path, 3)["kind"] == "base"
    got, _ = ckpt.restore(jax.eval_shape(lambda: skewed), 3)
    assert_same(got, skewed)
    ckpt.close()


def test_a_missing_or_unjoined_entry_is_refused_by_name(tmp_path):
    rng, state = np.random.default_rng(4), fresh_state()
    ckpt = Checkpointer(tmp_path / "ckpt", keep=5)
    state = save_chunks(ckpt, state, (1, 2, 3), rng)
    abstract = jax.eval_shape(fresh_state)
    shutil.rmtree(tmp_path / "ckpt" / "replay" / "2")
    with pytest.raises(ValueError, match="replay entries 1 and 3 .* do not join"):
        ckpt.restore(abstract, 3)
    shutil.rmtree(tmp_path / "ckpt" / "replay" / "3")
    with pytest.raises(ValueError, match=re.escape("has no entry 3 (entries: [1])")):
        ckpt.restore(abstract, 3)
    ckpt.close()


def test_a_checkpoint_with_the_replay_inside_restores(tmp_path):
    """As written before session 24, and still on several processes (replay_rows off)."""
    state = advance(fresh_state(), 3, np.random.default_rng(5))
    writer = Checkpointer(tmp_path / "ckpt", keep=1, replay_rows=False)
    writer.save(1, state, {"chunk": 1})
    writer.close()
    assert "replay.data.obs" in Checkpointer(tmp_path / "ckpt", keep=1).saved_items(1)
    assert not (tmp_path / "ckpt" / "replay").exists()
    got, _ = Checkpointer(tmp_path / "ckpt", keep=1).restore(jax.eval_shape(fresh_state))
    assert_same(got, state)


def test_a_step_saved_again_is_left_as_it_was(tmp_path):
    """orbax does not overwrite a saved step; its replay entry is not rewritten either."""
    rng = np.random.default_rng(6)
    first = advance(fresh_state(), 2, rng)
    ckpt = Checkpointer(tmp_path / "ckpt", keep=3)
    assert ckpt.save(1, first, {"chunk": 1})
    assert not ckpt.save(1, advance(first, 1, rng), {"chunk": 1})
    got, _ = ckpt.restore(jax.eval_shape(fresh_state), 1)
    assert_same(got, first)
    ckpt.close()


def _grown(state):
    """`state` with one more slot per lane (a budget extended)."""
    grown = jax.tree.map(np.copy, state)
    for k in ("obs", "truncated"):
        x = grown["replay"]["data"][k]
        grown["replay"]["data"][k] = np.concatenate([x, np.zeros_like(x[:, :1])], axis=1)
    return grown


def test_entries_that_no_kept_checkpoint_reads_are_removed(tmp_path):
    """After a budget extension the old chain goes once orbax has deleted its checkpoints."""
    rng, state = np.random.default_rng(7), fresh_state()
    ckpt = Checkpointer(tmp_path / "ckpt", keep=2)
    state = save_chunks(ckpt, state, (1, 2), rng)
    grown = _grown(state)
    ckpt.save(3, grown, {"chunk": 3})  # a base of the grown ring; checkpoint 2 still reads 1-2
    assert entry(tmp_path, 3)["kind"] == "base"
    assert ckpt._rows.steps() == [1, 2, 3]
    (tmp_path / "ckpt" / "replay" / "2.removed.tmp").mkdir()  # a removal a crash cut short
    ckpt.save(4, grown, {"chunk": 4})  # kept: 3 and 4, whose chain starts at base 3
    assert ckpt._rows.steps() == [3, 4]
    assert not (tmp_path / "ckpt" / "replay" / "2.removed.tmp").exists()
    for step in (3, 4):
        got, host = ckpt.restore(jax.eval_shape(lambda: grown), step)
        assert_same(got, grown)
        assert host == {"chunk": step}
    ckpt.close()


def test_a_period_kept_checkpoint_keeps_its_chain_after_the_ring_wraps(tmp_path):
    rng, state, saved = np.random.default_rng(8), fresh_state(), {}
    ckpt = Checkpointer(tmp_path / "ckpt", keep=1, keep_period=4)
    for step in range(1, 8):  # 2 segments a step: bases at steps 1, 4 and 7 (committed 2, 8, 14)
        state = advance(state, 2, rng)
        ckpt.save(step, state, {"chunk": step})
        saved[step] = state
    assert [entry(tmp_path, s)["kind"] for s in (4, 7)] == ["base", "base"]
    assert ckpt.all_steps() == [4, 7] and ckpt._rows.steps() == [4, 7]
    for step in (4, 7):
        got, _ = ckpt.restore(jax.eval_shape(fresh_state), step)
        assert_same(got, saved[step])
    ckpt.close()


def test_a_read_only_checkpointer_removes_nothing(tmp_path):
    rng, state = np.random.default_rng(9), fresh_state()
    ckpt = Checkpointer(tmp_path / "ckpt", keep=5)
    state = save_chunks(ckpt, state, (1, 2), rng)
    ckpt.close()
    reader = Checkpointer(tmp_path / "ckpt", keep=1, read_only=True)
    assert reader._rows.prune([2]) == [] and reader._rows.steps() == [1, 2]
    reader.close()


def test_one_field_restores_without_reading_the_replay(tmp_path, monkeypatch):
    state = advance(fresh_state(), 2, np.random.default_rng(10))
    ckpt = Checkpointer(tmp_path / "ckpt", keep=1)
    ckpt.save(1, state, {"chunk": 1})
    abstract = jax.eval_shape(fresh_state)

    def refuse(*args, **kwargs):
        raise AssertionError("the replay entries were read")

    monkeypatch.setattr(type(ckpt._rows), "read", refuse)
    policy, host = ckpt.restore_field(abstract, "policy")
    np.testing.assert_array_equal(policy["w"], state["policy"]["w"])
    assert host == {"chunk": 1}
    with pytest.raises(ValueError, match="the state has no field 'critic'"):
        ckpt.restore_field(abstract, "critic")
    grown = jax.eval_shape(
        lambda: {
            **fresh_state(),
            "policy": {"w": np.zeros(3, np.float32), "b": np.zeros(1, np.float32)},
        }
    )
    with pytest.raises(ValueError, match=re.escape("lacks leaves ['policy.b'] of 'policy'")):
        ckpt.restore_field(grown, "policy")
    ckpt.close()
