"""Tests of hebijax.tasks: registry, task sets, success criteria on hand-made sequences (CPU)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from hebijax import tasks

T = 400  # the paper's evaluation sequence


def sequence(n_feet=4, **overrides):
    """Privileged per-step records of a level robot standing still, with [T] overrides."""
    rec = {k: np.zeros(T) for k in ("vx", "vy", "yaw_rate", "roll", "pitch")}
    rec["height"] = np.full(T, 0.2)
    rec |= {f"foot_height_{i}": np.zeros(T) for i in range(1, n_feet + 1)}
    for k, v in overrides.items():
        rec[k] = np.broadcast_to(np.asarray(v, np.float64), (T,)).copy()
    return rec


def passes(task, rec, rewards=None, creature=None):
    # default: a mean intention reward of 0.9 (enough for StandUpright's reward bound)
    rewards = np.full(T, 0.9) if rewards is None else rewards
    return bool(tasks.success(task, tasks.sequence_stats(rec, rewards), creature))


# --- registry ---------------------------------------------------------------------------------


def test_valid_tasks_four_feet():
    assert tasks.valid_tasks(4) == (
        "stand_upright",
        "turn_left",
        "turn_right",
        "walk_forward",
        "walk_backward",
        "walk_left",
        "walk_right",
        "reach_target",
        "lift_foot_1",
        "lift_foot_2",
        "lift_foot_3",
        "lift_foot_4",
    )


def test_daisy3_has_no_lift_foot_1():
    valid = tasks.valid_tasks(3, "daisy3")
    assert "lift_foot_1" not in valid
    assert {"lift_foot_2", "lift_foot_3", "stand_upright"} <= set(valid)
    assert "lift_foot_1" in tasks.valid_tasks(3)  # only the named creature excludes it
    with pytest.raises(ValueError, match=r"'lift_foot_1' for creature 'daisy3'.*lift_foot_2"):
        tasks.validate_tasks(("stand_upright", "lift_foot_1"), 3, "daisy3")


def test_validate_task_sets():
    specs = tasks.validate_tasks(tasks.TASK_SETS["real_robot"], 4, "daisy4")
    assert [s.foot for s in specs] == [1, 2, 3, 4, 0, 0]
    assert [s.kind for s in specs] == ["lift"] * 4 + ["walk"] * 2
    # a biped has no lift_foot_3
    with pytest.raises(
        ValueError, match=r"unknown task 'lift_foot_3' for n_feet=2.*lift_foot_2'\)"
    ):
        tasks.validate_tasks(tasks.TASK_SETS["real_robot"], 2)
    for name in ("multi", "reach"):
        assert tasks.validate_tasks(tasks.task_set(name), 2, "florence")


def test_task_sets_are_the_papers():
    assert tasks.task_set("multi") == ("walk_forward", "walk_backward", "stand_upright")
    assert set(tasks.task_set("reach")) == {
        "reach_target",
        "walk_forward",
        "walk_backward",
        "stand_upright",
    }
    assert tasks.task_set("real_robot")[:4] == tuple(f"lift_foot_{i}" for i in range(1, 5))
    with pytest.raises(ValueError, match=r"unknown task set 'all'.*'multi'"):
        tasks.task_set("all")


def test_task_specs():
    assert tasks.TASKS["walk_left"].direction == (0.0, 1.0)
    assert tasks.TASKS["walk_right"].direction == (0.0, -1.0)
    assert tasks.TASKS["walk_backward"].direction == (-1.0, 0.0)
    assert tasks.TASKS["turn_right"].turn == -1.0
    assert tasks.task_spec("lift_foot_6", 6) == tasks.TaskSpec("lift_foot_6", "lift", foot=6)


def test_registry_errors():
    with pytest.raises(ValueError, match="duplicate tasks"):
        tasks.validate_tasks(("walk_forward", "walk_forward"), 4)
    with pytest.raises(ValueError, match="must not be empty"):
        tasks.validate_tasks((), 4)
    with pytest.raises(ValueError, match="n_feet must be a positive int"):
        tasks.valid_tasks(0)
    with pytest.raises(ValueError, match=r"unknown task 'walk_up'.*valid tasks: \('stand_upright'"):
        tasks.task_spec("walk_up", 4)


def test_thresholds_are_the_papers():
    th = tasks.THRESHOLDS
    assert th["walk_min_speed"] == 0.1
    assert th["turn_min_yaw_rate"] == 0.05
    assert th["lift_min_height"] == 0.01
    assert th["stand_max_speed"] == 0.05
    assert th["max_abs_roll_pitch"] == 0.4


# --- sequence statistics and success ---------------------------------------------------------


def test_sequence_stats_hand_values():
    vx = np.where(np.arange(T) % 2 == 0, 0.04, 0.20)  # mean (0.04 + 0.20)/2 = 0.12
    roll = np.zeros(T)
    roll[7] = -0.3  # max |roll| = 0.3
    rec = sequence(vx=vx, vy=-0.05, yaw_rate=0.02, roll=roll, pitch=0.1, foot_height_2=0.03)
    s = tasks.sequence_stats(rec, np.full(T, 0.5))
    assert float(s.mean_vx) == pytest.approx(0.12, abs=1e-6)
    assert float(s.mean_vy) == pytest.approx(-0.05, abs=1e-6)
    assert float(s.mean_yaw_rate) == pytest.approx(0.02, abs=1e-6)
    # mean |v|: half the steps √(0.04² + 0.05²) = 0.064031, half √(0.2² + 0.05²) = 0.206155;
    # mean = (0.064031 + 0.206155)/2 = 0.135093
    assert float(s.mean_speed) == pytest.approx(0.135093, abs=1e-5)
    np.testing.assert_allclose(s.mean_foot_height, [0.0, 0.03, 0.0, 0.0], atol=1e-7)
    assert float(s.max_abs_roll) == pytest.approx(0.3, abs=1e-7)
    assert float(s.max_abs_pitch) == pytest.approx(0.1, abs=1e-7)
    assert float(s.reward_sum) == pytest.approx(200.0, abs=1e-3)  # 400 · 0.5
    assert s.num_steps == T


@pytest.mark.parametrize(
    ("overrides", "task", "expected"),
    [
        ({"vx": 0.12}, "walk_forward", True),
        ({"vx": 0.08}, "walk_forward", False),
        ({"vx": 0.12}, "walk_backward", False),
        ({"vx": -0.12}, "walk_backward", True),
        ({"vy": 0.12}, "walk_left", True),
        ({"vy": 0.12}, "walk_right", False),
        ({"vy": -0.12}, "walk_right", True),
        ({"vy": 0.12}, "walk_forward", False),  # sideways speed is not forward speed
        ({"yaw_rate": 0.06}, "turn_left", True),
        ({"yaw_rate": 0.04}, "turn_left", False),
        ({"yaw_rate": 0.06}, "turn_right", False),
        ({"yaw_rate": -0.06}, "turn_right", True),
        ({"foot_height_2": 0.012}, "lift_foot_2", True),
        ({"foot_height_2": 0.008}, "lift_foot_2", False),
        ({"foot_height_2": 0.012}, "lift_foot_1", False),
        ({}, "stand_upright", True),
        ({"vx": 0.03, "vy": 0.03}, "stand_upright", True),  # |v| = 0.0424 <= 0.05
        ({"vx": 0.05, "vy": 0.02}, "stand_upright", False),  # |v| = 0.0539 > 0.05
    ],
)
def test_success_table(overrides, task, expected):
    assert passes(task, sequence(**overrides)) is expected


def test_stand_upright_uses_mean_speed_not_mean_velocity():
    # vx alternates ±0.1: mean vx = 0 but mean |v| = 0.1 > 0.05, so the robot is not still
    vx = np.where(np.arange(T) % 2 == 0, 0.1, -0.1)
    assert not passes("stand_upright", sequence(vx=vx))


def test_roll_or_pitch_spike_fails_every_task():
    good = {"vx": 0.2, "vy": 0.2, "yaw_rate": 0.1, **{f"foot_height_{i}": 0.05 for i in (1, 2)}}
    for angle in ("roll", "pitch"):
        spike = np.zeros(T)
        spike[123] = 0.5 * (-1) ** (angle == "roll")  # |0.5| > 0.4 at one step
        for task in ("walk_forward", "walk_left", "turn_left", "lift_foot_1", "lift_foot_2"):
            assert passes(task, sequence(**good))
            assert not passes(task, sequence(**good, **{angle: spike})), (task, angle)
        assert passes("stand_upright", sequence())
        assert not passes("stand_upright", sequence(**{angle: spike}))
        assert not passes("reach_target", sequence(**{angle: spike}), rewards=np.ones(T))


def test_attitude_bound_is_inclusive():
    # exactly 0.4 rad is allowed ("without exceeding ±0.4")
    assert passes("walk_forward", sequence(vx=0.12, roll=0.4, pitch=-0.4))
    assert not passes("walk_forward", sequence(vx=0.12, roll=0.401))


def test_stand_upright_also_needs_mean_reward_half():
    # Level and still, but the robot's own StandUpright reward is low (a collapsed robot whose
    # legs move): 0.49 per step fails, 0.5 passes (inclusive); 400 · 0.5 = 200 of 400.
    assert not passes("stand_upright", sequence(), rewards=np.full(T, 0.49))
    assert passes("stand_upright", sequence(), rewards=np.full(T, 0.5))
    assert tasks.THRESHOLDS["stand_min_mean_reward"] == 0.5


def test_reach_target_uses_mean_reward():
    # assumption (no paper threshold): mean reward >= 0.5
    assert passes("reach_target", sequence(), rewards=np.full(T, 0.6))
    assert not passes("reach_target", sequence(), rewards=np.full(T, 0.4))


@pytest.mark.parametrize(
    ("task", "metric", "mean_reward", "expected"),
    [
        ("walk_forward", 0.1, 0.0, True),  # inclusive: >= 0.1 m/s
        ("walk_forward", 0.0999, 0.9, False),
        ("walk_left", 0.12, 0.0, True),  # the metric is already the speed along v̂
        ("turn_right", 0.05, 0.0, True),
        ("turn_left", 0.049, 0.0, False),
        ("lift_foot_3", 0.01, 0.0, True),
        ("lift_foot_1", 0.0099, 0.0, False),
        ("stand_upright", 0.05, 0.5, True),  # |v| <= 0.05 and mean reward >= 0.5, inclusive
        ("stand_upright", 0.051, 0.9, False),
        ("stand_upright", 0.0, 0.49, False),
        ("reach_target", 0.6, 0.6, True),
        ("reach_target", 0.4, 0.4, False),
    ],
)
def test_criterion_met_from_metric_and_mean_reward(task, metric, mean_reward, expected):
    assert bool(tasks.criterion_met(tasks.parse_task(task), metric, mean_reward)) is expected


@pytest.mark.parametrize(
    ("task", "overrides", "metric"),
    [
        ("walk_backward", {"vx": -0.12, "vy": 0.3}, 0.12),
        ("walk_right", {"vy": -0.07}, 0.07),
        ("turn_right", {"yaw_rate": -0.06}, 0.06),
        ("lift_foot_2", {"foot_height_2": 0.012}, 0.012),
        ("stand_upright", {"vx": 0.03, "vy": 0.04}, 0.05),  # |v| = 0.05
    ],
)
def test_task_metric_hand_values_and_success_agrees(task, overrides, metric):
    stats = tasks.sequence_stats(sequence(**overrides), np.full(T, 0.9))
    spec = tasks.parse_task(task)
    assert float(tasks.task_metric(spec, stats)) == pytest.approx(metric, abs=1e-6)
    level = passes(task, sequence(**overrides))
    assert level is bool(tasks.criterion_met(spec, tasks.task_metric(spec, stats), 0.9))


def test_parse_task_knows_every_name_without_a_creature():
    assert tasks.parse_task("lift_foot_12") == tasks.TaskSpec("lift_foot_12", "lift", foot=12)
    assert tasks.parse_task("turn_left") is tasks.TASKS["turn_left"]
    for bad in ("lift_foot_0", "lift_foot_", "walk_up", 3):
        with pytest.raises(ValueError, match="unknown task.*lift_foot_<i>"):
            tasks.parse_task(bad)


def test_evaluate_returns_pass_and_accumulated_reward():
    rewards = np.linspace(0.0, 1.0, T)  # sum = 400 · 0.5 = 200
    passed, total = tasks.evaluate("walk_forward", sequence(vx=0.12), rewards)
    assert bool(passed)
    assert float(total) == pytest.approx(200.0, abs=1e-3)
    passed, total = tasks.evaluate("walk_forward", sequence(vx=0.08), rewards)
    assert not bool(passed)
    assert float(total) == pytest.approx(200.0, abs=1e-3)


def test_success_jit_vmap_over_sequences():
    # three sequences walking at 0.12, 0.08 and -0.12 m/s
    vx = np.array([0.12, 0.08, -0.12])[:, None] * np.ones((3, T))  # [B, T]
    rec = {k: np.broadcast_to(v, (3, T)) for k, v in sequence(vx=0.0).items()} | {"vx": vx}

    def fn(r, rew):
        s = tasks.sequence_stats(r, rew)
        return tasks.success("walk_forward", s), tasks.success("walk_backward", s)

    fwd, bwd = jax.jit(jax.vmap(fn))(rec, jnp.zeros((3, T)))
    assert fwd.tolist() == [True, False, False]
    assert bwd.tolist() == [False, False, True]


def test_sequence_errors():
    rec = sequence()
    del rec["yaw_rate"]
    with pytest.raises(ValueError, match=r"lacks \['yaw_rate'\]"):
        tasks.sequence_stats(rec, np.zeros(T))
    with pytest.raises(ValueError, match="one length"):
        tasks.sequence_stats(sequence(), np.zeros(T - 1))
    rec = sequence(n_feet=2)
    rec["foot_height_4"] = rec.pop("foot_height_2")
    with pytest.raises(ValueError, match=r"numbered 1..n, got \[1, 4\]"):
        tasks.sequence_stats(rec, np.zeros(T))
    with pytest.raises(ValueError, match=r"unknown task 'lift_foot_3' for n_feet=2"):
        passes("lift_foot_3", sequence(n_feet=2))
    with pytest.raises(ValueError, match=r"'lift_foot_1' for creature 'daisy3'"):
        passes("lift_foot_1", sequence(n_feet=3), creature="daisy3")
