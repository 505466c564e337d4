"""SAC-X (Riedmiller et al. 2018) as used by Hafner et al. (CoRL 2020), written in pure JAX.

Modules: `networks` (policy and critic with one head per intention), `retrace` (canonical Retrace
targets), `losses` (critic and SVG(0) policy losses), `schedulers` (fixed, SAC-U, SAC-Q), `agent`
(`AgentConfig`, `TrainState`, `init`, `make_train_chunk`), `toy_env` (a tiny MJX pendulum with two
tasks implementing `EnvFns`). See `/work/shared/design/SACX.md` for the spec.
"""

from hebijax.sacx.types import EnvFns

__all__ = ["EnvFns"]
