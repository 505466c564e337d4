"""`python -m hebijax.train` across 2 processes ("hosts") of 2 CPU devices each, on localhost.

The processes meet through `jax.distributed` (JAX_COORDINATOR_ADDRESS, JAX_NUM_PROCESSES,
JAX_PROCESS_ID, read by `hebijax.sharding.maybe_initialize_distributed`; CPU collectives: gloo),
and split the 4 lanes of the tiny config over the 4 devices, one lane each. The reference is the
same config in one process of 4 CPU devices (the same mesh, one host): with
`lane_batching="map"` the final checkpoints, restored in this test process, must be equal bit for
bit, and so must the episodes process 0 logged. (A 1-device run of this MJX config is not bitwise
equal to the 4-device one, multi-process or not: measured, 85 of 238 state leaves differ in the
last bits after 4 chunks; the toy-pendulum check in tests/test_sharding.py is bitwise.)

Each run compiles the tiny daisy4 program in each process: minutes on the shared 2-core CPU, so
those tests are marked slow (`make test-slow`; ~5.5 min for the three). The single-process pieces
of the multi-process path (sharded restore, stop vote, the distributed env check) run fast.
"""

import json
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from hebijax import sharding, train
from hebijax.checkpoint import Checkpointer
from hebijax.render import restore_run

EXPERIMENTS = pathlib.Path(__file__).resolve().parents[1] / "experiments"
ARGS = [
    f"--config={EXPERIMENTS / 'tiny.py'}",
    "--config.num_seeds=4",
    "--config.agent.lane_batching=map",
    "--config.log.tensorboard=False",
]
OUTPUTS = ("config.json", "metrics.jsonl", "episodes.jsonl", "results.json", "report.md")
TIMEOUT_S = 900


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def _env(devices: int, **extra: str) -> dict:
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("XLA_FLAGS", "JAX_COORDINATOR_ADDRESS", "JAX_NUM_PROCESSES", "JAX_PROCESS_ID")
    }
    env |= {
        "JAX_PLATFORMS": "cpu",
        "XLA_FLAGS": f"--xla_force_host_platform_device_count={devices}",
        "JAX_DEFAULT_MATMUL_PRECISION": "highest",  # as conftest.py sets for this session
    }
    return env | extra


def _launch(workdir: pathlib.Path, processes: int, devices: int) -> list[subprocess.Popen]:
    """`processes` train processes of `devices` CPU devices each (1 process: no distributed)."""
    cmd = ["nice", "-n", "10", sys.executable, "-m", "hebijax.train", *ARGS, f"--workdir={workdir}"]
    if processes == 1:
        envs = [_env(devices)]
    else:
        address = f"localhost:{_free_port()}"
        envs = [
            _env(
                devices,
                JAX_COORDINATOR_ADDRESS=address,
                JAX_NUM_PROCESSES=str(processes),
                JAX_PROCESS_ID=str(i),
            )
            for i in range(processes)
        ]
    workdir.mkdir(parents=True, exist_ok=True)
    return [
        subprocess.Popen(
            cmd,
            env=env,
            stdout=open(workdir.parent / f"{workdir.name}.p{i}.out", "a"),
            stderr=subprocess.STDOUT,
        )
        for i, env in enumerate(envs)
    ]


def _wait(procs: list[subprocess.Popen], workdir: pathlib.Path) -> list[int]:
    deadline = time.time() + TIMEOUT_S
    codes = []
    for p in procs:
        try:
            codes.append(p.wait(timeout=max(1.0, deadline - time.time())))
        except subprocess.TimeoutExpired:
            for q in procs:
                q.kill()
            raise
    logs = "\n".join(
        f"--- process {i}:\n" + (workdir.parent / f"{workdir.name}.p{i}.out").read_text()[-3000:]
        for i in range(len(procs))
    )
    assert codes == [0] * len(procs), logs
    return codes


def _run(workdir: pathlib.Path, processes: int, devices: int) -> pathlib.Path:
    _wait(_launch(workdir, processes, devices), workdir)
    return workdir


def _raw(x):
    if jax.numpy.issubdtype(x.dtype, jax.dtypes.prng_key):
        return np.asarray(jax.random.key_data(x))
    return np.asarray(x)


def _assert_same_run(a: pathlib.Path, b: pathlib.Path) -> None:
    _, state_a, host_a = restore_run(a)
    _, state_b, host_b = restore_run(b)
    assert host_a["chunk"] == host_b["chunk"] == 4
    assert host_a["episodes"] == host_b["episodes"] == 4
    leaves_a, leaves_b = jax.tree.leaves(state_a), jax.tree.leaves(state_b)
    assert len(leaves_a) == len(leaves_b) > 100
    assert np.asarray(state_a.env_steps).shape == (4,)
    for x, y in zip(leaves_a, leaves_b, strict=True):
        np.testing.assert_array_equal(_raw(x), _raw(y))
    assert (a / "episodes.jsonl").read_text() == (b / "episodes.jsonl").read_text()
    ra, rb = (json.loads((w / "results.json").read_text()) for w in (a, b))
    assert ra["lanes"] == rb["lanes"] and ra["aggregate"] == rb["aggregate"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> pathlib.Path:
    """The tiny config with 4 lanes in one process of 4 CPU devices (one lane per device)."""
    return _run(tmp_path_factory.mktemp("single") / "run", processes=1, devices=4)


@pytest.fixture(scope="module")
def two_processes(tmp_path_factory) -> pathlib.Path:
    return _run(tmp_path_factory.mktemp("multi") / "run", processes=2, devices=2)


@pytest.mark.slow
def test_two_processes_write_one_set_of_files(two_processes):
    w = two_processes
    for name in OUTPUTS:
        assert (w / name).exists(), name
    metrics = [json.loads(x) for x in (w / "metrics.jsonl").read_text().splitlines()]
    assert [m["episodes"] for m in metrics] == [1, 2, 3, 4]  # one line per chunk, not two
    assert "lane3/learner/critic_loss" in metrics[-1]
    rows = [json.loads(x) for x in (w / "episodes.jsonl").read_text().splitlines()]
    assert sorted((r["lane"], r["episode"]) for r in rows) == [
        (lane, ep) for lane in range(4) for ep in range(1, 5)
    ]
    results = json.loads((w / "results.json").read_text())
    assert len(results["lanes"]) == 4 and results["aggregate"]["num_episodes"] == 4
    assert sorted(p.name for p in (w / "checkpoints").iterdir() if p.name.isdigit()) == [
        "2",
        "3",
        "4",
    ]
    # process 1 printed no progress and no file listing
    p1 = (w.parent / f"{w.name}.p1.out").read_text()
    assert "hebijax.train: done" not in p1 and "%|" not in p1
    assert str(w / "results.json") not in p1
    assert "hebijax.train: done" in (w.parent / f"{w.name}.p0.out").read_text()


@pytest.mark.slow
def test_two_processes_equal_one_process_bitwise(two_processes, reference):
    _assert_same_run(two_processes, reference)


@pytest.mark.slow
def test_sigint_to_both_then_resume_equals_one_process(reference, tmp_path):
    """SIGINT both processes after the first checkpoint: both stop after the same chunk with a
    checkpoint; rerunning the command resumes each process's lanes from it, bitwise."""
    workdir = tmp_path / "run"
    procs = _launch(workdir, processes=2, devices=2)
    deadline = time.time() + TIMEOUT_S
    while not (workdir / "checkpoints" / "1").exists():
        assert time.time() < deadline and all(p.poll() is None for p in procs)
        time.sleep(0.05)
    for p in procs:
        p.send_signal(signal.SIGINT)  # `nice` execs python: the pid is the trainer's
    _wait(procs, workdir)
    log0 = (workdir.parent / "run.p0.out").read_text()
    assert "SIGINT: checkpoint written at chunk" in log0, log0[-2000:]
    steps = sorted(int(p.name) for p in (workdir / "checkpoints").iterdir() if p.name.isdigit())
    assert 1 <= steps[-1] < 4, steps
    _wait(_launch(workdir, processes=2, devices=2), workdir)
    assert f"resuming {workdir} at chunk {steps[-1]}" in (workdir.parent / "run.p0.out").read_text()
    _assert_same_run(workdir, reference)


def test_cli_refuses_a_partial_distributed_env(monkeypatch, tmp_path, capsys):
    """`python -m hebijax.train` reads the distributed env first: half of it is a one-line error."""
    monkeypatch.setenv("JAX_COORDINATOR_ADDRESS", "localhost:1")
    monkeypatch.delenv("JAX_NUM_PROCESSES", raising=False)
    monkeypatch.delenv("JAX_PROCESS_ID", raising=False)
    monkeypatch.delenv("HEBIJAX_DISTRIBUTED", raising=False)
    assert train.cli([*ARGS, f"--workdir={tmp_path / 'w'}"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'JAX_NUM_PROCESSES', 'JAX_PROCESS_ID'] missing" in err[0], err
    assert not (tmp_path / "w").exists()


def test_restore_straight_into_lane_shardings(tmp_path):
    """The multi-process restore path, on one process: targets carrying shardings come back as
    arrays of those shardings (typed keys and zero-size leaves included), bitwise."""
    mesh = sharding.make_mesh(1)
    state = {
        "w": jnp.arange(6.0).reshape(3, 2),
        "n": jnp.arange(3, dtype=jnp.int32),
        "key": jax.random.split(jax.random.key(7), 3),
        "empty": jnp.zeros((3, 0)),
    }
    ckpt = Checkpointer(tmp_path, 1)
    ckpt.save(1, state, {"chunk": 1})
    abstract = jax.eval_shape(lambda: state)
    target = sharding.abstract_sharded(abstract, mesh)
    restored, host = ckpt.restore(target)
    assert host == {"chunk": 1}
    lanes = sharding.lane_sharding(mesh)
    for k in state:
        assert restored[k].sharding == lanes, k
        assert restored[k].shape == state[k].shape and restored[k].dtype == state[k].dtype, k
    np.testing.assert_array_equal(restored["w"], state["w"])
    np.testing.assert_array_equal(restored["n"], state["n"])
    np.testing.assert_array_equal(
        jax.random.key_data(restored["key"]), jax.random.key_data(state["key"])
    )
    assert sharding.shard_state(restored, mesh)["w"].sharding == lanes
    mixed = dict(target, w=abstract["w"])
    with pytest.raises(ValueError, match="3 of 4 leaves carry a sharding"):
        ckpt.restore(mixed)
    ckpt.close()


def test_stop_vote_on_one_process_is_the_own_flag():
    stop = train.StopRequested()
    assert stop.agreed("a") is None
    stop(signal.SIGTERM, None)
    assert stop.agreed("b") == "SIGTERM"
    train.barrier("no-op on one process")


def test_stop_vote_on_one_process_says_thresholds_met_unless_a_signal_came():
    stop = train.StopRequested()
    stop.met = True
    assert stop.agreed("a") == train.MET
    stop(signal.SIGINT, None)
    assert stop.agreed("b") == "SIGINT"  # a signal's stop (resume later) wins over the end
