"""The default of ``make train``: Daisy4 StandUpright, one seed, on CPU; the run ends two
episodes after the seed meets the threshold (config.stop_after_met = 2), at most 20 episodes.

A real (short) run of the full system with the shared defaults (HEBI actuator model,
proprioceptive reward, SAC-X with the paper's networks and, since session 35, the shipped
learner: the adapted trust region at U = 4 learner updates per env step,
configs.SHIPPED_LEARNER). The paper learns this cell in under 20 episodes; under the shipped
learner 3 seeds met the threshold at episodes 10, 10 and 11 on an H200 (Warp physics) and on
the CPU (docs/results/). U = 0.25, tried in an early session to shorten the CPU run, collapsed
to saturated policy means."""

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
    c.stop_after_met = 2
    return c
