"""Table 1: one task on one creature, learned from scratch (``single_task.py:<creature>,<task>``).

Several cells of one creature side by side in one program: join the tasks with ``+``, e.g.
``single_task.py:daisy4,stand_upright+lift_foot_1+turn_left+walk_forward``. Each task is then its
own single-task experiment of ``num_seeds`` lanes (``config.task_per_lane``): nothing is shared
between lanes, it only fills the GPU better than one cell at a time.

Budget: 3x the paper's episodes for the cell (Table 1), or 3000 where the paper has none; with
several cells the largest of their budgets (every lane runs until the last cell's budget).
"""

from hebijax import configs, paper
from hebijax.config import parse_arg as parse


def budget(creature: str, task: str) -> int:
    reference = paper.paper_upper_bound(paper.paper_episodes(creature, task))
    return int(3 * reference) if reference else 3000


def get_config(arg=None):
    a = parse(arg, ("creature", "task"), ("daisy4", "stand_upright"))
    cells = [t.strip() for t in a["task"].split("+") if t.strip()]
    c = configs.base_config()
    c.family = "single_task"
    c.creature, c.tasks = a["creature"], ",".join(cells)
    c.task_per_lane = len(cells) > 1
    c.agent.scheduler = "fixed"
    c.budget_episodes = max(budget(a["creature"], t) for t in cells)
    return c
