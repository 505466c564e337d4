"""The report puts our numbers beside the paper's and writes learning curves (synthetic runs)."""

import json

from hebijax import evaluate, report
from hebijax.evaluate import SequenceRecord


def _episode_row(lane: int, r: SequenceRecord) -> dict:
    """One episodes.jsonl row (as hebijax.train writes it) holding record `r` as its first
    sequence; the tilt only where the record has one (older runs kept none)."""
    seq = {"task": r.task, "reward": r.reward, "success": r.success, "metric": r.metric}
    if r.max_abs_roll_pitch is not None:
        seq["max_abs_roll_pitch"] = r.max_abs_roll_pitch
    return {"lane": lane, "episode": r.episode, "sequences": [seq]}


def _fake_run(
    root,
    name,
    creature,
    task,
    family="single_task",
    reach_at=30,
    lane_arms=None,
    meta_extra=None,
    **extra,
):
    run_dir = root / name
    run_dir.mkdir()
    config = {
        "creature": creature,
        "tasks": task,
        "family": family,
        "env": {"sequence_steps": 400},
        **extra,
    }
    (run_dir / "config.json").write_text(json.dumps(config))
    lanes, lines = [], []
    for lane in range(2):
        reach = reach_at[lane] if isinstance(reach_at, tuple) else reach_at
        recs = [
            SequenceRecord(e, 0, task, reward=float(e), success=e >= reach - 9, metric=0.3)
            for e in range(1, 61)
        ]
        lanes.append(evaluate.lane_results(recs, [task]))
        lines += [json.dumps(_episode_row(lane, r)) for r in recs]
    meta = {"creature": creature} | ({"lane_arms": lane_arms} if lane_arms else {})
    meta |= meta_extra or {}
    evaluate.write_results(run_dir / "results.json", lanes, meta)
    (run_dir / "episodes.jsonl").write_text("\n".join(lines) + "\n")
    return run_dir


def test_table1_cells_show_ours_paper_and_ratio(tmp_path):
    # Success from episode 21 on: the 10-window at rate 0.5 is met at episode 25 (5 of 21..25).
    a = _fake_run(tmp_path, "a", "daisy4", "walk_forward", reach_at=30)
    b = _fake_run(tmp_path, "b", "daisy6", "lift_foot_1", reach_at=30)
    out = tmp_path / "rep" / "report.md"
    text = report.make_report([a, b], out)
    # daisy4 walk_forward: paper 160 -> 25 / 160 = 0.16x; daisy6 lift_foot_1: paper 60 -> 0.42x.
    assert "25 / 160 (0.16x)" in text
    assert "25 / 60 (0.42x)" in text
    # Final walk velocity: ours 0.30 beside the paper's 0.62.
    assert "0.30 / 0.62" in text
    pngs = sorted(p.name for p in out.parent.glob("*.png"))
    assert pngs == ["daisy4_single_task_walk_forward_a.png", "daisy6_single_task_lift_foot_1_b.png"]


def test_a_cell_measured_by_two_runs_shows_both(tmp_path):
    a = _fake_run(tmp_path, "a", "daisy4", "stand_upright", reach_at=30)
    b = _fake_run(tmp_path, "b", "daisy4", "stand_upright", reach_at=10_000)
    text = report.table1([report.load_run(a), report.load_run(b)])
    assert "25 / <20 (1.25x); n.r. / <20" in text
    assert "one per run" in text


def test_walk_velocity_of_every_run_that_measured_it(tmp_path):
    a = _fake_run(tmp_path, "a", "daisy4", "walk_forward", reach_at=30)
    b = _fake_run(tmp_path, "b", "daisy4", "walk_forward", reach_at=10_000)
    text = report.table1([report.load_run(a), report.load_run(b)])
    # both runs' final metric is 0.3 m/s; the paper's Daisy4 walks at 0.62
    assert "| 25 / 160 (0.16x); n.r. / 160 | 0.30; 0.30 / 0.62 |" in text


def test_not_reached_and_paper_upper_bound(tmp_path):
    a = _fake_run(tmp_path, "a", "daisy4", "stand_upright", reach_at=10_000)
    text = report.make_report([a], tmp_path / "r.md")
    # The paper's "<20" is kept as printed; ours did not reach it.
    assert "n.r. / <20" in text


def test_cli_error_is_one_line(tmp_path, capsys):
    assert report.main([str(tmp_path), "--out", str(tmp_path / "r.md")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing config.json" in err[0]


def test_learner_diagnostics_series_and_plot(tmp_path):
    import gzip

    a = _fake_run(tmp_path, "a", "daisy6", "stand_upright")
    rows = [
        {"episodes": 1, "lane0/learner/mean_q": -1.0, "lane1/learner/mean_q": 0.5},
        {
            "episodes": 2,
            "lane0/learner/mean_q": 2.0,
            "lane1/learner/mean_q": 1.5,
            "lane0/learner/frac_mean_saturated": 0.9,
            "lane0/env/reward/upright": 0.3,
        },
    ]
    with gzip.open(a / "metrics.jsonl.gz", "wt") as f:
        f.write("\n".join(json.dumps(r) for r in rows) + "\n")
    loaded = report.load_metrics(a)
    assert report.diagnostic_series(loaded, "mean_q") == {
        0: [(1, -1.0), (2, 2.0)],
        1: [(1, 0.5), (2, 1.5)],
    }
    assert report.diagnostic_series(loaded, "frac_mean_saturated") == {0: [(2, 0.9)]}
    assert report.diagnostic_series(loaded, "mean_trace") == {}
    text = report.make_report([a], tmp_path / "rep" / "report.md")
    assert "## Learner diagnostics" in text
    assert (tmp_path / "rep" / "daisy6_single_task_diagnostics_a.png").exists()
    # a run without metrics gets no diagnostics section
    b = _fake_run(tmp_path, "b", "daisy4", "stand_upright")
    assert "Learner diagnostics" not in report.make_report([b], tmp_path / "r2" / "report.md")


def test_arms_of_one_run_are_cells_of_their_own(tmp_path):
    """config.arms: lane 0 is arm "base" (reaches at episode 25), lane 1 arm "tr" (at 15)."""
    a = _fake_run(
        tmp_path, "a", "dog", "stand_upright", reach_at=(30, 20), lane_arms=["base", "tr"]
    )
    results = json.loads((a / "results.json").read_text())
    by_arm = results["aggregate_by_arm"]
    assert by_arm["base"]["tasks"]["stand_upright"]["episodes_per_seed"] == [25]
    assert by_arm["tr"]["tasks"]["stand_upright"]["episodes_per_seed"] == [15]
    assert results["aggregate"] == by_arm["base"]
    text = report.make_report([a], tmp_path / "rep" / "report.md")
    # Dog StandUpright, paper 30: 25 / 30 = 0.83x, 15 / 30 = 0.50x
    assert "25 / 30 (0.83x) [base]; 15 / 30 (0.50x) [tr]" in text
    assert "stand_upright (arms: base, tr)" in text


def test_curve_panels_one_per_arm_with_each_lane_threshold(tmp_path):
    """Arms "base" (lane 0, threshold 25) and "tr" (lane 1, 15) get a panel each, in the
    arms' order; without arms both lanes share one panel. 60 episodes per lane."""
    a = _fake_run(
        tmp_path, "a", "dog", "stand_upright", reach_at=(30, 20), lane_arms=["base", "tr"]
    )
    panels = report.curve_panels(report.load_run(a), "stand_upright")
    assert [arm for arm, _ in panels] == ["base", "tr"]
    assert [[(lane, len(pts), thr) for lane, pts, thr in lanes] for _, lanes in panels] == [
        [(0, 60, 25)],
        [(1, 60, 15)],
    ]
    b = _fake_run(tmp_path, "b", "dog", "stand_upright", reach_at=(30, 70))  # lane 1: none
    (arm, lanes), *rest = report.curve_panels(report.load_run(b), "stand_upright")
    assert (arm, rest) == (None, [])
    assert [(lane, thr) for lane, _, thr in lanes] == [(0, 25), (1, None)]
    assert len(report.plot_curves(report.load_run(a), tmp_path)) == 1


def test_failure_table_splits_the_success_test(tmp_path):
    """One walk lane, 8 episodes: 1-4 level but slow, 5-6 fast but rolled past 0.4 rad, 7 fell,
    8 passed. Four blocks of two episodes each."""
    R = SequenceRecord
    recs = [R(e, 0, "walk_forward", 40.0, False, 0.02, 0.2) for e in range(1, 5)]
    recs += [R(e, 0, "walk_forward", 90.0, False, 0.15, 0.6) for e in (5, 6)]
    recs += [R(7, 0, "walk_forward", 10.0, False, 0.05, 1.4)]
    recs += [R(8, 0, "walk_forward", 95.0, True, 0.16, 0.3)]
    run_dir = tmp_path / "w"
    run_dir.mkdir()
    config = {"creature": "daisy4", "tasks": "walk_forward", "env": {"sequence_steps": 400}}
    (run_dir / "config.json").write_text(json.dumps(config))
    evaluate.write_results(
        run_dir / "results.json", [evaluate.lane_results(recs, ["walk_forward"])], {}
    )
    rows = [json.dumps(_episode_row(0, r)) for r in recs]
    (run_dir / "episodes.jsonl").write_text("\n".join(rows) + "\n")
    text = report.make_report([run_dir], tmp_path / "rep" / "report.md")
    # columns: mean metric, mean return, then passed tilted short short_tilted fell unrecorded
    assert "| w | walk_forward | 1-2 | 2 | 0.020 | 40.0 | 0 | 0 | 2 | 0 | 0 | 0 |" in text
    assert "| w | walk_forward | 3-4 | 2 | 0.020 | 40.0 | 0 | 0 | 2 | 0 | 0 | 0 |" in text
    assert "| w | walk_forward | 5-6 | 2 | 0.150 | 90.0 | 0 | 2 | 0 | 0 | 0 | 0 |" in text
    # episode 7 (0.05 m/s, 10) and 8 (0.16 m/s, 95): means 0.105 and 52.5
    assert "| w | walk_forward | 7-8 | 2 | 0.105 | 52.5 | 1 | 0 | 0 | 0 | 1 | 0 |" in text


def test_reward_terms_of_each_task_kind():
    assert report.reward_terms_of("walk_left") == (
        "torso_velocity_left",
        "feet_swing_left",
        "upright",
        "rotation_gate",
    )
    assert report.reward_terms_of("lift_foot_3") == ("lift_3", "upright")
    assert report.reward_terms_of("stand_upright") == ("upright", "still")
    assert report.reward_terms_of("turn_right") == ("upright",)


def test_robot_plot_reads_env_metrics(tmp_path):
    import gzip

    a = _fake_run(tmp_path, "a", "daisy4", "walk_forward")
    rows = [
        {"episodes": e, "lane0/env/saturation": 0.1 * e, "lane0/env/reward/upright": 0.5}
        for e in (1, 2)
    ]
    rows[1]["lane0/learner/mean_q"] = 3.0  # a learner key is not a robot panel
    with gzip.open(a / "metrics.jsonl.gz", "wt") as f:
        f.write("\n".join(json.dumps(r) for r in rows) + "\n")
    loaded = report.load_metrics(a)
    assert report.diagnostic_series(loaded, "saturation", group="env") == {0: [(1, 0.1), (2, 0.2)]}
    assert report.diagnostic_series(loaded, "mean_q", group="env") == {}
    text = report.make_report([a], tmp_path / "rep" / "report.md")
    assert "## Actuators and reward terms per chunk" in text
    assert (tmp_path / "rep" / "daisy4_single_task_robot_a.png").is_file()


def test_a_branched_run_says_where_it_left_its_source(tmp_path):
    src = _fake_run(tmp_path, "src", "daisy4", "walk_forward")
    b = _fake_run(tmp_path, "fast", "daisy4", "walk_forward")
    changed = {"env.max_speed_scale": {"from": 1.0, "to": 1.5}}
    record = {"from": str(src), "chunk": 40, "episodes": 40, "changed": changed}
    (b / "branch.json").write_text(json.dumps(record))
    run = report.load_run(b)
    assert report.branch_note(run) == (
        "branched from src after 40 episodes (changed: env.max_speed_scale=1.5)"
    )
    assert report.branch_note(report.load_run(src)) is None
    text = report.make_report([src, b], tmp_path / "rep" / "report.md")
    assert "\n\n- fast: branched from src after 40 episodes" in text
    assert "25 / 160 (0.16x); 25 / 160 (0.16x) [branch]" in text  # not an independent seed

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    report.mark_branch(ax, run)
    assert [line.get_xdata()[0] for line in ax.get_lines()] == [40.5]
    plt.close(fig)


def test_branch_table_sets_a_branch_beside_its_source_after_the_branch_point(tmp_path):
    src = _fake_run(tmp_path, "src", "daisy4", "walk_forward", reach_at=30)
    b = _fake_run(tmp_path, "fast", "daisy4", "walk_forward")
    rows = [json.loads(x) for x in (src / "episodes.jsonl").read_text().splitlines()]
    for row in rows:  # after episode 40: faster (0.5 m/s), +100 return, never passed
        if row["episode"] > 40:
            seq = row["sequences"][0]
            seq.update(metric=0.5, reward=seq["reward"] + 100, success=False)
    (b / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    changed = {"env.max_speed_scale": {"from": 1.0, "to": 1.5}}
    record = {"from": "/elsewhere/src", "chunk": 40, "episodes": 40, "changed": changed}
    (b / "branch.json").write_text(json.dumps(record))
    runs = [report.load_run(d) for d in (src, b)]
    assert report.branch_source(runs[1], runs) is runs[0]  # by content, not by path
    assert report.branch_source(runs[0], runs) is None
    table = report.table_branches(runs)
    # episodes 41-60, 2 lanes: source 0.3 m/s, mean return (41 + ... + 60) / 20 = 50.5, 40 of
    # 40 passed (success from episode 21); branch 0.5 m/s, 150.5, none passed
    row = "| fast (env.max_speed_scale=1.5) | src | walk_forward | 41-60 | 0.300 / 0.500 "
    assert row + "| 50.5 / 150.5 | 40/40 / 0/40 |" in table
    assert report.table_branches(runs[:1]) == ""
    assert "### Branches beside their sources" in report.make_report(
        runs and [src, b], tmp_path / "r.md"
    )


def test_per_seed_table_lists_each_seed_per_arm(tmp_path):
    """Lane 0 (arm base) passes from episode 21 (threshold 25), lane 1 (arm guard) from 11 (15);
    both pass all of their last 10 first sequences (episodes 51-60)."""
    a = _fake_run(
        tmp_path, "a", "dog", "stand_upright", reach_at=(30, 20), lane_arms=["base", "guard"]
    )
    b = _fake_run(tmp_path, "b", "daisy4", "turn_left", reach_at=(30, 99))  # lane 1: never
    text = report.make_report([a, b], tmp_path / "rep" / "report.md")
    assert "| a | stand_upright [base] | 60 | 25 | 1 of 1 | 1.0 |" in text
    assert "| a | stand_upright [guard] | 60 | 15 | 1 of 1 | 1.0 |" in text
    # lane 1 of b would pass from episode 90, past its 60: not reached, none of its last 10 passed
    assert "| b | turn_left | 60 | 25, n.r. | 1 of 2 | 1.0, 0.0 |" in text


def test_the_seed_learner_is_one_tag_and_arms_are_tagged_with_their_own_fields(tmp_path):
    """A run of the learner before session 35 (configs.SEED_LEARNER in its agent section) gets
    one tag; with arms, each arm is tagged by its own fields: "shipped" sets the shipped
    learner's five back (no tag), "tr" only the trust region (U still 1)."""
    from hebijax import configs

    seed = dict(configs.SEED_LEARNER)
    a = _fake_run(tmp_path, "a", "daisy4", "stand_upright", agent=seed)
    run = report.load_run(a)
    assert report.setting_tags(run) == (report.SEED_LEARNER_TAG,)
    # a run from before the epsilon fields existed: they count as the seed's None, not today's
    old = {"learner_steps_per_env_step": 1.0, "policy_kl_mean_weight": 0.0}
    c = _fake_run(tmp_path, "c", "daisy4", "stand_upright", agent=old)
    assert report.setting_tags(report.load_run(c)) == (report.SEED_LEARNER_TAG,)
    shipped = ",".join(f"{k}={v}" for k, v in configs.SHIPPED_LEARNER.items())
    tr = (
        "tr:policy_kl_mean_weight=1,policy_kl_std_weight=1,"
        "policy_kl_mean_epsilon=1,policy_kl_std_epsilon=0.5"
    )
    b = _fake_run(
        tmp_path,
        "b",
        "daisy4",
        "stand_upright",
        lane_arms=["u1", "shipped"],
        agent=seed | {"obs_16bit": True},
        arms=f"u1;shipped:{shipped};{tr}",
    )
    run = report.load_run(b)
    assert report.setting_tags(run, "u1") == (report.SEED_LEARNER_TAG, "agent.obs_16bit=True")
    assert report.setting_tags(run, "shipped") == ("agent.obs_16bit=True",)
    assert report.setting_tags(run, "tr") == (
        "agent.learner_steps_per_env_step=1.0",
        "agent.obs_16bit=True",
    )
    text = report.make_report([b], tmp_path / "rep" / "report.md")
    assert f"| b | stand_upright [u1] [{report.SEED_LEARNER_TAG}] [agent.obs_16bit=True] |" in text
    assert "| b | stand_upright [shipped] [agent.obs_16bit=True] |" in text


def test_a_run_off_its_experiments_defaults_is_tagged_with_the_fields(tmp_path):
    """A single-task run whose config sets agent.obs_16bit=True (single_task.py's default: False)
    and a changed seed (not a setting: untagged) is marked in Table 1 and the per-seed table; a
    run of the shared defaults is not."""
    a = _fake_run(tmp_path, "a", "daisy4", "stand_upright", agent={"obs_16bit": True}, seed=7)
    b = _fake_run(tmp_path, "b", "daisy4", "stand_upright")
    assert report.setting_tags(report.load_run(a)) == ("agent.obs_16bit=True",)
    assert report.setting_tags(report.load_run(b)) == ()
    text = report.make_report([a, b], tmp_path / "rep" / "report.md")
    # Daisy4 StandUpright, paper <20: both reach at 25 (1.25x of 20)
    assert "25 / <20 (1.25x) [agent.obs_16bit=True]; 25 / <20 (1.25x) |" in text
    assert "| a | stand_upright [agent.obs_16bit=True] | 60 | 25, 25 |" in text
    assert "| b | stand_upright | 60 | 25, 25 |" in text
    assert "| a | daisy4 | stand_upright | `agent.obs_16bit=True` | 2 | 60 |" in text  # Runs
    assert "| b | daisy4 | stand_upright | — | 2 | 60 |" in text


def test_the_physics_is_tagged_by_the_implementation_that_ran(tmp_path):
    """Warp runs carry a tag whether they named it or got it from "auto" (results.json's
    record); MJX's JAX physics, named, resolved from "auto" or from before the field, none."""

    def tags(name, impl, ran=None):
        meta = {"physics_impl": ran} if ran else None
        run = _fake_run(
            tmp_path, name, "daisy4", "stand_upright", meta_extra=meta, physics_impl=impl
        )
        return report.setting_tags(report.load_run(run))

    assert tags("jax", "jax") == tags("auto_jax", "auto", "jax") == ()
    assert tags("warp", "warp") == tags("auto_warp", "auto", "warp") == ("physics_impl='warp'",)
    assert (
        report.setting_tags(report.load_run(_fake_run(tmp_path, "old", "dog", "lift_foot_1"))) == ()
    )


def test_runs_that_share_a_folder_name_get_their_own_labels_and_plots(tmp_path):
    """walk/seed1 and turn/seed1: each keeps its own curves and rows (named walk_seed1 and
    turn_seed1); a run with a unique folder name keeps it."""
    (tmp_path / "walk").mkdir()
    (tmp_path / "turn").mkdir()
    a = _fake_run(tmp_path / "walk", "seed1", "daisy4", "walk_forward")
    b = _fake_run(tmp_path / "turn", "seed1", "daisy4", "turn_left", reach_at=40)
    c = _fake_run(tmp_path, "other", "daisy4", "stand_upright")
    text = report.make_report([a, b, c], tmp_path / "rep" / "report.md")
    assert "| walk_seed1 | daisy4 | walk_forward |" in text
    assert "| turn_seed1 | daisy4 | turn_left |" in text
    assert "| other | daisy4 | stand_upright |" in text
    pngs = sorted(p.name for p in (tmp_path / "rep").glob("*.png"))
    assert "daisy4_single_task_walk_forward_walk_seed1.png" in pngs
    assert "daisy4_single_task_turn_left_turn_seed1.png" in pngs
    assert "daisy4_single_task_stand_upright_other.png" in pngs


def test_without_out_the_report_goes_beside_the_runs_not_into_the_working_dir(
    tmp_path, monkeypatch
):
    (tmp_path / "results").mkdir()
    a = _fake_run(tmp_path / "results", "a", "daisy4", "stand_upright", reach_at=30)
    b = _fake_run(tmp_path / "results", "b", "daisy4", "stand_upright", reach_at=30)
    cwd = tmp_path / "elsewhere"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    assert report.main([str(a)]) == 0
    assert (a / "report.md").exists()
    assert report.main([str(a), str(b)]) == 0
    assert (tmp_path / "results" / "report.md").exists()
    assert list(cwd.iterdir()) == []
    assert report.default_out([a]) == a / "report.md"
