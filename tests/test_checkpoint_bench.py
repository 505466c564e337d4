"""benchmarks/checkpoint_save.py: its three cases of a tiny run's state, checked on disk."""

import importlib.util
import pathlib
import sys

import jax
import numpy as np
import pytest

_DIR = pathlib.Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(_DIR))  # its `import common`
_SPEC = importlib.util.spec_from_file_location("checkpoint_bench", _DIR / "checkpoint_save.py")
bench = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(bench)


def test_cases_change_only_the_replay_and_the_saves_write_what_they_say(tmp_path):
    exp = bench.common.build_experiment("experiments/tiny.py", {}, [])
    state = exp.init_state()
    by_name = {name: (tree, mode) for name, tree, mode in bench.cases(state)}
    noisy, _ = by_name["first save (base), replay obs noise"]
    without, _ = by_name["without the replay"]
    obs = np.asarray(noisy.replay.data.obs)
    assert obs.shape == state.replay.data.obs.shape and obs.dtype == state.replay.data.obs.dtype
    assert np.all(np.asarray(state.replay.data.obs) == 0) and 0 < obs.min() and obs.max() < 1
    assert jax.tree.leaves(without.replay) == []
    n_replay = len(jax.tree.leaves(state.replay))
    assert len(jax.tree.leaves(without)) == len(jax.tree.leaves(state)) - n_replay
    slots = state.replay.data.log_b.shape[1]
    moved = bench.advanced(state, 3)
    np.testing.assert_array_equal(moved.replay.pos, (state.replay.pos + 3) % slots)

    # a replay entry's bytes (plain .npy, exact; orbax's OCDBT files vary by tens of KB): an
    # empty base holds no slot, a noisy base every slot, a delta of 2 segments 3 slots
    slot_bytes = obs[0, 0].nbytes  # one slot's observations, one lane

    def entry(tree, mode):
        seconds, orbax_gb, entry_gb = bench.time_saves(tree, tmp_path / "ckpt", 2, "zstd", mode, 2)
        assert seconds > 0 and orbax_gb > 0 and not (tmp_path / "ckpt").exists()
        return entry_gb * 1e9

    lanes = obs.shape[0]
    assert entry(state, "first") < slot_bytes  # headers and an empty slot list
    assert entry(noisy, "first") > obs.nbytes
    assert 3 * lanes * slot_bytes < entry(noisy, "delta") < 4 * lanes * slot_bytes + 4096
    assert entry(noisy, "inside") == 0


def test_bad_save_count_is_refused(capsys):
    with pytest.raises(SystemExit) as err:
        bench.parse(["--saves=0"])
    assert err.value.code == 2
    assert "--saves=0: must be >= 1" in capsys.readouterr().err


def test_unknown_compression_is_refused_by_name(capsys):
    with pytest.raises(SystemExit) as err:
        bench.parse(["--compression=zstd,lz4"])
    assert err.value.code == 2
    assert "--compression='lz4': allowed ('zstd', 'none')" in capsys.readouterr().err
