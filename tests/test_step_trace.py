"""benchmarks/step_trace.py: stream events read from a hand-written trace, summed by hand."""

import pathlib
import sys

import pytest
from jax.profiler import ProfileData

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "benchmarks"))

import step_trace as st  # noqa: E402

# A GPU plane with two streams and a derived "XLA Ops" line that repeats one kernel, plus a host
# plane. Times in ps from each line's timestamp (ns): stream 13 at 1000 ns runs fusion_a for
# 2000 ns at 1000 and copy_b for 1000 ns at 4000; stream 14 at 2000 ns runs fusion_a for 2000 ns
# at 2000 (overlapping the first one by 1000 ns).
TRACE = """
planes {
  id: 1
  name: "/device:GPU:0"
  lines { id: 1 name: "Stream #13(Compute)" timestamp_ns: 1000
    events { metadata_id: 1 offset_ps: 0 duration_ps: 2000000 }
    events { metadata_id: 2 offset_ps: 3000000 duration_ps: 1000000 } }
  lines { id: 2 name: "Stream #14(MemcpyD2D)" timestamp_ns: 2000
    events { metadata_id: 1 offset_ps: 0 duration_ps: 2000000 } }
  lines { id: 3 name: "XLA Ops" timestamp_ns: 1000
    events { metadata_id: 1 offset_ps: 0 duration_ps: 2000000 } }
  event_metadata { key: 1 value { id: 1 name: "fusion_a" } }
  event_metadata { key: 2 value { id: 2 name: "copy_b" } }
}
planes {
  id: 2
  name: "/host:CPU"
  lines { id: 1 name: "python" timestamp_ns: 0
    events { metadata_id: 1 offset_ps: 0 duration_ps: 9000000 } }
  event_metadata { key: 1 value { id: 1 name: "run" } }
}
"""


def test_device_events_reads_stream_lines_only():
    events, planes = st.device_events(ProfileData.from_text_proto(TRACE))
    assert planes == ["/device:GPU:0"]
    got = sorted((e.name, e.start_ns, e.duration_ns) for e in events)
    assert got == [("copy_b", 4000.0, 1000.0), ("fusion_a", 1000.0, 2000.0),
                   ("fusion_a", 2000.0, 2000.0)]  # fmt: skip


def test_no_gpu_plane():
    host_only = TRACE[TRACE.index("planes {\n  id: 2") :]
    events, planes = st.device_events(ProfileData.from_text_proto(host_only))
    assert events == [] and planes == []
    assert st.summarise(events, steps=4, wall_ms=1.0)["kernels"] == 0.0


def test_union_counts_overlap_once():
    # [1000, 3000) and [2000, 4000) overlap by 1000; [4000, 5000) touches: 4000 in all.
    assert st.union_ns([(2000, 4000), (1000, 3000), (4000, 5000)]) == 4000
    # A nested interval adds nothing; a later one adds its length.
    assert st.union_ns([(0, 10), (2, 3), (20, 25)]) == 15
    assert st.union_ns([]) == 0


def test_summarise_by_hand():
    events, _ = st.device_events(ProfileData.from_text_proto(TRACE))
    # Two control steps traced, 0.005 ms of wall time each.
    s = st.summarise(events, steps=2, wall_ms=0.005)
    assert s["kernels"] == 1.5  # 3 events / 2 steps
    assert s["busy_ms"] == pytest.approx(0.002)  # union 4000 ns / 2 steps = 2000 ns
    assert s["busy_share"] == pytest.approx(0.4)  # 0.002 / 0.005
    assert s["kernel_us"] == pytest.approx(5000 / 3 / 1000)  # 5000 ns over 3 events
    assert s["gap_us"] == pytest.approx((0.005 - 0.002) * 1000 / 1.5)  # 2 us per kernel
    # fusion_a: 2 launches, 4000 ns in all -> 1 per step, 0.002 ms per step; then copy_b.
    assert s["top"][0] == ("fusion_a", 1.0, pytest.approx(0.002))
    assert s["top"][1] == ("copy_b", 0.5, pytest.approx(0.0005))


def test_solver_trips_from_kernel_count():
    # kernel_count.py on the H100: 4,325 kernels at 1 trip, 10,295 at 4 -> 1,990 per trip.
    assert st.solver_trips(4325, base=4325, per_trip=1990) == 1.0
    assert st.solver_trips(10295, base=4325, per_trip=1990) == pytest.approx(4.0)
    assert st.solver_trips(7310, base=4325, per_trip=1990) == pytest.approx(2.5)


def test_parse_rejects_half_a_trip_model():
    with pytest.raises(SystemExit):
        st.parse(["--base", "4325"])
    with pytest.raises(SystemExit):
        st.parse(["--base", "4325", "--per-trip", "0"])
    args = st.parse(["--opt", "tolerance=1e-8", "--opt", "tolerance=1e-4"])
    assert args.opt == ["tolerance=1e-8", "tolerance=1e-4"] and args.batch == 15


def test_impl_is_named_in_every_row_and_warp_off_a_gpu_says_why():
    with pytest.raises(SystemExit):
        st.parse(["--impl", "cpp"])
    args = st.parse(["--impl", "warp", "--batch", "2"])
    s = {"kernels": 10, "busy_ms": 1.0, "busy_share": 0.5, "kernel_us": 0.1, "gap_us": 0.1}
    row = st.result_row(args, "shipped", 2.0, s, on_gpu=False)
    assert row[:4] == ["daisy4", 2, "warp", "shipped"]
    with pytest.raises(SystemExit, match="--impl warp: not run: Warp needs a CUDA GPU"):
        st.main(["--impl", "warp", "--batch", "2", "--steps", "1", "--no-write"])


def _ev(name, start, dur):
    return st.Event("Stream #13(Compute)", name, float(start), float(dur))


def test_kernel_kind_from_names():
    assert (
        st.kernel_kind("_linesearch_iterative_kernel__locals__kernel_e6d815de_cuda_kernel_forward")
        == "warp"
    )
    assert st.kernel_kind("sm90_xmma_gemm_f32f32_tf32f32_f32_tn_n_tilesize128x128x32") == "matmul"
    assert st.kernel_kind("nvjet_tst_64x8_64x16_4x1_v_bz_TNT") == "matmul"
    assert st.kernel_kind("memcpy32_post") == "copy"
    assert st.kernel_kind("loop_add_fusion_3") == "xla"
    assert st.kernel_kind("input_reduce_fusion") == "xla"


def test_by_kind_sums_by_hand():
    events = [_ev("a_cuda_kernel_forward", 0, 3000), _ev("b_cuda_kernel_forward", 3000, 1000),
              _ev("loop_fusion", 5000, 2000), _ev("memcpy32_post", 8000, 500)]  # fmt: skip
    got = st.by_kind(events, steps=2)
    # two Warp kernels, 4000 ns over 2 steps: 1 launch and 0.002 ms per step; no matmul row
    assert got == {"warp": (1.0, 0.002), "copy": (0.5, 0.00025), "xla": (0.5, 0.001)}
    assert list(got) == ["warp", "copy", "xla"]


def test_idle_gaps_by_hand():
    # [0, 1000) then a 500 ns gap; [1500, 2000) overlapped by [1800, 3000) (no gap); a 10,000 ns
    # gap before the second Warp launch at 13,000; one of 6,000 ns before the copy at 20,000.
    events = [_ev("w_cuda_kernel_forward", 13000, 1000), _ev("fusion_a", 0, 1000),
              _ev("fusion_b", 1500, 500), _ev("fusion_c", 1800, 1200),
              _ev("memcpy32_post", 20000, 100)]  # fmt: skip
    g = st.idle_gaps(events, steps=1, min_ns=5000)
    assert g["idle_ms"] == pytest.approx((500 + 10000 + 6000) / 1e6)
    assert g["long"] == 2 and g["long_ms"] == pytest.approx(16000 / 1e6)
    assert g["top"] == [("w_cuda_kernel_forward", 1.0, pytest.approx(0.01)),
                        ("memcpy32_post", 1.0, pytest.approx(0.006))]  # fmt: skip
    empty = st.idle_gaps([], steps=3)
    assert empty["idle_ms"] == 0 and empty["top"] == []


def test_trace_tables_name_kinds_and_gaps():
    text = st.trace_tables([["shipped", "warp", 100.0, 3.0]], [["shipped", 1.0, 11.0, 0.5]])
    assert "| shipped | warp | 100 | 3 |" in text and "| shipped | 1 | 11 | 0.5 |" in text
    assert st.trace_tables([], []) == ""


def test_warp_opt_parses_field_int_and_needs_warp():
    assert st.parse_warp_opt("graph_conditional=0") == ("graph_conditional", 0)
    assert st.parse_warp_opt(" ccd_iterations = 12") == ("ccd_iterations", 12)
    for bad in ("graph_conditional", "=1", "graph_conditional=off"):
        with pytest.raises(ValueError, match="expected FIELD=INT"):
            st.parse_warp_opt(bad)
    with pytest.raises(SystemExit):
        st.parse(["--warp-opt", "graph_conditional=0"])  # --impl jax: no Warp options
    with pytest.raises(SystemExit):
        st.parse(["--impl", "warp", "--warp-opt", "graph_conditional"])
    args = st.parse(["--impl", "warp", "--warp-opt", "graph_conditional=0"])
    assert args.warp_opt == ["graph_conditional=0"]


def test_refresh_forward_swaps_the_refresh_for_a_whole_forward_and_restores_it():
    import jax
    import jax.numpy as jnp

    from hebijax import creatures
    from hebijax import env as henv

    shipped = henv._refresh
    c = creatures.load("daisy4")
    data = c.make_data().replace(qpos=jnp.asarray(c.spec.init_qpos, jnp.float32))
    with st.forward_refresh():
        assert henv._refresh is not shipped
        out = jax.jit(lambda d: henv._refresh(c, c.mjx_model, d))(data)
    assert henv._refresh is shipped
    # a whole forward: the constraint solve ran (contacts of the resting pose), as the
    # shipped refresh (kinematics and com frames only) does not
    assert float(jnp.abs(out.qfrc_constraint).max()) > 0
    light = jax.jit(lambda d: shipped(c, c.mjx_model, d))(data)
    assert float(jnp.abs(light.qfrc_constraint).max()) == 0
    assert st.parse(["--refresh-forward"]).refresh_forward


def test_jax_refresh_context_turns_the_variant_on_for_its_block_only():
    from hebijax import env as henv

    assert not henv.JAX_REFRESH_UNDER_WARP  # off by default
    with st.jax_refresh():
        assert henv.JAX_REFRESH_UNDER_WARP
    assert not henv.JAX_REFRESH_UNDER_WARP
    assert st.parse(["--jax-refresh"]).jax_refresh
