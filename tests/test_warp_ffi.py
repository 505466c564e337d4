"""hebijax.warp_ffi: the fast entry's key equals Warp's own, its fallbacks reach Warp's handler.

The GPU path itself (a launch of Warp's cached graph) runs only on a card; here the call frame,
the runtime and the capture are ctypes and stand-ins, so the key, the lookup and the launch
arguments are checked without CUDA."""

import collections
import ctypes
import types
from unittest import mock

import numpy as np
import pytest

from hebijax import warp_ffi

wffi = pytest.importorskip("warp._src.jax.ffi")
xla_ffi = pytest.importorskip("warp._src.jax.xla_ffi")


class _Record(ctypes.Structure):
    """XLA's CallFrame::Buffer: a std::vector of dims (3 words), then the XLA_FFI_Buffer."""

    _fields_ = (("dims", ctypes.c_uint64 * 3), ("buffer", xla_ffi.XLA_FFI_Buffer))


def _frame_buffers(addresses):
    """Records in one array, as XLA lays them out, and the pointer array to their structs."""
    n = len(addresses)
    records = (_Record * n)()
    for i, a in enumerate(addresses):
        records[i].buffer.data = a
        records[i].dims[:] = (7, 7, 7)
    buffer_offset = _Record.buffer.offset
    pointers = (ctypes.c_void_p * n)(
        *[ctypes.addressof(records[i]) + buffer_offset for i in range(n)]
    )
    return records, pointers


def _warp_key(device, call_id, pointers, in_idx, out_pointers, out_idx):
    """Warp 1.18's own key: one ctypes read per buffer (ffi.py, graph mode WARP)."""
    ins = ctypes.cast(pointers, ctypes.POINTER(ctypes.POINTER(xla_ffi.XLA_FFI_Buffer)))
    outs = ctypes.cast(out_pointers, ctypes.POINTER(ctypes.POINTER(xla_ffi.XLA_FFI_Buffer)))
    ip = [ins[i].contents.data for i in in_idx]
    op = [outs[i].contents.data for i in out_idx]
    return hash((device, call_id, *ip, *op))


def test_buffer_addresses_reads_every_struct_at_once():
    addresses = [0x7F00_0000_0000 + 4096 * i for i in range(7)]
    records, pointers = _frame_buffers(addresses)  # 72 bytes apart, as in jax 0.11's XLA
    offset = warp_ffi._data_offset()
    got = warp_ffi.buffer_addresses(ctypes.addressof(pointers), 7, offset)
    assert got.tolist() == addresses
    one = warp_ffi.buffer_addresses(ctypes.addressof(pointers), 1, offset)
    assert one.tolist() == addresses[:1]
    assert warp_ffi.buffer_addresses(0, 0, offset).shape == (0,)


def test_buffer_addresses_refuses_structs_out_of_order():
    records, pointers = _frame_buffers([1, 2, 3])
    shuffled = (ctypes.c_void_p * 3)(*[pointers[i] for i in (0, 2, 1)])
    offset = warp_ffi._data_offset()
    warp_ffi.LAYOUT_SEEN.clear()
    assert warp_ffi.buffer_addresses(ctypes.addressof(shuffled), 3, offset) is None
    assert warp_ffi.LAYOUT_SEEN == [144, -72]  # what the report shows of an uneven layout
    backwards = (ctypes.c_void_p * 2)(pointers[1], pointers[0])
    assert warp_ffi.buffer_addresses(ctypes.addressof(backwards), 2, offset) is None


def test_capture_key_is_warps_key_with_null_buffers():
    in_addr = [0x1000, 0, 0x3000, 0x4000]  # a zero-size array may have a NULL address
    out_addr = [0x5000, 0x6000, 0]
    in_structs, ins = _frame_buffers(in_addr)  # the structs must outlive the reads
    out_structs, outs = _frame_buffers(out_addr)
    in_idx, out_idx = [0, 1, 3], [1, 2]
    expected = _warp_key(0, 5, ins, in_idx, outs, out_idx)
    got = warp_ffi.capture_key(0, 5, np.array(in_addr, np.uint64)[in_idx],
                               np.array(out_addr, np.uint64)[out_idx])  # fmt: skip
    assert got == expected
    assert got != warp_ffi.capture_key(0, 6, np.array(in_addr, np.uint64)[in_idx],
                                       np.array(out_addr, np.uint64)[out_idx])  # fmt: skip


def _call_frame(in_addr, out_addr, call_id):
    """A real XLA_FFI_CallFrame with args, rets and the call_id attribute filled in."""
    keep = []
    ins_structs, ins = _frame_buffers(in_addr)
    outs_structs, outs = _frame_buffers(out_addr)
    frame = xla_ffi.XLA_FFI_CallFrame()
    frame.args.size = len(in_addr)
    frame.args.args = ctypes.cast(ins, ctypes.POINTER(ctypes.c_void_p))
    frame.rets.size = len(out_addr)
    frame.rets.rets = ctypes.cast(outs, ctypes.POINTER(ctypes.c_void_p))
    value = ctypes.c_int64(call_id)
    scalar = xla_ffi.XLA_FFI_Scalar()
    scalar.value = ctypes.cast(ctypes.pointer(value), ctypes.c_void_p)
    attrs = (ctypes.c_void_p * 1)(ctypes.cast(ctypes.pointer(scalar), ctypes.c_void_p))
    frame.attrs.size = 1
    frame.attrs.attrs = ctypes.cast(attrs, type(frame.attrs.attrs))
    keep += [ins_structs, ins, outs_structs, outs, value, scalar, attrs]
    return ctypes.pointer(frame), keep


def _callable(in_idx, out_idx, n_in, n_out, captures):
    return types.SimpleNamespace(array_input_indices=in_idx, array_output_indices=out_idx,
                                 num_inputs=n_in, num_outputs=n_out, captures=captures)  # fmt: skip


@pytest.fixture
def fake_runtime():
    launches = []
    core = types.SimpleNamespace(wp_cuda_graph_launch=lambda g, s: launches.append((g, s)) or True)
    runtime = types.SimpleNamespace(core=core, get_error_string=lambda: "")
    with (
        mock.patch.object(xla_ffi, "get_device_ordinal_from_callframe", lambda f: 0),
        mock.patch.object(xla_ffi, "get_stream_from_callframe", lambda f: 77),
        mock.patch("warp._src.context.runtime", runtime),
    ):
        yield launches


def test_fast_launch_replays_the_graph_warp_cached_for_these_buffers(fake_runtime):
    in_addr, out_addr = [0x1000, 0x2000, 0x3000], [0x4000, 0x5000]
    frame, _keep = _call_frame(in_addr, out_addr, call_id=3)
    in_structs, ins = _frame_buffers(in_addr)
    out_structs, outs = _frame_buffers(out_addr)
    key = _warp_key(0, 3, ins, [0, 2], outs, [1])
    graph = types.SimpleNamespace(graph=types.SimpleNamespace(graph_exec="exec-A"))
    other = types.SimpleNamespace(graph=types.SimpleNamespace(graph_exec="exec-B"))
    captures = collections.OrderedDict([(key, graph), (key + 1, other)])
    fn = _callable([0, 2], [1], 3, 2, captures)
    offset = warp_ffi._data_offset()
    before = warp_ffi.STATS["fast"]
    assert warp_ffi._fast_launch(fn, frame, offset)
    assert fake_runtime == [("exec-A", 77)] and warp_ffi.STATS["fast"] == before + 1
    assert list(captures) == [key + 1, key]  # the used graph is the most recent, as in Warp

    moved, _keep2 = _call_frame([0x1000, 0x2000, 0x3008], out_addr, call_id=3)  # one buffer moved
    assert not warp_ffi._fast_launch(fn, moved, offset)  # Warp's own handler captures anew
    assert fake_runtime == [("exec-A", 77)]


def test_fast_launch_leaves_mismatched_or_empty_calls_to_warp(fake_runtime):
    frame, _keep = _call_frame([0x1000, 0x2000], [0x4000], call_id=1)
    offset = warp_ffi._data_offset()
    assert not warp_ffi._fast_launch(_callable([0, 1], [0], 2, 1, {}), frame, offset)
    assert not warp_ffi._fast_launch(_callable([0, 1], [0], 3, 1, {1: None}), frame, offset)
    assert fake_runtime == []


def test_install_delegates_other_platforms_and_uninstalls():
    calls = []

    def original(self, call_frame, platform):
        calls.append(platform)
        return "warp's"

    with mock.patch.object(wffi.FfiCallable, "ffi_callback", original):
        assert warp_ffi.install()
        try:
            assert warp_ffi.installed() and warp_ffi.install()  # idempotent
            patched = wffi.FfiCallable.ffi_callback
            assert patched is not original
            fn = types.SimpleNamespace(graph_mode=wffi.JaxCallableGraphMode.NONE)
            assert patched(fn, None, "CUDA") == "warp's"  # another graph mode
            fn.graph_mode = wffi.JaxCallableGraphMode.WARP
            assert patched(fn, None, "cpu") == "warp's"  # the CPU platform
            assert patched(fn, None, "CUDA") == "warp's"  # an error in the fast path
            assert calls == ["CUDA", "cpu", "CUDA"]
        finally:
            warp_ffi.uninstall()
        assert wffi.FfiCallable.ffi_callback is original and not warp_ffi.installed()


def test_install_leaves_other_warp_versions_alone():
    with mock.patch("warp.__version__", "9.9.9"):
        assert not warp_ffi.install()
    assert not warp_ffi.installed()


def test_install_from_env_names_the_variable_and_values(monkeypatch):
    monkeypatch.setenv(warp_ffi.ENV_VAR, "yes")
    with pytest.raises(ValueError, match="HEBIJAX_WARP_FAST_KEY='yes': allowed '0'"):
        warp_ffi.install_from_env()
    monkeypatch.setenv(warp_ffi.ENV_VAR, "0")
    assert not warp_ffi.install_from_env()


def test_warp_fast_key_benchmark_options_and_digest(capsys):
    import pathlib
    import sys

    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "benchmarks"))
    import warp_fast_key as wfk

    args = wfk.parse([])
    assert (args.creature, args.batch, args.steps, args.reps) == ("daisy4", 3, 200, 3)
    with pytest.raises(SystemExit):
        wfk.parse(["--batch", "0"])
    assert "--batch=0: need >= 1" in capsys.readouterr().err
    a, b = np.zeros((2, 3), np.float32), np.ones(4, np.float32)
    assert wfk.digest([a, b]) == wfk.digest([a.copy(), b.copy()])
    assert wfk.digest([a, b]) != wfk.digest([a, b + np.float32(1e-7)])  # one ulp-sized change
