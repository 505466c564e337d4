"""The default of ``make train``: Daisy4 StandUpright, one seed, on CPU in well under 15 minutes.

A real (short) run of the full system: HEBI actuator model, proprioceptive reward, SAC-X with the
paper's networks. The paper learns this cell in under 20 episodes; 20 episodes here take about
CPU minutes, dominated by the learner. U = 0.25 keeps the CPU run short; the paper-faithful
default elsewhere is U = 1 (see SACX.md).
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
    c.agent.learner_steps_per_env_step = 0.25
    return c
