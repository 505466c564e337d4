"""Probe of a finished run's records: is tilt the price of the task's metric (e.g. speed)?

Reads a `hebijax.train` workdir's `episodes.jsonl` (no simulation) and bins the first sequences
of `--task` from `--from-episode` on by their metric (`hebijax.tasks.task_metric`: m/s for walk,
rad/s for turn, m for lift), leaving out falls (max tilt above `evaluate.FALL_TILT`). Per bin it
prints the count, the median and the range of the max |roll| or |pitch|, how many stayed
within the 0.4 rad bound and how many passed. If faster sequences tilt more, the tilt bound is
the price of speed; if they tilt less, the tilt belongs to a gait not yet learned.

Usage:
    python benchmarks/tilt_by_metric.py docs/results/cpu_walk/learned --task walk_forward \
        --from-episode 134 --edges 0,0.1,0.15,0.2,0.3
"""

from __future__ import annotations

import argparse
import pathlib
from collections.abc import Sequence

import numpy as np

from hebijax import evaluate

TILT_BOUND = 0.4  # rad, hebijax.tasks.THRESHOLDS["max_abs_roll_pitch"]


def tilt_by_metric(
    records: Sequence[evaluate.SequenceRecord],
    edges: Sequence[float],
    fall_tilt: float = evaluate.FALL_TILT,
    bound: float = TILT_BOUND,
) -> list[dict]:
    """Rows per bin [edges[i], edges[i+1]) of the metric, over records that did not fall:
    n, median / min / max of the max tilt (None when empty), n within `bound`, n passed."""
    kept = [r for r in records if r.max_abs_roll_pitch is not None]
    kept = [r for r in kept if r.max_abs_roll_pitch <= fall_tilt]
    rows = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        inside = [r for r in kept if lo <= r.metric < hi]
        tilt = np.asarray([r.max_abs_roll_pitch for r in inside])
        rows.append(
            {
                "lo": lo,
                "hi": hi,
                "n": len(inside),
                "median_tilt": float(np.median(tilt)) if len(tilt) else None,
                "min_tilt": float(tilt.min()) if len(tilt) else None,
                "max_tilt": float(tilt.max()) if len(tilt) else None,
                "level": int(np.sum(tilt <= bound)),
                "passed": sum(r.success for r in inside),
            }
        )
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("workdir", type=pathlib.Path)
    parser.add_argument("--task", required=True)
    parser.add_argument("--lane", type=int, default=None, help="one lane (default: all lanes)")
    parser.add_argument("--from-episode", type=int, default=1)
    parser.add_argument("--edges", default="0,0.05,0.1,0.15,0.2,0.3,1")
    args = parser.parse_args(argv)
    edges = [float(x) for x in args.edges.split(",")]
    if len(edges) < 2 or any(b <= a for a, b in zip(edges[:-1], edges[1:], strict=True)):
        parser.error(f"--edges must be at least two increasing numbers, got {args.edges!r}")
    rows = evaluate.read_episode_rows(args.workdir)
    lanes = sorted({r["lane"] for r in rows}) if args.lane is None else [args.lane]
    records = [
        rec
        for lane in lanes
        for rec in evaluate.first_sequences(evaluate.records_from_rows(rows, lane), args.task)
        if rec.episode >= args.from_episode
    ]
    if not records:
        parser.error(f"no first sequences of {args.task!r} from episode {args.from_episode} on")
    falls = sum(
        r.max_abs_roll_pitch is not None and r.max_abs_roll_pitch > evaluate.FALL_TILT
        for r in records
    )
    print(
        f"{args.workdir} {args.task} lanes {lanes}, episodes >= {args.from_episode}: "
        f"{len(records)} first sequences, {falls} falls left out"
    )
    print("metric bin      n  median tilt  range          within 0.4  passed")
    for b in tilt_by_metric(records, edges):
        spread = "-" if not b["n"] else f"{b['min_tilt']:.2f}-{b['max_tilt']:.2f}"
        med = "-" if b["median_tilt"] is None else f"{b['median_tilt']:.2f}"
        print(
            f"[{b['lo']:.2f}, {b['hi']:.2f})  {b['n']:3d}  {med:>11}  {spread:<13}"
            f"  {b['level']:10d}  {b['passed']:6d}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
