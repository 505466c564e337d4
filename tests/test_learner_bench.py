"""benchmarks/learner.py: the roofline by hand, XLA's counts and the table of a tiny learner."""

import dataclasses
import importlib.util
import math
import pathlib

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
        "gflop_per_update": 40.0,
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
        assert math.isclose(
            row["flop_per_byte"], row["gflop_per_update"] / row["gb_per_update"], rel_tol=1e-9
        )
    assert two["gflop_per_update"] > 1.5 * one["gflop_per_update"]
    assert "| 2 |" in bench.cost_table([one, two])


def test_memory_rate_is_a_finite_positive_rate():
    assert 0 < bench.memory_rate(1, reps=2) < math.inf
