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

Usage:
    python benchmarks/end_to_end.py --lanes 1,3,15,105                       # GPU, paper sizes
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
    common.add_set_option(p)
    return p.parse_args(argv)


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
    }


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
    )
    common.emit("End-to-end train_chunk throughput vs lanes", body, args.no_write)


if __name__ == "__main__":
    main()
