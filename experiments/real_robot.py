"""Section 5: the real-robot multi-task set on Daisy4 in simulation: lift_foot_1..4, walk_forward,
walk_backward under SAC-U with 20 s sequences (one sequence per 20 s episode; the paper's
"increase the sequence length to 20 seconds"). Paper: 225 episodes on hardware.
"""

from hebijax import configs, paper, tasks


def get_config(arg=None):
    if arg:
        raise ValueError(f"real_robot.py takes no argument, got {arg!r}")
    c = configs.base_config()
    c.family = "real_robot"
    c.creature = "daisy4"
    c.tasks = ",".join(tasks.task_set("real_robot"))
    c.agent.scheduler = "sac_u"
    c.env.sequence_steps = c.env.episode_steps
    c.budget_episodes = 3 * int(paper.REAL_ROBOT["multi_task_episodes"])
    return c
