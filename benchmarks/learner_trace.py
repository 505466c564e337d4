"""Benchmark: a profiler trace of the SAC-X learner update, read back: kernels, busy time, gaps.

Issue 8 asks what bounds a missed speed target. At a training program's few lanes the update is
not bound by its FLOPs (`learner.py`: 0.59 ms for 3.5 GFLOP at E = 1 on an H200, 6 TFLOP/s), so
its time is a chain of kernels, as the env step's was (`step_trace.py`). This traces `--updates`
vmapped updates of E lanes in one jitted fori_loop (`learner.make_updates`, the same program
`learner.py` times), reads the trace back with step_trace's reader and reports per update: the
kernels, the GPU's busy time and share, the mean kernel time, the idle gap per kernel, the
kernels by kind (matmuls, copies, XLA's fusions), the largest idle gaps and the top kernels.
The wall time per update is timed apart, outside the profiler (median of --reps calls).
On a backend without a GPU plane (the CPU) only the wall time is reported.

Usage:
    python benchmarks/learner_trace.py --lanes 1,3 --obs-dim 166 --act-dim 12 --tasks 1
Appends a dated section to benchmarks/RESULTS.md (card, versions, date, command) unless
--no-write.
"""

from __future__ import annotations

import argparse
import dataclasses
import glob
import os
import sys
import tempfile
import time

import common
import learner
import step_trace


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--lanes", type=common.ints, default="1,3", help="lane counts E")
    p.add_argument("--obs-dim", type=int, default=166, help="Daisy4's observation size")
    p.add_argument("--act-dim", type=int, default=12)
    p.add_argument("--tasks", type=int, default=1, help="intentions K")
    p.add_argument("--batch", type=int, default=32, help="segments per update")
    p.add_argument("--updates", type=int, default=20, help="updates per traced call")
    p.add_argument("--reps", type=int, default=3, help="untraced timed calls (median)")
    p.add_argument("--tiny", action="store_true", help="32-unit networks (smoke test)")
    p.add_argument("--trace-dir", default=None, help="keep the traces here (default: a tmp dir)")
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    args = p.parse_args(argv)
    if args.updates < 1 or args.reps < 1:
        p.error(f"--updates={args.updates}, --reps={args.reps}: both must be >= 1")
    return args


def agent_config(args):
    config = learner.agent.AgentConfig(
        batch_size=args.batch, replay_capacity=3200, scheduler="sac_u"
    )
    if args.tiny:
        small = dict(policy_torso=(32, 32), policy_head=(32,), critic_torso=(32, 32))
        config = dataclasses.replace(config, critic_head=(32,), **small)
    return config


def trace_lanes(config, env, lanes: int, args, trace_dir: str) -> tuple[float, list, list]:
    """(median wall ms per update, stream events, GPU plane names) of E = `lanes`."""
    import jax
    from jax.profiler import ProfileData

    run = learner.make_updates(config, env, args.updates)
    state = jax.block_until_ready(run(learner.filled_state(config, env, lanes)))  # compiles
    times = []
    for _ in range(args.reps):
        start = time.perf_counter()
        state = jax.block_until_ready(run(state))
        times.append(time.perf_counter() - start)
    with jax.profiler.trace(trace_dir):
        state = jax.block_until_ready(run(state))
    files = sorted(glob.glob(os.path.join(trace_dir, "**", "*.xplane.pb"), recursive=True))
    if not files:
        raise SystemExit(f"learner_trace: jax.profiler wrote no .xplane.pb under {trace_dir}")
    events, planes = step_trace.device_events(ProfileData.from_file(files[-1]))
    return 1e3 * sorted(times)[len(times) // 2] / args.updates, events, planes


def main(argv=None) -> None:
    args = parse(argv)
    import jax

    config = agent_config(args)
    env = learner.synthetic_env(args.obs_dim, args.act_dim, args.tasks)
    root = args.trace_dir or tempfile.mkdtemp(prefix="learner_trace_")
    rows, tops, kinds, gaps = [], [], [], []
    for e in args.lanes:
        start = time.perf_counter()
        wall_ms, events, planes = trace_lanes(config, env, e, args, f"{root}/e{e}")
        label = f"E = {e}"
        if not planes:
            backend = jax.default_backend()
            print(f"learner_trace: {label}: no /device:GPU plane in the trace (backend "
                  f"{backend}); only the wall time is reported", file=sys.stderr)  # fmt: skip
        s = step_trace.summarise(events, args.updates, wall_ms)
        traced = [s["kernels"], s["busy_ms"], s["busy_share"], s["kernel_us"], s["gap_us"]]
        rows.append([e, wall_ms, *(traced if planes else [""] * 5)])
        tops += [[label, n, c, ms] for n, c, ms in s["top"]]
        kinds += [
            [label, k, n, ms] for k, (n, ms) in step_trace.by_kind(events, args.updates).items()
        ]
        if events:
            g = step_trace.idle_gaps(events, args.updates)
            gaps.append([label, g["idle_ms"], g["long"], g["long_ms"]])
            gaps += [[f"{label}: before {n}", "", c, ms] for n, c, ms in g["top"]]
        print(
            f"learner_trace: {label} done in {time.perf_counter() - start:.0f} s", file=sys.stderr
        )
    headers = ["E lanes", "wall ms/update", "kernels/update", "busy ms/update", "busy share"]
    body = (
        f"Sizes: obs {args.obs_dim}, act {args.act_dim}, K {args.tasks}, B {config.batch_size} "
        f"segments x L {config.segment_length}, N {config.num_value_samples} samples for V', "
        f"policy {config.policy_torso}+{config.policy_head}, critic "
        f"{config.critic_torso}+{config.critic_head}; {args.updates} updates per traced call "
        "(per-update numbers are per one vmapped update of all E lanes).\n\n"
        + common.markdown_table(headers + ["mean kernel us", "idle us/kernel"], rows)
    )
    if tops:
        body += "\n\nTop kernels by time, per update:\n\n" + common.markdown_table(
            ["E", "kernel", "launches/update", "ms/update"], tops
        )
    body += step_trace.trace_tables(kinds, gaps).replace("per control step", "per update")
    body += f"\n\nTraces in {root}."
    common.emit("Learner update profiler trace (learner_trace.py)", body, args.no_write)


if __name__ == "__main__":
    main()
