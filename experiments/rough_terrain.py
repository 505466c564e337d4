"""Appendix, uneven terrain: WalkForward over pedestals of height U(0, h_max)
(``rough_terrain.py:<creature>,<h_max_cm>``), resampled every episode.
"""

from hebijax import configs
from hebijax.config import parse_arg as parse


def get_config(arg=None):
    a = parse(arg, ("creature", "h_max_cm"), ("daisy4", "4"))
    c = configs.base_config()
    c.family = "rough_terrain"
    c.creature, c.tasks = a["creature"], "walk_forward"
    c.terrain = "pedestals"
    c.env.h_max = float(a["h_max_cm"]) / 100.0
    c.agent.scheduler = "fixed"
    c.budget_episodes = 1500
    return c
