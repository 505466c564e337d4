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


def test_polygon_margin_is_the_signed_distance_to_the_nearest_edge():
    square = np.array([[1.0, 1.0], [0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])  # any vertex order
    assert float(probe.polygon_margin(np.array([0.5, 0.25]), square)) == pytest.approx(0.25)
    # outside by 0.5 beyond x = 1: the edge x = 1 gives -0.5, the others +0.5 and +1.5
    assert float(probe.polygon_margin(np.array([1.5, 0.5]), square)) == pytest.approx(-0.5)
    triangle = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]])
    # (0.5, 0.5): 0.5 from both legs, (2 - 1) / sqrt(2) = 0.707 from the hypotenuse
    assert float(probe.polygon_margin(np.array([0.5, 0.5]), triangle)) == pytest.approx(0.5)


def test_cem_update_keeps_the_elite_mean_and_a_floor_on_std():
    samples = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    mean, std = probe.cem_update(samples, np.array([1.0, 4.0, 3.0, 2.0]), n_elite=2)
    np.testing.assert_allclose(mean, [2.0, 3.0])  # rows 1 and 2
    np.testing.assert_allclose(std, [1.0, 1.0])
    _, std = probe.cem_update(samples, np.array([0.0, 1.0, 0.0, 0.0]), n_elite=1, min_std=0.05)
    np.testing.assert_allclose(std, [0.05, 0.05])


def test_lift_score_adds_capped_margin_and_subtracts_excess_tilt():
    # P = 2 candidates, T = 3 steps, n = 2 feet; last = 2 steps; foot 1
    heights = np.zeros((2, 3, 2))
    heights[:, 1:, 0] = [[0.02, 0.04], [0.05, 0.05]]  # mean of the last two: 0.03, 0.05
    margins = np.zeros((2, 3, 2))
    margins[:, 1:, 0] = [[0.01, 0.01], [0.10, 0.10]]  # 0.01; 0.10 capped at 0.03
    tilt = np.array([[0.1, 0.2, 0.3], [0.1, 0.6, 0.2]])  # the second exceeds 0.4 by 0.2
    scores = probe.lift_score(heights, tilt, margins, foot=1, last=2)
    np.testing.assert_allclose(scores, [0.03 + 0.005, 0.05 + 0.015 - 0.2])
