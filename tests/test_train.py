"""The experiment system end to end on CPU: configs, train, exact resume, signals, errors."""

import json
import os
import pathlib
import re
import signal
import subprocess
import sys
import textwrap
import threading
import time

import jax
import numpy as np
import orbax.checkpoint as ocp
import pytest

from hebijax import configs, train
from hebijax.checkpoint import Checkpointer, leaf_keys
from hebijax.config import load_experiment

EXPERIMENTS = pathlib.Path(__file__).resolve().parents[1] / "experiments"
TINY = f"--config={EXPERIMENTS / 'tiny.py'}"

CONFIG_ARGS = [
    "single_task.py:daisy4,walk_forward",
    "single_task.py:daisy3,stand_upright",
    "multi_task.py:daisy6",
    "reach_target.py:daisy4,sac_q",
    "reach_target.py:florence,baseline",
    "rough_terrain.py:daisy4,4",
    "skates.py:florence_skates,multi",
    "real_robot.py",
    "quickstart.py",
    "tiny.py:dog,stand_upright+walk_forward,sac_u",
    "single_task.py:daisy4,stand_upright+lift_foot_1+turn_left+walk_forward",
]


@pytest.mark.parametrize("spec", CONFIG_ARGS)
def test_every_experiment_config_loads_and_validates(spec):
    cfg = load_experiment(str(EXPERIMENTS / spec))
    built = configs.validate(cfg)
    assert built["tasks"] == configs.task_names(cfg)
    assert built["agent"].total_env_steps == cfg.budget_episodes * built["env"].episode_steps
    json.loads(cfg.to_json_best_effort())


def test_paper_budgets_are_three_times_the_paper():
    # Table 1: Daisy4 WalkForward 160 episodes -> 480; Dog StandUpright 30 -> 90; "<20" -> 60.
    assert (
        load_experiment(str(EXPERIMENTS / "single_task.py:daisy4,walk_forward")).budget_episodes
        == 480
    )
    assert (
        load_experiment(str(EXPERIMENTS / "single_task.py:dog,stand_upright")).budget_episodes == 90
    )
    assert (
        load_experiment(str(EXPERIMENTS / "single_task.py:daisy6,stand_upright")).budget_episodes
        == 60
    )
    # Several cells side by side: every lane runs to the largest budget (walk_forward's 480).
    grid = load_experiment(str(EXPERIMENTS / "single_task.py:daisy4,stand_upright+walk_forward"))
    assert (
        grid.budget_episodes == 480
        and grid.task_per_lane
        and grid.tasks == ("stand_upright,walk_forward")
    )


MALFORMED = [
    (["--config.sede=1"], "config.sede"),
    (["--config.agent.lrr=1"], "config.agent.lrr"),
    (["--config.num_seeds=two"], "config.num_seeds"),
    (["--config.num_seeds=0"], "config.num_seeds"),
    (["--config.budget_episodes=-5"], "config.budget_episodes"),
    (["--config.chunk_episodes=0"], "config.chunk_episodes"),
    (["--config.creature=daisy5"], "config.creature"),
    (["--config.tasks=walk_sideways"], "config.tasks"),
    (["--config.tasks=lift_foot_5"], "config.tasks"),
    (["--config.terrain=lava"], "config.terrain"),
    (["--config.agent.batch_size=-1"], "config.agent.batch_size"),
    (["--config.agent.learning_rate=0"], "config.agent.learning_rate"),
    (["--config.agent.discount=1.5"], "config.agent.discount"),
    (["--config.agent.scheduler=sac_z"], "config.agent.scheduler"),
    (["--config.agent.segment_length=7"], "segment_length"),
    (["--config.env.episode_steps=25"], "config.env.episode_steps"),
    (["--config.env.h_max=-0.1"], "config.env.h_max"),
    (["--config.env.stand_foot=lowest"], "config.env.stand_foot"),
    (["--config.env.max_speed_scale=0"], "config.env.max_speed_scale"),
    (["--config.log.keep_checkpoints=0"], "config.log.keep_checkpoints"),
    (["--config.log.keep_period_chunks=-1"], "config.log.keep_period_chunks"),
    (["--config.log.checkpoint_compression=lz4"], "config.log.checkpoint_compression"),
    (["--config.eval.success_rate=2"], "config.eval.success_rate"),
    (["--config.h_lift=0"], "config.h_lift"),
    (["--config.tasks=stand_upright,walk_forward"], "config.agent.scheduler"),
    (["--config.task_per_lane=True", "--config.agent.scheduler=sac_u"], "config.agent.scheduler"),
    (["--config.task_per_lane=True", "--config.agent.fixed_task=1"], "config.agent.fixed_task"),
]


@pytest.mark.parametrize("extra,field", MALFORMED)
def test_malformed_config_is_one_line_naming_the_field(extra, field, tmp_path, capsys):
    code = train.cli([TINY, *extra, f"--workdir={tmp_path / 'w'}"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1, err
    assert field in err[0] and "Traceback" not in err[0]


def test_daisy3_has_no_lift_foot_1(tmp_path, capsys):
    code = train.cli(
        [f"--config={EXPERIMENTS / 'tiny.py'}:daisy3,lift_foot_1", f"--workdir={tmp_path}"]
    )
    assert code == 2 and "lift_foot_1" in capsys.readouterr().err


def test_a_failing_final_report_does_not_fail_a_finished_run(tmp_path, monkeypatch, capsys):
    from hebijax import report

    def broken(*_):
        raise KeyError("FAILURE_MODES")

    monkeypatch.setattr(report, "make_report", broken)
    (tmp_path / "results.json").write_text("{}")
    assert train._finish(tmp_path, None, {"episodes": 3, "wall_s": 9.0}) == 0
    out, err = capsys.readouterr()
    assert "done, 3 episodes" in out and "KeyError: 'FAILURE_MODES'" in err
    assert f"python -m hebijax.report {tmp_path} --out {tmp_path}/report.md" in err


def test_compile_cache_dir_follows_jax_variable_else_the_shared_default():
    assert train.compile_cache_dir({}) == str(train.DEFAULT_COMPILE_CACHE)
    assert train.compile_cache_dir({"JAX_COMPILATION_CACHE_DIR": "/tmp/c"}) == "/tmp/c"
    assert train.compile_cache_dir({"JAX_COMPILATION_CACHE_DIR": ""}) is None  # off


def test_missing_workdir_and_unknown_flag(capsys):
    assert train.cli([TINY]) == 2
    assert train.cli([TINY, "--workdir=/tmp/x", "--verbose=1"]) == 2
    err = capsys.readouterr().err
    assert "--workdir=DIR is required" in err and "unknown flags ['verbose']" in err


def raw(x):
    if jax.numpy.issubdtype(x.dtype, jax.dtypes.prng_key):
        return np.asarray(jax.random.key_data(x))
    return np.asarray(x)


def final_state(workdir: pathlib.Path, cfg_args):
    cfg, built, *_ = train.parse_and_validate([TINY, *cfg_args, f"--workdir={workdir}"])
    from hebijax.experiment import build

    exp = build(cfg, built)
    ckpt = Checkpointer(workdir / "checkpoints", 3)
    state, host = ckpt.restore(jax.eval_shape(exp.init_state))
    ckpt.close()
    return state, host


# The tests that read the straight run share one xdist worker (`--dist loadgroup`, the
# Makefile), so the module fixture trains it once per session, not once per worker.
STRAIGHT = pytest.mark.xdist_group("straight_run")


@pytest.fixture(scope="module")
def straight_run(tmp_path_factory):
    """4 chunks of the tiny config in one go: the reference for exact resume. Trained here, in
    this worker, rather than reusing conftest's shared tiny run (the same command): with that
    one, the resume tests took 177-181 s instead of 62-71 s in a warm full CI run (2026-12-17,
    cause not found)."""
    workdir = tmp_path_factory.mktemp("straight")
    assert train.cli([TINY, f"--workdir={workdir}"]) == 0
    return workdir


@STRAIGHT
def test_tiny_run_writes_every_artifact(straight_run):
    for name in ("config.json", "metrics.jsonl", "episodes.jsonl", "results.json", "report.md"):
        assert (straight_run / name).exists(), name
    metrics = [json.loads(x) for x in (straight_run / "metrics.jsonl").read_text().splitlines()]
    assert [m["episodes"] for m in metrics] == [1, 2, 3, 4]
    # Pace numbers: 20-step tiny episodes at 25 ms -> 4 episodes = 80 steps = 2 s of robot time.
    assert metrics[-1]["env_steps"] == 80
    assert metrics[-1]["robot_hours"] == pytest.approx(2.0 / 3600)
    assert "lane1/learner/critic_loss" in metrics[-1]
    # the host loop's own time, cumulative: nothing before chunk 1's row, a save after each chunk
    log_s, ckpt_s = ([m[k] for m in metrics] for k in ("host_log_s", "host_ckpt_s"))
    assert log_s[0] == ckpt_s[0] == 0.0
    assert all(np.diff(log_s) >= 0) and log_s[-1] > 0
    assert all(np.diff(ckpt_s) > 0)
    results = json.loads((straight_run / "results.json").read_text())
    assert len(results["lanes"]) == 2 and results["aggregate"]["num_episodes"] == 4
    assert results["meta"]["physics_impl"] == "jax"  # the default "auto", resolved on a CPU
    assert results["meta"]["warp_fast_key"] is False  # JAX physics here: Warp's handler untouched
    assert list(straight_run.glob("tb/events.out.tfevents.*"))


@STRAIGHT
def test_checkpoints_keep_the_physics_they_hold_and_refuse_another(straight_run):
    ckpt = Checkpointer(straight_run / "checkpoints", 3, read_only=True)
    assert ckpt.restore_host(4)["physics_impl"] == "jax"  # "auto" resolved on this CPU
    ckpt.close()
    cfg = load_experiment(TINY.removeprefix("--config="))
    assert cfg.physics_impl == "auto"
    train._check_physics_impl("jax", cfg)
    train._check_physics_impl(None, cfg)  # a checkpoint from before it was kept
    # a checkpoint of Warp physics (an "auto" run from a GPU) resumed here is refused, said why
    with pytest.raises(
        train.ConfigError,
        match=r"config\.physics_impl='auto' steps 'jax' physics here, but the checkpoint holds "
        r"'warp' physics state .* resume on a machine where it resolves to 'warp'",
    ):
        train._check_physics_impl("warp", cfg)


def assert_same_run(reference: pathlib.Path, workdir: pathlib.Path) -> None:
    """Both workdirs ended at chunk 4 with bitwise equal states and episode records."""
    a, host_a = final_state(reference, [])
    b, host_b = final_state(workdir, [])
    assert host_a["chunk"] == host_b["chunk"] == 4
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b), strict=True):
        np.testing.assert_array_equal(raw(x), raw(y))
    assert (reference / "episodes.jsonl").read_text() == (workdir / "episodes.jsonl").read_text()


@STRAIGHT
def test_resume_after_sigint_equals_straight_run(straight_run, tmp_path):
    """Train, interrupt with SIGINT after the first checkpoint, resume: bitwise the same run."""
    workdir = tmp_path / "resumed"

    def interrupt_after_first_checkpoint():
        deadline = time.time() + 600
        while time.time() < deadline and not (workdir / "checkpoints" / "1").exists():
            time.sleep(0.05)
        os.kill(os.getpid(), signal.SIGINT)

    previous = signal.getsignal(signal.SIGINT)
    watcher = threading.Thread(target=interrupt_after_first_checkpoint, daemon=True)
    watcher.start()
    try:
        assert train.cli([TINY, f"--workdir={workdir}"]) == 0
    finally:
        signal.signal(signal.SIGINT, previous)
    watcher.join()
    _, host = final_state(workdir, [])
    assert 1 <= host["chunk"] < 4  # stopped early, with a checkpoint
    assert train.cli([TINY, f"--workdir={workdir}"]) == 0  # resumes to the budget
    assert_same_run(straight_run, workdir)


@STRAIGHT
def test_a_checkpoint_interval_saves_less_and_changes_nothing_else(straight_run, tmp_path):
    """With an interval longer than the run only the last chunk is saved, and the run is
    bitwise the straight run (saves are host work; the learning never sees them)."""
    workdir = tmp_path / "sparse"
    arg = "--config.log.checkpoint_min_interval_s=1e6"
    assert train.cli([TINY, arg, f"--workdir={workdir}"]) == 0
    assert sorted(int(p.name) for p in (workdir / "checkpoints").iterdir() if p.name.isdigit()) == [
        4
    ]
    metrics = [json.loads(x) for x in (workdir / "metrics.jsonl").read_text().splitlines()]
    assert [m["host_ckpt_s"] for m in metrics][:3] == [0.0, 0.0, 0.0]  # no save before chunk 4
    assert_same_run(straight_run, workdir)


def test_checkpoint_due_by_hand():
    import ml_collections

    def log(every=1, interval=0.0, keep=0):
        return ml_collections.ConfigDict(
            {
                "checkpoint_every_chunks": every,
                "checkpoint_min_interval_s": interval,
                "keep_period_chunks": keep,
            }
        )

    due = train.checkpoint_due
    assert due(3, log(), 0.0, 1)  # the default: every chunk
    assert not due(3, log(every=2), 1e9, 1) and due(4, log(every=2), 0.0, 1)
    assert not due(4, log(interval=60.0), 59.9, 1) and due(4, log(interval=60.0), 60.0, 1)
    assert not due(3, log(every=2, interval=1.0), 5.0, 1)  # every_chunks still rules
    assert due(6, log(interval=60.0, keep=3), 1.0, 1)  # a kept multiple saves regardless
    assert not due(5, log(interval=60.0, keep=3), 1.0, 1)
    assert due(5, log(interval=60.0), 1.0, 2)  # several processes: every chunk


@pytest.mark.parametrize("bad", [-1.0, float("nan")])  # a string: ml_collections refuses it
def test_a_bad_checkpoint_interval_is_refused_by_name(bad):
    cfg = configs.base_config()
    assert cfg.log.checkpoint_min_interval_s == 0.0  # off: every checkpoint_every_chunks-th
    cfg.log.unlock()
    cfg.log.checkpoint_min_interval_s = bad
    with pytest.raises(configs.ConfigError, match=r"config.log.checkpoint_min_interval_s=.*>= 0"):
        configs.validate(cfg)


@STRAIGHT
def test_budget_grown_on_resume_equals_straight_run(straight_run, tmp_path, capsys):
    """Run 2 of the 4 episodes as a budget-2 run, then resume it with budget 4: its replay grows
    (replay.grow) and the run ends bitwise where a run planned for 4 from the start ends."""
    workdir = tmp_path / "grown"
    assert train.cli([TINY, "--config.budget_episodes=2", f"--workdir={workdir}"]) == 0
    assert train.cli([TINY, f"--workdir={workdir}"]) == 0
    err = capsys.readouterr().err
    assert "budget 2 -> 4 episodes; replay 8 -> 16 segments per lane" in err
    assert f"compile cache {os.environ['JAX_COMPILATION_CACHE_DIR']}" in err  # conftest's
    assert_same_run(straight_run, workdir)
    # the host counters carry across the resume (less the last save's own time, which its
    # checkpoint cannot hold) and grow on: not back to 0
    metrics = [json.loads(x) for x in (workdir / "metrics.jsonl").read_text().splitlines()]
    ckpt_s = [m["host_ckpt_s"] for m in metrics]
    assert ckpt_s[3] > ckpt_s[2] >= ckpt_s[1] > 0
    # a budget may not shrink
    assert train.cli([TINY, "--config.budget_episodes=3", f"--workdir={workdir}"]) == 2
    assert "a budget may grow on resume, not shrink" in capsys.readouterr().err


def _results(*met):
    """A results.json of lanes whose all-task thresholds were met at `met` (None: not yet)."""
    return {"lanes": [{"all_tasks_episodes": e} for e in met]}


def test_met_stop_episode_counts_from_the_last_lane_to_meet():
    assert train.met_stop_episode(_results(12, 10, 15), 2) == 17  # max(12, 10, 15) + 2
    assert train.met_stop_episode(_results(12, 10, 15), 0) == 15
    assert train.met_stop_episode(_results(12, None, 15), 2) is None  # a lane has not met
    assert train.met_stop_episode(_results(12, 10, 15), -1) is None  # off
    assert train.met_stop_episode(None, 2) is None  # no results yet
    assert train.met_stop_episode(_results(), 0) is None


def test_stop_after_met_is_validated():
    cfg = configs.base_config()
    assert cfg.stop_after_met == -1  # off: runs go to their budget
    cfg.stop_after_met = -2
    with pytest.raises(
        configs.ConfigError, match=r"config\.stop_after_met=-2: must be an integer >= -1"
    ):
        configs.validate(cfg)


@STRAIGHT
def test_a_run_ended_by_stop_after_met_resumes_on_to_the_straight_run(
    straight_run, tmp_path, capsys, monkeypatch
):
    """stop_after_met ends a run once met_stop_episode says so (here patched to episode 2, as
    if every lane had met its thresholds at 2 with stop_after_met=0): finished, report written,
    its rerun trains nothing, and with --config.stop_after_met=-1 it resumes to the budget,
    bitwise the run that never stopped."""
    workdir = tmp_path / "met"
    calls = []

    def met_at_2(results, stop_after_met):
        calls.append(stop_after_met)
        return 2 if stop_after_met >= 0 and results else None

    monkeypatch.setattr(train, "met_stop_episode", met_at_2)
    args = [TINY, "--config.stop_after_met=0", f"--workdir={workdir}"]
    assert train.cli(args) == 0
    err = capsys.readouterr().err
    assert "every lane met its tasks' thresholds by episode 2; the run ends at 2 episodes" in err
    assert "--config.stop_after_met=-1 on the same command runs it on to the budget" in err
    assert (workdir / "report.md").exists()
    rows = (workdir / "episodes.jsonl").read_text().splitlines()
    assert max(json.loads(r)["episode"] for r in rows) == 2
    assert train.cli(args) == 0  # the same command again: ends before any chunk
    assert "the run ends at 2 episodes" in capsys.readouterr().err
    assert calls and set(calls) == {0}
    assert train.cli([TINY, "--config.stop_after_met=-1", f"--workdir={workdir}"]) == 0
    assert_same_run(straight_run, workdir)


@STRAIGHT
def test_workdir_of_another_config_is_refused(straight_run, capsys):
    assert train.cli([TINY, "--config.seed=5", f"--workdir={straight_run}"]) == 2
    err = capsys.readouterr().err
    assert "different config (fields ['seed']; seed: 0 -> 5)" in err
    assert "resume it with its values (--config.seed=0," in err
    # a nested field is named by its dotted path, as a changed default would be
    assert train.cli([TINY, "--config.agent.discount=0.9", f"--workdir={straight_run}"]) == 2
    err = capsys.readouterr().err
    assert "(fields ['agent.discount']; agent.discount: 0.99 -> 0.9)" in err
    assert "(--config.agent.discount=0.99, where a default changed" in err


@STRAIGHT
def test_branch_without_changes_equals_straight_run(straight_run, tmp_path, capsys):
    """A branch of the straight run at chunk 2 with the same config continues exactly as the
    straight run did: same state, same chunk keys, bitwise the same end and records."""
    workdir = tmp_path / "branch"
    assert train.cli([TINY, f"--branch_from={straight_run}@2", f"--workdir={workdir}"]) == 0
    assert "changed: nothing" in capsys.readouterr().err
    assert_same_run(straight_run, workdir)
    record = json.loads((workdir / "branch.json").read_text())
    assert record == {"from": str(straight_run.resolve()), "chunk": 2, "episodes": 2, "changed": {}}
    metrics = [json.loads(x) for x in (workdir / "metrics.jsonl").read_text().splitlines()]
    assert [m["chunk"] for m in metrics] == [1, 2, 3, 4]
    # resuming the finished branch with the same flag is a resume; another source is refused
    assert train.cli([TINY, f"--branch_from={straight_run}@2", f"--workdir={workdir}"]) == 0
    assert train.cli([TINY, f"--branch_from={tmp_path}@2", f"--workdir={workdir}"]) == 2
    assert "already holds a run (branched from" in capsys.readouterr().err


@STRAIGHT
def test_branch_records_its_changes_and_refuses_what_cannot_fit(straight_run, tmp_path, capsys):
    src = straight_run
    # a changed seed keeps the program (no compile): the branch's keys and records differ
    workdir = tmp_path / "seed5"
    assert (
        train.cli([TINY, "--config.seed=5", f"--branch_from={src}@3", f"--workdir={workdir}"]) == 0
    )
    assert "changed: seed: 0 -> 5" in capsys.readouterr().err
    record = json.loads((workdir / "branch.json").read_text())
    assert record["chunk"] == 3 and record["changed"] == {"seed": {"from": 0, "to": 5}}
    rows = (workdir / "episodes.jsonl").read_text().splitlines()
    straight = (src / "episodes.jsonl").read_text().splitlines()
    assert rows[:6] == straight[:6] and rows[6:] != straight[6:]  # 2 lanes x 3 episodes copied
    # per-lane settings are state leaves: a branch takes its config's, not the source's
    workdir = tmp_path / "u2"
    changes = [
        "--config.agent.learner_steps_per_env_step=2",
        "--config.agent.policy_smooth_weight=0.5",
    ]
    assert train.cli([TINY, *changes, f"--branch_from={src}@3", f"--workdir={workdir}"]) == 0
    capsys.readouterr()
    from hebijax.render import restore_run

    _, state, _ = restore_run(workdir)
    np.testing.assert_array_equal(np.asarray(state.updates_per_step), [2, 2])
    np.testing.assert_array_equal(np.asarray(state.smooth_weight), [0.5, 0.5])
    updates = lambda d: [
        json.loads(x)["lane0/learner/updates"] for x in (d / "metrics.jsonl").open()
    ]
    u_src = configs.SHIPPED_LEARNER["learner_steps_per_env_step"]  # the source's U
    assert updates(workdir)[3] * u_src == 2 * updates(src)[3]  # chunk 4: U = 2 against u_src
    cases = [
        ([f"--branch_from={src}@1"], "no checkpoint at chunk 1; kept: [2, 3, 4]"),
        ([f"--branch_from={src}@x"], "expected DIR or DIR@CHUNK"),
        ([f"--branch_from={tmp_path / 'none'}"], "holds no run (no config.json)"),
        ([f"--branch_from={src}"], "the branch starts after 4 episodes; give it a larger budget"),
        ([f"--branch_from={src}@2", "--config.num_seeds=1"], "its state does not fit this config"),
    ]
    for extra, message in cases:
        assert train.cli([TINY, *extra, f"--workdir={tmp_path / 'refused'}"]) == 2
        assert message in capsys.readouterr().err, message
        assert not (tmp_path / "refused").exists()  # a refused branch writes nothing
    assert train.cli([TINY, f"--branch_from={src}@2", f"--workdir={src}"]) == 2
    assert "already holds a run (not a branch)" in capsys.readouterr().err
    steps = sorted(int(p.name) for p in (src / "checkpoints").iterdir() if p.name.isdigit())
    assert steps == [2, 3, 4]  # the source's checkpoints and replay entries are as they were
    assert sorted(int(p.name) for p in (src / "checkpoints" / "replay").iterdir()) == [1, 2, 3, 4]


_SAVER = textwrap.dedent(
    """
    import sys, numpy as np
    from hebijax.checkpoint import Checkpointer
    ckpt = Checkpointer(sys.argv[1], keep=2)
    step = (ckpt.latest_step() or 0) + 1
    state = {"w": np.full((2_000_000,), float(step), np.float32), "n": np.asarray(step)}
    print("saving", flush=True)
    ckpt.save(step, state, {"chunk": step})
    ckpt.close()
    """
)


def test_sigkill_during_save_leaves_previous_checkpoint(tmp_path):
    """Loop: commit a checkpoint, then SIGKILL a second save at varying moments."""
    directory = tmp_path / "ckpt"
    env = os.environ | {"JAX_PLATFORMS": "cpu"}
    run = [sys.executable, "-c", _SAVER, str(directory)]
    assert subprocess.run(run, env=env, capture_output=True).returncode == 0
    for delay in (0.0, 0.05, 0.15, 0.3, 0.6):
        proc = subprocess.Popen(run, env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        proc.stdout.readline()  # "saving": the save has started
        time.sleep(delay)
        proc.kill()
        proc.wait()
        ckpt = Checkpointer(directory, keep=2)
        step = ckpt.latest_step()
        abstract = {
            "w": jax.ShapeDtypeStruct((2_000_000,), np.float32),
            "n": jax.ShapeDtypeStruct((), np.asarray(0).dtype),
        }
        state, host = ckpt.restore(abstract)
        ckpt.close()
        assert host["chunk"] == step and int(state["n"]) == step
        assert float(state["w"][0]) == float(step)


def test_a_checkpoint_from_before_an_added_field_restores_with_it_filled(tmp_path):
    """Items are named by leaf path: a field added anywhere (here between two old ones) comes
    from `fill()`; without `fill`, or with leaves the state lacks, the restore is refused with
    what is missing."""
    old = {"a": np.arange(3, dtype=np.float32), "c": np.int32(7)}
    ckpt = Checkpointer(tmp_path / "ckpt", keep=1)
    ckpt.save(1, old, {"chunk": 1})
    assert ckpt.saved_items(1) == {"a", "c"}
    new_abstract = jax.eval_shape(lambda: old | {"b": np.float32(0)})  # "b" sorts in between
    state, host = ckpt.restore(new_abstract, fill=lambda: old | {"b": np.float32(3.0)})
    np.testing.assert_array_equal(state["a"], old["a"])
    assert int(state["c"]) == 7 and float(state["b"]) == 3.0 and host["chunk"] == 1
    with pytest.raises(ValueError, match=re.escape("it lacks leaves ['b']")):
        ckpt.restore(new_abstract)
    with pytest.raises(ValueError, match=re.escape("has leaves ['c']")):
        ckpt.restore(jax.eval_shape(lambda: {"a": old["a"]}), fill=lambda: old)
    ckpt.close()


def _save_as_before_session24(directory, step, items):
    """Write a checkpoint as `Checkpointer.save` did before session 24: orbax's default
    handler for the state (StandardSave, zstd) and a JSON host item."""
    manager = ocp.CheckpointManager(directory)
    manager.save(
        step,
        args=ocp.args.Composite(
            state=ocp.args.StandardSave(items), host=ocp.args.JsonSave({"chunk": step})
        ),
    )
    manager.wait_until_finished()
    manager.close()


def test_a_checkpoint_written_before_session24_restores(tmp_path):
    """The state item's handler changed (StandardSave to PyTreeSave, for the compression
    option): what the old handler wrote restores exactly, its host counters too."""
    old = {"a": np.arange(3, dtype=np.float32), "b": {"c": np.int32(7)}}
    _save_as_before_session24(
        tmp_path / "ckpt", 4, dict(zip(leaf_keys(old), jax.tree.leaves(old), strict=True))
    )
    state, host = Checkpointer(tmp_path / "ckpt", keep=1).restore(jax.eval_shape(lambda: old))
    np.testing.assert_array_equal(state["a"], old["a"])
    assert int(state["b"]["c"]) == 7 and host == {"chunk": 4}


@pytest.mark.parametrize("compression", ["zstd", "none"])
def test_checkpoint_compression_round_trips_and_decides_the_bytes_on_disk(tmp_path, compression):
    """log.checkpoint_compression: both codecs restore bitwise; a repetitive 64 KiB array
    takes under 16 KiB on disk with zstd and at least its 64 KiB without."""
    state = {"x": np.tile(np.arange(16, dtype=np.float32), 1024)}  # 65536 bytes
    ckpt = Checkpointer(tmp_path / "ckpt", keep=1, compression=compression)
    ckpt.save(1, state, {"chunk": 1})
    restored, host = ckpt.restore(jax.eval_shape(lambda: state))
    ckpt.close()
    np.testing.assert_array_equal(restored["x"], state["x"])
    assert host == {"chunk": 1}
    files = (tmp_path / "ckpt" / "1" / "state").rglob("*")
    on_disk = sum(f.stat().st_size for f in files if f.is_file())
    assert on_disk < 16384 if compression == "zstd" else on_disk >= 65536, on_disk


def test_an_unknown_checkpoint_compression_is_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match=r"config.log.checkpoint_compression='lz4'.*zstd"):
        Checkpointer(tmp_path, keep=1, compression="lz4")


def test_a_checkpoint_of_flat_index_items_still_restores(tmp_path):
    """Checkpoints written before session 23 name items by flat leaf index ('00000', ...): they
    restore as they did, with fields appended at the end filled; a field inserted elsewhere
    shifts the indices, caught where a shape differs (the reason items are now named by path)."""
    old = {"a": np.arange(3, dtype=np.float32), "c": np.int32(7)}
    legacy = {f"{i:05d}": leaf for i, leaf in enumerate(jax.tree.leaves(old))}
    _save_as_before_session24(tmp_path / "ckpt", 1, legacy)  # the old layout, the old way
    ckpt = Checkpointer(tmp_path / "ckpt", keep=1)
    state, _ = ckpt.restore(jax.eval_shape(lambda: old))
    assert int(state["c"]) == 7
    appended = jax.eval_shape(lambda: old | {"z": np.float32(0)})  # "z" sorts last
    state, _ = ckpt.restore(appended, fill=lambda: old | {"z": np.float32(2.0)})
    assert int(state["c"]) == 7 and float(state["z"]) == 2.0
    inserted = jax.eval_shape(lambda: old | {"b": np.zeros(5, np.float32)})  # "c" to index 2
    with pytest.raises(ValueError, match=re.escape("checkpoint leaf 00001 has shape ()")):
        ckpt.restore(inserted, fill=lambda: old | {"b": np.zeros(5, np.float32)})
    ckpt.close()


def test_one_field_of_a_flat_index_checkpoint_restores_alone(tmp_path):
    old = {"a": np.arange(3, dtype=np.float32), "c": {"d": np.int32(7), "e": np.ones(2, bool)}}
    legacy = {f"{i:05d}": leaf for i, leaf in enumerate(jax.tree.leaves(old))}
    _save_as_before_session24(tmp_path / "ckpt", 1, legacy)
    ckpt = Checkpointer(tmp_path / "ckpt", keep=1)
    part, host = ckpt.restore_field(jax.eval_shape(lambda: old), "c")
    assert int(part["d"]) == 7 and part["e"].tolist() == [True, True] and host == {"chunk": 1}
    ckpt.close()


def test_keep_period_keeps_past_checkpoints_beside_the_latest(tmp_path):
    # keep 2 latest, and every multiple of 3: after saving steps 1..7 -> 3, 6 and 6, 7
    ckpt = Checkpointer(tmp_path, keep=2, keep_period=3)
    for step in range(1, 8):
        ckpt.save(step, {"n": np.asarray(step)}, {"chunk": step})
    ckpt.close()
    assert sorted(int(p.name) for p in tmp_path.iterdir() if p.name.isdigit()) == [3, 6, 7]
    with pytest.raises(ValueError, match="keep_period_chunks=-1: must be >= 0"):
        Checkpointer(tmp_path, keep=2, keep_period=-1)


def test_read_only_checkpointer_restores_any_step_and_leaves_the_directory_alone(tmp_path, caplog):
    ckpt = Checkpointer(tmp_path, keep=5)
    for step in (2, 4):
        ckpt.save(step, {"n": np.asarray(step)}, {"chunk": step})
    ckpt.close()
    stray = tmp_path / "6.orbax-checkpoint-tmp"  # a save in flight by the run being read
    stray.mkdir()
    before = sorted(p.name for p in tmp_path.iterdir())
    with caplog.at_level("WARNING"):
        reader = Checkpointer(tmp_path, keep=1, read_only=True)
    assert not [r for r in caplog.records if "read only" in r.getMessage()]  # orbax's notice
    assert reader.all_steps() == [2, 4]
    state, host = reader.restore({"n": jax.ShapeDtypeStruct((), np.int64)}, 2)
    reader.close()
    assert host == {"chunk": 2} and int(state["n"]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # keep=1 deleted nothing


TINY_OVERRIDES = [
    "--config.num_seeds=1",
    "--config.budget_episodes=1",
    "--config.env.episode_steps=20",
    "--config.env.sequence_steps=10",
    "--config.eval.window=1",
    "--config.agent.segment_length=5",
    "--config.agent.batch_size=2",
    "--config.agent.num_value_samples=2",
    "--config.agent.replay_capacity=200",
    "--config.agent.policy_torso=(8,)",
    "--config.agent.policy_head=(8,)",
    "--config.agent.critic_torso=(8,)",
    "--config.agent.critic_head=(8,)",
    "--config.log.tensorboard=False",
]


FAMILIES = [
    "multi_task.py:daisy4",  # SAC-U, K = 3
    "reach_target.py:daisy4,sac_q",  # SAC-Q, target in the observation, K = 4
    "rough_terrain.py:daisy4,4",  # pedestals resampled at reset
    "skates.py:florence_skates,single",  # passive wheels, plate-free feet
    "real_robot.py",  # one 20 s sequence per episode, K = 6
]


def family_overrides(spec: str) -> list[str]:
    """TINY_OVERRIDES for experiments/`spec` (real_robot.py keeps its one-sequence episodes)."""
    extra = list(TINY_OVERRIDES)
    if spec == "real_robot.py":
        extra[3] = "--config.env.sequence_steps=20"
    return extra


@pytest.mark.parametrize("spec", FAMILIES)
def test_experiment_family_traces_one_tiny_chunk(spec, tmp_path):
    """Each family's real config, shrunk, builds and its whole train chunk traces (abstractly:
    no XLA compile, which costs ~3 min per family on a 2-core CPU; the slow test below runs it),
    with the records' shapes the host loop expects."""
    from hebijax.experiment import build

    args = [f"--config={EXPERIMENTS / spec}", *family_overrides(spec), f"--workdir={tmp_path}"]
    cfg, built, *_ = train.parse_and_validate(args)
    exp = build(cfg, built)
    state = jax.eval_shape(exp.init_state)
    _, metrics = jax.eval_shape(exp.train_chunk, state, exp.chunk_key(0))
    lanes, steps = exp.num_lanes, exp.chunk_steps
    assert metrics["rewards"].shape == (lanes, steps, exp.env_fns.reward_dim)
    assert metrics["intention"].shape == (lanes, steps)
    assert exp.env_fns.num_tasks == len(exp.task_names)
    assert all(v.shape == (lanes,) for v in metrics["learner"].values())


@pytest.mark.slow
@pytest.mark.parametrize("spec", FAMILIES)
def test_experiment_family_runs_one_tiny_chunk(spec, tmp_path):
    """Each family's real config, shrunk to a 20-step episode and tiny networks, trains a chunk."""
    extra = family_overrides(spec)
    code = train.cli([f"--config={EXPERIMENTS / spec}", *extra, f"--workdir={tmp_path}"])
    assert code == 0
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["aggregate"]["num_episodes"] == 1
    rows = [json.loads(x) for x in (tmp_path / "episodes.jsonl").read_text().splitlines()]
    cfg = json.loads((tmp_path / "config.json").read_text())
    assert {s["task"] for r in rows for s in r["sequences"]} <= set(cfg["tasks"].split(","))
    for seq in (s for r in rows for s in r["sequences"]):
        tilt = seq["max_abs_roll_pitch"]  # rad; a pass needs <= 0.4 throughout
        assert 0.0 <= tilt <= np.pi and (tilt <= 0.4 or not seq["success"]), seq


def test_task_per_lane_runs_each_task_as_its_own_cell(tmp_path):
    """stand_upright and walk_forward as two single-task cells of 2 seeds each, in one program:
    4 lanes, one intention each, each lane reading its own task's reward channel."""
    spec = f"--config={EXPERIMENTS / 'single_task.py'}:daisy4,stand_upright+walk_forward"
    extra = [x for x in TINY_OVERRIDES if not x.startswith("--config.num_seeds")]
    code = train.cli([spec, *extra, "--config.num_seeds=2", f"--workdir={tmp_path}"])
    assert code == 0
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["meta"]["lane_tasks"] == [["stand_upright"]] * 2 + [["walk_forward"]] * 2
    agg = results["aggregate"]
    assert agg["num_seeds"] == 2 and agg["all_tasks_episodes"] is None
    assert [len(agg["tasks"][t]["episodes_per_seed"]) for t in agg["tasks"]] == [2, 2]
    rows = [json.loads(x) for x in (tmp_path / "episodes.jsonl").read_text().splitlines()]
    for r in rows:
        want = "stand_upright" if r["lane"] < 2 else "walk_forward"
        assert {s["task"] for s in r["sequences"]} == {want}
    from hebijax.render import restore_run

    exp, state, _ = restore_run(tmp_path)
    assert (exp.env_fns.num_tasks, exp.env_fns.reward_dim, exp.num_lanes) == (1, 2, 4)
    np.testing.assert_array_equal(np.asarray(state.reward_index), [[0], [0], [1], [1]])
    row = next(x for x in (tmp_path / "report.md").read_text().splitlines() if "| daisy4 |" in x)
    cells = row.split("|")[2:7]  # stand_upright, lift_foot_1, turn_left, walk_left, walk_forward
    assert not cells[0].strip().startswith("—") and not cells[4].strip().startswith("—"), row
    assert cells[1].strip().startswith("—"), row  # lift_foot_1 was not run


TR_ARM = (
    "tr:policy_kl_mean_weight=1,policy_kl_std_weight=1,"
    "policy_kl_mean_epsilon=1,policy_kl_std_epsilon=0.5"
)


def test_arms_run_side_by_side_on_paired_seeds(tmp_path):
    """config.arms "seed:...;tr:...": 2 arms x 1 seed = 2 lanes in one program, the seed's
    plain learner at U = 1 and the trust region at its own U = 2. Both lanes share one key, so
    episode 1 (before any update: min_replay_steps is one episode) is the same robot run
    twice; from episode 2 the trust-region lane has learned differently."""
    spec = f"--config={EXPERIMENTS / 'tiny.py'}"
    extra = [x for x in TINY_OVERRIDES if not x.startswith("--config.budget_episodes")]
    arms = f"--config.arms=seed:{configs.SEED_LEARNER_ARM};{TR_ARM},learner_steps_per_env_step=2"
    args = [spec, *extra, "--config.budget_episodes=2", "--config.agent.lane_batching=map", arms]
    assert train.cli([*args, f"--workdir={tmp_path}"]) == 0
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["meta"]["lane_arms"] == ["seed", "tr"]
    assert list(results["aggregate_by_arm"]) == ["seed", "tr"]
    assert results["aggregate"] == results["aggregate_by_arm"]["seed"]
    assert all(a["num_seeds"] == 1 for a in results["aggregate_by_arm"].values())
    rows = [json.loads(x) for x in (tmp_path / "episodes.jsonl").read_text().splitlines()]
    rewards = {(r["episode"], r["lane"]): [s["reward"] for s in r["sequences"]] for r in rows}
    assert rewards[(1, 0)] == rewards[(1, 1)]  # paired: bitwise the same first episode
    assert rewards[(2, 0)] != rewards[(2, 1)]  # the arms differ once learning starts
    from hebijax.render import lanes_of_task, restore_run

    exp, state, _ = restore_run(tmp_path)
    assert exp.num_lanes == 2 and [exp.lane_arm(e) for e in range(2)] == ["seed", "tr"]
    np.testing.assert_array_equal(np.asarray(state.kl_epsilon), [[0, 0], [1, 0.5]])
    np.testing.assert_array_equal(np.asarray(state.kl_weight)[0], [0, 0])  # seed: fixed at 0
    assert not np.array_equal(np.asarray(state.kl_weight)[1], [1, 1])  # tr: adapted
    np.testing.assert_array_equal(np.asarray(state.updates_per_step), [1, 2])
    steps = np.asarray(state.learner_step)
    assert steps[0] > 0 and steps[1] == 2 * steps[0]  # learning starts at the same step
    assert lanes_of_task(json.loads((tmp_path / "config.json").read_text()), "stand_upright") == [
        0,
        1,
    ]
    report = (tmp_path / "report.md").read_text()
    assert "stand_upright (arms: seed, tr)" in report  # tiny runs have no Table 1 row


@pytest.mark.parametrize(
    "arms, field",
    [
        ("base;base", "appears twice"),
        ("x:learning_rate=1", "per-lane agent fields"),
        ("x:policy_kl_mean_weight", "FIELD=NUMBER"),
        ("x y:policy_kl_mean_weight=1", "arm name"),
        (
            "x:policy_kl_mean_weight=0,policy_kl_mean_epsilon=0.1",
            "config.arms[x].policy_kl_mean_weight",
        ),
        ("x:learner_steps_per_env_step=0", "config.arms[x].learner_steps_per_env_step"),
    ],
)
def test_malformed_arms_name_the_problem(arms, field):
    cfg = load_experiment(str(EXPERIMENTS / "tiny.py"))
    cfg.arms = arms
    with pytest.raises(configs.ConfigError, match=re.escape(field)):
        configs.validate(cfg)


def test_shipped_learner_is_the_trust_region_at_u4_and_seed_learner_the_agent_defaults():
    from hebijax.sacx.agent import AgentConfig, kl_init_row

    cfg = load_experiment(str(EXPERIMENTS / "tiny.py"))
    cfg.arms = f"shipped;seed:{configs.SEED_LEARNER_ARM}"
    rows = {name: kl_init_row(a).tolist() for name, a in configs.validate(cfg)["arms"]}
    # kl_init_row: mean, std weights; mean, std epsilons (None -> 0); guard weight, limit;
    # smoothness weight; policy gradient clip (0: off); dual rate; normalisation (0: off); U
    shipped, seed = [1, 1, 1, 0.5, 0, 3, 0, 0, 0.01, 0, 4], [0, 0, 0, 0, 0, 3, 0, 0, 0.01, 0, 1]
    assert rows.keys() == {"shipped", "seed"}
    assert rows["shipped"] == pytest.approx(shipped) and rows["seed"] == pytest.approx(seed)
    defaults = AgentConfig()
    assert configs.SEED_LEARNER == {k: getattr(defaults, k) for k in configs.SEED_LEARNER}
    assert set(configs.SHIPPED_LEARNER) == set(configs.SEED_LEARNER)


def test_arms_parse_to_per_lane_rows():
    cfg = load_experiment(str(EXPERIMENTS / "tiny.py"))
    cfg.agent.update(configs.SEED_LEARNER)  # arms change fields of the agent section as it is
    cfg.arms = (
        f"base; {TR_ARM};half:policy_kl_mean_weight=0.5,policy_kl_mean_epsilon=None;"
        "guard:policy_preact_weight=2;guard5:policy_preact_weight=1,policy_preact_limit=5;"
        "smooth:policy_smooth_weight=0.5;u4:learner_steps_per_env_step=4;"
        "clip:policy_grad_clip=10,policy_kl_dual_rate=0.001;norm:policy_kl_normalize=1"
    )
    arms = configs.validate(cfg)["arms"]
    from hebijax.sacx.agent import kl_init_row

    rows = {name: kl_init_row(a).tolist() for name, a in arms}
    r = 0.01  # the dual rate (float32 in the rows)
    expected = {
        "base": [0, 0, 0, 0, 0, 3, 0, 0, r, 0, 1],
        "tr": [1, 1, 1, 0.5, 0, 3, 0, 0, r, 0, 1],
        "half": [0.5, 0, 0, 0, 0, 3, 0, 0, r, 0, 1],
        "guard": [0, 0, 0, 0, 2, 3, 0, 0, r, 0, 1],
        "guard5": [0, 0, 0, 0, 1, 5, 0, 0, r, 0, 1],
        "smooth": [0, 0, 0, 0, 0, 3, 0.5, 0, r, 0, 1],
        "u4": [0, 0, 0, 0, 0, 3, 0, 0, r, 0, 4],
        "clip": [0, 0, 0, 0, 0, 3, 0, 10, 0.001, 0, 1],
        "norm": [0, 0, 0, 0, 0, 3, 0, 0, r, 1, 1],
    }
    assert rows.keys() == expected.keys()
    for name, row in expected.items():
        assert rows[name] == pytest.approx(row), name


@pytest.mark.parametrize(
    "seeds, tasks, per_lane, arms, expected",
    [(3, 2, False, 0, 3), (3, 2, True, 0, 6), (2, 3, True, 2, 12), (1, 4, False, 3, 3)],
)
def test_lane_count_is_the_length_of_the_lane_layout(seeds, tasks, per_lane, arms, expected):
    from hebijax.experiment import lane_count, lane_layout

    names = tuple(f"t{i}" for i in range(tasks))
    assert lane_count(seeds, tasks, per_lane, arms) == expected
    assert len(lane_layout(names, seeds, per_lane, max(1, arms))) == expected


@pytest.mark.parametrize(
    "args, expected",
    [
        ([], 4),  # tiny's (the shipped) U = 4 for every lane: the loop of static length
        (["--config.agent.learner_steps_per_env_step=1.0"], 1),
        (["--config.agent.learner_steps_per_env_step=0.5"], None),  # fractional: budget loop
        (["--config.agent.update_loop=dynamic"], None),
        (["--config.arms=base;u1:learner_steps_per_env_step=1"], None),  # lanes differ in U
    ],
)
def test_experiment_picks_the_fixed_update_loop_only_for_one_integer_u(args, expected, tmp_path):
    from hebijax.experiment import build

    cfg, built, *_ = train.parse_and_validate([TINY, *args, f"--workdir={tmp_path}"])
    exp = build(cfg, built)
    assert exp.fixed_updates == expected
    assert exp.per_lane_updates == ("--config.arms" in " ".join(args))


@pytest.mark.parametrize("field, value", [("policy_grad_clip", 10), ("policy_kl_normalize", 1)])
def test_an_arm_with_a_compiled_in_field_compiles_it_in(field, value, tmp_path):
    """config.arms with policy_grad_clip (or policy_kl_normalize) in one arm: the program's
    agent config carries it (compiled in), and each lane keeps its arm's value (0 for the base
    arm); without arms it stays 0."""
    from hebijax.experiment import build
    from hebijax.sacx.agent import PER_LANE_FIELDS

    args = [TINY, f"--config.arms=base;on:{field}={value}", f"--workdir={tmp_path}"]
    cfg, built, *_ = train.parse_and_validate(args)
    exp = build(cfg, built)
    assert getattr(exp.agent_config, field) == value
    column = exp.kl_init()[:, PER_LANE_FIELDS.index(field)]
    np.testing.assert_array_equal(column, [0] * exp.lanes_per_arm + [value] * exp.lanes_per_arm)
    no_arms, built_plain, *_ = train.parse_and_validate([TINY, f"--workdir={tmp_path}/b"])
    assert getattr(build(no_arms, built_plain).agent_config, field) == 0
