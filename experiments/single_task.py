"""Table 1: one task on one creature, learned from scratch (``single_task.py:<creature>,<task>``).

Budget: 3x the paper's episodes for that cell (Table 1), or 3000 where the paper has none.
"""

from hebijax import configs, paper
from hebijax.config import parse_arg as parse


def get_config(arg=None):
    a = parse(arg, ("creature", "task"), ("daisy4", "stand_upright"))
    c = configs.base_config()
    c.family = "single_task"
    c.creature, c.tasks = a["creature"], a["task"]
    c.agent.scheduler = "fixed"
    reference = paper.paper_upper_bound(paper.paper_episodes(a["creature"], a["task"]))
    c.budget_episodes = int(3 * reference) if reference else 3000
    return c
