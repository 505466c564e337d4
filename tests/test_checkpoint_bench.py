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


def test_cases_change_only_the_replay(tmp_path):
    exp = bench.common.build_experiment("experiments/tiny.py", {}, [])
    state = exp.init_state()
    (_, whole), (_, noisy), (_, without) = bench.cases(state)
    obs = np.asarray(noisy.replay.data.obs)
    assert obs.shape == state.replay.data.obs.shape and obs.dtype == state.replay.data.obs.dtype
    assert np.all(np.asarray(whole.replay.data.obs) == 0) and 0 < obs.min() and obs.max() < 1
    assert jax.tree.leaves(without.replay) == []
    n_replay = len(jax.tree.leaves(state.replay))
    assert len(jax.tree.leaves(without)) == len(jax.tree.leaves(state)) - n_replay
    # the timing saves really write (zstd shrinks the empty replay, none does not), and leave
    # nothing behind
    seconds, zstd_gb = bench.time_saves(whole, tmp_path / "ckpt", saves=2, compression="zstd")
    _, none_gb = bench.time_saves(whole, tmp_path / "ckpt", saves=1, compression="none")
    assert seconds > 0 and zstd_gb < none_gb
    assert not (tmp_path / "ckpt").exists()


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
