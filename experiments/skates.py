"""Appendix, hybrid locomotion: the bipeds on passive skates.

Usage: ``skates.py:<creature>,<single|multi>``.

single: WalkForward alone; multi: SAC-U over walk_forward, walk_backward, stand_upright.
creature is ``florence_skates`` or ``flori_skates``.
"""

from hebijax import configs, tasks
from hebijax.config import parse_arg as parse

VARIANTS = {
    "single": {"tasks": "walk_forward", "scheduler": "fixed"},
    "multi": {"tasks": ",".join(tasks.task_set("multi")), "scheduler": "sac_u"},
}


def get_config(arg=None):
    a = parse(arg, ("creature", "variant"), ("florence_skates", "single"))
    if a["variant"] not in VARIANTS:
        raise ValueError(f"variant={a['variant']!r}: allowed {tuple(VARIANTS)}")
    c = configs.base_config()
    c.family, c.variant = "skates", a["variant"]
    c.creature, c.tasks = a["creature"], VARIANTS[a["variant"]]["tasks"]
    c.agent.scheduler = VARIANTS[a["variant"]]["scheduler"]
    c.budget_episodes = 3600
    return c
