"""Benchmark: what one synchronous checkpoint of a run's state costs, split three ways.

`hebijax.train` saves the whole `TrainState` after every chunk (`log.checkpoint_every_chunks`,
default 1): parameters, optimiser states and the replay, which holds the run's whole budget per
lane. For the state of a real experiment this times `Checkpointer.save` (device to host, orbax
write, atomic rename) of:
- the whole state, as a run saves it (its replay all zeros, as at a run's start);
- the whole state with the replay's observations filled with noise (a full replay's bytes:
  is an empty replay cheaper to write?);
- the state without its replay (`replay` replaced by an empty tree): the fixed cost of the
  remaining items.
Each case is saved with each of `--compression` (`log.checkpoint_compression`: orbax's zstd,
or none) --saves times into a fresh directory (keep 1, as a run keeps 3); the median is
reported with the state's GB, the GB on disk, GB/s, and the seconds per episode at one save
per chunk.

Usage:
    python benchmarks/checkpoint_save.py                                  # the Dog A/B state
    python benchmarks/checkpoint_save.py --spec experiments/tiny.py --saves 2 --no-write  # smoke
"""

from __future__ import annotations

import argparse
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


def time_saves(state, directory: pathlib.Path, saves: int, compression: str):
    """(median seconds of `saves` Checkpointer.save calls of `state` (steps 1..saves), GB that
    the last one left on disk)."""
    from hebijax.checkpoint import Checkpointer

    shutil.rmtree(directory, ignore_errors=True)
    ckpt = Checkpointer(directory, keep=1, compression=compression)
    times = []
    for step in range(1, saves + 1):
        start = time.perf_counter()
        ckpt.save(step, state, {"chunk": step})
        times.append(time.perf_counter() - start)
    ckpt.close()
    on_disk = sum(f.stat().st_size for f in directory.rglob("*") if f.is_file()) / 1e9
    shutil.rmtree(directory, ignore_errors=True)
    return sorted(times)[len(times) // 2], on_disk


def cases(state) -> list[tuple[str, object]]:
    without = state.replace(replay=())
    return [
        ("whole state (replay zeros)", state),
        ("whole state (replay obs noise)", with_noisy_replay(state)),
        ("without the replay", without),
    ]


HEADERS = [
    "case",
    "compression",
    "GB",
    "GB on disk",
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
    for name, tree in cases(state):
        tree = jax.block_until_ready(tree)
        gb = common.tree_bytes(tree) / 1e9
        for compression in args.compression:
            save_s, disk = time_saves(tree, root / "ckpt", args.saves, compression)
            per_episode = save_s * exp.env_config.episode_steps / exp.chunk_steps
            rows.append([name, compression, gb, disk, save_s, gb / save_s, per_episode])
            print(f"{name}, {compression}: {gb:.3f} GB in {save_s:.2f} s", flush=True)
    body = (
        f"spec `{args.spec}`, overrides `{' '.join(args.set) or '(none)'}`, "
        f"{exp.num_lanes} lanes, {args.saves} saves per case into `{root}`\n\n"
        + common.markdown_table(HEADERS, rows)
    )
    common.emit("Checkpoint save cost (checkpoint_save.py)", body, args.no_write)


if __name__ == "__main__":
    main()
