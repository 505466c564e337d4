"""Tiny configs for tests and CI (``tiny.py:<creature>,<tasks separated by +>,<scheduler>``).

Short episodes (2 sequences of 10 steps), tiny networks, 2 vmapped lanes; it exercises every code
path of a real run in seconds after compilation. It learns nothing and is not meant to.
"""

from hebijax import configs
from hebijax.config import parse_arg as parse


def get_config(arg=None):
    a = parse(arg, ("creature", "tasks", "scheduler"), ("daisy4", "stand_upright", "fixed"))
    c = configs.base_config()
    c.family = "tiny"
    c.creature, c.tasks = a["creature"], a["tasks"].replace("+", ",")
    c.agent.scheduler = a["scheduler"]
    c.num_seeds = 2
    c.budget_episodes = 4
    c.env.episode_steps, c.env.sequence_steps = 20, 10
    c.eval.window = 2
    c.agent.segment_length = 5
    c.agent.batch_size = 4
    c.agent.num_value_samples = 2
    c.agent.target_update_period = 10
    c.agent.replay_capacity = 1000
    c.agent.policy_torso, c.agent.policy_head = (16, 16), (8,)
    c.agent.critic_torso, c.agent.critic_head = (16, 16), (8,)
    return c
