"""Atomic, resumable checkpoints of the whole run state with orbax.

A checkpoint holds every lane's `TrainState` (parameters, optimiser states, target networks, replay,
scheduler, env states, actor carry, raw RNG key data), each leaf an item named by its path in the
state, plus a JSON item of host counters. orbax writes into ``<step>.orbax-checkpoint-tmp`` and
renames it atomically when complete, so a process killed mid-save leaves the previous checkpoint
as the latest restorable one.

Several processes (hosts): every process constructs the `Checkpointer` and calls `save` and
`restore` at the same steps (orbax synchronises them; process 0 writes the metadata and the JSON
item, each process writes its own lanes' shards), so the directory must be on a filesystem every
host sees. Arrays that span processes cannot go through host numpy: restore them by passing an
abstract state whose leaves carry their shardings (`hebijax.sharding.abstract_sharded`); each
process then reads only its own shards.
"""

from __future__ import annotations

import contextlib
import logging
import pathlib

import jax
import jax.numpy as jnp
import numpy as np
import orbax.checkpoint as ocp


def leaf_keys(state) -> list[str]:
    """Each leaf's path in the state, e.g. 'policy.torso.layers.0.w' or 'preact_limit': the
    name of its checkpoint item, so a field added anywhere in `TrainState` leaves the others'
    names as they were."""
    paths = [p for p, _ in jax.tree_util.tree_flatten_with_path(state)[0]]
    keys = [jax.tree_util.keystr(p, simple=True, separator=".") or "root" for p in paths]
    if len(set(keys)) != len(keys):
        raise ValueError("two leaves of the checkpointed state have one path name")
    return keys


def _legacy_keys(state) -> list[str]:
    """The item names of checkpoints written before 2026-12-20 (session 23): flat leaf index."""
    return [f"{i:05d}" for i in range(len(jax.tree.leaves(state)))]


def _is_legacy(saved: set[str]) -> bool:
    return bool(saved) and all(len(k) == 5 and k.isdigit() for k in saved)


def _to_items(state, keys: list[str] | None = None) -> dict:
    """Non-empty leaves by name (`leaf_keys` unless given; orbax cannot store zero-size arrays,
    e.g. mjx.Data.act)."""
    keys = leaf_keys(state) if keys is None else keys
    return {k: leaf for k, leaf in zip(keys, jax.tree.leaves(state), strict=True) if leaf.size > 0}


def _host_copy(x):
    """A host (numpy) copy; typed PRNG keys travel as their raw key data."""
    if jnp.issubdtype(x.dtype, jax.dtypes.prng_key):
        return np.asarray(jax.random.key_data(x))
    return np.asarray(x)


def _from_items(items: dict, abstract_state, keys: list[str]):
    """Rebuild the state through one jitted function of host arrays, exactly as `init` builds
    it, so the restored leaves carry the same placement as a fresh state and the first chunk
    after a restore reuses the compiled program instead of compiling it again."""
    leaves, treedef = jax.tree.flatten(abstract_state)
    host = {k: _host_copy(v) for k, v in items.items()}

    def rebuild(host_items):
        full = []
        for key, leaf in zip(keys, leaves, strict=True):
            if leaf.size == 0:
                full.append(jnp.zeros(leaf.shape, leaf.dtype))
            elif jnp.issubdtype(leaf.dtype, jax.dtypes.prng_key):
                full.append(jax.random.wrap_key_data(host_items[key]))
            else:
                full.append(host_items[key])
        return jax.tree.unflatten(treedef, full)

    return jax.jit(rebuild)(host)


def _host_restore_items(abstract_state, keys: list[str]) -> dict:
    """Restore targets that read into host numpy whatever topology wrote the checkpoint (a bare
    ShapeDtypeStruct takes the saved sharding, which orbax refuses when the devices differ, e.g.
    a run of 4 devices read on 1). `np.empty` only reserves pages; orbax allocates the result.
    Typed keys (tiny) go to this process's first device."""
    device = jax.sharding.SingleDeviceSharding(jax.local_devices()[0])

    def target(leaf):
        if jnp.issubdtype(leaf.dtype, jax.dtypes.prng_key):
            return jax.ShapeDtypeStruct(leaf.shape, leaf.dtype, sharding=device)
        return np.empty(leaf.shape, leaf.dtype)

    return {k: target(v) for k, v in _to_items(abstract_state, keys).items()}


def _check_restored(items: dict, targets: dict) -> None:
    """orbax checks shapes of arrays restored into shardings, not of numpy ones: check them."""
    for k, want in targets.items():
        got = items[k]
        if (got.shape, got.dtype) != (want.shape, want.dtype):
            raise ValueError(
                f"checkpoint leaf {k} has shape {got.shape} and dtype {got.dtype}; the target "
                f"state wants {want.shape} {want.dtype}"
            )


def _missing_items(wanted: set[str], saved: set[str], fill, sharded: bool, legacy: bool):
    """The wanted state items a checkpoint lacks, if they may come from a fresh state: fields
    added since it was written (for a legacy, index-named checkpoint only those after its last
    leaf, i.e. appended), a `fill`, one process. Else an error that says what is missing."""
    missing, extra = wanted - saved, saved - wanted
    if not missing and not extra:
        return missing
    trailing = not legacy or not missing or min(missing) > max(saved, default="")
    if extra or not trailing or fill is None or sharded:
        rule = "only fields appended to TrainState" if legacy else "only fields added since"
        raise ValueError(
            f"the checkpoint does not fit this state: it lacks leaves {sorted(missing)[:8]} and "
            f"has leaves {sorted(extra)[:8]} the state does not; it was written by another "
            f"version of hebijax ({rule} restore, from a fresh state on one process)"
        )
    return missing


def _sharded_restore_items(abstract_state, keys: list[str]) -> dict:
    """Restore targets with the abstract leaves' own shardings."""
    return {
        k: jax.ShapeDtypeStruct(v.shape, v.dtype, sharding=v.sharding)
        for k, v in _to_items(abstract_state, keys).items()
    }


def _from_sharded_items(items: dict, abstract_state, keys: list[str]):
    """Rebuild the state from restored global arrays, keeping each leaf's sharding (no host copy:
    on several processes each one holds only its own shards)."""
    leaves, treedef = jax.tree.flatten(abstract_state)
    full = []
    for key, leaf in zip(keys, leaves, strict=True):
        is_key = jnp.issubdtype(leaf.dtype, jax.dtypes.prng_key)
        if leaf.size == 0:
            raw = jax.eval_shape(jax.random.key_data, leaf) if is_key else leaf
            zeros = jax.jit(lambda r=raw: jnp.zeros(r.shape, r.dtype), out_shardings=leaf.sharding)
            x = zeros()
        else:
            x = items[key]
        if is_key and not jnp.issubdtype(x.dtype, jax.dtypes.prng_key):
            x = jax.random.wrap_key_data(x, impl=jax.random.key_impl(leaf))
        if x.sharding != leaf.sharding:  # e.g. a key on a 1-device mesh: a SingleDeviceSharding
            x = jax.device_put(x, leaf.sharding)
        full.append(x)
    return jax.tree.unflatten(treedef, full)


def _is_sharded_target(abstract_state) -> bool:
    """True if every leaf carries a sharding (restore in place), False if none does (host path)."""
    shardings = [getattr(x, "sharding", None) for x in jax.tree.leaves(abstract_state)]
    given = sum(s is not None for s in shardings)
    if 0 < given < len(shardings):
        raise ValueError(
            f"restore target: {given} of {len(shardings)} leaves carry a sharding; give every "
            "leaf one (hebijax.sharding.abstract_sharded) or none"
        )
    if given == 0 and jax.process_count() > 1:
        raise ValueError(
            f"restore target without shardings on {jax.process_count()} processes: pass "
            "hebijax.sharding.abstract_sharded(abstract_state, mesh)"
        )
    return given > 0


# How the state's arrays are written. "zstd" (orbax's default, what every checkpoint before
# 2026-12-21 holds) or "none". A replay compresses little once it holds data (float noise in
# benchmarks/checkpoint_save.py: 0.97 of 1.23 GB) and zstd runs on the host's cores, so "none"
# saves a full replay faster for ~25 % more disk (benchmarks/NOTES.md, session 24). Reading
# does not depend on it: each array's metadata names its codec.
COMPRESSIONS = ("zstd", "none")


class _DropReadOnlyNotice(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return not str(record.msg).startswith("Given directory is read only")


@contextlib.contextmanager
def _quiet_read_only_notice():
    """orbax warns "Given directory is read only" for every read-only manager: a probe or a
    branch would print it on every run for a choice made on purpose. Dropped while one opens."""
    log, drop = logging.getLogger("absl"), _DropReadOnlyNotice()
    log.addFilter(drop)
    try:
        yield
    finally:
        log.removeFilter(drop)


class Checkpointer:
    """Atomic, synchronous checkpoints of (state, host counters) per step (a chunk).

    Keeps the latest `keep`, and with `keep_period` > 0 also every step that is a multiple of
    it (a run's past policies, for the probes). `read_only` opens another run's checkpoints
    (a branch's source) without saving, deleting or cleaning anything there."""

    def __init__(
        self,
        directory: pathlib.Path,
        keep: int,
        keep_period: int = 0,
        read_only: bool = False,
        compression: str = "zstd",
    ):
        if compression not in COMPRESSIONS:
            raise ValueError(
                f"config.log.checkpoint_compression={compression!r}: allowed {COMPRESSIONS}"
            )
        if keep < 1:
            raise ValueError(f"config.log.keep_checkpoints={keep}: must be >= 1")
        if keep_period < 0:
            raise ValueError(f"config.log.keep_period_chunks={keep_period}: must be >= 0")
        options = ocp.CheckpointManagerOptions(
            max_to_keep=None if read_only else keep,
            save_interval_steps=0 if read_only else 1,
            keep_period=keep_period or None,
            enable_async_checkpointing=False,  # the next chunk donates the state's buffers
            cleanup_tmp_directories=not read_only,
            create=not read_only,
            read_only=read_only,
        )
        handlers = {
            "state": ocp.PyTreeCheckpointHandler(use_compression=compression == "zstd"),
            "host": ocp.JsonCheckpointHandler(),
        }
        with _quiet_read_only_notice():
            self._manager = ocp.CheckpointManager(
                pathlib.Path(directory).absolute(), options=options, item_handlers=handlers
            )

    def latest_step(self) -> int | None:
        return self._manager.latest_step()

    def all_steps(self) -> list[int]:
        """Every restorable step, ascending."""
        return sorted(self._manager.all_steps())

    def save(self, step: int, state, host: dict) -> bool:
        args = ocp.args.Composite(
            state=ocp.args.PyTreeSave(_to_items(state)), host=ocp.args.JsonSave(host)
        )
        saved = self._manager.save(step, args=args)
        self._manager.wait_until_finished()
        return saved

    def saved_items(self, step: int) -> set[str]:
        """The state item names (leaf paths; flat leaf indices before session 23) that
        checkpoint `step` holds on disk."""
        path = pathlib.Path(self._manager.directory) / str(step) / "state"
        return set(ocp.StandardCheckpointer().metadata(path).item_metadata)

    def restore(self, abstract_state, step: int | None = None, fill=None):
        """(state, host) of `step` (default: latest) into the shapes of `abstract_state`.

        Items are named by leaf path (`leaf_keys`). A checkpoint written before fields were
        added to the state restores with the missing leaves taken from `fill()`, a fresh state
        of the same run (the config's values, as `configs.with_defaults` does for
        config.json). Without `fill`, or with items the state lacks, it is refused with what is
        missing. Checkpoints from before session 23 name items by flat leaf index: they read
        as before (fields appended at the end of `TrainState` fill).

        Leaves without shardings (`jax.eval_shape` output; one process only): the state is
        rebuilt from host copies by one jitted function, placed as a fresh state would be.
        Leaves that all carry shardings (`sharding.abstract_sharded`; required on several
        processes): each array is restored straight into its sharding, every process reading
        its own shards."""
        step = self.latest_step() if step is None else step
        sharded = _is_sharded_target(abstract_state)
        saved = self.saved_items(step)
        legacy = _is_legacy(saved)
        keys = _legacy_keys(abstract_state) if legacy else leaf_keys(abstract_state)
        if sharded:
            abstract_items = _sharded_restore_items(abstract_state, keys)
        else:
            abstract_items = _host_restore_items(abstract_state, keys)
        missing = _missing_items(set(abstract_items), saved, fill, sharded, legacy)
        on_disk = {k: v for k, v in abstract_items.items() if k not in missing}
        restore_args = ocp.checkpoint_utils.construct_restore_args(on_disk)
        args = ocp.args.Composite(
            state=ocp.args.PyTreeRestore(on_disk, restore_args=restore_args),
            host=ocp.args.JsonRestore(),
        )
        restored = self._manager.restore(step, args=args)
        if sharded:
            return _from_sharded_items(restored.state, abstract_state, keys), restored.host
        _check_restored(restored.state, on_disk)
        items = dict(restored.state)
        if missing:
            fresh = _to_items(fill(), keys)
            items |= {k: fresh[k] for k in missing}
        return _from_items(items, abstract_state, keys), restored.host

    def restore_host(self, step: int | None = None) -> dict:
        """The host counters of `step` (default: latest) alone, without the state."""
        step = self.latest_step() if step is None else step
        args = ocp.args.Composite(host=ocp.args.JsonRestore())
        return self._manager.restore(step, args=args).host

    def close(self) -> None:
        self._manager.close()


def kept_steps(directory: pathlib.Path) -> list[int]:
    """The restorable checkpoint steps in `directory`, ascending ([] if none or no directory).
    Read only: safe on a run that is saving."""
    if not pathlib.Path(directory).is_dir():
        return []
    ckpt = Checkpointer(directory, keep=1, read_only=True)
    try:
        return ckpt.all_steps()
    finally:
        ckpt.close()
