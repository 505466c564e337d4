"""The paper's evaluation protocol (Hafner et al. 2020, appendix "Method Details").

Per intention, the accumulated intention reward and the success criterion are measured over the
FIRST sequence of every episode in which that intention ran first ("from the set of starting
states"). The performance of an intention after episode e is the average over the last ``window``
(10) such episodes. Episodes-to-threshold is the total episode count of the lane (all episodes,
whatever ran) at which that window first meets the criterion; "not reached" is ``None``.

Our reading of "exceed a threshold": the window is met when the fraction of its episodes that pass
``hebijax.tasks.success`` (task metric threshold AND |roll|, |pitch| <= 0.4 rad throughout) is at
least ``success_rate`` (default 0.5, i.e. the median first sequence shows the minimal behaviour).
For multi-task runs the reported number is the episode count at which ALL tasks have been met.

Everything here is host-side numpy over small per-sequence records.
"""

from __future__ import annotations

import dataclasses
import json
import math
import pathlib
from collections.abc import Iterable, Sequence

import numpy as np

WINDOW = 10
SUCCESS_RATE = 0.5


@dataclasses.dataclass(frozen=True)
class SequenceRecord:
    """One executed sequence of one lane.

    episode: 1-based episode count of the lane; sequence: 0 (first) or 1; task: the intention that
    ran; reward: its accumulated intention reward; success: the task's criterion on privileged
    state; metric: the task's physical measure (e.g. mean speed along the walk direction, m/s);
    max_abs_roll_pitch: the larger of max |roll| and max |pitch| over the sequence (rad; the
    success test's attitude bound is 0.4), None in records written before it was kept.
    """

    episode: int
    sequence: int
    task: str
    reward: float
    success: bool
    metric: float
    max_abs_roll_pitch: float | None = None


@dataclasses.dataclass(frozen=True)
class TaskResult:
    task: str
    episodes_to_threshold: int | None
    final_reward: float | None
    final_metric: float | None
    final_success_rate: float | None
    num_first_sequences: int


def first_sequences(records: Iterable[SequenceRecord], task: str) -> list[SequenceRecord]:
    """The records of ``task`` as the first sequence of an episode, in episode order."""
    chosen = [r for r in records if r.sequence == 0 and r.task == task]
    return sorted(chosen, key=lambda r: r.episode)


def episodes_to_threshold(
    history: Sequence[SequenceRecord], window: int = WINDOW, success_rate: float = SUCCESS_RATE
) -> int | None:
    """First lane episode count at which the last ``window`` first sequences meet the rate."""
    _check_protocol_args(window, success_rate)
    passed = np.asarray([r.success for r in history], dtype=np.float64)
    for end in range(window, len(history) + 1):
        if passed[end - window : end].mean() >= success_rate - 1e-12:
            return history[end - 1].episode
    return None


def task_result(
    records: Sequence[SequenceRecord],
    task: str,
    window: int = WINDOW,
    success_rate: float = SUCCESS_RATE,
) -> TaskResult:
    history = first_sequences(records, task)
    last = history[-window:]
    return TaskResult(
        task=task,
        episodes_to_threshold=episodes_to_threshold(history, window, success_rate),
        final_reward=float(np.mean([r.reward for r in last])) if last else None,
        final_metric=float(np.mean([r.metric for r in last])) if last else None,
        final_success_rate=float(np.mean([r.success for r in last])) if last else None,
        num_first_sequences=len(history),
    )


def lane_results(
    records: Sequence[SequenceRecord],
    tasks: Sequence[str],
    window: int = WINDOW,
    success_rate: float = SUCCESS_RATE,
) -> dict:
    """Per-task results of one lane, and the episodes at which all tasks were met."""
    per_task = {t: task_result(records, t, window, success_rate) for t in tasks}
    reached = [r.episodes_to_threshold for r in per_task.values()]
    all_tasks = None if any(e is None for e in reached) else max(reached)
    num_episodes = max((r.episode for r in records), default=0)
    return {
        "tasks": {t: dataclasses.asdict(r) for t, r in per_task.items()},
        "all_tasks_episodes": all_tasks,
        "num_episodes": num_episodes,
    }


def aggregate_seeds(lanes: Sequence[dict]) -> dict:
    """Mean over seeds of episodes-to-threshold (only where every seed reached it) and finals.

    Each task is aggregated over the lanes that learn it: all lanes of a shared task set, or the
    seeds of its own cell in a task-per-lane run (lanes with different task sets; there the
    all-tasks numbers are None and num_seeds counts the seeds of one cell)."""
    if not lanes:
        raise ValueError("aggregate_seeds: no lanes given")
    tasks = list(dict.fromkeys(t for lane in lanes for t in lane["tasks"]))
    shared = all(list(lane["tasks"]) == list(lanes[0]["tasks"]) for lane in lanes)
    out = {"num_seeds": len(lanes) if shared else len(lanes) // len(tasks), "tasks": {}}
    for t in tasks:
        of_task = [lane for lane in lanes if t in lane["tasks"]]
        eps = [lane["tasks"][t]["episodes_to_threshold"] for lane in of_task]
        finals = [lane["tasks"][t]["final_metric"] for lane in of_task]
        out["tasks"][t] = {
            "episodes_to_threshold": _mean_if_all(eps),
            "episodes_per_seed": eps,
            "seeds_reached": sum(e is not None for e in eps),
            "final_metric": _mean_if_all(finals),
        }
    all_eps = [lane["all_tasks_episodes"] for lane in lanes] if shared else []
    out["all_tasks_episodes"] = _mean_if_all(all_eps)
    out["all_tasks_per_seed"] = all_eps
    out["num_episodes"] = min(lane["num_episodes"] for lane in lanes)
    return out


def aggregate_arms(lanes: Sequence[dict], lane_arms: Sequence[str]) -> dict[str, dict]:
    """`aggregate_seeds` of each config.arms arm's lanes, in the arms' order."""
    if len(lane_arms) != len(lanes):
        raise ValueError(f"{len(lane_arms)} lane arms for {len(lanes)} lanes")
    arms = list(dict.fromkeys(lane_arms))
    return {
        a: aggregate_seeds([lane for lane, b in zip(lanes, lane_arms, strict=True) if b == a])
        for a in arms
    }


def write_results(path: pathlib.Path, lanes: Sequence[dict], meta: dict) -> dict:
    """Write ``results.json``: per-lane results, the seed aggregate, and run metadata.

    A run with several arms (meta["lane_arms"], config.arms) also gets "aggregate_by_arm"; its
    "aggregate" is then the first arm's (the run's progress bar and single-number summaries)."""
    by_arm = aggregate_arms(lanes, meta.get("lane_arms") or [""] * len(lanes))
    results = {"meta": meta, "lanes": list(lanes), "aggregate": next(iter(by_arm.values()))}
    if any(by_arm):  # named arms
        results["aggregate_by_arm"] = by_arm
    tmp = pathlib.Path(str(path) + ".tmp")
    tmp.write_text(json.dumps(results, indent=2, allow_nan=False))
    tmp.replace(path)
    return results


def read_episode_rows(workdir: pathlib.Path) -> list[dict]:
    """The rows of a run's ``episodes.jsonl`` (one per lane and episode)."""
    text = (pathlib.Path(workdir) / "episodes.jsonl").read_text()
    return [json.loads(x) for x in text.splitlines() if x]


def records_from_rows(rows: Sequence[dict], lane: int) -> list[SequenceRecord]:
    """A lane's records from ``episodes.jsonl`` rows (``hebijax.train`` writes them)."""
    return [
        SequenceRecord(
            r["episode"],
            i,
            s["task"],
            s["reward"],
            s["success"],
            s["metric"],
            s.get("max_abs_roll_pitch"),
        )
        for r in rows
        if r["lane"] == lane
        for i, s in enumerate(r["sequences"])
    ]


def apply_stand_reward_bound(
    records: Sequence[SequenceRecord], sequence_steps: int
) -> list[SequenceRecord]:
    """Records scored before ``tasks.THRESHOLDS["stand_min_mean_reward"]`` existed, rescored:
    a stand passes only if it passed AND earned that mean reward per step (the stored reward is
    the sequence's accumulated intention reward), which is exactly today's criterion."""
    from hebijax import tasks

    bound = tasks.THRESHOLDS["stand_min_mean_reward"] * sequence_steps
    return [
        dataclasses.replace(r, success=r.success and r.reward >= bound)
        if tasks.parse_task(r.task).kind == "stand"
        else r
        for r in records
    ]


def rescore_run(workdir: pathlib.Path) -> dict:
    """Rewrite a run's ``results.json`` from its ``episodes.jsonl`` with the stand reward bound
    (for runs recorded before it); episodes.jsonl is left as recorded."""
    workdir = pathlib.Path(workdir)
    cfg = json.loads((workdir / "config.json").read_text())
    old = json.loads((workdir / "results.json").read_text())
    rows = read_episode_rows(workdir)
    meta = old["meta"]
    lane_tasks = meta.get("lane_tasks") or [meta["tasks"]] * len(old["lanes"])
    steps, window, rate = (
        cfg["env"]["sequence_steps"],
        cfg["eval"]["window"],
        cfg["eval"]["success_rate"],
    )
    lanes = [
        lane_results(apply_stand_reward_bound(records_from_rows(rows, e), steps), t, window, rate)
        for e, t in enumerate(lane_tasks)
    ]
    note = "stand successes re-scored with tasks.THRESHOLDS['stand_min_mean_reward']"
    return write_results(workdir / "results.json", lanes, meta | {"rescored": note})


# A first sequence whose max |roll| or |pitch| exceeds this is marked a fall (rad).
FALL_TILT = 1.0


# Why a sequence did not pass, in the order the checks run (`failure_mode`).
FAILURE_MODES = ("passed", "tilted", "short", "short_tilted", "fell", "unrecorded")
FAILURE_MODE_HELP = {
    "passed": "passed the success test",
    "tilted": "task criterion met, but |roll| or |pitch| passed the 0.4 rad bound",
    "short": "level throughout, task criterion missed",
    "short_tilted": "task criterion missed and the 0.4 rad bound passed",
    "fell": f"max tilt above {FALL_TILT} rad, whatever the criterion",
    "unrecorded": "failed; no tilt in the record (written before it was kept)",
}


def failure_mode(r: SequenceRecord, sequence_steps: int, fall_tilt: float = FALL_TILT) -> str:
    """One of `FAILURE_MODES` for a sequence: the success test split into its two parts, the
    task criterion (`tasks.criterion_met` on the stored metric and mean reward) and the
    attitude bound, with falls apart."""
    from hebijax import tasks

    if r.success:
        return "passed"
    if r.max_abs_roll_pitch is None:
        return "unrecorded"
    if r.max_abs_roll_pitch > fall_tilt:
        return "fell"
    met = bool(tasks.criterion_met(tasks.parse_task(r.task), r.metric, r.reward / sequence_steps))
    level = r.max_abs_roll_pitch <= tasks.THRESHOLDS["max_abs_roll_pitch"]
    if level:
        return "short"  # a met criterion on a level sequence would have passed
    return "tilted" if met else "short_tilted"


def failure_counts(
    records: Sequence[SequenceRecord], sequence_steps: int, fall_tilt: float = FALL_TILT
) -> dict[str, int]:
    """How many of `records` fall in each of `FAILURE_MODES` (every mode present, 0 if none)."""
    counts = dict.fromkeys(FAILURE_MODES, 0)
    for r in records:
        counts[failure_mode(r, sequence_steps, fall_tilt)] += 1
    return counts


def first_sequence_strip(records: Sequence[SequenceRecord], fall_tilt: float = FALL_TILT) -> str:
    """One lane's first sequences as text, one token per episode: the rounded return, then
    `*` if it passed the task's criterion and `F` if its max tilt exceeded `fall_tilt`
    (e.g. "342* 41 9F"); the task is named where it changes (multi-task lanes)."""
    tokens, task = [], None
    for r in sorted((r for r in records if r.sequence == 0), key=lambda r: r.episode):
        if r.task != task:
            tokens.append(f"[{r.task}]")
            task = r.task
        fell = r.max_abs_roll_pitch is not None and r.max_abs_roll_pitch > fall_tilt
        tokens.append(f"{r.reward:.0f}{'*' if r.success else ''}{'F' if fell else ''}")
    return " ".join(tokens)


def episode_strips(workdir: pathlib.Path) -> list[str]:
    """`first_sequence_strip` of every lane of a run, each prefixed "lane E (arm):"."""
    workdir = pathlib.Path(workdir)
    rows = read_episode_rows(workdir)
    lanes = sorted({r["lane"] for r in rows})
    arms = {}
    if (workdir / "results.json").exists():
        meta = json.loads((workdir / "results.json").read_text())["meta"]
        arms = dict(enumerate(meta.get("lane_arms") or []))
    out = []
    for e in lanes:
        arm = f" ({arms[e]})" if arms.get(e) else ""
        out.append(f"lane {e}{arm}: {first_sequence_strip(records_from_rows(rows, e))}")
    return out


def main(argv: Sequence[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m hebijax.evaluate",
        description="Print each lane's first-sequence returns (* passed, F fell: max tilt > "
        f"{FALL_TILT} rad), or re-score runs recorded before the StandUpright reward bound.",
    )
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--episodes", nargs="+", metavar="RUN_DIR")
    group.add_argument("--rescore", nargs="+", metavar="RUN_DIR")
    args = parser.parse_args(argv)
    for run in args.episodes or []:
        if not (pathlib.Path(run) / "episodes.jsonl").exists():
            parser.error(f"--episodes {run}: no episodes.jsonl there (a hebijax.train workdir?)")
        print(run)
        print("\n".join(episode_strips(pathlib.Path(run))))
    for run in args.rescore or []:
        agg = rescore_run(pathlib.Path(run))["aggregate"]["tasks"]
        print(run, {t: v["episodes_per_seed"] for t, v in agg.items()})
    return 0


def _mean_if_all(values: Sequence[float | None]) -> float | None:
    if not values or any(v is None for v in values):
        return None
    mean = float(np.mean(values))
    return None if math.isnan(mean) else mean


def _check_protocol_args(window: int, success_rate: float) -> None:
    if not isinstance(window, int) or window < 1:
        raise ValueError(f"eval.window={window!r}: must be a positive integer")
    if not 0.0 < success_rate <= 1.0:
        raise ValueError(f"eval.success_rate={success_rate!r}: must be in (0, 1]")


if __name__ == "__main__":
    raise SystemExit(main())
