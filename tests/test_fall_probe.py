"""benchmarks/fall_probe.py: first fall and its summary, by hand."""

import importlib.util
import pathlib

import numpy as np

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "fall_probe.py"
_SPEC = importlib.util.spec_from_file_location("fall_probe", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)


def test_first_true_per_row():
    mask = np.array([[False, True, True], [False, False, False], [True, False, True]])
    np.testing.assert_array_equal(probe.first_true(mask), [1, -1, 0])


def test_summary_of_three_lanes():
    # Lane 0 passes 1 rad at step 2 (t = 3 x 25 ms), lane 1 never, lane 2 at step 0 (25 ms).
    tilt = np.array([[0.0, 0.5, 1.5, 3.0], [0.1, 0.1, 0.1, 0.1], [1.2, 0.0, 0.0, 0.0]])
    r = probe.summarise(tilt, 0.025)
    assert r["fallen"] == 2 / 3
    assert np.isclose(r["median_fall_s"], (0.075 + 0.025) / 2)
    assert np.isclose(r["mean_tilt"], tilt.mean())
    assert np.isnan(probe.summarise(tilt[1:2], 0.025)["median_fall_s"])  # none fell


def test_held_noise_draws():
    # 1 s holds at 25 ms steps: steps 0-39 use draw 0, 40-79 draw 1; hold 1 step: one per step
    idx = probe.held_noise_index(100, 40)
    assert idx[0] == idx[39] == 0 and idx[40] == idx[79] == 1 and idx[99] == 2
    np.testing.assert_array_equal(probe.held_noise_index(3, 1), [0, 1, 2])


def test_joint_mask_by_kind():
    names = ["lf_abduct", "lf_hip", "lf_knee", "rf_abduct"]
    np.testing.assert_array_equal(probe.joint_mask(names, ("abduct",)), [1, 0, 0, 1])
    np.testing.assert_array_equal(probe.joint_mask(names, ()), [1, 1, 1, 1])
    import pytest

    with pytest.raises(ValueError, match="elbow"):
        probe.joint_mask(names, ("elbow",))


def test_with_action_range_sets_one_kind():
    import pytest

    from hebijax import creatures

    dog = creatures.load("dog")
    wide = creatures.with_action_range(dog, {"knee": 0.6})
    for n, lo, hi, lo0, hi0 in zip(
        dog.spec.joint_names,
        wide.spec.action_low,
        wide.spec.action_high,
        dog.spec.action_low,
        dog.spec.action_high,
        strict=True,
    ):
        want = (-0.6, 0.6) if n.endswith("_knee") else (lo0, hi0)
        assert (lo, hi) == want, n
    # the shipped Dog keeps its own knees: 0.2 rad toward straight, 0.6 toward folded
    assert (dog.spec.action_low[2], dog.spec.action_high[2]) == (-0.2, 0.6)  # lf_knee
    with pytest.raises(ValueError, match="elbow"):
        creatures.with_action_range(dog, {"elbow": 0.1})
    with pytest.raises(ValueError, match="> 0"):
        creatures.with_action_range(dog, {"knee": 0.0})
    with pytest.raises(ValueError, match="> 0"):
        creatures.with_action_range(dog, {"knee": (0.2, -0.1)})


def test_with_action_range_straighten_fold_follows_each_joints_sign():
    from hebijax import creatures

    dog = creatures.load("dog")
    asym = creatures.with_action_range(dog, {"knee": (0.2, 0.5)})
    for n, d, lo, hi in zip(
        dog.spec.joint_names,
        dog.spec.default_pose,
        asym.spec.action_low,
        asym.spec.action_high,
        strict=True,
    ):
        if n.endswith("_knee"):
            # folding = |angle| larger: +0.5 where the default is > 0, -0.5 where it is < 0
            assert (lo, hi) == ((-0.2, 0.5) if d > 0 else (-0.5, 0.2)), (n, d)
    signs = {n: d > 0 for n, d in zip(dog.spec.joint_names, dog.spec.default_pose, strict=True)}
    assert signs["lf_knee"] != signs["lb_knee"]  # both kinds of sign are exercised


def test_mean_speed_by_finite_differences():
    # lane 0 moves 1 mm then 2 mm along x per 25 ms step (0.04, 0.08 m/s); lane 1 moves 3-4-5:
    # 5 mm in one step (0.2 m/s), then stands (0) -> mean (0.04 + 0.08 + 0.2 + 0) / 4
    xy = np.array(
        [[[0.0, 0.0], [0.001, 0.0], [0.003, 0.0]], [[0.0, 0.0], [0.003, 0.004], [0.003, 0.004]]]
    )
    assert np.isclose(probe.mean_speed(xy, 0.025), (0.04 + 0.08 + 0.2 + 0.0) / 4)
