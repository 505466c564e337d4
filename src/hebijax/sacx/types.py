"""The learner's view of an environment (`EnvFns`, docs/CONTRACTS.md).

Shape letters: O observation size, A actions, K tasks.
"""

from collections.abc import Callable
from typing import Any, NamedTuple


class EnvFns(NamedTuple):
    """Pure environment functions plus static sizes.

    reset(key) -> (env_state, obs [O])
    step(env_state, action [A] in [-1, 1]) -> (env_state, obs [O], rewards [R], info)
    `info` is a flat dict of float scalars. Episodes end by truncation after `episode_steps` steps;
    the scheduler switches intention every `sequence_steps` steps.

    K = `num_tasks` is the learner's number of intentions; R = `reward_dim` the env's reward
    channels (`num_rewards`, default K). Each lane maps its K intentions to R channels with its
    own `TrainState.reward_index` [K], so lanes of one program can learn different tasks of the
    same creature (independent single-task cells side by side).
    """

    reset: Callable[[Any], tuple[Any, Any]]
    step: Callable[[Any, Any], tuple[Any, Any, Any, dict]]
    obs_dim: int
    act_dim: int
    num_tasks: int
    episode_steps: int
    sequence_steps: int
    num_rewards: int | None = None

    @property
    def reward_dim(self) -> int:
        """R: reward channels of `step` (num_rewards, or num_tasks when unset)."""
        return self.num_tasks if self.num_rewards is None else self.num_rewards
