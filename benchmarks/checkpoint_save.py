"""Benchmark: what one synchronous checkpoint of a run's state costs, split by what it writes.

`hebijax.train` saves the whole `TrainState` after every chunk (`log.checkpoint_every_chunks`,
default 1). On one process the replay's slots go to `checkpoint.ReplayRows` (a base of every
slot that is not all zeros at a process's first save, then per save a delta of the slots written
since the last one) and the rest to orbax; on several processes (and before session 24) the
whole replay is an orbax item. For the state of a real experiment this times `Checkpointer.save`
(device to host, write, atomic rename) of:
- a first save (a base) with the replay all zeros (a run's start) and with its observations as
  noise (a branch, or a resumed process whose replay is full);
- a save one chunk after the last (a delta: the chunk's new slots), replay noise: every later
  save of a run;
- the replay inside the orbax item (`replay_rows=False`), zeros and noise, for comparison;
- the state without its replay: the fixed cost of the remaining items.
The orbax cases run with each of `--compression` (`log.checkpoint_compression`: zstd or none;
replay entries are plain .npy). Each case is saved --saves times (keep 1); the median is
reported with the state's GB, the GB one save leaves on disk (orbax's checkpoint and the
replay entry apart; OCDBT's file layout varies by tens of KB from save to save), GB/s, and the
seconds per episode at one save per chunk.

Usage:
    python benchmarks/checkpoint_save.py                                  # the Dog A/B state
    python benchmarks/checkpoint_save.py --spec experiments/tiny.py --saves 2 --no-write  # smoke
"""

from __future__ import annotations

import argparse
import contextlib
import os
import pathlib
import shutil
import tempfile
import time

import common

DOG_AB = "experiments/single_task.py:dog,stand_upright+lift_foot_1"


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--spec", default=DOG_AB, help="experiments/<file>.py[:<args>]")
    p.add_argument(
        "--set",
        action="append",
        default=None,
        metavar="FIELD=VALUE",
        help="config override, repeatable (default: the two-arm Dog A/B of session 23)",
    )
    p.add_argument("--saves", type=int, default=3, help="timed saves per case (median)")
    p.add_argument(
        "--compression",
        default="zstd,none",
        help="comma-separated log.checkpoint_compression values to time (default: zstd,none)",
    )
    p.add_argument("--dir", default=None, help="where to write (default: a temporary directory)")
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    args = p.parse_args(argv)
    if args.set is None:
        args.set = [] if args.spec != DOG_AB else ["arms=base;guard5:policy_preact_weight=1"]
    if args.saves < 1:
        p.error(f"--saves={args.saves}: must be >= 1")
    from hebijax.checkpoint import COMPRESSIONS

    args.compression = args.compression.split(",")
    for name in args.compression:
        if name not in COMPRESSIONS:
            p.error(f"--compression={name!r}: allowed {COMPRESSIONS}")
    return args


def with_noisy_replay(state):
    """`state` with replay.data.obs filled with uniform noise (same shape and dtype)."""
    import jax
    import jax.numpy as jnp

    obs = state.replay.data.obs
    noise = jax.random.uniform(jax.random.key(0), obs.shape, jnp.float32).astype(obs.dtype)
    return state.replace(replay=state.replay.replace(data=state.replay.data.replace(obs=noise)))


def advanced(state, segments: int):
    """`state` with `segments` more committed replay segments per lane (positions only: a
    delta writes the slots they name, whatever they hold)."""
    r = state.replay
    slots = r.data.log_b.shape[1]
    return state.replace(
        replay=r.replace(pos=(r.pos + segments) % slots, committed=r.committed + segments)
    )


def time_saves(state, directory: pathlib.Path, saves: int, compression: str, mode: str, chunk=0):
    """(median seconds of `saves` Checkpointer.save calls of `state`, GB of the last one's orbax
    checkpoint, GB of its replay entry (mean over the timed saves for deltas; 0 inside)).
    `mode` "first": each save into a fresh directory (a base entry); "delta": after one
    untimed save, each save `chunk` segments on (a delta); "inside": the replay in orbax."""
    from hebijax.checkpoint import Checkpointer

    times = []
    shutil.rmtree(directory, ignore_errors=True)
    ckpt = Checkpointer(directory, keep=1, compression=compression, replay_rows=mode != "inside")
    if mode == "delta":
        ckpt.save(0, state, {"chunk": 0})
    for step in range(1, saves + 1):
        if mode == "first":
            ckpt.close()
            shutil.rmtree(directory, ignore_errors=True)
            ckpt = Checkpointer(directory, keep=1, compression=compression)
        elif mode == "delta":
            state = advanced(state, chunk)
        start = time.perf_counter()
        ckpt.save(step, state, {"chunk": step})
        times.append(time.perf_counter() - start)
    ckpt.close()
    orbax_gb = _bytes(directory / str(saves)) / 1e9
    timed = [directory / "replay" / str(step) for step in range(1, saves + 1)]
    timed = [e for e in timed if e.exists()] or timed  # "first" keeps only the last directory
    entry_gb = sum(_bytes(e) for e in timed) / len(timed) / 1e9
    shutil.rmtree(directory, ignore_errors=True)
    return sorted(times)[len(times) // 2], orbax_gb, entry_gb


def _bytes(path: pathlib.Path) -> int:
    """Bytes of the files under `path` (0 if absent)."""
    total = 0
    for root, _, files in os.walk(path):
        for name in files:
            with contextlib.suppress(FileNotFoundError):  # orbax may still tidy its tmp files
                total += os.stat(os.path.join(root, name)).st_size
    return total


def cases(state) -> list[tuple[str, object, str]]:
    """(name, state, mode) of each case."""
    noisy, without = with_noisy_replay(state), state.replace(replay=())
    return [
        ("first save (base), replay zeros", state, "first"),
        ("first save (base), replay obs noise", noisy, "first"),
        ("a save one chunk on (delta), replay obs noise", noisy, "delta"),
        ("replay inside orbax, zeros", state, "inside"),
        ("replay inside orbax, obs noise", noisy, "inside"),
        ("without the replay", without, "inside"),
    ]


HEADERS = [
    "case",
    "compression",
    "GB",
    "orbax GB per save",
    "replay entry GB per save",
    "save s (median)",
    "GB/s",
    "s per episode at 1 save/chunk",
]


def main(argv=None) -> None:
    args = parse(argv)
    import jax

    exp = common.build_experiment(args.spec, {}, args.set)
    state = jax.block_until_ready(exp.init_state())
    root = pathlib.Path(args.dir or tempfile.mkdtemp(prefix="ckpt_bench_"))
    rows = []
    chunk = exp.chunk_steps // exp.agent_config.segment_length  # segments per lane per chunk
    for name, tree, mode in cases(state):
        tree = jax.block_until_ready(tree)
        gb = common.tree_bytes(tree) / 1e9
        for compression in args.compression:
            save_s, orbax_gb, entry_gb = time_saves(
                tree, root / "ckpt", args.saves, compression, mode, chunk
            )
            per_episode = save_s * exp.env_config.episode_steps / exp.chunk_steps
            row = [name, compression, gb, orbax_gb, entry_gb, save_s, gb / save_s, per_episode]
            rows.append(row)
            print(f"{name}, {compression}: {gb:.3f} GB in {save_s:.2f} s", flush=True)
    body = (
        f"spec `{args.spec}`, overrides `{' '.join(args.set) or '(none)'}`, "
        f"{exp.num_lanes} lanes, {args.saves} saves per case into `{root}`\n\n"
        + common.markdown_table(HEADERS, rows)
    )
    common.emit("Checkpoint save cost (checkpoint_save.py)", body, args.no_write)


if __name__ == "__main__":
    main()
