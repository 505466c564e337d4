"""Benchmark: whole SAC-X `train_chunk` throughput (robot-seconds per wall-second) vs lanes E.

Shape letters: E lanes, N control steps per chunk.

For each creature and lane count E: the real experiment (`experiments/single_task.py:<creature>,
walk_forward`, the paper's network and batch sizes, U = 1 learner update per env step) or, with
--tiny, `experiments/tiny.py` (20-step episodes, 16-unit networks; CPU smoke test). One chunk is
one episode (N = episode_steps). The chunk is AOT-compiled (compile time reported), one warm-up
chunk fills the replay up to `min_replay_steps` (one episode) so that learning is on, then --chunks
chunks are timed (block_until_ready). Robot time of a chunk is E · N · 25 ms.

Memory: bytes of the TrainState per lane (replay included; the replay holds --replay-episodes
episodes per lane, since the paper's budgets would not fit 105 lanes), and the growth of the
device's bytes_in_use from before init to after the timed chunks (state and the last chunk's
outputs live), per lane, where `memory_stats()` exists (GPU; "n/a" on CPU).

Full-table estimate: wall time to run every Table 1 cell (hebijax.paper.TABLE1) at 3 seeds with
3x the paper's episodes ("<20" counts as 20), from the measured per-lane rate at the largest E
(105 by default); assumptions are printed with it.

`--trace-steps T` also traces T control steps of the same program after the timed chunks (a
T-step `train_chunk` of the experiment's own config, compiled apart, from the trained state; no
episode ends inside it) and prints, per control step, step_trace.py's numbers for the whole
shipped step: kernels and GPU busy time, kernels by kind (Warp's, matmuls, copies, XLA's), the
idle gaps (each charged to the kernel that ends it) and the device-to-host copies (a while loop
of unknown trip count or a conditional reads its predicate back to the host: each is a sync).

Usage:
    python benchmarks/end_to_end.py --lanes 1,3,15,105                       # GPU, paper sizes
    python benchmarks/end_to_end.py --lanes 3 --creatures daisy4 --chunks 1 --trace-steps 20
    python benchmarks/end_to_end.py --tiny --lanes 1,3 --creatures daisy4 --chunks 1   # CPU smoke
"""

from __future__ import annotations

import argparse
import contextlib
import io
import time

import common

CONTROL_DT_S = 0.025
EPISODE_S = 800 * CONTROL_DT_S  # the paper's 20 s episodes
BIPEDS = ("florence", "flori", "flori_arms")


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--creatures", default="daisy4,florence", help="comma-separated creatures")
    p.add_argument("--lanes", type=common.ints, default="1,3,15,105", help="lane counts E")
    p.add_argument("--task", default="walk_forward", help="the single task of every lane")
    p.add_argument("--chunks", type=int, default=2, help="timed chunks (after one warm-up)")
    p.add_argument("--replay-episodes", type=int, default=100, help="replay capacity per lane")
    p.add_argument("--tiny", action="store_true", help="experiments/tiny.py sizes (CPU smoke)")
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    p.add_argument(
        "--trace-steps", type=int, default=0, help="trace this many control steps (0: no trace)"
    )
    common.add_set_option(p)
    args = p.parse_args(argv)
    if args.trace_steps < 0:
        p.error(f"--trace-steps={args.trace_steps}: must be >= 0")
    return args


def experiment(creature: str, lanes: int, args):
    if args.tiny:
        spec = f"experiments/tiny.py:{creature},{args.task},fixed"
    else:
        spec = f"experiments/single_task.py:{creature},{args.task}"
    overrides = {"num_seeds": lanes, "budget_episodes": args.replay_episodes}
    return common.build_experiment(spec, overrides, args.set)


def bench(creature: str, lanes: int, args) -> dict:
    import jax

    exp = experiment(creature, lanes, args)
    steps = exp.chunk_steps
    before = common.device_memory()
    state = jax.block_until_ready(exp.init_state())
    state_bytes = common.tree_bytes(state)
    chunk, lower_s, compile_s = common.aot_compile(exp.train_chunk, state, exp.chunk_key(0))
    state, m = chunk(state, exp.chunk_key(0))  # warm-up: fills the replay, learning starts
    jax.block_until_ready((state, m))
    times, updates = [], 0
    for i in range(1, args.chunks + 1):
        start = time.perf_counter()
        state, m = chunk(state, exp.chunk_key(i))
        jax.block_until_ready((state, m))
        times.append(time.perf_counter() - start)
        updates += int(m["learner"]["updates"][0])
    run_s = sorted(times)[len(times) // 2]
    traced = trace_steps(exp, state, args.trace_steps) if args.trace_steps else None
    per_lane = steps * CONTROL_DT_S / run_s
    mem = common.device_memory()
    if mem and before and "bytes_in_use" in mem:
        used = (mem["bytes_in_use"] - before.get("bytes_in_use", 0)) / lanes / 2**20
    else:
        used = "n/a"
    return {
        "creature": creature,
        "E": lanes,
        "N": steps,
        "robot_s_per_s": lanes * per_lane,
        "per_lane": per_lane,
        "updates_per_chunk": updates / args.chunks,
        "lower_s": lower_s,
        "compile_s": compile_s,
        "chunk_s": run_s,
        "state_mb_per_lane": state_bytes / lanes / 2**20,
        "device_mb_per_lane": used,
        "trace": traced,
    }


DTOH = ("dtoh", "devicetohost", "d2h")  # names of device-to-host copies in CUPTI's records


def trace_steps(exp, state, steps: int) -> dict:
    """Profile `steps` control steps of the experiment's own program (a `steps`-long chunk):
    {"wall_ms", "summary" (step_trace.summarise), "kinds" (by_kind), "gaps" (idle_gaps),
    "dtoh" (device-to-host copies per step), "gpu" (whether the trace had a GPU plane)}."""
    import glob
    import os
    import tempfile

    import jax
    import step_trace
    from jax.profiler import ProfileData

    from hebijax.sacx import agent

    chunk = agent.make_train_chunk(
        exp.agent_config, exp.env_fns, steps, "trace_chunk", exp.per_lane_updates, exp.fixed_updates
    )
    keep = jax.tree.map(lambda x: x.copy(), state)  # the chunk donates its input
    fresh = lambda: jax.tree.map(lambda x: x.copy(), keep)  # noqa: E731
    jax.block_until_ready(chunk(fresh(), exp.chunk_key(0)))  # compile and warm up
    inputs = fresh()
    jax.block_until_ready(inputs)
    start = time.perf_counter()
    jax.block_until_ready(chunk(inputs, exp.chunk_key(1)))
    wall_ms = 1e3 * (time.perf_counter() - start) / steps
    root = tempfile.mkdtemp(prefix="chunk_trace_")
    inputs = fresh()
    jax.block_until_ready(inputs)
    with jax.profiler.trace(root):
        jax.block_until_ready(chunk(inputs, exp.chunk_key(1)))
    files = sorted(glob.glob(os.path.join(root, "**", "*.xplane.pb"), recursive=True))
    events, planes = (
        step_trace.device_events(ProfileData.from_file(files[-1])) if files else ([], [])
    )
    dtoh = sum(any(k in e.name.lower().replace(" ", "") for k in DTOH) for e in events)
    return {
        "wall_ms": wall_ms,
        "summary": step_trace.summarise(events, steps, wall_ms),
        "kinds": step_trace.by_kind(events, steps),
        "gaps": step_trace.idle_gaps(events, steps),
        "dtoh": dtoh / steps,
        "gpu": bool(planes),
        "dir": root,
    }


def trace_text(results: list[dict]) -> str:
    """The traced rows (trace_steps) as markdown, '' when none was traced."""
    import step_trace

    rows, kinds, gaps = [], [], []
    for r in results:
        t = r.get("trace")
        if not t:
            continue
        label = f"{r['creature']} E = {r['E']}"
        s = t["summary"]
        traced = [s["kernels"], s["busy_ms"], s["busy_share"], s["gap_us"], t["dtoh"]]
        rows.append([label, t["wall_ms"], *(traced if t["gpu"] else [""] * 5)])
        kinds += [[label, k, n, ms] for k, (n, ms) in t["kinds"].items()]
        g = t["gaps"]
        if t["gpu"]:
            gaps.append([label, g["idle_ms"], g["long"], g["long_ms"]])
            gaps += [[f"{label}: before {n}", "", c, ms] for n, c, ms in g["top"]]
    if not rows:
        return ""
    head = ["program", "wall ms/control step", "kernels/step", "busy ms/step", "busy share"]
    text = (
        "\nTrace of the shipped control step (a short chunk of the same program, no episode end "
        "inside; `--trace-steps`):\n\n"
        + common.markdown_table(head + ["idle us/kernel", "device-to-host copies/step"], rows)
    )
    return text + step_trace.trace_tables(kinds, gaps) + "\n"


HEADERS = [
    "creature",
    "E",
    "N steps/chunk",
    "robot-s / wall-s (all lanes)",
    "per lane",
    "learner updates / chunk",
    "trace+lower s",
    "XLA compile s",
    "chunk s (median)",
    "state MiB / lane",
    "device MiB in use / lane",
]


def row(r: dict) -> list:
    return [r[k] for k in ("creature", "E", "N", "robot_s_per_s", "per_lane")] + [
        r[k]
        for k in (
            "updates_per_chunk",
            "lower_s",
            "compile_s",
            "chunk_s",
            "state_mb_per_lane",
            "device_mb_per_lane",
        )
    ]


def table1_lane_seconds(factor: int = 3) -> dict[tuple[str, str], float]:
    """Robot-seconds of ONE lane (seed) of each Table 1 cell at `factor`x the paper's episodes."""
    from hebijax import paper

    return {
        (creature, task): factor * paper.paper_upper_bound(v) * EPISODE_S
        for creature, cells in paper.TABLE1.items()
        for task, v in cells.items()
    }


def full_table_estimate(results: list[dict], seeds: int = 3) -> str:
    """Wall time of Table 1 x 3 seeds x 3 budgets from the per-lane rate at the largest E."""
    largest = max(r["E"] for r in results)
    rate = {r["creature"]: r["per_lane"] for r in results if r["E"] == largest}
    legged = rate.get("daisy4", next(iter(rate.values())))
    biped = rate.get("florence", legged)
    cells = table1_lane_seconds()
    lane_rate = {cell: biped if cell[0] in BIPEDS else legged for cell in cells}
    robot_h = seeds * sum(cells.values()) / 3600
    wall_lane_s = {cell: s / lane_rate[cell] for cell, s in cells.items()}  # one lane, wall s
    packed_h = seeds * sum(wall_lane_s.values()) / largest / 3600
    longest = max(wall_lane_s, key=wall_lane_s.get)
    lines = [
        f"Full-table estimate (Table 1: {len(cells)} cells x {seeds} seeds = "
        f"{len(cells) * seeds} lanes, 3x the paper's episodes, '<20' as 20, 20 s episodes; "
        f"{robot_h:,.0f} robot-hours in all):",
        f"- measured per-lane rate at E={largest}: daisy4 {legged:.3g}, florence {biped:.3g}"
        f"{'' if 'florence' in rate else ' (florence not measured: daisy4 rate used)'} "
        "robot-s per wall-s; assumed: daisy6, dog and daisy3 run at daisy4's rate, flori and "
        "flori_arms at florence's, and the rate per lane does not depend on the task",
        f"- one device running {largest} lanes at a time, kept full (lanes of different cells "
        "of one creature share a program with config.task_per_lane; different creatures need "
        f"separate programs, so this is a lower bound): {packed_h:,.1f} h wall",
        f"- every lane on its own share of enough devices: the longest lane, {longest[0]} "
        f"{longest[1]}, takes {wall_lane_s[longest] / 3600:,.1f} h wall",
    ]
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    args = parse(argv)
    with contextlib.redirect_stdout(io.StringIO()):  # mjx prints a "Failed to import warp" notice
        import hebijax.creatures  # noqa: F401
    results = []
    for creature in [c.strip() for c in args.creatures.split(",") if c.strip()]:
        for lanes in args.lanes:
            results.append(bench(creature, lanes, args))
            print(common.markdown_table(HEADERS, [row(results[-1])]).splitlines()[-1], flush=True)
    sizes = "tiny (experiments/tiny.py)" if args.tiny else "paper (experiments/single_task.py)"
    body = (
        (f"VARIANT (not the shipped setup): {', '.join(args.set)}.\n\n" if args.set else "")
        + f"Sizes: {sizes}, task {args.task}, replay {args.replay_episodes} episodes per lane; "
        f"median of {args.chunks} timed chunks after an AOT compile and one warm-up chunk.\n\n"
        + common.markdown_table(HEADERS, [row(r) for r in results])
        + "\n"
        + full_table_estimate(results)
        + trace_text(results)
    )
    common.emit("End-to-end train_chunk throughput vs lanes", body, args.no_write)


if __name__ == "__main__":
    main()
