"""Benchmark: what `hebijax.train`'s persistent compilation cache saves on a rerun or resume.

Runs the same `python -m hebijax.train` command three times in fresh processes, each in a new
workdir, with JAX_COMPILATION_CACHE_DIR pointing at a new, empty directory:
  1. cache off (JAX_COMPILATION_CACHE_DIR set but empty): the compile as it was before the cache;
  2. cache on, empty: compiles and writes the cache;
  3. cache on, warm: the same programs, loaded from the cache.
Each process's wall time is measured from start to exit (imports, build, compile, the episodes).
Prints the table and (unless --no-write) appends it to benchmarks/RESULTS.md.

Usage:
    python benchmarks/compile_cache.py                                  # quickstart, 1 episode
    python benchmarks/compile_cache.py --spec single_task.py:dog,stand_upright --seeds 3
"""

from __future__ import annotations

import argparse
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import common

ROOT = pathlib.Path(__file__).resolve().parents[1]


def run_train(spec: str, seeds: int, episodes: int, workdir: pathlib.Path, cache: str) -> float:
    """Wall seconds of one fresh `hebijax.train` process (raises if it fails)."""
    cmd = [
        sys.executable,
        "-m",
        "hebijax.train",
        f"--config={ROOT / 'experiments' / spec}",
        f"--config.num_seeds={seeds}",
        f"--config.budget_episodes={episodes}",
        "--config.log.tensorboard=False",
        f"--workdir={workdir}",
    ]
    env = dict(os.environ, JAX_COMPILATION_CACHE_DIR=cache)
    start = time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{done.stderr[-2000:]}")
    return wall


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--spec", default="quickstart.py", help="experiments/<file>.py[:args]")
    p.add_argument("--seeds", type=int, default=1, help="config.num_seeds (lanes)")
    p.add_argument("--episodes", type=int, default=1, help="config.budget_episodes")
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        cache = tmp / "cache"
        cases = [("off", ""), ("on, empty cache", str(cache)), ("on, warm cache", str(cache))]
        rows = []
        for i, (name, where) in enumerate(cases):
            wall = run_train(args.spec, args.seeds, args.episodes, tmp / f"run{i}", where)
            entries = len(list(cache.glob("*"))) if cache.exists() else 0
            rows.append([name, round(wall, 1), entries])
            print(f"{name}: {wall:.1f} s", flush=True)
    saved = rows[0][1] - rows[2][1]
    body = (
        f"`hebijax.train --config=experiments/{args.spec} --config.num_seeds={args.seeds} "
        f"--config.budget_episodes={args.episodes}`, each case a fresh process and a new "
        "workdir; wall time from start to exit.\n\n"
        + common.markdown_table(["compile cache", "wall s", "cache entries after"], rows)
        + f"\nThe warm cache saves {saved:.1f} s of {rows[0][1]:.1f} s "
        f"({rows[2][1] / rows[0][1]:.2f}x the wall time without it).\n"
    )
    common.emit("Compile cache: a rerun of the same config", body, args.no_write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
