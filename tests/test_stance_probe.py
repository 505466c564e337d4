"""benchmarks/stance_probe.py: the estimate recovered from the gated term, and the per-sequence
split of its bias, by hand."""

import importlib.util
import pathlib

import numpy as np
import pytest

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "stance_probe.py"
_SPEC = importlib.util.spec_from_file_location("stance_probe", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)


def test_estimate_from_gated_term():
    # r = min(k v, v): v = 0.1 with k = 0.5 logs 0.05; v = -0.1 logs -0.1 (the gate keeps it);
    # k = 0 logs 0 whatever v > 0 (left as 0).
    term = np.array([0.05, -0.1, 0.0, 0.08])
    gate = np.array([0.5, 0.5, 0.0, 1.0])
    np.testing.assert_allclose(probe.estimate_from_terms(term, gate), [0.1, -0.1, 0.0, 0.08])


def test_stance_summary_splits_the_bias():
    # 4 steps. Foot a: 0, 0, 1, 1 (one switch at step 2); truly lowest: 0, 1, 1, 1.
    a_est = np.array([0, 0, 1, 1])
    a_true = np.array([0, 1, 1, 1])
    est = np.array([0.10, 0.06, 0.20, 0.02])
    true = np.array([0.0, 0.0, 0.0, 0.0])
    foot_v = np.array([-0.1, -0.06, -0.2, -0.02])  # est - true = -foot_v exactly
    h_mm = np.array([1.0, 8.0, 2.0, 3.0])  # step 1: foot a is up (8 mm > 5 mm)
    over_step = np.array([0.10, 0.06, 0.04, 0.02])  # the other reading differs on the switch
    m = probe.stance_summary(a_est, a_true, est, true, foot_v, h_mm, over_step)
    assert m["est_v"] == pytest.approx(0.095)
    assert m["bias"] == pytest.approx(0.095)
    assert m["minus_foot_v"] == pytest.approx(0.095)
    assert m["share_not_lowest"] == pytest.approx(0.25)  # step 1
    assert m["share_switch"] == pytest.approx(0.25)  # step 2
    assert m["share_down"] == pytest.approx(0.75)
    assert m["bias_down_steady"] == pytest.approx(0.06)  # steps 0 and 3: (0.10 + 0.02) / 2
    assert m["bias_switch"] == pytest.approx(0.20)
    assert m["bias_up"] == pytest.approx(0.06)
    assert m["over_step_v"] == pytest.approx(0.055)  # (0.10 + 0.06 + 0.04 + 0.02) / 4
    assert m["over_step_bias"] == pytest.approx(0.055)
    assert m["over_step_bias_switch"] == pytest.approx(0.04)


def test_probe_refuses_a_task_that_is_not_a_walk(tiny_run, monkeypatch):
    monkeypatch.syspath_prepend(str(_PATH.parent))  # its sibling import (actuator_probe)
    with pytest.raises(SystemExit, match="--task='stand_upright': the stance probe is for walk"):
        probe.main([str(tiny_run), "--task", "stand_upright"])


def test_probe_runs_through_on_a_tiny_walk_run(tmp_path, monkeypatch, capsys):
    """The whole probe on a tiny WalkForward run (experiments/tiny.py: 2 lanes, 20-step episodes
    of two 10-step sequences): one row per policy mode and sequence, every estimate finite."""
    import signal

    from hebijax import train

    monkeypatch.syspath_prepend(str(_PATH.parent))  # its sibling import (actuator_probe)
    workdir = tmp_path / "walk"
    spec = f"--config={_PATH.parents[1] / 'experiments' / 'tiny.py'}:daisy4,walk_forward,fixed"
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        assert train.cli([spec, f"--workdir={workdir}"]) == 0
    finally:
        for s, h in handlers.items():
            signal.signal(s, h)
    capsys.readouterr()
    probe.main([str(workdir), "--task", "walk_forward"])
    rows = [
        r for r in capsys.readouterr().out.splitlines() if r.startswith(("| sampled", "| mean"))
    ]
    assert [r.split("|")[1:4] for r in rows] == [
        [f" {mode} ", " 0 ", f" {seq} "] for mode in ("sampled", "mean") for seq in (1, 2)
    ]
    for r in rows:  # est. v, true v and bias are numbers; an empty split prints "—"
        est_v, true_v, bias = (float(x) for x in r.split("|")[4:7])
        assert np.isfinite([est_v, true_v, bias]).all() and "nan" not in r
    assert probe._signed(float("nan")) == "—" and probe._signed(0.0126) == "+0.013"
