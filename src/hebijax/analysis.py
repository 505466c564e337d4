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


def curves_figure(runs: list[report.Run]):
    """One matplotlib figure: first-sequence return per episode, a panel per (run, task)."""
    import matplotlib.pyplot as plt

    panels = [(r, t) for r in runs for t in r.tasks]
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.6 * max(len(panels), 1)), squeeze=False)
    for ax, (run, task) in zip(axes[:, 0], panels, strict=True):
        for lane in sorted({e["lane"] for e in run.episodes}):
            pts = [
                (e["episode"], e["sequences"][0]["reward"])
                for e in run.episodes
                if e["lane"] == lane and e["sequences"][0]["task"] == task
            ]
            if pts:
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
