"""Benchmark: the host's Python work at the entry of each MuJoCo Warp call, per control step.

Under `physics_impl="warp"` every `mjx.step` (ten per control step) is one XLA FFI call into
Warp's `jax_callable`, whose handler is Python: in its default graph mode (Warp captures a CUDA
graph per set of buffer addresses and replays it) each call first reads the device address of
every array argument from XLA's call frame (ctypes) and hashes them into the key of its graph
cache, before it launches the cached graph (warp-lang 1.18.0, `warp/_src/jax/ffi.py`). MJX's
Warp step passes the whole Model and Data, several hundred arrays, so that key alone costs
the host ~0.1 ms per call; where the GPU's own work per call is shorter, the GPU waits (the
idle gap step_trace.py charges to `_kinematics_branch`, the first kernel of each Warp call).

This counts the array arguments of MJX-Warp's entry points (`inspect` on MJX's own shims), then
times the same kind of key (a pointer read per array from ctypes `XLA_FFI_Buffer` structs, and
a hash of the tuple) on this host, and prints the cost per call and per control step (ten
steps and the refresh's kinematics and com_pos since session 39; before it, ten steps and a
whole forward). It needs warp-lang (its ctypes structs) but no GPU: the cost is the host's.

Usage:
    python benchmarks/warp_ffi_key.py [--reps 2000] [--no-write]
Appends a dated section to benchmarks/RESULTS.md unless --no-write.
"""

from __future__ import annotations

import argparse
import ctypes
import inspect
import statistics
import time

import common

# (MJX-Warp shim, module, calls per control step now, calls per control step before session 39)
ENTRY_POINTS = (
    ("_step_shim", "forward", 10, 10),
    ("_forward_shim", "forward", 0, 1),
    ("_kinematics_shim", "smooth", 1, 0),
    ("_com_pos_shim", "smooth", 1, 0),
)


def array_args(fn) -> int:
    """How many parameters of a Warp shim are Warp arrays (what the FFI call passes as buffers)."""
    params = inspect.signature(inspect.unwrap(fn)).parameters.values()
    return sum("array" in str(p.annotation) for p in params)


def shim_array_counts() -> dict[str, int]:
    """{shim name: array arguments} of MJX-Warp's entry points (ENTRY_POINTS)."""
    import importlib

    out = {}
    for name, module, _, _ in ENTRY_POINTS:
        mod = importlib.import_module(f"mujoco.mjx.warp.{module}")
        out[name] = array_args(getattr(mod, name))
    return out


def key_cost_us(n_arrays: int, reps: int) -> float:
    """Median us per call of reading n device addresses from ctypes FFI buffer structs and
    hashing them, as Warp's handler does before each cached graph launch (batches of 100)."""
    from warp._src.jax.ffi import XLA_FFI_Buffer

    bufs = (XLA_FFI_Buffer * n_arrays)()
    ptrs = (ctypes.POINTER(XLA_FFI_Buffer) * n_arrays)(
        *[ctypes.pointer(bufs[i]) for i in range(n_arrays)]
    )
    frame = ctypes.cast(ptrs, ctypes.POINTER(ctypes.POINTER(XLA_FFI_Buffer)))
    indices = list(range(n_arrays))

    def key():
        return hash((0, 1, *[frame[i].contents.data for i in indices]))

    batches = []
    for _ in range(max(1, reps // 100)):
        start = time.perf_counter()
        for _ in range(100):
            key()
        batches.append((time.perf_counter() - start) / 100)
    return 1e6 * statistics.median(batches)


def rows(counts: dict[str, int], cost_us: dict[str, float]) -> tuple[list, float, float]:
    """(table rows, host us per control step now, before session 39) from array counts and
    the measured key cost per call of each shim."""
    table, now, before = [], 0.0, 0.0
    for name, _, n_now, n_before in ENTRY_POINTS:
        us = cost_us[name]
        now, before = now + n_now * us, before + n_before * us
        table.append([name, counts[name], us, n_now, n_before])
    return table, now, before


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--reps", type=int, default=2000, help="timed keys per shim (batches of 100)")
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    args = p.parse_args(argv)
    if args.reps < 100:
        p.error(f"--reps={args.reps}: at least 100 (one batch)")
    return args


def main(argv=None) -> None:
    args = parse(argv)
    counts = shim_array_counts()
    cost = {name: key_cost_us(n, args.reps) for name, n in counts.items()}
    table, now, before = rows(counts, cost)
    headers = ["MJX-Warp entry", "array args", "key us/call", "calls/step now", "before s39"]
    body = common.markdown_table(headers, table)
    body += (
        f"\n\nHost Python for the graph-cache keys alone, per control step: {now:.0f} us now, "
        f"{before:.0f} us before session 39 (median of {args.reps // 100} batches of 100 keys "
        "per shim, on this host's CPU; Warp's handler does more than the key, so this is a "
        "lower bound of its host time per call)."
    )
    common.emit("MuJoCo Warp FFI entry: host cost of the graph-cache key (warp_ffi_key.py)",
                body, args.no_write)  # fmt: skip


if __name__ == "__main__":
    main()
