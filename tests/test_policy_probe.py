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


def test_term_means_over_one_sequence():
    terms = {"upright": np.array([1.0, 0.5, 0.0, 0.25]), "still": np.array([-0.1, -0.3, 0, 0])}
    assert probe.term_means(terms, ("upright", "still"), 0, 2) == {
        "upright": pytest.approx(0.75),
        "still": pytest.approx(-0.2),
    }
    assert probe.term_means(terms, ("upright",), 2, 4) == {"upright": pytest.approx(0.125)}


def test_sequence_rows_pay_the_walk_terms_per_sequence():
    # Two 2-step sequences; the walk reward's terms are averaged per sequence.
    T = 4
    privileged = {k: np.zeros(T) for k in ("vx", "vy", "yaw_rate", "roll", "pitch")}
    privileged["vx"] = np.array([0.0, 0.0, 0.2, 0.2])
    names = ("torso_velocity_forward", "feet_swing_forward", "upright", "rotation_gate")
    terms = {n: np.zeros(T) for n in names}
    terms["torso_velocity_forward"] = np.array([0.04, 0.02, 0.1, 0.3])
    rows = probe.sequence_rows(privileged, np.ones(T), "walk_forward", "daisy4", 2, terms)
    assert [r["vx"] for r in rows] == pytest.approx([0.0, 0.2])
    assert rows[0]["terms"]["torso_velocity_forward"] == pytest.approx(0.03)  # paid, not moving
    assert rows[1]["terms"]["torso_velocity_forward"] == pytest.approx(0.2)
    assert list(rows[0]["terms"]) == list(names)
    line = probe.table_row("sampled", 0, rows[0])
    assert line.endswith(
        "torso_velocity_forward +0.030, feet_swing_forward +0.000, "
        "upright +0.000, rotation_gate +0.000 |"
    )
