"""benchmarks/learner.py: the roofline and the jaxpr's matmul FLOPs by hand, XLA's counts and the
table of a tiny learner."""

import dataclasses
import importlib.util
import math
import pathlib

import jax
import jax.numpy as jnp
import pytest

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "learner.py"
_SPEC = importlib.util.spec_from_file_location("learner_bench", _PATH)
bench = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(bench)


def test_roofline_is_the_lower_of_compute_and_memory():
    # 50 TFLOP/s of matmul, 1 TB/s of memory: the ridge is at 50 FLOP/byte.
    assert bench.roofline({"flop_per_byte": 10.0}, 50e12, 1e12) == 10e12  # memory-bound
    assert bench.roofline({"flop_per_byte": 100.0}, 50e12, 1e12) == 50e12  # compute-bound


def test_table_percentages_by_hand():
    row = {
        "lanes": 2,
        "update_ms": 4.0,
        "per_lane_ms": 2.0,
        "lane_updates_per_s": 500.0,
        "compile_s": 1.0,
        "matmul_gflop_per_update": 40.0,
        "gflop_per_update": 20.0,  # XLA's count: printed, not used for the rates
        "gb_per_update": 4.0,
        "flop_per_byte": 10.0,
        "tflops": 10.0,  # 40 GFLOP in 4 ms
    }
    peak = {"default": 100e12, "highest": 20e12, "memory": 2e12}
    last = bench.table([row], peak).splitlines()[-1]
    # 10 of 100 (default) and of 20 (highest) TFLOP/s; roofline min(100, 10 x 2) = 20 TFLOP/s
    assert last.endswith("| 10 | 10.0 / 50.0 | 50.0 |"), last


def test_cost_counts_of_a_tiny_update_are_positive_and_grow_with_lanes():
    config = bench.agent.AgentConfig(batch_size=2, replay_capacity=800, scheduler="sac_u")
    small = dict(policy_torso=(8,), policy_head=(8,), critic_torso=(8,), critic_head=(8,))
    config = dataclasses.replace(config, num_value_samples=2, segment_length=4, **small)
    env = bench.synthetic_env(6, 2, 2)
    one, two = (bench.cost_lanes(config, env, e) for e in (1, 2))
    for row in (one, two):
        assert row["gflop_per_update"] > 0 and row["gb_per_update"] > 0
        assert row["matmul_gflop_per_update"] > 0
        # the intensity: the jaxpr's matmul FLOPs per XLA byte
        intensity = row["matmul_gflop_per_update"] / row["gb_per_update"]
        assert math.isclose(row["flop_per_byte"], intensity, rel_tol=1e-9)
    assert two["gflop_per_update"] > 1.5 * one["gflop_per_update"]
    # the jaxpr count is exactly linear in the lanes (vmap adds a batch dimension to each matmul)
    assert math.isclose(
        two["matmul_gflop_per_update"], 2 * one["matmul_gflop_per_update"], rel_tol=1e-12
    )
    assert "| 2 |" in bench.cost_table([one, two])


def test_matmul_flops_of_a_two_layer_gradient_by_hand():
    # x [5, 8] @ w1 [8, 16] -> tanh -> @ w2 [16, 4]; the gradient with respect to w1 and w2.
    # Forward: 2*5*8*16 + 2*5*16*4 = 1280 + 640. Backward: dw2 = h^T g (640), dh = g w2^T (640),
    # dw1 = x^T dh (1280); no dx (x is not differentiated). Total 4480.
    def loss(ws, x):
        return jnp.sum(jnp.tanh(x @ ws[0]) @ ws[1])

    ws = (jnp.ones((8, 16)), jnp.ones((16, 4)))
    assert bench.matmul_flops(jax.grad(loss), ws, jnp.ones((5, 8))) == 4480.0


def test_matmul_flops_batch_scan_cond_and_jit_by_hand():
    a, b = jnp.ones((2, 3)), jnp.ones((3, 5))  # one product: 2*2*3*5 = 60 FLOPs
    batched = jnp.ones((7, 2, 3)), jnp.ones((7, 3, 5))
    assert bench.matmul_flops(jax.vmap(jnp.matmul), *batched) == 420.0  # 7 x 60
    # a static fori_loop is a scan: its body counts length times (3 x 2*2*4*4 = 192)
    w = jnp.ones((4, 4))
    loop = lambda y: jax.lax.fori_loop(0, 3, lambda _, z: z @ w, y)
    assert bench.matmul_flops(loop, jnp.ones((2, 4))) == 192.0
    # a cond counts its dearest branch (60 + 2*2*5*5 = 160, not the sum 220); a nested jit once
    dear = lambda x, y: (x @ y) @ jnp.ones((5, 5))
    branch = lambda p, x, y: jax.lax.cond(p, lambda: x @ y, lambda: dear(x, y))
    assert bench.matmul_flops(branch, True, a, b) == 160.0
    assert bench.matmul_flops(jax.jit(jnp.matmul), a, b) == 60.0


def test_matmul_flops_refuses_a_while_loop_over_matmuls():
    w = jnp.ones((4, 4))
    loop = lambda y: jax.lax.while_loop(lambda z: z.sum() < 1e6, lambda z: z @ w, y)
    with pytest.raises(ValueError, match="while loop"):
        bench.matmul_flops(loop, jnp.ones((2, 4)))
    # a while loop without matmuls is fine
    count = lambda y: jax.lax.while_loop(lambda z: z.sum() < 10, lambda z: z + 1, y)
    assert bench.matmul_flops(count, jnp.ones((2, 4))) == 0.0


def test_memory_rate_is_a_finite_positive_rate():
    assert 0 < bench.memory_rate(1, reps=2) < math.inf


def test_matmul_breakdown_by_shape_by_hand_and_sums_to_the_count():
    w1, w2 = jnp.ones((8, 16)), jnp.ones((16, 4))
    forward = lambda x: jnp.tanh(x @ w1) @ w2
    tally = bench.matmul_breakdown(forward, jnp.ones((5, 8)))
    assert tally == {"[5, 8] x [8, 16]": 1280.0, "[5, 16] x [16, 4]": 640.0}
    assert list(tally) == ["[5, 8] x [8, 16]", "[5, 16] x [16, 4]"]  # dearest first

    def loss(ws, x):
        return jnp.sum(jnp.tanh(x @ ws[0]) @ ws[1])

    args = ((w1, w2), jnp.ones((5, 8)))
    total = sum(bench.matmul_breakdown(jax.grad(loss), *args).values())
    assert total == bench.matmul_flops(jax.grad(loss), *args) == 4480.0
