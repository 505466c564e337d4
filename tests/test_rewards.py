"""Tests of hebijax.rewards: hand-computed values, symmetries, batching, errors (CPU, fast)."""

import functools
import math

import hypothesis.extra.numpy as hnp
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hebijax import rewards as R
from hebijax import tasks

DT = 0.025


def make_proprio(feet, feet_prev=None, roll=0.0, pitch=0.0, gyro=(0.0, 0.0, 0.0), target=(0, 0)):
    """A Proprio from numbers; feet [n, j, 3] (feet_prev defaults to feet: nothing moves)."""
    feet = jnp.asarray(feet, jnp.float32)
    feet_prev = feet if feet_prev is None else jnp.asarray(feet_prev, jnp.float32)
    return R.Proprio(
        roll=jnp.float32(roll),
        pitch=jnp.float32(pitch),
        gyro=jnp.asarray(gyro, jnp.float32),
        feet=feet,
        feet_prev=feet_prev,
        dt=jnp.float32(DT),
        target=jnp.asarray(target, jnp.float32),
    )


def level_feet(n=4, z=-0.3):
    """n feet on a square-ish ring, one point each, all at height z. [n, 1, 3]"""
    angles = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.stack([0.3 * np.cos(angles), 0.3 * np.sin(angles), np.full(n, z)], -1)[:, None]


def test_precision_cost_hand_values():
    # tanh(|0.4 * atanh(√0.95)/0.4|)² = tanh(atanh(√0.95))² = (√0.95)² = 0.95
    assert float(R.precision_cost(0.4, 0.0, 0.4)) == pytest.approx(0.95, abs=1e-6)
    # symmetric about the target: v = 1 - 0.4 = 0.6 from target 1.0 gives 0.95 too
    assert float(R.precision_cost(0.6, 1.0, 0.4)) == pytest.approx(0.95, abs=1e-6)
    # at the target tanh(0)² = 0
    assert float(R.precision_cost(0.3, 0.3, 0.4)) == 0.0
    # v = 0.2, m = 0.4: w·v = atanh(√0.95)/2 = 2.17827/2 = 1.08914;
    # tanh(1.08914)² = 0.79656² = 0.63451
    assert float(R.precision_cost(0.2, 0.0, 0.4)) == pytest.approx(0.63451, abs=1e-4)


def test_upright_hand_values():
    # level: 1 - tanh(0)² = 1
    assert float(R.upright(make_proprio(level_feet()))) == 1.0
    # roll 0.24, pitch 0.32: tilt = √(0.0576 + 0.1024) = 0.4, so 1 - 0.95 = 0.05
    p = make_proprio(level_feet(), roll=0.24, pitch=0.32)
    assert float(R.upright(p)) == pytest.approx(0.05, abs=1e-5)


def test_stand_upright_level_still_is_one():
    # r_rot(r_still + r_up) = r_rot(0 + 1) with k = 1 - tanh(0)² = 1: min(1, 1) = 1
    assert float(R.task_reward("stand_upright", make_proprio(level_feet()))) == 1.0


def test_rotation_gate_at_half_rad_per_s():
    p = make_proprio(level_feet(), gyro=(0.3, -0.2, 0.5))
    # k = 1 - c_prec(0.5, 0, 0.5) = 1 - 0.95 = 0.05 (only g_z matters)
    assert float(R.rotation_gate(p, 1.0)) == pytest.approx(0.05, abs=1e-6)
    # r = 2: min(0.05·2, 2) = 0.1; r = -1: min(-0.05, -1) = -1 (penalties are not gated)
    assert float(R.rotation_gate(p, 2.0)) == pytest.approx(0.1, abs=1e-6)
    assert float(R.rotation_gate(p, -1.0)) == pytest.approx(-1.0, abs=1e-6)
    # gyro_z = -0.5 gates the same: |.| in c_prec
    p_neg = make_proprio(level_feet(), gyro=(0.0, 0.0, -0.5))
    assert float(R.rotation_gate(p_neg, 1.0)) == pytest.approx(0.05, abs=1e-6)
    # StandUpright level and still but spinning at 0.5 rad/s: min(0.05·1, 1) = 0.05
    assert float(R.task_reward("stand_upright", p)) == pytest.approx(0.05, abs=1e-6)


def test_still_hand_value():
    # stand foot (lowest) moves by (-0.0075, -0.01) in 0.025 s: δf_a = (-0.3, -0.4) m/s,
    # v_xy = (0.3, 0.4), r_still = -√(0.09 + 0.16) = -0.5
    feet = level_feet(3)
    feet[1:, 0, 2] += 0.02
    prev = feet.copy()
    prev[0, 0, :2] += (0.0075, 0.01)
    p = make_proprio(feet, prev)
    assert float(R.still(p)) == pytest.approx(-0.5, abs=1e-4)
    np.testing.assert_allclose(R.torso_velocity_xy(p), [0.3, 0.4], atol=1e-4)
    # StandUpright = r_rot(-0.5 + 1) = 0.5 (k = 1)
    assert float(R.task_reward("stand_upright", p)) == pytest.approx(0.5, abs=1e-4)


def walking_proprio():
    """Foot 1 on the ground moves back at 0.2 m/s; foot 2 swings forward at 0.2 m/s in F_H.

    Each foot has two points; foot 1's lowest point at t (index 1) is the higher one at t - dt,
    so the velocity must use the point index chosen at t.
    """
    feet = np.zeros((4, 2, 3))
    feet[:, 0] = level_feet(4, z=-0.28)[:, 0]
    feet[:, 1] = level_feet(4, z=-0.28)[:, 0] + (0.0, 0.0, 0.01)  # higher point
    feet[0, 1, 2] = -0.30  # foot 1: point 1 lowest at t, stand foot (others at -0.28)
    prev = feet.copy()
    prev[0, 1, 2] = -0.27  # at t - dt point 1 was not the lowest of foot 1
    prev[:, :, 0] += 0.005  # every foot was 5 mm further forward: δf = -0.2 m/s ...
    prev[1, :, 0] -= 0.010  # ... except foot 2, 5 mm further back: δf = +0.2 m/s
    return make_proprio(feet, prev)


def test_walk_forward_hand_value():
    p = walking_proprio()
    # δf_a = (0 - 0.005)/0.025 = -0.2, so v_xy = (0.2, 0); r_torso = r_rot(0.2) = 0.2 (k = 1)
    np.testing.assert_allclose(R.torso_velocity_xy(p), [0.2, 0.0], atol=1e-5)
    assert float(R.torso_velocity(p, (1.0, 0.0))) == pytest.approx(0.2, abs=1e-5)
    # v_swing = δf_i + δT: foot 2: 0.2 + 0.2 = 0.4; feet 1, 3, 4: -0.2 + 0.2 = 0
    # r_feet = r_rot(0.4 / 4) = 0.1
    assert float(R.feet_swing(p, (1.0, 0.0))) == pytest.approx(0.1, abs=1e-5)
    # Walk = 0.2 + 0.5·0.1 + 0.1·1 = 0.35
    assert float(R.task_reward("walk_forward", p)) == pytest.approx(0.35, abs=1e-5)
    # backward: -0.2 + 0.5·(-0.1) + 0.1 = -0.15; left/right: 0 + 0 + 0.1 = 0.1
    assert float(R.task_reward("walk_backward", p)) == pytest.approx(-0.15, abs=1e-5)
    assert float(R.task_reward("walk_left", p)) == pytest.approx(0.1, abs=1e-5)
    assert float(R.task_reward("walk_right", p)) == pytest.approx(0.1, abs=1e-5)


def switch_step_proprio(stand_foot="lowest_at_t"):
    """A stand-foot switch step: foot 1 (the stand foot at t - dt) lifts 5 mm while it slides
    back 2.5 mm; foot 2 lands 15 mm lower, still moving back 5 mm; feet 3, 4 stay put."""
    prev = level_feet(4, z=-0.28)
    prev[0, 0, 2], prev[1, 0, 2] = -0.300, -0.285
    feet = prev.copy()
    feet[0, 0] += (-0.0025, 0.0, 0.005)  # foot 1: -0.300 -> -0.295, δf_x = -0.1 m/s
    feet[1, 0] += (-0.0050, 0.0, -0.015)  # foot 2: -0.285 -> -0.300, δf_x = -0.2 m/s
    return make_proprio(feet, prev).replace(stand_foot=stand_foot)


def test_stand_foot_readings_on_a_switch_step():
    # lowest_at_t (the paper): a = foot 2 (-0.300 at t), δT = -δf_2 = (0.2, 0)
    p = switch_step_proprio()
    np.testing.assert_allclose(R.torso_velocity_xy(p), [0.2, 0.0], atol=1e-5)
    # lowest_over_step: max heights foot 1 -0.295, foot 2 -0.285, feet 3, 4 -0.28 -> foot 1,
    # δT = -δf_1 = (0.1, 0)
    q = switch_step_proprio("lowest_over_step")
    np.testing.assert_allclose(R.torso_velocity_xy(q), [0.1, 0.0], atol=1e-5)
    # r_feet uses the same foot: v_swing_i = δf_i - δf_1 = (0, -0.1, 0.1, 0.1), mean 0.025
    assert float(R.feet_swing(q, (1.0, 0.0))) == pytest.approx(0.025, abs=1e-5)
    # walk = 0.1 + 0.5·0.025 + 0.1·1 = 0.2125; the paper's reading: v_swing_i = δf_i + 0.2 =
    # (0.1, 0, 0.2, 0.2), mean 0.125, so 0.2 + 0.5·0.125 + 0.1 = 0.3625
    assert float(R.task_reward("walk_forward", q)) == pytest.approx(0.2125, abs=1e-5)
    assert float(R.task_reward("walk_forward", p)) == pytest.approx(0.3625, abs=1e-5)
    # r_lift keeps the paper's a (foot 2 at -0.300): foot 1 is 5 mm up, 0.005 / 0.05 = 0.1
    assert float(R.lift(q, 1)) == pytest.approx(0.1, abs=1e-4)


@pytest.mark.parametrize("task", ["stand_upright", "walk_forward", "walk_left", "lift_foot_2"])
def test_stand_foot_readings_agree_without_a_switch(task):
    p = walking_proprio()
    p = p.replace(feet_prev=p.feet_prev.at[0, 1, 2].set(-0.295))  # foot 1 lowest at t - dt too
    q = p.replace(stand_foot="lowest_over_step")
    assert float(R.task_reward(task, q)) == pytest.approx(float(R.task_reward(task, p)), abs=1e-6)


def test_walk_forward_gated_by_rotation():
    p = walking_proprio().replace(gyro=jnp.asarray([0.0, 0.0, 0.5], jnp.float32))
    # k = 0.05: 0.05·0.2 + 0.5·(0.05·0.1) + 0.1·1 = 0.01 + 0.0025 + 0.1 = 0.1125
    assert float(R.task_reward("walk_forward", p)) == pytest.approx(0.1125, abs=1e-5)


def test_lift_foot_three_cm():
    feet = level_feet(4, z=-0.30)
    feet[1, 0, 2] = -0.27  # foot 2 is 3 cm above the others
    p = make_proprio(feet)
    # h = -0.27 - (-0.30) = 0.03; r_lift = min(1, 0.03/0.05) = 0.6
    assert float(R.lift(p, 2)) == pytest.approx(0.6, abs=1e-5)
    # LiftFoot_2 = r_rot(0.6 + 0.1·0 + 0.1·1) = 0.7
    assert float(R.task_reward("lift_foot_2", p)) == pytest.approx(0.7, abs=1e-5)
    # the paper's literal min(1, h) (h_lift = 1): 0.03 + 0.1 = 0.13
    assert float(R.task_reward("lift_foot_2", p, h_lift=1.0)) == pytest.approx(0.13, abs=1e-5)
    # foot 1 is a lowest foot: h = 0, reward 0 + 0.1 = 0.1
    assert float(R.task_reward("lift_foot_1", p)) == pytest.approx(0.1, abs=1e-5)
    # 10 cm up saturates: min(1, 0.1/0.05) = 1, reward 1.1
    feet[1, 0, 2] = -0.20
    assert float(R.task_reward("lift_foot_2", make_proprio(feet))) == pytest.approx(1.1, abs=1e-5)


def test_turn_hand_values():
    p = make_proprio(level_feet(), gyro=(0.0, 0.0, 0.3))
    # left: 1·0.3 + 0.1·1 = 0.4; right: -1·0.3 + 0.1 = -0.2 (no rotation gate on Turn)
    assert float(R.task_reward("turn_left", p)) == pytest.approx(0.4, abs=1e-6)
    assert float(R.task_reward("turn_right", p)) == pytest.approx(-0.2, abs=1e-6)


@pytest.mark.parametrize(
    ("target", "expected"),
    [
        ((0.0, 0.0), 1.0),  # d = 0: 1 - 0 = 1
        ((0.15, -0.2), 0.5),  # d = √(0.0225 + 0.04) = 0.25: 1 - 0.25/0.5 = 0.5
        ((0.0, 0.6), 0.0),  # d = 0.6: max(0, 1 - 1.2) = 0
    ],
)
def test_reach_target(target, expected):
    p = make_proprio(level_feet(), target=target)
    assert float(R.task_reward("reach_target", p)) == pytest.approx(expected, abs=1e-6)


def test_reward_terms_keys_and_values():
    p = walking_proprio()
    terms = R.reward_terms(p)
    expected = {"upright", "still", "rotation_gate", "reach"}
    expected |= {f"{t}_{d}" for t in ("torso_velocity", "feet_swing") for d in ("forward", "left")}
    expected |= {
        f"{t}_{d}" for t in ("torso_velocity", "feet_swing") for d in ("backward", "right")
    }
    expected |= {f"lift_{i}" for i in range(1, 5)}
    assert set(terms) == {f"reward/{k}" for k in expected}
    assert all(v.shape == () for v in terms.values())
    # same numbers as test_walk_forward_hand_value; still = -|(0.2, 0)| = -0.2
    assert float(terms["reward/torso_velocity_forward"]) == pytest.approx(0.2, abs=1e-5)
    assert float(terms["reward/feet_swing_forward"]) == pytest.approx(0.1, abs=1e-5)
    assert float(terms["reward/still"]) == pytest.approx(-0.2, abs=1e-5)
    assert float(terms["reward/rotation_gate"]) == 1.0
    # feet 2..4 lowest points at -0.28 vs stand foot -0.30: h = 0.02, 0.02/0.05 = 0.4
    assert float(terms["reward/lift_2"]) == pytest.approx(0.4, abs=1e-5)


def test_every_valid_task_has_a_finite_reward():
    p = walking_proprio()
    names = tasks.valid_tasks(4)
    r = R.task_rewards(names, p)
    assert r.shape == (len(names),)
    assert bool(jnp.all(jnp.isfinite(r)))


def random_proprio(key, n, j):
    k = jax.random.split(key, 5)
    feet = jax.random.uniform(k[0], (n, j, 3), minval=-0.4, maxval=0.4)
    return R.Proprio(
        roll=jax.random.uniform(k[1], (), minval=-0.5, maxval=0.5),
        pitch=jax.random.uniform(k[2], (), minval=-0.5, maxval=0.5),
        gyro=jax.random.uniform(k[3], (3,), minval=-1.0, maxval=1.0),
        feet=feet,
        feet_prev=feet + jax.random.uniform(k[4], (n, j, 3), minval=-0.01, maxval=0.01),
        dt=jnp.float32(DT),
        target=feet[0, 0, :2],
    )


def test_task_rewards_jit_vmap_equals_per_task_calls(key):
    names = tasks.valid_tasks(4)
    batch = jax.vmap(lambda k: random_proprio(k, 4, 2))(jax.random.split(key, 5))
    batched = jax.jit(jax.vmap(functools.partial(R.task_rewards, names)))(batch)  # [B, K]
    assert batched.shape == (5, len(names))
    for b in range(5):
        p = jax.tree.map(lambda x, b=b: x[b], batch)
        single = np.array([float(R.task_reward(t, p)) for t in names])
        np.testing.assert_allclose(batched[b], single, rtol=1e-5, atol=1e-6)


# --- symmetries (hypothesis) -------------------------------------------------------------------

SHAPES = ((4, 1), (2, 8))
_ALL = {shape: tasks.valid_tasks(shape[0]) for shape in SHAPES}


@functools.cache
def _all_rewards_fn(n):
    return jax.jit(functools.partial(R.task_rewards, tasks.valid_tasks(n)))


def all_rewards(p):
    """{task: reward} for every valid task, through one jitted call per shape."""
    n = p.feet.shape[0]
    return dict(zip(tasks.valid_tasks(n), np.asarray(_all_rewards_fn(n)(p)), strict=True))


def rotate_xy(x, angle):
    """Rotate the x, y part of [..., 2 or 3] vectors by `angle` about z."""
    c, s = math.cos(angle), math.sin(angle)
    xy = np.stack([c * x[..., 0] - s * x[..., 1], s * x[..., 0] + c * x[..., 1]], -1)
    return np.concatenate([xy, x[..., 2:]], -1).astype(np.float32)


def rotated(p, angle):
    return p.replace(
        feet=jnp.asarray(rotate_xy(np.asarray(p.feet), angle)),
        feet_prev=jnp.asarray(rotate_xy(np.asarray(p.feet_prev), angle)),
        target=jnp.asarray(rotate_xy(np.asarray(p.target), angle)),
    )


def mirrored(p):
    """Reflection y -> -y: positions flip y, roll flips, body rates map to (-x, y, -z)."""
    flip = jnp.asarray([1.0, -1.0, 1.0], jnp.float32)
    return p.replace(
        feet=p.feet * flip,
        feet_prev=p.feet_prev * flip,
        target=p.target * flip[:2],
        roll=-p.roll,
        gyro=p.gyro * jnp.asarray([-1.0, 1.0, -1.0], jnp.float32),
    )


@st.composite
def proprios(draw):
    n, j = draw(st.sampled_from(SHAPES))
    elems = st.floats(-0.4, 0.4)
    feet = draw(hnp.arrays(np.float64, (n, j, 3), elements=elems))
    delta = draw(hnp.arrays(np.float64, (n, j, 3), elements=st.floats(-0.01, 0.01)))
    scalar = st.floats(-0.6, 0.6)
    gyro = draw(hnp.arrays(np.float64, (3,), elements=st.floats(-1.0, 1.0)))
    target = draw(hnp.arrays(np.float64, (2,), elements=st.floats(-0.6, 0.6)))
    return make_proprio(feet, feet + delta, draw(scalar), draw(scalar), gyro, target)


def _assert_close(a, b, keys):
    for k in keys:
        assert a[k] == pytest.approx(b[k], abs=2e-4), k


@settings(max_examples=40, deadline=None)
@given(p=proprios(), angle=st.floats(-math.pi, math.pi))
def test_rotation_about_z_leaves_yaw_invariant_tasks_unchanged(p, angle):
    base, rot = all_rewards(p), all_rewards(rotated(p, angle))
    invariant = [t for t in base if not t.startswith("walk_")]
    _assert_close(base, rot, invariant)


@settings(max_examples=40, deadline=None)
@given(p=proprios())
def test_quarter_turn_maps_walk_directions(p):
    base, rot = all_rewards(p), all_rewards(rotated(p, math.pi / 2))
    # +90°: motion along +x becomes +y, +y becomes -x, -x becomes -y, -y becomes +x
    mapping = {
        "walk_forward": "walk_left",
        "walk_left": "walk_backward",
        "walk_backward": "walk_right",
        "walk_right": "walk_forward",
    }
    for src, dst in mapping.items():
        assert rot[dst] == pytest.approx(base[src], abs=2e-4), (src, dst)


@settings(max_examples=40, deadline=None)
@given(p=proprios())
def test_mirror_swaps_left_and_right(p):
    base, mir = all_rewards(p), all_rewards(mirrored(p))
    swap = {"walk_left": "walk_right", "walk_right": "walk_left"}
    swap |= {"turn_left": "turn_right", "turn_right": "turn_left"}
    for src, dst in swap.items():
        assert mir[dst] == pytest.approx(base[src], abs=2e-4), (src, dst)
    same = [t for t in base if t not in swap]
    _assert_close(base, mir, same)


# --- errors -----------------------------------------------------------------------------------


def test_unknown_task_lists_valid_names():
    p = make_proprio(level_feet(4))
    with pytest.raises(ValueError, match=r"unknown task 'fly'.*stand_upright.*lift_foot_4"):
        R.task_reward("fly", p)


@pytest.mark.parametrize("task", ["lift_foot_5", "lift_foot_0", "lift_foot_01", "lift_foot_x"])
def test_foot_index_out_of_range(task):
    p = make_proprio(level_feet(4))
    with pytest.raises(ValueError, match=rf"unknown task '{task}'.*n_feet=4.*lift_foot_4'\)"):
        R.task_reward(task, p)


def test_bad_inputs():
    p = make_proprio(level_feet(4))
    with pytest.raises(ValueError, match="non-empty sequence"):
        R.task_rewards("stand_upright", p)
    with pytest.raises(ValueError, match="non-empty sequence"):
        R.task_rewards((), p)
    with pytest.raises(ValueError, match="h_lift must be > 0"):
        R.task_reward("lift_foot_1", p, h_lift=0.0)
    with pytest.raises(ValueError, match=r"stand_foot = 'lowest'.*lowest_at_t, lowest_over"):
        R.task_reward("stand_upright", p.replace(stand_foot="lowest"))
    batched = p.replace(feet=p.feet[None], feet_prev=p.feet_prev[None])
    with pytest.raises(ValueError, match=r"\[n, j, 3\].*vmap"):
        R.task_reward("stand_upright", batched)
