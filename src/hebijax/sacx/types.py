"""The learner's view of an environment (`EnvFns`, docs/CONTRACTS.md).

Shape letters: O observation size, A actions, K tasks.
"""

from collections.abc import Callable
from typing import Any, NamedTuple


class EnvFns(NamedTuple):
    """Pure environment functions plus static sizes.

    reset(key) -> (env_state, obs [O])
    step(env_state, action [A] in [-1, 1]) -> (env_state, obs [O], rewards [K], info)
    `info` is a flat dict of float scalars. Episodes end by truncation after `episode_steps` steps;
    the scheduler switches intention every `sequence_steps` steps.
    """

    reset: Callable[[Any], tuple[Any, Any]]
    step: Callable[[Any, Any], tuple[Any, Any, Any, dict]]
    obs_dim: int
    act_dim: int
    num_tasks: int
    episode_steps: int
    sequence_steps: int
