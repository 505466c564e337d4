"""Train SAC-X lanes on a hebijax creature, resumably.

    python -m hebijax.train --config=experiments/<file>.py:<args> [--config.<field>=v ...] \
        --workdir=DIR

Writes to DIR: ``config.json`` (the resolved config), ``metrics.jsonl`` (one line per chunk: pace
numbers and per-lane, per-intention scalars), TensorBoard events (``tb/``), ``episodes.jsonl`` (per
lane and episode: task, return, success and metric of each sequence), ``results.json`` (the
paper's protocol per lane and over seeds), ``report.md`` with PNG curves, and ``checkpoints/``
(orbax, atomic, last k kept). A DIR with a checkpoint is resumed; SIGINT/SIGTERM finish the chunk
in flight, write a checkpoint and exit cleanly. Resume is exact: chunk i's key is a pure function
of (seed, i) and the checkpoint holds the whole state.

A what-if from a trained run: ``--branch_from=SRC@CHUNK`` (or ``SRC``: its latest checkpoint)
starts a new DIR from SRC's checkpoint of that chunk, with the config given on the command line
(it may change hyper-parameters, rewards, env options and the budget, not sizes). SRC is only
read; its episode and metric rows up to CHUNK are copied, and ``branch.json`` records SRC, the
chunk and every changed field. With the same seed the branch draws the same chunk keys as SRC's
own continuation: an A/B of the changed fields on common random numbers. Checkpoints fall on
episode ends, after the env's reset, so what an env option sets at reset (actuator parameters,
pedestal heights, randomised scales) takes effect from the branch's second episode; per-step
options (reward readings, noise) and agent fields take effect at once.

Several processes (hosts): with JAX_COORDINATOR_ADDRESS, JAX_NUM_PROCESSES and JAX_PROCESS_ID (or
HEBIJAX_DISTRIBUTED=1 on a cluster JAX detects) every process runs the same command; the lanes are
split over the devices of all of them (`hebijax.sharding`). Every process runs every chunk and
takes part in each checkpoint save and restore; only process 0 writes the files above and shows
progress. DIR must be on a filesystem all processes share. A SIGINT/SIGTERM to any process stops
all of them after the same chunk.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import pathlib
import signal
import sys
import time
import traceback
from collections.abc import Sequence

import jax
import numpy as np

from hebijax import configs, creatures, evaluate, sharding, warp_ffi
from hebijax.checkpoint import Checkpointer, kept_steps
from hebijax.config import (
    ConfigError,
    apply_overrides,
    load_experiment,
    override_flag,
    split_cli,
)
from hebijax.experiment import Experiment, build, sequence_records
from hebijax.sacx import agent
from hebijax.sacx.agent import WallClockPacer

CONTROL_DT_S = 0.025
RECORD_KEYS = ("rewards", "intention", "step_in_episode", "episode", "info")
# Fields a resumed run may change; budget_episodes may also grow (the replay grows with it).
RESUMABLE_CHANGES = {"log", "realtime", "stop_after_met"}
# The stop reason of a run ended by config.stop_after_met (every lane met its thresholds).
MET = "thresholds met"
_MET_CODE = 1000  # its code in the stop vote, beside the signal numbers
DEFAULT_COMPILE_CACHE = pathlib.Path.home() / ".cache" / "hebijax" / "jax"


def compile_cache_dir(environ=os.environ) -> str | None:
    """Where `hebijax.train` keeps JAX's persistent compilation cache: JAX_COMPILATION_CACHE_DIR
    if set (set but empty: no cache), else ~/.cache/hebijax/jax (the test suite's)."""
    path = environ.get("JAX_COMPILATION_CACHE_DIR", str(DEFAULT_COMPILE_CACHE))
    return path or None


def enable_compile_cache() -> str | None:
    """Turn on JAX's persistent compilation cache at `compile_cache_dir()`, so that a rerun or a
    resume of the same config on the same machine loads its compiled chunk instead of compiling
    it again (about a minute on a GPU, 2-3 minutes on a 2-core CPU). Returns the directory."""
    path = compile_cache_dir()
    if path:
        jax.config.update("jax_compilation_cache_dir", path)
    return path


class StopRequested:
    """SIGINT/SIGTERM set a flag; the host loop stops after the chunk in flight. Process 0 also
    sets `met` when config.stop_after_met ends the run (only it holds the episode records)."""

    def __init__(self):
        self.signal: str | None = None
        self.met = False

    def __call__(self, signum, _frame):
        self.signal = signal.Signals(signum).name

    def install(self) -> None:
        signal.signal(signal.SIGINT, self)
        signal.signal(signal.SIGTERM, self)

    def agreed(self, point: str) -> str | None:
        """The stop every process acts on: the signal of the first process that got one, else
        `MET` where a process set `met`, else None.

        One process: its own flags. Several: a collective that every process calls at the same
        `point` (a unique name), so all stop after the same chunk and none waits alone in a
        checkpoint save."""
        if jax.process_count() == 1:
            return self.signal or (MET if self.met else None)
        from jax.experimental import multihost_utils

        barrier(f"stop-vote:{point}")
        code = signal.Signals[self.signal].value if self.signal else _MET_CODE if self.met else 0
        every = np.asarray(multihost_utils.process_allgather(np.int32(code))).reshape(-1)
        got = [int(v) for v in every if v and v != _MET_CODE]
        if got:
            return signal.Signals(got[0]).name
        return MET if _MET_CODE in every else None


def is_primary() -> bool:
    """Process 0 writes files and shows progress; every process computes."""
    return jax.process_index() == 0


# Processes may reach a point minutes apart (one compiles or writes logs longer), but a collective
# waits for the others only briefly (gloo on CPU: 30 s, then "Gloo context initialization failed:
# DEADLINE_EXCEEDED"). So every collective of the host loop is preceded by this barrier of the
# coordination service, which waits as long as BARRIER_TIMEOUT_S.
BARRIER_TIMEOUT_S = 3600


def barrier(name: str) -> None:
    """Wait until every process reaches `name` (unique per run); a no-op on one process."""
    if jax.process_count() == 1:
        return
    import orbax.checkpoint as ocp

    ocp.multihost.get_barrier_sync_fn()(
        key=f"hebijax.train:{name}", timeout_ms=BARRIER_TIMEOUT_S * 1000
    )


def gather_to_host(tree, point: str):
    """Every lane of `tree` on this host (`sharding.to_host`); several processes: after their
    chunks finish and all reach `point`, since the gather is a collective."""
    if jax.process_count() > 1:
        jax.block_until_ready(tree)
        barrier(f"gather:{point}")
    return sharding.to_host(tree)


def process_local_creature(creature):
    """The creature with its MJX model on this process's first device.

    `mjx.put_model` places the model on `jax.devices()[0]`, which on every process is process 0's
    device: a constant that the jitted programs of other processes cannot close over ("Closing
    over jax.Array that spans non-addressable devices"). One process: unchanged."""
    if jax.process_count() == 1:
        return creature
    leaves = [x for x in jax.tree.leaves(creature.mjx_model) if isinstance(x, jax.Array)]
    if all(x.is_fully_addressable for x in leaves):
        return creature
    from mujoco import mjx

    model = mjx.put_model(creature.mj_model, device=jax.local_devices()[0])
    return dataclasses.replace(creature, mjx_model=model)


def prepare_workdir(workdir: pathlib.Path, cfg, write: bool = True) -> int | None:
    """Create DIR and write config.json; refuse a DIR that holds a run of another config (only
    logging may change on resume, and budget_episodes may grow). Returns the budget that
    config.json held before (None for a new DIR). `write=False` (processes other than 0) only
    checks."""
    resolved = json.loads(cfg.to_json_best_effort())
    path = workdir / "config.json"
    previous_budget = None
    if write:
        workdir.mkdir(parents=True, exist_ok=True)
    if path.exists():
        # Fields added to hebijax after the run started count as their defaults.
        defaults = json.loads(configs.base_config().to_json_best_effort())
        old = configs.with_defaults(json.loads(path.read_text()), defaults)
        previous_budget = old["budget_episodes"]
        if cfg.budget_episodes < previous_budget:
            raise ConfigError(
                f"--config.budget_episodes={cfg.budget_episodes}: --workdir={workdir} holds a "
                f"run planned for {previous_budget}; a budget may grow on resume, not shrink"
            )
        may_change = {"budget_episodes", *RESUMABLE_CHANGES}
        diff = {
            k: v
            for k, v in config_changes(old, resolved).items()
            if k.split(".")[0] not in may_change
        }
        if diff:
            hint = " ".join(override_flag(k, v["from"]) for k, v in diff.items())
            raise ConfigError(
                f"--workdir={workdir}: holds a run of a different config (fields "
                f"{sorted(diff)}; {describe_changes(diff)}); resume it with its values ({hint}, "
                "where a default changed since it started) or use another workdir"
            )
    if write:
        path.write_text(json.dumps(resolved, indent=2, sort_keys=True))
    return previous_budget


def _append_jsonl(path: pathlib.Path, rows: list[dict]) -> None:
    with open(path, "a") as f:
        f.writelines(json.dumps(r) + "\n" for r in rows)


def load_episode_rows(workdir: pathlib.Path, num_episodes: int) -> list[dict]:
    """episodes.jsonl rows up to the checkpoint; rows written after it are dropped (replayed)."""
    path = workdir / "episodes.jsonl"
    if not path.exists():
        return []
    rows = [json.loads(line) for line in path.read_text().splitlines() if line]
    rows = [r for r in rows if r["episode"] <= num_episodes]
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    return rows


def episode_rows(new: dict[int, list[evaluate.SequenceRecord]]) -> list[dict]:
    rows = []
    for lane, recs in new.items():
        for ep in sorted({r.episode for r in recs}):
            seqs = sorted((r for r in recs if r.episode == ep), key=lambda r: r.sequence)
            sequences = [
                {
                    "task": r.task,
                    "reward": r.reward,
                    "success": r.success,
                    "metric": r.metric,
                    "max_abs_roll_pitch": r.max_abs_roll_pitch,
                }
                for r in seqs
            ]
            rows.append({"lane": lane, "episode": ep, "sequences": sequences})
    return rows


def chunk_scalars(metrics: dict, new: dict[int, list], num_lanes: int) -> dict[str, float]:
    """Per-lane and per-intention scalars of one chunk (TensorBoard tags); host metrics."""
    learner = jax.device_get(metrics["learner"])
    info = jax.device_get(metrics["info"])
    logged = ("max_winding_temp", "saturation", "nan_actions")
    out = {}
    for lane in range(num_lanes):
        out |= {f"lane{lane}/learner/{k}": float(v[lane]) for k, v in learner.items()}
        out |= {
            f"lane{lane}/env/{k}": float(np.mean(v[lane]))
            for k, v in info.items()
            if k.startswith("reward/") or k in logged
        }
        out |= {f"lane{lane}/return_seq{r.sequence}/{r.task}": r.reward for r in new[lane]}
    return out


def write_results(workdir: pathlib.Path, exp: Experiment, rows: list[dict], cfg, host: dict):
    lanes = [
        evaluate.lane_results(
            evaluate.records_from_rows(rows, lane),
            exp.lane_tasks(lane),
            cfg.eval.window,
            cfg.eval.success_rate,
        )
        for lane in range(exp.num_lanes)
    ]
    meta = {
        "creature": cfg.creature,
        "tasks": list(exp.task_names),
        "lane_tasks": [list(exp.lane_tasks(lane)) for lane in range(exp.num_lanes)],
        "lane_arms": [exp.lane_arm(lane) for lane in range(exp.num_lanes)],
        "family": cfg.family,
        "episodes": host["episodes"],
        "wall_time_s": host["wall_s"],
        "device": str(jax.devices()[0]),
        "jax": jax.__version__,
        "physics_impl": exp.creature.physics_impl,  # the one the run was built on
        # hebijax.warp_ffi's fast FFI entry (HEBIJAX_WARP_FAST_KEY): same physics, host speed only
        "warp_fast_key": warp_ffi.installed(),
    }
    return evaluate.write_results(workdir / "results.json", lanes, meta)


def physics_impl(cfg) -> str:
    """The MJX implementation a run of `cfg` steps here: "jax" or "warp" ("auto" resolved by
    `creatures.resolve_physics_impl`; a config from before the field ran "jax")."""
    return creatures.resolve_physics_impl(
        cfg.get("physics_impl", "jax"), cfg.get("terrain", "flat")
    )


def met_stop_episode(results: dict | None, stop_after_met: int) -> int | None:
    """The episode count at which config.stop_after_met ends a run whose results.json is
    `results`: stop_after_met episodes after the one by which every lane had met all its tasks'
    thresholds. None when it is off (-1), before any results, or while a lane has not."""
    if stop_after_met < 0 or not results:
        return None
    met = [lane["all_tasks_episodes"] for lane in results["lanes"]]
    if not met or any(e is None for e in met):
        return None
    return max(met) + stop_after_met


def _progress(total: int, initial: int, enabled: bool = True):
    from tqdm import tqdm

    return tqdm(
        total=total,
        initial=initial,
        unit="ep",
        dynamic_ncols=True,
        mininterval=2.0,
        disable=not enabled,
    )


def _postfix(host: dict, results: dict, exp: Experiment) -> dict:
    agg = results["aggregate"]["tasks"]
    rets = {t: v["final_metric"] for t, v in agg.items()}
    robot_h = host["episodes"] * exp.env_config.episode_steps * CONTROL_DT_S / 3600
    return {"robot_h": f"{robot_h:.2f}"} | {
        t[:12]: ("—" if v is None else f"{v:.3f}") for t, v in rets.items()
    }


def saved_host(host: dict, cfg, exp: Experiment) -> dict:
    """The host item a checkpoint keeps: the counters, the budget its shapes are for, and the
    physics implementation its state is of (a Warp state does not restore into a JAX one)."""
    impl = exp.creature.physics_impl
    return host | {"budget_episodes": cfg.budget_episodes, "physics_impl": impl}


def _check_physics_impl(saved: str | None, cfg) -> None:
    """ConfigError when checkpoint physics `saved` (None: before it was kept) is not what the
    config resolves to here, e.g. an "auto" run from a GPU resumed on a CPU."""
    here = physics_impl(cfg)
    if saved is not None and saved != here:
        raise ConfigError(
            f"config.physics_impl={cfg.get('physics_impl', 'jax')!r} steps {here!r} physics "
            f"here, but the checkpoint holds {saved!r} physics state (the two do not restore "
            f"into each other): resume on a machine where it resolves to {saved!r} ('auto' is "
            "'warp' on an NVIDIA GPU with warp-lang installed, 'jax' elsewhere)"
        )


def restore_run_state(
    ckpt, exp: Experiment, cfg, previous_budget, primary: bool, step: int | None = None
):
    """(state, host) of checkpoint `step` (default: the latest). A checkpoint of a smaller
    budget (its host item says which; older ones: the budget config.json held) is restored in
    that budget's shapes and its replay grown to this budget's (`Experiment.grow_replay`)."""
    saved_host_item = ckpt.restore_host(step)
    _check_physics_impl(saved_host_item.get("physics_impl"), cfg)
    saved = saved_host_item.get("budget_episodes", previous_budget or cfg.budget_episodes)
    source = exp if saved == cfg.budget_episodes else exp.with_budget(saved)
    grows = source.replay_segments() != exp.replay_segments()
    if grows and jax.process_count() > 1:
        raise ConfigError(
            f"--config.budget_episodes={cfg.budget_episodes}: growing a run planned for {saved} "
            "episodes is supported on one process only; resume it there, or keep its budget"
        )
    abstract = jax.eval_shape(source.init_state)
    if jax.process_count() > 1:  # lanes of other processes: restore into the shards
        abstract = sharding.abstract_sharded(abstract, exp.mesh)
        barrier("restore")  # orbax's own syncs are collectives too
    state, host = ckpt.restore(abstract, step, fill=source.init_state)
    host = {k: v for k, v in host.items() if k not in ("budget_episodes", "physics_impl")}
    if grows:
        state = exp.grow_replay(state)
    state = exp.place(state)
    if primary:
        if saved != cfg.budget_episodes:
            print(
                f"hebijax.train: budget {saved} -> {cfg.budget_episodes} episodes; replay "
                f"{source.replay_segments()} -> {exp.replay_segments()} segments per lane",
                file=sys.stderr,
            )
    return state, host


BRANCH_RECORD = "branch.json"


def parse_branch(value: str) -> tuple[pathlib.Path, int | None]:
    """--branch_from value "DIR" or "DIR@CHUNK" -> (DIR, CHUNK; None = its latest checkpoint)."""
    directory, at, chunk = value.rpartition("@")
    if not at:
        return pathlib.Path(value), None
    if not (chunk.isdigit() and directory):
        raise ConfigError(f"--branch_from={value}: expected DIR or DIR@CHUNK (CHUNK an integer)")
    return pathlib.Path(directory), int(chunk)


def config_changes(old: dict, new: dict) -> dict[str, dict]:
    """{dotted field: {"from": old value, "to": new value}} for every field that differs."""
    a, b = configs.flat(old), configs.flat(new)
    return {
        k: {"from": a.get(k), "to": b.get(k)}
        for k in sorted(set(a) | set(b))
        if a.get(k) != b.get(k)
    }


def describe_changes(changes: dict[str, dict]) -> str:
    """'field: old -> new, ...' of `config_changes` output."""
    return ", ".join(f"{k}: {v['from']!r} -> {v['to']!r}" for k, v in changes.items())


def _rows_up_to(path: pathlib.Path, field: str, limit: int) -> list[dict]:
    if not path.exists():
        return []
    rows = [json.loads(line) for line in path.read_text().splitlines() if line]
    return [r for r in rows if r[field] <= limit]


def branch_run_state(branch_from: str, exp: Experiment, cfg, workdir: pathlib.Path):
    """(state, host, record) of another run's checkpoint, the start of a new run in `workdir`
    whose config may differ in anything that keeps the state's shapes (hyper-parameters,
    rewards, env options, seed, a larger budget; the per-lane agent settings of this config
    replace the source's, `agent.with_lane_settings`). Reads only; `write_branch_files` then copies
    the source's episode and metric rows up to the checkpoint (the branch's results and curves
    continue the source's) and writes the record (source, chunk, every changed config field)
    as `branch.json`."""
    source, chunk = parse_branch(branch_from)
    if jax.process_count() > 1:
        raise ConfigError(f"--branch_from={branch_from}: branch on one process, then resume")
    if not (source / "config.json").exists():
        raise ConfigError(f"--branch_from={branch_from}: {source} holds no run (no config.json)")
    defaults = json.loads(configs.base_config().to_json_best_effort())
    source_cfg = configs.with_defaults(json.loads((source / "config.json").read_text()), defaults)
    src = Checkpointer(source / "checkpoints", keep=1, read_only=True)
    try:
        steps = src.all_steps()
        chunk = steps[-1] if chunk is None and steps else chunk
        if chunk not in steps:
            raise ConfigError(
                f"--branch_from={branch_from}: no checkpoint at chunk {chunk}; kept: {steps} "
                "(config.log.keep_period_chunks keeps past ones)"
            )
        try:
            state, host = restore_run_state(
                src, exp, cfg, source_cfg["budget_episodes"], True, chunk
            )
        except Exception as err:  # shapes or tree of another config: say so, keep the cause
            raise ConfigError(
                f"--branch_from={branch_from}: its state does not fit this config "
                f"({str(err).splitlines()[0][:200]}); a branch may change hyper-parameters, "
                "rewards and env options, not sizes (lanes, networks, tasks, creature)"
            ) from err
    finally:
        src.close()
    # the per-lane settings are state leaves: take this config's, not the source's
    state = exp.place(agent.with_lane_settings(state, exp.kl_init()))
    if host["chunk"] >= math.ceil(cfg.budget_episodes / cfg.chunk_episodes):
        raise ConfigError(
            f"--config.budget_episodes={cfg.budget_episodes}: the branch starts after "
            f"{host['episodes']} episodes; give it a larger budget"
        )
    record = {
        "from": str(source.resolve()),
        "chunk": host["chunk"],
        "episodes": host["episodes"],
        "changed": config_changes(source_cfg, json.loads(cfg.to_json_best_effort())),
    }
    changed = describe_changes(record["changed"])
    print(
        f"hebijax.train: branching {source} at chunk {host['chunk']} ({host['episodes']} "
        f"episodes) into {workdir}; changed: {changed or 'nothing'}",
        file=sys.stderr,
    )
    return state, host, record


def write_branch_files(workdir: pathlib.Path, record: dict) -> None:
    """branch.json, and the source's episode and metric rows up to the branch point."""
    source = pathlib.Path(record["from"])
    copied = (
        ("episodes.jsonl", "episode", record["episodes"]),
        ("metrics.jsonl", "chunk", record["chunk"]),
    )
    for name, field, limit in copied:
        rows = _rows_up_to(source / name, field, limit)
        (workdir / name).write_text("".join(json.dumps(r) + "\n" for r in rows))
    (workdir / BRANCH_RECORD).write_text(json.dumps(record, indent=2))


def check_branch_record(workdir: pathlib.Path, branch_from: str | None) -> None:
    """A resumed workdir given --branch_from must be that branch (its branch.json), so that
    a typo does not silently resume another run."""
    if branch_from is None:
        return
    source, chunk = parse_branch(branch_from)
    path = workdir / BRANCH_RECORD
    record = json.loads(path.read_text()) if path.exists() else None
    if record is None or record["from"] != str(source.resolve()):
        was = "not a branch" if record is None else f"branched from {record['from']}"
        raise ConfigError(
            f"--branch_from={branch_from}: --workdir={workdir} already holds a run ({was}); "
            "drop --branch_from to resume it, or use another workdir"
        )
    if chunk is not None and chunk != record["chunk"]:
        raise ConfigError(
            f"--branch_from={branch_from}: --workdir={workdir} was branched at chunk "
            f"{record['chunk']}; drop --branch_from to resume it, or use another workdir"
        )


def run(cfg, built: dict, workdir: pathlib.Path, branch_from: str | None = None) -> int:
    """The host loop: chunks, logs, results, checkpoints, clean stop. Returns the exit code.
    `branch_from` ("DIR" or "DIR@CHUNK") starts a new workdir from another run's checkpoint
    (`branch_run_state`).

    On several processes every one runs this loop in lock step (the chunk, the gathers of its
    records, the stop vote and the checkpoint saves are collectives); only process 0 writes."""
    primary = is_primary()
    impl = physics_impl(cfg)
    if jax.process_count() > 1 and impl != "jax":
        raise ConfigError(
            f"config.physics_impl={cfg.physics_impl!r} runs in one process only (not built for "
            f"{jax.process_count()}); use 'jax' or 'auto'"
        )
    exp = build(cfg, built | {"creature": process_local_creature(built["creature"])})
    previous_budget = prepare_workdir(workdir, cfg, write=False)  # every process alike
    if primary and cfg.get("physics_impl") == "auto":
        print(f"hebijax.train: physics_impl 'auto' -> {impl!r}", file=sys.stderr)
    # Warp's kernels are FFI calls registered at run time: not trusted to a cached program.
    cache = enable_compile_cache() if impl == "jax" else None
    if cache and primary:
        print(
            f"hebijax.train: compile cache {cache} (off: JAX_COMPILATION_CACHE_DIR=)",
            file=sys.stderr,
        )
    # a branch is read (and refused) before anything is written to the new workdir
    branch = None
    if branch_from is not None and not kept_steps(workdir / "checkpoints"):
        branch = branch_run_state(branch_from, exp, cfg, workdir)
    barrier("checked-workdir")  # ... before process 0 (re)writes config.json
    if primary:
        prepare_workdir(workdir, cfg)
    ckpt = Checkpointer(
        workdir / "checkpoints",
        cfg.log.keep_checkpoints,
        cfg.log.keep_period_chunks,
        compression=cfg.log.checkpoint_compression,
    )
    if ckpt.latest_step() is not None:
        check_branch_record(workdir, branch_from)
        if primary:
            print(
                f"hebijax.train: resuming {workdir} at chunk {ckpt.latest_step()}", file=sys.stderr
            )
        state, host = restore_run_state(ckpt, exp, cfg, previous_budget, primary)
    elif branch is not None:
        state, host, record = branch
        write_branch_files(workdir, record)
        ckpt.save(host["chunk"], state, saved_host(host, cfg, exp))
    else:
        state, host = exp.init_state(), {"chunk": 0, "episodes": 0, "wall_s": 0.0}
    rows = load_episode_rows(workdir, host["episodes"]) if primary else []
    after_met = cfg.get("stop_after_met", -1)
    # a resumed run's results so far, for stop_after_met's check before its first chunk
    met_check = primary and rows and after_met >= 0
    results = write_results(workdir, exp, rows, cfg, host) if met_check else None
    tb = None
    if cfg.log.tensorboard and primary:
        from tensorboardX import SummaryWriter

        tb = SummaryWriter(str(workdir / "tb"))
    total_chunks = math.ceil(cfg.budget_episodes / cfg.chunk_episodes)
    stop, pacer = StopRequested(), WallClockPacer(CONTROL_DT_S, enabled=cfg.realtime)
    stop.install()
    bar = _progress(total_chunks * cfg.chunk_episodes, host["episodes"], enabled=primary)
    saved_at, saved_time = ckpt.latest_step(), time.time()
    stopped = None
    end = None
    while host["chunk"] < total_chunks:
        end = met_stop_episode(results, after_met)
        stop.met = end is not None and host["episodes"] >= end
        stopped = stop.agreed(f"before-chunk{host['chunk']}")
        if stopped is not None:
            break
        start = time.time()
        state, metrics = exp.train_chunk(state, exp.chunk_key(host["chunk"]))
        # every lane of every process, on every process
        fetched = gather_to_host({k: metrics[k] for k in (*RECORD_KEYS, "learner")}, host["chunk"])
        host = host | {
            "chunk": host["chunk"] + 1,
            "episodes": host["episodes"] + cfg.chunk_episodes,
            "wall_s": host["wall_s"] + time.time() - start,
        }
        start = time.time()
        if primary:
            results = _log_chunk(workdir, exp, cfg, fetched, rows, host, tb)
        host = _add_seconds(host, "host_log_s", start)
        stopped = stop.agreed(f"after-chunk{host['chunk']}")
        last = host["chunk"] == total_chunks
        if last or stopped or checkpoint_due(host["chunk"], cfg.log, time.time() - saved_time):
            start = time.time()
            ckpt.save(host["chunk"], state, saved_host(host, cfg, exp))
            host = _add_seconds(host, "host_ckpt_s", start)
            saved_at, saved_time = host["chunk"], time.time()
        if primary:
            bar.update(cfg.chunk_episodes)
            bar.set_postfix(_postfix(host, results, exp))
        pacer.wait(exp.chunk_steps)
    bar.close()
    if stopped is not None and saved_at != host["chunk"]:
        ckpt.save(host["chunk"], state, saved_host(host, cfg, exp))
    ckpt.close()
    if tb is not None:
        tb.close()
    if not primary:
        return 0
    return _finish(workdir, stopped, host, None if end is None else end - after_met)


def checkpoint_due(chunk: int, log, since_save_s: float, processes: int | None = None) -> bool:
    """Whether chunk `chunk` (1-based, just run; not the run's last, no stop) is saved: every
    `log.checkpoint_every_chunks`-th chunk, and of those, with `log.checkpoint_min_interval_s`
    > 0, only one `since_save_s` seconds or more after the last save, unless it is a multiple
    of `log.keep_period_chunks` (kept for the probes). Several processes save on every such
    chunk: each process's clock would decide differently, and the save is a collective."""
    if chunk % log.checkpoint_every_chunks:
        return False
    interval = log.get("checkpoint_min_interval_s", 0.0)
    kept = log.keep_period_chunks > 0 and chunk % log.keep_period_chunks == 0
    processes = jax.process_count() if processes is None else processes
    return interval <= 0 or kept or processes > 1 or since_save_s >= interval


def _add_seconds(host: dict, name: str, start: float) -> dict:
    """`host` with the seconds since `start` added to its cumulative counter `name` (the host
    loop's own time between chunks: logging, checkpoints). Kept across resumes, less the last
    save's own time, which its checkpoint cannot hold."""
    return host | {name: host.get(name, 0.0) + time.time() - start}


def _log_chunk(workdir: pathlib.Path, exp: Experiment, cfg, fetched, rows, host, tb) -> dict:
    """Process 0: one chunk's episodes, results, metrics and TensorBoard scalars; `rows` grows."""
    new = {
        lane: sequence_records(
            fetched, lane, exp.lane_tasks(lane), exp.env_config.sequence_steps, cfg.creature
        )
        for lane in range(exp.num_lanes)
    }
    new_rows = episode_rows(new)
    rows += new_rows
    _append_jsonl(workdir / "episodes.jsonl", new_rows)
    results = write_results(workdir, exp, rows, cfg, host)
    env_steps = host["episodes"] * exp.env_config.episode_steps
    pace = {
        "chunk": host["chunk"],
        "episodes": host["episodes"],
        "env_steps": env_steps,
        "robot_hours": env_steps * CONTROL_DT_S / 3600,
        "learner_steps": float(np.mean(fetched["learner"]["learner_steps"])),
        "wall_s": host["wall_s"],
        # the host loop's time between chunks, up to the previous chunk's checkpoint
        "host_log_s": host.get("host_log_s", 0.0),
        "host_ckpt_s": host.get("host_ckpt_s", 0.0),
    }
    scalars = chunk_scalars(fetched, new, exp.num_lanes)
    _append_jsonl(workdir / "metrics.jsonl", [pace | scalars])
    if tb is not None:
        for k, v in (pace | scalars).items():
            tb.add_scalar(k, v, env_steps)
        tb.flush()
    return results


def _finish(
    workdir: pathlib.Path, stopped_by: str | None, host: dict, met: int | None = None
) -> int:
    """The run's closing lines (and report, unless a signal stopped it); `met`: the episode by
    which every lane had met its thresholds, for a run that stop_after_met ended."""
    from hebijax import report

    if stopped_by == MET:
        print(
            f"hebijax.train: every lane met its tasks' thresholds by episode {met}; the run "
            f"ends at {host['episodes']} episodes (config.stop_after_met); "
            "--config.stop_after_met=-1 on the same command runs it on to the budget",
            file=sys.stderr,
        )
    elif stopped_by is not None:
        print(
            f"hebijax.train: {stopped_by}: checkpoint written at chunk {host['chunk']} "
            f"({host['episodes']} episodes); rerun the same command to resume",
            file=sys.stderr,
        )
        return 0
    if (workdir / "results.json").exists():
        try:
            report.make_report([workdir], workdir / "report.md")
        except Exception:  # the run is complete and saved; the report is derived from it
            traceback.print_exc()
            print(
                "hebijax.train: the run is complete, but its report failed (traceback above); "
                f"remake it with: python -m hebijax.report {workdir} --out {workdir}/report.md",
                file=sys.stderr,
            )
    print(
        f"hebijax.train: done, {host['episodes']} episodes in {host['wall_s']:.0f} s of chunks "
        f"(and between them {host.get('host_log_s', 0.0):.0f} s of logging, "
        f"{host.get('host_ckpt_s', 0.0):.0f} s of checkpoints)"
    )
    for name in (
        "results.json",
        "report.md",
        "metrics.jsonl",
        "episodes.jsonl",
        "tb",
        "checkpoints",
    ):
        print(f"  {workdir / name}")
    return 0


def parse_and_validate(argv: Sequence[str]):
    """argv -> (config, built pieces, workdir); every user error is a one-line ConfigError."""
    spec, overrides, flags = split_cli(argv)
    if spec is None:
        raise ConfigError("--config=experiments/<file>.py[:<args>] is required")
    workdir = flags.pop("workdir", None)
    if not workdir:
        raise ConfigError("--workdir=DIR is required")
    branch_from = flags.pop("branch_from", None)
    if branch_from is not None:
        parse_branch(branch_from)
    if flags:
        raise ConfigError(
            f"unknown flags {sorted(flags)}; allowed: --config, --config.<field>, --workdir, "
            "--branch_from"
        )
    cfg = load_experiment(spec)
    apply_overrides(cfg, overrides)
    built = configs.validate(cfg)
    return cfg, built, pathlib.Path(workdir), branch_from


def cli(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    try:
        # First, before any other JAX call; opt-in via the environment (hebijax.sharding).
        sharding.maybe_initialize_distributed()
    except ValueError as err:
        print(f"hebijax.train: error: {err}", file=sys.stderr)
        return 2
    try:
        cfg, built, workdir, branch_from = parse_and_validate(argv)
        return run(cfg, built, workdir, branch_from)
    except ConfigError as err:
        print(f"hebijax.train: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(cli())
