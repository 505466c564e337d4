"""benchmarks/policy_probe.py: the tilt profile of a sequence, by hand."""

import importlib.util
import pathlib

import numpy as np
import pytest

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "policy_probe.py"
_SPEC = importlib.util.spec_from_file_location("policy_probe", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)


def test_tilt_profile_counts_steps_over_the_bound_in_either_axis():
    roll = np.array([0.1, -0.5, 0.0, 0.2])  # step 1 over by roll
    pitch = np.array([0.0, 0.1, 0.3, -0.45])  # step 3 over by pitch
    out = probe.tilt_profile(roll, pitch)
    assert out["share_over"] == pytest.approx(0.5)
    assert out["first_over"] == 1
    # per-step tilt max(|roll|, |pitch|) = [0.1, 0.5, 0.3, 0.45]; median of 4 = (0.3 + 0.45) / 2
    assert out["p50"] == pytest.approx(0.375)
    # numpy's linear percentile: rank 0.9 * 3 = 2.7 between 0.45 and 0.5 -> 0.45 + 0.7 * 0.05
    assert out["p90"] == pytest.approx(0.485)


def test_tilt_profile_of_a_level_sequence_has_no_excess():
    out = probe.tilt_profile(np.full(5, 0.4), np.zeros(5))  # at the bound is not over it
    assert out["share_over"] == 0.0 and out["first_over"] == -1
