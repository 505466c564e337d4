"""benchmarks/gait_probe.py: the gait, its score and its summary, by hand."""

import importlib.util
import pathlib

import numpy as np
import pytest

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "gait_probe.py"
_SPEC = importlib.util.spec_from_file_location("gait_probe", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)


def test_gait_actions_by_hand():
    # A = 2 joints: joint 0 = 0.1 + 0.5 sin(2π·1·t), joint 1 = -0.2 + 2 sin(2π t + π/2), clipped.
    params = np.array([0.1, -0.2, 0.5, 2.0, 0.0, np.pi / 2, 1.0])
    a = probe.gait_actions(params, np.array([0.0, 0.25, 0.5]), 2)
    np.testing.assert_allclose(a[:, 0], [0.1, 0.6, 0.1], atol=1e-12)
    # joint 1: -0.2 + 2 cos(2π t) = 1.8 -> 1 (clipped), -0.2, -2.2 -> -1 (clipped)
    np.testing.assert_allclose(a[:, 1], [1.0, -0.2, -1.0], atol=1e-12)


def test_gait_frequency_is_clipped_to_the_searched_range():
    low, high = probe.FREQ_RANGE
    slow = probe.gait_actions(np.array([0.0, 1.0, 0.0, -3.0]), np.array([1.0 / (4 * low)]), 1)
    assert np.isclose(slow[0, 0], 1.0)  # f -> low: a quarter period at t = 1/(4 low)
    fast = probe.gait_actions(np.array([0.0, 1.0, 0.0, 50.0]), np.array([1.0 / (4 * high)]), 1)
    assert np.isclose(fast[0, 0], 1.0)


def test_gait_actions_trace_under_jax():
    import jax.numpy as jnp

    params = jnp.array([0.1, 0.5, 0.0, 1.0])
    a = probe.gait_actions(params, jnp.array([0.0, 0.25]), 1)
    np.testing.assert_allclose(np.asarray(a)[:, 0], [0.1, 0.6], atol=1e-6)


def test_gait_score_by_hand():
    # P = 2 gaits, T = 4 steps: the score reads the last half's vx, less the tilt excess.
    vx = np.array([[9.0, 9.0, 0.2, 0.4], [0.0, 0.0, 0.5, 0.5]])
    tilt = np.array([[0.1, 0.2, 0.3, 0.4], [0.1, 0.9, 0.1, 0.1]])  # gait 1 tilts 0.5 past 0.4
    np.testing.assert_allclose(probe.gait_score(vx, tilt), [0.3, 0.0])


def test_objective_score_picks_the_series_by_hand():
    vx = np.array([[0.0, 0.0, 0.2, 0.4]])  # last half: 0.3 m/s
    reward = np.array([[1.0, 1.0, 0.1, 0.2]])  # last half: 0.15 per step
    tilt = np.array([[0.1, 0.6, 0.1, 0.1]])  # 0.2 rad past the bound
    np.testing.assert_allclose(probe.objective_score("speed", vx, reward, tilt), [0.1])
    np.testing.assert_allclose(probe.objective_score("reward", vx, reward, tilt), [-0.05])
    with pytest.raises(ValueError, match="--objective='vx': allowed values are speed, reward"):
        probe.objective_score("vx", vx, reward, tilt)


def test_summarise_gait_by_hand():
    vx = np.array([5.0, 5.0, 0.1, 0.3])  # last half: 0.1, 0.3
    est = np.array([0.0, 0.0, 0.2, 0.6])  # last half 0.2, 0.6: perfectly correlated with vx
    reward = np.array([0.0, 0.0, 0.5, 1.5])
    tilt, sat, temp = np.array([0.1, 0.7, 0.2, 0.1]), np.array([0.0, 0.5, 0.5, 0.0]), np.arange(4)
    s = probe.summarise_gait(vx, est, reward, tilt, sat, temp)
    assert np.isclose(s["vx"], 0.2) and np.isclose(s["est_vx"], 0.4)
    assert np.isclose(s["corr"], 1.0) and np.isclose(s["reward"], 1.0)
    assert s["saturation"] == 0.25 and s["max_winding"] == 3.0 and s["max_tilt"] == 0.7
    flat = probe.summarise_gait(vx, np.zeros(4), reward, tilt, sat, temp)
    assert np.isnan(flat["corr"])  # a constant estimate has no correlation


def test_parse_params_counts_and_names_the_layout():
    np.testing.assert_allclose(probe.parse_params("0.1, -0.2,0.5, 1", 1), [0.1, -0.2, 0.5, 1.0])
    with pytest.raises(ValueError, match=r"3 x 2 \+ 1 = 7"):
        probe.parse_params("0.1,0.2", 2)


def test_shared_gait_mirrors_and_phases_by_hand():
    # two legs (l, r) x two kinds (hip, knee); the right leg's joints are mirrored (negative).
    names = ["l_hip", "l_knee", "r_hip", "r_knee"]
    pose = [0.0, -1.0, -0.3, 1.0]  # signs: +, -, -, +
    k, leg, sign, n_k, n_l = probe.shared_layout(names, pose)
    assert (n_k, n_l) == (2, 2) and list(k) == [0, 1, 0, 1] and list(leg) == [0, 0, 1, 1]
    np.testing.assert_array_equal(sign, [1, -1, -1, 1])
    # z = (c_hip, c_knee, A_hip, A_knee, ψ_knee, θ_l, θ_r, f)
    z = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.0, 1.0, 2.0])
    full = probe.shared_to_full(z, names, pose)
    np.testing.assert_allclose(full[:4], [0.1, -0.2, -0.1, 0.2])  # mirror-signed offsets
    np.testing.assert_allclose(full[4:8], [0.3, 0.4, 0.3, 0.4])
    np.testing.assert_allclose(full[8:12], [0.0, 0.5 + np.pi, 1.0 + np.pi, 1.5])
    assert full[12] == 2.0
    # the mirrored joint's action is the negated left-side waveform: s (c + A sin(θ))
    t = np.array([0.1])
    left = probe.gait_actions(full, t, 4)[0]
    assert np.isclose(left[1], -(0.2 + 0.4 * np.sin(2 * np.pi * 2.0 * 0.1 + 0.5)))


def test_shared_distribution_sizes():
    mean, spread = probe.shared_distribution(3, 4, 0.4)  # Daisy4: 3 kinds, 4 legs -> 13 numbers
    assert mean.shape == spread.shape == (13,)
    assert mean[-1] == 1.0 and spread[-1] == 0.5 and np.all(spread[6:12] == np.pi)


def test_scale_max_speed_scales_only_the_speed_limit():
    from hebijax import actuators

    params = actuators.make_params(("X8-9", "X8-16"), (-1.0, -1.0), (1.0, 1.0))
    scaled = probe.scale_max_speed(params, 2.0)
    np.testing.assert_allclose(scaled.max_speed, [2 * 3.142, 2 * 1.571], rtol=1e-6)
    np.testing.assert_array_equal(scaled.ke, params.ke)  # the back-EMF line is unchanged
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="--speed-scale"):
            probe.scale_max_speed(params, bad)


def test_with_frequency_replaces_only_the_last_number():
    params = np.array([0.1, 0.2, 0.3, 1.2])  # one joint: c, A, φ, then f
    np.testing.assert_array_equal(probe.with_frequency(params, 2.4), [0.1, 0.2, 0.3, 2.4])
    np.testing.assert_array_equal(params, [0.1, 0.2, 0.3, 1.2])  # not changed in place
