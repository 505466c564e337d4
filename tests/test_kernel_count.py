"""benchmarks/kernel_count.py: kernels per call counted from optimized HLO text, by hand."""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "benchmarks"))

import kernel_count as kc  # noqa: E402

# A hand-written optimized module. Kernels: entry 2 fusions; `loop` (XLA knows 3 trips) with a
# body of a fusion and a copy and a condition of one fusion; `solve` (trip count unknown) with a
# body of 2 fusions and a condition of one; a conditional of a 1- and a 3-kernel branch; a call
# of one custom-call. The reducer and the fused computation run inside their kernels.
HLO = """HloModule jit_step, entry_computation_layout={(f32[4]{0})->f32[4]{0}}

%fused_computation (param_0.1: f32[4]) -> f32[4] {
  %param_0.1 = f32[4]{0} parameter(0)
  ROOT %multiply.0 = f32[4]{0} multiply(f32[4]{0} %param_0.1, f32[4]{0} %param_0.1)
}

%add_reducer (a: f32[], b: f32[]) -> f32[] {
  %a = f32[] parameter(0)
  %b = f32[] parameter(1)
  ROOT %add = f32[] add(f32[] %a, f32[] %b)
}

%loop_body (p: (s32[], f32[4])) -> (s32[], f32[4]) {
  %p = (s32[], f32[4]{0}) parameter(0)
  %gte.0 = s32[] get-tuple-element((s32[], f32[4]{0}) %p), index=0
  %gte.1 = f32[4]{0} get-tuple-element((s32[], f32[4]{0}) %p), index=1
  %fusion.1 = f32[4]{0} fusion(f32[4]{0} %gte.1), kind=kLoop, calls=%fused_computation
  %copy.1 = f32[4]{0} copy(f32[4]{0} %fusion.1)
  ROOT %tuple.1 = (s32[], f32[4]{0}) tuple(s32[] %gte.0, f32[4]{0} %copy.1)
}

%loop_cond (p.1: (s32[], f32[4])) -> pred[] {
  %p.1 = (s32[], f32[4]{0}) parameter(0)
  ROOT %fusion.2 = pred[] fusion((s32[], f32[4]{0}) %p.1), kind=kLoop, calls=%fused_computation
}

%solve_body (q: (s32[], f32[4])) -> (s32[], f32[4]) {
  %q = (s32[], f32[4]{0}) parameter(0)
  %fusion.3 = f32[4]{0} fusion((s32[], f32[4]{0}) %q), kind=kLoop, calls=%fused_computation
  %fusion.4 = f32[4]{0} fusion(f32[4]{0} %fusion.3), kind=kInput, calls=%fused_computation
  ROOT %tuple.2 = (s32[], f32[4]{0}) tuple(s32[] %c, f32[4]{0} %fusion.4)
}

%solve_cond (q.1: (s32[], f32[4])) -> pred[] {
  %q.1 = (s32[], f32[4]{0}) parameter(0)
  ROOT %reduce.1 = pred[] reduce(f32[4]{0} %x, f32[] %zero), dimensions={0}, to_apply=%add_reducer
}

%small_branch (r: f32[4]) -> f32[4] {
  %r = f32[4]{0} parameter(0)
  ROOT %fusion.5 = f32[4]{0} fusion(f32[4]{0} %r), kind=kLoop, calls=%fused_computation
}

%big_branch (r.1: f32[4]) -> f32[4] {
  %r.1 = f32[4]{0} parameter(0)
  %fusion.6 = f32[4]{0} fusion(f32[4]{0} %r.1), kind=kLoop, calls=%fused_computation
  %dot.1 = f32[4]{0} dot(f32[4]{0} %fusion.6, f32[4]{0} %fusion.6)
  ROOT %fusion.7 = f32[4]{0} fusion(f32[4]{0} %dot.1), kind=kLoop, calls=%fused_computation
}

%callee (s: f32[4]) -> f32[4] {
  %s = f32[4]{0} parameter(0)
  ROOT %custom-call.1 = f32[4]{0} custom-call(f32[4]{0} %s), custom_call_target="__cublas$gemm"
}

ENTRY %main.9 (Arg_0.1: f32[4]) -> f32[4] {
  %Arg_0.1 = f32[4]{0} parameter(0)
  %constant.1 = s32[] constant(0)
  %fusion.8 = f32[4]{0} fusion(f32[4]{0} %Arg_0.1), kind=kLoop, calls=%fused_computation
  %tuple.3 = (s32[], f32[4]{0}) tuple(s32[] %constant.1, f32[4]{0} %fusion.8)
  %while.1 = (s32[], f32[4]{0}) while((s32[], f32[4]{0}) %tuple.3), condition=%loop_cond, body=%loop_body, backend_config={"known_trip_count":{"n":"3"}}
  %while.2 = (s32[], f32[4]{0}) while((s32[], f32[4]{0}) %while.1), condition=%solve_cond, body=%solve_body
  %gte.9 = f32[4]{0} get-tuple-element((s32[], f32[4]{0}) %while.2), index=1
  %conditional.1 = f32[4]{0} conditional(pred[] %p, f32[4]{0} %gte.9, f32[4]{0} %gte.9), branch_computations={%small_branch, %big_branch}
  %call.1 = f32[4]{0} call(f32[4]{0} %conditional.1), to_apply=%callee
  ROOT %fusion.9 = f32[4]{0} fusion(f32[4]{0} %call.1), kind=kLoop, calls=%fused_computation
}
"""  # noqa: E501


def test_hand_written_module_counts_by_hand():
    c = kc.count_hlo(HLO, unknown_trips=5)
    # entry 2 fusions; known loop 3 x (fusion + copy) + 4 condition tests x 1;
    # unknown loop 5 x 2 + 6 x 1; conditional: the big branch's 3 + 1 for the select; call 1
    assert c.kernels == 2 + (3 * 2 + 4 * 1) + (5 * 2 + 6 * 1) + (3 + 1) + 1
    assert c.unknown_loops == 1
    assert c.predicate_reads == 6
    assert c.by_opcode["copy"] == 3
    assert c.by_opcode["reduce"] == 6
    assert c.by_opcode["custom-call"] == 1
    assert c.by_opcode["dot"] == 1


def test_unknown_trips_scale_only_the_unknown_loop():
    one, two = kc.count_hlo(HLO, 1), kc.count_hlo(HLO, 2)
    assert two.kernels - one.kernels == 2 + 1  # one more body (2) and one more test (1)


def test_types_with_nested_parens_are_skipped_to_the_opcode():
    inst = kc.parse_instruction(
        "  %w = ((s32[], f32[2]{0}), pred[]) while(((s32[], f32[2]{0}), pred[]) %t), "
        "condition=%c, body=%b"
    )
    assert inst.opcode == "while" and "body=%b" in inst.attrs
    assert kc.parse_instruction("  ROOT x.1 = f32[] add(f32[] a, f32[] b)").opcode == "add"


def test_a_compiled_jax_loop_is_counted_per_trip():
    import jax
    import jax.numpy as jnp

    def f(x):
        x = jax.lax.fori_loop(0, 7, lambda i, v: jnp.sin(v) * 1.5 + i, x)  # known length
        return jax.lax.while_loop(lambda v: jnp.sum(v) < 100.0, lambda v: v * 2.0 + 1.0, x)

    text = jax.jit(f).lower(jnp.ones(8)).compile().as_text()
    a, b = kc.count_hlo(text, 1), kc.count_hlo(text, 2)
    assert a.unknown_loops == 1 and a.predicate_reads == 2
    # one more trip of the while loop: its body (v * 2 + 1, one fusion) and one more test of
    # its condition (sum < 100, one fusion)
    assert b.kernels - a.kernels == 2
    # the fori_loop's 7 known trips (at least one kernel each, and 8 tests of i < 7) are not
    # scaled by the unknown-trip setting: what is left after the while loop's 1 + 2 kernels
    assert a.kernels - 3 >= 7 + 8


def test_zero_size_results_are_counted_apart():
    # one zero-size copy added to the hand-written entry: counted in `kernels` and again in
    # `zero_size`; the module's other results all have elements
    text = HLO.replace(
        "  ROOT %fusion.9 =",
        "  %copy.9 = f32[15,0]{1,0} copy(f32[15,0]{1,0} %empty)\n  ROOT %fusion.9 =",
    )
    base, c = kc.count_hlo(HLO, 5), kc.count_hlo(text, 5)
    assert c.kernels == base.kernels + 1 and base.zero_size == 0 and c.zero_size == 1
    assert kc.parse_instruction("  %e = s32[0,2]{1,0} copy(s32[0,2]{1,0} %x)").empty
    assert not kc.parse_instruction("  %t = (f32[0], f32[2]) tuple(f32[0] %a, f32[2] %b)").empty
    assert not kc.parse_instruction("  %s = f32[] add(f32[] %a, f32[] %b)").empty
    assert not kc.parse_instruction("  %v = f32[10,20]{1,0} copy(f32[10,20]{1,0} %a)").empty


def test_warp_off_a_gpu_needs_the_cpu_flag():
    import jax
    import pytest

    if jax.default_backend() == "gpu":
        pytest.skip("on a GPU --impl warp runs without the flag")
    with pytest.raises(SystemExit):
        kc.main(["--impl", "warp", "--no-write"])
