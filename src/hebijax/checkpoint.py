"""Atomic, resumable checkpoints of the whole run state with orbax.

A checkpoint holds every lane's `TrainState` (parameters, optimiser states, target networks, replay,
scheduler, env states, actor carry, raw RNG key data), each leaf an item named by its path in the
state, plus a JSON item of host counters. orbax writes into ``<step>.orbax-checkpoint-tmp`` and
renames it atomically when complete, so a process killed mid-save leaves the previous checkpoint
as the latest restorable one. On one process the replay's slots are not orbax items: they go to
`ReplayRows` entries beside the checkpoints (`<directory>/replay/<step>/`), each save writing
only the slots written since the last one, so a save's cost does not grow as the replay fills.

Several processes (hosts): every process constructs the `Checkpointer` and calls `save` and
`restore` at the same steps (orbax synchronises them; process 0 writes the metadata and the JSON
item, each process writes its own lanes' shards), so the directory must be on a filesystem every
host sees. Arrays that span processes cannot go through host numpy: restore them by passing an
abstract state whose leaves carry their shardings (`hebijax.sharding.abstract_sharded`); each
process then reads only its own shards.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import logging
import os
import pathlib
import shutil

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
    return {k: _host_target(v) for k, v in _to_items(abstract_state, keys).items()}


def _host_target(leaf):
    if jnp.issubdtype(leaf.dtype, jax.dtypes.prng_key):
        device = jax.sharding.SingleDeviceSharding(jax.local_devices()[0])
        return jax.ShapeDtypeStruct(leaf.shape, leaf.dtype, sharding=device)
    return np.empty(leaf.shape, leaf.dtype)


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


# How the orbax items' arrays are written. "zstd" (orbax's default, what every checkpoint
# before 2026-12-21 holds) or "none". It matters where the replay is an orbax item (several
# processes): a replay that holds data compresses little (float noise: 0.97 of 1.23 GB) and
# zstd runs on the host's cores, so "none" saves it faster for ~25 % more disk. On one process
# (replay in `ReplayRows`) the two cost about the same (benchmarks/NOTES.md, session 24).
# Reading does not depend on it: each array's metadata names its codec.
COMPRESSIONS = ("zstd", "none")


# The replay's segments (`replay.data`: most of a run's bytes, growing as it fills) are kept
# outside orbax's items on one process, so that a save writes what changed since the last one.
REPLAY_DATA = "replay.data."
REPLAY_POS, REPLAY_COMMITTED = "replay.pos", "replay.committed"


@dataclasses.dataclass(frozen=True)
class _RowsMark:
    """Where the replay stood at the last entry written or read: what the next delta starts at."""

    step: int
    slots: int  # S + 1 slots per lane
    pos: tuple[int, ...]  # per lane
    committed: tuple[int, ...]  # per lane
    base_committed: int  # lane 0's `committed` at the chain's base


class ReplayRows:
    """The replay's slots as entries beside the checkpoints, `<directory>/replay/<step>/`.

    Each save of step k writes one entry before orbax saves the rest of the state:
    - a *delta*: the slots from the last entry's `pos` to this one's, the slot being filled
      included (lanes step in lockstep, so one slot list serves every lane);
    - a *base*: every slot that is not all zeros (a fresh run's first base is empty), when no
      delta can be told: the first save of a process that did not restore an entry, after the
      replay grew (a budget extended), or if lanes' positions differ; and once the chain's
      deltas have written as many slots as the ring holds (a ring that wrapped), so that a
      chain never holds more than about two replays.
    Restoring step k applies the latest base at or before k and the deltas after it, checked to
    form a chain (each entry starts where the one before ended) that ends at k's `committed`.
    An entry is written as `<step>.tmp` and renamed; entries after the last one of this run's
    timeline (a crash between an entry and its checkpoint) are removed by the next save, and
    `prune` removes the entries that no kept checkpoint's chain needs."""

    def __init__(self, directory: pathlib.Path, read_only: bool):
        self.directory = pathlib.Path(directory)
        self._read_only = read_only
        self._mark: _RowsMark | None = None
        self._metas: dict[int, dict] = {}  # entries are never changed once renamed into place

    def steps(self) -> list[int]:
        if not self.directory.is_dir():
            return []
        return sorted(int(p.name) for p in self.directory.iterdir() if p.name.isdigit())

    def write(self, step: int, data: dict, pos: np.ndarray, committed: np.ndarray, floor: int):
        """Write entry `step` of the replay slots `data` ({key: [E, S+1, ...]}); `floor`: the
        last step of this timeline (entries after it and before `step` are stale)."""
        slots = next(iter(data.values())).shape[1]
        pos, committed = tuple(int(p) for p in pos), tuple(int(c) for c in committed)
        floor = max(floor, self._mark.step if self._mark else 0)
        for stale in self.directory.glob("*.tmp"):
            shutil.rmtree(stale)
        for old in self.steps():
            if old > floor:
                self._remove(old)
        index, kind = self._delta_slots(slots, pos, committed), "delta"
        if index is None:
            index, kind = _nonzero_slots(data), "base"
        start = self._mark if kind == "delta" else None
        meta = {
            "kind": kind,
            "slots": slots,
            "pos_from": list(start.pos if start else pos),
            "committed_from": list(start.committed if start else committed),
            "pos": list(pos),
            "committed": list(committed),
        }
        tmp = self.directory / f"{step}.tmp"
        tmp.mkdir(parents=True)
        np.save(tmp / "slots.npy", index)
        for key, x in data.items():
            np.save(tmp / f"{key}.npy", _slot_rows(x, index, gather_on_device=kind == "delta"))
        (tmp / "meta.json").write_text(json.dumps(meta))
        os.replace(tmp, self.directory / str(step))
        self._metas[step] = meta
        base_committed = committed[0] if kind == "base" else self._mark.base_committed
        self._mark = _RowsMark(step, slots, pos, committed, base_committed)

    def _delta_slots(self, slots: int, pos: tuple, committed: tuple) -> np.ndarray | None:
        """Slot indices written since the mark, or None if they cannot be told or the chain
        would hold more slots than the ring (then a base is smaller than the deltas)."""
        mark = self._mark
        if mark is None or mark.slots != slots or len(set(pos)) != 1 or len(set(mark.pos)) != 1:
            return None
        new = {c - m for c, m in zip(committed, mark.committed, strict=True)}
        if (
            len(new) != 1
            or not 0 <= (n := new.pop()) < slots
            or (mark.pos[0] + n) % slots != pos[0]
            or committed[0] - mark.base_committed >= slots
        ):
            return None
        return ((mark.pos[0] + np.arange(n + 1)) % slots).astype(np.int64)

    def prune(self, kept: list[int]) -> list[int]:
        """Remove the entries that no chain of the checkpoints `kept` reads (those orbax
        deleted, and the chains before a base that every kept step is past); returns them.
        A kept step whose chain cannot be formed keeps every entry at or before it."""
        if self._read_only:
            return []
        needed, entries = set(), self.steps()
        for step in kept:
            if step not in entries:
                continue  # its replay is inside orbax (written before session 24)
            try:
                needed |= {s for s, _ in self._chain(step)}
            except ValueError:
                needed |= {s for s in entries if s <= step}
        newest = max(kept, default=0)
        gone = [s for s in entries if s not in needed and s < newest]
        for s in gone:
            self._remove(s)
        return gone

    def _remove(self, step: int) -> None:
        """Delete entry `step`; renamed first, so a crash never leaves half an entry."""
        doomed = self.directory / f"{step}.removed.tmp"
        os.replace(self.directory / str(step), doomed)
        self._metas.pop(step, None)
        shutil.rmtree(doomed)

    def _meta(self, step: int) -> dict:
        if step not in self._metas:
            self._metas[step] = json.loads((self.directory / str(step) / "meta.json").read_text())
        return self._metas[step]

    def read(self, step: int, targets: dict, committed: np.ndarray) -> dict:
        """{key: host array} of the replay slots at checkpoint `step`, in `targets`' shapes."""
        chain = self._chain(step)
        out = {k: np.zeros(t.shape, t.dtype) for k, t in targets.items()}
        slots = next(iter(out.values())).shape[1]
        expected = [int(c) for c in np.asarray(committed).reshape(-1)]
        if chain[-1][1]["committed"] != expected:
            raise ValueError(
                f"replay entry {chain[-1][0]} ends at committed {chain[-1][1]['committed']}, "
                f"checkpoint {step} holds {expected}: {self.directory} belongs to another run"
            )
        for entry, meta in chain:
            if meta["slots"] != slots:
                raise ValueError(
                    f"replay entry {entry} has {meta['slots']} slots per lane; the target state "
                    f"has {slots}"
                )
            where = self.directory / str(entry)
            index = np.load(where / "slots.npy")
            for key, x in out.items():
                rows = np.load(where / f"{key}.npy")
                want = (x.shape[0], len(index), *x.shape[2:])
                if rows.shape != want or rows.dtype != x.dtype:
                    raise ValueError(
                        f"replay entry {entry}, leaf {key}: shape {rows.shape} {rows.dtype}, "
                        f"the target state wants {want} {x.dtype}"
                    )
                x[:, index] = rows
        if not self._read_only:
            meta, base = chain[-1][1], chain[0][1]
            pos, committed = tuple(meta["pos"]), tuple(meta["committed"])
            self._mark = _RowsMark(step, meta["slots"], pos, committed, base["committed"][0])
        return out

    def _chain(self, step: int) -> list[tuple[int, dict]]:
        """[(entry step, meta)] from the latest base at or before `step` to `step`."""
        entries = [s for s in self.steps() if s <= step]
        if step not in entries:
            raise ValueError(
                f"checkpoint {step} keeps its replay in {self.directory}, which has no entry "
                f"{step} (entries: {self.steps()[-8:]})"
            )
        metas = {s: self._meta(s) for s in entries}
        bases = [s for s in entries if metas[s]["kind"] == "base"]
        if not bases:
            raise ValueError(f"replay entries in {self.directory}: no base at or before {step}")
        chain = [(s, metas[s]) for s in entries if s >= bases[-1]]
        for (a, before), (b, after) in zip(chain[:-1], chain[1:], strict=True):
            if after["committed_from"] != before["committed"] or after["pos_from"] != before["pos"]:
                raise ValueError(
                    f"replay entries {a} and {b} in {self.directory} do not join (entry {b} "
                    f"starts at committed {after['committed_from']}, {a} ends at "
                    f"{before['committed']}): an entry is missing"
                )
        return chain


def _has_lane_replay(items: dict) -> bool:
    """True for a run's state: replay leaves [E, S+1, ...] beside positions [E]."""
    pos = items.get(REPLAY_POS)
    data = [v for k, v in items.items() if k.startswith(REPLAY_DATA)]
    if pos is None or REPLAY_COMMITTED not in items or not data or np.ndim(pos) != 1:
        return False
    return all(x.ndim >= 2 and x.shape[0] == pos.shape[0] for x in data)


def _slot_rows(x, index: np.ndarray, gather_on_device: bool) -> np.ndarray:
    """x[:, index] on the host. A delta's few slots are gathered on the device (only they
    travel); a base's many are indexed on the host copy (no second replay in device memory)."""
    if gather_on_device:
        return np.asarray(jnp.take(x, jnp.asarray(index), axis=1))
    return np.asarray(x)[:, index]


@jax.jit
def _used_slots(x: jax.Array) -> jax.Array:
    """[E, S+1, ...] -> [S+1] bool: the slot holds a nonzero value in some lane (one fused
    reduction, no temporary of x's size)."""
    return jnp.any(jnp.reshape(x, (x.shape[0], x.shape[1], -1)) != 0, axis=(0, 2))


def _nonzero_slots(data: dict) -> np.ndarray:
    """Indices of the slots that hold a nonzero value in any lane and leaf (the rest restore
    as zeros, exactly)."""
    used = np.zeros(next(iter(data.values())).shape[1], bool)
    for x in data.values():
        used |= np.asarray(_used_slots(x))
    return np.nonzero(used)[0].astype(np.int64)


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
        replay_rows: bool = True,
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
        # several processes: each holds only its lanes, so the replay stays an orbax item
        self._rows = None
        if replay_rows and jax.process_count() == 1:
            self._rows = ReplayRows(pathlib.Path(directory).absolute() / "replay", read_only)

    def latest_step(self) -> int | None:
        return self._manager.latest_step()

    def all_steps(self) -> list[int]:
        """Every restorable step, ascending."""
        return sorted(self._manager.all_steps())

    def save(self, step: int, state, host: dict) -> bool:
        """Save `state` and the JSON-able `host` counters as checkpoint `step`. A run's replay
        slots go to `ReplayRows` first (one process), the rest to orbax. A step that is saved
        already is left as it is (False), as orbax leaves it."""
        if step in self._manager.all_steps():
            return False
        items = _to_items(state)
        if self._rows is not None and _has_lane_replay(items):
            data = {k: items.pop(k) for k in [k for k in items if k.startswith(REPLAY_DATA)]}
            pos = np.asarray(items[REPLAY_POS])
            committed = np.asarray(items[REPLAY_COMMITTED])
            self._rows.write(step, data, pos, committed, floor=self.latest_step() or 0)
        args = ocp.args.Composite(state=ocp.args.PyTreeSave(items), host=ocp.args.JsonSave(host))
        saved = self._manager.save(step, args=args)
        self._manager.wait_until_finished()
        if self._rows is not None:
            self._rows.prune(self._manager.all_steps())
        return saved

    def saved_items(self, step: int) -> set[str]:
        """The state item names (leaf paths; flat leaf indices before session 23) that
        checkpoint `step` holds on disk."""
        return set(self._manager.item_metadata(step)["state"].keys())

    def restore(self, abstract_state, step: int | None = None, fill=None):
        """(state, host) of `step` (default: latest) into the shapes of `abstract_state`.

        Items are named by leaf path (`leaf_keys`). A checkpoint written before fields were
        added to the state restores with the missing leaves taken from `fill()`, a fresh state
        of the same run (the config's values, as `configs.with_defaults` does for
        config.json). Without `fill`, or with items the state lacks, it is refused with what is
        missing. Checkpoints from before session 23 name items by flat leaf index: they read
        as before (fields appended at the end of `TrainState` fill). The replay's slots come
        from the `ReplayRows` entries when the checkpoint holds none (written on one process
        since session 24), else from the checkpoint itself.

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
        replay_keys = {k for k in abstract_items if k.startswith(REPLAY_DATA)}
        from_rows = set() if legacy or replay_keys & saved else replay_keys
        if from_rows and self._rows is None:
            raise ValueError(
                f"checkpoint {step} keeps its replay beside it in replay/ (written on one "
                "process): restore it on one process"
            )
        missing = _missing_items(set(abstract_items) - from_rows, saved, fill, sharded, legacy)
        on_disk = {
            k: v for k, v in abstract_items.items() if k not in missing and k not in from_rows
        }
        restore_args = ocp.checkpoint_utils.construct_restore_args(on_disk)
        args = ocp.args.Composite(
            state=ocp.args.PyTreeRestore(on_disk, restore_args=restore_args),
            host=ocp.args.JsonRestore(),
        )
        restored = self._manager.restore(step, args=args)
        items = dict(restored.state)
        if from_rows:
            targets = {k: abstract_items[k] for k in from_rows}
            rows = self._rows.read(step, targets, np.asarray(items[REPLAY_COMMITTED]))
            if sharded:
                rows = {k: jax.device_put(v, targets[k].sharding) for k, v in rows.items()}
            items |= rows
        if sharded:
            return _from_sharded_items(items, abstract_state, keys), restored.host
        _check_restored(restored.state, on_disk)
        if missing:
            fresh = _to_items(fill(), keys)
            items |= {k: fresh[k] for k in missing}
        return _from_items(items, abstract_state, keys), restored.host

    def restore_field(self, abstract_state, field: str, step: int | None = None):
        """(state.<field>, host) of `step` (default: latest), reading only that field's items:
        a video's or a probe's policies without the replay (most of the checkpoint's bytes).
        One process; the field's leaves come back as device arrays of its abstract shapes."""
        step = self.latest_step() if step is None else step
        saved = self.saved_items(step)
        paths = leaf_keys(abstract_state)
        names = _legacy_keys(abstract_state) if _is_legacy(saved) else paths
        leaves = jax.tree.leaves(abstract_state)
        picked = [
            (n, leaf)
            for p, n, leaf in zip(paths, names, leaves, strict=True)
            if p.split(".")[0] == field
        ]
        if not picked:
            raise ValueError(f"the state has no field {field!r}")
        targets = {n: _host_target(leaf) for n, leaf in picked if leaf.size > 0}
        if lacking := sorted(set(targets) - saved):
            raise ValueError(
                f"checkpoint {step} lacks leaves {lacking[:8]} of {field!r}: it was written "
                "by another version of hebijax"
            )
        args = ocp.args.Composite(
            state=ocp.args.PyTreeRestore(
                targets,
                restore_args=ocp.checkpoint_utils.construct_restore_args(targets),
                partial_restore=True,
            ),
            host=ocp.args.JsonRestore(),
        )
        restored = self._manager.restore(step, args=args)
        _check_restored(restored.state, targets)
        part = [
            jnp.asarray(restored.state[n]) if n in targets else jnp.zeros(leaf.shape, leaf.dtype)
            for n, leaf in picked
        ]
        structure = jax.tree.structure(_field(abstract_state, field))
        return jax.tree.unflatten(structure, part), restored.host

    def restore_host(self, step: int | None = None) -> dict:
        """The host counters of `step` (default: latest) alone, without the state."""
        step = self.latest_step() if step is None else step
        args = ocp.args.Composite(host=ocp.args.JsonRestore())
        return self._manager.restore(step, args=args).host

    def close(self) -> None:
        self._manager.close()


def _field(state, field: str):
    return state[field] if isinstance(state, dict) else getattr(state, field)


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
