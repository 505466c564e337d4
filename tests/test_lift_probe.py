"""benchmarks/lift_probe.py: the action parser, and the [-1, 1] -> [δmin, δmax] map it uses."""

import importlib.util
import pathlib

import numpy as np
import pytest

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "lift_probe.py"
_SPEC = importlib.util.spec_from_file_location("lift_probe", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)

NAMES = ("lf_hip", "lf_knee", "rf_hip")


def test_parse_action_sets_named_joints():
    np.testing.assert_array_equal(probe.parse_action("lf_knee=1, rf_hip=-0.5", NAMES), [0, 1, -0.5])
    np.testing.assert_array_equal(probe.parse_action("", NAMES), [0, 0, 0])
    with pytest.raises(ValueError, match="lb_hip"):
        probe.parse_action("lb_hip=1", NAMES)
    with pytest.raises(ValueError, match=r"\[-1, 1\]"):
        probe.parse_action("lf_hip=2", NAMES)


def test_action_to_offset_is_the_affine_map():
    from hebijax.experiment import action_to_offset

    # knee range [-0.2, 0.2]: -1 -> -0.2, 0 -> 0, 1 -> 0.2; hip [-0.6, 0.6]: 0.5 -> 0.3
    low, high = np.array([-0.2] * 3 + [-0.6]), np.array([0.2] * 3 + [0.6])
    out = action_to_offset(np.array([-1.0, 0.0, 1.0, 0.5]), low, high)
    np.testing.assert_allclose(out, [-0.2, 0.0, 0.2, 0.3], atol=1e-7)
