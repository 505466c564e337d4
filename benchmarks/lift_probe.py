"""Probe: how high does a constant action lift each foot, and how far does the torso tilt?

The robot is reset and held at one constant action in the policy's units ([-1, 1] per joint,
mapped to [δmin, δmax] as the experiment maps them) for a few seconds. It prints each foot's
mean height over the last second (the privileged simulator measure that scores LiftFoot: the
lowest point of the foot above the lowest foot) and the largest |roll|, |pitch| in that second
(the criterion allows 0.4 rad). It asks whether a held lift is reachable within a creature's
action range at all; `--range knee=0.6` tries a what-if range (`creatures.with_action_range`).

Usage:
    python benchmarks/lift_probe.py dog --action lf_hip=-1,lf_knee=1,rb_knee=1
    python benchmarks/lift_probe.py dog --range knee=0.6 --action lf_hip=-1,lf_knee=1
"""

from __future__ import annotations

import argparse

import numpy as np


def parse_action(text: str, joint_names) -> np.ndarray:
    """ "lf_hip=-1,lf_knee=1" -> [A] action in [-1, 1], 0 elsewhere; ValueError names bad items."""
    a = np.zeros(len(joint_names), np.float32)
    for item in (i.strip() for i in text.split(",") if i.strip()):
        name, sep, value = item.partition("=")
        if not sep or name.strip() not in joint_names:
            raise ValueError(
                f"--action item {item!r}: expected JOINT=VALUE with JOINT one of "
                f"{list(joint_names)}"
            )
        v = float(value)
        if not -1.0 <= v <= 1.0:
            raise ValueError(f"--action item {item!r}: the value must be in [-1, 1]")
        a[list(joint_names).index(name.strip())] = v
    return a


def hold(name: str, action: np.ndarray, seconds: float, ranges: dict[str, float]) -> dict:
    import jax
    import jax.numpy as jnp

    from hebijax import creatures
    from hebijax import env as henv
    from hebijax.experiment import action_to_offset

    c = creatures.with_action_range(creatures.load(name), ranges)
    s, cfg = c.spec, henv.EnvConfig()
    d = jnp.asarray(action_to_offset(action, np.asarray(s.action_low), np.asarray(s.action_high)))
    keys = [f"foot_height_{i + 1}" for i in range(s.n_feet)]

    def body(state, _):
        state = henv.step(c, cfg, state, d)[0]
        p = henv.privileged(c, state.data)
        tilt = jnp.maximum(jnp.abs(p["roll"]), jnp.abs(p["pitch"]))
        return state, (jnp.stack([p[k] for k in keys]), tilt)  # [n] m, [] rad

    state, _, _ = henv.reset(c, cfg, jax.random.key(0))
    steps = round(seconds / cfg.control_dt)
    _, (heights, tilt) = jax.jit(lambda st: jax.lax.scan(body, st, None, length=steps))(state)
    last = round(1.0 / cfg.control_dt)
    return {
        "foot_heights": np.asarray(heights)[-last:].mean(axis=0),  # [n] m
        "max_tilt": float(np.asarray(tilt)[-last:].max()),
    }


def main(argv=None) -> None:
    from pose_probe import parse_offsets  # a sibling script (benchmarks/ is on the path)

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("creature")
    p.add_argument("--action", action="append", default=[], help="JOINT=V,...; repeatable")
    p.add_argument("--range", action="append", default=[], help="KIND=RAD what-if range")
    p.add_argument("--seconds", type=float, default=4.0)
    args = p.parse_args(argv)
    from hebijax import creatures

    names = creatures.load(args.creature).spec.joint_names
    ranges = parse_offsets(args.range, "--range")
    label = "".join(f" {k} ±{v:g}" for k, v in ranges.items())
    print("| creature | action | foot heights (cm) | max abs roll, pitch in the last s (rad) |")
    print("|---|---|---|---|")
    for text in args.action or [""]:
        r = hold(args.creature, parse_action(text, names), args.seconds, ranges)
        heights = ", ".join(f"{100 * h:.1f}" for h in r["foot_heights"])
        print(f"| {args.creature}{label} | {text or 'zero'} | {heights} | {r['max_tilt']:.2f} |")


if __name__ == "__main__":
    main()
