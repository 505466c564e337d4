"""Headless images and policy videos of creatures.

    python -m hebijax.render --creature NAME --out FILE.png            # a still, default pose
    python -m hebijax.render --workdir DIR --task T --out FILE.mp4 \
        [--lane L] [--chunk C] [--steps N] [--width W --height H] [--seed S]  # a policy
    python -m hebijax.render --workdir DIR --task T --out FILE.png [--frames F] ...
                                                  # its contact sheet: F frames, tilt and reward
    python -m hebijax.render --workdir DIR --task T --out FILE.png --lane all ...
                                                  # one sheet row per lane that learns T
    python -m hebijax.render --workdir DIR --export-policies [--chunk C] [--out FILE.npz]
                                  # every lane's policy in a few MB (DIR/policies.npz): with
                                  # config.json, a workdir for the videos and probes elsewhere

Shape letters: T control steps rendered, Q = nq (qpos size), H, W image height and width.

The policy video restores the run's latest checkpoint, or with --chunk C the one kept after
chunk C (config.json + checkpoints/ of a ``hebijax.train`` workdir), takes lane L's policy
parameters and rolls out the deterministic policy, a = clip(μ_T(s), -1, 1) (the mean of
intention T's Gaussian head), in the unbatched env for N control steps (default one episode)
from a reset with key `seed`. The rollout runs as one jitted scan; each control step's qpos is
copied into a host `mujoco.MjData` and drawn by `mujoco.Renderer` with a camera tracking the
torso (shadows and reflections off: software rasterisation on CPU). The video plays in real time
(fps = 1 / control_dt = 40) and is written with mediapy through an ffmpeg binary (PATH, else the
`imageio-ffmpeg` package); without one the frames are written as PNGs into a folder and a
message says so. An output ending in ``.png`` gives a contact sheet instead: F evenly spaced
frames, each titled with its time, the torso's tilt from vertical (simulator state: a diagnosis
aid, not an observation) and the task reward.

The OpenGL backend is chosen before MuJoCo is imported: `MUJOCO_GL` if set, else the first of
egl, osmesa that can make a context (probed in a subprocess); if none works the command stops
with a message naming what was tried and how to fix it.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import shutil
import subprocess
import sys
from collections.abc import Sequence

from hebijax.config import ConfigError, apply_overrides

BACKENDS = ("egl", "osmesa")
_PROBE = "import mujoco; c = mujoco.GLContext(16, 16); c.make_current(); c.free()"


class RenderError(ValueError):
    """A bad render request (unknown task or lane, no checkpoint); the message is one line."""


def choose_gl_backend() -> str:
    """Sets and returns MUJOCO_GL; raises RuntimeError naming the backends tried."""
    if os.environ.get("MUJOCO_GL"):
        return os.environ["MUJOCO_GL"]
    if "mujoco" in sys.modules:
        raise RuntimeError(
            "mujoco was imported before MUJOCO_GL was set, so its OpenGL backend is fixed: "
            "set MUJOCO_GL=egl (or osmesa) in the environment, or import hebijax.render first"
        )
    errors = []
    for backend in BACKENDS:
        env = dict(os.environ, MUJOCO_GL=backend)
        env.pop("PYOPENGL_PLATFORM", None)
        probe = subprocess.run(
            [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True
        )
        if probe.returncode == 0:
            os.environ["MUJOCO_GL"] = backend
            return backend
        errors.append(f"{backend}: {probe.stderr.strip().splitlines()[-1:]}")
    raise RuntimeError(
        "no headless OpenGL backend works (tried "
        + "; ".join(errors)
        + "). Install libegl1 + libgl1-mesa-dri (EGL) or libosmesa6 (OSMesa), "
        "or set MUJOCO_GL yourself."
    )


def _camera(m, d, body_id: int, tracking: bool, terrain: str):
    """A free camera looking at the body's subtree com (following it when `tracking`)."""
    import mujoco
    import numpy as np

    cam = mujoco.MjvCamera()
    if tracking:
        cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        cam.trackbodyid = body_id
    cam.lookat[:] = d.subtree_com[body_id]
    extent = float(np.ptp(d.geom_xpos[m.geom_bodyid > 0], axis=0).max())
    cam.distance = (1.8 if tracking else 2.2) * max(extent, 0.6) + (
        3.0 if terrain == "pedestals" and not tracking else 0
    )
    cam.azimuth, cam.elevation = 135.0, -20.0 if terrain == "flat" else -35.0
    return cam


def render_creature(
    name: str,
    terrain: str = "flat",
    width: int = 480,
    height: int = 360,
    h_max: float = 0.1,
    seed: int = 0,
):
    """RGB image [H, W, 3] uint8 of the creature in its default pose (pedestals at U(0, h_max))."""
    choose_gl_backend()
    import jax
    import mujoco
    import numpy as np

    from hebijax import creatures
    from hebijax.creatures import terrain as tr

    c = creatures.load(name, terrain)
    m = mujoco.MjModel.from_xml_string(creatures.build_xml(name, terrain))  # a private copy
    if terrain == "pedestals":
        ids = np.asarray(c.spec.pedestal_geom_ids)
        h = tr.sample_pedestal_heights(jax.random.key(seed), ids.size, h_max)
        m.geom_pos[ids, 2] = np.asarray(h) - tr.PEDESTAL_HALF_HEIGHT
    d = mujoco.MjData(m)
    d.qpos[:] = c.spec.init_qpos
    mujoco.mj_forward(m, d)
    cam = _camera(m, d, c.spec.torso_body_id, False, terrain)
    with mujoco.Renderer(m, height=height, width=width) as renderer:
        renderer.update_scene(d, camera=cam)
        return renderer.render().copy()


def _read_config(workdir: pathlib.Path) -> dict:
    path = workdir / "config.json"
    if not path.is_file():
        raise RenderError(f"--workdir={workdir}: not a hebijax.train run (no config.json)")
    return json.loads(path.read_text())


def lanes_of_task(cfg: dict, task: str) -> list[int]:
    """Lanes of a run (its config.json dict) that learn `task` (`experiment.lane_layout`)."""
    from hebijax.experiment import arm_names, lane_layout

    tasks = tuple(t.strip() for t in cfg["tasks"].split(",") if t.strip())
    num_arms = len(arm_names(cfg.get("arms", "")))
    layout = lane_layout(tasks, cfg["num_seeds"], bool(cfg.get("task_per_lane")), num_arms)
    return [lane for lane, names in enumerate(layout) if task in names]


def _check_request(
    workdir: pathlib.Path, cfg: dict, task: str, lane: int | None, steps, size
) -> int:
    """One-line errors for what can be checked before anything is built or compiled; returns
    the lane (None: the first lane that learns the task)."""
    for name, value in zip(("width", "height"), size, strict=True):
        if not (isinstance(value, int) and value >= 16 and value % 2 == 0):
            raise RenderError(f"--{name}={value!r}: must be an even integer >= 16 (H.264)")
    lane = _check_lane(workdir, cfg, task, lane)
    if steps is not None and (not isinstance(steps, int) or steps < 1):
        raise RenderError(f"--steps={steps!r}: must be an integer >= 1")
    if not (workdir / POLICY_EXPORT).is_file():
        _kept_chunks(workdir)
    return lane


def _check_lane(workdir: pathlib.Path, cfg: dict, task: str, lane: int | None) -> int:
    """`lane` (None: the first that learns `task`) if it learns `task`, a task of the run."""
    tasks = tuple(t.strip() for t in cfg["tasks"].split(",") if t.strip())
    if task not in tasks:
        raise RenderError(
            f"--task={task!r}: not a task of the run in {workdir}; its tasks: {tasks}"
        )
    lanes = lanes_of_task(cfg, task)
    if lane is None:
        lane = lanes[0]
    if lane not in lanes:
        raise RenderError(f"--lane={lane}: the lanes of the run that learn {task!r} are {lanes}")
    return lane


def restore_lane(
    workdir: pathlib.Path,
    task: str,
    lane: int | None = None,
    chunk: int | None = None,
    what_if: Sequence[tuple[str, str]] = (),
):
    """(Experiment, lane's policy parameters, host counters, lane) of a run's checkpoint after
    `chunk` (None: the latest), for the probes: `lane` (None: the first that learns `task`) must
    learn `task`; RenderError naming the run's tasks or lanes otherwise, before anything is
    built. `what_if` as in `restore_run`."""
    workdir = pathlib.Path(workdir)
    lane = _check_lane(workdir, _read_config(workdir), task, lane)
    exp, policies, host = restore_policies(workdir, chunk, what_if)
    return exp, lane_policy(policies, lane), host, lane


def _add_chunk_argument(parser, prefix: str = "") -> None:
    """--chunk C: the kept checkpoint after chunk C (None: the latest)."""
    parser.add_argument(
        "--chunk",
        type=int,
        default=None,
        help=f"{prefix}the checkpoint after this chunk (default: the latest; "
        "config.log.keep_period_chunks keeps past ones)",
    )


def probe_lane(
    argv,
    prog: str,
    description: str,
    task: str | None = None,
    episodes: int = 1,
    add_arguments=None,
):
    """The probes' command line, WORKDIR [--task] [--lane] [--chunk] [--episodes], and their
    lane: (args, Experiment, the lane's policy parameters, host counters, lane). `task` is
    --task's default (None: required); `add_arguments(parser)` adds a probe's own options. A
    bad request exits with one line naming `prog`."""
    import argparse

    p = argparse.ArgumentParser(prog=prog, description=description)
    if add_arguments is not None:
        add_arguments(p)
    p.add_argument("workdir", type=pathlib.Path)
    p.add_argument("--task", required=task is None, default=task, help="one of the run's tasks")
    p.add_argument("--lane", type=int, default=None, help="default: the first that learns --task")
    _add_chunk_argument(p)
    p.add_argument("--episodes", type=int, default=episodes, help="reset keys 0..episodes-1")
    p.add_argument(
        "--what-if",
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help="run the policy under a changed config field, e.g. env.max_speed_scale=1.5 or "
        "action_ranges=base=0.6 (repeatable; not one that changes the state's shapes)",
    )
    args = p.parse_args(argv)
    try:
        what_if = [parse_what_if(item) for item in args.what_if]
        exp, policy, host, lane = restore_lane(
            args.workdir, args.task, args.lane, args.chunk, what_if
        )
    except (RenderError, ConfigError) as err:
        raise SystemExit(f"{prog}: {err}") from None
    print(f"{args.workdir}: lane {lane}, {args.task}, checkpoint after {host['episodes']} episodes")
    for field, value in what_if:
        print(f"what-if: config.{field}={value} (the run trained with its config.json)")
    return args, exp, policy, host, lane


def parse_what_if(item: str) -> tuple[str, str]:
    """--what-if "FIELD=VALUE" -> (FIELD, VALUE), split at the first '='; RenderError if none."""
    field, eq, value = item.partition("=")
    if not (eq and field.strip()):
        raise RenderError(f"--what-if={item!r}: expected FIELD=VALUE, e.g. env.max_speed_scale=1.5")
    return field.strip(), value


def _kept_chunks(workdir: pathlib.Path) -> list[int]:
    """The chunks whose checkpoints the run kept, ascending; RenderError if none."""
    from hebijax.checkpoint import kept_steps

    ckpt = workdir / "checkpoints"
    kept = kept_steps(ckpt)
    if not kept:
        also = (
            f"only {POLICY_EXPORT}, which holds the policies but not the rest of the state"
            if (workdir / POLICY_EXPORT).is_file()
            else f"no {POLICY_EXPORT}"
        )
        raise RenderError(f"--workdir={workdir}: holds no checkpoint (no {ckpt}/<step>), {also}")
    return kept


def restore_run(
    workdir: pathlib.Path, chunk: int | None = None, what_if: Sequence[tuple[str, str]] = ()
):
    """(Experiment, TrainState of every lane [E, ...], host counters) of the checkpoint after
    `chunk` (None: the latest), rebuilt from the run's config.json as `hebijax.train` builds it,
    with the (field, value) pairs of `what_if` set on that config first (`config.apply_overrides`:
    a probe of the trained policy under another env option or action range). RenderError listing
    the kept chunks if `chunk` was not kept; ConfigError for a bad what-if."""
    return _restore(
        workdir,
        chunk,
        what_if,
        lambda ckpt, exp, abstract: ckpt.restore(abstract, chunk, fill=exp.init_state),
    )


def restore_policies(
    workdir: pathlib.Path, chunk: int | None = None, what_if: Sequence[tuple[str, str]] = ()
):
    """(Experiment, every lane's policy parameters [E, ...], host counters): `restore_run`
    reading only the policies (not the replay, most of a checkpoint's bytes). A workdir with
    no checkpoint but an exported `policies.npz` (`export_policies`: what a device run brings
    back) is read from that file."""
    workdir = pathlib.Path(workdir)
    if (workdir / POLICY_EXPORT).is_file() and not _has_checkpoints(workdir):
        return _read_exported_policies(workdir, chunk, what_if)
    return _restore(
        workdir,
        chunk,
        what_if,
        lambda ckpt, _, abstract: ckpt.restore_field(abstract, "policy", chunk),
    )


# Every lane's policy parameters and the host counters of one checkpoint, a few MB: what a run
# on a device machine can bring back where its checkpoint (the replay: GBs) cannot.
POLICY_EXPORT = "policies.npz"
_HOST_KEY = "__host__"


def export_policies(
    workdir: pathlib.Path, chunk: int | None = None, out: pathlib.Path | None = None
) -> pathlib.Path:
    """Write every lane's policy parameters of the checkpoint after `chunk` (None: the latest)
    and its host counters to `out` (default WORKDIR/policies.npz; written whole, then renamed
    into place). Copied with config.json into a folder of its own, it is a workdir that
    `restore_policies`, the videos and the probes read."""
    import jax
    import numpy as np

    from hebijax.checkpoint import leaf_keys

    workdir = pathlib.Path(workdir)
    _, policies, host = restore_policies(workdir, chunk)
    out = pathlib.Path(out) if out is not None else workdir / POLICY_EXPORT
    arrays = dict(zip(leaf_keys(policies), map(np.asarray, jax.tree.leaves(policies)), strict=True))
    tmp = out.with_name(f".{out.name}.tmp.npz")  # np.savez keeps a name ending in .npz
    np.savez_compressed(tmp, **arrays, **{_HOST_KEY: np.array(json.dumps(host))})
    os.replace(tmp, out)
    return out


def _has_checkpoints(workdir: pathlib.Path) -> bool:
    from hebijax.checkpoint import kept_steps

    return bool(kept_steps(workdir / "checkpoints"))


def _read_exported_policies(workdir: pathlib.Path, chunk, what_if):
    """`restore_policies` from WORKDIR/policies.npz; RenderError if `chunk` is asked for (the
    file holds one checkpoint's) or the file does not fit the policy config.json builds."""
    import jax
    import jax.numpy as jnp
    import numpy as np

    from hebijax.checkpoint import leaf_keys

    path = workdir / POLICY_EXPORT
    with np.load(path) as saved:
        host = json.loads(str(saved[_HOST_KEY]))
        if chunk is not None:
            raise RenderError(
                f"--workdir={workdir}: holds no checkpoint, only {POLICY_EXPORT} (after chunk "
                f"{host.get('chunk')}, {host.get('episodes')} episodes); drop --chunk"
            )
        exp = _build_experiment(_saved_config(workdir, what_if))
        abstract = jax.eval_shape(exp.init_state).policy
        keys, leaves = leaf_keys(abstract), jax.tree.leaves(abstract)
        bad = [
            k
            for k, leaf in zip(keys, leaves, strict=True)
            if k not in saved or saved[k].shape != leaf.shape
        ]
        if bad:
            raise RenderError(
                f"--workdir={workdir}: its {POLICY_EXPORT} does not fit the policy this hebijax "
                f"builds from config.json (leaves {bad[:4]} missing or of other shapes)"
            )
        arrays = [jnp.asarray(saved[k], leaf.dtype) for k, leaf in zip(keys, leaves, strict=True)]
    return exp, jax.tree.unflatten(jax.tree.structure(abstract), arrays), host


def _saved_config(workdir: pathlib.Path, what_if):
    """The run's config.json as a config, with the what-if fields set on it."""
    from hebijax import configs

    cfg = configs.saved_config(_read_config(workdir))
    apply_overrides(cfg, what_if)
    return cfg


def _build_experiment(cfg):
    """The run's Experiment as `hebijax.train` builds it from its (`_saved_config`) config."""
    from hebijax import configs
    from hebijax.experiment import build

    return build(cfg, configs.validate(cfg))


def _restore(workdir: pathlib.Path, chunk, what_if, read):
    """(exp, read(checkpointer, exp, abstract state)...) for `restore_run` and
    `restore_policies`, with their checks and errors."""
    import jax

    from hebijax.checkpoint import Checkpointer

    workdir = pathlib.Path(workdir)
    cfg = _saved_config(workdir, what_if)
    kept = _kept_chunks(workdir)
    if chunk is not None and chunk not in kept:
        raise RenderError(
            f"--workdir={workdir}: no checkpoint after chunk {chunk}; kept: {kept} "
            "(config.log.keep_period_chunks keeps past ones)"
        )
    exp = _build_experiment(cfg)
    # read-only: a probe of a live run must not clean up the save the run has in flight
    ckpt = Checkpointer(workdir / "checkpoints", cfg.log.keep_checkpoints, read_only=True)
    try:
        restored, host = read(ckpt, exp, jax.eval_shape(exp.init_state))
    except ValueError as err:  # e.g. a creature model or config of another hebijax version
        cause = (
            f"does --what-if {', '.join(f'{k}={v}' for k, v in what_if)} change its sizes?"
            if what_if
            else "was it written by another version of the code?"
        )
        saved_impl = ckpt.restore_host(chunk).get("physics_impl")
        if saved_impl not in (None, exp.creature.physics_impl):
            cause = (
                f"it holds {saved_impl!r} physics state and this machine builds "
                f"{exp.creature.physics_impl!r} (config.physics_impl 'auto' is 'warp' on an "
                "NVIDIA GPU with warp-lang, 'jax' elsewhere); policies.npz "
                "(--export-policies, on a machine of its physics) carries across"
            )
        raise RenderError(
            f"--workdir={workdir}: its checkpoint does not fit the state this hebijax builds "
            f"from config.json ({str(err).splitlines()[0][:200]}); {cause}"
        ) from None
    finally:
        ckpt.close()
    return exp, restored, host


def lane_policy(policies, lane: int):
    """Lane `lane`'s policy parameters: `policies` [E, ...] (a state's `policy`, or
    `restore_policies`') with the leading E axis indexed away."""
    import jax

    return jax.tree.map(lambda x: x[lane], policies)


def lane_action(nets, params, obs, k: int, step_key, sample: bool):
    """Intention k's action [A]: clip(mu_k(obs), -1, 1), or with `sample` the behaviour policy's
    clip(mu_k + sigma_k eps, -1, 1), eps ~ N(0, I) from `step_key`."""
    import jax
    import jax.numpy as jnp

    mean, std = nets.policy_apply(params, obs)  # [K, A] each
    noise = jax.random.normal(step_key, mean[k].shape) if sample else 0.0
    return jnp.clip(mean[k] + std[k] * noise, -1.0, 1.0)


def policy_rollout_fn(exp, task: str, steps: int, lane: int, sample: bool, record):
    """Jitted fn(policy params, key) -> (records, last EnvState): lane `lane`'s policy for `task`
    run for `steps` control steps from `env_fns.reset(key)` (one scan), deterministic
    a = clip(mu_task(s), -1, 1), or with `sample` the behaviour policy a = clip(mu + sigma eps,
    -1, 1), eps ~ N(0, I) drawn from `key`. `record(obs, env_state, reward, info)` -> a pytree
    per step (obs [O] the one acted on; env_state, reward of `task` and info after the step);
    records stack them on a leading [T] axis. `lane` picks the intention order (a task-per-lane
    run has one intention per lane)."""
    import jax

    from hebijax.sacx import agent

    k = exp.lane_tasks(lane).index(task)  # intention
    channel = exp.task_names.index(task)  # env reward channel
    nets = agent.build(exp.agent_config, exp.env_fns).nets

    def run(params, key):
        reset_key, noise_key = jax.random.split(key)
        env_state, obs = exp.env_fns.reset(reset_key)

        def body(carry, step_key):
            env_state, obs = carry
            action = lane_action(nets, params, obs, k, step_key, sample)  # [A]
            next_state, next_obs, rewards, info = exp.env_fns.step(env_state, action)
            return (next_state, next_obs), record(obs, next_state, rewards[channel], info)

        step_keys = jax.random.split(noise_key, steps)
        (last, _), records = jax.lax.scan(body, (env_state, obs), step_keys)
        return records, last

    return jax.jit(run)


def rollout_fn(exp, task: str, steps: int, lane: int = 0, sample: bool = False):
    """Jitted fn(policy params, key) -> (qpos [T, Q] after each control step, reward [T] of the
    task, geom_pos [T, G, 3] of the terrain after each step (the periodic pedestal field follows
    the robot), target [2] world-frame ReachTarget target), by `policy_rollout_fn`."""
    import jax

    record = lambda obs, s, reward, info: (s.data.qpos, reward, s.model_fields["geom_pos"])
    fn = policy_rollout_fn(exp, task, steps, lane, sample, record)

    def run(params, key):
        (qpos, reward, geom_pos), last = fn(params, key)
        return qpos, reward, geom_pos, last.target

    return jax.jit(run)


def rollout(
    exp, policy, task: str, steps: int, seed: int = 0, lane: int = 0, sample: bool = False
) -> dict:
    """`rollout_fn` run once from key `seed`, as host arrays: qpos, reward, geom_pos, target."""
    return run_rollout(rollout_fn(exp, task, steps, lane, sample), policy, seed)


def run_rollout(fn, policy, seed: int) -> dict:
    """A compiled `rollout_fn` run from key `seed`, as a dict of host arrays."""
    import jax
    import numpy as np

    out = fn(policy, jax.random.key(seed))
    return dict(zip(("qpos", "reward", "geom_pos", "target"), map(np.asarray, out), strict=True))


def _add_target_marker(scene, xy) -> None:
    import mujoco
    import numpy as np

    if scene.ngeom >= scene.maxgeom:
        return
    mujoco.mjv_initGeom(
        scene.geoms[scene.ngeom],
        mujoco.mjtGeom.mjGEOM_SPHERE,
        np.array([0.06, 0.0, 0.0]),
        np.array([xy[0], xy[1], 0.06]),
        np.eye(3).reshape(-1),
        np.array([0.9, 0.15, 0.1, 1.0], np.float32),
    )
    scene.ngeom += 1


def render_rollout(exp, traj: dict, width: int = 320, height: int = 240, indices=None):
    """RGB frames [T, H, W, 3] uint8 of a rollout, camera tracking the torso; with `indices` (a
    list of control-step indices) only those frames, [len(indices), H, W, 3]."""
    import mujoco
    import numpy as np

    from hebijax import creatures

    spec = exp.creature.spec
    m = mujoco.MjModel.from_xml_string(creatures.build_xml(spec.name, spec.terrain))
    m.geom_pos[:] = traj["geom_pos"][0]
    m.vis.global_.offwidth = max(m.vis.global_.offwidth, width)
    m.vis.global_.offheight = max(m.vis.global_.offheight, height)
    d = mujoco.MjData(m)
    d.qpos[:] = spec.init_qpos
    mujoco.mj_forward(m, d)
    cam = _camera(m, d, spec.torso_body_id, True, spec.terrain)
    indices = range(len(traj["qpos"])) if indices is None else indices
    frames = np.zeros((len(indices), height, width, 3), np.uint8)
    with mujoco.Renderer(m, height=height, width=width) as renderer:
        for i, t in enumerate(indices):
            m.geom_pos[:] = traj["geom_pos"][t]
            d.qpos[:] = traj["qpos"][t]
            mujoco.mj_forward(m, d)
            renderer.update_scene(d, camera=cam)
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
            if exp.env_config.use_target:
                _add_target_marker(renderer.scene, traj["target"])
            frames[i] = renderer.render()
    return frames


def torso_tilt(qpos):
    """Angle (rad) [T] between the torso's z axis and the world's z axis, from the free joint's
    quaternion qpos[:, 3:7] = (w, x, y, z): cos(tilt) = 1 - 2 (x^2 + y^2)."""
    import numpy as np

    x, y = qpos[:, 4], qpos[:, 5]
    return np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0))


def sheet_indices(num_steps: int, num_frames: int) -> list[int]:
    """`num_frames` control steps evenly spaced over [0, num_steps - 1], first and last included."""
    import numpy as np

    n = min(num_frames, num_steps)
    return [int(i) for i in np.linspace(0, num_steps - 1, n).round()]


def contact_sheet(rows, steps, control_dt: float, title: str = ""):
    """A matplotlib figure: one row per (frames [F, H, W, 3] at control steps `steps` [F], traj,
    label) in `rows`, each frame titled "t, tilt, reward", each row labelled on its left."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    idx = list(steps)
    fig, axes = plt.subplots(
        len(rows), len(idx), figsize=(2.6 * len(idx), 2.6 * len(rows)), squeeze=False
    )
    for ax_row, (frames, traj, label) in zip(axes, rows, strict=True):
        tilt = torso_tilt(traj["qpos"])
        for ax, frame, t in zip(ax_row, frames, idx, strict=True):
            ax.imshow(frame)
            when = f"t={(t + 1) * control_dt:.2f} s"
            ax.set_title(f"{when}\ntilt {tilt[t]:.2f} rad, r {traj['reward'][t]:.2f}", fontsize=8)
            ax.axis("off")
        if label:
            ax_row[0].text(
                -0.06,
                0.5,
                label,
                transform=ax_row[0].transAxes,
                rotation=90,
                ha="right",
                va="center",
                fontsize=8,
            )
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def find_ffmpeg() -> str | None:
    """An ffmpeg binary: on PATH, else the one shipped by the `imageio-ffmpeg` package."""
    found = shutil.which("ffmpeg")
    if found:
        return found
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError):
        return None


def write_frames(frames, out: str | pathlib.Path, fps: float) -> pathlib.Path:
    """Write frames [T, H, W, 3] as a video at `out`, or, with no ffmpeg, as PNGs in a folder
    ``<out without suffix>_frames/frame_00000.png ...``. Returns the path written."""
    import mediapy

    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    ffmpeg = find_ffmpeg()
    if ffmpeg is not None:
        mediapy.set_ffmpeg(ffmpeg)
        mediapy.write_video(out, frames, fps=fps)
        return out
    folder = out.with_name(out.stem + "_frames")
    folder.mkdir(exist_ok=True)
    for t, frame in enumerate(frames):
        mediapy.write_image(folder / f"frame_{t:05d}.png", frame)
    print(
        f"render: no video encoder (no ffmpeg on PATH and no imageio-ffmpeg package; "
        f"`pip install imageio-ffmpeg` fixes it): wrote {len(frames)} PNG frames to {folder}",
        file=sys.stderr,
    )
    return folder


def render_policy(
    workdir: str | pathlib.Path,
    task: str,
    out: str | pathlib.Path,
    lane: int | str | None = None,
    steps: int | None = None,
    width: int = 320,
    height: int = 240,
    seed: int = 0,
    num_frames: int = 6,
    sample: bool = False,
    chunk: int | None = None,
) -> pathlib.Path:
    """Video of lane `lane`'s deterministic policy for `task` (see the module docstring), or its
    contact sheet of `num_frames` frames when `out` ends in .png. `lane="all"` (a sheet only):
    one row per lane that learns `task`, every lane from the same reset key `seed`. `chunk`:
    the checkpoint after that chunk (None: the latest; config.log.keep_period_chunks keeps
    past ones).

    Returns the path written (the PNG folder when no video encoder is present). Raises
    RenderError for an unknown task or lane, or a workdir without config.json or checkpoint.
    """
    if not (isinstance(num_frames, int) and num_frames >= 1):
        raise RenderError(f"--frames={num_frames!r}: must be an integer >= 1")
    sheet = pathlib.Path(out).suffix.lower() == ".png"
    every = lane == "all"
    if every and not sheet:
        raise RenderError("--lane=all: only for a contact sheet (an --out ending in .png)")
    choose_gl_backend()
    workdir = pathlib.Path(workdir)
    cfg = _read_config(workdir)
    first = _check_request(workdir, cfg, task, None if every else lane, steps, (width, height))
    lanes = lanes_of_task(cfg, task) if every else [first]
    exp, policies, host = restore_policies(workdir, chunk)
    n = exp.env_config.episode_steps if steps is None else steps
    drawn = sheet_indices(n, num_frames) if sheet else None  # None: every frame (a video)
    fns = {}  # one compiled rollout per intention index, shared by the lanes that have it
    rows = []
    for e in lanes:
        k = exp.lane_tasks(e).index(task)
        if k not in fns:
            fns[k] = rollout_fn(exp, task, n, e, sample)
        traj = run_rollout(fns[k], lane_policy(policies, e), seed)
        arm = f" ({exp.lane_arm(e)})" if exp.lane_arm(e) else ""
        rows.append((render_rollout(exp, traj, width, height, drawn), traj, f"lane {e}{arm}"))
    if not sheet:
        return write_frames(rows[0][0], out, fps=1.0 / exp.env_config.control_dt)
    policy = "sampled (behaviour) policy" if sample else "mean policy"
    which = "every lane" if every else f"lane {first}"
    after = f"after {host['episodes']} episodes"
    title = f"{workdir.name}: {task}, {which}, {policy}, {after}, seed {seed}"
    fig = contact_sheet(rows, drawn, exp.env_config.control_dt, title)
    pathlib.Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100)
    return pathlib.Path(out)


def _lane_arg(text: str) -> int | str:
    """--lane: an int, or 'all'."""
    if text == "all":
        return text
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: a lane number or 'all'") from None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m hebijax.render",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--creature", help="still mode: a name from hebijax.creatures.names()")
    parser.add_argument("--workdir", help="video mode: a hebijax.train workdir")
    parser.add_argument("--task", help="video mode: one of the run's tasks")
    parser.add_argument(
        "--out",
        help="output .png (still; with --workdir a contact sheet) or .mp4 (video); with "
        "--export-policies the .npz (default WORKDIR/policies.npz)",
    )
    parser.add_argument(
        "--export-policies",
        action="store_true",
        help="with --workdir: write every lane's policy of the checkpoint (--chunk or the "
        "latest) to an .npz of a few MB and stop (no OpenGL needed); config.json and that "
        "file make a workdir the videos and probes read",
    )
    parser.add_argument(
        "--lane",
        type=_lane_arg,
        default=None,
        help="video mode: which lane (default: the first that learns --task); 'all' with a "
        ".png --out: a contact sheet with one row per lane that learns --task",
    )
    _add_chunk_argument(parser, "video mode: ")
    parser.add_argument("--steps", type=int, default=None, help="control steps (one episode)")
    parser.add_argument("--terrain", default="flat", help="still mode: flat | pedestals")
    parser.add_argument("--width", type=int, default=None, help="480 (still) / 320 (video)")
    parser.add_argument("--height", type=int, default=None, help="360 (still) / 240 (video)")
    parser.add_argument("--h-max", type=float, default=0.1, help="pedestal height bound (m)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--frames", type=int, default=6, help="contact sheet: frames (6)")
    parser.add_argument(
        "--sample",
        action="store_true",
        help="video mode: sample actions as the actor does (default: the mean action)",
    )
    args = parser.parse_args(argv)
    if args.export_policies:
        if args.workdir is None:
            parser.error("--export-policies needs --workdir DIR (a hebijax.train workdir)")
        try:
            path = export_policies(args.workdir, args.chunk, args.out)
        except ValueError as err:  # RenderError: no checkpoint, unknown chunk, other version
            print(f"render: error: {str(err).splitlines()[0]}", file=sys.stderr)
            return 2
        print(f"wrote {path} ({path.stat().st_size / 2**20:.2f} MiB)")
        return 0
    if args.out is None:
        parser.error("--out is required (a .png or .mp4)")
    if (args.creature is None) == (args.workdir is None):
        parser.error("give either --creature NAME (a still) or --workdir DIR --task T (a video)")
    if args.workdir is not None and args.task is None:
        parser.error("--workdir needs --task T (one of the run's tasks)")
    try:
        backend = choose_gl_backend()
    except RuntimeError as err:
        print(f"render: {err}", file=sys.stderr)
        return 2
    try:
        if args.workdir is not None:
            return _main_video(args, backend)
        return _main_still(args, backend)
    except ValueError as err:  # RenderError, unknown creature/terrain, bad config: one line
        print(f"render: error: {str(err).splitlines()[0]}", file=sys.stderr)
        return 2


def _main_video(args, backend: str) -> int:
    width, height = args.width or 320, args.height or 240
    path = render_policy(
        args.workdir,
        args.task,
        args.out,
        args.lane,
        args.steps,
        width,
        height,
        args.seed,
        args.frames,
        args.sample,
        args.chunk,
    )
    print(f"wrote {path} ({width}x{height}, MUJOCO_GL={backend})")
    return 0


def _main_still(args, backend: str) -> int:
    width, height = args.width or 480, args.height or 360
    image = render_creature(args.creature, args.terrain, width, height, args.h_max, args.seed)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.imsave(args.out, image)
    print(f"wrote {args.out} ({width}x{height}, MUJOCO_GL={backend})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
