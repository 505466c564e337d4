"""Probe: does a creature fall under the initial policy's exploration noise?

An untrained SAC-X policy has mean ~0 and std ~0.65 (networks.py), so the actor's actions are
about clip(0.65 · N(0, 1), -1, 1) per joint and step, mapped to [δmin, δmax] as the experiment
maps them. This rolls out K lanes of that noise for T seconds from reset (vmapped, one jitted
scan) and reports the share of lanes whose torso tilt ever exceeded 1.0 rad (fallen: on its side
or back), the median time of that first excess, and the mean StandUpright-style uprightness
|roll|, |pitch| over the run. A creature that falls in most lanes gives the learner almost no
standing data in its first episodes. The last column is the torso's mean horizontal speed (from
its position, step to step), the measure the StandUpright criterion bounds at 0.05 m/s: with
--std 0.3 (the policy's floor) it says whether the plainest stand policy, mean 0 at the
default pose, would pass (Finding 11).

Usage:
    python benchmarks/fall_probe.py dog daisy4 --lanes 8 --seconds 10
"""

from __future__ import annotations

import argparse

import numpy as np

FALLEN_RAD = 1.0


def first_true(mask: np.ndarray) -> np.ndarray:
    """[K, T] bool -> [K] index of the first True per row, or -1 where there is none."""
    first = mask.argmax(axis=1)
    return np.where(mask.any(axis=1), first, -1)


def summarise(tilt: np.ndarray, control_dt: float) -> dict:
    """tilt [K, T] (rad) -> share fallen, median fall time (s, fallen lanes), mean tilt."""
    first = first_true(tilt > FALLEN_RAD)
    fallen = first >= 0
    times = (first[fallen] + 1) * control_dt
    return {
        "fallen": float(fallen.mean()),
        "median_fall_s": float(np.median(times)) if fallen.any() else float("nan"),
        "mean_tilt": float(tilt.mean()),
    }


def mean_speed(xy: np.ndarray, control_dt: float) -> float:
    """xy [K, T, 2] torso positions (m), one row per lane -> mean |v_xy| (m/s) over lanes and
    steps, by finite differences."""
    step = np.linalg.norm(np.diff(xy, axis=1), axis=-1)  # [K, T-1] m per step
    return float(step.mean() / control_dt)


def held_noise_index(steps: int, hold_steps: int) -> np.ndarray:
    """[T] index of the noise draw used at each control step: a new draw every hold_steps."""
    return np.arange(steps) // max(1, hold_steps)


def joint_mask(joint_names, kinds: tuple[str, ...]) -> np.ndarray:
    """[A] 1.0 for joints whose kind (last '_' part of the name) is in `kinds`; all if ()."""
    if not kinds:
        return np.ones(len(joint_names), np.float32)
    from hebijax.creatures import joint_kind

    have = {joint_kind(n) for n in joint_names}
    unknown = sorted(set(kinds) - have)
    if unknown:
        raise ValueError(f"--joints {unknown}: not joint kinds of this creature {sorted(have)}")
    return np.asarray([joint_kind(n) in kinds for n in joint_names], np.float32)


def rollout_tilts(
    name: str,
    lanes: int,
    seconds: float,
    std: float,
    seed: int,
    hold_s: float = 0.025,
    kinds: tuple[str, ...] = (),
    ranges: dict | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(tilt [K, T] rad, torso xy [K, T, 2] m) of K lanes of held noise from reset."""
    import jax
    import jax.numpy as jnp

    from hebijax import creatures
    from hebijax import env as henv
    from hebijax.experiment import action_to_offset
    from hebijax.render import torso_tilt

    c = creatures.with_action_range(creatures.load(name), ranges or {})
    s = c.spec
    cfg = henv.EnvConfig()
    low, high = jnp.asarray(s.action_low), jnp.asarray(s.action_high)  # [A]
    root = s.root_qpos_adr
    steps = round(seconds / cfg.control_dt)

    draw = jnp.asarray(held_noise_index(steps, round(hold_s / cfg.control_dt)))  # [T]
    mask = jnp.asarray(joint_mask(s.joint_names, kinds))  # [A]: noise only on these joints

    def body(state, noise):
        a = jnp.clip(std * noise * mask, -1.0, 1.0)
        d = action_to_offset(a, low, high)  # [-1, 1] -> [δmin, δmax], as the experiment
        state = henv.step(c, cfg, state, d)[0]
        return state, state.data.qpos[root : root + 7]  # free joint: pos, quat

    def lane(key):
        reset_key, noise_key = jax.random.split(key)
        state, _, _ = henv.reset(c, cfg, reset_key)
        noise = jax.random.normal(noise_key, (steps, s.act_dim))[draw]  # [T, A], held
        return jax.lax.scan(body, state, noise)[1]  # [T, 7]

    keys = jax.random.split(jax.random.key(seed), lanes)
    root_qpos = np.asarray(jax.jit(jax.vmap(lane))(keys))  # [K, T, 7]
    tilt = torso_tilt(root_qpos.reshape(-1, 7)).reshape(lanes, steps)  # [K, T]
    return tilt, root_qpos[..., :2]


def main(argv=None) -> None:
    # pose_probe is a sibling script (benchmarks/ is on the path)
    from pose_probe import add_range_argument, parse_ranges, range_label

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("creatures", nargs="+")
    p.add_argument("--lanes", type=int, default=8)
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--std", type=float, default=0.65, help="noise std in [-1, 1] action units")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--hold",
        type=float,
        default=0.025,
        help="seconds each noise draw is held (0.025: a new draw every control step; longer "
        "holds are slow, deliberate-looking moves)",
    )
    p.add_argument(
        "--joints", default="", help="comma-separated joint kinds that get noise (default all)"
    )
    add_range_argument(p)
    args = p.parse_args(argv)
    kinds = tuple(k.strip() for k in args.joints.split(",") if k.strip())
    ranges = parse_ranges(args.range, "--range")
    head = "| creature | joints | lanes | seconds | noise std | hold s | fallen (tilt > 1 rad) |"
    print(head + " median fall s | mean tilt rad | mean abs v_xy m/s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name in args.creatures:
        tilt, xy = rollout_tilts(
            name, args.lanes, args.seconds, args.std, args.seed, args.hold, kinds, ranges
        )
        r = summarise(tilt, 0.025)
        print(
            f"| {name}{range_label(ranges)} | "
            f"{args.joints or 'all'} | {args.lanes} | {args.seconds:g} | "
            f"{args.std:g} | {args.hold:g} | "
            f"{r['fallen']:.2f} | {r['median_fall_s']:.2f} | {r['mean_tilt']:.3f} | "
            f"{mean_speed(xy, 0.025):.4f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
