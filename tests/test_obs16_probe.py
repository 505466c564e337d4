"""benchmarks/obs16_probe.py: the float16 rounding's statistics, the gradient comparison's
arithmetic, by hand; and one run through a tiny run's checkpoint."""

import importlib.util
import pathlib

import jax.numpy as jnp
import numpy as np
import pytest

from hebijax import replay as rb

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "obs16_probe.py"
_SPEC = importlib.util.spec_from_file_location("obs16_probe", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)


def test_rounding_stats_by_hand():
    # Column 0 holds 1 and 3, exact in float16. Column 1 sits where float16's spacing is 0.5:
    # 1000.1 -> 1000.0 (error -0.1), 1000.3 -> 1000.5 (+0.2); RMS sqrt((0.01 + 0.04) / 2) =
    # 0.1581 against a std of 0.1. Column 2 is constant: left out.
    obs = np.array([[1.0, 1000.1, 5.0], [3.0, 1000.3, 5.0]], np.float32)
    s = probe.rounding_stats(obs)
    assert s["max_rel"] == pytest.approx(1.5811, rel=1e-3)
    assert s["median_rel"] == pytest.approx(1.5811 / 2, rel=1e-3)  # median of (0, 1.58)
    assert s["argmax_rel"] == 1
    assert s["max_abs"] == pytest.approx(0.2, rel=1e-3)
    assert s["live_dims"] == 2


def test_relative_difference_over_leaves():
    a = {"w": np.array([1.0, 2.0]), "b": np.array([2.0])}
    b = {"w": np.array([1.0, 0.0]), "b": np.array([2.0])}
    assert probe.relative_difference(a, b) == pytest.approx(2 / np.sqrt(5))
    assert probe.relative_difference(b, b) == 0.0
    zero = {"w": np.zeros(2), "b": np.zeros(1)}
    assert probe.relative_difference(a, zero) == 1.0  # against zero: any difference is total
    assert probe.relative_difference(zero, zero) == 0.0


def test_dimension_name_from_the_layout():
    layout = {"gyro": slice(0, 3), "joint_pos": slice(3, 5)}
    assert probe.dimension_name(layout, 4) == "joint_pos[1]"
    assert probe.dimension_name(layout, 0) == "gyro[0]"
    assert probe.dimension_name(layout, 7) == "dimension 7"


def test_batch_row_ratios_rounding_to_sampling_noise():
    g32 = (np.array([1.0, 0.0]), np.array([0.0, 2.0]))  # (critic, policy)
    g16 = (np.array([1.0, 0.01]), np.array([0.0, 2.02]))  # 0.01 and 0.02 / 2 = 0.01 off
    other = (np.array([0.0, 1.0]), np.array([0.0, 1.0]))  # sqrt(2) / 1 and 1 / 2 off
    row, (critic, policy) = probe.batch_row(3, g32, g16, other, (2.0, -1.0), (2.02, -1.0))
    assert critic == pytest.approx(0.01 / np.sqrt(2))
    assert policy == pytest.approx(0.01 / 0.5)
    assert row == "| 3 | 1.00e-02 | 1.41e+00 | 1.00e-02 | 5.00e-01 | 1.00e-02 | 0.00e+00 |"


def test_round_obs_rounds_only_the_observations():
    seg = rb.Segment(
        obs=jnp.array([[1000.1, 0.5]], jnp.float32),
        action=jnp.array([[0.123456]], jnp.float32),
        log_b=jnp.zeros(1),
        intention=jnp.zeros(1, jnp.int32),
        rewards=jnp.array([[0.333333]]),
        truncated=jnp.zeros(1, bool),
    )
    out = probe.round_obs(seg)
    assert out.obs.dtype == jnp.float32
    np.testing.assert_array_equal(out.obs, [[1000.0, 0.5]])
    np.testing.assert_array_equal(out.action, seg.action)
    np.testing.assert_array_equal(out.rewards, seg.rewards)


def test_probe_runs_on_a_tiny_run(tiny_run, capsys, monkeypatch):
    monkeypatch.syspath_prepend(str(_PATH.parent))  # its sibling import (common)
    probe.main([str(tiny_run), "--batches", "1", "--no-write"])
    out = capsys.readouterr().out
    assert "| 0 |" in out and "rounding / sampling noise" in out
    assert "with float16 (0.5" in out or "with float16 (0.6" in out  # obs are most of the bytes


def test_probe_refuses_a_lane_the_run_lacks(tiny_run, monkeypatch):
    monkeypatch.syspath_prepend(str(_PATH.parent))
    with pytest.raises(SystemExit, match="--lane=5: the run has lanes 0-1"):
        probe.main([str(tiny_run), "--lane", "5", "--no-write"])
