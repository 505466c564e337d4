"""Atomic, resumable checkpoints of the whole run state with orbax.

A checkpoint holds every lane's `TrainState` (parameters, optimiser states, target networks, replay,
scheduler, env states, actor carry, raw RNG key data) plus a JSON item of host counters. orbax
writes into ``<step>.orbax-checkpoint-tmp`` and renames it atomically when complete, so a process
killed mid-save leaves the previous checkpoint as the latest restorable one.
"""

from __future__ import annotations

import pathlib

import jax
import jax.numpy as jnp
import numpy as np
import orbax.checkpoint as ocp


def _to_items(state) -> dict:
    """Non-empty leaves by flat index (orbax cannot store zero-size arrays, e.g. mjx.Data.act)."""
    leaves = jax.tree.leaves(state)
    return {f"{i:05d}": leaf for i, leaf in enumerate(leaves) if leaf.size > 0}


def _host_copy(x):
    """A host (numpy) copy; typed PRNG keys travel as their raw key data."""
    if jnp.issubdtype(x.dtype, jax.dtypes.prng_key):
        return np.asarray(jax.random.key_data(x))
    return np.asarray(x)


def _from_items(items: dict, abstract_state):
    """Rebuild the state through one jitted function of host arrays, exactly as `init` builds
    it, so the restored leaves carry the same placement as a fresh state and the first chunk
    after a restore reuses the compiled program instead of compiling it again."""
    leaves, treedef = jax.tree.flatten(abstract_state)
    host = {k: _host_copy(v) for k, v in items.items()}

    def rebuild(host_items):
        full = []
        for i, leaf in enumerate(leaves):
            if leaf.size == 0:
                full.append(jnp.zeros(leaf.shape, leaf.dtype))
            elif jnp.issubdtype(leaf.dtype, jax.dtypes.prng_key):
                full.append(jax.random.wrap_key_data(host_items[f"{i:05d}"]))
            else:
                full.append(host_items[f"{i:05d}"])
        return jax.tree.unflatten(treedef, full)

    return jax.jit(rebuild)(host)


class Checkpointer:
    def __init__(self, directory: pathlib.Path, keep: int):
        if keep < 1:
            raise ValueError(f"config.log.keep_checkpoints={keep}: must be >= 1")
        options = ocp.CheckpointManagerOptions(
            max_to_keep=keep,
            enable_async_checkpointing=False,  # the next chunk donates the state's buffers
            cleanup_tmp_directories=True,
            create=True,
        )
        self._manager = ocp.CheckpointManager(pathlib.Path(directory).absolute(), options=options)

    def latest_step(self) -> int | None:
        return self._manager.latest_step()

    def save(self, step: int, state, host: dict) -> bool:
        args = ocp.args.Composite(
            state=ocp.args.StandardSave(_to_items(state)), host=ocp.args.JsonSave(host)
        )
        saved = self._manager.save(step, args=args)
        self._manager.wait_until_finished()
        return saved

    def restore(self, abstract_state, step: int | None = None):
        """(state, host) of `step` (default: latest) into the shapes of `abstract_state`."""
        step = self.latest_step() if step is None else step
        abstract_items = _to_items(abstract_state)
        args = ocp.args.Composite(
            state=ocp.args.StandardRestore(abstract_items), host=ocp.args.JsonRestore()
        )
        restored = self._manager.restore(step, args=args)
        return _from_items(restored.state, abstract_state), restored.host

    def close(self) -> None:
        self._manager.close()
