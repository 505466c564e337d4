"""Table 2: sparse ReachTarget (``reach_target.py:<creature>,<sac_q|baseline>``).

sac_q: the three locomotion auxiliaries plus ReachTarget as SAC-Q's main task (last in the list).
baseline: ReachTarget alone with the default agent (the paper's baseline, >20k episodes).
The target (1-3 m away, resampled every reset) enters the observation of all intentions.
"""

from hebijax import configs, tasks
from hebijax.config import parse_arg as parse

VARIANTS = {
    "sac_q": {"tasks": ",".join(tasks.task_set("reach")), "scheduler": "sac_q", "budget": 3000},
    "baseline": {"tasks": "reach_target", "scheduler": "fixed", "budget": 3000},
}


def get_config(arg=None):
    a = parse(arg, ("creature", "variant"), ("daisy4", "sac_q"))
    if a["variant"] not in VARIANTS:
        raise ValueError(f"variant={a['variant']!r}: allowed {tuple(VARIANTS)}")
    v = VARIANTS[a["variant"]]
    c = configs.base_config()
    c.family, c.variant = "reach_target", a["variant"]
    c.creature, c.tasks = a["creature"], v["tasks"]
    c.agent.scheduler = v["scheduler"]
    c.budget_episodes = v["budget"]
    return c
