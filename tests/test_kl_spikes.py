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


def _arm_rows(grads, kls, rets):
    """Rows of len(grads) lanes x 12 chunks (episodes 1..12): lane i's grad norm, KL and
    first-sequence return per chunk (the second sequence's return is 0)."""
    rows = []
    for c in range(12):
        row = {"chunk": c + 1, "episodes": c + 1}
        for i, (g, kl, r) in enumerate(zip(grads, kls, rets, strict=True)):
            row |= {f"lane{i}/learner/policy_grad_norm": g[c],
                    f"lane{i}/learner/kl_mean_to_target": kl[c],
                    f"lane{i}/learner/kl_mean_weight": 1.0,
                    f"lane{i}/return_seq0/walk": r[c],
                    f"lane{i}/return_seq1/walk": 0.0}  # fmt: skip
        rows.append(row)
    return rows


def test_arm_summary_scores_each_arm_against_the_first_by_hand():
    quiet, spiky = [2.0] * 12, [2.0] * 10 + [5e3, 2.0]  # spiky: a spike in chunk 11
    ok, frozen3 = [1.0] * 12, [1.0] * 6 + [0.01] * 3 + [1.0] * 3  # chunks 7-9 below 0.1
    r10, r8 = [10.0] * 12, [8.0] * 12
    # 3 arms x 2 lanes: base (both spiky, one frozen 3 chunks), a (one spiky, none frozen,
    # returns 10 and 8: mean 9 = 0.9x base's 10), b (no spikes, returns 8: 0.8x)
    grads = [spiky, spiky, quiet, spiky, quiet, quiet]
    kls = [frozen3, ok, ok, ok, frozen3, frozen3]
    rets = [r10, r10, r10, r8, r8, r8]
    out = spikes.arm_summary(_arm_rows(grads, kls, rets), ["base", "a", "b"], 1e3, 0.1, (3, 12))
    assert [a["spike_free"] for a in out] == [0, 1, 2]
    # frozen lane-chunks from chunk 6 on: 7 chunks per lane, 14 per arm
    assert [(a["frozen"], a["chunks"]) for a in out] == [(3, 14), (0, 14), (6, 14)]
    np.testing.assert_allclose([a["return"] for a in out], [10.0, 9.0, 8.0])
    # a: 1 of 2 spike-free is under 2/3, but fewer frozen (0 < 3/14), return 9 >= 0.9 * 10
    # b: 2 of 2 spike-free, but its return 8 < 9
    assert [a["passes"] for a in out] == [None, True, False]
    # the window counts episodes (inclusive), not chunks' list positions
    (base, *_) = spikes.arm_summary(_arm_rows(grads, kls, rets), ["base", "a", "b"], 1e3, 0.1)
    assert np.isnan(base["return"])  # 12 episodes: none in the default window 61-100


def test_arm_summary_refuses_lanes_that_do_not_split():
    import pytest

    rows = _arm_rows([[2.0] * 12] * 3, [[1.0] * 12] * 3, [[1.0] * 12] * 3)
    with pytest.raises(ValueError, match="3 lanes do not split into the 2 arms"):
        spikes.arm_summary(rows, ["base", "a"], 1e3, 0.1)


def test_by_arm_prints_the_episodes_a_short_run_has(tmp_path, capsys):
    """--by-arm on a 12-episode run of 2 arms asked for episodes 10-20: the header says the run
    has 10-12 of them, and the table has one row per arm."""
    rows = _arm_rows([[2.0] * 12] * 2, [[1.0] * 12] * 2, [[1.0] * 12] * 2)
    with gzip.open(tmp_path / "metrics.jsonl.gz", "wt") as f:
        f.writelines(json.dumps(r) + "\n" for r in rows)
    (tmp_path / "config.json").write_text(json.dumps({"arms": "base;clip:policy_grad_clip=10"}))
    spikes.main([str(tmp_path), "--by-arm", "--window", "10", "20"])
    out = capsys.readouterr().out
    assert "returns over episodes 10-20, of which the run has 10-12" in out
    assert "| base | 1 of 1 |" in out and "| clip | 1 of 1 |" in out
