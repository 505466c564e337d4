"""Lanes sharded over devices: sharded chunks equal unsharded ones; errors; opt-in multi-host.

The multi-device check needs `--xla_force_host_platform_device_count=4`, which must be set before
JAX initialises, so it runs in a subprocess (this test session already has a 1-device JAX). It
uses the toy MJX pendulum, 8 lanes with `lane_batching="map"` (the agent's bitwise lane-exact
mode), and compiles four programs (init and chunk, unsharded and sharded): ~60 s on the 2-core CPU.
"""

import json
import os
import subprocess
import sys
import textwrap

import jax
import numpy as np
import pytest

from hebijax import sharding
from hebijax.sacx import agent

SCRIPT = textwrap.dedent(
    """
    import dataclasses, json, os, re, sys
    os.environ["XLA_FLAGS"] = "--xla_force_host_platform_device_count=4"
    os.environ["JAX_PLATFORMS"] = "cpu"
    import jax
    import numpy as np
    jax.config.update("jax_default_matmul_precision", "highest")
    from hebijax import sharding
    from hebijax.sacx import agent
    from hebijax.sacx.toy_env import make_pendulum

    env = make_pendulum(episode_steps=20, sequence_steps=10)
    cfg = agent.AgentConfig(
        policy_torso=(16, 16), policy_head=(8,), critic_torso=(16, 16), critic_head=(8,),
        batch_size=4, num_value_samples=2, segment_length=5, learner_steps_per_env_step=0.5,
        min_replay_steps=10, target_update_period=10, replay_capacity=500, scheduler="sac_q",
        lane_batching="map",
    )
    keys = jax.random.split(jax.random.key(0), 8)
    mesh = sharding.make_mesh()
    plain = agent.make_train_chunk(cfg, env, 25, name="plain")
    sharded = sharding.make_sharded_chunk(cfg, env, 25, mesh)
    ref, sh = agent.init(cfg, env, keys), sharding.init_sharded(cfg, env, keys, mesh)
    init_equal = jax.tree.map(
        lambda a, b: bool(np.array_equal(a, b)), jax.device_get(ref), jax.device_get(sh)
    )
    hlo = sharded.jitted.lower(sh, jax.random.key(0)).compile().as_text()
    collectives = sorted(set(re.findall(
        r"all-reduce|all-gather|all-to-all|collective-permute|reduce-scatter", hlo)))
    out = {"plain": [], "sharded": []}
    for i in range(2):
        ref, m = plain(ref, jax.random.key(100 + i))
        out["plain"].append(m)
        sh, m = sharded(sh, jax.random.key(100 + i))
        out["sharded"].append(m)
    import tempfile
    from hebijax.checkpoint import Checkpointer
    with tempfile.TemporaryDirectory() as tmp:
        ckpt = Checkpointer(tmp, 1)
        ckpt.save(2, sh, {"chunk": 2})
        target = jax.eval_shape(lambda: sharding.init_sharded(cfg, env, keys, mesh))
        restored = sharding.shard_state(ckpt.restore(target)[0], mesh)
        ckpt.close()
    restore_equal = all(jax.tree.leaves(jax.tree.map(
        lambda a, b: bool(np.array_equal(a, b)), jax.device_get(sh), jax.device_get(restored)
    )))
    restore_specs = sorted({str(x.sharding.spec) for x in jax.tree.leaves(restored)})
    leaf = jax.tree.leaves(sh)[0]
    per_device = sorted(s.data.shape[0] for s in leaf.addressable_shards)
    try:
        sharding.make_sharded_chunk(cfg, env, 25, mesh)(agent.init(cfg, env, keys[:6]), keys[0])
        error = ""
    except ValueError as err:
        error = str(err)
    a = jax.tree_util.tree_flatten_with_path(jax.device_get((ref, out["plain"])))[0]
    b = jax.tree.leaves(jax.device_get((sh, out["sharded"])))
    diff = {}
    for (path, x), y in zip(a, b, strict=True):
        x, y = np.asarray(x), np.asarray(y)
        if x.shape != y.shape:
            diff[jax.tree_util.keystr(path)] = float("inf")
        elif not np.array_equal(x, y):
            ulp = np.max(np.abs(x - y) / np.spacing(np.abs(x).astype(np.float32)))
            diff[jax.tree_util.keystr(path)] = float(ulp)
    print(json.dumps({
        "devices": len(mesh.devices.flat), "per_device": per_device,
        "init_equal": all(jax.tree.leaves(init_equal)), "num_leaves": len(b),
        "diff": diff, "collectives": collectives, "error": error,
        "updates": np.asarray(out["sharded"][1]["learner"]["updates"]).tolist(),
        "spec": str(leaf.sharding.spec),
        "restore_equal": restore_equal, "restore_specs": restore_specs,
        "default_mesh": [
            None if m is None else m.shape["lanes"]
            for m in map(sharding.default_mesh, (8, 6, 3))
        ],
    }))
    """
)
# Learner means over a chunk's updates (diagnostics: never fed back into the state). XLA compiles
# the 4-partition program's loss reductions slightly differently from the 1-device one; measured:
# policy_loss of a few lanes differs by 1 ulp (1.9e-9) while every state leaf and every per-step
# record is bitwise equal (a 1-device mesh is bitwise equal everywhere).
DIAGNOSTIC_MEANS = agent.LEARNER_DIAGNOSTICS


@pytest.fixture(scope="module")
def four_devices():
    env = dict(os.environ)
    env.pop("XLA_FLAGS", None)
    proc = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, env=env, timeout=300
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_state_and_records_bitwise_equal_sharded_vs_unsharded(four_devices):
    r = four_devices
    assert r["devices"] == 4 and r["per_device"] == [2, 2, 2, 2] and r["spec"] == "P('lanes',)"
    assert r["init_equal"]
    # the state (~100 leaves) and per-step records of 2 chunks are compared; only diagnostic
    # learner means may differ, by at most a few ulp
    assert r["num_leaves"] > 100
    for path, ulp in r["diff"].items():
        assert any(f"['learner']['{k}']" in path for k in DIAGNOSTIC_MEANS), path
        assert ulp <= 4, (path, ulp)
    # learning ran: U = 0.5 from env step 10: chunk 2 covers steps 25..49 -> 12 or 13 updates
    assert r["updates"] == [r["updates"][0]] * 8 and r["updates"][0] in (12, 13)


def test_checkpoint_restore_then_shard_state(four_devices):
    """The train.py resume path: save a sharded state, restore, re-place its lanes: same bits."""
    assert four_devices["restore_equal"]
    assert four_devices["restore_specs"] == ["P('lanes',)"]


def test_sharded_chunk_has_no_communication(four_devices):
    assert four_devices["collectives"] == []


def test_default_mesh_uses_the_devices_that_divide_the_lanes(four_devices):
    # 4 devices: E=8 -> all 4; E=6 -> gcd 2; E=3 -> gcd 1, plain vmap (no mesh)
    assert four_devices["default_mesh"] == [4, 2, None]


def test_lane_count_not_divisible_by_devices(four_devices):
    err = four_devices["error"]
    assert "num_lanes=6" in err and "multiple of the 4 devices" in err and "4 or 8" in err


def test_check_lanes_errors():
    mesh = sharding.make_mesh()  # this session: one CPU device
    sharding.check_lanes(3, mesh)
    with pytest.raises(ValueError, match="num_lanes=0"):
        sharding.check_lanes(0, mesh)
    with pytest.raises(ValueError, match=r"num_devices=2: allowed None or an int in \[1, 1\]"):
        sharding.make_mesh(2)
    with pytest.raises(ValueError, match="leaves disagree on the lane axis E: sizes \\[2, 3\\]"):
        sharding.shard_state({"a": np.zeros((2, 1)), "b": np.zeros(3)}, mesh)
    with pytest.raises(ValueError, match="leading lane axis"):
        sharding.shard_state({"a": np.zeros(())}, mesh)


def test_shard_state_places_lanes_on_the_mesh():
    mesh = sharding.make_mesh(1)
    tree = {"w": np.arange(6.0).reshape(3, 2), "n": np.arange(3)}
    out = sharding.shard_state(tree, mesh)
    assert out["w"].sharding.spec == jax.sharding.PartitionSpec("lanes")
    np.testing.assert_array_equal(out["w"], tree["w"])
    abstract = sharding.abstract_sharded(jax.eval_shape(lambda: tree), mesh)
    assert abstract["n"].shape == (3,) and abstract["n"].sharding == out["n"].sharding


class _Recorder:
    def __init__(self):
        self.calls = []

    def __call__(self, **kwargs):
        self.calls.append(kwargs)


def test_distributed_is_opt_in():
    rec = _Recorder()
    assert sharding.maybe_initialize_distributed({}, rec) is False
    assert sharding.maybe_initialize_distributed({"HEBIJAX_DISTRIBUTED": "0"}, rec) is False
    assert rec.calls == []


def test_distributed_explicit_and_autodetect():
    rec = _Recorder()
    env = {
        "JAX_COORDINATOR_ADDRESS": "10.0.0.1:1234",
        "JAX_NUM_PROCESSES": "2",
        "JAX_PROCESS_ID": "1",
    }
    assert sharding.maybe_initialize_distributed(env, rec) is True
    assert sharding.maybe_initialize_distributed({"HEBIJAX_DISTRIBUTED": "1"}, rec) is True
    assert rec.calls == [
        {"coordinator_address": "10.0.0.1:1234", "num_processes": 2, "process_id": 1},
        {},
    ]


@pytest.mark.parametrize(
    ("env", "message"),
    [
        ({"HEBIJAX_DISTRIBUTED": "yes"}, "HEBIJAX_DISTRIBUTED='yes': allowed '0' or '1'"),
        ({"JAX_COORDINATOR_ADDRESS": "h:1"}, "'JAX_NUM_PROCESSES', 'JAX_PROCESS_ID'] missing"),
        (
            {"JAX_COORDINATOR_ADDRESS": "h:1", "JAX_NUM_PROCESSES": "2", "JAX_PROCESS_ID": "2"},
            "JAX_PROCESS_ID=2, JAX_NUM_PROCESSES=2: need 0 <= id < processes",
        ),
        (
            {"JAX_COORDINATOR_ADDRESS": "h:1", "JAX_NUM_PROCESSES": "two", "JAX_PROCESS_ID": "0"},
            "JAX_NUM_PROCESSES='two': must be an integer",
        ),
    ],
)
def test_distributed_bad_env(env, message):
    rec = _Recorder()
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("(", r"\(")):
        sharding.maybe_initialize_distributed(env, rec)
    assert rec.calls == []


def test_init_sharded_is_traceable_for_restore_targets():
    """eval_shape of the sharded init (what train.py restores into) needs no device work."""
    from hebijax.sacx import agent
    from hebijax.sacx.toy_env import make_pendulum

    env = make_pendulum(episode_steps=20, sequence_steps=10)
    cfg = agent.AgentConfig(
        policy_torso=(4,),
        policy_head=(4,),
        critic_torso=(4,),
        critic_head=(4,),
        segment_length=5,
        replay_capacity=100,
    )
    mesh = sharding.make_mesh()
    keys = lambda: jax.random.split(jax.random.key(0), 3)  # noqa: E731
    got = jax.eval_shape(lambda: sharding.init_sharded(cfg, env, keys(), mesh))
    want = jax.eval_shape(lambda: agent.init(cfg, env, keys()))
    assert jax.tree.structure(got) == jax.tree.structure(want)
    for a, b in zip(jax.tree.leaves(got), jax.tree.leaves(want), strict=True):
        assert (a.shape, a.dtype) == (b.shape, b.dtype)
    assert got.env_steps.shape == (3,)
    host = sharding.to_host({"x": jax.numpy.arange(3)})
    assert isinstance(host["x"], np.ndarray) and host["x"].tolist() == [0, 1, 2]


def test_default_mesh_single_device_is_plain_vmap(capsys):
    assert sharding.default_mesh(3) is None
    assert capsys.readouterr().err == ""
