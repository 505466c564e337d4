"""Benchmark: a profiler trace of the env step, read back: kernels run, GPU busy time, gaps.

Issue 8 asks what bounds a missed speed target. `kernel_count.py` counts the kernels one control
step *can* launch from the compiled HLO, but the solver's while loop has no known trip count, so
the count is a range (daisy4, B = 15, H100: 4,325 kernels at 1 solver trip to 10,295 at 4), and
a looser solver tolerance, which should cut trips, gave only 1.05x (NOTES.md, session 30). This
traces T control steps of `jit(scan(vmap(hebijax.env.step)))` with `jax.profiler` for each
physics variant (`--opt FIELD=VALUE,...`, as physics.py's), reads the trace back
(`jax.profiler.ProfileData`), and reports per control step:
- kernels: the events on the GPU's stream lines (kernels and copies, as CUPTI records them;
  kernels inside CUDA graphs count one each),
- busy: the union of those events' intervals (ms), and its share of the step's wall time,
- mean kernel time, and the mean idle gap between kernels (wall - busy over the kernel count):
  a launch-bound chain has short kernels and gaps of the launches' order,
- given `--base N0 --per-trip N1` (kernel_count.py's count at 1 solver trip and the kernels each
  further trip adds), the solver trips per physics step that the measured count implies.
The wall time per step is timed apart, outside the profiler (median of --reps calls).
`--impl warp` traces MJX's Warp implementation (a CUDA GPU with warp-lang): its substeps are
Warp kernels launched from XLA, and the XLA kernels between them (actuators, sensors, rewards)
are what a fused step would remove. Each row names the implementation it traced.
On a backend without a GPU plane (the CPU) it says so and reports only the wall time.

Usage:
    python benchmarks/step_trace.py --creature daisy4 --batch 15 --steps 20 \
        --opt tolerance=1e-8 --opt tolerance=1e-4 --base 4325 --per-trip 1990
Appends a dated section to benchmarks/RESULTS.md (card, versions, date, command) unless
--no-write.
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import dataclasses
import glob
import os
import re
import sys
import tempfile
import time
from unittest import mock

import common

# Lines of a device plane that the profiler derives from the stream events (they repeat them).
DERIVED_LINES = ("XLA Modules", "XLA Ops", "Steps", "Source code", "Framework", "TensorFlow")


@dataclasses.dataclass(frozen=True)
class Event:
    line: str
    name: str
    start_ns: float
    duration_ns: float


def device_events(profile) -> tuple[list[Event], list[str]]:
    """(the events of every GPU plane's stream lines, the names of those planes) of a
    `jax.profiler.ProfileData`. Stream lines are those named "Stream ..."; the derived lines
    (DERIVED_LINES) are skipped so that no kernel counts twice."""
    events, planes = [], []
    for plane in profile.planes:
        if not plane.name.startswith("/device:GPU"):
            continue
        planes.append(plane.name)
        for line in plane.lines:
            if not line.name.startswith("Stream") or line.name.startswith(DERIVED_LINES):
                continue
            for e in line.events:
                events.append(Event(line.name, e.name, float(e.start_ns), float(e.duration_ns)))
    return events, planes


def union_ns(intervals: list[tuple[float, float]]) -> float:
    """Length of the union of [start, end) intervals (concurrent streams counted once)."""
    total, end = 0.0, float("-inf")
    for start, stop in sorted(intervals):
        if stop <= end:
            continue
        total += stop - max(start, end)
        end = stop
    return total


def summarise(events: list[Event], steps: int, wall_ms: float, top: int = 5) -> dict:
    """Per control step: kernels, busy ms, busy share of `wall_ms`, mean kernel us, mean idle
    gap us per kernel; and the `top` kernel names by total time as (name, count per step,
    ms per step)."""
    if not events:
        zero = dict.fromkeys(["kernels", "busy_ms", "busy_share", "kernel_us", "gap_us"], 0.0)
        return zero | {"top": []}
    busy = union_ns([(e.start_ns, e.start_ns + e.duration_ns) for e in events]) / 1e6 / steps
    kernels = len(events) / steps
    per_name = collections.defaultdict(lambda: [0, 0.0])
    for e in events:
        per_name[e.name][0] += 1
        per_name[e.name][1] += e.duration_ns
    ranked = sorted(per_name.items(), key=lambda kv: -kv[1][1])[:top]
    return {
        "kernels": kernels,
        "busy_ms": busy,
        "busy_share": busy / wall_ms if wall_ms > 0 else 0.0,
        "kernel_us": 1e3 * sum(e.duration_ns for e in events) / 1e6 / len(events),
        "gap_us": 1e3 * max(wall_ms - busy, 0.0) / kernels,
        "top": [(n, c / steps, ns / 1e6 / steps) for n, (c, ns) in ranked],
    }


# What launched a kernel, from its name: MuJoCo Warp's kernels end in Warp's "_cuda_kernel_forward"
# suffix; cuBLAS / CUTLASS matmuls name their tiles; XLA's copies and memsets; everything else is
# an XLA fusion (the actuator model, sensors, rewards, the networks' elementwise work).
KINDS = (
    ("warp", re.compile(r"_cuda_kernel_(forward|backward)$")),
    ("matmul", re.compile(r"gemm|cublas|cutlass|xmma|nvjet|sm\d\d_", re.IGNORECASE)),
    ("copy", re.compile(r"memcpy|memset|^copy", re.IGNORECASE)),
)


def kernel_kind(name: str) -> str:
    """'warp', 'matmul', 'copy' or 'xla' (see KINDS) for a GPU event's name."""
    return next((kind for kind, pattern in KINDS if pattern.search(name)), "xla")


def by_kind(events: list[Event], steps: int) -> dict[str, tuple[float, float]]:
    """{kind: (launches per step, kernel ms per step)} in KINDS order, then 'xla'; kinds with no
    event are left out. Kernel time is each kind's own sum (overlaps across streams count in
    both), so the kinds' ms can add up to a little more than the busy time."""
    out: dict[str, list[float]] = {k: [0, 0.0] for k in [*(k for k, _ in KINDS), "xla"]}
    for e in events:
        slot = out[kernel_kind(e.name)]
        slot[0] += 1
        slot[1] += e.duration_ns
    return {k: (n / steps, ns / 1e6 / steps) for k, (n, ns) in out.items() if n}


def idle_gaps(events: list[Event], steps: int, top: int = 5, min_ns: float = 5000.0) -> dict:
    """The GPU's idle time between the first and the last event, per control step: every gap
    (no event on any stream) charged to the kernel that ends it. Returns {"idle_ms": all gaps,
    "long_ms", "long": gaps of at least `min_ns` (a host-side wait: a Python callback, a launch
    from the host, a sync), and "top": the `top` names by long-gap time as (name, long gaps per
    step, ms per step)}."""
    idle = long_ns = long_n = 0.0
    per_name = collections.defaultdict(lambda: [0, 0.0])
    end = None
    for e in sorted(events, key=lambda e: e.start_ns):
        if end is not None and e.start_ns > end:
            gap = e.start_ns - end
            idle += gap
            if gap >= min_ns:
                long_ns, long_n = long_ns + gap, long_n + 1
                per_name[e.name][0] += 1
                per_name[e.name][1] += gap
        end = e.start_ns + e.duration_ns if end is None else max(end, e.start_ns + e.duration_ns)
    ranked = sorted(per_name.items(), key=lambda kv: -kv[1][1])[:top]
    return {
        "idle_ms": idle / 1e6 / steps,
        "long_ms": long_ns / 1e6 / steps,
        "long": long_n / steps,
        "top": [(n, c / steps, ns / 1e6 / steps) for n, (c, ns) in ranked],
    }


def solver_trips(kernels_per_step: float, base: float, per_trip: float) -> float:
    """Solver trips per physics step implied by a kernel count: 1 + (count - base) / per_trip,
    with `base` the count at 1 trip and `per_trip` the kernels each further trip adds."""
    return 1.0 + (kernels_per_step - base) / per_trip


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--creature", default="daisy4")
    p.add_argument("--batch", type=int, default=15, help="robots B")
    p.add_argument("--steps", type=int, default=20, help="control steps T per traced call")
    p.add_argument("--reps", type=int, default=3, help="untraced timed calls (median)")
    p.add_argument(
        "--opt",
        action="append",
        default=None,
        help="a physics variant 'FIELD=VALUE,...' of MjModel.opt (repeat for several; "
        "default: the shipped model alone)",
    )
    p.add_argument(
        "--impl", default="jax", choices=("jax", "warp"), help="MJX implementation traced"
    )
    p.add_argument(
        "--warp-opt",
        action="append",
        default=None,
        help="a variant 'FIELD=INT' of MJX's Warp options (opt._impl: graph_conditional, "
        "ccd_iterations, ...) on the shipped model, traced after the --opt variants (--impl warp)",
    )
    p.add_argument(
        "--refresh-forward",
        action="store_true",
        help="also trace the shipped model with the control step's refresh as a whole "
        "mjx.forward (env.py before session 39), last",
    )
    p.add_argument(
        "--substep-unroll",
        action="store_true",
        help="also trace the shipped model with the env's Warp substeps unrolled "
        "(env.UNROLL_WARP_SUBSTEPS, a variant under test), last",
    )
    p.add_argument(
        "--jax-refresh",
        action="store_true",
        help="also trace the shipped model with the refresh's kinematics by MJX's JAX "
        "implementation under Warp (env.JAX_REFRESH_UNDER_WARP, a variant under test), last",
    )
    p.add_argument("--base", type=float, default=None, help="kernels per step at 1 solver trip")
    p.add_argument("--per-trip", type=float, default=None, help="kernels each further trip adds")
    p.add_argument("--trace-dir", default=None, help="keep the traces here (default: a tmp dir)")
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    args = p.parse_args(argv)
    if (args.base is None) != (args.per_trip is None):
        p.error("--base and --per-trip go together (kernel_count.py's two numbers)")
    if args.warp_opt and args.impl != "warp":
        p.error("--warp-opt changes MJX's Warp options: it needs --impl warp")
    for text in args.warp_opt or []:
        parse_warp_opt(text, p.error)
    if args.per_trip is not None and args.per_trip <= 0:
        p.error(f"--per-trip={args.per_trip}: must be > 0")
    return args


def parse_warp_opt(text: str, error=None) -> tuple[str, int]:
    """'graph_conditional=0' -> ('graph_conditional', 0); `error` (argparse's) on a bad form."""
    name, sep, value = text.partition("=")
    try:
        if not sep or not name.strip():
            raise ValueError
        return name.strip(), int(value)
    except ValueError:
        msg = f"--warp-opt {text!r}: expected FIELD=INT, e.g. graph_conditional=0"
        if error is None:
            raise ValueError(msg) from None
        error(msg)


def with_warp_opt(creature, text: str):
    """The (Warp-sized) creature with one of MJX's Warp options replaced
    (`creatures.with_warp_opt`); SystemExit names a field it does not allow."""
    from hebijax import creatures

    try:
        return creatures.with_warp_opt(creature, dict([parse_warp_opt(text)]))
    except ValueError as err:
        raise SystemExit(f"--warp-opt {text!r}: {err}") from None


def forward_refresh():
    """Context: env's refresh after the substeps as a whole mjx.forward, as it was before
    session 39 (under Warp: collision and the constraint solve once more per control step)."""
    from mujoco import mjx

    from hebijax import env as henv

    old = lambda creature, model, data: mjx.forward(model, data)  # noqa: E731
    return mock.patch.object(henv, "_refresh", old)


def substep_unroll():
    """Context: env's Warp substeps unrolled (`env.UNROLL_WARP_SUBSTEPS` on), the variant."""
    from hebijax import env as henv

    return mock.patch.object(henv, "UNROLL_WARP_SUBSTEPS", True)


def jax_refresh():
    """Context: env's refresh by MJX's JAX kinematics under Warp (`env.JAX_REFRESH_UNDER_WARP`)."""
    from hebijax import env as henv

    return mock.patch.object(henv, "JAX_REFRESH_UNDER_WARP", True)


def trace_variant(
    creature, opt_text: str, args, trace_dir: str, warp_opt: str = ""
) -> tuple[float, list[Event], list]:
    """(median wall ms per control step, stream events, GPU plane names) of one physics variant."""
    import jax
    import physics
    from jax.profiler import ProfileData

    from hebijax import env as henv

    variant_args = argparse.Namespace(opt=[opt_text] if opt_text else [], substeps=None)
    model, why = physics.sized_for(physics.variant(creature, variant_args), args.impl, args.batch)
    if why:
        raise SystemExit(f"step_trace: --impl {args.impl}: {why}")
    if warp_opt:
        model = with_warp_opt(model, warp_opt)
    config = henv.EnvConfig()
    reset = jax.jit(jax.vmap(lambda k: henv.reset(model, config, k)[0]))
    states = jax.block_until_ready(reset(jax.random.split(jax.random.key(0), args.batch)))
    fn = physics.env_rollout(model, config, args.steps)
    fresh = lambda: (jax.tree.map(lambda x: x.copy(), states), jax.random.key(1))  # noqa: E731
    _, _, run_s = physics.timed(fn, fresh, args.reps)
    inputs = fresh()
    jax.block_until_ready(inputs)
    with jax.profiler.trace(trace_dir):
        jax.block_until_ready(fn(*inputs))
    files = sorted(glob.glob(os.path.join(trace_dir, "**", "*.xplane.pb"), recursive=True))
    if not files:
        raise SystemExit(f"step_trace: jax.profiler wrote no .xplane.pb under {trace_dir}")
    events, planes = device_events(ProfileData.from_file(files[-1]))
    return 1e3 * run_s / args.steps, events, planes


def result_row(args, label: str, wall_ms: float, s: dict, on_gpu: bool) -> list:
    """One table row; the trace's columns stay empty where there was no GPU plane."""
    traced = [s["kernels"], s["busy_ms"], s["busy_share"], s["kernel_us"], s["gap_us"]]
    trips = ""
    if on_gpu and args.base is not None:
        trips = solver_trips(s["kernels"], args.base, args.per_trip)
    traced = traced if on_gpu else [""] * 5
    return [args.creature, args.batch, args.impl, label, wall_ms, *traced, trips]


def trace_tables(kinds: list, gaps: list) -> str:
    """The kernels by kind (by_kind) and the idle gaps (idle_gaps) as markdown, '' if none."""
    text = ""
    if kinds:
        text += (
            "\n\nKernels by kind, per control step (kernel_kind: Warp's, matmuls, copies, "
            "XLA's fusions):\n\n"
            + common.markdown_table(["variant", "kind", "launches/step", "kernel ms/step"], kinds)
        )
    if gaps:
        text += (
            "\n\nIdle time between the first and last kernel, per control step; gaps of "
            ">= 5 us charged to the kernel that ends them:\n\n"
            + common.markdown_table(
                ["variant", "idle ms/step", "gaps >= 5 us /step", "their ms/step"], gaps
            )
        )
    return text


def main(argv=None) -> None:
    args = parse(argv)
    import jax

    from hebijax import creatures

    creature = creatures.load(args.creature)
    rows, tops, kinds, gaps = [], [], [], []
    root = args.trace_dir or tempfile.mkdtemp(prefix="step_trace_")
    variants = [(o, "", "") for o in args.opt or [""]]
    variants += [("", w, "") for w in args.warp_opt or []]
    variants += [("", "", "refresh = mjx.forward")] if args.refresh_forward else []
    variants += [("", "", "substeps unrolled")] if args.substep_unroll else []
    variants += [("", "", "refresh by JAX kinematics")] if args.jax_refresh else []
    old_code = {
        "refresh = mjx.forward": forward_refresh,
        "substeps unrolled": substep_unroll,
        "refresh by JAX kinematics": jax_refresh,
    }
    for i, (opt_text, warp_opt, old) in enumerate(variants):
        start = time.perf_counter()
        with old_code[old]() if old else contextlib.nullcontext():
            wall_ms, events, planes = trace_variant(
                creature, opt_text, args, f"{root}/v{i}", warp_opt
            )
        label = old or opt_text or (f"warp {warp_opt}" if warp_opt else "shipped")
        if not planes:
            backend = jax.default_backend()
            print(f"step_trace: {label}: no /device:GPU plane in the trace (backend {backend}); "
                  "only the wall time is reported", file=sys.stderr)  # fmt: skip
        s = summarise(events, args.steps, wall_ms)
        rows.append(result_row(args, label, wall_ms, s, bool(planes)))
        tops += [[label, n, c, ms] for n, c, ms in s["top"]]
        kinds += [[label, k, n, ms] for k, (n, ms) in by_kind(events, args.steps).items()]
        g = idle_gaps(events, args.steps)
        if events:
            gaps.append([label, g["idle_ms"], g["long"], g["long_ms"]])
            gaps += [[f"{label}: before {n}", "", c, ms] for n, c, ms in g["top"]]
        print(f"step_trace: {label} done in {time.perf_counter() - start:.0f} s", file=sys.stderr)
    headers = ["creature", "B", "impl", "physics variant", "wall ms/step", "kernels/step"]
    headers += ["busy ms/step", "busy share", "mean kernel us", "idle us/kernel"]
    body = common.markdown_table(headers + ["solver trips/physics step"], rows)
    if tops:
        body += "\n\nTop kernels by time, per control step:\n\n" + common.markdown_table(
            ["physics variant", "kernel", "launches/step", "ms/step"], tops
        )
    body += trace_tables(kinds, gaps)
    body += f"\n\nT = {args.steps} control steps traced per variant; traces in {root}."
    common.emit("Env step profiler trace (step_trace.py)", body, args.no_write)


if __name__ == "__main__":
    main()
