"""hebijax.render: policy videos from a tiny run's checkpoint, the PNG fallback, stills, errors."""

import json
import pathlib
import shutil

import jax
import numpy as np
import pytest

from hebijax import configs, creatures, render

ROOT = pathlib.Path(__file__).resolve().parents[1]
TASK = "stand_upright"
# One tiny episode: the notebook renders the same length, so the compiled rollout is shared.
STEPS = 20


@pytest.fixture(scope="module")
def restored(tiny_run):
    return render.restore_run(tiny_run)


def _video_frames(path: pathlib.Path) -> tuple[np.ndarray, float]:
    """Frames [T, H, W, 3] and fps of an mp4 (imageio-ffmpeg; mediapy's reader passes -vsync,
    which ffmpeg >= 8 rejects), or of a PNG-frame folder (fps 0)."""
    import mediapy

    if path.is_dir():
        return np.stack([mediapy.read_image(p) for p in sorted(path.glob("frame_*.png"))]), 0.0
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    w, h = meta["size"]
    return np.stack([np.frombuffer(b, np.uint8).reshape(h, w, 3) for b in reader]), meta["fps"]


def test_restore_gives_the_trained_latest_checkpoint(restored):
    exp, state, host = restored
    # tiny: 4 chunks of one episode, a checkpoint after each; the latest is chunk 4.
    assert host["chunk"] == 4 and host["episodes"] == 4
    assert exp.task_names == (TASK,) and exp.num_lanes == 2
    # 4 episodes x 20 = 80 env steps; U updates after each env step once 20 steps (one
    # episode) are stored: after steps 20, 21, ..., 80 -> 61 U, so the params are trained.
    u = configs.SHIPPED_LEARNER["learner_steps_per_env_step"]
    np.testing.assert_array_equal(np.asarray(state.learner_step), [61 * u, 61 * u])


def test_rollout_is_deterministic_mean_policy_of_the_lane(restored):
    exp, state, _ = restored
    fn = render.rollout_fn(exp, TASK, STEPS)
    p0, p1 = render.lane_policy(state.policy, 0), render.lane_policy(state.policy, 1)
    q0, r0, geom_pos, _ = map(np.asarray, fn(p0, jax.random.key(0)))
    q0_other_key, _, _, _ = map(np.asarray, fn(p0, jax.random.key(1)))
    q1, _, _, _ = map(np.asarray, fn(p1, jax.random.key(0)))
    nq = exp.creature.mj_model.nq
    assert q0.shape == (STEPS, nq) and r0.shape == (STEPS,) and np.all(np.isfinite(r0))
    assert geom_pos.shape == (q0.shape[0], *exp.creature.mj_model.geom_pos.shape)
    # The tiny env has no sensor noise or randomisation, so the reset key changes nothing and a
    # deterministic (mean) policy gives the same trajectory; a sampled action would not.
    np.testing.assert_array_equal(q0, q0_other_key)
    # The lanes are different seeds with different parameters: different trajectories.
    assert np.abs(q0 - q1).max() > 1e-6
    # The robot moves away from its initial pose.
    assert np.abs(q0[-1] - np.asarray(exp.creature.spec.init_qpos)).max() > 1e-4


def test_cli_writes_one_frame_per_control_step(tiny_run, tmp_path, capsys):
    out = tmp_path / "lane1.mp4"
    argv = ["--workdir", str(tiny_run), "--task", TASK, "--out", str(out), "--lane", "1"]
    rc = render.main([*argv, "--steps", str(STEPS), "--width", "160", "--height", "120"])
    assert rc == 0, capsys.readouterr().err
    path = out if out.exists() else tmp_path / "lane1_frames"
    assert f"wrote {path}" in capsys.readouterr().out
    frames, fps = _video_frames(path)
    assert frames.shape == (STEPS, 120, 160, 3)
    if path == out:
        assert fps == 40.0  # real time: 1 / 25 ms
    assert frames[0].std() > 5.0  # an image of a scene, not a blank frame
    assert not np.array_equal(frames[0], frames[-1])  # the robot moved


def test_sampled_rollout_is_seeded_and_differs_from_the_mean(restored):
    exp, state, _ = restored
    policy = render.lane_policy(state.policy, 0)
    mean = render.rollout(exp, policy, TASK, STEPS)
    sampled = render.rollout_fn(exp, TASK, STEPS, sample=True)  # traced once for a, b and c
    a, b, c = (render.run_rollout(sampled, policy, seed) for seed in (3, 3, 4))
    np.testing.assert_array_equal(a["qpos"], b["qpos"])  # same key: same noise
    assert np.abs(a["qpos"] - c["qpos"]).max() > 1e-6  # other key: other noise
    assert np.abs(a["qpos"] - mean["qpos"]).max() > 1e-6  # std >= 0.3: not the mean


def test_torso_tilt_hand_values():
    c, s = np.cos(0.3 / 2), np.sin(0.3 / 2)
    qpos = np.zeros((4, 7))
    qpos[0, 3] = 1.0  # identity: upright
    qpos[1, 3:7] = (c, s, 0.0, 0.0)  # 0.3 rad about x (roll)
    qpos[2, 3:7] = (c, 0.0, s, 0.0)  # 0.3 rad about y (pitch)
    qpos[3, 3:7] = (c, 0.0, 0.0, s)  # 0.3 rad about z (yaw): no tilt
    np.testing.assert_allclose(render.torso_tilt(qpos), [0.0, 0.3, 0.3, 0.0], atol=1e-7)


def test_sheet_indices_spread_first_to_last():
    assert render.sheet_indices(20, 5) == [0, 5, 10, 14, 19]
    assert render.sheet_indices(3, 6) == [0, 1, 2]
    assert render.sheet_indices(400, 1) == [0]


def test_cli_png_in_video_mode_writes_a_contact_sheet(tiny_run, tmp_path, capsys):
    out = tmp_path / "sheet.png"
    argv = ["--workdir", str(tiny_run), "--task", TASK, "--out", str(out), "--frames", "3"]
    rc = render.main([*argv, "--steps", str(STEPS), "--width", "160", "--height", "120"])
    assert rc == 0, capsys.readouterr().err
    assert f"wrote {out}" in capsys.readouterr().out
    import mediapy

    image = mediapy.read_image(out)
    # 3 panels of 2.6 x 2.6 inches at 100 dpi: 780 x 260 pixels.
    assert image.shape[:2] == (260, 780) and image.std() > 5.0
    assert render.main([*argv[:-1], "0"]) == 2
    assert "--frames=0" in capsys.readouterr().err


def test_cli_lane_all_writes_one_sheet_row_per_lane(tiny_run, tmp_path, capsys):
    out = tmp_path / "lanes.png"
    argv = ["--workdir", str(tiny_run), "--task", TASK, "--out", str(out), "--frames", "3"]
    size = ["--steps", str(STEPS), "--width", "160", "--height", "120"]
    assert render.main([*argv, "--lane", "all", *size]) == 0, capsys.readouterr().err
    import mediapy

    image = mediapy.read_image(out)
    # the tiny run's 2 lanes learn TASK: 2 rows of 3 panels, 2.6 x 2.6 inches at 100 dpi
    assert image.shape[:2] == (520, 780) and image.std() > 5.0
    video = ["--workdir", str(tiny_run), "--task", TASK, "--out", str(tmp_path / "x.mp4")]
    assert render.main([*video, "--lane", "all"]) == 2
    assert "--lane=all: only for a contact sheet" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        render.main([*video, "--lane", "first"])


def test_write_frames_falls_back_to_png_without_encoder(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(render, "find_ffmpeg", lambda: None)
    frames = np.random.default_rng(0).integers(0, 256, (3, 8, 12, 3), dtype=np.uint8)
    path = render.write_frames(frames, tmp_path / "clip.mp4", fps=40.0)
    assert path == tmp_path / "clip_frames" and not (tmp_path / "clip.mp4").exists()
    back, _ = _video_frames(path)
    np.testing.assert_array_equal(back, frames)  # PNG is lossless
    err = capsys.readouterr().err
    assert "no video encoder" in err and "imageio-ffmpeg" in err and str(path) in err


def test_write_frames_mp4_when_an_encoder_exists(tmp_path):
    if render.find_ffmpeg() is None:
        pytest.skip("no ffmpeg binary (PATH or imageio-ffmpeg)")
    frames = np.zeros((5, 16, 16, 3), np.uint8)
    frames[:, 4:12, 4:12] = 200
    path = render.write_frames(frames, tmp_path / "sub" / "clip.mp4", fps=40.0)
    back, fps = _video_frames(path)
    assert path.suffix == ".mp4" and back.shape == (5, 16, 16, 3) and fps == 40.0
    assert abs(float(back[:, 8, 8].mean()) - 200.0) < 10.0  # lossy, but close


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith("render: error: ")
    return err


def test_cli_errors_are_one_line(tiny_run, tmp_path, capsys):
    base = ["--workdir", str(tiny_run), "--out", str(tmp_path / "x.mp4")]
    assert render.main([*base, "--task", "walk_forward"]) == 2
    err = _one_line_error(capsys)
    assert "'walk_forward'" in err and "('stand_upright',)" in err
    assert render.main([*base, "--task", TASK, "--lane", "2"]) == 2
    assert "learn 'stand_upright' are [0, 1]" in _one_line_error(capsys)
    assert render.main([*base, "--task", TASK, "--steps", "0"]) == 2
    assert "--steps=0" in _one_line_error(capsys)
    assert render.main([*base, "--task", TASK, "--width", "161"]) == 2
    assert "--width=161" in _one_line_error(capsys)
    no_ckpt = tmp_path / "no_ckpt"
    no_ckpt.mkdir()
    shutil.copy(tiny_run / "config.json", no_ckpt / "config.json")
    assert render.main(["--workdir", str(no_ckpt), "--task", TASK, "--out", "x.mp4"]) == 2
    assert "holds no checkpoint" in _one_line_error(capsys)
    (no_ckpt / "checkpoints").mkdir()
    with pytest.raises(render.RenderError, match="holds no checkpoint"):
        render.render_policy(no_ckpt, TASK, tmp_path / "x.mp4")
    with pytest.raises(render.RenderError, match="holds no checkpoint"):
        render.restore_run(no_ckpt)
    # the probes' entry point checks the task and lane before it builds anything
    with pytest.raises(render.RenderError, match="not a task of the run"):
        render.restore_lane(no_ckpt, "walk_forward")
    with pytest.raises(render.RenderError, match=r"learn 'stand_upright' are \[0, 1\]"):
        render.restore_lane(no_ckpt, TASK, lane=2)
    assert render.main(["--workdir", str(tmp_path), "--task", TASK, "--out", "x.mp4"]) == 2
    assert "no config.json" in _one_line_error(capsys)
    other = tmp_path / "other_version"
    shutil.copytree(tiny_run / "checkpoints", other / "checkpoints")
    cfg = json.loads((tiny_run / "config.json").read_text())
    cfg["agent"]["policy_torso"] = [8, 8]  # the stored policy kernels are [.., 16]
    (other / "config.json").write_text(json.dumps(cfg))
    assert render.main(["--workdir", str(other), "--task", TASK, "--out", "x.mp4"]) == 2
    assert "checkpoint does not fit" in _one_line_error(capsys)
    assert not (tmp_path / "x.mp4").exists()


def test_cli_needs_exactly_one_mode(tmp_path):
    with pytest.raises(SystemExit):
        render.main(["--out", str(tmp_path / "x.png")])
    with pytest.raises(SystemExit):
        render.main(["--creature", "daisy4", "--workdir", str(tmp_path), "--out", "x.png"])
    with pytest.raises(SystemExit):
        render.main(["--workdir", str(tmp_path), "--out", "x.mp4"])  # no --task


def test_still_mode_still_works(tmp_path, capsys):
    import mediapy

    out = tmp_path / "daisy4.png"
    assert render.main(["--creature", "daisy4", "--out", str(out), "--width", "64"]) == 0
    image = mediapy.read_image(out)
    assert image.shape[:2] == (360, 64) and image[..., :3].std() > 5.0
    assert render.main(["--creature", "nope", "--out", str(out)]) == 2
    err = _one_line_error(capsys)
    assert "'nope'" in err and "daisy4" in err


def test_lanes_of_task_for_shared_and_per_lane_runs():
    shared = {"tasks": "stand_upright,walk_forward", "num_seeds": 2}
    assert render.lanes_of_task(shared, "walk_forward") == [0, 1]
    per_lane = shared | {"task_per_lane": True}
    assert render.lanes_of_task(per_lane, "stand_upright") == [0, 1]
    assert render.lanes_of_task(per_lane, "walk_forward") == [2, 3]
    assert render.lanes_of_task(per_lane, "turn_left") == []


def test_restore_a_chunk_that_was_not_kept_lists_the_kept_ones(tiny_run, capsys):
    kept = sorted(int(p.name) for p in (tiny_run / "checkpoints").iterdir() if p.name.isdigit())
    with pytest.raises(render.RenderError, match=rf"after chunk 999; kept: \{kept}"):
        render.restore_run(tiny_run, 999)
    with pytest.raises(SystemExit, match=r"^stance_probe: .*after chunk 999"):
        render.probe_lane([str(tiny_run), "--task", TASK, "--chunk", "999"], "stance_probe", "")
    _, state, host = render.restore_run(tiny_run, kept[0])
    assert host["chunk"] == kept[0]


def test_restore_reads_a_run_older_than_its_config_fields(tiny_run, tmp_path):
    old = tmp_path / "old"
    shutil.copytree(tiny_run, old)
    cfg = json.loads((old / "config.json").read_text())
    del cfg["log"]["keep_period_chunks"], cfg["env"]["stand_foot"]  # fields of session 18
    (old / "config.json").write_text(json.dumps(cfg))
    exp, _, host = render.restore_run(old)
    assert host["episodes"] >= 1 and exp.env_config.stand_foot == "lowest_at_t"


def test_restore_lane_is_that_lane_of_the_restored_state(tiny_run):
    exp, policy, host, lane = render.restore_lane(tiny_run, TASK, lane=1)
    _, state, host_all = render.restore_run(tiny_run)
    assert lane == 1 and host == host_all
    for got, want in zip(
        jax.tree.leaves(policy), jax.tree.leaves(render.lane_policy(state.policy, 1)), strict=True
    ):
        np.testing.assert_array_equal(got, want)
    assert exp.lane_tasks(lane) == (TASK,)


def test_restore_policies_is_the_restored_state_s_policies_without_its_replay(
    tiny_run, monkeypatch
):
    from hebijax.checkpoint import ReplayRows

    _, state, host = render.restore_run(tiny_run)

    def refuse(*args, **kwargs):
        raise AssertionError("the replay entries were read")

    monkeypatch.setattr(ReplayRows, "read", refuse)
    _, policies, host_policies = render.restore_policies(str(tiny_run))  # a str path too
    assert host_policies == host
    for got, want in zip(jax.tree.leaves(policies), jax.tree.leaves(state.policy), strict=True):
        np.testing.assert_array_equal(got, want)


def test_cli_chunk_renders_a_kept_past_checkpoint(tiny_run, tmp_path, capsys):
    import mediapy

    kept = render._kept_chunks(tiny_run)
    assert len(kept) >= 2, kept  # the tiny run keeps more than its latest checkpoint
    base = ["--workdir", str(tiny_run), "--task", TASK, "--frames", "2"]
    size = ["--steps", str(STEPS), "--width", "160", "--height", "120"]
    sheets = {}
    for chunk in (kept[0], kept[-1]):
        out = tmp_path / f"chunk{chunk}.png"
        rc = render.main([*base, "--out", str(out), "--chunk", str(chunk), *size])
        assert rc == 0, capsys.readouterr().err
        sheets[chunk] = mediapy.read_image(out).astype(np.int16)
    # other parameters, other actions: the last frame (and the title) differ between chunks
    assert np.abs(sheets[kept[0]] - sheets[kept[-1]]).max() > 0
    assert render.main([*base, "--out", str(tmp_path / "x.png"), "--chunk", "999"]) == 2
    assert f"after chunk 999; kept: {kept}" in _one_line_error(capsys)


def test_restore_what_if_sets_config_fields_on_the_trained_state(tiny_run, capsys):
    what_if = [("action_ranges", "base=0.6"), ("env.max_speed_scale", "1.5")]
    exp, state, host = render.restore_run(tiny_run, None, what_if)
    _, state0, host0 = render.restore_run(tiny_run)
    assert host == host0
    for got, want in zip(
        jax.tree.leaves(state.policy), jax.tree.leaves(state0.policy), strict=True
    ):
        np.testing.assert_array_equal(got, want)  # the same trained parameters ...
    spec = exp.creature.spec  # ... under the changed fields
    base = [i for i, n in enumerate(spec.joint_names) if n.endswith("_base")]
    assert [spec.action_low[i] for i in base] == [-0.6] * 4
    assert exp.env_config.max_speed_scale == 1.5
    argv = [str(tiny_run), "--task", TASK, "--what-if", "env.max_speed_scale=1.5"]
    render.probe_lane(argv, "actuator_probe", "")
    assert "what-if: config.env.max_speed_scale=1.5" in capsys.readouterr().out
    for bad, message in (
        ("max_speed_scale=1.5", r"^actuator_probe: config.max_speed_scale: unknown field"),
        ("env.max_speed_scale", r"^actuator_probe: --what-if='env.max_speed_scale': expected"),
        ("action_ranges=knee=1", r"^actuator_probe: config.action_ranges='knee=1': .*kinds"),
        ("num_seeds=3", r"^actuator_probe: .*does not fit.*does --what-if num_seeds=3 change"),
    ):
        with pytest.raises(SystemExit, match=message):
            render.probe_lane([*argv[:3], "--what-if", bad], "actuator_probe", "")


def test_exported_policies_make_a_workdir_the_probes_and_videos_read(tiny_run, tmp_path, capsys):
    """--export-policies writes every lane's policy and the host counters; config.json and that
    file alone restore the same policies (bitwise), and --chunk or another config is refused."""
    _, policies, host = render.restore_policies(tiny_run)
    out = tmp_path / "exported" / "policies.npz"
    out.parent.mkdir()
    assert render.main(["--workdir", str(tiny_run), "--export-policies", "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out and sorted(p.name for p in out.parent.iterdir()) == [
        "policies.npz"
    ]
    shutil.copy(tiny_run / "config.json", out.parent / "config.json")
    _, got, got_host = render.restore_policies(out.parent)
    assert got_host == host
    for a, b in zip(jax.tree.leaves(got), jax.tree.leaves(policies), strict=True):
        assert a.dtype == b.dtype
        np.testing.assert_array_equal(a, b)
    _, lane_params, _, lane = render.restore_lane(out.parent, TASK, lane=1)
    np.testing.assert_array_equal(
        jax.tree.leaves(lane_params)[0], jax.tree.leaves(render.lane_policy(policies, 1))[0]
    )
    with pytest.raises(render.RenderError, match="only policies.npz.*drop --chunk"):
        render.restore_policies(out.parent, chunk=1)
    sheet = render.render_policy(out.parent, TASK, tmp_path / "s.png", lane="all", steps=STEPS)
    assert sheet.is_file()
    with pytest.raises(render.RenderError, match="only policies.npz, which holds the policies"):
        render.restore_run(out.parent)  # the full state (replay, optimisers) is not in it
    cfg = json.loads((tiny_run / "config.json").read_text())
    cfg["agent"]["policy_torso"] = [8, 8]
    (out.parent / "config.json").write_text(json.dumps(cfg))
    with pytest.raises(render.RenderError, match="does not fit the policy"):
        render.restore_policies(out.parent)
    assert render.main(["--workdir", str(tmp_path / "none"), "--export-policies"]) == 2
    assert "no config.json" in _one_line_error(capsys)


@pytest.mark.skipif(not creatures.warp_installed(), reason="warp-lang not installed")
def test_a_checkpoint_of_the_other_physics_says_which_and_what_carries_across(tiny_run):
    # The tiny run trained on MJX's JAX physics; read as a Warp build (what 'auto' picks on an
    # NVIDIA GPU), its Data no longer fits, and the error names both and the way across.
    with pytest.raises(render.RenderError) as err:
        render.restore_run(tiny_run, None, [("physics_impl", "warp")])
    text = str(err.value)
    assert "it holds 'jax' physics state and this machine builds 'warp'" in text
    assert "policies.npz" in text and "--export-policies" in text
