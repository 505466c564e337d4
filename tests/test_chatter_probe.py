"""benchmarks/chatter_probe.py: chatter statistics of a stretch of steps, by hand."""

import importlib.util
import pathlib

import numpy as np
import pytest

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "chatter_probe.py"
_SPEC = importlib.util.spec_from_file_location("chatter_probe", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)


def test_chatter_stats_by_hand():
    # 2 joints, 5 steps at 2 steps/s (2 s): joint 0 flips -1 -> +1 -> -1 (2 flips), then drifts
    # by 0.5 across zero (a sign change but no flip); joint 1 holds 0.96 (saturated, no change)
    mu = np.array([[-1.0, 0.96], [1.0, 0.96], [-1.0, 0.96], [-0.25, 0.96], [0.25, 0.96]])
    vx = np.array([0.1, -0.1, 0.1, -0.1, 0.0])  # rocks in place: drift 0
    vy = np.zeros(5)
    out = probe.chatter_stats(mu, vx, vy, steps_per_s=2.0)
    assert out["speed"] == pytest.approx(0.08)
    assert out["drift"] == pytest.approx(0.0)
    # |mu| > 0.95: joint 0 at steps 0-2 and joint 1 at all 5 -> 8 of 10
    assert out["saturated"] == pytest.approx(0.8)
    # 2 flips over 2 s and 2 joints
    assert out["flips_per_joint_s"] == pytest.approx(0.5)
    # |d mu| joint 0: 2, 2, 0.75, 0.5; joint 1: 0 x 4 -> 5.25 / 8
    assert out["mean_abs_change"] == pytest.approx(5.25 / 8)


def test_a_walk_has_drift_and_a_held_pose_does_not_chatter():
    mu = np.full((9, 3), 0.2)
    out = probe.chatter_stats(mu, np.full(9, 0.3), np.full(9, 0.4), steps_per_s=40.0)
    assert out["speed"] == pytest.approx(0.5) and out["drift"] == pytest.approx(0.5)
    assert out["flips_per_joint_s"] == 0.0 and out["mean_abs_change"] == 0.0
