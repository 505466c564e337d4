"""A faster host entry for MuJoCo Warp's FFI calls on the GPU (warp-lang 1.18's `jax_callable`).

Under `physics_impl="warp"` each `mjx.step` is one XLA FFI call into Warp, whose handler is
Python. In Warp's default graph mode it replays a CUDA graph it captured earlier for the same
buffers, keyed by the device address of every array argument: `hash((device, call_id, *inputs,
*outputs))`. It reads those addresses one ctypes struct at a time; MJX's step passes ~561
arrays, ~100 us of host Python per call on the CPU machine (`benchmarks/warp_ffi_key.py`), ten
or more calls per control step, while the GPU's own work per call is a few hundred us at small
batches: the GPU waits (the idle gap `step_trace.py` charges to the first kernel of each call).

`install()` puts a fast path in front of Warp's handler: it reads all the addresses at once
with numpy (XLA's call frame holds its buffer structs evenly spaced), computes the same key,
and where Warp holds a graph for it launches that graph exactly as Warp does. Anything else
(the first call that captures, the CPU platform, another graph mode, a call frame whose
structs are not evenly spaced, any error) goes to Warp's own handler unchanged, so every graph
launched is the one Warp's handler would launch (`tests/test_warp_ffi.py` checks the key, the
lookup and the fallbacks on the CPU; the GPU A/B is `benchmarks/gpu_fast_key.sh`).

It patches a private class of warp-lang (checked against 1.18.0, `SUPPORTED_WARP`); other
versions are left alone. Opt-in while unmeasured on a card: `HEBIJAX_WARP_FAST_KEY=1`
(`install_from_env`, called where a Warp model is built). Session 40's first A/B on an H200
never took the fast path (it assumed the structs packed 48 bytes apart; XLA spaces them 72
apart), so it measured nothing but Warp's handler twice; `STATS` now counts each call's path.
"""

from __future__ import annotations

import collections
import ctypes
import functools
import os

import numpy as np

SUPPORTED_WARP = ("1.18.0",)
ENV_VAR = "HEBIJAX_WARP_FAST_KEY"
_STATE: dict = {}  # {"original": Warp's FfiCallable.ffi_callback} while installed
# Calls of this process by how the fast path took them: "fast" (launched here), or handed to
# Warp's handler: "first call" (no graph yet, or XLA's metadata query), "arity", "layout"
# (structs not evenly spaced), "no graph" (new buffers: Warp captures), "error".
STATS: collections.Counter = collections.Counter()
# The first uneven spacing seen (byte differences between the first struct pointers), for the
# report when "layout" falls back: what XLA's call frame looks like on that machine.
LAYOUT_SEEN: list[int] = []


def _data_offset() -> int:
    """Byte offset of the `data` field in XLA_FFI_Buffer, from Warp's ctypes."""
    from warp._src.jax.xla_ffi import XLA_FFI_Buffer

    return XLA_FFI_Buffer.data.offset


def buffer_addresses(pointer_array: int, n: int, offset: int) -> np.ndarray | None:
    """The `data` fields (uint64 [n]) of the n XLA_FFI_Buffer structs that XLA's array of n
    struct pointers at address `pointer_array` points to, read at once; None where the structs
    are not evenly spaced in order (the caller then reads them one by one).

    XLA keeps each struct inside its own record (`CallFrame::Buffer`: the dims vector, then
    the XLA_FFI_Buffer; 72 bytes apart in jax 0.11's jaxlib, xla/ffi/call_frame.cc), the
    records in one std::vector: the pointers are a constant stride apart, whatever it is."""
    if n == 0:
        return np.zeros(0, np.uint64)
    pointers = np.frombuffer((ctypes.c_uint64 * n).from_address(pointer_array), np.uint64)
    stride = int(pointers[1]) - int(pointers[0]) if n > 1 else 8
    if stride <= 0 or stride % 8 or offset % 8 or (n > 2 and (np.diff(pointers) != stride).any()):
        if not LAYOUT_SEEN:
            LAYOUT_SEEN.extend(
                int(b) - int(a) for a, b in zip(pointers[:8], pointers[1:9], strict=False)
            )
        return None
    words = stride // 8
    span = (n - 1) * words + offset // 8 + 1  # uint64 words from the first struct to the last data
    table = np.frombuffer((ctypes.c_uint64 * span).from_address(int(pointers[0])), np.uint64)
    return table[offset // 8 :: words]


def capture_key(device_ordinal: int, call_id: int, inputs, outputs) -> int:
    """Warp's graph-cache key from the address arrays: NULL addresses are None, as ctypes'
    c_void_p reads them in Warp's own key."""
    values = [device_ordinal, call_id]
    for addresses in (inputs, outputs):
        listed = addresses.tolist()
        if not addresses.all():
            listed = [a or None for a in listed]
        values.extend(listed)
    return hash(tuple(values))


@functools.cache
def _warp_modules():
    """(warp, its jax ffi module, its xla_ffi module), imported once, not on every call."""
    import warp as wp
    from warp._src.jax import ffi as wffi
    from warp._src.jax import xla_ffi

    return wp, wffi, xla_ffi


def _fast_launch(self, call_frame, offset) -> bool:
    """Launch Warp's cached graph for this call if it has one (True); False: not handled here
    (STATS counts why)."""
    wp, wffi, xla_ffi = _warp_modules()
    frame = call_frame.contents
    if frame.extension_start or not self.captures:
        STATS["first call"] += 1
        return False
    if frame.args.size != self.num_inputs or frame.rets.size != self.num_outputs:
        STATS["arity"] += 1
        return False
    if not hasattr(self, "_hebijax_indices"):
        self._hebijax_indices = (
            np.asarray(self.array_input_indices, np.int64),
            np.asarray(self.array_output_indices, np.int64),
        )
    in_index, out_index = self._hebijax_indices
    ins = buffer_addresses(ctypes.cast(frame.args.args, ctypes.c_void_p).value or 0,
                           frame.args.size, offset)  # fmt: skip
    outs = buffer_addresses(ctypes.cast(frame.rets.rets, ctypes.c_void_p).value or 0,
                            frame.rets.size, offset)  # fmt: skip
    if ins is None or outs is None:
        STATS["layout"] += 1
        return False
    attr = ctypes.cast(frame.attrs.attrs[0], ctypes.POINTER(xla_ffi.XLA_FFI_Scalar)).contents
    call_id = ctypes.cast(attr.value, ctypes.POINTER(ctypes.c_int64)).contents.value
    device_ordinal = xla_ffi.get_device_ordinal_from_callframe(frame)
    with wffi._FFI_CALLBACK_LOCK:
        key = capture_key(device_ordinal, call_id, ins[in_index], outs[out_index])
        capture = self.captures.get(key)
        if capture is None:
            STATS["no graph"] += 1
            return False
        stream = xla_ffi.get_stream_from_callframe(frame)
        runtime = wp._src.context.runtime
        if not runtime.core.wp_cuda_graph_launch(capture.graph.graph_exec, stream):
            raise RuntimeError(f"Graph launch error: {runtime.get_error_string()}")
        self.captures.move_to_end(key)
    STATS["fast"] += 1
    return True


def install() -> bool:
    """Put the fast path in front of Warp's FFI handler for callables made from now on (Warp binds
    the handler when MJX first builds each callable). False, and nothing done, for a warp-lang
    other than SUPPORTED_WARP; True if installed (now or before)."""
    import warp as wp
    from warp._src.jax import ffi as wffi

    if wp.__version__ not in SUPPORTED_WARP:
        return False
    if _STATE:
        return True
    original = wffi.FfiCallable.ffi_callback
    offset = _data_offset()
    cuda = wffi._FFI_PLATFORM_CUDA
    warp_mode = wffi.JaxCallableGraphMode.WARP

    def ffi_callback(self, call_frame, platform):
        if platform == cuda and self.graph_mode == warp_mode:
            try:
                if _fast_launch(self, call_frame, offset):
                    return None
            except Exception:  # noqa: BLE001 - Warp's own handler reports whatever is wrong
                STATS["error"] += 1
        return original(self, call_frame, platform)

    wffi.FfiCallable.ffi_callback = ffi_callback
    _STATE["original"] = original
    return True


def uninstall() -> None:
    """Warp's own handler again, for callables made from now on."""
    if _STATE:
        from warp._src.jax import ffi as wffi

        wffi.FfiCallable.ffi_callback = _STATE.pop("original")


def installed() -> bool:
    return bool(_STATE)


def install_from_env() -> bool:
    """install() if HEBIJAX_WARP_FAST_KEY is "1"; "0" or unset leaves Warp's handler. ValueError
    names the variable and its allowed values otherwise."""
    value = os.environ.get(ENV_VAR, "0")
    if value not in ("0", "1"):
        raise ValueError(f"{ENV_VAR}={value!r}: allowed '0' (Warp's own handler) or '1'")
    return install() if value == "1" else False
