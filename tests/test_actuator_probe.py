"""benchmarks/actuator_probe.py: the per-role summary and the gait frequency, by hand."""

import importlib.util
import pathlib

import numpy as np
import pytest

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "actuator_probe.py"
_SPEC = importlib.util.spec_from_file_location("actuator_probe", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)


def test_joint_role_drops_the_leg_prefix():
    assert probe.joint_role("lf_shoulder") == "shoulder"
    assert probe.joint_role("rb_base") == "base"
    assert probe.joint_role("waist") == "waist"


def test_peak_frequency_finds_the_strongest_sinusoid():
    t = np.arange(400) * 0.025  # 10 s: 0.1 Hz bins
    swing = 0.3 * np.sin(2 * np.pi * 2.0 * t) + 0.1 * np.sin(2 * np.pi * 5.0 * t)
    q = np.stack([swing, np.full_like(t, 1.0)], axis=1)  # the constant joint adds no power
    assert probe.peak_frequency(q, 0.025) == pytest.approx(2.0)
    assert probe.peak_frequency(np.ones((400, 2)), 0.025) == 0.0


def test_role_summary_by_hand():
    # 4 steps x 2 joints; joint 0 an X8-9 (max 4 rad/s here, kp 15, clamp 10), joint 1 an
    # X8-16 (max 2, kp 30, clamp 20). Bounds ±0.4 and ±0.6 rad.
    action = np.array([[0.4, 0.0], [-0.4, 0.6], [0.1, -0.6], [0.39, 0.59]])  # offsets d, rad
    q = np.array([[0.0, 0.0], [0.2, 0.0], [0.0, 0.0], [0.2, 0.0]])
    qd = np.array([[1.0, 0.2], [2.0, 1.9], [3.0, 1.8], [3.2, 0.0]])
    err = np.array([[0.7, 0.0], [0.0, 0.5], [-0.7, 0.7], [0.1, 0.0]])
    t_w = np.array([[40.0, 41.0], [42.0, 55.5], [43.0, 50.0], [44.0, 45.0]])
    m = probe.role_summary(
        action,
        q,
        qd,
        q + err,
        t_w,
        d_low=np.array([-0.4, -0.6]),
        d_high=np.array([0.4, 0.6]),
        max_speed=np.array([4.0, 2.0]),
        kp=np.array([15.0, 30.0]),
        clamp=np.array([10.0, 20.0]),
        dt=0.025,
    )
    assert m["at_bound"] == pytest.approx(4 / 8)  # 0.4, -0.4, 0.6, -0.6; 0.39, 0.59 inside
    assert m["amp"] == pytest.approx((0.1 + 0.0) / 2)  # std of 0, 0.2, 0, 0.2 is 0.1
    # q̇ less its mean, over 4 steps of 25 ms (bins 0, 10, 20 Hz): joint 0 -1.3 -0.3 0.7 0.9 has
    # |X_1|² = |-2.0 + 1.2i|² = 5.44, |X_2|² = 1.44; joint 1 -0.775 0.925 0.825 -0.975 has
    # |-1.6 - 1.9i|² = 6.17 and 0.01. Summed: 11.61 at 10 Hz against 1.45 at 20 Hz.
    assert m["freq"] == pytest.approx(10.0)
    # |q̇| / max: 0.25 0.5 0.75 0.8 | 0.1 0.95 0.9 0; sorted ... 0.8 0.9 0.95: p90 at 6.3
    assert m["speed_p90"] == pytest.approx(0.9 + 0.3 * 0.05)
    assert m["at_speed"] == pytest.approx(2 / 8)  # 0.95 and 0.9
    # kp |p̄ - q|: 10.5 0 10.5 1.5 (clamp 10) | 0 15 21 0 (clamp 20)
    assert m["at_clamp"] == pytest.approx(3 / 8)
    assert m["track"] == pytest.approx(2.7 / 8)
    assert m["t_winding_max"] == 55.5


def test_foot_summary_by_hand():
    # 4 steps x 3 feet; every foot rests at height 0 (foot 3 never comes down)
    height = np.array([[0.0, 0.05, 0.1], [0.004, 0.003, 0.1], [0.01, 0.0, 0.1], [0.002, 0.02, 0.1]])
    v = np.array([[0.0, 0.5, 0.0], [0.2, -0.05, 0.0], [0.3, 0.15, 0.0], [0.05, 0.0, 0.0]])
    f = probe.foot_summary(height, v, np.zeros(3))
    # foot 1 down on steps 0, 1, 3 (0.004 and 0.002 within 5 mm); foot 2 on steps 1, 2
    np.testing.assert_allclose(f["down"], [3 / 4, 2 / 4, 0.0])
    # down speeds: foot 1 0, 0.2, 0.05 (mean 0.25 / 3); foot 2 -0.05, 0.15 (mean 0.05)
    np.testing.assert_allclose(f["v_down"][:2], [0.25 / 3, 0.05])
    assert np.isnan(f["v_down"][2])
    np.testing.assert_allclose(f["drag"], [1 / 3, 1 / 2, 0.0])  # 0.2 and 0.15 exceed 0.1 m/s


def test_resting_height_is_the_10th_percentile_not_a_contact_spike():
    # a foot at rest at 19 mm (sphere centre), a 7 mm spike under an impact, then a swing
    z = np.concatenate([[0.007], np.full(15, 0.019), np.linspace(0.02, 0.06, 4)])[:, None]
    # 20 samples: the 10th percentile lies between sorted samples 1 and 2 (both 0.019)
    np.testing.assert_allclose(probe.resting_height(z), [0.019])


def test_forward_speeds_project_onto_each_steps_heading():
    xy = np.array([[[0.0, 0.0]], [[0.01, 0.0]], [[0.01, 0.02]]])  # [T=3, n=1, 2]
    heading = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    # 0 on the first step; 0.01 m / 25 ms = 0.4 m/s along x; then 0.02 m / 25 ms along y
    np.testing.assert_allclose(probe.forward_speeds(xy, heading, 0.025)[:, 0], [0.0, 0.4, 0.8])


def test_probe_runs_on_a_tiny_run_with_a_speed_what_if(tiny_run, monkeypatch, capsys):
    monkeypatch.syspath_prepend(str(_PATH.parent))  # its sibling import (gait_probe)
    argv = [str(tiny_run), "--task", "stand_upright", "--speed-scale", "2"]
    probe.main(argv)
    out = capsys.readouterr().out
    assert "what-if: every module's max speed x2" in out
    rows = [line for line in out.splitlines() if line.startswith(("| sampled", "| mean"))]
    # 2 policies x 1 episode x (20 steps / 10-step sequences) x (3 Daisy4 roles + 1 feet row)
    assert len(rows) == 2 * 1 * 2 * (3 + 1), out
    feet = [r for r in rows if "role" not in r and r.count("/") == 2 * 4]  # 4 feet, 3 numbers
    assert len(feet) == 4 and "| foot 1 | foot 2 | foot 3 | foot 4 |" in out, out
    assert "shoulder (X8-16, 3.14 rad/s)" in out  # 1.571 rad/s doubled
    with pytest.raises(SystemExit, match="--speed-scale=0.0: must be > 0"):
        probe.main([*argv[:-1], "0"])
