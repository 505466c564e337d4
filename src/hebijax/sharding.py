"""Lanes sharded across devices and hosts: one experiment family on every GPU, no communication.

Shape letters: E lanes (global), D devices on the mesh, E/D lanes per device, N control steps per
chunk.

Lanes are independent experiments (ARCHITECTURE.md "Independent experiments side by side"): the
leading axis E of the SAC-X `TrainState` and of every `train_chunk` output. Here that axis is split
over a 1-D `jax.sharding.Mesh` with the axis name `"lanes"`, and the chunk runs under
`jax.shard_map`: each device runs the ordinary vmapped chunk (`agent.make_train_chunk`) on its own
E/D lanes. The agent reads `env_steps[0]` and `step_in_episode[0]` as lock-step counters; under
shard_map these are the device-local first lane, which holds the same value as every other lane, so
episode resets and learner-update counts are decided locally. There is no collective anywhere (no
psum, no all-gather): the compiled program has no cross-device traffic, so throughput scales with
the number of devices as long as each device has lanes to run.

Lane i of a sharded run is lane i of an unsharded run from the same keys, to float rounding:
bitwise on the toy pendulum with `lane_batching="map"` (tests/test_sharding.py); with the MJX
robot env, a 4-lane tiny daisy4 run on 4 CPU devices differs from the same run on 1 device from
the first episode (relative ~1e-7, growing to ~2e-4 after 4 episodes, also with "map": XLA
compiles the per-device program differently for different device counts), so
tests/test_multihost.py compares several processes against one process with the same devices.

Several hosts: call `maybe_initialize_distributed()` first thing in the process (before any other
JAX call). It is opt-in and does nothing unless the environment asks for it (see its docstring).
`make_mesh()` then spans every device of every host; `init_sharded`/`shard_state` place each lane
on its device, `abstract_sharded` gives the restore target with which every process reads only its
own lanes of a checkpoint (`hebijax.checkpoint`), and `to_host` gathers chunk outputs for host-side
logging (every process must call it: it is a collective). `python -m hebijax.train` does all of
this; only process 0 writes files.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Mapping
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec

from hebijax.sacx import agent
from hebijax.sacx.types import EnvFns

LANE_AXIS = "lanes"
# Opt-in switch and the per-process settings read by `maybe_initialize_distributed`.
# JAX_COORDINATOR_ADDRESS is JAX's own variable; the two others follow its naming.
DISTRIBUTED_FLAG = "HEBIJAX_DISTRIBUTED"
COORDINATOR_VAR = "JAX_COORDINATOR_ADDRESS"
NUM_PROCESSES_VAR = "JAX_NUM_PROCESSES"
PROCESS_ID_VAR = "JAX_PROCESS_ID"


def make_mesh(num_devices: int | None = None) -> Mesh:
    """A 1-D mesh named "lanes" over the first `num_devices` devices (None: all, of every host)."""
    devices = jax.devices()
    if num_devices is None:
        num_devices = len(devices)
    if not isinstance(num_devices, int) or not 1 <= num_devices <= len(devices):
        raise ValueError(
            f"num_devices={num_devices!r}: allowed None or an int in [1, {len(devices)}] "
            f"(the devices JAX sees: {len(devices)})"
        )
    if jax.process_count() > 1 and num_devices != len(devices):
        raise ValueError(
            f"num_devices={num_devices}: with {jax.process_count()} processes the mesh must span "
            f"all {len(devices)} devices (None)"
        )
    return Mesh(np.asarray(devices[:num_devices]), (LANE_AXIS,))


def default_mesh(num_lanes: int) -> Mesh | None:
    """The mesh `python -m hebijax.train` uses for E lanes: None on one device (plain vmap).

    One process: the largest device count that divides E (gcd), so any E runs; None if that is 1.
    Several processes: every device (E must be a multiple of their number).
    """
    total = jax.device_count()
    if jax.process_count() > 1:
        mesh = make_mesh()
        check_lanes(num_lanes, mesh)
        return mesh
    d = math.gcd(num_lanes, total)
    if d < total:
        print(
            f"hebijax.sharding: {num_lanes} lanes on {d} of {total} devices "
            f"(use a multiple of {total} lanes to use them all)",
            file=sys.stderr,
        )
    return make_mesh(d) if d > 1 else None


def lane_sharding(mesh: Mesh) -> NamedSharding:
    """Leading axis split over "lanes", every other axis whole."""
    return NamedSharding(mesh, PartitionSpec(LANE_AXIS))


def check_lanes(num_lanes: int, mesh: Mesh) -> None:
    """Raise ValueError unless E is a positive multiple of the mesh's device count."""
    d = mesh.shape[LANE_AXIS]
    if num_lanes < 1 or num_lanes % d:
        lo, hi = (num_lanes // d) * d, (num_lanes // d + 1) * d
        nearest = f"{hi}" if lo == 0 else f"{lo} or {hi}"
        raise ValueError(
            f"num_lanes={num_lanes}: must be a multiple of the {d} devices of the mesh (e.g. "
            f"{nearest}); set config.num_seeds accordingly or use make_mesh(num_devices=...)"
        )


def _num_lanes(tree: Any) -> int:
    leaves = jax.tree.leaves(tree)
    if not leaves or any(np.ndim(x) == 0 for x in leaves):
        raise ValueError("every leaf of a lane tree needs a leading lane axis E")
    sizes = {np.shape(x)[0] for x in leaves}
    if len(sizes) != 1:
        raise ValueError(f"leaves disagree on the lane axis E: sizes {sorted(sizes)}")
    return sizes.pop()


def _place(x: Any, sharding: NamedSharding) -> jax.Array:
    if sharding.is_fully_addressable:
        return jax.device_put(x, sharding)
    if isinstance(x, jax.Array) and not x.is_fully_addressable:
        # Already global (e.g. restored straight into its shards): move no data through hosts.
        return x if x.sharding == sharding else jax.device_put(x, sharding)
    # Several hosts: every process holds the same global value and keeps only its own lanes.
    host = np.asarray(x)
    return jax.make_array_from_callback(host.shape, sharding, lambda index: host[index])


def shard_state(state: Any, mesh: Mesh) -> Any:
    """Place every leaf of a lane tree (TrainState, metrics) with its leading E split over lanes.

    Accepts host (numpy) or device arrays, e.g. a restored checkpoint. Typed PRNG keys are not
    allowed as leaves (TrainState keeps raw key data). On several hosts every process must pass the
    same global values (init is a pure function of the seed, so it does).
    """
    check_lanes(_num_lanes(state), mesh)
    sharding = lane_sharding(mesh)
    return jax.tree.map(lambda x: _place(x, sharding), state)


def abstract_sharded(abstract_state: Any, mesh: Mesh) -> Any:
    """`jax.eval_shape` output with lane shardings attached: the target of a sharded restore."""
    check_lanes(_num_lanes(abstract_state), mesh)
    sharding = lane_sharding(mesh)
    return jax.tree.map(
        lambda s: jax.ShapeDtypeStruct(s.shape, s.dtype, sharding=sharding), abstract_state
    )


def init_sharded(
    config: agent.AgentConfig,
    env: EnvFns,
    keys: jax.Array,
    mesh: Mesh,
    reward_index: jax.Array | None = None,
    kl_init: jax.Array | None = None,
) -> agent.TrainState:
    """`agent.init` with each device initialising only its own lanes: keys [E] typed keys.

    Lane i gets keys[i] (and reward_index[i], kl_init[i]), exactly as in `agent.init`.
    Traceable: under `jax.eval_shape` it gives the abstract state (a restore target) without
    running anything.
    """
    if keys.ndim != 1:
        raise ValueError(f"keys has shape {keys.shape}: need [E] typed keys (jax.random.split)")
    check_lanes(keys.shape[0], mesh)
    spec = PartitionSpec(LANE_AXIS)
    data = jax.random.key_data(keys)  # [E, 2]
    if reward_index is None:
        reward_index = agent.default_reward_index(env, keys.shape[0])
    agent.check_reward_index(env, reward_index, keys.shape[0])
    index = jnp.asarray(reward_index, jnp.int32)  # [E, K]
    if kl_init is None:
        kl_init = agent.default_kl_init(config, keys.shape[0])
    agent.check_kl_init(kl_init, keys.shape[0])
    agent.check_compiled_in(config, kl_init)
    kl = jnp.asarray(kl_init, jnp.float32)  # [E, LANE_ROW]
    if jax.process_count() > 1 and not isinstance(data, jax.core.Tracer):
        sharding = lane_sharding(mesh)  # global arrays of all hosts
        host = lambda x: _place(np.asarray(jax.device_get(x)), sharding)
        data, index, kl = (host(x) for x in (data, index, kl))

    def local(raw, idx, kl_rows):
        return agent.init(config, env, jax.random.wrap_key_data(raw), idx, kl_rows)

    fn = jax.shard_map(
        local, mesh=mesh, in_specs=(spec, spec, spec), out_specs=spec, check_vma=False
    )
    return jax.jit(fn)(data, index, kl)


def make_sharded_chunk(
    config: agent.AgentConfig,
    env: EnvFns,
    num_steps: int,
    mesh: Mesh,
    name: str = "train_chunk_sharded",
    per_lane_updates: bool = False,
    fixed_updates: int | None = None,
) -> Callable[[agent.TrainState, jax.Array], tuple[agent.TrainState, dict[str, Any]]]:
    """`train_chunk(state, key) -> (state, metrics)` with lanes split over the mesh's devices.

    Same contract as `agent.make_train_chunk` (docs/CONTRACTS.md): state and every metric keep
    their leading E, now sharded over "lanes"; `key` is a typed key, replicated, folded into each
    lane's own key as in the unsharded chunk. The state is donated. The lane count is checked on
    the first call (E must be a multiple of the device count).
    """
    chunk = agent.make_train_chunk(config, env, num_steps, name, per_lane_updates, fixed_updates)
    spec = PartitionSpec(LANE_AXIS)
    # check_vma=False: the chunk's scan carries start as replicated zeros and become per-lane
    # values; nothing in the body is a collective, so the varying-axis check has nothing to find.
    body = jax.shard_map(
        chunk,
        mesh=mesh,
        in_specs=(spec, PartitionSpec()),
        out_specs=spec,
        check_vma=False,
    )
    jitted = jax.jit(body, donate_argnums=0)

    def sharded_chunk(state: agent.TrainState, key: jax.Array):
        check_lanes(_num_lanes(state), mesh)
        return jitted(state, key)

    sharded_chunk.jitted = jitted
    return sharded_chunk


def to_host(tree: Any) -> Any:
    """Fetch a (possibly multi-host) sharded tree to host numpy, every lane on every process."""
    if jax.process_count() == 1:
        return jax.device_get(tree)
    from jax.experimental import multihost_utils

    return multihost_utils.process_allgather(tree, tiled=True)


def _env_int(env: Mapping[str, str], name: str) -> int:
    value = env[name]
    try:
        return int(value)
    except ValueError:
        raise ValueError(f"{name}={value!r}: must be an integer") from None


def maybe_initialize_distributed(
    env: Mapping[str, str] | None = None, initialize: Callable[..., None] | None = None
) -> bool:
    """Opt-in multi-host start-up; returns True if `jax.distributed.initialize` was called.

    Never does anything on its own: it acts only when the environment asks for it, either
      - explicitly: JAX_COORDINATOR_ADDRESS=host:port, JAX_NUM_PROCESSES=P and JAX_PROCESS_ID=i
        (0 <= i < P) in every process; or
      - by cluster auto-detection: HEBIJAX_DISTRIBUTED=1, and JAX finds the settings itself
        (SLURM, Open MPI, Kubernetes, TPU pods; see jax.distributed.initialize).
    With none of these set (a single host) it returns False. Call it before any other JAX call;
    a second call in an initialised process (e.g. `hebijax.train.cli` run twice) returns True
    without initialising again.
    `env` defaults to os.environ; `initialize` to jax.distributed.initialize (tests replace it).
    """
    env = os.environ if env is None else env
    if initialize is None:

        def initialize(**kwargs):
            if not jax.distributed.is_initialized():
                jax.distributed.initialize(**kwargs)

    explicit = [v for v in (COORDINATOR_VAR, NUM_PROCESSES_VAR, PROCESS_ID_VAR) if env.get(v)]
    flag = env.get(DISTRIBUTED_FLAG, "")
    if flag not in ("", "0", "1"):
        raise ValueError(f"{DISTRIBUTED_FLAG}={flag!r}: allowed '0' or '1'")
    if len(explicit) == 3:
        num, pid = _env_int(env, NUM_PROCESSES_VAR), _env_int(env, PROCESS_ID_VAR)
        if num < 1 or not 0 <= pid < num:
            raise ValueError(
                f"{PROCESS_ID_VAR}={pid}, {NUM_PROCESSES_VAR}={num}: need 0 <= id < processes"
            )
        initialize(coordinator_address=env[COORDINATOR_VAR], num_processes=num, process_id=pid)
        return True
    if explicit and flag != "1":
        missing = sorted({COORDINATOR_VAR, NUM_PROCESSES_VAR, PROCESS_ID_VAR} - set(explicit))
        raise ValueError(f"{sorted(explicit)} set but {missing} missing: set all three, or none")
    if flag == "1":
        initialize()
        return True
    return False
