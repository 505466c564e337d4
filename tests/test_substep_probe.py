"""benchmarks/substep_probe.py: per-joint-kind differences between two physics, by hand."""

import importlib.util
import pathlib

import numpy as np

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "substep_probe.py"
_SPEC = importlib.util.spec_from_file_location("substep_probe", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)


def test_kind_stats_by_hand():
    # K = 2 lanes, T = 2 steps, A = 3 joints: two ankles and one knee.
    kinds = ["ankle", "knee", "ankle"]
    q0 = np.zeros((2, 2, 3))
    q1 = np.zeros((2, 2, 3))
    q1[:, 1, 0] = [0.3, 0.0]  # ankle differences at step 1: 0.3, 0, 0, 0 (lanes x 2 ankles)
    q1[:, 1, 2] = [0.0, 0.4]  # ... and 0.4: RMS = sqrt((0.09 + 0.16) / 4) = 0.25
    q1[1, 0, 1] = np.nan  # a NaN in the knee of lane 1 (step 0, not the compared step)
    v0 = np.zeros((2, 2, 3))
    v1 = np.zeros((2, 2, 3))
    v0[0, 0, 2], v1[1, 1, 0], v1[0, 1, 1] = -7.0, 12.0, 3.0
    ankle, knee = probe.kind_stats(q0, q1, v0, v1, kinds, t=1)
    assert ankle["kind"] == "ankle" and knee["kind"] == "knee"
    assert np.isclose(ankle["rms"], 0.25) and ankle["nan_lanes"] == 0
    assert ankle["peak_shipped"] == 7.0 and ankle["peak_variant"] == 12.0
    assert knee["rms"] == 0.0 and knee["nan_lanes"] == 1 and knee["peak_variant"] == 3.0
    assert knee["first_bad_step"] == 0 and ankle["first_bad_step"] == -1  # 12 rad/s is fine


def test_first_bad_step_is_a_nan_or_a_blown_up_speed():
    q, v = np.zeros((2, 4, 1)), np.zeros((2, 4, 1))
    assert probe.first_bad_step(q, v) == -1
    v[1, 2, 0] = 2000.0  # lane 1 at step 2: faster than any module
    assert probe.first_bad_step(q, v) == 2
    v[0, 1, 0] = np.nan  # lane 0 at step 1: a NaN speed
    assert probe.first_bad_step(q, v) == 1
