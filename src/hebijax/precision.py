"""Matmul precision of one traced part of a run (the physics, the agent's networks).

JAX's "default" float32 matmul precision lets a GPU use TF32 (about 3 significant digits in the
inputs of each product); CPUs compute full float32 either way. The env (`EnvConfig.
matmul_precision`: MJX's dynamics, sensors and rewards) and the agent (`AgentConfig.
matmul_precision`: the learner update and the actor's policy) each trace their matmuls under their
own setting, so the physics can run at full precision while the learner keeps TF32's speed, or
the other way round. "default" adds nothing to the traced program (same HLO as before the option):
such a part takes the process-wide `jax_default_matmul_precision` (unset in a training process,
so TF32 on a GPU; "highest" in the test session, tests/conftest.py). Matmuls that name their
own precision (a few in MJX's convex collision) keep it.
"""

from __future__ import annotations

import contextlib

import jax

PRECISIONS = ("default", "high", "highest")


def check(owner: str, value: str) -> None:
    """ValueError naming `owner` (e.g. "EnvConfig.matmul_precision") unless `value` is allowed."""
    if value not in PRECISIONS:
        raise ValueError(f"{owner} = {value!r}; allowed: {', '.join(PRECISIONS)}")


def scope(value: str):
    """Context for tracing under matmul precision `value`; "default" changes nothing."""
    return contextlib.nullcontext() if value == "default" else jax.default_matmul_precision(value)
