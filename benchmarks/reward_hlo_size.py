"""Size of the optimised XLA program of every reward and term of one control step.

A CPU check that a rewards.py change leaves the traced hot path as it was: run it on an older
commit's src/ (e.g. a `git worktree`) and on this checkout's, and compare the counts.

Usage:
    python benchmarks/reward_hlo_size.py SRC_DIR
"""

import sys

TASKS = ("stand_upright", "lift_foot_1", "walk_forward", "turn_left")


def main(src: str) -> int:
    sys.path.insert(0, src)  # before hebijax is imported: the src under test
    import jax
    import jax.numpy as jnp

    from hebijax import rewards

    def step_rewards(feet, feet_prev):  # [4, 1, 3] each: Daisy4-shaped feet
        zero = jnp.float32(0.0)
        p = rewards.Proprio(
            zero, zero, jnp.zeros(3), feet, feet_prev, jnp.float32(0.025), jnp.zeros(2)
        )
        return rewards.task_rewards(TASKS, p), rewards.reward_terms(p)

    feet = jax.ShapeDtypeStruct((4, 1, 3), jnp.float32)
    hlo = jax.jit(step_rewards).lower(feet, feet).compile().as_text()
    count = sum(1 for line in hlo.splitlines() if " = " in line)
    print(f"{rewards.__file__}: {count} HLO instructions after optimisation")
    return count


if __name__ == "__main__":
    main(sys.argv[1])
