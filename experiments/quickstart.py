"""The default of ``make train``: Daisy4 StandUpright, one seed, 20 episodes, on CPU.

A real (short) run of the full system with the shared defaults (HEBI actuator model,
proprioceptive reward, SAC-X with the paper's networks, U = 1 learner update per env step). The
paper learns this cell in under 20 episodes; on an H200 our 3 seeds met the threshold at episodes
11, 14 and 17 (docs/results/). U = 0.25, tried first to shorten the CPU run, collapsed to
saturated policy means and did not recover within 20 episodes, so the quickstart keeps U = 1.
"""

from hebijax import configs


def get_config(arg=None):
    if arg:
        raise ValueError(f"quickstart.py takes no argument, got {arg!r}")
    c = configs.base_config()
    c.family = "quickstart"
    c.creature, c.tasks = "daisy4", "stand_upright"
    c.agent.scheduler = "fixed"
    c.num_seeds = 1
    c.budget_episodes = 20
    return c
