"""Section 4.2: SAC-U over walk_forward, walk_backward, stand_upright.

Usage: ``multi_task.py:<creature>``.

Budget: 3x the paper's multi-task total where printed (Daisy6 300, Florence 1590), else 3000.
"""

from hebijax import configs, paper, tasks
from hebijax.config import parse_arg as parse


def get_config(arg=None):
    a = parse(arg, ("creature",), ("daisy4",))
    c = configs.base_config()
    c.family = "multi_task"
    c.creature = a["creature"]
    c.tasks = ",".join(tasks.task_set("multi"))
    c.agent.scheduler = "sac_u"
    c.budget_episodes = 3 * paper.MULTI_TASK_TOTAL.get(a["creature"], 1000)
    return c
