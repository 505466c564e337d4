"""Helpers for exploring results in notebooks: find runs, tables beside the paper, curves, videos.

Notebooks import this module and keep no library code in their cells.
"""

from __future__ import annotations

import pathlib

from hebijax import report


def find_runs(root: str | pathlib.Path, creature: str | None = None) -> list[report.Run]:
    """Every finished run (config.json + results.json) under `root`, optionally of one creature."""
    root = pathlib.Path(root)
    runs = [report.load_run(p.parent) for p in sorted(root.rglob("results.json"))]
    return [r for r in runs if creature is None or r.creature == creature]


def paper_tables(runs: list[report.Run]) -> str:
    """Markdown tables in the paper's layout with the paper's numbers beside ours."""
    parts = [
        report.table1(runs),
        report.table_multi(runs),
        report.table_reach(runs),
        report.table_terrain(runs),
    ]
    return "\n".join(p for p in parts if p) or "(no runs of a paper table family)"


def failure_table(runs: list[report.Run]) -> str:
    """Markdown: why each cell's first sequences failed, per quarter of its run."""
    return report.table_failures(runs) or "(no per-sequence records in these runs)"


def curves_figure(runs: list[report.Run]):
    """One matplotlib figure: first-sequence return per episode, a panel per (run, task)."""
    import matplotlib.pyplot as plt

    panels = [(r, t) for r in runs for t in r.tasks]
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.6 * max(len(panels), 1)), squeeze=False)
    for ax, (run, task) in zip(axes[:, 0], panels, strict=True):
        for lane, pts in report.first_sequence_curves(run, task).items():
            ax.plot(*zip(*pts, strict=True), marker=".", lw=1, label=f"lane {lane}")
        ax.set(title=f"{run.path.name}: {task}", xlabel="episode", ylabel="first-seq. return")
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def summary_rows(runs: list[report.Run]) -> list[dict]:
    """One row per (run, task): episodes to threshold per seed and the final metric."""
    rows = []
    for run in runs:
        for task, agg in run.results["aggregate"]["tasks"].items():
            rows.append(
                {
                    "run": run.path.name,
                    "creature": run.creature,
                    "task": task,
                    "episodes_per_seed": agg["episodes_per_seed"],
                    "final_metric": agg["final_metric"],
                    "episodes_run": run.results["aggregate"]["num_episodes"],
                }
            )
    return rows


def require_runs(runs: list[report.Run], root, creature: str | None) -> list[report.Run]:
    """`runs` unchanged, or FileNotFoundError saying where nothing was found and how to fix it."""
    if not runs:
        raise FileNotFoundError(
            f"no finished hebijax runs of creature {creature!r} under {str(root)!r} (looked for "
            "config.json + results.json); train one with `python -m hebijax.train "
            "--config=experiments/<file>.py --workdir=<runs_dir>/<name>` or set HEBIJAX_RUNS_DIR"
        )
    return runs


def _fmt(value) -> str:
    if value is None:
        return "n.r."
    return f"{value:.3f}" if isinstance(value, float) else str(value)


def summary_markdown(runs: list[report.Run]) -> str:
    """`summary_rows` as a markdown table (n.r. = threshold not reached by that seed)."""
    lines = [
        "| run | creature | task | episodes to threshold per seed | final metric | episodes run |",
        "|---|---|---|---|---|---|",
    ]
    for r in summary_rows(runs):
        per_seed = ", ".join(_fmt(v) for v in r["episodes_per_seed"])
        lines.append(
            f"| {r['run']} | {r['creature']} | {r['task']} | {per_seed} | "
            f"{_fmt(r['final_metric'])} | {r['episodes_run']} |"
        )
    return "\n".join(lines) + "\n"


def has_checkpoint(run: report.Run) -> bool:
    ckpt = run.path / "checkpoints"
    return ckpt.is_dir() and any(p.name.isdigit() for p in ckpt.iterdir())


def pick_rollout(runs: list[report.Run], task: str | None = None) -> tuple[report.Run, str]:
    """(run, task) for a rollout video: the first run with a checkpoint that trains `task`
    (None: the first task of the first run with a checkpoint); ValueError if there is none."""
    with_ckpt = [r for r in runs if has_checkpoint(r)]
    for run in with_ckpt:
        if task is None or task in run.tasks:
            return run, task or run.tasks[0]
    known = sorted({t for r in with_ckpt for t in r.tasks})
    raise ValueError(
        f"task={task!r}: no run with a checkpoint trains it; tasks of runs with a checkpoint: "
        f"{known}"
    )


def first_lane(run: report.Run, task: str) -> int:
    """The first lane of the run that learns `task` (a task-per-lane run keeps each task's seeds
    in their own lanes); ValueError if none does."""
    from hebijax import render

    lanes = render.lanes_of_task(run.config, task)
    if not lanes:
        raise ValueError(f"task={task!r}: not a task of {run.path.name}; its tasks: {run.tasks}")
    return lanes[0]


def video_path(run: report.Run, task: str, lane: int | None = None) -> pathlib.Path:
    """Where a run's rollout video goes: <run>/videos/<task>_lane<lane>.mp4 (None: first_lane)."""
    lane = first_lane(run, task) if lane is None else lane
    return run.path / "videos" / f"{task}_lane{lane}.mp4"


def show_media(path: str | pathlib.Path, max_frames: int = 6) -> None:
    """Display a rollout in a notebook: an .mp4 as an embedded HTML5 video; a PNG-frame folder
    (`render.write_frames` without an encoder) as up to `max_frames` evenly spaced stills."""
    import mediapy
    from IPython.display import Video, display

    path = pathlib.Path(path)
    if path.is_dir():
        files = sorted(path.glob("frame_*.png"))
        if not files:
            raise FileNotFoundError(f"{path}: holds no frame_*.png")
        step = max(1, len(files) // max_frames)
        picked = files[::step][:max_frames]
        mediapy.show_images(
            [mediapy.read_image(f) for f in picked], titles=[f.stem for f in picked]
        )
        return
    display(Video(str(path), embed=True, html_attributes="controls loop autoplay muted"))
