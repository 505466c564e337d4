"""benchmarks/kl_spikes.py: spikes, the freeze after them and the frozen share, by hand."""

import gzip
import importlib.util
import json
import pathlib

import numpy as np

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "kl_spikes.py"
_SPEC = importlib.util.spec_from_file_location("kl_spikes", _PATH)
spikes = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(spikes)

# 12 chunks of one lane: a spike in chunk 5 (two chunks above 1e3: one event); returns are the
# two sequences' sum
GRAD = [2, 2, 2, 2, 5e3, 1e5, 2, 2, 2, 2, 2, 2]
KL = [1, 1, 1, 1, 2, 0.5, 1e-5, 1e-3, 0.05, 0.5, 1, 1]
RET = [10, 20, 30, 40, 50, 0, 1, 2, 3, 4, 5, 60]


def _rows():
    keys = ("policy_grad_norm", "kl_mean_to_target", "kl_mean_weight")
    return [
        {f"lane0/learner/{k}": v for k, v in zip(keys, (g, kl, 7.0), strict=True)}
        | {"lane0/return_seq0/walk": r / 2, "lane0/return_seq1/walk": r / 2}
        for g, kl, r in zip(GRAD, KL, RET, strict=True)
    ]


def test_spikes_by_hand():
    s = spikes.lane_series(_rows(), "lane0")
    np.testing.assert_allclose(s["ret"], RET)
    (event,) = spikes.spikes(s, 1e3, 0.1)
    # the event is chunk 5 (1-based); chunk 6's KL (0.5) is already >= 0.1: 0 frozen chunks
    assert event["chunk"] == 5 and event["grad"] == 5e3 and event["weight"] == 7.0
    assert event["frozen_chunks"] == 0
    np.testing.assert_allclose(event["before"], np.mean([10, 20, 30, 40]))
    np.testing.assert_allclose(event["after"], np.mean([0, 1, 2, 3, 4]))


def test_freeze_counts_chunks_below_the_kl_until_it_is_back(tmp_path, capsys):
    rows = _rows()
    for r, kl in zip(rows, [1, 1, 1, 1, 2, 1e-5, 1e-3, 0.05, 0.02, 0.5, 1, 1], strict=True):
        r["lane0/learner/kl_mean_to_target"] = kl
    s = spikes.lane_series(rows, "lane0")
    (event,) = spikes.spikes(s, 1e3, 0.1)
    assert event["frozen_chunks"] == 4  # chunks 6-9 below 0.1, chunk 10 back at 0.5
    path = tmp_path / "metrics.jsonl.gz"
    with gzip.open(path, "wt") as f:
        f.writelines(json.dumps(r) + "\n" for r in rows)
    spikes.main([str(path)])
    out = capsys.readouterr().out
    assert "| lane0 | 5 | 5e+03 | 7 | 4 | 25.0 | 2.0 |" in out
    # from chunk 6 on: chunks 6-9 of 7 (6..12) below 0.1
    assert "4 of 7 (57.1%)" in out


def test_frozen_updates_by_hand():
    _path = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "kl_spike_replay.py"
    spec = importlib.util.spec_from_file_location("kl_spike_replay", _path)
    replay = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(replay)
    # below 0.1 at updates 3-5 (1-based) and 7-8: the longest run starts at 3, 3 long
    kl = np.array([1, 0.5, 0.01, 1e-4, 0.09, 0.2, 0.01, 0.02, 1])
    assert replay.frozen_updates(kl, 0.1) == (3, 3)
    assert replay.frozen_updates(np.array([1, 0.5]), 0.1) == (0, 0)
    assert replay.frozen_updates(np.array([1, 0.05, 0.2, 0.05, 0.01]), 0.1) == (4, 2)  # to the end
