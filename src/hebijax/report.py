"""Paper-style result tables with the paper's numbers side by side, and learning-curve plots.

    python -m hebijax.report RUN_DIR [RUN_DIR ...] [--out report.md]

Without --out the report goes into RUN_DIR (one run) or into the folder that holds all the runs.

Each RUN_DIR is a ``hebijax.train`` workdir holding ``config.json``, ``results.json`` and
``episodes.jsonl``. Tables follow the paper: Table 1 (single task), the multi-task totals,
Table 2 (ReachTarget) and the terrain h_max ablation. Cells read ``ours / paper (ratio)`` where the
ratio is ours / paper (below 1 is faster than the paper); "n.r." is not reached within the budget.
PNG learning curves (first-sequence intention return per episode, one line per seed) and, where
the run kept its ``metrics.jsonl`` (or ``.gz``), learner diagnostics per lane (mean Q, policy std,
saturated policy means, Retrace trace coefficient, ...) are written next to the report.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import gzip
import json
import os
import pathlib
import sys
from collections.abc import Sequence

from hebijax import evaluate, paper

TABLE1_COLUMNS = ("stand_upright", "lift_foot_1", "turn_left", "walk_left", "walk_forward")


@dataclasses.dataclass(frozen=True)
class Run:
    path: pathlib.Path
    config: dict
    results: dict
    episodes: list[dict]
    branch: dict | None = None  # branch.json of a `hebijax.train --branch_from` run
    label: str | None = None  # the run's name in tables and plot files; None: the folder's name

    @property
    def name(self) -> str:
        return self.label or self.path.name

    @property
    def creature(self) -> str:
        return self.config["creature"]

    @property
    def tasks(self) -> tuple[str, ...]:
        return tuple(t.strip() for t in self.config["tasks"].split(",") if t.strip())

    @property
    def family(self) -> str:
        return self.config.get("family", "single_task")

    @property
    def single_task_cells(self) -> tuple[str, ...]:
        """Tasks this run measured as single-task cells: its one task, or every task of a
        task-per-lane run (`config.task_per_lane`)."""
        if self.family != "single_task":
            return ()
        if self.config.get("task_per_lane") or len(self.tasks) == 1:
            return self.tasks
        return ()


def load_run(path: pathlib.Path) -> Run:
    missing = [n for n in ("config.json", "results.json") if not (path / n).exists()]
    if missing:
        raise FileNotFoundError(
            f"{path}: not a finished hebijax run (missing {', '.join(missing)})"
        )
    episodes_file = path / "episodes.jsonl"
    episodes = []
    if episodes_file.exists():
        episodes = [json.loads(line) for line in episodes_file.read_text().splitlines() if line]
    return Run(
        path=path,
        config=json.loads((path / "config.json").read_text()),
        results=json.loads((path / "results.json").read_text()),
        episodes=episodes,
        branch=json.loads((path / "branch.json").read_text())
        if (path / "branch.json").exists()
        else None,
    )


def branch_note(run: Run) -> str | None:
    """ "branched from SRC after N episodes (changed: field=value, ...)", or None."""
    if run.branch is None:
        return None
    changed = ", ".join(f"{k}={v['to']}" for k, v in run.branch["changed"].items()) or "nothing"
    source = pathlib.Path(run.branch["from"]).name
    return f"branched from {source} after {run.branch['episodes']} episodes (changed: {changed})"


def mark_branch(ax, run: Run) -> None:
    """A dotted vertical line where a branched run leaves its source."""
    if run.branch is not None:
        ax.axvline(run.branch["episodes"] + 0.5, color="0.4", ls=":", lw=1, label="branch")


def _fmt_ours(value: float | None) -> str:
    return "n.r." if value is None else f"{value:.0f}"


def cell(ours: float | None, reference: int | str | None) -> str:
    """'ours / paper (ratio)'; the ratio is omitted where either side has no number."""
    ref_num = paper.paper_upper_bound(reference)
    text = f"{_fmt_ours(ours)} / {reference if reference is not None else '—'}"
    if ours is not None and ref_num:
        text += f" ({ours / ref_num:.2f}x)"
    return text


def _fmt_velocity(value: float | None) -> str:
    return "—" if value is None else f"{value:.2f}"


def _agg_task(run: Run, task: str) -> dict | None:
    return run.results["aggregate"]["tasks"].get(task)


def arm_aggregates(run: Run) -> list[tuple[str, dict]]:
    """(arm name, seed aggregate) per config.arms arm of a run; [("", aggregate)] without arms."""
    by_arm = run.results.get("aggregate_by_arm")
    return list(by_arm.items()) if by_arm else [("", run.results["aggregate"])]


# Config fields that do not change what a run learns, or that the tables show otherwise (arms as
# [arm]); every other field that differs from the experiment's default tags the run.
_UNTAGGED_FIELDS = frozenset(
    {"seed", "num_seeds", "budget_episodes", "chunk_episodes", "log", "eval", "realtime", "arms"}
)
_EXPERIMENTS = pathlib.Path(__file__).resolve().parents[2] / "experiments"


@functools.cache
def _single_task_default(creature: str, tasks: str) -> dict:
    """What experiments/single_task.py gives `creature` and the `+`-joined `tasks`, as a dict."""
    from hebijax.config import load_experiment

    spec = f"{_EXPERIMENTS / 'single_task.py'}:{creature},{tasks}"
    return json.loads(load_experiment(spec).to_json_best_effort())


# One tag for a run (or arm) of the learner every experiment ran before session 35
# (configs.SEED_LEARNER) instead of one per field.
SEED_LEARNER_TAG = "seed learner: U = 1, no trust region"


def arm_config(config: dict, arm: str) -> dict:
    """`config` with arm `arm`'s per-lane agent fields (its config.arms items) applied; `config`
    itself for "" or an arm that sets nothing."""
    from hebijax import configs

    items = dict(configs.split_arms(config.get("arms", ""))).get(arm, "") if arm else ""
    agent = dict(config.get("agent") or {})
    for item in (i.strip() for i in items.split(",") if i.strip()):
        field, _, value = (x.strip() for x in item.partition("="))
        agent[field] = configs.arm_value(value)
    return {**config, "agent": agent} if items else config


def setting_tags(run: Run, arm: str = "") -> tuple[str, ...]:
    """``field=value`` for every field where a single-task run's config (with arm `arm`'s fields
    applied) differs from what ``experiments/single_task.py`` gives its creature and tasks today
    (a variant, e.g. ``agent.obs_16bit=True``). Fields added since the run count as their
    defaults then: today's, except the learner's five (``configs.SEED_LEARNER``'s, what such a
    run ran). Those five, all at the seed's values, are one tag, `SEED_LEARNER_TAG`. The physics
    is tagged by the implementation that ran, where it is not MJX's JAX one. () for other
    families, or where the experiments folder is not beside the package (an installed wheel)."""
    spec_file = _EXPERIMENTS / "single_task.py"
    if run.family != "single_task" or not spec_file.exists():
        return ()
    from hebijax import configs

    default = _single_task_default(run.creature, "+".join(run.tasks))
    # A learner field missing from a run's full agent section (one that has U, a field since
    # the first run) was added after the run, which ran AgentConfig's default: the seed's. A
    # config without them (hand-written) counts as today's defaults throughout.
    config = dict(run.config)
    if "learner_steps_per_env_step" in (config.get("agent") or {}):
        config["agent"] = configs.SEED_LEARNER | dict(config["agent"])
    config = configs.with_defaults(arm_config(config, arm), default)
    # The physics that ran, against MJX's JAX physics of every run before "auto" (Warp's equals
    # it; a tag says which ran, not a different setting).
    config["physics_impl"], default["physics_impl"] = ran_physics_impl(run), "jax"
    ours, theirs = configs.flat(config), configs.flat(default)
    keys = [
        k
        for k in sorted(set(ours) | set(theirs))
        if ours.get(k) != theirs.get(k) and k.split(".")[0] not in _UNTAGGED_FIELDS
    ]
    seed = {f"agent.{k}": v for k, v in configs.SEED_LEARNER.items()}
    if set(seed) <= set(keys) and all(ours.get(k) == v for k, v in seed.items()):
        return (SEED_LEARNER_TAG, *(f"{k}={ours.get(k)!r}" for k in keys if k not in seed))
    return tuple(f"{k}={ours.get(k)!r}" for k in keys)


def ran_physics_impl(run: Run) -> str:
    """The MJX implementation a run stepped: results.json's record (since "auto"), else its
    config's choice ("jax" before the field)."""
    meta = run.results.get("meta", {})
    return meta.get("physics_impl") or run.config.get("physics_impl", "jax")


def _arm_cells(run: Run, task: str, ref) -> list[str]:
    """One Table 1 cell text per arm of `run` that measured `task` ("... [arm]" with arms, and a
    tag per setting that differs from the experiment's default)."""
    cells = []
    for arm, agg in arm_aggregates(run):
        a = agg["tasks"].get(task)
        if a:
            tags = (
                ([arm] if arm else [])
                + list(setting_tags(run, arm))
                + (["branch"] if run.branch is not None else [])
            )
            cells.append(cell(a["episodes_to_threshold"], ref) + "".join(f" [{t}]" for t in tags))
    return cells


def table1(runs: Sequence[Run]) -> str:
    single = [r for r in runs if r.single_task_cells]
    creatures = sorted({r.creature for r in single}, key=_creature_order)
    if not creatures:
        return ""
    head = "| creature | " + " | ".join(TABLE1_COLUMNS) + " | walk_forward velocity (m/s) |"
    lines = [
        "### Table 1: single task, episodes to threshold (ours / paper)",
        "",
        head,
        "|" + "---|" * (len(TABLE1_COLUMNS) + 2),
    ]
    repeated = False
    for c in creatures:
        row = [c]
        for task in TABLE1_COLUMNS:
            ref = paper.paper_episodes(c, task)
            # one per run (and arm) that measured this cell
            cells = [x for r in single if r.creature == c for x in _arm_cells(r, task, ref)]
            repeated |= len(cells) > 1
            row.append("; ".join(cells) if cells else f"— / {ref or '—'}")
        ref_v = paper.TABLE1_WALK_FORWARD_VELOCITY.get(c) or "—"
        # the final velocity of each run (and arm) that measured the walk cell, in cell order
        vels = [
            _fmt_velocity(agg["tasks"]["walk_forward"]["final_metric"])
            for r in single
            if r.creature == c and "walk_forward" in r.single_task_cells
            for _, agg in arm_aggregates(r)
            if agg["tasks"].get("walk_forward")
        ]
        row.append(f"{'; '.join(vels) if vels else '—'} / {ref_v}")
        lines.append("| " + " | ".join(row) + " |")
    if repeated:
        lines += [
            "",
            "Cells with several values (`;`): one per run, in the order of the Runs table, and "
            "one per arm (`[arm]`, config.arms: the same seeds, one setting of the per-lane "
            "agent fields each). `[field=value]`: a run whose config differs there from what "
            "its experiment gives by default (a variant, not the shared defaults). "
            "`[branch]`: a run branched from another (`--branch_from`), whose episodes up to "
            "the branch point are its source's, so not an independent seed.",
        ]
    return "\n".join(lines) + "\n"


def table_multi(runs: Sequence[Run]) -> str:
    multi = [r for r in runs if r.family == "multi_task"]
    if not multi:
        return ""
    lines = [
        "### Multi-task (SAC-U: walk_forward, walk_backward, stand_upright), all tasks",
        "",
        "| creature | episodes, all tasks (ours / paper) | per task (ours) |",
        "|---|---|---|",
    ]
    for r in sorted(multi, key=lambda r: _creature_order(r.creature)):
        agg = r.results["aggregate"]
        per = ", ".join(
            f"{t}: {_fmt_ours(v['episodes_to_threshold'])}" for t, v in agg["tasks"].items()
        )
        total = cell(agg["all_tasks_episodes"], paper.MULTI_TASK_TOTAL.get(r.creature))
        lines.append(f"| {r.creature} | {total} | {per} |")
    return "\n".join(lines) + "\n"


def table_reach(runs: Sequence[Run]) -> str:
    reach = [r for r in runs if r.family == "reach_target"]
    if not reach:
        return ""
    lines = [
        "### Table 2: ReachTarget, episodes (ours / paper)",
        "",
        "| creature | variant | reach_target |",
        "|---|---|---|",
    ]
    for r in sorted(reach, key=lambda r: _creature_order(r.creature)):
        variant = r.config.get("variant", r.config.get("scheduler"))
        agg = _agg_task(r, "reach_target")
        ref = paper.REACH_TARGET.get(r.creature, {}).get(variant)
        lines.append(
            f"| {r.creature} | {variant} | "
            f"{cell(agg['episodes_to_threshold'] if agg else None, ref)} |"
        )
    return "\n".join(lines) + "\n"


def _h_max(run: Run) -> float:
    return float(run.config["env"]["h_max"])


def table_terrain(runs: Sequence[Run]) -> str:
    rough = [r for r in runs if r.family == "rough_terrain"]
    if not rough:
        return ""
    lines = [
        "### Uneven terrain: walk_forward on pedestals U(0, h_max)",
        "",
        "| creature | h_max (cm) | episodes (ours) | paper's largest h_max (cm) |",
        "|---|---|---|---|",
    ]
    for r in sorted(rough, key=lambda r: (_creature_order(r.creature), _h_max(r))):
        agg = _agg_task(r, "walk_forward")
        lines.append(
            f"| {r.creature} | {100 * _h_max(r):.0f} | "
            f"{_fmt_ours(agg['episodes_to_threshold'] if agg else None)} | "
            f"{paper.TERRAIN_H_MAX_CM.get(r.creature, '—')} |"
        )
    return "\n".join(lines) + "\n"


def first_sequence_curves(run: Run, task: str) -> dict[int, list[tuple[int, float]]]:
    """Per lane, (episode, first-sequence return) of the episodes where `task` ran first."""
    curves: dict[int, list[tuple[int, float]]] = {}
    for e in run.episodes:
        first = e["sequences"][0]
        if first["task"] == task:
            curves.setdefault(e["lane"], []).append((e["episode"], first["reward"]))
    return dict(sorted(curves.items()))


def lane_threshold(run: Run, lane: int, task: str) -> int | None:
    """The lane's episodes to threshold on `task` from results.json (None: not reached)."""
    lanes = run.results.get("lanes") or []
    if lane >= len(lanes):
        return None
    return (lanes[lane].get("tasks", {}).get(task) or {}).get("episodes_to_threshold")


def curve_panels(
    run: Run, task: str
) -> list[tuple[str | None, list[tuple[int, list, int | None]]]]:
    """The learning-curve panels of one task: one per arm of the run (in the arms' order), or a
    single panel (arm None) without arms; each holds (lane, [(episode, return)], threshold)."""
    lane_arms = run.results.get("meta", {}).get("lane_arms") or []
    arms = list(dict.fromkeys(lane_arms)) if len(set(lane_arms)) > 1 else [None]
    panels: dict[str | None, list] = {arm: [] for arm in arms}
    for lane, pts in first_sequence_curves(run, task).items():
        arm = lane_arms[lane] if arms != [None] and lane < len(lane_arms) else None
        panels.setdefault(arm, []).append((lane, pts, lane_threshold(run, lane, task)))
    return [(arm, lanes) for arm, lanes in panels.items() if lanes]


def plot_curves(run: Run, out_dir: pathlib.Path) -> list[pathlib.Path]:
    """One PNG per task: first-sequence intention return per episode, a line per lane, a star
    where the lane met the threshold, and one panel (shared axes) per arm of an A/B run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    for task in run.tasks:
        panels = curve_panels(run, task) or [(None, [])]
        cols = min(len(panels), 4)
        rows = -(-len(panels) // cols)
        fig, axes = plt.subplots(
            rows,
            cols,
            figsize=(6 if cols == 1 else 3.6 * cols, 3.5 * rows),
            sharex=True,
            sharey=True,
            squeeze=False,
        )
        ref = paper.paper_episodes(run.creature, task) if run.family == "single_task" else None
        for ax, (arm, lanes) in zip(axes.flat, panels, strict=False):
            for lane, pts, threshold in lanes:
                (line,) = ax.plot(
                    *zip(*pts, strict=True), marker=".", ms=3, lw=1, label=f"lane {lane}"
                )
                at = dict(pts).get(threshold)
                if at is not None:
                    ax.plot([threshold], [at], marker="*", ms=12, color=line.get_color(), mec="k")
            if ref is not None:
                ax.axvline(paper.paper_upper_bound(ref), color="k", ls="--", lw=1, label="paper")
            mark_branch(ax, run)
            ax.set_title(
                f"arm {arm}" if arm else f"{run.creature} {task} ({run.family})", fontsize=9
            )
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=7)
        for ax in axes.flat[len(panels) :]:
            ax.set_visible(False)
        for ax in axes[-1]:
            ax.set_xlabel("episode")
        for ax in axes[:, 0]:
            ax.set_ylabel("first-sequence return")
        if panels[0][0] is not None:
            fig.suptitle(f"{run.creature} {task} ({run.family}); * = threshold met", fontsize=10)
        fig.tight_layout()
        path = out_dir / f"{run.creature}_{run.family}_{task}_{run.name}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(path)
    return written


def _cells(run: Run) -> list[tuple[str, str, list[int]]]:
    """(task, arm, lanes) of every task a run measured, per arm ("" without arms)."""
    meta = run.results.get("meta", {})
    lane_tasks = meta.get("lane_tasks") or [list(run.tasks)] * len(run.results["lanes"])
    lane_arms = meta.get("lane_arms") or [""] * len(lane_tasks)
    cells: dict[tuple[str, str], list[int]] = {}
    for lane, (names, arm) in enumerate(zip(lane_tasks, lane_arms, strict=True)):
        for task in names:
            cells.setdefault((task, arm or ""), []).append(lane)
    return [(task, arm, lanes) for (task, arm), lanes in cells.items()]


def first_sequence_records(run: Run, task: str, lanes: Sequence[int]) -> list:
    """The `evaluate.SequenceRecord`s of `task`'s first sequences on `lanes`."""
    rows = [r for r in run.episodes if r["lane"] in set(lanes)]
    return [
        rec
        for lane in lanes
        for rec in evaluate.first_sequences(evaluate.records_from_rows(rows, lane), task)
    ]


def failure_blocks(run: Run, task: str, lanes: Sequence[int], blocks: int = 4) -> list[dict]:
    """`evaluate.failure_counts` of `task`'s first sequences on `lanes`, in `blocks` equal spans
    of the run's episodes, with their mean metric and mean return:
    [{"episodes": (first, last), "metric": m, "return": r, mode: count, ...}, ...]."""
    steps = run.config["env"]["sequence_steps"]
    records = first_sequence_records(run, task, lanes)
    last = max((r.episode for r in records), default=0)
    edges = [round(i * last / blocks) for i in range(blocks + 1)]
    out = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        span = [r for r in records if lo < r.episode <= hi]
        if span:
            means = {
                "metric": sum(r.metric for r in span) / len(span),
                "return": sum(r.reward for r in span) / len(span),
            }
            counts = evaluate.failure_counts(span, steps)
            out.append({"episodes": (lo + 1, hi)} | means | counts)
    return out


# What "mean metric" is per task kind (tasks.task_metric).
METRIC_HELP = (
    "the task's measure, averaged over the span's first sequences (walk: speed along the "
    "direction, m/s; turn: yaw rate, rad/s; lift: the foot's height, m; stand: |v_xy|, m/s)"
)


def table_failures(runs: Sequence[Run]) -> str:
    """Why first sequences did not pass, per run, task and arm, over quarters of the run."""
    lines = [
        "### Why first sequences fail (counts over the lanes of each cell)",
        "",
        "; ".join(f"{m}: {evaluate.FAILURE_MODE_HELP[m]}" for m in evaluate.FAILURE_MODES) + ".",
        "",
        f"mean metric: {METRIC_HELP}; mean return: the intention's reward per sequence.",
        "",
        "| run | task | episodes | sequences | mean metric | mean return | "
        + " | ".join(evaluate.FAILURE_MODES)
        + " |",
        "|---|---|---|---|---|---|" + "---|" * len(evaluate.FAILURE_MODES),
    ]
    n = 0
    for r in runs:
        if not r.episodes:
            continue
        for task, arm, lanes in _cells(r):
            for b in failure_blocks(r, task, lanes):
                total = sum(b[m] for m in evaluate.FAILURE_MODES)
                counts = " | ".join(str(b[m]) for m in evaluate.FAILURE_MODES)
                name = f"{task} [{arm}]" if arm else task
                first, last = b["episodes"]
                means = f"{b['metric']:.3f} | {b['return']:.1f}"
                lines.append(
                    f"| {r.name} | {name} | {first}-{last} | {total} | {means} | {counts} |"
                )
                n += 1
    return "\n".join(lines) + "\n" if n else ""


def _fmt_rate(value: float | None) -> str:
    return "—" if value is None else f"{value:.1f}"


def table_seeds(runs: Sequence[Run]) -> str:
    """Per run, task and arm: each seed's episodes to threshold (n.r. where not reached) and its
    success rate over the last window of first sequences, lanes in seed order."""
    lines = [
        f"### Per seed (episodes to threshold; success rate of the last {evaluate.WINDOW} first "
        "sequences)",
        "",
        "| run | task | episodes run | episodes to threshold, per seed | seeds reached "
        "| final success rate, per seed |",
        "|---|---|---|---|---|---|",
    ]
    for r in runs:
        for task, arm, lanes in _cells(r):
            settings = "".join(f" [{t}]" for t in setting_tags(r, arm))
            per_lane = [r.results["lanes"][lane]["tasks"].get(task) for lane in lanes]
            per_lane = [t for t in per_lane if t]
            if not per_lane:
                continue
            reached = [t["episodes_to_threshold"] for t in per_lane]
            name = (f"{task} [{arm}]" if arm else task) + settings
            thresholds = ", ".join(_fmt_ours(e) for e in reached)
            rates = ", ".join(_fmt_rate(t["final_success_rate"]) for t in per_lane)
            count = sum(e is not None for e in reached)
            episodes = r.results["aggregate"]["num_episodes"]
            lines.append(
                f"| {r.name} | {name} | {episodes} | {thresholds} | {count} of "
                f"{len(reached)} | {rates} |"
            )
    return "\n".join(lines) + "\n" if len(lines) > 4 else ""


def branch_source(run: Run, runs: Sequence[Run]) -> Run | None:
    """The run among `runs` that `run` was branched from (`hebijax.train --branch_from`): the
    one, run past the branch point, whose episode rows up to it are the rows the branch copied.
    Matched by content, so a source copied elsewhere (docs/results) is found too."""
    if run.branch is None:
        return None
    n = run.branch["episodes"]
    head = [e for e in run.episodes if e["episode"] <= n]
    for other in runs:
        if other is run or max((e["episode"] for e in other.episodes), default=0) <= n:
            continue
        if [e for e in other.episodes if e["episode"] <= n] == head:
            return other
    return None


def _window_means(records: list, lo: int, hi: int) -> tuple[float, float, int, int]:
    span = [r for r in records if lo < r.episode <= hi]
    n = max(len(span), 1)
    metric, ret = sum(r.metric for r in span) / n, sum(r.reward for r in span) / n
    return metric, ret, sum(r.success for r in span), len(span)


def table_branches(runs: Sequence[Run], window: int = 20) -> str:
    """Each branch beside its source (among `runs`), from the branch point on, in windows of
    `window` episodes that both runs completed: the A/B of the branch's changed fields."""
    lines = [
        "### Branches beside their sources (first sequences after the branch point)",
        "",
        f"mean metric: {METRIC_HELP}; passed: first sequences that met the task's criterion.",
        "",
        "| branch (changed) | source | task | episodes | mean metric: source / branch "
        "| mean return: source / branch | passed: source / branch |",
        "|---|---|---|---|---|---|---|",
    ]
    n = 0
    for r in runs:
        src = branch_source(r, runs)
        if src is None:
            continue
        start = r.branch["episodes"]
        changed = ", ".join(f"{k}={v['to']}" for k, v in r.branch["changed"].items()) or "—"
        for task, arm, lanes in _cells(r):
            a, b = (first_sequence_records(x, task, lanes) for x in (src, r))
            end = min(max((x.episode for x in recs), default=0) for recs in (a, b))
            name = f"{task} [{arm}]" if arm else task
            for lo in range(start, end, window):
                hi = min(lo + window, end)
                ma, ra, pa, na = _window_means(a, lo, hi)
                mb, rb, pb, nb = _window_means(b, lo, hi)
                lines.append(
                    f"| {r.name} ({changed}) | {src.name} | {name} | {lo + 1}-{hi} "
                    f"| {ma:.3f} / {mb:.3f} | {ra:.1f} / {rb:.1f} | {pa}/{na} / {pb}/{nb} |"
                )
                n += 1
    return "\n".join(lines) + "\n" if n else ""


# Per-lane learner diagnostics to plot (agent.LEARNER_DIAGNOSTICS); keys a run lacks are skipped.
DIAGNOSTIC_PANELS = (
    "mean_q",
    "mean_std",
    "frac_mean_saturated",
    "frac_tanh_dead",
    "mean_trace",
    "policy_grad_norm",
    "kl_mean_to_target",
    "mean_action_change",
)
# Panels drawn on a log axis: a frozen policy shows as a fall by orders of magnitude (Finding 9;
# exact zeros are left out of the line).
LOG_PANELS = ("policy_grad_norm", "kl_mean_to_target")


def load_metrics(path: pathlib.Path) -> list[dict]:
    """Rows of a run's metrics.jsonl or metrics.jsonl.gz ([] when it kept neither)."""
    for name, opener in (("metrics.jsonl", open), ("metrics.jsonl.gz", gzip.open)):
        if (path / name).exists():
            with opener(path / name, "rt") as f:
                return [json.loads(line) for line in f if line.strip()]
    return []


def diagnostic_series(
    rows: list[dict], key: str, group: str = "learner"
) -> dict[int, list[tuple[int, float]]]:
    """Per lane, (episodes done, value) of `lane{i}/{group}/{key}` over the metrics rows."""
    series: dict[int, list[tuple[int, float]]] = {}
    for row in rows:
        for name, value in row.items():
            lane, _, rest = name.partition("/")
            if rest == f"{group}/{key}" and lane.startswith("lane"):
                series.setdefault(int(lane[4:]), []).append((row["episodes"], value))
    return dict(sorted(series.items()))


def _panel_figure(num_panels: int, panel_height: float):
    """(pyplot, figure, axes [num_panels, 1]) of stacked panels sharing the episode axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        num_panels, 1, figsize=(6, panel_height * num_panels), sharex=True, squeeze=False
    )
    return plt, fig, axes


def plot_diagnostics(run: Run, out_dir: pathlib.Path) -> pathlib.Path | None:
    """One PNG of the learner diagnostics over episodes, a panel per key, a line per lane."""
    rows = load_metrics(run.path)
    panels = [(k, diagnostic_series(rows, k)) for k in DIAGNOSTIC_PANELS]
    panels = [(k, s) for k, s in panels if s]
    if not panels:
        return None
    plt, fig, axes = _panel_figure(len(panels), 1.9)
    axes_list = list(axes[:, 0])
    lane_arms = run.results.get("meta", {}).get("lane_arms") or []
    arm = lambda lane: f" ({lane_arms[lane]})" if lane < len(lane_arms) and lane_arms[lane] else ""
    for ax, (key, series) in zip(axes_list, panels, strict=True):
        for lane, pts in series.items():
            ax.plot(*zip(*pts, strict=True), lw=1, label=f"lane {lane}{arm(lane)}")
        ax.set_ylabel(key, fontsize=7)
        if key in LOG_PANELS:
            ax.set_yscale("log")
        mark_branch(ax, run)
    axes_list[-1].set_xlabel("episode")
    axes_list[0].set_title(f"{run.creature} {','.join(run.tasks)}: learner diagnostics", fontsize=8)
    if len(panels[0][1]) <= 12:
        axes_list[0].legend(fontsize=6, ncol=4)
    fig.tight_layout()
    path = out_dir / f"{run.creature}_{run.family}_diagnostics_{run.name}.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


# Actuator state per chunk (mean over its control steps), then the reward terms of each task.
ENV_PANELS = ("saturation", "max_winding_temp")


def reward_terms_of(task: str) -> tuple[str, ...]:
    """The `rewards.reward_terms` keys (without "reward/") that make up `task`'s reward."""
    from hebijax import tasks  # imports jax: only when plotting

    spec = tasks.parse_task(task)
    if spec.kind == "walk":
        way = task.removeprefix("walk_")
        return (f"torso_velocity_{way}", f"feet_swing_{way}", "upright", "rotation_gate")
    if spec.kind == "lift":
        return (f"lift_{spec.foot}", "upright")
    return {"stand": ("upright", "still"), "turn": ("upright",), "reach": ("reach",)}[spec.kind]


def plot_env_diagnostics(run: Run, out_dir: pathlib.Path) -> pathlib.Path | None:
    """One PNG of what the robot did per chunk, a line per lane: the share of saturated
    actuators, the hottest winding (°C) and the reward terms of the run's tasks (mean per
    control step over all the chunk's data, whatever intention ran), each term on the lanes
    whose tasks use it."""
    rows = load_metrics(run.path)
    lanes_of: dict[str, set[int]] = {}  # reward term -> the lanes whose tasks use it
    for task, _, lanes in _cells(run):
        for term in reward_terms_of(task):
            lanes_of.setdefault(f"reward/{term}", set()).update(lanes)
    panels = [(k, diagnostic_series(rows, k, group="env")) for k in ENV_PANELS]
    for key, lanes in lanes_of.items():
        series = diagnostic_series(rows, key, group="env")
        panels.append((key, {lane: pts for lane, pts in series.items() if lane in lanes}))
    panels = [(k, s) for k, s in panels if s]
    if not panels:
        return None
    plt, fig, axes = _panel_figure(len(panels), 1.7)
    for ax, (key, series) in zip(axes[:, 0], panels, strict=True):
        for lane, pts in series.items():  # a lane keeps its colour in every panel
            ax.plot(*zip(*pts, strict=True), lw=1, color=f"C{lane % 10}", label=f"lane {lane}")
        ax.set_ylabel(key.removeprefix("reward/"), fontsize=7)
        mark_branch(ax, run)
    axes[-1, 0].set_xlabel("episode")
    axes[0, 0].set_title(f"{run.creature} {','.join(run.tasks)}: robot per chunk", fontsize=8)
    if len(panels[0][1]) <= 12:
        axes[0, 0].legend(fontsize=6, ncol=4)
    fig.tight_layout()
    path = out_dir / f"{run.creature}_{run.family}_robot_{run.name}.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def unique_labels(runs: Sequence[Run]) -> list[Run]:
    """`runs` with a label wherever two share a folder name (e.g. cpu_walk/seed1 and
    cpu_turn/seed1 become cpu_walk_seed1 and cpu_turn_seed1), so that neither's plots overwrite
    the other's and the tables tell them apart."""
    names = [r.path.name for r in runs]
    return [
        dataclasses.replace(r, label=f"{r.path.parent.name}_{r.path.name}")
        if names.count(r.path.name) > 1
        else r
        for r in runs
    ]


def make_report(run_dirs: Sequence[pathlib.Path], out: pathlib.Path) -> str:
    runs = unique_labels([load_run(pathlib.Path(d)) for d in run_dirs])
    out.parent.mkdir(parents=True, exist_ok=True)
    sections = [table1(runs), table_multi(runs), table_reach(runs), table_terrain(runs)]
    sections += [table_seeds(runs), table_failures(runs), table_branches(runs)]
    text = [
        "# hebijax results beside the paper (Hafner et al. 2020)",
        "",
        "Cells: ours / paper (ours ÷ paper). Ours = mean over seeds of episodes to threshold "
        "(hebijax.evaluate); n.r. = not reached by every seed within the budget.",
        "",
    ]
    text += [s for s in sections if s]
    text += [
        "## Runs",
        "",
        "| run | creature | tasks | settings off the defaults | seeds | episodes run |",
        "|---|---|---|---|---|---|",
    ]
    for r in runs:
        agg = r.results["aggregate"]
        arms = [a for a, _ in arm_aggregates(r) if a]
        tasks = ",".join(r.tasks) + (f" (arms: {', '.join(arms)})" if arms else "")
        settings = ", ".join(f"`{t}`" for t in setting_tags(r)) or "—"
        text.append(
            f"| {r.name} | {r.creature} | {tasks} | {settings} | {agg['num_seeds']} "
            f"| {agg['num_episodes']} |"
        )
    branches = [f"- {r.name}: {branch_note(r)}" for r in runs if r.branch is not None]
    text += ["", *branches] if branches else []
    text += ["", "## Learning curves", ""]
    for r in runs:
        for png in plot_curves(r, out.parent):
            text.append(f"![{png.stem}]({png.name})")
    diagnostics = [p for p in (plot_diagnostics(r, out.parent) for r in runs) if p]
    if diagnostics:
        text += ["", "## Learner diagnostics", ""]
        text += [f"![{png.stem}]({png.name})" for png in diagnostics]
    robot = [p for p in (plot_env_diagnostics(r, out.parent) for r in runs) if p]
    if robot:
        text += ["", "## Actuators and reward terms per chunk", ""]
        text += [f"![{png.stem}]({png.name})" for png in robot]
    report = "\n".join(text) + "\n"
    out.write_text(report)
    return report


def _creature_order(name: str) -> int:
    order = list(paper.TABLE1)
    return order.index(name) if name in order else len(order)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m hebijax.report", description=__doc__.split("\n")[0]
    )
    parser.add_argument("run_dirs", nargs="+", type=pathlib.Path)
    parser.add_argument(
        "--out",
        type=pathlib.Path,
        default=None,
        help="report file; default: report.md in the run's folder, or in the folder that holds "
        "all the runs given (their plots go beside it)",
    )
    args = parser.parse_args(argv)
    out = args.out or default_out(args.run_dirs)
    try:
        make_report(args.run_dirs, out)
    except (FileNotFoundError, KeyError, json.JSONDecodeError) as err:
        print(f"hebijax.report: {err}", file=sys.stderr)
        return 2
    print(f"wrote {out} and its plots in {out.parent}")
    return 0


def default_out(run_dirs: Sequence[pathlib.Path]) -> pathlib.Path:
    """Where a report goes without --out: into the one run's folder, or into the deepest folder
    that holds every run given (never the working directory, unless the runs share no other)."""
    if len(run_dirs) == 1:
        return run_dirs[0] / "report.md"
    common = os.path.commonpath([p.resolve() for p in run_dirs])
    return pathlib.Path(common) / "report.md"


if __name__ == "__main__":
    sys.exit(main())
