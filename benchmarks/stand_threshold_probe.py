"""Probe: how the StandUpright threshold depends on its two assumed bounds, from stored runs.

The paper names thresholds for the walk (0.1 m/s), turn (0.05 rad/s) and lift (1 cm) tasks and
the +-0.4 rad attitude bound for all, but none for StandUpright. Ours (`hebijax.tasks.
THRESHOLDS`) are assumptions: a true mean speed of at most 0.05 m/s and a mean StandUpright
reward of at least 0.5 per step. This rescores the first sequences that a run recorded (each
one's speed, return and largest |roll|/|pitch|, in `episodes.jsonl`) under other readings of
those two bounds, with the same window rule (`hebijax.evaluate.episodes_to_threshold`), so a
cell's miss can be told apart from the choice of bound. Runs recorded before the tilt was kept
are skipped (their level test cannot be redone). Nothing is written; the shipped criterion is
the first column, and it must equal each record's stored success (checked).

Usage:
    python benchmarks/stand_threshold_probe.py docs/results/dog_fold docs/results/daisy3_stand
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import pathlib

from hebijax import evaluate, tasks

# (column, max mean speed m/s or None for no bound, min mean reward per step)
READINGS = (
    ("ours: v <= 0.05, r >= 0.5", 0.05, 0.5),
    ("v <= 0.10, r >= 0.5", 0.10, 0.5),
    ("r >= 0.5 only", None, 0.5),
    ("v <= 0.05, r >= 0.75", 0.05, 0.75),
)


def passes(rec: evaluate.SequenceRecord, steps: int, max_speed, min_reward) -> bool:
    level = rec.max_abs_roll_pitch <= tasks.THRESHOLDS["max_abs_roll_pitch"]
    still = max_speed is None or rec.metric <= max_speed
    return level and still and rec.reward >= min_reward * steps


def lane_thresholds(first: list[evaluate.SequenceRecord], steps: int) -> list[int | None]:
    """Episodes to threshold of one lane's stand first sequences under each of READINGS."""
    out = []
    for _, max_speed, min_reward in READINGS:
        rescored = [
            dataclasses.replace(r, success=passes(r, steps, max_speed, min_reward)) for r in first
        ]
        out.append(evaluate.episodes_to_threshold(rescored))
    return out


def probe(run: pathlib.Path) -> list[str]:
    cfg = json.loads((run / "config.json").read_text())
    if not (run / "episodes.jsonl").exists():
        raise SystemExit(f"{run}: no episodes.jsonl (not a hebijax.train workdir?)")
    results = run / "results.json"  # only for the arms' names; a stopped run may have none
    meta = json.loads(results.read_text()).get("meta", {}) if results.exists() else {}
    arms = meta.get("lane_arms") or []
    steps = cfg["env"]["sequence_steps"]
    rows = evaluate.read_episode_rows(run)
    lines = []
    for lane in sorted({r["lane"] for r in rows}):
        first = evaluate.first_sequences(evaluate.records_from_rows(rows, lane), "stand_upright")
        if not first:
            continue
        arm = f" [{arms[lane]}]" if lane < len(arms) and arms[lane] else ""
        name = f"| {run.name}{arm} | {lane} | {len(first)} |"
        if any(r.max_abs_roll_pitch is None for r in first):
            lines.append(f"{name} no tilt recorded: skipped |" + " |" * (len(READINGS) - 1))
            continue
        ours = [passes(r, steps, *READINGS[0][1:]) for r in first]
        if ours != [r.success for r in first]:
            raise SystemExit(f"{run} lane {lane}: the shipped criterion disagrees with the record")
        cells = [_cell(t) for t in lane_thresholds(first, steps)]
        lines.append(f"{name} " + " | ".join(cells) + " |")
    return lines


def _cell(threshold: int | None) -> str:
    return "n.r." if threshold is None else str(threshold)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=pathlib.Path, help="hebijax.train workdirs")
    args = p.parse_args()
    print("| run | lane | stand first sequences | " + " | ".join(c for c, *_ in READINGS) + " |")
    print("|---|---:|---:|" + "---:|" * len(READINGS))
    for run in args.runs:
        for line in probe(run):
            print(line)


if __name__ == "__main__":
    main()
